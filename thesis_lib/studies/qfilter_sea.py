"""The onboard estimator at sea without the emulator: a seeded synthetic IMU on a ship, and the
pointing error the estimate alone would cause.

A fast loop for designing the onboard filter (:mod:`thesis_lib.estimators.orientation.qfilter`)
on ship motion (issue 19): :func:`sea_imu` samples :class:`thesis_lib.data.sea.ShipMotion`'s
body rates and specific force at a point ``lever_arm_m`` from the motion centre at the
firmware's 50 Hz and adds datasheet sensor errors (**synthetic**, seeded):

* gyro: a constant bias (default 1.4, −1.0, 0.8 °/s: the size of the emulated GY-87's seeded
  bias, at most 180 counts of 7505.7 per rad/s = 1.375 °/s per axis) plus a random walk of
  0.001 °/s/√s (the twin's assumption, ``GYRO_RW`` of ``firmware/twin/gy87.c``) plus white noise
  of 0.005 °/s/√Hz (MPU-6050 product specification) over the 256 Hz bandwidth of the DLPF the
  firmware leaves off;
* accelerometer: white noise of 400 µg/√Hz over 260 Hz; ``compensated=True`` gives the
  specific force at the motion centre (a perfect lever-arm compensation), ``False`` the one at
  the sensor (a mast ``lever_arm_m`` high: tangential and centripetal accelerations of every
  roll);
* heading: ``"magnetometer"`` a calibrated field (inclination −36°, the twin's) with the
  HMC5883L's 2 mG noise (0.0078 of the field unit), ``"gyrocompass"`` a noise-free horizontal
  north reference in the magnetometer's place, ``"hdt"`` the firmware's own ``H1`` path: NMEA
  ``HDT`` headings at :data:`HDT_HZ` with :data:`HDT_NOISE_DEG` of seeded noise, rounded to
  0.01° as the firmware keeps them, fed to ``qf_heading`` between the steps, the filter in
  its sea mode (``QF_SEA``, ``qfilter.h``), or ``None`` (6D).

:func:`pointing` runs the filter (the host build of the firmware's C, or the numpy mirror) and
scores the direction the arm would point on the estimate, servos perfect: the angle between the
satellite and the arm's x axis turned by the true attitude, against half the 0.6 m Ku-band
dish's beam (:data:`thesis_lib.studies.sea_pointing.HALF_BEAM_DEG`). The emulator's figures
(``benchmarks/bench_sea.py``) add the 50 Hz loop's and the HS-422 servos' lag.
"""
from __future__ import annotations

import math

import numpy as np

from thesis_lib.core import angles, hardware
from thesis_lib.estimators.orientation import qfilter, quat
from thesis_lib.studies import sea_pointing

__all__ = ["GYRO_BIAS_DPS", "GYRO_RW_DPS_RT_S", "GYRO_ND_DPS", "ACC_ND_G", "MAG_NOISE",
           "FIELD_INCLINATION_DEG", "sea_imu", "pointing", "HDT_HZ", "HDT_NOISE_DEG"]

