"""Lever-arm compensation of an accelerometer on a ship: the Python mirror of the firmware's
``basecomp/lever_arm.{h,cpp}`` (issue 19).

An accelerometer fixed at ``r`` (m, body frame) from the ship's motion centre reads

    f(r) = f(0) + α × r + ω × (ω × r)

(α = dω/dt, the body's angular acceleration, and ω its angular rate, both body frame): the
tangential and centripetal accelerations of every roll, pitch and yaw on top of what it would
read at the centre (:meth:`thesis_lib.data.sea.ShipMotion.specific_force`). A marine motion
sensor that knows ``r`` removes them, with ω from its gyro and α from the difference of
successive gyro readings. That difference is the gyro noise over the step (≈ 0.03 rad/s² at
50 Hz for an MPU6050), so α is low-passed (first order, :data:`TAU_ALPHA_S`); the lag this
leaves in the tangential term is the price.

:func:`compensate` is step for step what the firmware does (the constants are read from
``lever_arm.h``, one source): float64 here, float32 there; ``tests/test_lever_arm.py``
checks the two against each other and against the analytic rigid-body model.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from thesis_lib.core import hardware
from thesis_lib.paths import FIRMWARE

__all__ = ["HEADER", "TAU_ALPHA_S", "G0", "lever_terms", "compensate"]

HEADER: Path = FIRMWARE / "basecomp" / "lever_arm.h"


def _define(name: str) -> float:
    text = HEADER.read_text()
    m = re.search(rf"^#define\s+{name}\s+([-+0-9.eE]+)f?\b", text, re.M)
    if m is None:
        raise RuntimeError(f"{HEADER}: no '#define {name} <float>f'")
    return float(m.group(1))


TAU_ALPHA_S: float = _define("LEVER_TAU_ALPHA")
"""Time constant of the angular-acceleration low-pass (s), ``LEVER_TAU_ALPHA``."""
G0: float = hardware.STANDARD_GRAVITY
"""m/s² per g (the accelerometer channels are in g): ``LEVER_G0``, which is
``HW_UNITS_STANDARD_GRAVITY_M_S2`` (:data:`thesis_lib.core.hardware.STANDARD_GRAVITY`)."""


def lever_terms(omega: np.ndarray, alpha: np.ndarray, lever_arm_m) -> np.ndarray:
    """``α × r + ω × (ω × r)`` (m/s²) per row.

    Parameters
    ----------
    omega, alpha : (N, 3) array
        Body angular rate (rad/s) and angular acceleration (rad/s²), body frame.
    lever_arm_m : (3,) array_like
        Sensor position from the motion centre (m, body frame).

    Returns
    -------
    (N, 3) ndarray
        The tangential plus centripetal acceleration at ``r``, body frame.
    """
    w = np.atleast_2d(np.asarray(omega, dtype=float))
    a = np.atleast_2d(np.asarray(alpha, dtype=float))
    r = np.broadcast_to(np.asarray(lever_arm_m, dtype=float), w.shape)
    return np.cross(a, r) + np.cross(w, np.cross(w, r))


def compensate(acc_g, gyr_rad_s, dt_s, lever_arm_m, *, tau_alpha_s: float | None = None,
               return_alpha: bool = False):
    """Remove the lever-arm accelerations from accelerometer samples, as the firmware does.

    Per step ``k``: ``α_k = α_{k-1} + (Δω / dt − α_{k-1}) · dt / (τ + dt)`` (``α = 0`` at the
    first step), then ``a_k − (α_k × r + ω_k × (ω_k × r)) / G0``.

    Parameters
    ----------
    acc_g : (N, 3) array_like
        Accelerometer, g (the conditioned channels).
    gyr_rad_s : (N, 3) array_like
        Bias-corrected gyro, rad/s.
    dt_s : float or (N,) array_like
        Step before each sample, s (the first is not used).
    lever_arm_m : (3,) array_like
        Sensor position from the motion centre, m, body frame. All zero: ``acc_g`` is
        returned unchanged (a copy).
    tau_alpha_s : float, optional
        Low-pass time constant (default :data:`TAU_ALPHA_S`).
    return_alpha : bool
        Also return the (N, 3) low-passed angular acceleration.

    Returns
    -------
    (N, 3) ndarray, or (ndarray, ndarray)
        The compensated accelerometer (g), and α (rad/s²) when asked.

    Raises
    ------
    ValueError
        If the shapes do not match or the lever arm is not 3 finite numbers.
    """
    a = np.array(acc_g, dtype=float).reshape(-1, 3)
    w = np.asarray(gyr_rad_s, dtype=float).reshape(-1, 3)
    if w.shape != a.shape:
        raise ValueError(f"compensate: gyr_rad_s has shape {w.shape}, acc_g {a.shape}")
    r = np.asarray(lever_arm_m, dtype=float).reshape(-1)
    if r.shape != (3,) or not np.all(np.isfinite(r)):
        raise ValueError(f"compensate: lever_arm_m must be 3 finite numbers (m), got {lever_arm_m!r}")
    dt = np.broadcast_to(np.asarray(dt_s, dtype=float), (len(a),))
    tau = TAU_ALPHA_S if tau_alpha_s is None else float(tau_alpha_s)
    alpha = np.zeros_like(a)
    if not np.any(r):
        return (a, alpha) if return_alpha else a
    al = np.zeros(3)
    for k in range(len(a)):
        if k > 0 and dt[k] > 0:
            al = al + ((w[k] - w[k - 1]) - dt[k] * al) / (tau + dt[k])
        alpha[k] = al
    a -= lever_terms(w, alpha, r) / G0
    return (a, alpha) if return_alpha else a
