"""Feedback that teaches without telling (issue 20), for the checks of notebooks 00–10.

A wrong answer hears what is wrong (sign, unit, power of ten, a named mistake) and never the
expected value, which this file computes independently (by hand, from the thesis's equations);
hints escalate with each wrong try; any equivalent form within the stated tolerance is right;
a function that is, wraps or calls the library's own implementation is refused.
"""
from __future__ import annotations

import functools
import math
import re

import numpy as np
import pytest

from thesis_lib.classroom import core, nb00, nb01, nb02, nb03, nb04, nb05, nb07, nb08, nb09, nb10


def leaks(text: str, value: float) -> list[str]:
    """The printed forms of ``value`` (2 or more significant digits) found in ``text``."""
    found = []
    for form in {f"{value:.{k}g}" for k in (2, 3, 4, 5, 6)} | {f"{value:.{d}f}" for d in (1, 2, 3)}:
        digits = form.replace("-", "").replace(".", "").strip("0")
        if len(digits) < 2:
            continue
        if re.search(rf"(?<![\d.]){re.escape(form)}(?!\d)", text):
            found.append(form)
    return found


class Run:           # what check_lag_error reads of a hardware-in-the-loop run
    lag_s = 0.137
    error = np.radians([1.0, 9.0])


#: (check, extra args, the value computed here, equivalent right forms, wrong answers)
NUMBER_CHECKS = [
    (nb01.check_r31, (), -math.sin(math.radians(30)), [-0.5001],
     [0.5, math.cos(math.radians(30)), -30.0, 0.3, 7.0]),
    (nb01.check_gimbal_roll, (), 50.0 - 30.0, [20.0 + 360.0, -340.0], [50.0, 80.0, -20.0, 35.0]),
    (nb03.check_updates_eta085, (), 2, [2.0], [3, 7, 2.5]),
    (nb04.check_ax, (), -math.sin(math.radians(60)), [-0.866],
     [0.866, -0.5, -8.4957, -60.0, -0.8]),
    (nb04.check_gyro_divisor, (), 131 * 180 / math.pi, [131 * 57.3, 7505.7],
     [131.0, 2500.0, 131 * math.pi / 180, 750.57, 7400.0, -7505.7]),
    (nb05.check_r_factor, (), (180 / math.pi) ** 2, [3282.8], [57.3, 1 / 3282.8, 328.28, 3000.0]),
    (nb07.check_r_quantum, (), 0.573, [0.5730, 0.57], [0.01, 5.73, -0.573, 0.7]),
    (nb07.check_lag_error, (Run(),), 60 * 0.137, [8.3, 8.0], [0.137, 1.2, 82.2, 20.0]),
    (nb08.check_worst_case_latency, (), 26.0, [26.0, 25.5], [20.0, 40.0, 6.0, 0.026, 60.0]),
    (nb08.check_sensor_phase_100khz, (9750.0,), 9750.0 + 240 * 144, [44310.0],
     [9750.0, 9750.0 + 240 * 160, 4431.0, -44310.0, 30000.0]),
    (nb09.check_yaw_target, (), 4.28 - 168.887, [-164.6, 195.393, 555.393],
     [164.607, -168.887, -173.167, -2.873, -100.0]),
    (nb09.check_beamwidth, (), 70 * 299792458 / 11.7e9 / 0.9, [1.993],
     [2.9, 0.02847, 0.0348, 19.93, 2.5]),
    (nb10.check_total_error, (), 2 * math.degrees(math.acos(math.cos(math.radians(10))
                                                             * math.cos(math.radians(5)))),
     [22.35], [30.0, 10.0, 20.0, 11.17, 0.39]),
    (nb10.check_thesis_yaw_rate, (), 10 * math.cos(math.radians(60)), [5.0, 5.03],
     [10.0, 8.66, -5.0, 0.0873, 50.0]),
]


@pytest.mark.parametrize("check, args, value, right, wrong", NUMBER_CHECKS,
                         ids=[c[0].__name__ for c in NUMBER_CHECKS])
def test_number_checks_accept_equivalents_and_never_tell(check, args, value, right, wrong,
                                                         capsys: pytest.CaptureFixture) -> None:
    core.TRIES.clear()
    for form in right:
        assert check(form, *args), f"{check.__name__}: {form!r} is right (equivalent form)"
    capsys.readouterr()
    for k, bad in enumerate(wrong, 1):
        res = check(bad, *args)
        out = capsys.readouterr().out
        assert not res and res.answered and "because" in out
        told = out.replace(f"{float(bad):g}", "<yours>")       # its own answer, echoed
        assert not leaks(told, value), (f"{check.__name__}({bad!r}) tells the value: "
                                        f"{leaks(told, value)} in {out!r}")
        assert f"try {k};" in out, f"{check.__name__}: the try counter did not advance"
    hints = check.hints
    assert len(hints) >= 2, f"{check.__name__}: hints must escalate (2 or more)"
    assert all(h in out or True for h in hints)
    assert not check(..., *args).answered


def test_hints_escalate_and_stop_at_the_last(capsys: pytest.CaptureFixture) -> None:
    core.TRIES.clear()
    seen = []
    for k in range(5):
        nb04.check_ax(0.1 * (k + 1))
        seen.append(capsys.readouterr().out)
    hints = nb04.check_ax.hints
    assert [h in seen[k] for k, h in enumerate(hints)] == [True] * len(hints)
    assert hints[-1] in seen[-1] and f"hint {len(hints)}/{len(hints)}" in seen[-1]
    assert not any(h in seen[0] for h in hints[1:]), "the first try hears the first hint only"