GYRO_BIAS_DPS = (1.4, -1.0, 0.8)
"""°/s: the constant gyro bias per axis (the twin's seeded bias is up to 1.375 °/s)."""
_DATASHEET = hardware.FACTS["gy87_datasheet"]   # the twin's and the browser's figures
GYRO_RW_DPS_RT_S: float = _DATASHEET["gyro_bias_walk_dps_per_rt_s"]
"""°/s/√s: gyro bias random walk (an assumption, as the twin's: ``firmware/hardware.json``)."""
GYRO_ND_DPS: float = _DATASHEET["gyro_noise_density_dps"]
GYRO_BW_HZ: float = float(_DATASHEET["gyro_dlpf_bandwidth_hz"][0])
"""MPU-6050 rate noise density (°/s/√Hz) and the bandwidth with its DLPF off (Hz)."""
ACC_ND_G: float = _DATASHEET["acc_noise_density_g"]
ACC_BW_HZ: float = float(_DATASHEET["acc_dlpf_bandwidth_hz"][0])
"""MPU-6050 accelerometer noise density (g/√Hz) and bandwidth (Hz)."""
MAG_NOISE = 0.0078
"""HMC5883L noise (2 mG) in field units (the twin's 0.258 G)."""
FIELD_INCLINATION_DEG = -36.0
"""The twin's field inclination (the field points up, southern hemisphere)."""
HDT_HZ, HDT_NOISE_DEG = 10.0, 0.1
"""The gyrocompass of ``heading="hdt"``: sentences per second and white noise (°), as the
twin's feed in the sea-pointing study (:data:`thesis_lib.studies.sea_pointing.GYROCOMPASS_HZ`)."""
_ENU_TO_NWU = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def sea_imu(motion, duration_s: float, *, rate_hz: float = 50.0,
            lever_arm_m=(0.0, 0.0, 15.0), compensated: bool = True,
            heading: str | None = "magnetometer", bias_dps=GYRO_BIAS_DPS,
            random_walk: float = GYRO_RW_DPS_RT_S, seed: int = 0) -> dict:
    """Seeded synthetic IMU samples on ``motion`` (module docstring): ``{"t", "gyr"`` rad/s,
    ``"acc"`` g, ``"mag"`` (or ``None``), ``"R"`` (N, 3, 3) true body → world (x north, y west,
    z up), ``"bias"`` (N, 3) the true gyro bias in rad/s ``}``.

    Raises
    ------
    ValueError
        On a non-positive duration or rate, or an unknown ``heading``.
    """
    if not (duration_s > 0 and rate_hz > 0):
        raise ValueError(f"sea_imu: duration_s and rate_hz must be > 0, got {duration_s}, "
                         f"{rate_hz}")
    if heading not in ("magnetometer", "gyrocompass", "hdt", None):
        raise ValueError(f"sea_imu: heading must be 'magnetometer', 'gyrocompass', 'hdt' or "
                         f"None, got {heading!r}")
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    f_sensor, w = motion.imu(t, lever_arm_m)
    f = motion.imu(t, (0.0, 0.0, 0.0))[0] if compensated else f_sensor
    att = motion.attitude(t)
    R = angles.zyx_matrices(roll=att[:, 0], pitch=att[:, 1], yaw=att[:, 2]).reshape(-1, 3, 3)
    rng = np.random.default_rng(seed)
    walk = np.cumsum(rng.normal(0.0, math.radians(random_walk) / math.sqrt(rate_hz),
                                (len(t), 3)), axis=0)
    bias = np.radians(np.asarray(bias_dps, dtype=float)) + walk
    gyr = w + bias + rng.normal(0.0, math.radians(GYRO_ND_DPS) * math.sqrt(GYRO_BW_HZ), w.shape)
    acc = f / hardware.STANDARD_GRAVITY + rng.normal(0.0, ACC_ND_G * math.sqrt(ACC_BW_HZ), f.shape)
    mag = hdt = None
    if heading == "hdt":            # sentences every rate_hz / HDT_HZ steps, before the step
        every = max(1, int(round(rate_hz / HDT_HZ)))
        yaw_nwu = np.arctan2(R[:, 1, 0], R[:, 0, 0])
        h = np.round(np.mod(-np.degrees(yaw_nwu) + rng.normal(0.0, HDT_NOISE_DEG, len(t)),
                            360.0), 2)
        sent = np.arange(len(t)) % every == 0
        yaw = np.where(sent, math.pi / 2 - np.radians(h), np.nan)
        dt_h = np.where(sent, every / rate_hz, np.nan)
        dt_h[0] = 1000.0            # the first sentence after a silence: the whole error
        hdt = (yaw, dt_h)
    elif heading is not None:
        inc = math.radians(FIELD_INCLINATION_DEG)
        field = (np.array([math.cos(inc), 0.0, math.sin(inc)]) if heading == "magnetometer"
                 else np.array([1.0, 0.0, 0.0]))
        mag = np.einsum("nji,j->ni", R, field)
        if heading == "magnetometer":
            mag = mag + rng.normal(0.0, MAG_NOISE, mag.shape)
    return {"t": t, "gyr": gyr, "acc": acc, "mag": mag, "R": R, "bias": bias, "hdt": hdt}


def _matrices(q: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotation matrices of (N, 4) unit quaternions: column i is q ⊗ e_i ⊗ q*."""
    return np.stack([quat.rotate(q, e) for e in np.eye(3)], axis=-1)


def pointing(imu: dict, *, settle_s: float = 20.0, mirror: bool = False,
             half_beam_deg: float = sea_pointing.HALF_BEAM_DEG, **params) -> dict:
    """Run the onboard filter on :func:`sea_imu`'s samples and score the pointing it allows.

    The arm points along the estimated body direction of the satellite
    (:func:`thesis_lib.studies.sea_pointing.ship_target`); the error is the angle between the
    satellite and that direction turned by the true attitude (servos perfect), after
    ``settle_s``. ``mirror=True`` runs the numpy mirror instead of the C. ``params``: the
    filter's (:data:`thesis_lib.estimators.orientation.qfilter.PARAM_NAMES`).

    Returns ``{"in_beam"`` (fraction within ``half_beam_deg``), ``"rms_deg"``,
    ``"attitude_rms_deg"``, ``"bias_rms_dps"`` (per axis, against the true bias),
    ``"error_deg"`` (N,), ``"bias"`` (N, 3) rad/s ``}``.
    """
    t = imu["t"]
    dt = float(t[1] - t[0])
    if imu.get("hdt") is not None:      # the firmware's H1 loop: sea mode, qf_heading between
        if mirror:
            q, b, _ = qfilter.reference(imu["gyr"], imu["acc"], None, dt, hdt=imu["hdt"],
                                        sea=True, return_all=True, **params)
        else:
            q, b, _ = qfilter.run_hdt(imu["gyr"], imu["acc"], dt, imu["hdt"], return_all=True,
                                      **params)
    else:
        run = qfilter.reference if mirror else qfilter.run
        q, b, _ = run(imu["gyr"], imu["acc"], imu["mag"], dt, return_all=True, **params)
    R_est = np.einsum("ij,njk->nik", _ENU_TO_NWU, _matrices(q))   # body -> NWU, the truth's
    d = sea_pointing.ship_target().direction()
    u = np.einsum("nji,j->ni", R_est, d)                          # body direction pointed at
    err = np.degrees(np.arccos(np.clip(np.einsum("nij,nj->ni", imu["R"], u) @ d, -1.0, 1.0)))
    k = t >= settle_s
    rel = np.einsum("nij,nkj->nik", R_est, imu["R"])
    att = np.degrees(np.arccos(np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0, -1, 1)))
    return {"in_beam": float(np.mean(err[k] <= half_beam_deg)),
            "rms_deg": float(np.sqrt(np.mean(err[k] ** 2))),
            "attitude_rms_deg": float(np.sqrt(np.mean(att[k] ** 2))),
            "bias_rms_dps": np.degrees(np.sqrt(np.mean((b[k] - imu["bias"][k]) ** 2, axis=0))),
            "error_deg": err, "bias": b}
