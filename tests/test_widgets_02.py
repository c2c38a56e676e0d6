"""Notebook 02's widget driven headless and its exercise checks (``classroom.nb02``).

References: Eq 2.21 (level base: α_e = θ1, β_e = −(θ2+θ3)), Table 1's geometry at θ = 0, and
the DH chain ``Arm.frames`` for the tip on a turned base.
"""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest

from thesis_lib.classroom import nb02


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def test_arm_pointing_level_base_is_eq2_21() -> None:
    out = nb02.arm_pointing((0.2, 0.3, 0.25))
    assert out["yaw_e_deg"] == pytest.approx(math.degrees(0.2))
    assert out["pitch_e_deg"] == pytest.approx(-math.degrees(0.55))
    assert out["elevation_deg"] == pytest.approx(math.degrees(0.55)) and out["within_limits"]


def test_arm_pointing_vertical_says_so() -> None:
    out = nb02.arm_pointing((0.0, math.pi / 2, 0.0))
    assert math.isnan(out["yaw_e_deg"]) and "undefined" in out["note"]
    assert out["elevation_deg"] == pytest.approx(90.0)


def test_widget_headless() -> None:
    ui = nb02.make_widget()
    controls = {c.description: c for c in ui.widget.children[:6]}
    assert set(controls) == {"θ1 (°)", "θ2 (°)", "θ3 (°)", "base roll (°)", "base pitch (°)",
                             "base yaw (°)"}
    controls["θ1 (°)"].value, controls["θ2 (°)"].value, controls["θ3 (°)"].value = 25.0, 15.0, 5.0
    res = ui.widget.result
    assert res["yaw_e_deg"] == pytest.approx(25.0) and res["pitch_e_deg"] == pytest.approx(-20.0)
    controls["base yaw (°)"].value = 30.0               # base yaw adds to the pointing's yaw
    assert ui.widget.result["yaw_e_deg"] == pytest.approx(55.0)
    controls["base roll (°)"].value = 20.0
    res = ui.widget.result
    theta = np.radians([25.0, 15.0, 5.0])
    base = tuple(np.radians([20.0, 0.0, 30.0]))
    assert np.allclose(res["tip_cm"], nb02.ARM.frames(theta, base)[-1][:3, 3], atol=1e-12)


def test_checks(capsys: pytest.CaptureFixture) -> None:
    arm = nb02.ARM
    assert nb02.check_tip_at_zero((arm.L2 + arm.L3, 0.0, arm.L1))
    assert not nb02.check_tip_at_zero((arm.L1 + arm.L2 + arm.L3, 0.0, 0.0))
    assert not nb02.check_tip_at_zero("here")
    assert nb02.check_level_pointing((20.0, -25.0)) and not nb02.check_level_pointing((20.0, 25.0))
    good = lambda d: (math.atan2(d[1], d[0]), math.atan2(-d[2], math.hypot(d[0], d[1])))
    flipped = lambda d: (math.atan2(d[1], d[0]), math.atan2(d[2], math.hypot(d[0], d[1])))
    assert nb02.check_pointing_function(good) and not nb02.check_pointing_function(flipped)
    assert not nb02.check_pointing_function(lambda d: ...)
    out = capsys.readouterr().out
    assert "positive when the x axis points *down*" in out and "not answered yet" in out
