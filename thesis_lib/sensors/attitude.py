"""Attitude from accelerometer and magnetometer (§3.2): tilt (Eq 3.6-3.7), heading (Eq 3.11).

Roll and pitch from the accelerometer (Eq 3.6-3.7) and the tilt-compensated yaw from the
magnetometer (Eq 3.11, after Freescale AN4248 [24]), on values conditioned by Eq 5.1
(:mod:`thesis_lib.data.conditioning`), and the same applied to the external data sets
(:func:`broad_acc_mag_attitude`, :func:`sunsided_turn_check`, :func:`stationary_samples`).

Frames. The thesis's world frame (Ch. 4): x north, y west, z up (NWU); Euler ZYX
``R = Rz(alpha) Ry(beta) Rx(gamma)`` maps body to world (Eq 3.3). The accelerometer reads the
specific force (+1 g on the up-pointing axis at rest, Eq 3.5 with ``O_g = [0, 0, |g|]``).

Re-exported here for short notebook calls (``sensors.SKETCH``, ``sensors.condition``): every
name of :mod:`thesis_lib.data.conditioning` (Eq 5.1, the constants, calibration) and the forward
sensor model of :mod:`thesis_lib.data.synthetic` (:func:`accel_from_tilt`, Eq 3.5;
:func:`mag_from_attitude`, Eq 3.9). Their home is those modules. The sympy derivations of
Eq 3.5, 3.10, 3.11 are in :mod:`thesis_lib.core.symbolic` (``eq3_5``, ``eq3_10``, ``eq3_11_check``).

Firmware: `attitude.cpp`
"""
from __future__ import annotations

from typing import Any

import numpy as np

from thesis_lib.data import datasets
from thesis_lib.core.angles import wrap_angle
from thesis_lib.data.conditioning import CONDITIONINGS, MPU6050_DATASHEET, SKETCH, SUNSIDED, TABLE5, TABLE5_PRINTED, Conditioning, as_n3, calibration_from_extremes, condition, condition_acc, condition_gyr, condition_mag, counts_from_values, fit_hard_iron, get_conditioning, sketch_gyro_scale_error, table5_derived, table5_rows
from thesis_lib.data.recordings import Recording
from thesis_lib.data.synthetic import accel_from_tilt, mag_from_attitude  # noqa: F401  (re-exported)

__all__ = [
    "tilt_from_accel", "heading_from_mag", "attitude_from_acc_mag", "angles_from_recording",
    "broad_acc_mag_attitude", "sunsided_turn_check", "stationary_samples",
    # re-exported from thesis_lib.data.conditioning and thesis_lib.data.synthetic
    "Conditioning", "SKETCH", "TABLE5", "TABLE5_PRINTED", "SUNSIDED", "MPU6050_DATASHEET",
    "CONDITIONINGS", "get_conditioning", "condition", "condition_acc", "condition_gyr",
    "condition_mag", "counts_from_values", "sketch_gyro_scale_error", "fit_hard_iron",
    "table5_rows", "table5_derived", "calibration_from_extremes", "accel_from_tilt",
    "mag_from_attitude",
]


def _check_directions(a: np.ndarray, what: str) -> None:
    """Raise ``ValueError`` naming the first row that has no direction (non-finite or zero)."""
    bad = ~np.isfinite(a).all(axis=1) | ~(np.abs(a) > 0).any(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"{what}: row {i} = {a[i].tolist()} has no direction "
                         f"({int(bad.sum())} such row(s)); drop or interpolate them first")


# --------------------------------------------------------------------------- attitude (§3.2)

