"""Notebook 07's widget driven headless on the emulated prototype, and its exercise checks.

References: the attitude the test sets on the emulated GY-87, the forward kinematics of
``kinematics.Arm`` (independent of the driver), the harness's own decoding of the pulses.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from thesis_lib.devices import twin
from thesis_lib.classroom import nb07
from thesis_lib.arm.kinematics import Arm
from thesis_lib.devices.prototype import Prototype
from thesis_lib.studies.table6 import lib_base


@pytest.fixture(scope="module")
def proto():
    p = Prototype.open(port="emulated", lockstep=True, seed=7)
    yield p
    p.close()


@pytest.mark.slow
def test_widget_drives_the_emulated_imu(proto) -> None:
    ui = nb07.make_widget(proto)
    roll, pitch, yaw = ui.widget.children[:3]
    assert (roll.description, pitch.description, yaw.description) == ("roll γ (°)", "pitch β (°)",
                                                                      "yaw α (°)")
    roll.value, pitch.value, yaw.value = 5.0, 20.0, -30.0    # each value change re-runs the cycle
    res = ui.widget.result
    assert np.allclose(res["base"], [5.0, 20.0, -30.0])
    assert np.all(np.abs(res["firmware"] - res["base"]) < [1.5, 1.5, 2.5])   # the filters settled
    # the servo angles are what was sent, truncated to whole degrees (± pulse decoding)
    assert np.all(np.abs(res["servo"] - np.trunc(res["sent"])) < 1.0)
    # and they point the arm, on the true base, at the target (FK computed here)
    ye, pe = Arm().pointing(np.radians(res["servo"]), lib_base(*np.radians(res["base"])))
    assert math.hypot(math.degrees(ye) - nb07.TARGET_DEG[0], -math.degrees(pe) - nb07.TARGET_DEG[1]) \
        == pytest.approx(res["error"], abs=1e-6)
    assert res["error"] < 4.5          # IK stop rule (1.8°) + int() (≤ 1° per joint) + filters


@pytest.mark.slow
def test_drive_base_yaw_turns_joint1_against_it(proto) -> None:
    a = nb07.drive_base(proto, 0.0, 0.0, 0.0)
    b = nb07.drive_base(proto, 0.0, 0.0, 30.0)
    assert b["servo"][0] == pytest.approx(a["servo"][0] - 30.0, abs=2.5)


def test_drive_base_needs_the_emulation() -> None:
    class Board:
        twin = None
    with pytest.raises(ValueError, match="emulated"):
        nb07.drive_base(Board(), 0, 0, 0)


def test_checks_right_wrong_unanswered(capsys: pytest.CaptureFixture) -> None:
    assert nb07.check_r_quantum(math.degrees(0.01)) and not nb07.check_r_quantum(0.01)
    assert not nb07.check_r_quantum(...)
    def reference(theta_deg):     # the sketch: clamp, int(), map(90..-90 -> 0..180), Servo
        return 544 + (90 - max(-90, min(90, int(theta_deg)))) * (2400 - 544) // 180

    assert nb07.check_pulse_width(reference)
    # the reference is the harness's decoding inverted, for every whole degree
    for th in range(-90, 91):
        assert twin.joint_from_width(reference(th)) == pytest.approx(th, abs=0.1)
    assert not nb07.check_pulse_width(lambda th: 544 + (90 - th) * 1856 / 180)   # no clamp
    assert not nb07.check_pulse_width(lambda th: 544 + (90 - round(th)) * 1856 / 180
                                      if abs(th) <= 90 else 1472)                  # rounds

    def not_written(theta_deg):
        ...

    assert not nb07.check_pulse_width(not_written).answered

    class Run:
        lag_s = 0.14
        error = np.radians([1.0, 9.0])
    assert nb07.check_lag_error(8.4, Run()) and not nb07.check_lag_error(0.14, Run())
    out = capsys.readouterr().out
    assert "clamp to ±90° first" in out and "not answered yet" in out
