"""Notebook 05's widget driven headless and its exercise checks (``classroom.nb05``).

Independent references: ``scipy.stats.shapiro`` on the same samples, loaded and conditioned
here through the data-set registry (not through the widget's cache).
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy import stats

from thesis_lib.data import datasets
from thesis_lib.estimators import normality
from thesis_lib.sensors import attitude as sensors
from thesis_lib.classroom import nb05


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def angles_deg(n: int, start: int) -> np.ndarray:
    rec = datasets.load_sunsided("set2_unmoved-with-x-pointing-forward-10min").to_recording()
    rows = np.flatnonzero(rec.mag_new)[start:start + n]
    return np.degrees(sensors.angles_from_recording(rec, datasets.sunsided_conditioning(), rows))


def test_widget_headless() -> None:
    ui = nb05.make_widget()
    n, start = ui.widget.children[:2]
    assert (n.description, start.description) == ("n samples", "start")
    n.value, start.value = 300, 5000
    res = ui.widget.result
    x = angles_deg(300, 5000)
    for k in range(3):
        ref = stats.shapiro(x[:, k])
        assert res["W"][k] == pytest.approx(ref.statistic, abs=1e-6)
        assert res["p"][k] == pytest.approx(ref.pvalue, abs=2e-5)
    assert np.allclose(res["std_deg"], x.std(axis=0, ddof=1))
    n.value = 10
    assert ui.widget.result["n"] == 10 and ui.widget.result["W"].shape == (3,)


def test_bad_window_is_named() -> None:
    with pytest.raises(ValueError, match="exceeds"):
        nb05.shapiro_on_rest(2000, start=len(nb05.rest_angles()) - 10)
    with pytest.raises(ValueError, match="3…5000"):
        nb05.shapiro_on_rest(2)


def test_checks_right_wrong_unanswered(capsys: pytest.CaptureFixture) -> None:
    assert nb05.check_rejection_fraction(0.05)
    assert not nb05.check_rejection_fraction(0.0) and not nb05.check_rejection_fraction(...)
    assert nb05.check_r_factor((180 / np.pi) ** 2) and not nb05.check_r_factor(180 / np.pi)

    def w_stat(x, a_half):
        x = np.sort(x)
        k = len(a_half)
        return np.sum(a_half * (x[::-1][:k] - x[:k])) ** 2 / np.sum((x - x.mean()) ** 2)

    def unsorted(x, a_half):
        k = len(a_half)
        return np.sum(a_half * (x[::-1][:k] - x[:k])) ** 2 / np.sum((x - x.mean()) ** 2)

    def not_written(x, a_half):
        ...

    assert nb05.check_w_statistic(w_stat)
    x = np.random.default_rng(0).standard_normal(40)
    assert w_stat(x, normality.thesis_coefficients(40)) == pytest.approx(
        normality.w_statistic(x, normality.thesis_coefficients(40)))
    assert not nb05.check_w_statistic(unsorted)
    assert not nb05.check_w_statistic(lambda x, a: x[100])
    assert not nb05.check_w_statistic(not_written).answered
    out = capsys.readouterr().out
    assert "IndexError" in out and "not answered yet" in out and "✘ not yet" in out


def test_check_reports_missing_data(monkeypatch: pytest.MonkeyPatch,
                                    capsys: pytest.CaptureFixture) -> None:
    from thesis_lib.data.datasets import DatasetMissingError

    def missing():
        raise DatasetMissingError("set2_unmoved-with-x-pointing-forward-10min.npz not found (test)")

    monkeypatch.setattr(nb05, "rest_angles", missing)
    assert not nb05.check_rejection_fraction(0.05)
    assert "it needs the sunsided recording" in capsys.readouterr().out
