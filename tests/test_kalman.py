"""Tests of thesis_lib.estimators.kalman against independent references.

References: a literal transcription of the Appendix C sketch (``kalmanFilterX``) written
here statement by statement; the printed matrix equations 3.25–3.31 evaluated with numpy
matrices; filterpy's ``KalmanFilter``; signals with a known truth and a known gyro bias.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from thesis_lib.estimators import kalman as K
from thesis_lib.core.angles import wrap_angle_f32

# ----------------------------------------------------------------------------------------
# references
# ----------------------------------------------------------------------------------------


def sketch_transcription(acc_angles, gyro_rates, dts, f=float):
    """Appendix C ``kalmanFilterX`` copied line by line (globals → local variables).

    ``f`` is the float type (``np.float32`` for the AVR ``float``).
    """
    Q_angle = f(0.003)
    Q_gyro = f(0.03)
    R_angle = f(0.23 * 0.23)
    x_bias = f(0)
    XP_00, XP_01, XP_10, XP_11 = f(0.01), f(0), f(0), f(0.01)
    KFangleX = f(0.0)
    out, Ps = [], []
    for accAngleX, gyroRate, DT in zip(acc_angles, gyro_rates, dts):
        accAngleX, gyroRate, DT = f(accAngleX), f(gyroRate), f(DT)
        KFangleX += DT * (gyroRate - x_bias)

        XP_00 += - DT * (XP_10 + XP_01) + XP_11 * DT * DT + Q_angle * Q_angle
        XP_01 += - DT * XP_11
        XP_10 += - DT * XP_11
        XP_11 += + Q_gyro * Q_gyro * DT

        y = accAngleX - KFangleX
        S = XP_00 + R_angle
        K_0 = XP_00 / S
        K_1 = XP_10 / S

        KFangleX += K_0 * y
        x_bias += K_1 * y
        XP_00 -= K_0 * XP_00
        XP_01 -= K_0 * XP_01
        XP_10 -= K_1 * XP_00
        XP_11 -= K_1 * XP_01
        out.append(KFangleX)
        Ps.append((XP_00, XP_01, XP_10, XP_11, x_bias))
    return np.array(out, dtype=float), np.array(Ps, dtype=float)


def matrix_equations(z, rate, dts, Qfun, R, P0=(0.01, 0.01), x0=(0.0, 0.0)):
    """Eq 3.25–3.31 as printed, with numpy matrices; ``Qfun(dt)`` returns the 2×2 Q."""
    x = np.array([[x0[0]], [x0[1]]], dtype=float)
    P = np.diag(P0).astype(float)
    H = np.array([[1.0, 0.0]])
    out = []
    for zk, uk, dt in zip(z, rate, dts):
        A = np.array([[1.0, -dt], [0.0, 1.0]])
        B = np.array([[dt], [0.0]])
        x = A @ x + B * uk                                  # 3.25
        P = A @ P @ A.T + Qfun(dt)                          # 3.26
        y = zk - (H @ x)[0, 0]                              # 3.27
        S = (H @ P @ H.T)[0, 0] + R                         # 3.28
        Kk = P @ H.T / S                                    # 3.29
        x = x + Kk * y                                      # 3.30
        P = (np.eye(2) - Kk @ H) @ P                        # 3.31
        out.append(x[0, 0])
    return np.array(out)


def synthetic(n=600, dt=0.02, bias=0.05, seed=1, amp=0.6, noise=0.04, gyro_noise=0.01):
    """Sinusoidal angle, gyro = true rate + constant bias + noise, measurement = angle + noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    w = 2 * np.pi * 0.3
    truth = amp * np.sin(w * t)
    rate_true = amp * w * np.cos(w * t)
    gyro = rate_true + bias + gyro_noise * rng.standard_normal(n)
    z = truth + noise * rng.standard_normal(n)
    return t, truth, z, gyro


# ----------------------------------------------------------------------------------------
# thesis form = the sketch
# ----------------------------------------------------------------------------------------


def test_thesis_form_equals_literal_sketch_float64():
    _, _, z, g = synthetic(n=200)
    dts = 0.02 + 0.01 * np.random.default_rng(3).random(200)   # DT measured per loop
    ref, refP = sketch_transcription(z, g, dts)
    kf = K.AngleKalman()                                       # defaults = the sketch
    got = []
    for zi, gi, di in zip(z, g, dts):
        got.append(kf.step(zi, gi, di))
    np.testing.assert_array_equal(np.array(got), ref)
    np.testing.assert_array_equal([kf.P00, kf.P01, kf.P10, kf.P11, kf.bias], refP[-1])


