"""How often Appendix B's ``det(JᵀJ) == 0`` guard fires, and what the step is when it doesn't.

The rounding study behind the ``guard`` option of :func:`thesis_lib.arm.ik.solve_thesis` (see the
:mod:`thesis_lib.arm.ik` docstring; notebook 03).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from thesis_lib.arm.ik import THESIS_DELTA
from thesis_lib.arm.kinematics import Arm

__all__ = ["guard_rounding_study"]

def guard_rounding_study(arm: Arm, n: int = 1000, seed: int = 2016,
                         jacobian: Callable | None = None, *,
                         theta_range: float = 1.5, base_range: float = 0.5) -> dict:
    """How often Appendix B's ``det(JᵀJ) == 0`` test fires, and what the step is when it doesn't.

    Draws ``n`` random configurations (θ uniform in ±``theta_range``, base in ±``base_range``
    rad; the base angles are drawn in the order yaw, pitch, roll, so a seed gives the same
    configurations it always gave), computes J (default: ``arm.pointing_jacobian``, whose
    columns 2 and 3 are bitwise equal), ``J2 = JᵀJ`` and ``det(J2)`` with LAPACK as numpy
    does, and compares the thesis step matrix ``inv(J2)·Jᵀ`` (guard applied only when det is
    exactly 0) with the right pseudo-inverse ``Jᵀ(JJᵀ)⁻¹``.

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
        b = tuple(rng.uniform(-base_range, base_range, 3))[::-1]    # drawn as (yaw, pitch, roll)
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

