"""Orientation estimators on one call, and BROAD's error metric.

``estimate(name, gyr, acc, mag, rate_hz, **params)`` → ``(N, 4)`` unit quaternions
``[w, x, y, z]``, sensor → earth, earth = ENU with magnetic north (BROAD's ``opt_quat``), for

* ``"thesis"``: the thesis's three Euler-angle Kalman filters as the firmware runs them
  (:mod:`.thesis`);
* ``"vqf"``, ``"madgwick"``, ``"mahony"``, ``"fusion"``: VQF 2.1.2, ahrs 0.4.0, imufusion 1.3.3,
  their frames converted (:mod:`.packages`);
* ``"onboard"``: the package's own quaternion filter, the C code the firmware runs
  (:mod:`.onboard`).

Inputs: gyro rad/s, accelerometer m/s² (specific force, +g on the up axis at rest),
magnetometer any unit (``None``: 6D, heading unobserved; not for ``"thesis"``), as ``(N, 3)``.
``broad_errors(q, trial)`` scores an estimate with BROAD's definitions (:mod:`.metrics`).

Firmware: `qfilter_step.cpp` (selected by `O`)
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from thesis_lib.estimators.orientation import metrics, qfilter, packages, quat, thesis
from thesis_lib.estimators.orientation.metrics import broad_errors, error_angles

__all__ = ["ESTIMATORS", "estimate", "broad_errors", "error_angles", "quat", "metrics",
           "onboard", "packages", "thesis"]


def _onboard(gyr, acc, mag, rate_hz, **params):
    a = np.asarray(acc, dtype=float) / packages.STANDARD_GRAVITY
    return qfilter.run(gyr, a, mag, 1.0 / float(rate_hz), **params)


ESTIMATORS: dict[str, Callable[..., np.ndarray]] = {
    "thesis": thesis.thesis,
    "vqf": packages.vqf,
    "madgwick": packages.madgwick,
    "mahony": packages.mahony,
    "fusion": packages.fusion,
    "onboard": _onboard,
}
"""Name → ``f(gyr, acc, mag, rate_hz, **params)``."""

RATE_RANGE_HZ = (1.0, 100_000.0)
"""Sampling rates :func:`estimate` accepts: an IMU between 1 Hz and 100 kHz (a rate outside is
a unit mistake, e.g. a period given for a rate; 1e-9 Hz made the filters return NaN)."""


def estimate(name: str, gyr, acc, mag, rate_hz: float, **params) -> np.ndarray:
    """Orientation of every sample by estimator ``name``.

    Parameters
    ----------
    name : str
        One of :data:`ESTIMATORS`.
    gyr, acc, mag : array_like (N, 3)
        rad/s, m/s², any unit (``mag=None``: without magnetometer).
    rate_hz : float
        Sampling rate (constant).
    **params
        Estimator parameters (each function documents its own).

    Returns
    -------
    ndarray (N, 4)
        Unit quaternions ``[w, x, y, z]``, sensor → ENU (magnetic north).

    Raises
    ------
    KeyError
        Unknown ``name``.
    ValueError
        Shapes that are not (N, 3) alike, non-finite samples, an accelerometer or
        magnetometer row of zero norm (no direction: the filters divide by it), or a rate
        outside :data:`RATE_RANGE_HZ`.
    TypeError
        A parameter the estimator does not have (named, with the known ones).
    """
    if name not in ESTIMATORS:
        raise KeyError(f"unknown estimator {name!r}; choose one of {sorted(ESTIMATORS)}")
    lo, hi = RATE_RANGE_HZ
    if isinstance(rate_hz, bool) or not (np.isfinite(rate_hz) and lo <= rate_hz <= hi):
        raise ValueError(f"estimate({name!r}): rate_hz must be a finite rate in [{lo:g}, {hi:g}] "
                         f"Hz, got {rate_hz!r}")
    arrays = {"gyr": gyr, "acc": acc} if mag is None else {"gyr": gyr, "acc": acc, "mag": mag}
    shape = None
    for key, v in arrays.items():
        a = np.asarray(v, dtype=float)
        if a.ndim != 2 or a.shape[1] != 3 or (shape is not None and a.shape != shape):
            raise ValueError(f"estimate({name!r}): {key} must be (N, 3) like gyr, got {a.shape}")
        bad = ~np.isfinite(a).all(axis=1)
        if bad.any():
            raise ValueError(f"estimate({name!r}): {key} row {int(np.flatnonzero(bad)[0])} is "
                             "not finite; remove or interpolate such rows first")
        if key != "gyr":
            zero = ~(np.linalg.norm(a, axis=1) > 0)
            if zero.any():
                raise ValueError(
                    f"estimate({name!r}): {key} row {int(np.flatnonzero(zero)[0])} has zero norm "
                    f"({int(zero.sum())} such row(s)): no direction to correct with (a sensor "
                    f"that had not delivered yet?); drop those rows"
                    + ("" if key == "acc" else " or pass mag=None"))
        shape = a.shape
    q = ESTIMATORS[name](np.asarray(gyr, float), np.asarray(acc, float),
                         None if mag is None else np.asarray(mag, float), float(rate_hz), **params)
    return quat.normalize(np.asarray(q, dtype=float))