def test_thesis_form_equals_literal_sketch_float32_bitwise():
    _, _, z, g = synthetic(n=150, seed=5)
    dts = np.full(150, 0.05)
    ref, refP = sketch_transcription(z, g, dts, f=np.float32)
    kf = K.AngleKalman(dtype=np.float32)
    got = np.array([kf.step(zi, gi, di) for zi, gi, di in zip(z, g, dts)])
    np.testing.assert_array_equal(got, ref)
    assert isinstance(kf.P10, np.float32)
    # float32 and float64 runs differ only by rounding
    ref64, _ = sketch_transcription(z, g, dts)
    assert np.max(np.abs(got - ref64)) < 1e-5
    assert np.max(np.abs(got - ref64)) > 0


def test_thesis_inplace_update_matches_closed_form_and_is_asymmetric():
    """P10 ← P̄10 − K1·P̄00·(1−K0), P11 ← P̄11 − K1·P̄01·(1−K0): the sketch's overwrite."""
    kf = K.AngleKalman()
    kf.step(0.1, 0.0, 0.05)
    dt = 0.05
    p00, p01, p10, p11 = kf.P00, kf.P01, kf.P10, kf.P11
    # prior by hand
    q00, q11 = 0.003 ** 2, 0.03 ** 2 * dt
    b00 = p00 - dt * (p10 + p01) + p11 * dt * dt + q00
    b01, b10, b11 = p01 - dt * p11, p10 - dt * p11, p11 + q11
    S = b00 + 0.23 ** 2
    k0, k1 = b00 / S, b10 / S
    kf.step(0.12, 0.0, dt)
    assert kf.P10 == pytest.approx(b10 - k1 * b00 * (1 - k0), rel=1e-12)
    assert kf.P11 == pytest.approx(b11 - k1 * b01 * (1 - k0), rel=1e-12)
    assert kf.P01 == pytest.approx(b01 - k0 * b01, rel=1e-12)
    # after many steps P is no longer symmetric (the textbook P always is)
    for _ in range(200):
        kf.step(0.1, 0.0, dt)
    assert abs(kf.P10 - kf.P01) > 1e-6 * abs(kf.P01)
    std = K.AngleKalman(form="thesis_corrected")
    for _ in range(202):
        std.step(0.1, 0.0, dt)
    assert std.P10 == pytest.approx(std.P01, rel=1e-12)


def test_process_noise_conventions():
    dt = 0.02
    assert K.process_noise("thesis", 0.003, 0.03, dt) == pytest.approx((0.003 ** 2, 0.03 ** 2 * dt))
    assert K.process_noise("equations", 0.003, 0.03, dt) == pytest.approx(
        (0.003 ** 2 * dt, 0.03 ** 2 * dt))
    assert K.process_noise("lauszus", 0.001, 0.003, dt) == pytest.approx((0.001 * dt, 0.003 * dt))


# ----------------------------------------------------------------------------------------
# textbook forms: printed equations, filterpy
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("form, Qfun", [
    ("equations", lambda dt: np.diag([0.003 ** 2, 0.03 ** 2]) * dt),         # Eq 3.18 + 3.26
    ("thesis_corrected", lambda dt: np.diag([0.003 ** 2, 0.03 ** 2 * dt])),   # sketch's Q
    ("lauszus", lambda dt: np.diag([0.003, 0.03]) * dt),
])
def test_standard_forms_equal_matrix_equations(form, Qfun):
    _, _, z, g = synthetic(n=300, seed=2)
    dts = 0.01 + 0.02 * np.random.default_rng(7).random(300)
    ref = matrix_equations(z, g, dts, Qfun, 0.23 ** 2)
    got = K.AngleKalman(form=form).run(z, g, dts)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)


def test_thesis_form_differs_from_equations_as_printed():
    """The sketch's Q (no Δt on Q_angle²) and overwrite make it a different filter."""
    _, _, z, g = synthetic(n=500)
    dt = 0.02
    thesis = K.AngleKalman(form="thesis").run(z, g, dt)
    eq = K.AngleKalman(form="equations").run(z, g, dt)
    corr = K.AngleKalman(form="thesis_corrected").run(z, g, dt)
    assert np.max(np.abs(thesis - eq)) > 1e-3
    assert np.max(np.abs(thesis - corr)) > 1e-7        # the overwrite alone changes the output