def tilt_from_accel(acc: Any) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Roll and pitch (rad) from the accelerometer, Eq 3.6-3.7.

    ``gamma = atan2(Ay, Az)``, ``beta = atan2(-Ax, sqrt(Ay^2 + Az^2))``.

    Parameters
    ----------
    acc : array_like, shape (3,) or (N, 3)
        Specific force in any unit (only directions matter).

    Returns
    -------
    roll, pitch : float or ndarray (N,)

    Raises
    ------
    ValueError
        On a wrong shape, or a row that is non-finite or all zero (no direction to measure).
    """
    a, single = as_n3(acc, "acc")
    _check_directions(a, "tilt_from_accel: acc")
    roll = np.arctan2(a[:, 1], a[:, 2])
    pitch = np.arctan2(-a[:, 0], np.hypot(a[:, 1], a[:, 2]))
    if single:
        return float(roll[0]), float(pitch[0])
    return roll, pitch


def heading_from_mag(mag: Any, roll: Any, pitch: Any) -> np.ndarray | float:
    """Tilt-compensated yaw (rad), Eq 3.11 (after Freescale AN4248).

    ``alpha = atan2(Mz sin(gamma) - My cos(gamma),
    Mx cos(beta) + My sin(beta) sin(gamma) + Mz sin(beta) cos(gamma))``.

    In the thesis's world frame (x north, y west, z up: NWU) this is the ZYX yaw of the body
    relative to magnetic north, positive counter-clockwise seen from above. An ENU yaw is
    ``alpha + pi/2``.

    Parameters
    ----------
    mag : array_like, shape (3,) or (N, 3)
        Magnetic field in the body frame (any unit).
    roll, pitch : float or array_like (N,)
        ``gamma`` and ``beta`` in rad, e.g. from :func:`tilt_from_accel`.

    Returns
    -------
    yaw : float or ndarray (N,)
        ``alpha`` in rad, in (-pi, pi] (a float for a single 3-vector).
    """
    m, single = as_n3(mag, "mag")
    _check_directions(m, "heading_from_mag: mag")
    g = np.asarray(roll, dtype=float).reshape(-1)
    b = np.asarray(pitch, dtype=float).reshape(-1)
    for name, v in (("roll", g), ("pitch", b)):
        if v.size not in (1, m.shape[0]):
            raise ValueError(f"heading_from_mag: {name} has {v.size} values for {m.shape[0]} "
                             "magnetometer samples (give one value or one per sample)")
    g = np.broadcast_to(g, (m.shape[0],))
    b = np.broadcast_to(b, (m.shape[0],))
    sg, cg, sb, cb = np.sin(g), np.cos(g), np.sin(b), np.cos(b)
    num = m[:, 2] * sg - m[:, 1] * cg
    den = m[:, 0] * cb + m[:, 1] * sb * sg + m[:, 2] * sb * cg
    yaw = np.arctan2(num, den)
    return float(yaw[0]) if single else yaw


def attitude_from_acc_mag(acc: Any, mag: Any) -> np.ndarray:
    """Roll, pitch (Eq 3.6-3.7) and yaw (Eq 3.11) from accelerometer + magnetometer.

    Parameters
    ----------
    acc, mag : array_like, shape (3,) or (N, 3)
        Specific force and magnetic field in the body frame (any units).

    Returns
    -------
    ndarray, shape (3,) or (N, 3)
        ``[roll, pitch, yaw]`` in rad; yaw in the thesis's NWU frame.
    """
    a, single = as_n3(acc, "acc")
    m, _ = as_n3(mag, "mag")
    roll, pitch = tilt_from_accel(a)
    yaw = heading_from_mag(m, roll, pitch)
    out = np.column_stack([roll, pitch, yaw])
    return out[0] if single else out


def angles_from_recording(rec: Recording, c: Conditioning | str | None = None,
                          rows: Any = None) -> np.ndarray:
    """Roll, pitch, yaw (rad, (N, 3)) of a :class:`~thesis_lib.data.recordings.Recording`'s rows.

    ``c`` defaults to the recording's own conditioning; ``rows`` selects rows (index array or
    mask; default all rows with a valid magnetometer sample).
    """
    acc, _, mag = rec.conditioned(c)
    if rows is None:
        rows = rec.mag_valid
    return attitude_from_acc_mag(acc[rows], mag[rows])


# --------------------------------------------------------------------------- on the data sets

def broad_acc_mag_attitude(trial: datasets.BroadTrial) -> np.ndarray:
    """Roll, pitch (Eq 3.6-3.7) and ENU yaw (Eq 3.11 + 90 deg) from a BROAD trial's acc/mag.

    BROAD's sensor frame reads +g on the up axis (specific force, as the thesis assumes) and
    its reference is ENU with magnetic north, while Eq 3.11 gives the yaw in the thesis's NWU
    frame (x north, y west): ``yaw_ENU = yaw_NWU + pi/2``; roll and pitch are unchanged by the
    rotation of the world about z. Returns (N, 3) rad, yaw wrapped to (-pi, pi].
    """
    rpy = attitude_from_acc_mag(trial.acc, trial.mag)
    rpy[:, 2] = wrap_angle(rpy[:, 2] + datasets.YAW_NWU_TO_ENU)
    return rpy


def sunsided_turn_check(name: str, conditioning: Conditioning | None = None) -> dict:
    """Compare the angle swept in a sunsided rotation file by the accelerometer/magnetometer
    with the integrated gyroscope (bias taken from the 10-minute stationary file).

    ``rotate_x``: roll ``atan2(Ay, Az)``; ``rotate_y``: the full-circle pitch
    ``atan2(-Ax, Az)`` (Eq 3.6 folds it into +-90 deg, so the plane angle is used);
    ``rotate_z``: the heading of Eq 3.11. All unwrapped, in rad, starting at 0.

    Returns ``{"t", "sensor_angle", "gyro_angle", "axis", "sensor"}``.
    """
    c = conditioning or datasets.sunsided_conditioning()
    s = datasets.load_sunsided(name)
    axis = {"set2_rotate-ccw-around-x-pointing-forward": 0,
            "set2_rotate-ccw-around-y-pointing-left": 1,
            "set2_rotate-ccw-around-z-pointing-up": 2}.get(s.name)
    if axis is None:
        raise KeyError(f"{name!r} is not one of the rotation files")
    bias_counts = datasets.load_sunsided("unmoved").gyr_counts.mean(axis=0)
    acc, gyr, _ = condition(s.acc_counts, s.gyr_counts - bias_counts, np.zeros((1, 3)), c)
    gyro = np.concatenate([[0.0], np.cumsum(0.5 * (gyr[1:, axis] + gyr[:-1, axis])
                                            * np.diff(s.t_imu))])
    if axis == 0:
        ang = np.arctan2(acc[:, 1], acc[:, 2])
        sensor = "accelerometer roll (Eq 3.7)"
    elif axis == 1:
        ang = np.arctan2(-acc[:, 0], acc[:, 2])
        sensor = "accelerometer pitch, full circle atan2(-Ax, Az)"
    else:
        mag = condition_mag(s.mag_counts, c)
        roll, pitch = tilt_from_accel(acc)
        ang_m = heading_from_mag(mag, np.interp(s.t_mag, s.t_imu, roll),
                                 np.interp(s.t_mag, s.t_imu, pitch))
        ang = np.interp(s.t_imu, s.t_mag, np.unwrap(ang_m))
        sensor = "magnetometer heading (Eq 3.11)"
    ang = np.unwrap(ang)
    return {"t": s.t_imu - s.t_imu[0], "sensor_angle": ang - ang[0], "gyro_angle": gyro,
            "axis": "xyz"[axis], "sensor": sensor}


def stationary_samples(n: int, start: int = 1000, rec: Recording | None = None,
                       conditioning: Conditioning | None = None) -> dict:
    """``n`` consecutive rows with a fresh magnetometer sample of a stationary recording.

    Defaults: the sunsided 10-minute stationary file (as a ``Recording``) from its
    ``start``-th fresh magnetometer row on, conditioned by
    :func:`thesis_lib.data.datasets.sunsided_conditioning`.

    Returns
    -------
    dict
        ``rec`` (the Recording), ``rows`` (row indices), ``t`` (s), ``acc``/``gyr``/``mag``
        counts (n x 3), ``angles`` (n x 3, rad: roll, pitch, yaw) and ``conditioning``.
    """
    if rec is None:
        rec = datasets.load_sunsided("unmoved").to_recording()
        conditioning = conditioning or datasets.sunsided_conditioning()
    c = conditioning or rec.conditioning
    fresh = np.flatnonzero(rec.mag_new)
    if start + n > fresh.size:
        raise ValueError(f"only {fresh.size} fresh magnetometer rows; asked {start}+{n}")
    rows = fresh[start:start + n]
    ang = angles_from_recording(rec, c, rows)
    return {"rec": rec, "rows": rows, "t": rec.t[rows], "acc": rec.acc[rows],
            "gyr": rec.gyr[rows], "mag": rec.mag[rows], "angles": ang, "conditioning": c}
