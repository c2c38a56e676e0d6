"""Notebook 10's library side (thesis_lib.classroom.nb10): the exercise checks, the widget driven
headless, and the statements its prose makes about each demo, recomputed here."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from thesis_lib.classroom import nb10
from thesis_lib.studies import estimators as study


def test_exercise_checks() -> None:
    r = Rotation.from_euler("z", 20, degrees=True) * Rotation.from_euler("x", 10, degrees=True)
    assert nb10.check_total_error(r.magnitude() * 180 / math.pi)
    assert not nb10.check_total_error(30.0)
    res = nb10.check_total_error(...)
    assert not res and not res.answered
    # a pure turn about the vertical seen by a sensor rolled 60°: gz = 10 cos 60°
    w = Rotation.from_euler("x", 60, degrees=True).inv().apply([0, 0, 10.0])
    assert nb10.check_thesis_yaw_rate(w[2]) and not nb10.check_thesis_yaw_rate(10.0)
    assert not nb10.check_thesis_yaw_rate("five")


def test_widget_headless_matches_the_study() -> None:
    ui = nb10.make_widget()
    trial, est, rate = ui.widget.children[:3]
    trial.value, est.value, rate.value = "broad11", "fusion", 6
    out = ui.widget.result
    want = study.score("fusion", study.trial_data("broad11", 6))["total"]
    assert out["fusion_total_rmse"] == pytest.approx(want, rel=1e-9)
    assert out["vqf_total_rmse"] == pytest.approx(
        study.score("vqf", study.trial_data("broad11", 6))["total"], rel=1e-9)


def test_the_demos_show_what_the_prose_says() -> None:
    g = nb10.gimbal_demo()
    assert g["max_pitch_deg"] > 85 and g["roll_meas_err_deg"] > 45
    e = nb10.euler_rate_demo()
    assert e["median_final_deg"][0] > 5 * e["median_final_deg"][1]
    w = nb10.wrap_demo()
    assert w["nowrap_max_err_deg"] > 90 and w["wrap_max_err_deg"] < 20
    m = nb10.magnet_demo()
    assert m["rms_deg"]["Eq 3.11, true tilt"] > 3 * m["rms_deg"]["onboard"]
    assert m["rms_deg"]["thesis"] > m["rms_deg"]["Eq 3.11, true tilt"]
    # it skips a share of the field, and the share it skips is the disturbed one: there the
    # heading from the field itself (true tilt) is worse than where it corrects
    rej, h = m["rejected"], m["heading_err"]["Eq 3.11, true tilt"]
    ok = np.isfinite(h)
    assert rej.mean() > 0.1
    assert np.sqrt(np.mean(h[rej & ok] ** 2)) > 1.5 * np.sqrt(np.mean(h[~rej & ok] ** 2))
    la = nb10.linear_acc_demo()
    r = la["rms_deg"]
    assert r["accelerometer"] > r["thesis"] > 5 * r["onboard"]


def test_comparison_table_and_default_split() -> None:
    rows = study.comparison(["broad14"], skip=[(e, 1) for e in nb10.SLOW])
    assert {(r["estimator"], r["decimate"]) for r in rows} == (
        {(e, 6) for e in study.ESTIMATOR_NAMES}
        | {(e, 1) for e in study.ESTIMATOR_NAMES if e not in nb10.SLOW})
    text = nb10.table_text(rows, "47.6 Hz")
    assert text.splitlines()[1].startswith("14_undisturbed")
    ratio = float(text.splitlines()[1].split()[-1])
    by = {(r["estimator"], r["rate"]): r["total"] for r in rows}
    assert ratio == pytest.approx(by[("onboard", "47.6 Hz")] / by[("vqf", "47.6 Hz")], abs=0.01)
    assert np.isfinite(ratio)


def test_thesis_filter_claims_of_the_notebook() -> None:
    """Notebook 10, section 5: at 47.6 Hz the thesis filter is at least 5° off on every trial;
    with a magnet Mahony (ahrs defaults) drifts about as far (31, 32), with the 5 cm one
    farther (36)."""
    rows = study.comparison(estimators=("thesis",), decimations=(6,))
    assert min(r["total"] for r in rows) >= 5.0
    thesis = {r["trial"][:2]: r["total"] for r in rows}
    mahony = {t: study.score("mahony", study.trial_data(f"broad{t}", 6))["total"]
              for t in ("31", "32", "36")}
    assert mahony["36"] > thesis["36"]
    assert all(mahony[t] > 0.6 * thesis[t] for t in ("31", "32"))


def test_onboard_claim_on_the_weaker_attached_magnet() -> None:
    """Notebook 10, section 4: with 4 % norm/dip thresholds and a lasting field adopted as the
    new reference, the onboard filter stays within 1.5x VQF on held-out trial 36 (the earlier
    tight thresholds gave 2.7x), at both rates."""
    assert "36_disturbed_attached_magnet_5cm" in study.HELDOUT_TRIALS
    for d in study.DECIMATIONS:
        data = study.trial_data("broad36", d)
        ratio = study.score("onboard", data)["total"] / study.score("vqf", data)["total"]
        assert ratio <= 1.5, (d, ratio)


def test_filter_widget_headless_matches_filters_demo() -> None:
    ui = nb10.make_filter_widget()
    name, gain, trial = ui.widget.children[:3]
    name.value, gain.value, trial.value = "mahony", 10.0, "02_undisturbed_slow_rotation_B"
    got = ui.widget.result
    want = nb10.filters_demo("02_undisturbed_slow_rotation_B", names=("mahony",),
                             gain_scale=10.0, reference=("onboard",))["rms_deg"]
    assert got["mahony inclination RMSE"] == pytest.approx(want["mahony"]["inclination"])
    assert got["onboard heading RMSE"] == pytest.approx(want["onboard"]["heading"])


def test_lesson_demos() -> None:
    r = nb10.rest_demo("broad05")
    assert r["agreement"] > 0.99 and 0.2 < r["rest_fraction"] < 0.8
    assert nb10.reference_demo()["max_deg"] < 0.1
    seg = nb10.lesson_segment("broad02", move_s=10.0)
    t_move = seg["t"][seg["scored"]]
    assert seg["t"][-1] == pytest.approx(t_move[0] + 10.0, abs=0.05) and seg["t"][0] == 0.0