@pytest.mark.parametrize("form", ["lauszus", "equations", "thesis_corrected"])
@pytest.mark.parametrize("init", ["zero", "first"])
def test_filterpy_agrees(form, init):
    _, _, z, g = synthetic(n=400, seed=4)
    dts = np.where(np.arange(400) % 50 < 25, 0.02, 0.03)     # Δt changes during the run
    qa, qg, r = (0.001, 0.003, 0.03) if form == "lauszus" else (0.003, 0.03, 0.23 ** 2)
    ours = K.AngleKalman(qa, qg, r, form=form, init=init).run(z, g, dts)
    fp = K.run_filterpy(z, g, dts, qa, qg, r, form=form, init=init)
    np.testing.assert_allclose(ours, fp, rtol=0, atol=1e-10)


def test_filterpy_cannot_take_inplace_form_and_thesis_differs_from_it():
    with pytest.raises(ValueError, match="in-place"):
        K.make_filterpy(form="thesis")
    _, _, z, g = synthetic(n=400)
    fp = K.run_filterpy(z, g, 0.02, form="thesis_corrected")
    th = K.AngleKalman(form="thesis").run(z, g, 0.02)
    assert np.max(np.abs(fp - th)) > 1e-7


# ----------------------------------------------------------------------------------------
# batch = scalar
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("form", sorted(K.FORMS))
@pytest.mark.parametrize("init", ["zero", "first"])
def test_batch_equals_scalar(form, init):
    rng = np.random.default_rng(11)
    n = 250
    z = np.column_stack([synthetic(n, seed=s)[2] for s in (1, 2)]
                        + [K.wrap_angle(np.linspace(2.5, 4.0, n) + 0.05 * rng.standard_normal(n))])
    g = np.column_stack([synthetic(n, seed=s)[3] for s in (1, 2)] + [np.full(n, 1.5 / (n * 0.02))])
    dts = 0.015 + 0.01 * rng.random(n)
    qa = np.array([0.003, 0.0003, 0.03])
    qg = np.array([0.03, 0.003, 0.3])
    r = np.array([0.23 ** 2, 0.05, 0.01])
    wrap = [False, False, True]
    res = K.run_batch(z, g, dts, qa, qg, r, form=form, init=init, wrap=wrap, return_all=True)
    assert res.angle.shape == (n, 3, 3)
    for p in range(3):
        for a in range(3):
            kf = K.AngleKalman(qa[p], qg[p], r[p], form=form, init=init, wrap=wrap[a])
            ang = kf.run(z[:, a], g[:, a], dts)
            np.testing.assert_allclose(res.angle[:, p, a], ang, rtol=0, atol=1e-12)
            assert res.bias[-1, p, a] == pytest.approx(kf.bias, abs=1e-12)
        np.testing.assert_allclose(res.P[p], kf.P, rtol=1e-12, atol=0)
        np.testing.assert_allclose(res.K[p], kf.K, rtol=1e-12, atol=0)


def test_batch_equals_scalar_after_covariance_fixed_point():
    """Constant dt: the batch stops updating P once it is a bitwise fixed point."""
    _, _, z, g = synthetic(n=3000, dt=0.01)
    qa, qg = np.array([0.003, 0.01]), np.array([0.03, 0.1])
    c = K._prepare(z, g, 0.01, qa, qg, 0.23 ** 2, "lauszus", "zero", False, K.P0_THESIS)
    for _ in K._engine(c):
        pass
    assert 0 < c["_frozen_at"] < 2999        # exercised: the rest of the run skips P
    got = K.run_batch(z, g, 0.01, qa, qg, 0.23 ** 2, form="lauszus")
    for p in range(2):
        ref = K.AngleKalman(qa[p], qg[p], 0.23 ** 2, form="lauszus").run(z, g, 0.01)
        np.testing.assert_allclose(got[:, p], ref, rtol=0, atol=1e-12)


def test_batch_1d_shape_and_iter_batch():
    _, _, z, g = synthetic(n=100)
    out = K.run_batch(z, g, 0.02, [0.003, 0.01], 0.03, 0.23 ** 2)
    assert out.shape == (100, 2)
    last = None
    for k, ang, _b in K.iter_batch(z, g, 0.02, [0.003, 0.01], 0.03, 0.23 ** 2):
        last = ang.copy()
    np.testing.assert_array_equal(last[:, 0], out[-1])


