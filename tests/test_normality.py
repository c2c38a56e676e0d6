"""Shapiro-Wilk from first principles vs scipy.stats.shapiro, hand cases and the thesis tables."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from thesis_lib.estimators import normality as N


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 10, 11, 12, 20, 28, 50, 200, 1000, 5000])
def test_royston_matches_scipy(n):
    rng = np.random.default_rng(n)
    for draw in (rng.standard_normal, rng.exponential, lambda size: rng.uniform(size=size),
                 lambda size: rng.standard_t(3, size=size)):
        x = draw(size=n)
        w, p = N.shapiro_wilk(x, method="royston")
        ref = stats.shapiro(x)
        assert w == pytest.approx(ref.statistic, abs=1e-6)
        assert p == pytest.approx(ref.pvalue, abs=2e-5)


def test_hand_cases_n3():
    # n = 3: a = (-1/sqrt2, 0, 1/sqrt2); equally spaced -> W = 1; (0, 0, 1) -> W = 3/4, p = 0
    assert N.shapiro_wilk([1.0, 2.0, 3.0]) == pytest.approx((1.0, 1.0))
    w, p = N.shapiro_wilk([0.0, 0.0, 1.0])
    assert w == pytest.approx(0.75) and p == pytest.approx(0.0, abs=1e-12)
    # by hand: W = (a1 (x3 - x1))^2 / SS for x = (1, 2, 4): SS = 14/3, a1^2 = 1/2 -> 27/28
    assert N.shapiro_wilk([4.0, 1.0, 2.0]).W == pytest.approx(0.5 * 9 / (14 / 3))


def test_w_is_location_scale_invariant():
    x = np.random.default_rng(1).standard_normal(40)
    for m in ("royston", "thesis"):
        assert N.shapiro_wilk(3.7 * x - 12, m).W == pytest.approx(N.shapiro_wilk(x, m).W)


def test_thesis_tables_shape():
    table = N.thesis_coefficient_table()
    assert sorted(table) == list(range(28, 51))
    for n, a in table.items():
        assert a.size == (n + 1) // 2  # odd n also prints the middle 0.00
        assert np.all(np.diff(a[: n // 2 - 1]) <= 0.0 + 1e-12) or n == 38
        assert 2 * np.sum(a[: n // 2] ** 2) == pytest.approx(1.0, abs=0.03)
    levels, crit = N.thesis_critical_table()
    assert levels.tolist() == [0.01, 0.02, 0.05, 0.1, 0.5, 0.9, 0.95, 0.98, 0.99]
    assert sorted(crit) == list(range(5, 51))
    for w in crit.values():
        assert np.all(np.diff(w) >= 0)


def test_thesis_coefficients_close_to_royston():
    # the printed two-decimal a_i agree with Royston's approximation to within a few 0.01
    for n in N.THESIS_N:
        a = N.thesis_coefficients(n)
        r = N.royston_coefficients(n)[::-1][: n // 2]
        assert np.max(np.abs(a - r)) < 0.03, n


def test_thesis_lost_tables_raise():
    x = np.random.default_rng(2).standard_normal(27)
    with pytest.raises(N.ThesisTableError, match="lost"):
        N.shapiro_wilk(x, method="thesis")
    with pytest.raises(N.ThesisTableError, match="28...50"):
        N.shapiro_wilk(np.r_[x, x], method="thesis")


def test_thesis_p_interpolation_at_table_points():
    levels, crit = N.thesis_critical_table()
    for n in (5, 30, 50):
        for lev, w in zip(levels, crit[n]):
            p, bound = N.thesis_p_value(float(w), n)
            ties = levels[crit[n] == w]
            assert p == pytest.approx(ties.mean()) and bound == "="
    assert N.thesis_p_value(0.5, 50) == (0.01, "<")
    assert N.thesis_p_value(0.999, 50) == (0.99, ">")
    # halfway between the 0.05 and 0.1 points of n = 40 -> p = 0.075
    w = 0.5 * (0.940 + 0.949)
    assert N.thesis_p_value(w, 40)[0] == pytest.approx(0.075)


def test_thesis_method_close_to_scipy():
    rng = np.random.default_rng(3)
    for n in (28, 35, 50):
        for _ in range(20):
            x = rng.standard_normal(n)
            assert N.shapiro_wilk(x, "thesis").W == pytest.approx(stats.shapiro(x).statistic,
                                                                  abs=0.02)


def test_null_calibration():
    # under normality P(p < 0.05) = 0.05: 600 samples, binomial 4-sigma band
    rng = np.random.default_rng(4)
    for method, n in (("royston", 50), ("royston", 8), ("thesis", 50), ("swtest", 50)):
        ps = np.array([N.shapiro_wilk(rng.standard_normal(n), method).p for _ in range(600)])
        frac = np.mean(ps < 0.05)
        assert abs(frac - 0.05) < 4 * math.sqrt(0.05 * 0.95 / 600), (method, n, frac)


def test_power_against_exponential():
    rng = np.random.default_rng(5)
    for method in ("royston", "thesis", "swtest"):
        ps = [N.shapiro_wilk(rng.exponential(size=50), method).p for _ in range(50)]
        assert np.mean(np.array(ps) < 0.05) > 0.9


def test_shapiro_francia_statistic():
    x = np.random.default_rng(6).standard_t(2, size=60)
    m = stats.norm.ppf((np.arange(1, 61) - 0.375) / 60.25)
    r = stats.pearsonr(np.sort(x), m).statistic
    assert N.shapiro_francia(x).W == pytest.approx(r * r)
    # swtest switches to Shapiro-Francia for leptokurtic samples
    assert N.shapiro_wilk(x, "swtest") == N.shapiro_francia(x)


def test_bad_input():
    with pytest.raises(ValueError, match="at least 3"):
        N.shapiro_wilk([1.0, 2.0])
    with pytest.raises(ValueError, match="index 2"):
        N.shapiro_wilk([1.0, 2.0, np.nan, 4.0])
    with pytest.raises(ValueError, match="equal"):
        N.shapiro_wilk(np.ones(10))
    with pytest.raises(ValueError, match="unknown method"):
        N.shapiro_wilk(np.arange(10.0), "magic")


def test_noise_stats_against_numpy_and_scipy():
    x = np.random.default_rng(7).normal([1.0, -2.0, 160.0], [0.2, 0.2, 0.6], size=(60, 3))
    for st, k in zip(N.noise_stats(x), range(3)):
        assert st["std_deg"] == pytest.approx(np.std(x[:, k], ddof=1))
        assert st["p"] == pytest.approx(stats.shapiro(x[:, k]).pvalue, abs=2e-5)


def test_quantisation_and_window_rates():
    coarse = N.quantised_rejection_rate(0.8, 200, reps=60)
    assert coarse["quantised"] > 0.9 and coarse["continuous"] < 0.2 and coarse["levels"] < 10
    fine = N.quantised_rejection_rate(30.0, 50, reps=200)
    assert fine["quantised"] < 0.12  # many levels: rounding is harmless
    rng = np.random.default_rng(8)
    white = N.window_rejection_rate(rng.standard_normal(50 * 200), 50)
    assert white["windows"] == 200 and white["rate"] < 0.12
    skewed = N.window_rejection_rate(rng.exponential(size=50 * 40), 50)
    assert skewed["rate"] > 0.8
    with pytest.raises(ValueError, match="shorter"):
        N.window_rejection_rate(np.arange(10.0), 50)


# ----------------------------------------------------------------------------------------
# the data files against the thesis text itself (an independent transcription check)
# ----------------------------------------------------------------------------------------

def _thesis_block(start: str, stop: str) -> list[list[str]]:
    """Tab-separated rows of the thesis text between the lines starting ``start``/``stop``."""
    from thesis_lib.paths import THESIS_TEXT

    lines = THESIS_TEXT.read_text(encoding="utf-8").splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith(start) and "\t" not in ln)
    j = next(k for k in range(i + 1, len(lines)) if lines[k].startswith(stop))
    return [ln.split("\t") for ln in lines[i + 1:j] if "\t" in ln]


def _num(text: str) -> float:
    return float(text.strip().replace(",", "."))


@pytest.mark.thesis_text
def test_coefficient_csv_is_the_printed_tables_9_10():
    printed: dict[int, dict[int, float]] = {}
    for start, stop in (("Tabela 9 –", "Tabela 10 –"), ("Tabela 10 –", "A.2")):
        rows = _thesis_block(start, stop)
        ns = [int(v) for v in rows[0][1:]]
        for row in rows[2:]:                                # skip the "n" and "i" lines
            i = int(row[0])
            for n, cell in zip(ns, row[1:]):
                if cell.strip():
                    printed.setdefault(n, {})[i] = _num(cell)
    table = N.thesis_coefficient_table()
    assert sorted(printed) == sorted(table) == list(range(28, 51))
    for n, a in table.items():
        assert [printed[n][i] for i in sorted(printed[n])] == a.tolist(), n


@pytest.mark.thesis_text
def test_critical_csv_is_the_printed_table_11():
    from thesis_lib.paths import THESIS_TEXT

    lines = THESIS_TEXT.read_text(encoding="utf-8").splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith("Tabela 11 –") and "\t" not in ln)
    header = lines[i + 2].split("\t")
    assert header[0] == "p"
    levels = [_num(v) for v in header[1:]]
    printed = {}
    for ln in lines[i + 4:]:
        parts = ln.split("\t")
        if len(parts) != 10 or not parts[0].strip().isdigit():
            break
        printed[int(parts[0])] = [_num(v) for v in parts[1:]]
    got_levels, crit = N.thesis_critical_table()
    assert got_levels.tolist() == levels
    assert sorted(printed) == sorted(crit) == list(range(5, 51))
    for n, w in crit.items():
        assert w.tolist() == printed[n], n


def test_shapiro_francia_null_calibration():
    # the p of Royston (1993) is uniform under normality: P(p < 0.05) = 0.05 (4-sigma band)
    rng = np.random.default_rng(9)
    for n in (20, 100):
        ps = np.array([N.shapiro_francia(rng.standard_normal(n)).p for _ in range(600)])
        assert abs(np.mean(ps < 0.05) - 0.05) < 4 * math.sqrt(0.05 * 0.95 / 600), n
    with pytest.raises(ValueError, match="n >= 5"):
        N.shapiro_francia([1.0, 2.0, 3.0, 4.0])


def test_compare_methods():
    rng = np.random.default_rng(10)
    x = rng.standard_normal(40)
    m = N.compare_methods(x)
    assert m["royston"] == N.shapiro_wilk(x, "royston") and m["swtest"] == N.shapiro_wilk(x, "swtest")
    w, p, bound = m["thesis"]
    assert (w, p) == tuple(N.shapiro_wilk(x, "thesis")) and bound in "<=>"
    # a sample more regular than any normal one: W above Table 11's 0.99 point -> '>'
    even = stats.norm.ppf((np.arange(1, 41) - 0.375) / 40.25)
    assert N.compare_methods(even)["thesis"][2] == ">"
    assert N.compare_methods(rng.standard_normal(60))["thesis"] is None
