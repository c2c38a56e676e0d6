"""Numbers quoted in notebook 06's prose, recomputed (``<span id="claim-…">``, ``nbclaims``).

References: scipy's normal CDF for the ±σ band, BROAD's optical motion capture for every RMSE,
the real sunsided MPU6050 at rest for the noise and the bias, and the thesis's own tuning.
"""
from __future__ import annotations

import numpy as np
import pytest
from claim_rounding import assert_quoted, quoted
from scipy import stats

from thesis_lib.estimators import kalman, tuning
from thesis_lib.classroom import nb06
from thesis_lib.studies import kalman_forms, kalman_tuning

NB = "06_kalman_tuning"


def test_sigma_band() -> None:
    assert_quoted(stats.norm.cdf(1) - stats.norm.cdf(-1), NB, "sigma_band_percent", scale=100)


@pytest.fixture(scope="module")
def rest() -> tuning.FilterInputs:
    return tuning.rest_inputs()


@pytest.fixture(scope="module")
def cases(rest) -> dict:
    moving = tuning.broad_inputs(kalman_tuning.FIG_TRIAL)
    return kalman_tuning.tuning_cases(moving=moving, rest=rest)


def test_tuning_cases(cases: dict) -> None:
    deg = np.degrees
    assert_quoted(deg(cases["fig32"].rmse_window[0]), NB, "fig32_roll_rmse")
    assert cases["fig33"].rmse_window[0] < 0.1 * cases["fig32"].rmse_window[0]
    assert_quoted(deg(cases["fig35"].rest_std_meas[0]), NB, "rest_std_raw_roll")
    assert_quoted(deg(cases["fig35"].rest_std[0]), NB, "rest_std_fig35_roll")
    assert cases["fig34"].rest_std[0] > 1.5 * cases["fig35"].rest_std[0]      # more noise left
    # the body-rate model error: pitch in the window not better than the accelerometer's
    assert cases["fig35"].rmse_window[1] >= cases["fig35"].rmse_meas_window[1]


def test_knock_recovery_and_overshoot() -> None:
    ok, x3 = kalman_tuning.disturbance_case("conditioning"), kalman_tuning.disturbance_case("mpu6050")
    assert ok.metadata["synthetic"] == "yes"
    for case in ("fig33", "fig35", "fig34"):
        assert_quoted(ok.recovery[case], NB, f"recovery_{case}")
    assert_quoted(kalman_forms.knock_overshoot(ok), NB, "overshoot_ok")
    assert_quoted(kalman_forms.knock_overshoot(x3), NB, "overshoot_3x")
    assert np.isnan(x3.recovery["fig33"])                  # "never settles back within 1°"


def test_inplace_and_missing_dt() -> None:
    eff = kalman_forms.inplace_effect(kalman_forms.steady_state_gains((0.0044, 0.05)))
    bound = quoted(NB, "k0_inplace_bound")[0]
    assert all(abs(e["K0"]) * 100 < bound for e in eff.values())
    assert_quoted(abs(eff[0.0044]["K1"]), NB, "k1_inplace_fast", scale=100)
    assert_quoted(abs(eff[0.05]["K1"]), NB, "k1_inplace_slow", scale=100)
    assert_quoted(eff[0.0044]["printed_over_sketch_K0"], NB, "k0_printed_over_sketch")
    # independent: the overwrite is a different filter from filterpy's, the forms are the same
    agree = kalman_forms.filterpy_agreement()
    assert agree["thesis (in-place)"] > 1e-8 > max(agree[f] for f in kalman_forms.TEXTBOOK_FORMS)


def test_bias(rest) -> None:
    bias = kalman_tuning.bias_dynamics(rest)
    assert_quoted(np.degrees(bias.final_bias[0]), NB, "final_bias_x")
    assert_quoted(np.degrees(bias.final_bias[2]), NB, "final_bias_z")
    assert_quoted(np.degrees(bias.bias["zero"][:, 2].min()), NB, "yaw_bias_swing")
    assert_quoted(np.degrees(np.mean(rest.z[:, 2])), NB, "rest_heading")
    assert_quoted(bias.settle["first"][1], NB, "bias_settle_first_pitch")
    assert_quoted(bias.settle["zero"].min(), NB, "bias_settle_zero_min")
    assert_quoted(bias.settle["zero"].max(), NB, "bias_settle_zero_max")
    dts = [0.0044, 0.01, 0.02, 0.05, 0.1]
    sketch, printed = (kalman_tuning.bias_settling_vs_dt(dts),
                       kalman_tuning.bias_settling_vs_dt(dts, form="equations"))
    assert_quoted(sketch.min(), NB, "noisefree_sketch_min")
    assert_quoted(sketch.max(), NB, "noisefree_sketch_max")
    assert_quoted(printed.min(), NB, "noisefree_printed_min")
    assert_quoted(printed.max(), NB, "noisefree_printed_max")