@settings(max_examples=25, deadline=None)
@given(qa=st.floats(1e-5, 0.5), qg=st.floats(1e-5, 1.0), r=st.floats(1e-4, 1.0),
       dt=st.floats(1e-3, 0.2), form=st.sampled_from(sorted(K.FORMS)))
def test_batch_equals_scalar_property(qa, qg, r, dt, form):
    _, _, z, g = synthetic(n=40, seed=9)
    ref = K.AngleKalman(qa, qg, r, form=form).run(z, g, dt)
    got = K.run_batch(z, g, dt, qa, qg, r, form=form)[:, 0]
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)


# ----------------------------------------------------------------------------------------
# wrap-around, initialisation, convergence
# ----------------------------------------------------------------------------------------


def test_wrap_angle_range():
    a = np.array([-np.pi, np.pi, 3 * np.pi, -3 * np.pi + 1e-9, 0.0, 7.0, -7.0])
    w = K.wrap_angle(a)
    assert np.all(w > -np.pi) and np.all(w <= np.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-9)
    assert K.wrap_angle(np.pi) == np.pi and K.wrap_angle(-np.pi) == np.pi


def test_yaw_wraparound_tracks_through_pi():
    """Yaw turning steadily through ±π: wrapped filter keeps tracking; unwrapped one jumps."""
    dt, n = 0.02, 1000
    t = np.arange(n) * dt
    truth_unwrapped = 2.5 + 0.1 * t                           # crosses π at t ≈ 6.4 s
    rng = np.random.default_rng(0)
    z = K.wrap_angle(truth_unwrapped + 0.02 * rng.standard_normal(n))
    g = np.full(n, 0.1)
    kw = K.AngleKalman(wrap=True, init="first")
    out_w = kw.run(z, g, dt)
    err_w = K.wrap_angle(out_w - truth_unwrapped)
    assert np.all(np.abs(err_w) < 0.05)
    assert np.all(out_w > -np.pi) and np.all(out_w <= np.pi)
    out_n = K.AngleKalman(wrap=False, init="first").run(z, g, dt)
    err_n = K.wrap_angle(out_n - truth_unwrapped)
    assert np.max(np.abs(err_n)) > 0.5                       # the 2π innovation transient


def test_init_first_and_zero():
    _, _, z, g = synthetic(n=50)
    kf = K.AngleKalman(init="first")
    assert kf.step(z[0], g[0], 0.02) == pytest.approx(z[0], abs=1e-15)
    assert kf.bias == pytest.approx(g[0], abs=1e-15)
    kz = K.AngleKalman(init="zero")
    a0 = kz.step(z[0], g[0], 0.02)
    prior = 0.02 * g[0]
    p00 = 0.01 + 0.01 * 0.02 ** 2 + 0.003 ** 2            # P0 + Δt²·P11 + Q_angle²
    assert a0 == pytest.approx(prior + p00 / (p00 + 0.23 ** 2) * (z[0] - prior), rel=1e-12)
    kz.reset()
    assert (kz.angle, kz.bias, kz.n_steps) == (0.0, 0.0, 0)


def test_init_first_removes_startup_transient_at_rest():
    """§5.3.2: sensor at rest with a gyro bias — starting from the first readings avoids the
    initial divergence of the zero-initialised filter."""
    rng = np.random.default_rng(2)
    n, dt, bias, angle = 1500, 0.02, 0.08, 0.3
    z = angle + 0.02 * rng.standard_normal(n)
    g = bias + 0.005 * rng.standard_normal(n)
    e_zero = np.abs(K.AngleKalman(init="zero").run(z, g, dt) - angle)
    e_first = np.abs(K.AngleKalman(init="first").run(z, g, dt) - angle)
    assert e_first[:200].max() < 0.1
    assert e_zero[:200].max() > 0.2


@pytest.mark.parametrize("form", sorted(K.FORMS))
def test_converges_to_truth_and_bias(form):
    t, truth, z, g = synthetic(n=4000, dt=0.01, bias=0.07, noise=0.05)
    qa, qg, r = (0.003 ** 2 / 0.01, 0.03 ** 2, 0.05 ** 2) if form == "lauszus" else (0.003, 0.03,
                                                                                 0.05 ** 2)
    res = K.run_batch(z, g, 0.01, qa, qg, r, form=form, return_all=True)
    out, bias = res.angle[:, 0], res.bias[:, 0]
    late = t > 20
    rmse = np.sqrt(np.mean((out[late] - truth[late]) ** 2))
    rmse_meas = np.sqrt(np.mean((z[late] - truth[late]) ** 2))
    assert rmse < 0.5 * rmse_meas
    assert np.mean(bias[late]) == pytest.approx(0.07, abs=0.005)


