"""Notebook 06's widget driven headless and its exercise checks (``classroom.nb06``).

Independent reference: the scalar, statement-by-statement ``kalman.AngleKalman`` (the batch
engine behind the widget is a separate implementation), stepped over the same BROAD segment,
and the RMSE computed here against the motion capture.
"""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest

from thesis_lib.estimators import kalman, tuning
from thesis_lib.classroom import nb06


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def scalar_rmse_deg(sigma1: float, sigma2: float, r: float) -> np.ndarray:
    inp = nb06.segment_inputs()
    dt = np.broadcast_to(np.asarray(inp.dt, float), inp.t.shape)
    out = []
    for axis, wrap in enumerate(tuning.WRAP_RPY):
        f = kalman.AngleKalman(sigma1, sigma2, r, form="thesis", init="first", wrap=wrap)
        est = np.array([f.step(z, w, d) for z, w, d in zip(inp.z[:, axis], inp.rate[:, axis], dt)])
        err = np.angle(np.exp(1j * (est[inp.mask] - inp.truth[inp.mask, axis])))
        out.append(math.degrees(math.sqrt(np.mean(err ** 2))))
    return np.array(out)


def test_segment_is_the_figures_window() -> None:
    inp = nb06.segment_inputs()
    assert inp.t[inp.mask].min() >= nb06.SEGMENT[0] and inp.t.max() <= nb06.SEGMENT[1]
    assert inp.t[0] <= nb06.SEGMENT[0] - nb06.LEAD_IN_S + 0.01
    assert np.all(np.isfinite(inp.truth[inp.mask]))


def test_widget_headless() -> None:
    ui = nb06.make_widget()
    s1, s2, sqrt_r = ui.widget.children[:3]
    assert (s1.description, s2.description, sqrt_r.description) == ("σ1", "σ2", "√R (rad)")
    res = ui.widget.result                                   # the thesis's tuning
    assert np.allclose(res["rmse_deg"], scalar_rmse_deg(0.003, 0.03, 0.23 ** 2), atol=1e-6)
    assert res["rmse_deg"][0] < res["rmse_meas_deg"][0]      # the filter beats the accelerometer
    s1.value, s2.value, sqrt_r.value = 0.03, 0.3, 0.1
    res = ui.widget.result
    assert res["params"] == pytest.approx((0.03, 0.3, 0.01))
    assert np.allclose(res["rmse_deg"], scalar_rmse_deg(0.03, 0.3, 0.01), atol=1e-6)


def kf_step(x, P, z, rate, dt, sigma1, sigma2, r):
    A = np.array([[1.0, -dt], [0.0, 1.0]])
    H = np.array([1.0, 0.0])
    x = A @ x + np.array([dt, 0.0]) * rate
    P = A @ P @ A.T + np.diag([sigma1 ** 2, sigma2 ** 2]) * dt
    K = P @ H / (H @ P @ H + r)
    return x + K * (z - H @ x), (np.eye(2) - np.outer(K, H)) @ P


def test_checks_right_wrong_unanswered(capsys: pytest.CaptureFixture) -> None:
    big = nb06.kalman_on_segment(0.03, 0.3)["rmse_deg"][0]
    assert nb06.check_large_q_rmse(big) and not nb06.check_large_q_rmse(big + 1)
    assert not nb06.check_large_q_rmse(...)
    assert nb06.check_scaling(0.0) and not nb06.check_scaling(1.0)
    assert nb06.check_kalman_step(kf_step)

    def sketch_q(x, P, z, rate, dt, sigma1, sigma2, r):     # the sketch's Q: no dt on sigma1
        return kf_step(x, P + np.diag([sigma1 ** 2 * (1 - dt), 0.0]), z, rate, dt, sigma1,
                       sigma2, r)

    def not_written(x, P, z, rate, dt, sigma1, sigma2, r):
        ...

    assert not nb06.check_kalman_step(sketch_q)
    assert not nb06.check_kalman_step(lambda *a: (1, 2, 3))
    assert not nb06.check_kalman_step(not_written).answered
    out = capsys.readouterr().out
    assert "not (x, P)" in out and "not answered yet" in out and "Eq 3.26" in out


def test_checks_report_missing_data(monkeypatch: pytest.MonkeyPatch,
                                    capsys: pytest.CaptureFixture) -> None:
    from thesis_lib.data.datasets import DatasetMissingError

    def missing():
        raise DatasetMissingError("02_undisturbed_slow_rotation_B.npz not found (test)")

    monkeypatch.setattr(nb06, "segment_inputs", missing)
    assert not nb06.check_large_q_rmse(1.9) and not nb06.check_scaling(0.0)
    assert "it needs BROAD trial 02" in capsys.readouterr().out


def test_exercise_values_are_slider_positions() -> None:
    """Exercise 2 multiplies σ1, σ2, √R by 10 (0.03, 0.3, 2.3): the sliders reach them, on
    their tenth-decade grid, and the thesis's values too."""
    s1, s2, sqrt_r = nb06.make_widget().widget.children[:3]
    for slider, values in ((s1, (0.003, 0.03)), (s2, (0.03, 0.3)), (sqrt_r, (0.23, 2.3))):
        for v in values:
            k = (np.log10(v) - slider.min) / slider.step
            assert slider.min <= np.log10(v) <= slider.max and abs(k - round(k)) < 1e-9, (
                slider.description, v)
