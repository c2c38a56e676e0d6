"""Numbers quoted in notebook 05's prose, recomputed (``<span id="claim-…">``, ``nbclaims``).

References: SciPy's ``shapiro`` for our Shapiro–Wilk, Royston's coefficients and the identity
2Σa_i² = 1 for the thesis's tables, the real sunsided recording for the noise, and the unit
conversion rad → deg for R.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from claim_rounding import assert_quoted, quoted
from scipy import stats

from thesis_lib.estimators import normality
from thesis_lib.classroom import nb05
from thesis_lib.studies import noise

NB = "05_sensor_noise_shapiro"


def test_gyro_bias() -> None:
    from thesis_lib.data import datasets

    gyr = datasets.load_sunsided("unmoved").to_recording().gyr
    bias = gyr.mean(axis=0) / 131.0                    # 131 LSB/(deg/s), MPU6050 datasheet
    for k, axis in enumerate("xyz"):
        assert_quoted(bias[k], NB, f"gyro_bias_{axis}")


def test_agreement_with_scipy_within_the_quoted_bounds() -> None:
    agree = noise.agreement_with_scipy()
    assert agree["max_dw"] < quoted(NB, "scipy_dw_bound")[0]
    assert agree["max_dp"] < quoted(NB, "scipy_dp_bound")[0]


def test_noise_at_rest_200() -> None:
    res = nb05.shapiro_on_rest(200, start=2000)
    assert np.all(res["p"] > 0.05)                     # "all three angles pass"
    for k, axis in enumerate(("roll", "pitch", "yaw")):
        assert_quoted(res["std_deg"][k], NB, f"std_{axis}_200")
    assert_quoted(res["std_deg"][2] / res["std_deg"][:2].mean(), NB, "yaw_over_tilt")
    assert np.all(nb05.shapiro_on_rest(50, start=1000)["p"] > 0.05)


def test_appendix_a_tables() -> None:
    assert_quoted(normality.thesis_coefficients(38)[18], NB, "a38_19")
    assert normality.royston_coefficients(38)[::-1][18] < 0.01
    rounding = noise.coefficient_rounding()
    assert_quoted(max(abs(r["sum_sq"] - 1) for r in rounding), NB, "sumsq_miss", scale=100)
    assert_quoted(max(r["worst"] for r in rounding), NB, "a_worst")


def test_table_method_effect() -> None:
    e = noise.table_method_effect()
    assert_quoted(e["dw_sd"], NB, "dw_sd")
    assert_quoted(e["dw_max"], NB, "dw_max")
    assert_quoted(e["flipped"], NB, "flipped_percent", scale=100)
    assert_quoted(e["reject_thesis"], NB, "reject_thesis_percent", scale=100)
    assert e["reject_thesis"] < 0.05 and e["reject_thesis_exp"] == 1.0


def test_table11_against_royston() -> None:
    at = noise.royston_p_at_table11((10, 20, 50))
    i05, i50 = list(at["levels"]).index(0.05), list(at["levels"]).index(0.5)
    assert all(abs(at["p"][n][i05] - 0.05) < 0.005 for n in (10, 20))   # "about the level"
    assert_quoted(at["p"][50][i05], NB, "p_at_5pct_n50")
    assert_quoted(at["p"][50][i50], NB, "p_at_median_n50")


def test_units_of_r() -> None:
    assert_quoted(math.degrees(0.23), NB, "r_sigma_deg")
    assert_quoted((0.23 ** 2) / math.radians(0.23) ** 2, NB, "r_factor")


def test_shapiro_on_rest_matches_scipy() -> None:
    x = np.degrees(nb05.rest_angles()[1000:1050])
    res = nb05.shapiro_on_rest(50, start=1000)
    for k in range(3):
        ref = stats.shapiro(x[:, k])
        assert res["W"][k] == pytest.approx(ref.statistic, abs=1e-6)
        assert res["p"][k] == pytest.approx(ref.pvalue, abs=2e-5)
