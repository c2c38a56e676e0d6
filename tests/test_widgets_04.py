"""Notebook 04's widget driven headless and its exercise checks (``classroom.nb04``).

Independent reference: SciPy's ``Rotation`` builds the specific force of a tilted board
(``R^T [0, 0, 1]``), against which Eq 3.5 and the read-back of Eq 3.6–3.7 are checked.
"""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from thesis_lib.classroom import nb04


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def scipy_specific_force(roll_deg: float, pitch_deg: float, yaw_deg: float = 0.0) -> np.ndarray:
    return Rotation.from_euler("ZYX", [yaw_deg, pitch_deg, roll_deg], degrees=True).inv().apply(
        [0.0, 0.0, 1.0])


@pytest.mark.parametrize("roll, pitch", [(25, -20), (-170, 45), (0, 0), (90, 10)])
def test_decomposition_matches_scipy(roll: float, pitch: float) -> None:
    out = nb04.gravity_decomposition(roll, pitch)
    assert np.allclose(out["acc"], scipy_specific_force(roll, pitch, yaw_deg=73.0), atol=1e-12)
    assert out["norm"] == pytest.approx(1.0) and out["roll_defined"]
    assert (out["roll_deg"], out["pitch_deg"]) == (pytest.approx(roll), pytest.approx(pitch))


def test_widget_headless() -> None:
    ui = nb04.make_widget()
    roll, pitch = ui.widget.children[:2]
    assert (roll.description, pitch.description) == ("roll γ (°)", "pitch β (°)")
    assert (pitch.min, pitch.max) == (-90, 90)
    roll.value, pitch.value = -35.0, 60.0
    res = ui.widget.result
    assert np.allclose(res["acc"], scipy_specific_force(-35, 60), atol=1e-12)
    assert res["roll_deg"] == pytest.approx(-35.0) and res["pitch_deg"] == pytest.approx(60.0)
    pitch.value = 90.0                      # board on end: A_y = A_z = 0, roll undefined
    res = ui.widget.result
    assert not res["roll_defined"] and math.isnan(res["roll_deg"])
    assert res["pitch_deg"] == pytest.approx(90.0) and res["acc"][0] == pytest.approx(-1.0)


def test_checks_right_wrong_unanswered(capsys: pytest.CaptureFixture) -> None:
    assert nb04.check_ax(-math.sin(math.radians(60)))
    assert not nb04.check_ax(math.sin(math.radians(60))) and not nb04.check_ax(0.5)
    assert not nb04.check_ax(...) and not nb04.check_ax("a lot")
    assert nb04.check_gyro_divisor(7505.7) and not nb04.check_gyro_divisor(131)
    assert not nb04.check_gyro_divisor(2500)

    def good(acc):
        return math.atan2(acc[1], acc[2]), math.atan2(-acc[0], math.hypot(acc[1], acc[2]))

    def sign_slip(acc):
        return math.atan2(acc[1], acc[2]), math.atan2(acc[0], math.hypot(acc[1], acc[2]))

    def not_written(acc):
        ...

    assert nb04.check_tilt(good)
    assert not nb04.check_tilt(sign_slip)
    assert not nb04.check_tilt(lambda acc: 1 / 0)
    unanswered = nb04.check_tilt(not_written)
    assert not unanswered and not unanswered.answered
    assert not nb04.check_tilt(lambda acc: ...).answered      # returns the template's ...
    out = capsys.readouterr().out
    assert "ZeroDivisionError" in out and "not answered yet" in out and "−A_x" in out