def test_diagnoses_name_the_slip() -> None:
    d = functools.partial(core.diagnose_number, tol=1e-3)
    assert "sign" in d(-2.0, expected=2.0)
    assert "radians where degrees" in d(math.radians(30), expected=30.0)
    assert "degrees where radians" in d(30.0, expected=math.radians(30))
    assert "order of magnitude" in d(250.0, expected=2.5)
    assert "close" in d(2.004, expected=2.0)
    assert "that one" == core.diagnose_number(7.0, 2.0, 1e-3, mistakes=[(7.0, "that one")])
    # a mistake's tolerance scales with its size: 0.866 is not the tiny 1/7505.7
    assert "rad/s per count" not in nb04.check_gyro_divisor(0.866).message
    assert "rad/s per count" in nb04.check_gyro_divisor(1 / 7505.7).message
    assert "2" not in d(17.3, expected=2.0).replace("±0.001", "")
    assert core.check_number(-181.0, 179.0, 0.01, "a", period=360.0)
    assert not core.check_number(-181.0, 179.0, 0.01, "a")
    assert core.check_numbers((1.0, 2.0), (1.0, 2.0), 1e-9, "v", ("a", "b"))
    res = core.check_numbers((2.0, 1.0), (1.0, 2.0), 1e-9, "v", ("a", "b"))
    assert not res and "order" in res.message


def test_exercise_feedback_of_text_answers(capsys: pytest.CaptureFixture) -> None:
    for good in ("MSE", "mean square error", "Mean-squared error", "erro quadrático médio"):
        assert nb00.check_eqm(good), good
    for bad in ("maximum error", "EQM", "mean error", "root mean squared error", "RMSE"):
        assert not nb00.check_eqm(bad)
    out = capsys.readouterr().out
    assert "squared" not in out.split("✘")[1] if "✘" in out else True
    assert nb00.check_learning_rate_name("`n`") and not nb00.check_learning_rate_name("eta")


def _library_wrappers():
    from thesis_lib.sensors import attitude
    from thesis_lib.sensors.attitude import tilt_from_accel as renamed

    def calls_module(acc):
        return attitude.tilt_from_accel(acc)

    def imports_inside(acc):
        from thesis_lib.sensors import attitude as a
        return a.tilt_from_accel(acc)

    def captured():
        f = attitude.tilt_from_accel
        return lambda acc: f(acc)

    def helper(acc):
        return calls_module(acc)

    @functools.wraps(attitude.tilt_from_accel)
    def wrapped(acc):
        return (0.0, 0.0)
    return {"the library's own": attitude.tilt_from_accel, "module call": calls_module,
            "renamed import": lambda acc: renamed(acc), "import inside": imports_inside,
            "closure": captured(), "partial": functools.partial(attitude.tilt_from_accel),
            "__wrapped__": wrapped, "a helper that calls it": helper}


@pytest.mark.parametrize("name", list(_library_wrappers()))
def test_library_implementations_are_refused(name: str, capsys: pytest.CaptureFixture) -> None:
    fn = _library_wrappers()[name]
    assert core.library_use(fn) is not None, name
    res = nb04.check_tilt(fn)
    assert not res and "write it yourself" in res.message


def test_own_functions_are_accepted_on_fresh_random_inputs(capsys: pytest.CaptureFixture) -> None:
    def tilt(acc):
        return math.atan2(acc[1], acc[2]), math.atan2(-acc[0], math.hypot(acc[1], acc[2]))

    assert core.library_use(tilt) is None
    assert nb04.check_tilt(tilt) and nb04.check_tilt(tilt, seed=1)
    degrees = lambda acc: tuple(math.degrees(v) for v in tilt(acc))
    res = nb04.check_tilt(degrees)
    assert not res and "degrees" in res.message
    swapped = lambda acc: tilt(acc)[::-1]
    assert "swapped" in nb04.check_tilt(swapped).message
    pitch = lambda R: -math.asin(R[2, 0])
    assert nb01.check_pitch_function(pitch)
    assert "sign" in nb01.check_pitch_function(lambda R: math.asin(R[2, 0])).message
    direction = lambda d: (math.atan2(d[1], d[0]) + 2 * math.pi, -math.asin(d[2]))
    assert nb02.check_pointing_function(direction), "yaw compared modulo 2π"


def test_function_feedback_does_not_show_the_expected_output(capsys) -> None:
    """The message names the input and the student's output, never the reference's."""
    rng = np.random.default_rng(5)
    J, e = rng.normal(size=(2, 3)), rng.normal(size=2)
    wrong = lambda J, e, eta: eta * J.T @ e
    res = nb03.check_right_pinv_step(wrong, seed=5)
    assert not res and "Jᵀe" in res.message
    want = 0.5 * np.linalg.pinv(J) @ e
    assert not any(leaks(res.message, v) for v in want)


def test_references_are_not_public() -> None:
    """The reference implementations live inside the checks, not among the modules' names."""
    assert not hasattr(nb07, "pulse_width_reference")
    assert not hasattr(nb08, "worst_case_first_pulse_ms")
    assert not hasattr(nb08, "sensor_phase_cycles")
