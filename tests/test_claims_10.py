"""Numbers and statements of notebook 10's prose, recomputed: the onboard filter against VQF
(the ratio of total RMSEs, BROAD's metric) on the tuning and held-out trials, and the
translation case of section 3 (the teaching filters against the onboard filter and VQF, scored
against BROAD's motion-capture truth)."""
from __future__ import annotations

import numpy as np
import pytest
from claim_rounding import assert_quoted

from thesis_lib.classroom import nb10
from thesis_lib.studies import estimators as study

NB = "10_estimators"


@pytest.fixture(scope="module")
def ratios() -> list[dict]:
    return study.ratio_summary(study.comparison(estimators=("vqf", "onboard")))


def _r(ratios, d, split=None):
    return [x["ratio"] for x in ratios if x["decimate"] == d and split in (None, x["split"])]


def test_median_target_holds_at_both_rates(ratios) -> None:
    for d, name in ((1, "median_ratio_285"), (6, "median_ratio_47")):
        assert np.median(_r(ratios, d)) <= 1.5
        assert_quoted(np.median(_r(ratios, d)), NB, name)
        assert np.median(_r(ratios, d, "tune")) <= 1.5
        assert np.median(_r(ratios, d, "held-out")) <= 1.5


def test_every_trial_target_holds_on_every_shipped_trial(ratios) -> None:
    """Section 5: the onboard filter of issue 19 is within 2x VQF on every shipped trial, the
    held-out ones of the split included; the prose quotes the worst held-out ratio."""
    for d, name in ((1, "worst_heldout_285"), (6, "worst_heldout_47")):
        assert max(_r(ratios, d, "tune")) <= 2.0
        worst = max(_r(ratios, d, "held-out"))
        assert worst <= 2.0
        assert_quoted(worst, NB, name)


def test_translation_breaks_the_naive_filters() -> None:
    """Section 3: the complementary filter, Mahony and Madgwick (default gains) tilt several
    times (here: at least 2×) more than the onboard filter and VQF over the movement."""
    d = nb10.filters_demo()
    incl = {k: v["inclination"] for k, v in d["rms_deg"].items()}
    good = max(incl["onboard"], incl["vqf"])
    assert min(incl["complementary"], incl["mahony"], incl["madgwick"]) > 2.0 * good
    # section 2.1's point is made on slow rotation (trial 02): there the gyro alone drifts more
    # than the complementary filter (on fast translation the complementary filter is the worse)
    slow = nb10.filters_demo("02_undisturbed_slow_rotation_B", names=("gyro only", "complementary"),
                             reference=())
    assert slow["rms_deg"]["gyro only"]["inclination"] > slow["rms_deg"]["complementary"]["inclination"]
    # the pushes are there: the specific force's norm leaves g by > 1 m/s² often
    assert np.mean(d["lin_acc"][d["scored"]] > 1.0) > 0.05
