"""Maintained orientation estimators behind one call, their frames converted to BROAD's.

Every function takes gyro (rad/s), accelerometer (m/s², specific force), magnetometer (any unit,
or ``None`` for 6D) as ``(N, 3)`` arrays and the rate in Hz, and returns ``(N, 4)`` quaternions
``[w, x, y, z]`` sensor → ENU (x east, y magnetic north, z up), as BROAD's ``opt_quat``.

The packages disagree about the earth frame (measured on BROAD trial 02 against its truth,
``tests/test_orientation.py`` checks it on every call path):

* ``vqf`` 2.1.2: ENU already.
* ``ahrs`` 0.4.0 ``Madgwick``: x = magnetic north, z up (NWU): ``q_ENU = R_z(90°) ⊗ q``.
* ``ahrs`` 0.4.0 ``Mahony``: ENU already (with a magnetometer).
* ``imufusion`` 1.3.3: x = magnetic north (NWU), whatever ``convention`` is set (ENU, NED and
  NWU gave the same quaternions here): ``q_ENU = R_z(90°) ⊗ q``. Gyro in °/s, accel in g.

Parameters are the packages' defaults unless given (``**params`` go to the package).
"""
from __future__ import annotations

import math

import numpy as np

from thesis_lib.core import hardware
from thesis_lib.estimators.orientation import quat

__all__ = ["vqf", "madgwick", "mahony", "fusion", "NWU_TO_ENU", "STANDARD_GRAVITY",
           "MADGWICK_PARAMS", "MAHONY_PARAMS"]

NWU_TO_ENU = quat.from_axis_angle(np.array([0.0, 0.0, 1.0]), math.pi / 2)
"""Rotation of +90° about the vertical: a quaternion relative to NWU, pre-multiplied by this,
is relative to ENU."""

STANDARD_GRAVITY = hardware.STANDARD_GRAVITY
"""m/s² per g (for the packages that take the accelerometer in g; :data:`thesis_lib.core.hardware.STANDARD_GRAVITY`)."""


def _c(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def vqf(gyr, acc, mag, rate_hz: float, **params) -> np.ndarray:
    """VQF (Laidig & Seel 2023), online, ``VQF(...).updateBatch`` (``quat9D`` or ``quat6D``).

    ``params`` are VQF's parameters (e.g. ``tauAcc=3.0``); defaults are VQF's.
    """
    from vqf import VQF

    ts = 1.0 / rate_hz
    f = VQF(ts, **params) if params else VQF(ts)
    if mag is None:
        return f.updateBatch(_c(gyr), _c(acc))["quat6D"]
    return f.updateBatch(_c(gyr), _c(acc), _c(mag))["quat9D"]


MADGWICK_PARAMS = ("gain", "gain_imu", "gain_marg", "beta", "q0")
"""The parameters ``ahrs`` 0.4.0's ``Madgwick`` reads (its ``kwargs.get`` calls; ``frequency``
and ``Dt`` come from ``rate_hz``). It ignores any other name silently, so they are checked here."""
MAHONY_PARAMS = ("k_P", "k_I", "kp", "ki", "q0", "b0")
"""The parameters ``ahrs`` 0.4.0's ``Mahony`` reads (``frequency``, ``Dt`` from ``rate_hz``)."""


def _known(who: str, params: dict, known: tuple[str, ...]) -> None:
    unknown = set(params) - set(known)
    if unknown:
        raise TypeError(f"{who}: unknown parameter(s) {sorted(unknown)}; known: {list(known)} "
                        "(the rate is rate_hz)")


def madgwick(gyr, acc, mag, rate_hz: float, **params) -> np.ndarray:
    """Madgwick's gradient-descent filter (``ahrs.filters.Madgwick``, default gain)."""
    from ahrs.filters import Madgwick

    _known("madgwick", params, MADGWICK_PARAMS)
    kw = {"frequency": float(rate_hz), **params}
    q = Madgwick(gyr=_c(gyr), acc=_c(acc), mag=None if mag is None else _c(mag), **kw).Q
    return quat.multiply(NWU_TO_ENU, q)


def mahony(gyr, acc, mag, rate_hz: float, **params) -> np.ndarray:
    """Mahony's explicit complementary filter (``ahrs.filters.Mahony``, default gains)."""
    from ahrs.filters import Mahony

    _known("mahony", params, MAHONY_PARAMS)
    kw = {"frequency": float(rate_hz), **params}
    q = Mahony(gyr=_c(gyr), acc=_c(acc), mag=None if mag is None else _c(mag), **kw).Q
    return quat.normalize(np.asarray(q, dtype=float))


FUSION_DEFAULTS = {"gain": 0.5, "gyroscope_range": 2000.0, "acceleration_rejection": 10.0,
                   "magnetic_rejection": 10.0, "rejection_timeout_s": 5.0}
"""x-io's example settings for ``imufusion.AhrsSettings`` (timeout given here in seconds)."""


def fusion(gyr, acc, mag, rate_hz: float, **params) -> np.ndarray:
    """x-io Fusion AHRS (``imufusion.Ahrs``; settings :data:`FUSION_DEFAULTS` unless given)."""
    import imufusion

    p = {**FUSION_DEFAULTS, **params}
    unknown = set(p) - set(FUSION_DEFAULTS)
    if unknown:
        raise TypeError(f"fusion: unknown parameter(s) {sorted(unknown)}; "
                        f"known: {sorted(FUSION_DEFAULTS)}")
    s = imufusion.AhrsSettings(sample_rate=float(rate_hz), convention=imufusion.CONVENTION_NWU,
                               gain=float(p["gain"]), gyroscope_range=float(p["gyroscope_range"]),
                               acceleration_rejection=float(p["acceleration_rejection"]),
                               magnetic_rejection=float(p["magnetic_rejection"]),
                               rejection_timeout=int(round(p["rejection_timeout_s"] * rate_hz)))
    ahrs = imufusion.Ahrs()
    ahrs.set_settings(s)
    g = np.degrees(_c(gyr))
    a = _c(acc) / STANDARD_GRAVITY
    out = np.empty((g.shape[0], 4))
    if mag is None:
        for k in range(g.shape[0]):
            ahrs.update_no_magnetometer(g[k], a[k])
            out[k] = ahrs.get_quaternion()
    else:
        m = _c(mag)
        for k in range(g.shape[0]):
            ahrs.update(g[k], a[k], m[k])
            out[k] = ahrs.get_quaternion()
    return quat.multiply(NWU_TO_ENU, out)
