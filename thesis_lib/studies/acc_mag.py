"""Attitude from the accelerometer and magnetometer alone (thesis §3.2) on real and synthetic
data: the studies of notebook 04.

* :func:`conditioning_yaw_error` — a level sensor turned through 360° (synthetic, noiseless,
  counts made through the sketch's constants), its counts conditioned with the sketch's and
  with Table 5's constants: how much the two calibrations disagree in heading.
* :func:`broad_errors` — roll, pitch (Eq 3.6-3.7) and yaw (Eq 3.11) against BROAD's optical
  motion capture (Laidig et al. 2021, CC BY 4.0), per trial, at rest and in motion.
* :func:`gimbal_fraction` / :func:`broad_errors_away_from_gimbal` — how much of a trial's
  motion is near pitch ±90°, where roll and yaw are ill-defined, and the errors without it.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["conditioning_yaw_error", "broad_errors", "gimbal_fraction",
           "broad_errors_away_from_gimbal", "GIMBAL_LIMIT"]

GIMBAL_LIMIT = math.radians(80.0)
"""|pitch| above this counts as "near the gimbal lock" (within 10° of ±90°)."""


def conditioning_yaw_error(duration: float = 36.0, rate_hz: float = 10.0) -> dict:
    """Heading error of a level sensor turned once through 360°, conditioned two ways.

    The counts are synthetic and noiseless, made through the sketch's constants
    (:data:`thesis_lib.sensors.attitude.SKETCH`); they are then conditioned with the sketch's constants
    (the error is the model's rounding) and with Table 5's (:data:`thesis_lib.sensors.attitude.TABLE5`).

    Returns
    -------
    dict
        ``yaw_true`` (rad), ``err_sketch_deg`` and ``err_table5_deg`` (wrapped, degrees, per
        sample), ``max_sketch_deg`` and ``max_table5_deg`` (max absolute error).
    """
    from thesis_lib.sensors import attitude as sensors
    from thesis_lib.data import synthetic
    from thesis_lib.core.angles import wrap_angle

    model = synthetic.SensorModel(gyro_bias=(0, 0, 0), gyro_bias_rw=0.0, mag_rate_hz=rate_hz)
    res = synthetic.generate(synthetic.steps([0.0], [[0, 0, 2 * np.pi]], ramp=duration),
                             duration, rate_hz, noise=False, model=model)
    yaw = res.truth.yaw
    out = {"yaw_true": yaw}
    for key, cond in (("sketch", sensors.SKETCH), ("table5", sensors.TABLE5)):
        att = sensors.angles_from_recording(res.recording, cond, slice(None))
        err = np.degrees(wrap_angle(att[:, 2] - yaw))
        out[f"err_{key}_deg"] = err
        out[f"max_{key}_deg"] = float(np.abs(err).max())
    return out


def broad_errors(names: Sequence[str] | None = None) -> list[dict]:
    """RMS errors (deg) of the acc/mag attitude against BROAD's truth, rest and motion.

    Parameters
    ----------
    names : sequence of str, optional
        BROAD trials (default: all registered, :func:`thesis_lib.data.datasets.names`).

    Returns
    -------
    list of dict
        One row per trial and phase (``"rest"``: BROAD's ``movement`` flag off, ``"motion"``:
        on): ``trial``, ``phase``, and :func:`thesis_lib.data.datasets.attitude_errors`'s ``n``,
        ``roll_rms_deg``, ``pitch_rms_deg``, ``yaw_rms_deg`` (angles wrapped, rows without
        optical truth skipped).
    """
    from thesis_lib.data import datasets
    from thesis_lib.sensors import attitude as sensors

    rows = []
    for name in (datasets.names("broad") if names is None else names):
        tr = datasets.load_broad(name)
        est = sensors.broad_acc_mag_attitude(tr)
        for phase, mask in (("rest", ~tr.movement), ("motion", tr.movement)):
            rows.append({"trial": name, "phase": phase,
                         **datasets.attitude_errors(est, tr.rpy, mask)})
    return rows


def gimbal_fraction(name: str, limit: float = GIMBAL_LIMIT) -> float:
    """Fraction of a BROAD trial's motion phase (valid truth rows) with |pitch| > ``limit``."""
    from thesis_lib.data import datasets

    tr = datasets.load_broad(name)
    move = tr.movement & tr.valid
    return float(np.mean(np.abs(tr.pitch[move]) > limit))


def broad_errors_away_from_gimbal(name: str, limit: float = GIMBAL_LIMIT) -> dict:
    """:func:`thesis_lib.data.datasets.attitude_errors` over a trial's motion with |pitch| ≤ limit."""
    from thesis_lib.data import datasets
    from thesis_lib.sensors import attitude as sensors

    tr = datasets.load_broad(name)
    far = tr.movement & (np.abs(tr.pitch) <= limit)
    return datasets.attitude_errors(sensors.broad_acc_mag_attitude(tr), tr.rpy, far)
