"""The datasheet sensor model of the emulated GY-87 (issue 19, ``--sensor-model datasheet``):
the streamed raw counts of a base at rest have the white-noise RMS the MPU6050 and HMC5883L
datasheets' densities give over the firmware's bandwidth (computed here from the datasheet
figures, not from the harness's constants), the accelerometer offsets lie within the datasheet's
zero-g tolerance, the hull's iron moves the magnetometer's mean, and ``calibrated`` removes both."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from thesis_lib.devices import twin as twin_mod

# Appendix C conditioning: counts per g, per field unit (the sketch's constants); the gyro's per
# rad/s is a real MPU6050's (datasheet: 131 LSB/(deg/s) at +-250 deg/s), not the sketch's 2500
ACC_CPG = np.array([16400, 16500, 16600])
GYRO_CPR = 131.0 * 180.0 / math.pi
MAG_CPU = np.array([354, 365, 348])
FIELD_UNIT_G = 354 / 1370           # the emulated field unit at the HMC5883L's gain 1370 LSB/G


@pytest.fixture(scope="module", autouse=True)
def built():
    twin_mod.build()


def _record(**kw):
    """30 s at rest at 10 Hz; the MPU6050's words (+-8 g, +-2000 deg/s) as counts at the
    thesis's ranges (x4, x8), the counts of the sketch's constants above."""
    from thesis_lib.core.hardware import thesis_counts
    from thesis_lib.devices.prototype import Prototype
    with Prototype.open(port="emulated", lockstep=True, ack=False, gyro_bias=(0, 0, 0),
                        **kw) as proto:
        rec = proto.record(30.0, hz=10)
    acc, gyr = thesis_counts(rec.acc, rec.gyr)
    return SimpleNamespace(acc=acc, gyr=gyr, mag=rec.mag)


def _rest_counts():
    incl = math.radians(-36.0)
    b = np.array([math.cos(incl), 0.0, -math.sin(incl)])
    return (ACC_CPG * np.array([0, 0, 1.0]) + [200, 200, -800], MAG_CPU * b + [-390, 302, -302])


@pytest.mark.slow
def test_datasheet_noise_offsets_and_hull_iron():
    raw = _record(sensor_model="datasheet", seed=5)
    cal = _record(sensor_model="datasheet", calibrated=True, seed=5)
    # MPU-6050 spec: 400 ug/sqrt(Hz) and 0.005 deg/s/sqrt(Hz); DLPF off (CONFIG 0): 260 / 256 Hz
    # plus the rounding to a word: 4 counts (accel), 8 (gyro) at the firmware's ranges
    sd_acc = np.hypot(400e-6 * math.sqrt(260) * ACC_CPG, 4 / math.sqrt(12))
    sd_gyro = math.hypot(math.radians(0.005) * math.sqrt(256) * GYRO_CPR, 8 / math.sqrt(12))
    # 300 samples: the sample std is within ±20 % with > 4 standard errors to spare
    for rec in (raw, cal):
        assert np.std(rec.acc, axis=0, ddof=1) == pytest.approx(sd_acc, rel=0.2)
        g = np.std(rec.gyr, axis=0, ddof=1)
        assert np.all(g > 0.8 * sd_gyro) and np.all(g < 1.3 * sd_gyro + 0.3)
    # HMC5883L: 2 mG per sample, the firmware averages 8 (CRA 0x70): sd 2/sqrt(8) mG, plus the
    # 1-count rounding of the reading (variance 1/12)
    sd_mag = math.hypot(MAG_CPU.mean() * 0.002 / FIELD_UNIT_G / math.sqrt(8), math.sqrt(1 / 12))
    m = np.std(cal.mag, axis=0, ddof=1)
    assert np.all(m > 0.7 * sd_mag) and np.all(m < 1.4 * sd_mag)
    acc0, mag0 = _rest_counts()
    off_g = (raw.acc.mean(axis=0) - acc0) / ACC_CPG
    assert np.all(np.abs(off_g) <= [0.050, 0.050, 0.080]) and np.abs(off_g).max() > 0.003
    assert np.allclose(cal.acc.mean(axis=0), acc0, atol=4 * sd_acc.max() / math.sqrt(300))
    # the hull's iron shifts the field reading by a good fraction of the earth's field
    assert np.abs(raw.mag.mean(axis=0) - mag0).max() > 0.05 * MAG_CPU.min()
    assert np.allclose(cal.mag.mean(axis=0), mag0, atol=1.5)


def test_datasheet_options_are_checked():
    with pytest.raises(ValueError, match="sensor_model"):
        twin_mod.Twin(sensor_model="best", start=False)
    with pytest.raises(ValueError, match="calibrated"):
        twin_mod.Twin(calibrated=True, start=False)
    with pytest.raises(ValueError, match="noise"):
        twin_mod.Twin(sensor_model="datasheet", noise=(1, 1, 1), start=False)
