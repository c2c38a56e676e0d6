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
    pseudo-inverse ``Δθ = Jᵀ(JJᵀ + λ²I)⁻¹e`` with adaptive λ, yaw error wrapped to [-π, π],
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

Also here: the Case II base trajectory of Appendix B and a loop that runs any solver over it
(:func:`case2_base_trajectory`, :func:`run_case2`), and the Table 6 check of §5.4
(:func:`load_table6`, :func:`table6_pointing`, :func:`table6_convention_search`).

The inner loops are plain ``math`` on floats (a few µs per evaluation), through the same
kernels as :meth:`thesis_lib.kinematics.Arm.pointing` and
:meth:`~thesis_lib.kinematics.Arm.pointing_jacobian`; ``tests/test_ik.py`` checks every
solution by an independent DH-product forward kinematics. :func:`appendix_b_loop` is the one
implementation of Appendix B's loop, shared by :func:`solve_thesis` (floats) and
:func:`solve_thesis_sympy` (sympy ``subs``). :func:`eta_zeta_study` runs the §5.1.3 study.
"""
from __future__ import annotations

import csv
import itertools
import math
import os
import time
from dataclasses import dataclass, field
from typing import Callable, Literal, Sequence

import numpy as np

from .kinematics import (VERTICAL_TOL, Arm, Vec3, as_vec3, pointing_jacobian_kernel,
                         pointing_kernel)
from .rotations import zyx_entries

# the float kernels are shared with Arm.pointing / Arm.pointing_jacobian (one implementation)
_base_rot = zyx_entries
_pointing = pointing_kernel
_pointing_jac = pointing_jacobian_kernel

__all__ = [
    "IKResult", "UnreachableTargetError", "CASE_I_GOAL", "CASE_I_GOAL_TEXT", "ETA", "ZETA",
    "ETA_TUNED", "ZETA_TUNED", "THESIS_DELTA",
    "solve_thesis", "solve_dls", "solve_closed_form", "solve_thesis_sympy", "appendix_b_loop",
    "pointing_error", "wrap_angle", "guard_rounding_study",
    "Case2Run", "case2_base_trajectory", "run_case2", "eta_zeta_study", "ETA_ZETA_STEPS",
    "Target", "Limits",
    "load_table6", "table6_pointing", "table6_convention_search", "Table6Convention",
]

CASE_I_GOAL = (math.pi / 6, -math.pi / 6)
"""Case I / Case II goal of Appendix B, ``G = [pi/6; -pi/6]`` (yaw_e, pitch_e)."""
CASE_I_GOAL_TEXT = (math.pi / 4, -math.pi / 4)
"""Case I goal as §5.1.1 states it, (π/4, -π/4); does not match the reported θ."""
ETA = 0.4
"""Learning rate η of Cases I and II (§5.1.1, Appendix B ``n = 0.4``)."""
ZETA = 5e-4
"""Stopping threshold ζ on EQM (Appendix B ``ksi = 5e-4``)."""
ETA_TUNED = 0.85
"""The tuned learning rate of §5.1.3 (Figure 26)."""
ZETA_TUNED = 8e-4
"""The tuned threshold of §5.1.3 (Figure 26)."""
THESIS_DELTA = 1e-5
"""Levenberg–Marquardt δ that Appendix B adds when ``det(JᵀJ) == 0``."""

Target = Sequence[float]
"""A pointing target ``(yaw_e, pitch_e)`` in radians (x_d of Eq 2.22)."""
Limits = Sequence[Sequence[float]]
"""Joint limits: three ``(low, high)`` pairs in radians."""

_TWO_PI = 2.0 * math.pi
_RHO_MIN = VERTICAL_TOL


class UnreachableTargetError(ValueError):
    """Raised (on request) when no joint angles inside the limits achieve the pointing."""


@dataclass(slots=True)
class IKResult:
    """Outcome of one inverse-kinematics solve.

    Attributes
    ----------
    theta : numpy.ndarray
        Joint angles (θ1, θ2, θ3), rad, shape (3,).
    iterations : int
        Number of updates of θ (the closed form counts 0).
    error : float
        ``‖e‖`` at ``theta``, rad, with ``e = x_d - x_e`` as the solver measures it
        (:func:`solve_thesis`: unwrapped, as Appendix B; the others: yaw wrapped).
    converged : bool
        The stopping rule was met *and* θ lies inside the joint limits.
    reason : str or None
        Why it did not converge (``None`` when it did).
    mse : float
        ``½eᵀe`` (= Appendix B's ``mean((G - P_rot).^2)``).
    e : tuple of float
        The error vector (yaw, pitch), rad.
    method : str
        Which solver produced it.
    within_limits : bool
        θ inside ``arm.joint_limits``.
    history : numpy.ndarray or None
        With ``record=True``: θ at every evaluation, shape (iterations + 1, 3), initial
        included.
    pointing_history : numpy.ndarray or None
        With ``record=True``: ``(yaw_e, pitch_e)`` at every evaluation, shape (iterations + 1, 2).
    guard_skipped : int
        Thesis solvers with ``guard="exact"``: updates where ``det(JᵀJ)`` was not exactly 0,
        so the singular ``JᵀJ`` was inverted as it stood (rounding noise × ~1e15 lands in
        the null space θ2 − θ3).
    """

    theta: np.ndarray
    iterations: int
    error: float
    converged: bool
    reason: str | None = None
    mse: float = float("nan")
    e: tuple[float, float] = (float("nan"), float("nan"))
    method: str = ""
    within_limits: bool = True
    history: np.ndarray | None = None
    pointing_history: np.ndarray | None = None
    guard_skipped: int = 0


# ------------------------------------------------------------------ lean float kernels
def wrap_angle(a: float) -> float:
    """``a`` wrapped to [-π, π] (``math.remainder``)."""
    return math.remainder(a, _TWO_PI)


def _as_target(target: Target, who: str) -> tuple[float, float]:
    try:
        y, p = target
        y, p = float(y), float(p)
    except (TypeError, ValueError):
        raise ValueError(f"{who}: target must be (yaw_e, pitch_e) in radians, got {target!r}"
                         ) from None
    if not (math.isfinite(y) and math.isfinite(p)):
        raise ValueError(f"{who}: target must be finite, got {(y, p)}")
    if not -math.pi / 2 < p < math.pi / 2:
        raise ValueError(
            f"{who}: target pitch_e = {p!r} rad is outside (-π/2, π/2); Euler ZYX pitch "
            "(Eq 2.7) cannot express it, and at ±π/2 the yaw is undefined")
    return y, p


def _limits(arm: Arm, limits: Limits | None) -> tuple[tuple[float, float], ...]:
    lims = arm.joint_limits if limits is None else limits
    try:
        out = tuple((float(lo), float(hi)) for lo, hi in lims)
    except (TypeError, ValueError):
        raise ValueError(f"limits must be three (low, high) pairs in rad, got {lims!r}") from None
    if len(out) != 3 or any(not lo < hi for lo, hi in out):
        raise ValueError(f"limits must be three (low, high) pairs with low < high, got {lims!r}")
    return out


def _within(theta: Sequence[float], lims, tol: float = 1e-12) -> bool:
    return all(lo - tol <= t <= hi + tol for t, (lo, hi) in zip(theta, lims))


def pointing_error(arm: Arm, theta: Vec3, target: Target, base: Vec3 = (0.0, 0.0, 0.0), *,
                   wrap: bool = True) -> tuple[float, float]:
    """``e = x_d - x_e`` (Eq 2.22) at ``theta``, by forward kinematics; yaw wrapped by default."""
    yd, pd = _as_target(target, "pointing_error")
    t1, t2, t3 = as_vec3(theta, "theta")
    R = _base_rot(*as_vec3(base, "base (yaw, pitch, roll)"))
    y, p, _ = _pointing(R, t1, t2 + t3)
    ey = yd - y
    return (wrap_angle(ey) if wrap else ey), pd - p


# ------------------------------------------------------------------ the thesis's solver
def _thesis_step_matrix(J: np.ndarray, guard: str, delta: float) -> np.ndarray:
    """The 3×2 matrix that maps e to Δθ/η, as Appendix B (``guard="exact"``) or corrected."""
    return _thesis_step(J, guard, delta)[0]


def _thesis_step(J: np.ndarray, guard: str, delta: float) -> tuple[np.ndarray, bool]:
    """Step matrix and whether the exact guard was skipped (``det(JᵀJ) != 0``)."""
    if guard == "pinv":
        return J.T @ np.linalg.inv(J @ J.T), False
    J2 = J.T @ J
    skipped = False
    if guard == "exact":
        if np.linalg.det(J2) == 0:
            J2 = J2 + delta * np.eye(3)
        else:
            skipped = True
    elif guard == "always":
        J2 = J2 + delta * np.eye(3)
    else:
        raise ValueError(f"guard must be 'exact', 'always' or 'pinv', got {guard!r}")
    return np.linalg.inv(J2) @ J.T, skipped


def solve_thesis(arm: Arm, target: Target, base: Vec3 = (0.0, 0.0, 0.0),
                 theta0: Vec3 = (0.0, 0.0, 0.0),
                 eta: float = ETA, zeta: float = ZETA, *, max_iter: int = 500,
                 guard: Literal["exact", "always", "pinv"] = "exact",
                 delta: float = THESIS_DELTA,
                 jacobian: Callable[[np.ndarray, tuple], np.ndarray] | None = None,
                 record: bool = False, limits: Limits | None = None) -> IKResult:
    """The gradient-descent IK of Appendix B, step for step, on floats.

    ::

        P = x_e(θ); EQM = mean((G - P)²)               # = ½eᵀe
        while EQM > ζ:
            e = G - P                                  # not wrapped (Appendix B)
            J = ∂x_e/∂θ  (2×3);  J2 = JᵀJ
            if det(J2) == 0: J2 = J2 + 1e-5·I           # guard="exact"
            θ = θ + η · inv(J2) · Jᵀ · e
            P = x_e(θ); EQM = mean((G - P)²)

    Parameters
    ----------
    arm : Arm
        The arm (its joint limits are checked on the result, not enforced).
    target : (float, float)
        ``G = (yaw_d, pitch_d)``, rad.
    base : (float, float, float)
        Base attitude (yaw, pitch, roll), rad.
    theta0 : sequence of 3 float
        Initial joints (Case I: zeros; Case II: the previous solution).
    eta, zeta : float
        Learning rate η and the EQM threshold ζ (the loop runs while EQM > ζ).
    max_iter : int
        Bound on the number of θ updates (the thesis had none).
    guard : {"exact", "always", "pinv"}
        ``"exact"``: Appendix B's ``det(JᵀJ) == 0`` test; ``"always"``: always
        ``JᵀJ + δI``; ``"pinv"``: the right pseudo-inverse ``Jᵀ(JJᵀ)⁻¹``.
    delta : float
        δ of the guard (1e-5 in Appendix B).
    jacobian : callable, optional
        ``jacobian(theta, base) -> 2×3``; default the analytic one (columns 2 and 3 bitwise
        equal, as with MATLAB's symbolic ``jacobian``). Pass another (e.g. finite
        differences) to see the guard decide by rounding.
    record : bool
        Keep θ and the pointing at every evaluation.
    limits : sequence of 3 (low, high), optional
        Joint limits to check; default ``arm.joint_limits``.

    Returns
    -------
    IKResult
        ``converged`` is False if the bound was hit, the iteration diverged, or θ left the
        joint limits; ``reason`` says which.
    """
    yd, pd = _as_target(target, "solve_thesis")
    R = _base_rot(*as_vec3(base, "base (yaw, pitch, roll)"))
    base_t = tuple(as_vec3(base, "base"))

    def point(th: Sequence[float]) -> tuple[float, float]:
        y, p, _ = _pointing(R, th[0], th[1] + th[2])
        return y, p

    if jacobian is None:
        def jac(th: Sequence[float]) -> np.ndarray | None:
            _, _, rho, j11, j12, j21, j22 = _pointing_jac(R, th[0], th[1] + th[2])
            return None if rho == 0.0 else np.array([[j11, j12, j12], [j21, j22, j22]])
    else:
        def jac(th: Sequence[float]) -> np.ndarray:
            return np.asarray(jacobian(np.array(th), base_t), dtype=float)

    return appendix_b_loop(point, jac, (yd, pd), theta0, eta, zeta, max_iter=max_iter,
                           guard=guard, delta=delta, record=record,
                           limits=_limits(arm, limits), method="thesis", who="solve_thesis")


def appendix_b_loop(point: Callable[[Sequence[float]], tuple[float, float]],
                    jac: Callable[[Sequence[float]], np.ndarray | None],
                    target: tuple[float, float], theta0: Vec3 = (0.0, 0.0, 0.0),
                    eta: float = ETA, zeta: float = ZETA, *, max_iter: int = 500,
                    guard: Literal["exact", "always", "pinv"] = "exact",
                    delta: float = THESIS_DELTA, record: bool = False,
                    limits: Limits = ((-math.pi / 2, math.pi / 2),) * 3, method: str = "thesis",
                    who: str = "appendix_b_loop") -> IKResult:
    """The loop of Appendix B, whatever evaluates the pointing and the Jacobian.

    One implementation serves :func:`solve_thesis` (float kernels) and
    :func:`thesis_lib.ik_sympy.solve_thesis_sympy` (sympy ``subs``), so the two differ only
    in how ``x_e(θ)`` and ``J(θ)`` are evaluated.

    Parameters
    ----------
    point : callable
        ``point(theta) -> (yaw_e, pitch_e)``, rad.
    jac : callable
        ``jac(theta) -> 2×3 array``, or ``None`` where the Jacobian is undefined (x axis
        vertical).
    target : (float, float)
        ``G = (yaw_d, pitch_d)``, rad (already validated).
    theta0, eta, zeta, max_iter, guard, delta, record
        As :func:`solve_thesis`.
    limits : three (low, high) pairs
        Joint limits checked (not enforced) on the result.
    method : str
        Label; the result's ``method`` is ``f"{method}(guard={guard})"``.
    who : str
        Name used in error messages.

    Returns
    -------
    IKResult
    """
    yd, pd = target
    t = list(as_vec3(theta0, "theta0"))
    if not (eta > 0 and math.isfinite(eta)):
        raise ValueError(f"{who}: eta must be a positive number, got {eta!r}")
    if not (zeta > 0 and math.isfinite(zeta)):
        raise ValueError(f"{who}: zeta must be a positive number, got {zeta!r}")
    if int(max_iter) != max_iter or max_iter < 0:
        raise ValueError(f"{who}: max_iter must be a non-negative integer, got {max_iter!r}")
    if guard not in ("exact", "always", "pinv"):
        raise ValueError(f"{who}: guard must be 'exact', 'always' or 'pinv', got {guard!r}")

    y, p = point(t)
    hist = [tuple(t)] if record else None
    phist = [(y, p)] if record else None
    ey, ep = yd - y, pd - p
    mse = (ey * ey + ep * ep) / 2.0                     # = mean((G - P).^2)
    it = skipped = 0
    reason = None
    while not mse <= zeta:                              # a NaN EQM enters, and is reported
        if not math.isfinite(mse):
            reason = (f"the pointing is not finite at θ = {tuple(t)} (x axis vertical?): "
                      "EQM cannot be evaluated")
            break
        if it >= max_iter:
            reason = f"max_iter = {max_iter} updates reached with EQM = {mse:.3g} > ζ = {zeta:g}"
            break
        J = jac(t)
        if J is None:
            reason = "end-effector x axis vertical: yaw_e and the Jacobian are undefined"
            break
        try:
            M, skip = _thesis_step(J, guard, delta)
            skipped += skip
        except np.linalg.LinAlgError as exc:
            reason = f"singular matrix in the pseudo-inverse ({exc}); use guard='always'"
            break
        step = M @ np.array([ey, ep])
        t = [t[0] + eta * step[0], t[1] + eta * step[1], t[2] + eta * step[2]]
        it += 1
        if not all(math.isfinite(v) for v in t):
            reason = "diverged: θ became non-finite"
            break
        y, p = point(t)
        if record:
            hist.append(tuple(t))
            phist.append((y, p))
        ey, ep = yd - y, pd - p
        mse = (ey * ey + ep * ep) / 2.0
    within = _within(t, limits) if all(math.isfinite(v) for v in t) else False
    if reason is None and not within:
        reason = ("EQM ≤ ζ reached but θ = "
                  f"{tuple(round(math.degrees(v), 2) for v in t)}° is outside the joint limits "
                  "(Appendix B does not clip)")
    return IKResult(theta=np.array(t), iterations=it, error=math.hypot(ey, ep),
                    converged=reason is None, reason=reason, mse=mse, e=(ey, ep),
                    method=f"{method}(guard={guard})", within_limits=within,
                    history=np.array(hist) if record else None,
                    pointing_history=np.array(phist) if record else None,
                    guard_skipped=skipped)


def guard_rounding_study(arm: Arm, n: int = 1000, seed: int = 2016,
                         jacobian: Callable | None = None, *,
                         theta_range: float = 1.5, base_range: float = 0.5) -> dict:
    """How often Appendix B's ``det(JᵀJ) == 0`` test fires, and what the step is when it doesn't.

    Draws ``n`` random configurations (θ uniform in ±``theta_range``, base in ±``base_range``
    rad), computes J (default: ``arm.pointing_jacobian``, whose columns 2 and 3 are bitwise
    equal), ``J2 = JᵀJ`` and ``det(J2)`` with LAPACK as numpy does, and compares the thesis
    step matrix ``inv(J2)·Jᵀ`` (guard applied only when det is exactly 0) with the right
    pseudo-inverse ``Jᵀ(JJᵀ)⁻¹``.

    Returns
    -------
    dict
        ``fired`` (fraction with det == 0 exactly), ``dets`` (the nonzero dets),
        ``step_err_fired`` / ``step_err_not_fired`` (max-abs difference of the step matrix
        from the pseudo-inverse, per configuration), ``inv_max_not_fired`` (largest
        ``|inv(J2)|`` entry when the guard did not fire).
    """
    rng = np.random.default_rng(seed)
    jac = arm.pointing_jacobian if jacobian is None else jacobian
    fired, dets, err_f, err_nf, inv_nf = 0, [], [], [], []
    for _ in range(int(n)):
        th = rng.uniform(-theta_range, theta_range, 3)
        b = tuple(rng.uniform(-base_range, base_range, 3))
        J = np.asarray(jac(th, b), dtype=float)
        J2 = J.T @ J
        det = np.linalg.det(J2)
        P = J.T @ np.linalg.inv(J @ J.T)
        if det == 0:
            fired += 1
            M = np.linalg.inv(J2 + THESIS_DELTA * np.eye(3)) @ J.T
            err_f.append(float(np.abs(M - P).max()))
        else:
            dets.append(float(det))
            Ji = np.linalg.inv(J2)
            inv_nf.append(float(np.abs(Ji).max()))
            err_nf.append(float(np.abs(Ji @ J.T - P).max()))
    return {"n": int(n), "fired": fired / n, "dets": np.array(dets),
            "step_err_fired": np.array(err_f), "step_err_not_fired": np.array(err_nf),
            "inv_max_not_fired": np.array(inv_nf)}


# ------------------------------------------------------------------ damped least squares
def solve_dls(arm: Arm, target: Target, base: Vec3 = (0.0, 0.0, 0.0),
              theta0: Vec3 = (0.0, 0.0, 0.0), *,
              tol: float = 1e-10, max_iter: int = 100, lam: float = 1e-2,
              limits: Limits | None = None, branch_switch: bool = True,
              record: bool = False) -> IKResult:
    """Levenberg–Marquardt damped least squares on the 2×3 pointing Jacobian.

    Each trial step is ``Δθ = Jᵀ(JJᵀ + λ²I)⁻¹ e`` with ``e`` the pointing error (yaw wrapped
    to [-π, π]). A joint on a limit whose step points outwards is frozen and the step
    recomputed over the other columns (active set); the result is clipped to the limits. A
    step that lowers ``‖e‖`` is kept and λ shrinks tenfold; otherwise λ grows tenfold and the
    step is retried. Because columns 2 and 3 of J are equal, every step changes θ2 and θ3
    equally (minimum-norm split) unless one of them is frozen.

    Parameters
    ----------
    arm : Arm
        Supplies the joint limits (default ±π/2).
    target : (float, float)
        ``(yaw_d, pitch_d)``, rad, with pitch in (-π/2, π/2).
    base : (float, float, float)
        Base attitude (yaw, pitch, roll), rad.
    theta0 : sequence of 3 float
        Initial joints; clipped to the limits first.
    tol : float
        Stop when ``‖e‖ ≤ tol`` (rad).
    max_iter : int
        Bound on the number of trial steps (accepted or rejected).
    lam : float
        Initial damping λ.
    limits : sequence of 3 (low, high), optional
        Override ``arm.joint_limits``.
    branch_switch : bool
        On a stall against the θ1 limit, jump once to the other branch with the same
        pointing (θ1 ∓ π, θ2 + θ3 → ±π − (θ2 + θ3), counted as one update) and go on: the
        (α, β) error alone cannot lead the arm over the vertical to targets behind it.
    record : bool
        Keep θ and the pointing after every accepted step.

    Returns
    -------
    IKResult
        ``iterations`` counts accepted updates. If it stops above ``tol`` (bound reached,
        stalled against a joint limit or in a local minimum, vertical singularity),
        ``converged`` is False and ``reason`` says which.
    """
    yd, pd = _as_target(target, "solve_dls")
    R = _base_rot(*as_vec3(base, "base (yaw, pitch, roll)"))
    (lo1, hi1), (lo2, hi2), (lo3, hi3) = _limits(arm, limits)
    t1, t2, t3 = as_vec3(theta0, "theta0")
    t1 = min(max(t1, lo1), hi1)
    t2 = min(max(t2, lo2), hi2)
    t3 = min(max(t3, lo3), hi3)
    lam2 = lam * lam
    y, p, rho, j11, j12, j21, j22 = _pointing_jac(R, t1, t2 + t3)
    ey, ep = math.remainder(yd - y, _TWO_PI), pd - p
    err2 = ey * ey + ep * ep
    tol2 = tol * tol
    hist = [(t1, t2, t3)] if record else None
    phist = [(y, p)] if record else None
    accepted = trials = slow = 0
    reason = None
    switched = False
    for _attempt in range(2):
        while err2 > tol2:
            if trials >= max_iter:
                reason = (f"max_iter = {max_iter} trial steps reached with ‖e‖ = "
                          f"{math.sqrt(err2):.3g} rad > tol = {tol:g}")
                break
            if rho == 0.0:
                reason = "end-effector x axis vertical: yaw_e and the Jacobian are undefined"
                break
            trials += 1
            # A = JJᵀ + λ²I (2×2) over the free columns; u = A⁻¹e; Δθ = Jᵀu. A joint sitting on
            # a limit with its step pointing outwards is frozen (active set) and the step is
            # recomputed without it, so the others keep moving at full length.
            w1 = w2 = w3 = 1.0
            for _ in range(3):
                a11 = w1 * j11 * j11 + (w2 + w3) * j12 * j12 + lam2
                a12 = w1 * j11 * j21 + (w2 + w3) * j12 * j22
                a22 = w1 * j21 * j21 + (w2 + w3) * j22 * j22 + lam2
                det = max(a11 * a22 - a12 * a12, lam2 * lam2)
                u1 = (a22 * ey - a12 * ep) / det
                u2 = (a11 * ep - a12 * ey) / det
                d1 = w1 * (j11 * u1 + j21 * u2)
                d23 = j12 * u1 + j22 * u2
                d2, d3 = w2 * d23, w3 * d23
                f1 = w1 and ((t1 <= lo1 and d1 < 0) or (t1 >= hi1 and d1 > 0))
                f2 = w2 and ((t2 <= lo2 and d2 < 0) or (t2 >= hi2 and d2 > 0))
                f3 = w3 and ((t3 <= lo3 and d3 < 0) or (t3 >= hi3 and d3 > 0))
                if not (f1 or f2 or f3):
                    break
                w1, w2, w3 = (0.0 if f1 else w1), (0.0 if f2 else w2), (0.0 if f3 else w3)
            if w1 == w2 == w3 == 0.0 or (d1 == 0.0 and d2 == 0.0 and d3 == 0.0):
                at = [i + 1 for i, w in enumerate((w1, w2, w3)) if w == 0.0]
                reason = (f"stalled at the limit of joint(s) {at} with ‖e‖ = {math.sqrt(err2):.3g} "
                          "rad: the error pushes every free joint outwards; the target is not "
                          "reachable from this start without crossing a joint limit")
                break
            n1 = min(max(t1 + d1, lo1), hi1)
            n2 = min(max(t2 + d2, lo2), hi2)
            n3 = min(max(t3 + d3, lo3), hi3)
            ny, np_, nrho, k11, k12, k21, k22 = _pointing_jac(R, n1, n2 + n3)
            ney, nep = math.remainder(yd - ny, _TWO_PI), pd - np_
            nerr2 = ney * ney + nep * nep
            if nerr2 < err2:
                gain = err2 - nerr2
                t1, t2, t3 = n1, n2, n3
                y, p, rho, j11, j12, j21, j22 = ny, np_, nrho, k11, k12, k21, k22
                ey, ep, err2 = ney, nep, nerr2
                accepted += 1
                lam2 = max(lam2 * 0.01, 1e-14)
                if record:
                    hist.append((t1, t2, t3))
                    phist.append((y, p))
                slow = slow + 1 if gain < 1e-9 * err2 else 0
                if slow >= 3 and err2 > tol2:
                    reason = (f"stalled with ‖e‖ = {math.sqrt(err2):.3g} rad: no progress (local "
                              "minimum of the pointing error within the joint limits)")
                    break
            else:
                lam2 *= 100.0
                if lam2 > 1e12:
                    at = [i + 1 for i, (t, (lo, hi)) in
                          enumerate(zip((t1, t2, t3), ((lo1, hi1), (lo2, hi2), (lo3, hi3))))
                          if t <= lo + 1e-12 or t >= hi - 1e-12]
                    where = f" at the limit of joint(s) {at}" if at else " (local minimum)"
                    reason = (f"stalled{where} with ‖e‖ = {math.sqrt(err2):.3g} rad: the target "
                              "is not reachable from this start without crossing a joint limit")
                    break
        if reason is None or not reason.startswith("stalled") or switched or not branch_switch:
            break
        # Over-the-top branch: the same pointing with θ1 ∓ π and θ2+θ3 → ±π − (θ2+θ3). From
        # a stall on the θ1 limit this is inside the limits, and the target may be reachable
        # from there (the (α, β) error cannot lead through the vertical by itself).
        m1 = t1 - math.copysign(math.pi, t1)
        t23 = t2 + t3
        sp = _split(math.copysign(math.pi, t23) - t23, lo2, hi2, lo3, hi3)
        if not lo1 - 1e-12 <= m1 <= hi1 + 1e-12 or sp is None:
            break
        switched = True
        reason = None
        slow = 0
        lam2 = lam * lam
        t1, t2, t3 = min(max(m1, lo1), hi1), sp[0], sp[1]
        accepted += 1
        y, p, rho, j11, j12, j21, j22 = _pointing_jac(R, t1, t2 + t3)
        ey, ep = math.remainder(yd - y, _TWO_PI), pd - p
        err2 = ey * ey + ep * ep
        if record:
            hist.append((t1, t2, t3))
            phist.append((y, p))
    if reason is None and err2 > tol2:
        reason = "did not reach tol"
    return IKResult(theta=np.array([t1, t2, t3]), iterations=accepted,
                    error=math.sqrt(err2), converged=reason is None, reason=reason,
                    mse=err2 / 2.0, e=(ey, ep), method="dls", within_limits=True,
                    history=np.array(hist) if record else None,
                    pointing_history=np.array(phist) if record else None)


# ------------------------------------------------------------------ closed form
def _split(t23: float, lo2: float, hi2: float, lo3: float, hi3: float):
    """θ2 + θ3 = t23 with both inside their limits, θ2 as close to θ3 as possible; or None."""
    a = max(lo2, t23 - hi3)
    b = min(hi2, t23 - lo3)
    if a > b + 1e-12:
        return None
    t2 = min(max(0.5 * t23, a), b)
    return t2, min(max(t23 - t2, lo3), hi3)          # rounding never leaves the limits


def solve_closed_form(arm: Arm, target: Target, base: Vec3 = (0.0, 0.0, 0.0),
                      theta0: Vec3 | None = None, *, limits: Limits | None = None,
                      on_unreachable: Literal["flag", "raise"] = "flag") -> IKResult:
    """The pointing solved exactly, with the minimum-norm split θ2 = θ3.

    The desired world direction is ``d = Rz(yaw_d)Ry(pitch_d)·x̂ = [Cψ·Cβ, Sψ·Cβ, -Sβ]``; in the
    arm frame ``u = R_bᵀ d``, and ``u = [C23·C1, C23·S1, S23]`` (Eq 2.10) gives two branches:

    * ``θ1 = atan2(u_y, u_x)``, ``θ23 = atan2(u_z, +hypot(u_x, u_y))`` (arm facing the target),
    * ``θ1 = atan2(-u_y, -u_x)``, ``θ23 = atan2(u_z, -hypot(u_x, u_y))`` (reaching over the top),

    each with θ1 + 2πk. Candidates whose θ1 and split ``θ2 = θ3 = θ23/2`` (or the nearest
    split inside the limits) respect the joint limits are kept; the one nearest ``theta0``
    (or, without ``theta0``, the first branch) is returned. With the ±90° limits every
    direction is reachable.

    Parameters
    ----------
    arm : Arm
        Supplies the joint limits.
    target : (float, float)
        ``(yaw_d, pitch_d)``, rad.
    base : (float, float, float)
        Base attitude (yaw, pitch, roll), rad.
    theta0 : sequence of 3 float, optional
        Prefer the solution nearest to it (Case II continuity).
    limits : optional
        Override ``arm.joint_limits``.
    on_unreachable : {"flag", "raise"}
        No solution inside the limits: return a result with ``converged=False`` and a reason
        (θ = of both branches clipped to the limits, the one whose pointing is closest to
        the target), or raise :class:`UnreachableTargetError`.

    Returns
    -------
    IKResult
        ``iterations = 0``; ``error`` is measured by forward kinematics.
    """
    yd, pd = _as_target(target, "solve_closed_form")
    if on_unreachable not in ("flag", "raise"):
        raise ValueError(f"on_unreachable must be 'flag' or 'raise', got {on_unreachable!r}")
    yaw_b, pitch_b, roll_b = as_vec3(base, "base (yaw, pitch, roll)")
    R = _base_rot(yaw_b, pitch_b, roll_b)
    (lo1, hi1), (lo2, hi2), (lo3, hi3) = _limits(arm, limits)
    cp = math.cos(pd)
    dx, dy, dz = math.cos(yd) * cp, math.sin(yd) * cp, -math.sin(pd)
    ux = R[0] * dx + R[3] * dy + R[6] * dz          # u = Rᵀ d
    uy = R[1] * dx + R[4] * dy + R[7] * dz
    uz = R[2] * dx + R[5] * dy + R[8] * dz
    h = math.hypot(ux, uy)
    if h < _RHO_MIN:                                 # along the arm's z0: θ1 is free
        t0 = 0.0 if theta0 is None else float(as_vec3(theta0, "theta0")[0])
        branches = [(min(max(t0, lo1), hi1), math.copysign(math.pi / 2, uz))]
    else:
        branches = [(math.atan2(uy, ux), math.atan2(uz, h)),
                    (math.atan2(-uy, -ux), math.atan2(uz, -h))]
    ref = None if theta0 is None else as_vec3(theta0, "theta0")
    best = None
    best_cost = math.inf
    for b1, b23 in branches:
        sp = _split(b23, lo2, hi2, lo3, hi3)
        if sp is None:
            continue
        for c1 in (b1, b1 - _TWO_PI, b1 + _TWO_PI):
            if not lo1 - 1e-12 <= c1 <= hi1 + 1e-12:
                continue
            if ref is None:
                best = (min(max(c1, lo1), hi1), sp[0], sp[1])     # 1e-12 slack → exact limit
                break
            cost = (c1 - ref[0]) ** 2 + (sp[0] - ref[1]) ** 2 + (sp[1] - ref[2]) ** 2
            if cost < best_cost:
                best, best_cost = (min(max(c1, lo1), hi1), sp[0], sp[1]), cost
        if best is not None and ref is None:
            break
    reason = None
    if best is None:
        msg = (f"solve_closed_form: target (yaw_e, pitch_e) = ({yd:.4g}, {pd:.4g}) rad at "
               f"base (yaw, pitch, roll) = ({yaw_b:.4g}, {pitch_b:.4g}, {roll_b:.4g}) rad needs "
               f"θ1 = {math.degrees(branches[0][0]):.1f}° / θ2+θ3 = "
               f"{math.degrees(branches[0][1]):.1f}° (or the other branch): unreachable "
               "within the joint limits")
        if on_unreachable == "raise":
            raise UnreachableTargetError(msg)
        # flagged result: of the candidates clipped to the limits, the one pointing closest
        best_err = math.inf
        for b1, b23 in branches:
            t23 = min(max(b23, lo2 + lo3), hi2 + hi3)
            s2, s3 = _split(t23, lo2, hi2, lo3, hi3)
            for c1 in (b1, b1 - _TWO_PI, b1 + _TWO_PI):
                cand = (min(max(c1, lo1), hi1), s2, s3)
                y, p, _ = _pointing(R, cand[0], s2 + s3)
                e2 = math.remainder(yd - y, _TWO_PI) ** 2 + (pd - p) ** 2
                if e2 < best_err:
                    theta, best_err = cand, e2
        reason = ("unreachable within the joint limits; θ = the candidate clipped to the "
                  "limits that points closest")
    else:
        theta = best
    y, p, _ = _pointing(R, theta[0], theta[1] + theta[2])
    ey, ep = math.remainder(yd - y, _TWO_PI), pd - p
    err = math.hypot(ey, ep)
    if reason is None and err > 1e-8:
        reason = f"closed form residual {err:.3g} rad (numerical trouble near a singularity)"
    return IKResult(theta=np.array(theta), iterations=0, error=err, converged=reason is None,
                    reason=reason, mse=(ey * ey + ep * ep) / 2.0, e=(ey, ep),
                    method="closed_form", within_limits=True)


def solve_thesis_sympy(arm: Arm, target: Target, base: Vec3 = (0.0, 0.0, 0.0),
                       theta0: Vec3 = (0.0, 0.0, 0.0),
                       eta: float = ETA, zeta: float = ZETA, **kwargs) -> IKResult:
    """Appendix B the way it ran: sympy expressions evaluated with ``subs`` inside the loop.

    See :func:`thesis_lib.ik_sympy.solve_thesis_sympy` (imported lazily: sympy is slow to
    import and to build the model).
    """
    from .ik_sympy import solve_thesis_sympy as _impl

    return _impl(arm, target, base, theta0, eta, zeta, **kwargs)


# ------------------------------------------------------------------ Case II (Appendix B)
def case2_base_trajectory(k_max: int = 70, amplitude: float = 0.5
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The base oscillation of Appendix B, Case II.

    For ``k = 0 … k_max``: ``yaw = A·sin(kπ/10)`` for 0 ≤ k ≤ 20, ``pitch = A·sin(kπ/10)``
    for 20 ≤ k ≤ 40, ``roll = A·sin(kπ/10)`` for 40 ≤ k ≤ 60, zero otherwise (the ranges
    overlap at k = 20, 40, 60, where sin(kπ/10) ≈ 1e-16, exactly as the MATLAB ``if``s do).

    Returns
    -------
    k, yaw, pitch, roll : numpy.ndarray
        Step index and base angles (rad), each of length ``k_max + 1``.
    """
    if int(k_max) != k_max or k_max < 0:
        raise ValueError(f"k_max must be a non-negative integer, got {k_max!r}")
    k = np.arange(int(k_max) + 1)
    s = amplitude * np.sin(k * np.pi / 10)
    yaw = np.where(k <= 20, s, 0.0)
    pitch = np.where((k >= 20) & (k <= 40), s, 0.0)
    roll = np.where((k >= 40) & (k <= 60), s, 0.0)
    return k, yaw, pitch, roll


@dataclass
class Case2Run:
    """One pass of a solver over the Case II trajectory (arrays indexed by step k).

    Attributes
    ----------
    k : numpy.ndarray
        Step index.
    base : numpy.ndarray
        (N, 3) base attitude (yaw, pitch, roll), rad.
    theta : numpy.ndarray
        (N, 3) joint angles after the solve at each step.
    pointing : numpy.ndarray
        (N, 2) end-effector (yaw_e, pitch_e) by forward kinematics (``Arm.pointing``).
    error : numpy.ndarray
        (N,) ``‖x_d - x_e‖`` (yaw wrapped) by forward kinematics.
    mse : numpy.ndarray
        (N,) ``½eᵀe`` as the solver reported it.
    iterations : numpy.ndarray
        (N,) θ updates per step.
    seconds : numpy.ndarray
        (N,) wall-clock time of each solve (``time.perf_counter``).
    converged : numpy.ndarray
        (N,) bool.
    reasons : list of str or None
    method : str
    guard_skipped : numpy.ndarray
        (N,) updates per step where Appendix B's ``det == 0`` guard did not fire.
    """

    k: np.ndarray
    base: np.ndarray
    theta: np.ndarray
    pointing: np.ndarray
    error: np.ndarray
    mse: np.ndarray
    iterations: np.ndarray
    seconds: np.ndarray
    converged: np.ndarray
    reasons: list = field(default_factory=list)
    method: str = ""
    guard_skipped: np.ndarray | None = None


def run_case2(arm: Arm, solver: Callable[..., IKResult], target: Target = CASE_I_GOAL,
              theta0: Vec3 = (0.0, 0.0, 0.0), *, k_max: int = 70, n_steps: int | None = None,
              **solver_kwargs) -> Case2Run:
    """Run ``solver`` over the Case II base trajectory, restarting from the previous θ.

    Parameters
    ----------
    arm : Arm
    solver : callable
        ``solver(arm, target, base, theta0=..., **solver_kwargs) -> IKResult`` — any of
        :func:`solve_thesis`, :func:`solve_dls`, :func:`solve_closed_form`,
        :func:`solve_thesis_sympy`.
    target : (float, float)
        Goal (Appendix B: (π/6, -π/6)).
    theta0 : sequence of 3 float
        Joints at k = 0 (Appendix B: zeros).
    k_max : int
        Last step of the trajectory (Appendix B: 70).
    n_steps : int, optional
        Run only the first ``n_steps`` steps (the η/ζ study of §5.1.3 uses 60).
    **solver_kwargs
        Passed on (``eta=``, ``zeta=``, ``max_iter=`` …).

    Returns
    -------
    Case2Run
    """
    k, yaw, pitch, roll = case2_base_trajectory(k_max)
    if n_steps is not None:
        if int(n_steps) != n_steps or not 0 < n_steps <= len(k):
            raise ValueError(f"n_steps must be an integer in 1..{len(k)}, got {n_steps!r}")
        k, yaw, pitch, roll = k[:n_steps], yaw[:n_steps], pitch[:n_steps], roll[:n_steps]
    n = len(k)
    base = np.column_stack([yaw, pitch, roll])
    theta = np.empty((n, 3))
    pointing = np.empty((n, 2))
    error = np.empty(n)
    mse = np.empty(n)
    iters = np.empty(n, dtype=int)
    secs = np.empty(n)
    conv = np.empty(n, dtype=bool)
    skipped = np.zeros(n, dtype=int)
    reasons = []
    th = np.asarray(as_vec3(theta0, "theta0"), dtype=float)
    method = getattr(solver, "__name__", str(solver))
    for i in range(n):
        b = (float(base[i, 0]), float(base[i, 1]), float(base[i, 2]))
        t0 = time.perf_counter()
        res = solver(arm, target, b, theta0=th, **solver_kwargs)
        secs[i] = time.perf_counter() - t0
        th = res.theta
        theta[i] = th
        pointing[i] = arm.pointing(th, b)
        ey = wrap_angle(target[0] - pointing[i, 0])
        error[i] = math.hypot(ey, target[1] - pointing[i, 1])
        mse[i] = res.mse
        iters[i] = res.iterations
        conv[i] = res.converged
        skipped[i] = res.guard_skipped
        reasons.append(res.reason)
        method = res.method or method
    return Case2Run(k=k, base=base, theta=theta, pointing=pointing, error=error, mse=mse,
                    iterations=iters, seconds=secs, converged=conv, reasons=reasons,
                    method=method, guard_skipped=skipped)


ETA_ZETA_STEPS = 60
"""Steps of the Case II trajectory in the η/ζ study of §5.1.3 (Figures 25, 26: "60 iterações")."""


def eta_zeta_study(arm: Arm | None = None, eta: float = ETA, zeta: float = ZETA, *,
                   n_steps: int = ETA_ZETA_STEPS, sympy: bool = True) -> dict[str, Case2Run]:
    """The time/error study of §5.1.3: every method over the first ``n_steps`` of Case II.

    Each step of each run is timed with the wall clock (``Case2Run.seconds``). The thesis
    method runs twice, the way the thesis ran it (sympy ``subs`` of the pointing, the Jacobian
    and the four plot expressions at every iteration, :func:`solve_thesis_sympy`) and on
    floats (:func:`solve_thesis`), both with ``eta``/``zeta``; DLS and the closed form do not
    depend on η, ζ.

    Parameters
    ----------
    arm : Arm, optional
        Default ``Arm()``.
    eta, zeta : float
        Learning rate and EQM threshold (0.4 / 5e-4 for Figure 25, 0.85 / 8e-4 for Figure 26).
    n_steps : int
        Steps of the Case II trajectory (60 in the thesis).
    sympy : bool
        Include the sympy run (about 0.1–0.2 s per step here).

    Returns
    -------
    dict of str to Case2Run
        Keys ``"thesis, sympy subs (as ran)"`` (if ``sympy``), ``"thesis, floats"``,
        ``"DLS"``, ``"closed form"``.
    """
    arm = Arm() if arm is None else arm
    runs: dict[str, Case2Run] = {}
    if sympy:
        from .ik_sympy import clear_sympy_cache

        clear_sympy_cache()        # no head start from an earlier run over the same trajectory
        runs["thesis, sympy subs (as ran)"] = run_case2(arm, solve_thesis_sympy, n_steps=n_steps,
                                                        eta=eta, zeta=zeta)
    runs["thesis, floats"] = run_case2(arm, solve_thesis, n_steps=n_steps, eta=eta, zeta=zeta)
    runs["DLS"] = run_case2(arm, solve_dls, n_steps=n_steps)
    runs["closed form"] = run_case2(arm, solve_closed_form, n_steps=n_steps)
    return runs


# ------------------------------------------------------------------ Table 6 (§5.4)
TABLE6_TARGET_DEG = (0.0, 60.0)
"""Table 6 goal as §5.4 states it: Yaw_e = 0°, Pitch_e = 60°."""


def load_table6(path: str | os.PathLike | None = None) -> dict[str, np.ndarray]:
    """Read ``data/thesis_table6.csv`` (degrees, as printed): pose, base angles, joints.

    Returns
    -------
    dict
        ``pose`` (int), ``roll_b``, ``pitch_b``, ``yaw_b``, ``theta1``, ``theta2``,
        ``theta3`` — numpy arrays in **degrees**, as the table prints them.

    Raises
    ------
    ValueError
        Naming the file, line and column of a missing or non-numeric field.
    """
    from .paths import DATA

    path = DATA / "thesis_table6.csv" if path is None else path
    cols = ("pose", "roll_b", "pitch_b", "yaw_b", "theta1", "theta2", "theta3")
    out: dict[str, list] = {c: [] for c in cols}
    with open(path, newline="", encoding="utf-8") as fh:
        lines = [(i + 1, ln) for i, ln in enumerate(fh) if ln.strip() and not ln.startswith("#")]
    reader = csv.reader(ln for _, ln in lines)
    header = next(reader, None)
    if header is None or tuple(h.strip() for h in header) != cols:
        raise ValueError(f"{path}: header must be {','.join(cols)}, got {header}")
    for (lineno, _), row in zip(lines[1:], reader):
        if len(row) != len(cols):
            raise ValueError(f"{path}:{lineno}: expected {len(cols)} fields, got {len(row)}")
        for c, v in zip(cols, row):
            try:
                out[c].append(int(v) if c == "pose" else float(v))
            except ValueError:
                raise ValueError(f"{path}:{lineno}: column {c!r} is not a number: {v!r}") from None
    return {c: np.array(v) for c, v in out.items()}


@dataclass(frozen=True)
class Table6Convention:
    """How Table 6's printed numbers map onto the model's inputs and outputs.

    Attributes
    ----------
    base_order : tuple of str
        Which printed column feeds (yaw, pitch, roll) of ``R_zyx``, e.g.
        ``("yaw_b", "pitch_b", "roll_b")``.
    base_sign : tuple of int
        Sign applied to each of those.
    joint_sign : tuple of int
        Sign applied to (θ1, θ2, θ3).
    pitch_sign : int
        ``Pitch_e`` printed = ``pitch_sign × β`` of Eq 2.7 (−1: the table reports elevation).
    """

    base_order: tuple[str, str, str] = ("yaw_b", "pitch_b", "roll_b")
    base_sign: tuple[int, int, int] = (1, 1, 1)
    joint_sign: tuple[int, int, int] = (1, 1, 1)
    pitch_sign: int = 1

    def pose(self, table: dict[str, np.ndarray], i: int
             ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Row ``i`` of the table read under this convention, degrees → rad at this edge.

        Returns
        -------
        theta, base : tuple of float
            Joints (θ1, θ2, θ3) and base attitude (yaw, pitch, roll) in radians, ready for
            :meth:`thesis_lib.kinematics.Arm.pointing`.
        """
        base = tuple(math.radians(s * table[c][i]) for c, s in zip(self.base_order, self.base_sign))
        theta = tuple(math.radians(s * table[f"theta{j + 1}"][i])
                      for j, s in enumerate(self.joint_sign))
        return theta, base

    def describe(self) -> str:
        """One-line human description."""
        b = ", ".join(f"{'-' if s < 0 else ''}{c}" for c, s in zip(self.base_order, self.base_sign))
        j = ", ".join(f"{'-' if s < 0 else ''}θ{i + 1}" for i, s in enumerate(self.joint_sign))
        return (f"(yaw, pitch, roll) = ({b}); joints = ({j}); "
                f"Pitch_e = {'-' if self.pitch_sign < 0 else ''}β")


def table6_pointing(table: dict[str, np.ndarray] | None = None,
                    convention: Table6Convention = Table6Convention(),
                    arm: Arm | None = None) -> np.ndarray:
    """End-effector (Yaw_e, Pitch_e) in degrees of each Table 6 pose by forward kinematics.

    Base angles and joints are read under ``convention`` (degrees → rad at this edge),
    pushed through ``Arm.pointing`` (Eq 4.1 + Eq 2.7), and Pitch_e is reported as
    ``pitch_sign × β``.

    Returns
    -------
    numpy.ndarray
        (n_poses, 2): Yaw_e, Pitch_e in degrees.
    """
    tab = load_table6() if table is None else table
    arm = Arm() if arm is None else arm
    out = []
    for i in range(len(tab["pose"])):
        th, base = convention.pose(tab, i)
        y, p = arm.pointing(th, base)
        out.append((math.degrees(y), convention.pitch_sign * math.degrees(p)))
    return np.array(out)


def table6_convention_search(table: dict[str, np.ndarray] | None = None,
                             target_deg: tuple[float, float] = TABLE6_TARGET_DEG
                             ) -> list[tuple[float, Table6Convention, np.ndarray]]:
    """Try every plausible reading of Table 6 and rank them by RMS residual to the target.

    The readings: the three base columns assigned to (yaw, pitch, roll) in any order (6),
    each with either sign (8), θ1 and the pair (θ2, θ3) with either sign (4), and Pitch_e
    reported as +β or −β (2): 384 conventions.

    Returns
    -------
    list of (rms_deg, Table6Convention, residuals)
        Sorted by RMS; residuals are (n_poses, 2) computed − target, (Yaw_e, Pitch_e), in
        degrees, yaw wrapped to ±180°.
    """
    tab = load_table6() if table is None else table
    tgt = np.array(target_deg, dtype=float)
    arm = Arm()
    ranked = []
    for order in itertools.permutations(("yaw_b", "pitch_b", "roll_b")):
        for bsign in itertools.product((1, -1), repeat=3):
            for j1, j23 in itertools.product((1, -1), repeat=2):
                for psign in (1, -1):
                    conv = Table6Convention(order, bsign, (j1, j23, j23), psign)
                    res = table6_pointing(tab, conv, arm) - tgt
                    res[:, 0] = (res[:, 0] + 180.0) % 360.0 - 180.0
                    ranked.append((float(np.sqrt(np.mean(res ** 2))), conv, res))
    ranked.sort(key=lambda r: r[0])
    return ranked
