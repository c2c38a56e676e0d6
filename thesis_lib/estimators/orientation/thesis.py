"""The thesis's estimator as the firmware runs it, as quaternions.

Roll and pitch from the accelerometer (Eq 3.6–3.7), yaw from the tilt-compensated magnetometer
(Eq 3.11, the thesis's NWU frame), three independent 2-state Kalman filters
(:mod:`thesis_lib.estimators.kalman`, ``form="thesis"``: the Appendix C sketch, started at zero) driven by
the body rates ``gx, gy, gz`` as if they were the Euler-angle rates, roll and yaw wrapped to
(−π, π] as ``firmware/basecomp/estimator.cpp`` does. The three angles are composed ZYX, with
the yaw moved from NWU to ENU (:data:`thesis_lib.data.datasets.YAW_NWU_TO_ENU`).

Firmware: `estimator.cpp`
"""
from __future__ import annotations

import numpy as np

from thesis_lib.estimators import kalman
from thesis_lib.sensors import attitude as sensors
from thesis_lib.data.datasets import YAW_NWU_TO_ENU
from thesis_lib.estimators.orientation import quat

__all__ = ["thesis_angles", "thesis"]

FIRMWARE_WRAP = (True, False, True)
"""Roll, pitch, yaw wrapping of the firmware's three filters."""


def thesis_angles(gyr, acc, mag, rate_hz: float, *, q_angle: float = kalman.THESIS_TUNING["q_angle"],
                  q_gyro: float = kalman.THESIS_TUNING["q_gyro"],
                  r_angle: float = kalman.THESIS_TUNING["r_angle"],
                  wrap=FIRMWARE_WRAP, form: str = "thesis") -> np.ndarray:
    """Filtered ``(roll, pitch, yaw)`` (N, 3), rad, yaw in ENU (magnetic north)."""
    if mag is None:
        raise ValueError("the thesis filter needs the magnetometer (its yaw measurement, Eq 3.11)")
    z = sensors.attitude_from_acc_mag(acc, mag)
    ang = kalman.run_batch(z, np.asarray(gyr, float), 1.0 / float(rate_hz), q_angle, q_gyro,
                           r_angle, form=form, wrap=list(wrap))[:, 0, :]
    ang[:, 2] = kalman.wrap_angle(ang[:, 2] + YAW_NWU_TO_ENU)
    return ang


def thesis(gyr, acc, mag, rate_hz: float, **params) -> np.ndarray:
    """The thesis filter (see the module docstring) as (N, 4) quaternions sensor → ENU."""
    ang = thesis_angles(gyr, acc, mag, rate_hz, **params)
    return quat.from_zyx(ang[:, 0], ang[:, 1], ang[:, 2])
