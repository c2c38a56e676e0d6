"""The pointing solved exactly, with the minimum-norm split θ2 = θ3 (beyond the thesis).

The x axis in the arm frame is ``u = [C23·C1, C23·S1, S23]`` (Eq 2.10), so
``θ1 = atan2(u_y, u_x)``, ``θ2 + θ3 = atan2(u_z, ±hypot(u_x, u_y))``, split as θ2 = θ3 (the
minimum-norm split, which is also what the pseudo-inverse iteration keeps from θ = 0).

Firmware: `ik_closed.cpp`
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np

from thesis_lib.core.angles import TWO_PI, wrap_angle_scalar
from thesis_lib.arm.kinematics import VERTICAL_TOL, Arm, Vec3, as_vec3, base_rotation, pointing_kernel
from thesis_lib.arm.ik.common import IKResult, Limits, Target, UnreachableTargetError, as_target, resolve_limits, split_t23

__all__ = ["solve_closed_form"]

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
        Base attitude (roll, pitch, yaw), rad.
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
    yd, pd = as_target(target, "solve_closed_form")
    if on_unreachable not in ("flag", "raise"):
        raise ValueError(f"on_unreachable must be 'flag' or 'raise', got {on_unreachable!r}")
    roll_b, pitch_b, yaw_b = as_vec3(base, "base (roll, pitch, yaw)")
    R = base_rotation((roll_b, pitch_b, yaw_b))
    (lo1, hi1), (lo2, hi2), (lo3, hi3) = resolve_limits(arm, limits)
    cp = math.cos(pd)
    dx, dy, dz = math.cos(yd) * cp, math.sin(yd) * cp, -math.sin(pd)
    ux = R[0] * dx + R[3] * dy + R[6] * dz          # u = Rᵀ d
    uy = R[1] * dx + R[4] * dy + R[7] * dz
    uz = R[2] * dx + R[5] * dy + R[8] * dz
    h = math.hypot(ux, uy)
    if h < VERTICAL_TOL:                                 # along the arm's z0: θ1 is free
        t0 = 0.0 if theta0 is None else float(as_vec3(theta0, "theta0")[0])
        branches = [(min(max(t0, lo1), hi1), math.copysign(math.pi / 2, uz))]
    else:
        branches = [(math.atan2(uy, ux), math.atan2(uz, h)),
                    (math.atan2(-uy, -ux), math.atan2(uz, -h))]
    ref = None if theta0 is None else as_vec3(theta0, "theta0")
    best = None
    best_cost = math.inf
    for b1, b23 in branches:
        sp = split_t23(b23, lo2, hi2, lo3, hi3)
        if sp is None:
            continue
        for c1 in (b1, b1 - TWO_PI, b1 + TWO_PI):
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
               f"base (roll, pitch, yaw) = ({roll_b:.4g}, {pitch_b:.4g}, {yaw_b:.4g}) rad needs "
               f"θ1 = {math.degrees(branches[0][0]):.1f}° / θ2+θ3 = "
               f"{math.degrees(branches[0][1]):.1f}° (or the other branch): unreachable "
               "within the joint limits")
        if on_unreachable == "raise":
            raise UnreachableTargetError(msg)
        # flagged result: of the candidates clipped to the limits, the one pointing closest
        best_err = math.inf
        for b1, b23 in branches:
            t23 = min(max(b23, lo2 + lo3), hi2 + hi3)
            s2, s3 = split_t23(t23, lo2, hi2, lo3, hi3)
            for c1 in (b1, b1 - TWO_PI, b1 + TWO_PI):
                cand = (min(max(c1, lo1), hi1), s2, s3)
                y, p, _ = pointing_kernel(R, cand[0], s2 + s3)
                e2 = wrap_angle_scalar(yd - y) ** 2 + (pd - p) ** 2
                if e2 < best_err:
                    theta, best_err = cand, e2
        reason = ("unreachable within the joint limits; θ = the candidate clipped to the "
                  "limits that points closest")
    else:
        theta = best
    y, p, _ = pointing_kernel(R, theta[0], theta[1] + theta[2])
    ey, ep = wrap_angle_scalar(yd - y), pd - p
    err = math.hypot(ey, ep)
    if reason is None and err > 1e-8:
        reason = f"closed form residual {err:.3g} rad (numerical trouble near a singularity)"
    return IKResult(theta=np.array(theta), iterations=0, error=err, converged=reason is None,
                    reason=reason, mse=(ey * ey + ep * ep) / 2.0, e=(ey, ep),
                    method="closed_form", within_limits=True)

