"""Notebook 01's widget driven headless and its exercise checks (``classroom.nb01``).

Independent references: SciPy's ``Rotation`` for the ZYX round trip, and the gimbal-lock
algebra of Eq 2.6 at β = ±90° (only roll ∓ yaw is fixed).
"""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from thesis_lib.classroom import nb01


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_round_trip_matches_scipy() -> None:
    out = nb01.round_trip(math.radians(20), math.radians(30), math.radians(40))
    ref = Rotation.from_euler("ZYX", [40, 30, 20], degrees=True).as_matrix()
    assert np.allclose(out["R"], ref, atol=1e-12)
    assert out["same_angles"] and not out["gimbal_lock"] and out["matrix_error"] < 1e-12
    assert np.allclose(out["recovered_deg"], [20, 30, 40])


@pytest.mark.parametrize("pitch_deg, combo", [(90.0, 50.0 - 30.0), (-90.0, 50.0 + 30.0)])
def test_gimbal_lock_keeps_only_the_combination(pitch_deg: float, combo: float) -> None:
    out = nb01.round_trip(math.radians(50), math.radians(pitch_deg), math.radians(30))
    assert out["gimbal_lock"] and not out["same_angles"]
    assert out["matrix_error"] < 1e-12                    # same R, other angles
    assert out["determined_deg"] == pytest.approx(combo)
    # the thesis's Eq 2.7 fails here for at least one of the two signs (its branch is R31 = −1)
    if pitch_deg < 0:
        assert out["thesis_matrix_error"] > 0.1


def test_widget_headless() -> None:
    ui = nb01.make_widget()
    roll, pitch, yaw = ui.widget.children[:3]
    assert (roll.description, pitch.description, yaw.description) == ("roll γ (°)", "pitch β (°)",
                                                                      "yaw α (°)")
    assert pitch.min == -90 and pitch.max == 90
    roll.value, pitch.value, yaw.value = -35.0, 60.0, 120.0
    res = ui.widget.result
    ref = Rotation.from_euler("ZYX", [120, 60, -35], degrees=True).as_matrix()
    assert np.allclose(res["R"], ref, atol=1e-12) and res["same_angles"]
    pitch.value = 90.0
    res = ui.widget.result
    assert res["gimbal_lock"] and res["determined_deg"] == pytest.approx(-35.0 - 120.0)   # roll − yaw


def test_checks_right_wrong_unanswered(capsys: pytest.CaptureFixture) -> None:
    assert nb01.check_r31(-0.5) and not nb01.check_r31(0.5) and not nb01.check_r31(...)
    assert nb01.check_gimbal_roll(20.0) and not nb01.check_gimbal_roll(50.0)
    good = lambda R: math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2]))       # Appendix B
    printed = lambda R: math.atan2(-R[2, 0], math.hypot(R[2, 0], R[2, 2]))    # Eq 2.7 printed
    assert nb01.check_pitch_function(good)
    assert not nb01.check_pitch_function(printed)
    assert not nb01.check_pitch_function(lambda R: 1 / 0)
    out = capsys.readouterr().out
    assert "ZeroDivisionError" in out and "not answered yet" in out and "✘ not yet" in out


def test_template_function_counts_as_unanswered(capsys: pytest.CaptureFixture) -> None:
    res = nb01.check_pitch_function(lambda R: ...)
    assert not res and not res.answered and "not answered yet" in capsys.readouterr().out
