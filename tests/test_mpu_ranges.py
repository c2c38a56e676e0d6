"""The MPU6050 ranges the firmware configures (issue 19): the datasheet's settings, the motion
they must hold, the registers the firmware writes, what the emulated chip reads out, and the
bench's physically realisable base step.

Independent references: InvenSense PS-MPU-6000A-00 rev 3.4 (Tables 6.1 and 6.2: full-scale
ranges and sensitivities) and RM-MPU-6000A-00 rev 4.2 (sections 4.4 and 4.5: FS_SEL and
AFS_SEL in bits 4:3 of GYRO_CONFIG 0x1B and ACCEL_CONFIG 0x1C), typed here from the documents;
BROAD's own IMU data; finite differences.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from thesis_lib.core import hardware
from thesis_lib.paths import ROOT

# PS-MPU-6000A-00 rev 3.4, Table 6.1 (gyroscope) and 6.2 (accelerometer), FS_SEL / AFS_SEL 0..3
DATASHEET_GYRO = {0: (250, 131.0), 1: (500, 65.5), 2: (1000, 32.8), 3: (2000, 16.4)}
DATASHEET_ACC = {0: (2, 16384), 1: (4, 8192), 2: (8, 4096), 3: (16, 2048)}


def test_ranges_are_the_datasheets():
    m = hardware.MPU6050
    for sel, (fs, lsb) in DATASHEET_GYRO.items():
        assert (m["gyro_full_scale_dps"][sel], m["gyro_lsb_per_dps"][sel]) == (fs, lsb)
        assert abs(32768 / fs - lsb) / lsb < 0.003      # int16 over the range, rounded
    for sel, (fs, lsb) in DATASHEET_ACC.items():
        assert (m["acc_full_scale_g"][sel], m["acc_lsb_per_g"][sel]) == (fs, lsb)
        assert 32768 / fs == lsb
    assert (hardware.FIRMWARE_GYRO_FULL_SCALE_DPS, hardware.FIRMWARE_ACC_FULL_SCALE_G) == (2000, 8)
    # the sketch's counts are at +-250 / +-2 (FS_SEL = AFS_SEL = 0): words x 8 and x 4
    assert (1 << hardware.GYRO_WORD_SHIFT, 1 << hardware.ACC_WORD_SHIFT) == (
        round(DATASHEET_GYRO[0][1] / DATASHEET_GYRO[3][1]), DATASHEET_ACC[0][1] // DATASHEET_ACC[2][1])


@pytest.mark.parametrize("trial", ["07_undisturbed_fast_rotation_B",
                                   "15_undisturbed_fast_translation_A"])
def test_the_ranges_hold_broads_fast_trials(trial):
    """BROAD's fast rotation peaks at 1446 deg/s and fast translation at 5.3 g: nothing of
    them is clipped at the firmware's ranges, much of them at the thesis's +-250 / +-2."""
    d = np.load(ROOT / "data" / "external" / "broad" / f"{trial}.npz")
    gyr = np.degrees(np.nanmax(np.abs(d["gyr"]), axis=1))
    acc = np.nanmax(np.abs(d["acc"]), axis=1) / 9.80665
    assert np.mean(gyr > hardware.FIRMWARE_GYRO_FULL_SCALE_DPS) == 0
    assert np.mean(acc > hardware.FIRMWARE_ACC_FULL_SCALE_G) == 0
    thesis = np.mean(gyr > DATASHEET_GYRO[0][0]) + np.mean(acc > DATASHEET_ACC[0][0])
    assert thesis > 0.02


def test_firmware_writes_the_range_registers_and_the_chip_scales(tmp_path):
    """On the emulated bus the firmware writes GYRO_CONFIG = 0x18 (FS_SEL 3) and ACCEL_CONFIG =
    0x10 (AFS_SEL 2); the words it then streams are the thesis-range counts / 8 and / 4, and a
    rate beyond 2000 deg/s reads as the full-scale word and sets SATURATED."""
    from thesis_lib.devices import i2c
    from thesis_lib.devices.prototype import Prototype

    log = tmp_path / "i2c.log"
    w_fast = math.radians(1500.0)
    with Prototype.open(port="emulated", lockstep=True, i2c_log=log, seed=7) as p:
        p.wait_device(0.3)
        t = np.array([0.0, 30.0])
        z = np.zeros(2)
        f = np.tile([0.0, 0.0, 9.80665], (2, 1))
        p.twin.play(t, z, z, z, specific_force=f, body_rate=np.tile([w_fast, 0.0, 0.0], (2, 1)))
        rec = p.record(0.6, hz=10)
        assert p.status().flags & 256 == 0
        p.twin.play(t, z, z, z, specific_force=f,
                    body_rate=np.tile([math.radians(2100.0), 0.0, 0.0], (2, 1)))
        p.wait_device(0.1)
        st = p.status()
    writes = {(a.register, a.values[0]) for a in i2c.register_accesses(i2c.decode(i2c.read_trace(log)))
              if a.device == "MPU6050" and a.kind == "write"}
    assert (0x1B, 3 << 3) in writes and (0x1C, 2 << 3) in writes
    # a real MPU6050: 131 LSB/(deg/s) at FS_SEL 0 (datasheet), / 8 at FS_SEL 3 (16.375; the
    # datasheet rounds it to 16.4); +- the seeded bias (at most 1.375 deg/s) and the noise
    gx = rec.gyr[:, 0].astype(float)
    assert abs(np.median(gx) - 1500.0 * 131 / 8) < 1.375 * 131 / 8 + 2
    # 1 g on z: (16600 g - 800) / 4 at +-8 g, i.e. about 4096 LSB/g as the datasheet gives
    assert abs(np.median(rec.acc[:, 2]) - (16600 - 800) / 4) < 30
    assert "SATURATED" in st.faults


def test_realisable_step_peak_rate_is_min_jerk_and_inside_the_gyro_range():
    from thesis_lib.studies import onboard_pointing as op

    m = op.step_motion(at_s=1.0, duration_s=3.0, rise_s=op.STEP_RISE_S)
    t = np.arange(0.0, 3.0, 1e-4)
    rate = np.degrees(np.gradient(m.at(t), t, axis=0))           # finite differences
    want = 15.0 / 8.0 * np.array([15.0, 10.0, 20.0]) / op.STEP_RISE_S
    np.testing.assert_allclose(np.abs(rate).max(axis=0), want, rtol=0.01)
    assert np.abs(rate).max() < hardware.FIRMWARE_GYRO_FULL_SCALE_DPS
    assert np.degrees(m.at([0.99, 1.0])).tolist() == [[0, 0, 0], [0, 0, 0]]
    np.testing.assert_allclose(np.degrees(m.at([1.0 + op.STEP_RISE_S, 3.0])),
                               [[15, -10, 20], [15, -10, 20]], atol=1e-12)
    # the default stays the former 1 ms step
    old = op.step_motion()
    assert old.t.tolist() == [0.0, 1.0, 1.001, 6.0]
    with pytest.raises(ValueError, match="rise_s"):
        op.step_motion(rise_s=0.0)
