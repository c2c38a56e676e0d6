"""Damped least squares (Levenberg–Marquardt) on the 2×3 pointing Jacobian, joint limits held.

Beyond the thesis: the right pseudo-inverse ``Δθ = Jᵀ(JJᵀ + λ²I)⁻¹e`` with adaptive λ, yaw error
wrapped to (−π, π], joints kept inside their limits (active set). Converges to 1e-10 rad in a
handful of steps; being local, it may stall (and says so) on targets that need the arm to pass
over the vertical, where it switches once to the over-the-top branch.
"""
from __future__ import annotations

import math

import numpy as np

from thesis_lib.core.angles import wrap_angle_scalar
from thesis_lib.arm.kinematics import Arm, Vec3, as_vec3, base_rotation, pointing_jacobian_kernel
from thesis_lib.arm.ik.common import IKResult, Limits, Target, as_target, resolve_limits, split_t23

__all__ = ["solve_dls"]

def solve_dls(arm: Arm, target: Target, base: Vec3 = (0.0, 0.0, 0.0),
              theta0: Vec3 = (0.0, 0.0, 0.0), *,
              tol: float = 1e-10, max_iter: int = 100, lam: float = 1e-2,
              limits: Limits | None = None, branch_switch: bool = True,
              record: bool = False) -> IKResult:
    """Levenberg–Marquardt damped least squares on the 2×3 pointing Jacobian.

    Each trial step is ``Δθ = Jᵀ(JJᵀ + λ²I)⁻¹ e`` with ``e`` the pointing error (yaw wrapped
    to (−π, π]). A joint on a limit whose step points outwards is frozen and the step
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
        Base attitude (roll, pitch, yaw), rad.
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
    yd, pd = as_target(target, "solve_dls")
    # options: a NaN tol made every comparison false and the loop report converged=True
    if isinstance(tol, bool) or not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
        raise ValueError(f"solve_dls: tol must be a finite number > 0 (rad), got {tol!r}")
    if isinstance(max_iter, bool) or not (isinstance(max_iter, (int, float)) and math.isfinite(
            max_iter)) or int(max_iter) != max_iter or max_iter < 0:
        raise ValueError(f"solve_dls: max_iter must be a non-negative integer, got {max_iter!r}")
    if isinstance(lam, bool) or not (isinstance(lam, (int, float)) and math.isfinite(lam) and lam >= 0):
        raise ValueError(f"solve_dls: lam must be a finite number >= 0, got {lam!r}")
    R = base_rotation(base)
    (lo1, hi1), (lo2, hi2), (lo3, hi3) = resolve_limits(arm, limits)
    t1, t2, t3 = as_vec3(theta0, "theta0")
    t1 = min(max(t1, lo1), hi1)
    t2 = min(max(t2, lo2), hi2)
    t3 = min(max(t3, lo3), hi3)
    lam2 = lam * lam
    y, p, rho, j11, j12, j21, j22 = pointing_jacobian_kernel(R, t1, t2 + t3)
    ey, ep = wrap_angle_scalar(yd - y), pd - p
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
            ny, np_, nrho, k11, k12, k21, k22 = pointing_jacobian_kernel(R, n1, n2 + n3)
            ney, nep = wrap_angle_scalar(yd - ny), pd - np_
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
        sp = split_t23(math.copysign(math.pi, t23) - t23, lo2, hi2, lo3, hi3)
        if not lo1 - 1e-12 <= m1 <= hi1 + 1e-12 or sp is None:
            break
        switched = True
        reason = None
        slow = 0
        lam2 = lam * lam
        t1, t2, t3 = min(max(m1, lo1), hi1), sp[0], sp[1]
        accepted += 1
        y, p, rho, j11, j12, j21, j22 = pointing_jacobian_kernel(R, t1, t2 + t3)
        ey, ep = wrap_angle_scalar(yd - y), pd - p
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

