"""Tests of thesis_lib.estimators.tuning on synthetic inputs with a known truth (the BROAD study itself
runs in notebook 06): RMSE, grid search against brute force, settling time, Euler-rate input
against the synthetic generator's body rates, the recording pipeline, the tuning cases."""
from __future__ import annotations

import numpy as np
import pytest

from thesis_lib.estimators import kalman as K
from thesis_lib.estimators import tuning as T
from thesis_lib.studies import kalman_tuning as KT


def _tuning_inputs(n=1500, dt=0.01, seed=3):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    truth = np.column_stack([K.wrap_angle(2.8 + 0.6 * t), 0.4 * np.sin(t), 0.3 * np.cos(0.7 * t)])
    rate = np.gradient(np.unwrap(truth, axis=0), dt, axis=0) + [0.05, -0.02, 0.01]
    z = K.wrap_angle(truth + 0.05 * rng.standard_normal((n, 3)))
    truth_nan = truth.copy()
    truth_nan[100:130] = np.nan                                  # optical dropout
    mask = t > 2.0
    return T.FilterInputs(name="synthetic test", t=t, z=z, rate=rate, dt=dt, truth=truth_nan,
                          mask=mask)


def test_rmse_wraps_and_skips_nan():
    est = np.array([np.pi - 0.01, 0.0, 1.0])
    tru = np.array([-np.pi + 0.01, np.nan, 1.0])
    assert T.rmse(est, tru) == pytest.approx(np.sqrt((0.02 ** 2 + 0) / 2))


def test_batch_rmse_equals_direct_computation():
    inp = _tuning_inputs()
    qa, qg = np.array([0.003, 0.01, 0.0003]), np.array([0.03, 0.001, 0.3])
    got = T.batch_rmse(inp, qa, qg, 0.05, wrap=T.WRAP_RPY)
    ang = K.run_batch(inp.z, inp.rate, inp.dt, qa, qg, 0.05, wrap=T.WRAP_RPY)     # (N, P, 3)
    ok = inp.mask & np.all(np.isfinite(inp.truth), axis=1)
    e = K.wrap_angle(ang[ok] - inp.truth[ok][:, None, :])
    np.testing.assert_allclose(got, np.sqrt(np.mean(e ** 2, axis=0)), rtol=1e-12)
    with pytest.raises(ValueError, match="no ground truth"):
        T.batch_rmse(T.FilterInputs("x", inp.t, inp.z, inp.rate, inp.dt), 0.003, 0.03)


def test_grid_search_best_is_brute_force_minimum():
    inp = _tuning_inputs(n=800)
    qa, qg = [0.001, 0.003, 0.01], [0.003, 0.03]
    g = T.grid_search([inp, inp], qa, qg, 0.05)
    assert g.rmse.shape == (2, 3, 2, 3)
    brute = np.array([[T.batch_rmse(inp, a, b, 0.05)[0] for b in qg] for a in qa])
    np.testing.assert_allclose(g.mean, brute, rtol=1e-12)
    for ax in range(3):
        i, j = np.unravel_index(np.argmin(brute[..., ax]), brute.shape[:2])
        assert g.best(ax)[:2] == (qa[i], qg[j])
    i, j = np.unravel_index(np.argmin(brute.mean(-1)), brute.shape[:2])
    assert g.best(None)[:2] == (qa[i], qg[j])


def test_settling_time_of_exponential():
    t = np.arange(0, 20, 0.001)
    x = 1 - np.exp(-t / 2.0)
    assert T.settling_time(t, x, tol=0.05, final=1.0) == pytest.approx(2.0 * np.log(20), abs=2e-3)
    assert np.isnan(T.settling_time(t, np.sin(t), tol=0.1, final=0.0))


def test_euler_rate_input_inverts_body_rates():
    """thesis_lib.data.synthetic maps Euler rates to body rates; euler_rate_input maps them back."""
    from thesis_lib.data import synthetic

    rng = np.random.default_rng(0)
    ang = np.column_stack([rng.uniform(-3, 3, 50), rng.uniform(-1.2, 1.2, 50), rng.uniform(-3, 3, 50)])
    rates = rng.standard_normal((50, 3))
    body = synthetic.euler_rates_to_body(ang, rates)
    inp = T.FilterInputs("x", np.arange(50.0), ang, body, 0.01)
    np.testing.assert_allclose(T.euler_rate_input(inp).rate, rates, atol=1e-9)


