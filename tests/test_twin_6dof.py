"""The emulated GY-87 plays a six-degree-of-freedom scenario (issue 19): the accelerometer and
gyroscope counts the real firmware streams (``S`` rows, through the ELF on simavr) follow the
scenario's specific force and body rates — not a body at rest on the same attitude. The
reference is the scenario itself (thesis_lib.data.sea's analytic specific force at a 15 m
lever arm) through the sketch's conditioning constants (Appendix C) written out here."""
from __future__ import annotations

import subprocess

import numpy as np
import pytest

from thesis_lib.core import hardware
from thesis_lib.data import sea
from thesis_lib.devices import twin as twin_mod

G = 9.80665


@pytest.fixture(scope="module", autouse=True)
def built():
    twin_mod.build()


def _counts(f, w):
    """Noise-free counts of a specific force f (m/s², body) and rate w (rad/s): Appendix C for
    the accelerometer, a real MPU6050's 131 LSB/(°/s) (datasheet) for the gyro."""
    g = f / G
    k = 131.0 * 180.0 / np.pi
    return np.column_stack([16400 * g[:, 0] + 200, 16500 * g[:, 1] + 200, 16600 * g[:, 2] - 800,
                            k * w[:, 0], k * w[:, 1], k * w[:, 2]])


@pytest.mark.slow
def test_streamed_counts_follow_the_scenarios_specific_force(tmp_path):
    from thesis_lib.devices.prototype import Prototype

    m = sea.ShipMotion.envelope(roll_deg=10.0, pitch_deg=6.0, yaw_deg=3.0, heave_g=0.3)
    arm = (1.0, -0.5, 15.0)
    path = m.write_scenario(tmp_path / "env.txt", 15.0, 0.01, lever_arm_m=arm)
    with Prototype.open(port="emulated", lockstep=True, scenario=path, noise=(0, 0, 0),
                        gyro_bias=(0, 0, 0), ack=False) as proto:
        rec = proto.record(8.0, hz=10)
    t = rec.t_us * 1e-6                        # micros() since the reset = scenario time
    assert len(t) > 70 and t[0] > 0.1 and t[-1] < 15.0
    f, w = m.imu(t, arm)
    want = _counts(f, w)
    # the firmware's words (+-8 g, +-2000 deg/s) as counts at the thesis's ranges (x4, x8)
    got = np.column_stack(hardware.thesis_counts(rec.acc, rec.gyr)).astype(float)
    # the counts are sampled when the firmware's read starts, a few ms before t_us:
    # 5 ms of this motion moves them by < 40 counts (accel) and a few (gyro: 5 seen at a real
    # chip's 7506 counts per rad/s), and a word
    # rounds them by up to half its 4 (accel) and 8 (gyro) counts
    err = np.abs(got - want)
    assert err[:, :3].max() < 60 + 2, err[:, :3].max(axis=0)
    assert err[:, 3:].max() < 15 + 4, err[:, 3:].max(axis=0)
    # and a body at rest on the same attitude would read something else entirely
    rest = _counts(_rest(m.attitude(t)), w)
    assert np.abs(got[:, :3] - rest[:, :3]).max() > 1500


def _rest(att):
    """Specific force of a body at rest, m/s²: Rᵀ (0, 0, g)."""
    cr, sr, cp, sp = np.cos(att[:, 0]), np.sin(att[:, 0]), np.cos(att[:, 1]), np.sin(att[:, 1])
    return G * np.column_stack([-sp, cp * sr, cp * cr])


def test_six_dof_scenario_file_errors_name_line_and_columns(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("0 0 0 0 0 0 9.8 0 0 0\n0.1 0 0 0 0 0 9.8 0 0\n")
    r = subprocess.run([str(twin_mod.TWIN_BIN), "--scenario", str(bad), str(twin_mod.DEFAULT_ELF)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert f"{bad}:2: expected 10 columns" in r.stderr and "fx fy fz" in r.stderr