@pytest.fixture(scope="module")
def table(rest) -> list[dict]:
    """The BROAD table; its quoted rows do not depend on the grid, so a one-point grid (the
    thesis's tuning) stands in for the search."""
    inputs = {n: tuning.broad_inputs(n)
              for n in kalman_tuning.TRAIN_TRIALS + kalman_tuning.HELD_OUT_TRIALS}
    grid = tuning.grid_search([inputs[n] for n in kalman_tuning.TRAIN_TRIALS], [0.003], [0.03])
    return kalman_tuning.evaluate(inputs, grid, r_measured=tuning.measured_r(rest))


@pytest.mark.slow
def test_broad_table(table: list[dict], rest) -> None:
    raw = {t: nb06.rmse_of(table, t, "acc/mag") for t in ("02", "11", "07", "32")}
    tilt = np.array([raw[t][:2] for t in raw])
    assert_quoted(tilt.min(), NB, "raw_tilt_min")
    assert_quoted(tilt.max(), NB, "raw_tilt_max")
    assert_quoted(min(raw["02"][2], raw["11"][2]), NB, "raw_yaw_undisturbed_min")
    assert_quoted(max(raw["02"][2], raw["11"][2]), NB, "raw_yaw_undisturbed_max")
    assert_quoted(raw["07"][2], NB, "raw_yaw_07")
    assert_quoted(raw["32"][2], NB, "raw_yaw_32")
    assert_quoted(nb06.rmse_of(table, "02", "thesis filter")[1], NB, "thesis_pitch_02")
    assert_quoted(nb06.rmse_of(table, "02", "beyond thesis: Euler-rate input, thesis")[1], NB,
                  "euler_pitch_02")
    assert_quoted(nb06.rmse_of(table, "02", "sketch as written")[0], NB, "sketch_roll_02")
    sd = np.degrees(np.sqrt(tuning.measured_r(rest)))
    assert_quoted(sd.min(), NB, "r_meas_min")
    assert_quoted(sd.max(), NB, "r_meas_max")
    # what the prose says about the filter against the raw angles and the measured R
    thesis, measr = nb06.train_mean(table, "thesis filter"), nb06.train_mean(table, "thesis s1, s2 with R")
    raw_mean = nb06.train_mean(table, "acc/mag")
    assert thesis[0] < raw_mean[0] and thesis[2] < raw_mean[2]
    assert np.all(np.abs(measr - raw_mean) < 0.1 * raw_mean)
    assert np.all(nb06.rmse_of(table, "07", "thesis filter") < raw["07"])
    assert np.all(nb06.rmse_of(table, "02", "  same, gyro") > nb06.rmse_of(table, "02", "thesis filter"))


def test_sketch_dt_lag() -> None:
    inp = tuning.broad_inputs(kalman_tuning.TRAIN_TRIALS[0])
    t_ms = np.floor((inp.t - inp.t[0]) * 1000) / 1000
    lagged = tuning.FilterInputs(inp.name, inp.t, inp.z, inp.rate,
                                 kalman.dt_from_timestamps(t_ms, sketch_lag=True), inp.truth,
                                 inp.mask)
    d = np.degrees(np.abs(tuning.batch_rmse(lagged, 0.003, 0.03) - tuning.batch_rmse(inp, 0.003, 0.03)))
    assert d.max() < quoted(NB, "dt_lag_bound")[0]


def test_search_grid_contains_the_thesis_values() -> None:
    for full in (False, True):
        qa, qg = nb06.study_grid(full)
        assert 0.003 in qa and 0.03 in qg
    assert nb06.study_grid(True)[0].size == 2 * nb06.study_grid(False)[0].size == 20