def test_recording_inputs_recover_truth_of_noise_free_synthetic():
    """Counts → Eq 5.1 → Eq 3.6/3.7/3.11 on a noise-free synthetic GY-87 gives the truth back;
    the filter then tracks it once it is fed Euler rates, and misses by ~1° with the sketch's
    body rates (the modelling error of Eq 3.24 away from level)."""
    from thesis_lib.data import synthetic

    motion = synthetic.sinusoid([0.3, 0.2, 0.5], [0.2, 0.3, 0.1], offset=(0.0, 0.0, 0.4))
    res = synthetic.generate(motion, 20.0, rate_hz=50.0, noise=False)
    inp = T.recording_inputs(res.recording)
    truth = res.truth.angles[np.asarray(res.recording.mag_valid, bool)]
    assert np.max(np.abs(T.angle_error(inp.z, truth))) < np.radians(1.0)
    np.testing.assert_allclose(inp.dt[1:], 0.02, atol=1e-6)
    late = inp.t > 8.0
    euler = T.run_filter(T.euler_rate_input(inp))
    body = T.run_filter(inp)
    assert np.all(T.rmse(euler[late], truth[late]) < np.radians(0.3))
    assert np.all(T.rmse(body[late], truth[late]) > np.radians(0.5))


def test_tuning_cases_batched_equal_single_runs():
    """The cases run side by side (zero-rate columns for figure 32) equal separate runs."""
    inp = _tuning_inputs(n=600)
    inp.truth = np.nan_to_num(inp.truth)
    rest = T.FilterInputs("rest", inp.t, inp.z * 0 + 0.1, inp.rate * 0 + 0.02, inp.dt)
    cases = KT.tuning_cases(moving=inp, rest=rest, window=(1.0, 5.0), rest_from=1.0)
    for name, c in cases.items():
        p = KT.THESIS_CASES[name]
        ref = T.run_filter(inp, p["q_angle"], p["q_gyro"], use_gyro=p["use_gyro"], init="first")
        w = (inp.t >= 1.0) & (inp.t <= 5.0)
        np.testing.assert_allclose(c.est, ref[w], atol=1e-12)
    with pytest.raises(KeyError, match="unknown tuning case"):
        KT.tuning_cases(["fig99"], moving=inp, rest=rest)


def test_evaluate_rows_and_measured_r():
    inp = _tuning_inputs(n=600)
    g = T.grid_search([inp], [0.001, 0.003], [0.003, 0.03], 0.05)
    rows = KT.evaluate({"synthetic test": inp, "other": inp}, g, gyro_scale_error=3.0,
                      r_measured=[1e-4, 1e-4, 4e-4])
    assert len(rows) == 2 * 9 and {r["split"] for r in rows} == {"train", "held-out"}
    by = {r["method"]: r for r in rows if r["split"] == "train"}
    ok = inp.mask & np.all(np.isfinite(inp.truth), axis=1)
    raw = np.degrees(T.rmse(inp.z[ok], inp.truth[ok]))
    assert [by["acc/mag only (Eq 3.6, 3.7, 3.11)"][a] for a in T.AXES] == pytest.approx(raw)
    ref = np.degrees(T.batch_rmse(inp, 0.003, 0.03, [1e-4, 4e-4]))
    got = by["thesis s1, s2 with R = measured variance"]
    assert (got["roll"], got["yaw"]) == pytest.approx((ref[0, 0], ref[1, 2]))
    with pytest.raises(ValueError, match="r_measured"):
        KT.evaluate({"x": inp}, g, r_measured=[1e-4, 0.0, 1e-4])
    rest = T.FilterInputs("rest", np.arange(100.0), np.ones((100, 3)) * [0, 1, 2], np.zeros((100, 3)), 1.0)
    np.testing.assert_allclose(T.measured_r(rest), 0.0, atol=1e-20)


def test_broad_inputs_decimation_keeps_the_integrated_rate():
    """Decimating by d keeps every d-th acc/mag angle and the block-mean gyro rate, so the
    integrated gyro angle (rate * dt summed) is the same as at the full rate."""
    full = T.broad_inputs("broad11")
    dec = T.broad_inputs("broad11", decimate=4)
    n = (len(full.t) // 4) * 4
    np.testing.assert_allclose(dec.z, full.z[3:n:4])
    np.testing.assert_allclose(dec.truth, full.truth[3:n:4], equal_nan=True)
    np.testing.assert_allclose(np.sum(dec.rate * dec.dt, axis=0),
                               np.sum(full.rate[:n] * full.dt, axis=0), rtol=1e-12, atol=1e-9)
    assert dec.dt == pytest.approx(4 * full.dt)
    with pytest.raises(ValueError, match="decimate"):
        T.broad_inputs("broad11", decimate=0)


def test_bias_settling_vs_dt_matches_scalar_filter():
    """Noise-free rest with a constant gyro bias: the batch helper's settling time equals the
    one read off the scalar AngleKalman's bias state (a separate implementation)."""
    bias, dt = np.radians(4.5), 0.05
    kf = K.AngleKalman()
    b = np.array([(kf.step(0.0, bias, dt), kf.bias)[1] for _ in range(int(40 / dt))])
    t = np.arange(1, b.size + 1) * dt
    ref = T.settling_time(t, b, tol=0.1 * bias, final=bias)
    assert 0.5 < ref < 10
    assert KT.bias_settling_vs_dt([dt])[0] == pytest.approx(ref, abs=1e-12)
    assert np.isnan(KT.bias_settling_vs_dt([dt], horizon=0.5)[0])    # not settled by then
