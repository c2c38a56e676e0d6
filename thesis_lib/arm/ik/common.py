"""What every IK solver shares: the result type, input checks, the pointing error (§2.5).

A *target* is ``x_d = (yaw_d, pitch_d)`` in radians (Eq 2.22); a *base* is the base attitude
``(roll, pitch, yaw)`` in radians (the package's one order, :mod:`thesis_lib.core.angles`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from thesis_lib.core.angles import wrap_angle_scalar
from thesis_lib.arm.kinematics import Arm, Vec3, as_vec3, base_rotation, pointing_kernel

__all__ = ["IKResult", "UnreachableTargetError", "Target", "Limits", "as_target",
           "resolve_limits", "within_limits", "pointing_error", "split_t23"]


Target = Sequence[float]
"""A pointing target ``(yaw_e, pitch_e)`` in radians (x_d of Eq 2.22)."""
Limits = Sequence[Sequence[float]]
"""Joint limits: three ``(low, high)`` pairs in radians."""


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



def as_target(target: Target, who: str) -> tuple[float, float]:
    """``target`` as two floats ``(yaw_d, pitch_d)``; ``ValueError`` naming ``who`` if it is not
    two finite numbers with the pitch inside (−π/2, π/2)."""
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


def resolve_limits(arm: Arm, limits: Limits | None) -> tuple[tuple[float, float], ...]:
    """Three ``(low, high)`` joint limits in rad: ``limits``, or ``arm.joint_limits`` if None."""
    lims = arm.joint_limits if limits is None else limits
    try:
        out = tuple((float(lo), float(hi)) for lo, hi in lims)
    except (TypeError, ValueError):
        raise ValueError(f"limits must be three (low, high) pairs in rad, got {lims!r}") from None
    if len(out) != 3 or any(not lo < hi for lo, hi in out):
        raise ValueError(f"limits must be three (low, high) pairs with low < high, got {lims!r}")
    return out


def within_limits(theta: Sequence[float], lims, tol: float = 1e-12) -> bool:
    """Every θ inside its ``(low, high)`` pair, with a slack of ``tol`` rad."""
    return all(lo - tol <= t <= hi + tol for t, (lo, hi) in zip(theta, lims))



def pointing_error(arm: Arm, theta: Vec3, target: Target, base: Vec3 = (0.0, 0.0, 0.0), *,
                   wrap: bool = True) -> tuple[float, float]:
    """``e = x_d - x_e`` (Eq 2.22) at ``theta`` on ``base`` (roll, pitch, yaw), by forward
    kinematics; yaw wrapped to (−π, π] by default."""
    yd, pd = as_target(target, "pointing_error")
    t1, t2, t3 = as_vec3(theta, "theta")
    y, p, _ = pointing_kernel(base_rotation(base), t1, t2 + t3)
    ey = yd - y
    return (wrap_angle_scalar(ey) if wrap else ey), pd - p



def split_t23(t23: float, lo2: float, hi2: float, lo3: float, hi3: float):
    """θ2 + θ3 = t23 with both inside their limits, θ2 as close to θ3 as possible; or None."""
    a = max(lo2, t23 - hi3)
    b = min(hi2, t23 - lo3)
    if a > b + 1e-12:
        return None
    t2 = min(max(0.5 * t23, a), b)
    return t2, min(max(t23 - t2, lo3), hi3)          # rounding never leaves the limits

