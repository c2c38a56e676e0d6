"""Notebook 03's widget driven headless and its exercise checks (``classroom.nb03``).

References: the level-base contraction rule (computed independently here by iterating
``e ← (1 − η) e``), and NumPy's ``pinv`` for the right pseudo-inverse.
"""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest

from thesis_lib.arm import ik
from thesis_lib.classroom import nb03


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _updates_by_iteration(eta: float, zeta: float, goal) -> int:
    e, k = np.asarray(goal, dtype=float), 0
    while np.mean(e ** 2) > zeta:
        e, k = (1 - eta) * e, k + 1
    return k


@pytest.mark.parametrize("eta", [0.1, 0.4, 0.7, 0.85, 1.0, 1.3, 1.8])
def test_predicted_updates_match_the_solver_and_the_rule(eta: float) -> None:
    want = _updates_by_iteration(eta, ik.ZETA, ik.CASE_I_GOAL)
    assert nb03.predicted_updates(eta, ik.ZETA) == want
    assert nb03.convergence(eta, ik.ZETA)["updates"] == want


def test_widget_headless() -> None:
    ui = nb03.make_widget()
    eta, log_zeta, yaw_d, elevation, base_pitch = ui.widget.children[:5]
    yaw_d.value, elevation.value = 30.0, 30.0          # Case I's goal (π/6, −π/6)
    eta.value = 0.4
    log_zeta.value = round(math.log10(ik.ZETA), 1)
    res = ui.widget.result
    zeta = 10 ** log_zeta.value
    assert res["updates"] == _updates_by_iteration(0.4, zeta, ik.CASE_I_GOAL) == res["predicted_updates"]
    eta.value = 0.85
    assert ui.widget.result["updates"] == _updates_by_iteration(0.85, zeta, ik.CASE_I_GOAL)
    base_pitch.value = 15.0
    res = ui.widget.result
    assert res["predicted_updates"] is None and res["converged"] and res["error_rad"] < math.sqrt(2 * zeta)


def test_checks(capsys: pytest.CaptureFixture) -> None:
    assert nb03.check_updates_eta085(2) and not nb03.check_updates_eta085(7)
    assert nb03.check_eta_for_three(0.7) and not nb03.check_eta_for_three(0.4)
    assert not nb03.check_eta_for_three(2.5) and not nb03.check_eta_for_three("fast")
    right = lambda J, e, eta: eta * J.T @ np.linalg.solve(J @ J.T, e)
    left = lambda J, e, eta: eta * np.linalg.inv(J.T @ J + 1e-5 * np.eye(3)) @ J.T @ e
    assert nb03.check_right_pinv_step(right)
    assert not nb03.check_right_pinv_step(lambda J, e, eta: eta * J.T @ e)
    assert not nb03.check_right_pinv_step(lambda J, e, eta: ...)
    # the damped left form is within δ of the right answer but not within 1e-9: "not yet"
    assert not nb03.check_right_pinv_step(left)
    assert "not answered yet" in capsys.readouterr().out
