"""The thesis's IK solver: Appendix B's loop, step for step, on floats (§2.5.2, §5.1).

``e = x_d - x_e`` (not wrapped), ``EQM = mean(e²)`` (= ½eᵀe, Eq 2.14), loop ``while EQM > ζ``:
``J2 = JᵀJ``; ``if det(J2) == 0: J2 += 1e-5 I``; ``θ ← θ + η·inv(J2)·Jᵀ·e`` (Eq 2.19–2.20).
:func:`appendix_b_loop` is the one implementation of that loop, shared by
:func:`solve_thesis` (float kernels) and :func:`thesis_lib.arm.ik.sympy_loop.solve_thesis_sympy`
(sympy ``subs``). Why ``JᵀJ`` is singular and what ``guard`` does: :mod:`thesis_lib.arm.ik`.
"""
from __future__ import annotations

import math
from typing import Callable, Literal, Sequence

import numpy as np

from thesis_lib.arm.kinematics import Arm, Vec3, as_vec3, base_rotation, pointing_jacobian_kernel, pointing_kernel
from thesis_lib.arm.ik.common import IKResult, Limits, Target, as_target, resolve_limits, within_limits

__all__ = ["CASE_I_GOAL", "CASE_I_GOAL_TEXT", "ETA", "ZETA", "ETA_TUNED", "ZETA_TUNED",
           "THESIS_DELTA", "thesis_step_matrix", "solve_thesis", "appendix_b_loop"]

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


def thesis_step_matrix(J: np.ndarray, guard: str, delta: float) -> np.ndarray:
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
        Base attitude (roll, pitch, yaw), rad.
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
    yd, pd = as_target(target, "solve_thesis")
    R = base_rotation(base)
    base_t = tuple(as_vec3(base, "base"))

    def point(th: Sequence[float]) -> tuple[float, float]:
        y, p, _ = pointing_kernel(R, th[0], th[1] + th[2])
        return y, p

    if jacobian is None:
        def jac(th: Sequence[float]) -> np.ndarray | None:
            _, _, rho, j11, j12, j21, j22 = pointing_jacobian_kernel(R, th[0], th[1] + th[2])
            return None if rho == 0.0 else np.array([[j11, j12, j12], [j21, j22, j22]])
    else:
        def jac(th: Sequence[float]) -> np.ndarray:
            return np.asarray(jacobian(np.array(th), base_t), dtype=float)

    return appendix_b_loop(point, jac, (yd, pd), theta0, eta, zeta, max_iter=max_iter,
                           guard=guard, delta=delta, record=record,
                           limits=resolve_limits(arm, limits), method="thesis", who="solve_thesis")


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
    :func:`thesis_lib.arm.ik.sympy_loop.solve_thesis_sympy` (sympy ``subs``), so the two differ only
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
    if isinstance(max_iter, bool) or not math.isfinite(max_iter) or int(max_iter) != max_iter \
            or max_iter < 0:
        raise ValueError(f"{who}: max_iter must be a non-negative integer, got {max_iter!r}")
    if not (delta >= 0 and math.isfinite(delta)):
        raise ValueError(f"{who}: delta must be a finite number >= 0, got {delta!r}")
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
    within = within_limits(t, limits) if all(math.isfinite(v) for v in t) else False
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