# ----------------------------------------------------------------------------------------
# bad input
# ----------------------------------------------------------------------------------------


def test_bad_inputs():
    with pytest.raises(ValueError, match="unknown Kalman form"):
        K.AngleKalman(form="textbook")
    with pytest.raises(ValueError, match="unknown init"):
        K.AngleKalman(init="mean")
    with pytest.raises(ValueError, match="q_angle"):
        K.AngleKalman(q_angle=-1)
    with pytest.raises(ValueError, match="r_angle"):
        K.AngleKalman(r_angle=0.0)
    with pytest.raises(ValueError, match="dtype"):
        K.AngleKalman(dtype=np.int32)
    kf = K.AngleKalman()
    with pytest.raises(ValueError, match="step 0.*finite"):
        kf.step(math.nan, 0.0, 0.02)
    with pytest.raises(ValueError, match="dt must be finite and >= 0"):
        kf.step(0.0, 0.0, -0.01)
    kf.step(0.0, 0.0, 0.0)          # DT = 0 happens in the sketch (millis() resolution)
    z = np.zeros(10)
    with pytest.raises(ValueError, match="rate shape"):
        K.run_batch(z, np.zeros(9), 0.02)
    bad = z.copy()
    bad[4] = np.nan
    with pytest.raises(ValueError, match=r"z\[4\] is not finite"):
        K.run_batch(bad, z, 0.02)
    with pytest.raises(ValueError, match=r"dt\[3\]"):
        K.run_batch(z, z, np.r_[0.02, 0.02, 0.02, -1.0, np.full(6, 0.02)])
    with pytest.raises(ValueError, match="dt must be a scalar or shape"):
        K.run_batch(z, z, np.full(5, 0.02))
    with pytest.raises(ValueError):
        K.run_batch(z, z, 0.02, q_angle=[0.1, 0.2], q_gyro=[0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="non-decreasing"):
        K.dt_from_timestamps([0.0, 0.1, 0.05, 0.2])


def test_dt_from_timestamps_sketch_lag():
    t = np.array([0.0, 0.01, 0.03, 0.06])
    np.testing.assert_allclose(K.dt_from_timestamps(t), [0.05, 0.01, 0.02, 0.03])
    np.testing.assert_allclose(K.dt_from_timestamps(t, sketch_lag=True), [0.05, 0.05, 0.01, 0.02])


def test_float32_wrap_by_whole_turns():
    kf = K.AngleKalman(wrap=True, dtype=np.float32, init="first")
    a = kf.step(3.1, 0.0, 0.01)
    assert isinstance(kf.angle, np.float32) and a == pytest.approx(3.1, abs=1e-6)
    for _ in range(50):
        a = kf.step(-3.1, 0.0, 0.01)            # measurement just across -pi
    assert -np.pi < a <= np.pi
    assert abs(K.wrap_angle(a - (-3.1))) < 0.05
    assert wrap_angle_f32(np.float32(-np.pi)) == np.float32(np.pi)      # (-pi, pi]
    assert wrap_angle_f32(np.float32(7.0)) == np.float32(np.float32(7.0) - np.float32(2 * np.pi))


def test_batch_wrap_all_axes_equals_scalar():
    """wrap=True on every axis (the batch's all-columns wrap path) equals the scalar filter."""
    n, dt = 800, 0.02
    t = np.arange(n) * dt
    rng = np.random.default_rng(12)
    truth = np.column_stack([2.9 + 0.15 * t, -2.9 - 0.12 * t])        # both cross ±π
    z = K.wrap_angle(truth + 0.03 * rng.standard_normal((n, 2)))
    g = np.tile([0.15, -0.12], (n, 1)) + 0.01 * rng.standard_normal((n, 2))
    got = K.run_batch(z, g, dt, [0.003, 0.01], [0.03, 0.1], 0.23 ** 2, wrap=True)
    for p, (qa, qg) in enumerate(((0.003, 0.03), (0.01, 0.1))):
        for a in range(2):
            ref = K.AngleKalman(qa, qg, wrap=True).run(z[:, a], g[:, a], dt)
            np.testing.assert_allclose(got[:, p, a], ref, rtol=0, atol=1e-12)
    assert np.all(np.abs(got) <= np.pi)
