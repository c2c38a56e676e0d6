"""Notebook 08's widget driven headless and its exercise checks (``classroom.nb08``).

The widget reads out precomputed runs; here they are hand-made (no emulator), and the readout
is compared with numpy statistics computed here. The checks are compared with the timing and
bus arithmetic of ``firmware/PROTOCOL.md`` written out.
"""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest

from thesis_lib.classroom import nb08
from thesis_lib.studies import onboard_pointing


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _runs() -> dict:
    rng = np.random.default_rng(8)
    out = {}
    for name in ("step", "case2"):
        motion = onboard_pointing.step_motion() if name == "step" else onboard_pointing.case2_motion()
        for arch, scale in (("onboard", 0.5), ("host", 2.0)):
            t = np.arange(0.0, motion.duration, 0.01)
            err = np.radians(scale * rng.random(len(t)))
            z = np.zeros((len(t), 3))
            out[(name, arch)] = onboard_pointing.ArchRun(arch, motion, onboard_pointing.TARGET, t, err, z, z, z)
    return out


def test_widget_headless_reads_out_the_selected_run() -> None:
    runs = _runs()
    ui = nb08.make_widget(runs)
    motion, arch, t_from = ui.widget.children[:3]
    motion.value, arch.value, t_from.value = "case2", "host", 2.0
    got = ui.widget.result
    r = runs[("case2", "host")]
    e = np.degrees(r.error[r.t >= 2.0])
    assert got["motion"] == "case2" and got["architecture"] == "host"
    assert got["mean_deg"] == pytest.approx(e.mean()) and got["max_deg"] == pytest.approx(e.max())
    assert got["p95_deg"] == pytest.approx(np.percentile(e, 95))
    assert got["rms_deg"] == pytest.approx(math.sqrt(np.mean(e ** 2)))
    assert nb08.error_readout(runs, "step", "onboard")["max_deg"] <= 0.5


def test_summary_rows_and_plots() -> None:
    runs = _runs()
    rows = nb08.summary_rows(runs)
    assert [(r["motion"], r["architecture"]) for r in rows] == list(runs)
    nb08.plot_true_error(runs)
    nb08.plot_motions([onboard_pointing.step_motion(), onboard_pointing.case2_motion()])
    nb08.plot_budget([{"phase": "sensors", "real_us": 970.0}, {"phase": "ik", "real_us": 1700.0},
                      {"phase": "idle", "real_us": 15000.0}])


def test_exercise_checks(capsys) -> None:
    assert nb08.check_worst_case_latency(26)      # 20 ms loop + the 6 ms lead of the frame
    assert not nb08.check_worst_case_latency(40)  # two frames: without the loop-frame phasing
    res = nb08.check_worst_case_latency(...)
    assert not res and not res.answered and "hint" in capsys.readouterr().out
    emulated = 9750.0
    want = emulated - 240 * 16 + 240 * 160                    # 1 µs -> 10 µs per bit
    assert nb08.check_sensor_phase_100khz(want, emulated)
    assert not nb08.check_sensor_phase_100khz(emulated, emulated)
    assert not nb08.check_sensor_phase_100khz("a lot", emulated)


def test_window_past_the_end_of_a_short_run_is_moved_back() -> None:
    runs = _runs()
    r = runs[("step", "onboard")]
    past = float(r.t[-1]) + 4.0
    got = nb08.error_readout(runs, "step", "onboard", past)
    assert got["t_from_s"] == pytest.approx(float(r.t[-1]) - 1.0)
    assert "ends at" in got["note"]
    e = np.degrees(r.error[r.t >= got["t_from_s"]])
    assert got["max_deg"] == pytest.approx(e.max())
