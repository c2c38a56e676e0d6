"""Inverse kinematics of the pointing: the thesis's solver and two better ones (§2.5, §5.1).

The state is the pointing of the end-effector x axis, ``x_e = (yaw_e, pitch_e)`` — α and β
of Eq 2.7 applied to T_final (Eq 4.1) — and a *target* is ``x_d = (yaw_d, pitch_d)`` in
radians (Eq 2.22). Three solvers, one result type (:class:`IKResult`):

:func:`solve_thesis`
    Appendix B exactly, on floats: ``e = x_d - x_e`` (not wrapped), ``EQM = mean(e²)``
    (= ½eᵀe, Eq 2.14), loop ``while EQM > ζ``: ``J2 = JᵀJ``; ``if det(J2) == 0: J2 += 1e-5 I``;
    ``θ ← θ + η·inv(J2)·Jᵀ·e`` (Eq 2.19–2.20). The thesis's loop has no bound; here
    ``max_iter`` bounds it. ``guard`` selects how the singular ``JᵀJ`` is treated (below).
:func:`solve_dls`
    Damped least squares / Levenberg–Marquardt on the 2×3 Jacobian, the *right*
    pseudo-inverse ``Δθ = Jᵀ(JJᵀ + λ²I)⁻¹e`` with adaptive λ, yaw error wrapped to (−π, π],
    joints held inside their limits (active set). Converges to 1e-10 rad in a handful of
    steps; being local, it may stall (and says so) on targets that need the arm to pass
    over the vertical, where yaw is undefined.
:func:`solve_closed_form`
    The pointing solved exactly: the x axis in the arm frame is
    ``u = [C23·C1, C23·S1, S23]`` (Eq 2.10), so ``θ1 = atan2(u_y, u_x)``,
    ``θ2 + θ3 = atan2(u_z, ±hypot(u_x, u_y))``, split as θ2 = θ3 (the minimum-norm split,
    which is also what the pseudo-inverse iteration keeps from θ = 0).

Why ``JᵀJ`` is singular. ``JᵀJ`` is 3×3 with rank ≤ 2 for *any* 2×3 J, so its determinant is
exactly 0 in exact arithmetic at every configuration; here, moreover, θ2 and θ3 enter the
pointing only through θ2 + θ3, so columns 2 and 3 of J are equal. Eq 2.19 writes the left
pseudo-inverse ``(JᵀJ)⁻¹Jᵀ``, which is for tall full-column-rank matrices; a 2×3 J needs the
right one, ``Jᵀ(JJᵀ)⁻¹``. Appendix B survives because its ``det(J2) == 0`` test usually
fires: then ``(JᵀJ + δI)⁻¹Jᵀ = Jᵀ(JJᵀ + δI)⁻¹``, a damped right pseudo-inverse. But the
computed det is rounding: with bitwise-equal columns LAPACK's LU usually hits an exact zero
pivot (~98 % of random configurations here), otherwise it returns ~1e-16, the guard stays
silent and ``inv`` amplifies rounding noise by ~1e15 — an O(0.1–1) step along the null
direction (0, 1, −1), i.e. θ2 − θ3 jumps while the pointing is unaffected. (For a generic
2×3 J the exact-zero outcome is the exception, ~24 %.) ``guard="exact"`` reproduces
Appendix B; ``guard="always"`` always adds δI (Levenberg–Marquardt, as §2.5.2 says);
``guard="pinv"`` uses the right pseudo-inverse.

Joint limits (±90°, §4). :func:`solve_dls` and :func:`solve_closed_form` honour
``arm.joint_limits``; :func:`solve_thesis` does not clip (neither did Appendix B) but
reports: a solution outside the limits has ``converged = False`` and says why.

The studies that run these solvers live in :mod:`thesis_lib.studies`: Case II and the η–ζ
study (:mod:`~thesis_lib.studies.case2`), the Table 6 check (:mod:`~thesis_lib.studies.table6`),
the guard-rounding study (:mod:`~thesis_lib.studies.guard_rounding`).

Rooms of this package: :mod:`.common` (result type, checks, pointing error), :mod:`.thesis`
(Appendix B on floats), :mod:`.dls`, :mod:`.closed_form`, :mod:`.sympy_loop` (Appendix B with
sympy ``subs``, as it ran). Every public name is re-exported here: ``ik.solve_thesis(...)``.
A ``base`` argument is always the base attitude **(roll, pitch, yaw)** in radians.

The inner loops are plain ``math`` on floats (a few µs per evaluation), through the same
kernels as :meth:`thesis_lib.arm.kinematics.Arm.pointing` and
:meth:`~thesis_lib.arm.kinematics.Arm.pointing_jacobian`; ``tests/test_ik.py`` checks every
solution by an independent DH-product forward kinematics. :func:`appendix_b_loop` is the one
implementation of Appendix B's loop, shared by :func:`solve_thesis` (floats) and
:func:`solve_thesis_sympy` (sympy ``subs``).
"""
from thesis_lib.arm.ik.closed_form import solve_closed_form
from thesis_lib.arm.ik.common import IKResult, Limits, Target, UnreachableTargetError, as_target, pointing_error, resolve_limits, split_t23, within_limits
from thesis_lib.arm.ik.dls import solve_dls
from thesis_lib.arm.ik.sympy_loop import SymbolicModel, clear_sympy_cache, solve_thesis_sympy, substitution_costs, thesis_symbolic_model
from thesis_lib.arm.ik.thesis import CASE_I_GOAL, CASE_I_GOAL_TEXT, ETA, ETA_TUNED, THESIS_DELTA, ZETA, ZETA_TUNED, appendix_b_loop, solve_thesis, thesis_step_matrix

__all__ = [
    "IKResult", "UnreachableTargetError", "CASE_I_GOAL", "CASE_I_GOAL_TEXT", "ETA", "ZETA",
    "ETA_TUNED", "ZETA_TUNED", "THESIS_DELTA", "Target", "Limits",
    "solve_thesis", "solve_dls", "solve_closed_form", "solve_thesis_sympy", "appendix_b_loop",
    "thesis_step_matrix", "pointing_error", "as_target", "resolve_limits", "within_limits",
    "split_t23", "SymbolicModel", "thesis_symbolic_model", "clear_sympy_cache",
    "substitution_costs",
]
