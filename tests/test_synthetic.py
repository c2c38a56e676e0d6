"""Synthetic GY-87: seeded, labelled, known truth recovered through the sketch's conditioning."""
from __future__ import annotations

import math

import numpy as np
import pytest

from thesis_lib.sensors import attitude as S
from thesis_lib.data import synthetic as Y
from thesis_lib.core.angles import zyx_matrices
from thesis_lib.paths import DATA
from thesis_lib.data.recordings import load_recording


def test_seeded_and_labelled():
    m = Y.sinusoid([0.3, 0.2, 0.5], [0.1, 0.15, 0.05])
    a = Y.generate(m, 10.0, seed=7).recording
    b = Y.generate(m, 10.0, seed=7).recording
    c = Y.generate(m, 10.0, seed=8).recording
    assert a == b and not np.array_equal(a.acc, c.acc)
    assert a.synthetic and "seed=7" in a.metadata["source"]
    assert {"acc_range", "gyr_range", "mag_range", "units"} <= set(a.metadata)   # ranges/units


def test_noiseless_decode_recovers_truth():
    m = Y.combine(Y.sinusoid([0.4, 0.3, 1.0], [0.1, 0.13, 0.05]), Y.static(0.1, -0.1, 0.2))
    res = Y.generate(m, 20.0, 20.0, noise=False,
                     model=Y.SensorModel(gyro_bias=(0, 0, 0), gyro_bias_rw=0.0,
                                         mag_rate_hz=20.0))
    acc, gyr, mag = res.recording.conditioned()
    roll, pitch = S.tilt_from_accel(acc)
    yaw = S.heading_from_mag(mag, roll, pitch)
    tr = res.truth
    assert np.degrees(np.max(np.abs(roll - tr.roll))) < 0.01
    assert np.degrees(np.max(np.abs(pitch - tr.pitch))) < 0.01
    assert np.degrees(np.max(np.abs(np.angle(np.exp(1j * (yaw - tr.yaw)))))) < 0.5
    assert np.max(np.abs(gyr - tr.omega_body)) <= 0.5 / 2500 + 1e-12


def test_body_rate_against_rotation_matrix_derivative():
    # independent: [w]x = R^T dR/dt by central differences of Rz Ry Rx
    m = Y.sinusoid([0.5, 0.4, 1.2], [0.2, 0.3, 0.1], [0.1, 0.2, 0.3])
    t = np.linspace(0, 5, 41)
    h = 1e-6
    R = lambda tt: zyx_matrices(**dict(zip(("roll", "pitch", "yaw"), m(tt).T)))  # noqa: E731
    dR = (R(t + h) - R(t - h)) / (2 * h)
    W = np.einsum("nji,njk->nik", R(t), dR)
    w_ref = np.column_stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]])
    w = Y.euler_rates_to_body(m(t), m.rates(t))
    assert np.allclose(w, w_ref, atol=1e-6)


def test_noise_levels_and_bias_walk():
    model = Y.SensorModel(gyro_bias_rw=0.01)
    res = Y.generate(Y.static(), 600.0, 20.0, seed=3, model=model)
    rec, tr = res.recording, res.truth
    acc_counts = rec.acc.astype(float)
    expected = np.asarray(model.acc_noise) * np.asarray(S.SKETCH.acc_gain)
    assert np.allclose(acc_counts.std(0), expected, rtol=0.05)
    steps = np.diff(tr.gyro_bias, axis=0)
    assert np.allclose(steps.std(0), 0.01 * math.sqrt(1 / 20), rtol=0.05)
    gyr = S.condition_gyr(rec.gyr) - tr.gyro_bias
    assert np.allclose(gyr.std(0), model.gyr_noise, rtol=0.1)
    # magnetometer: a few quantisation levels only, like the real HMC5883L
    assert 5 <= len(np.unique(rec.mag[rec.mag_new, 0])) <= 15


def test_mpu6050_gyro_scale_is_three_times_too_large_through_sketch():
    m = Y.sinusoid([0.0, 0.0, 1.0], [0.0, 0.0, 0.2])
    model = Y.SensorModel(gyro_scale="mpu6050", gyro_bias=(0, 0, 0), gyro_bias_rw=0.0)
    res = Y.generate(m, 10.0, noise=False, model=model)
    g = S.condition_gyr(res.recording.gyr)[:, 2]
    w = res.truth.omega_body[:, 2]
    big = np.abs(w) > 0.3
    assert np.median(g[big] / w[big]) == pytest.approx(S.sketch_gyro_scale_error(), rel=1e-3)


def test_mag_rate_and_flags():
    res = Y.generate(Y.static(), 2.0, 100.0, model=Y.SensorModel(mag_rate_hz=15.0))
    rec = res.recording
    assert rec.mag_new.sum() == 30 and rec.mag_new[0]
    fresh = np.flatnonzero(rec.mag_new)
    assert np.allclose(np.diff(rec.t[fresh]), 1 / 15, atol=0.011)


def test_case_ii_is_appendix_b():
    m = Y.case_ii()
    k = np.arange(0, 71)
    ang = m(k.astype(float))
    s = 0.5 * np.sin(k * np.pi / 10)
    assert np.allclose(ang[:21, 2], s[:21]) and np.allclose(ang[21:41, 1], s[21:41])
    assert np.allclose(ang[41:61, 0], s[41:61]) and np.allclose(ang[61:], 0)


def test_figure33_disturbance():
    m = Y.figure33_motion()
    t = np.arange(0, 30, 0.05)
    acc = m.acceleration(t)
    knock = np.flatnonzero(np.abs(acc[:, 1]) > 0)
    assert knock.min() >= 350 and knock.max() <= 356
    assert np.max(np.abs(m(t)[:, 0])) == pytest.approx(math.radians(30), abs=math.radians(1))


def test_bad_arguments():
    with pytest.raises(ValueError):
        Y.generate(Y.static(), -1.0)
    with pytest.raises(ValueError, match="gyro_scale"):
        Y.generate(Y.static(), 1.0, model=Y.SensorModel(gyro_scale="x"))
    with pytest.raises(ValueError):
        Y.steps([1, 2], [[0, 0, 0]])


def test_data_files_regenerate_byte_identical(tmp_path):
    for p in Y.make_data_files(tmp_path):
        committed = DATA / p.name
        assert committed.read_bytes() == p.read_bytes(), p.name
    rec = load_recording(DATA / "synthetic_figure33.csv")
    assert rec.synthetic and rec.metadata["conditioning"] == "sketch"
