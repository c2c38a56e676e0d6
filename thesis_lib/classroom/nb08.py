"""Notebook 08 (onboard vs host-in-the-loop): drawing, the widget and the exercises' checks.

The computation is :mod:`thesis_lib.studies.onboard_pointing` (runs on the emulated prototype); this
module only draws its results, reads them out for the widget (:func:`error_readout`, a plain
function the tests call headless) and checks the two exercises.
"""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from thesis_lib import nbsetup
from thesis_lib.studies import onboard_pointing
from thesis_lib.classroom import core

__all__ = ["FULL_RUN", "COLORS", "plot_motions", "plot_true_error", "summary_rows", "plot_budget",
           "error_readout", "show_error", "make_widget", "check_worst_case_latency", "check_sensor_phase_100khz"]

FULL_RUN: bool = nbsetup.FULL_RUN
"""The long motions (``THESIS_FULL_RUN=1``, set by ``make reproduce``)."""
COLORS = {"onboard": "tab:green", "host": "tab:red"}
LOOP_MS = 20.0
"""The firmware's loop period and the servo frame (PROTOCOL.md), ms."""
FRAME_LEAD_MS = 6.0
"""An iteration starts this long before a servo frame (``FRAME_LEAD_US``, PROTOCOL.md), ms."""


def plot_motions(motions: Sequence[onboard_pointing.Motion]):
    """Roll, pitch, yaw (degrees) of each base motion, one panel per motion."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(motions), figsize=(4.2 * len(motions), 2.8), squeeze=False)
    for ax, m in zip(axes[0], motions):
        for a, name in zip((m.roll, m.pitch, m.yaw), ("roll", "pitch", "yaw")):
            ax.plot(m.t, np.degrees(a), label=name)
        ax.set_title(m.name)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("base angle (deg)")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_true_error(runs: Mapping[tuple[str, str], onboard_pointing.ArchRun]):
    """True pointing error (degrees) over time, both architectures, one panel per motion."""
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(m for m, _ in runs))
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.0), squeeze=False)
    for ax, name in zip(axes[0], names):
        for (m, arch), r in runs.items():
            if m == name:
                ax.plot(r.t, np.degrees(r.error), color=COLORS.get(arch), lw=1, label=arch)
        ax.set_title(name)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("true pointing error (deg)")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def summary_rows(runs: Mapping[tuple[str, str], onboard_pointing.ArchRun]) -> list[dict]:
    """One row per run: error statistics (deg), host cycle (ms, device time) or onboard solves."""
    rows = []
    for (m, arch), r in runs.items():
        row = {"motion": m, "architecture": arch, **{k: round(v, 2) for k, v in r.stats().items()}}
        if r.host_cycles is not None and len(r.host_cycles):
            row["host_cycle_ms"] = round(float(np.median(r.host_cycles)) * 1e3, 1)
        if r.solves is not None:
            row["solves_per_s"] = round(r.solves / (r.motion.duration + 1.0), 1)
        rows.append(row)
    return rows


def plot_budget(rows: Sequence[dict], budget_us: float = 5000.0):
    """The onboard loop's busy time by phase (µs on the real bus) against the 5 ms target."""
    import matplotlib.pyplot as plt

    phases = [r for r in rows if r["phase"] not in ("idle", "loop (busy)")]
    fig, ax = plt.subplots(figsize=(7.5, 2.4))
    left = 0.0
    for r in phases:
        ax.barh([0], [r["real_us"]], left=left, label=f"{r['phase']} {r['real_us']:.0f} µs")
        left += r["real_us"]
    ax.axvline(budget_us, color="k", ls="--", lw=1)
    ax.text(budget_us, 0.45, " 5 ms target", va="center")
    ax.set_xlim(0, LOOP_MS * 1e3 / 2)
    ax.set_ylim(-0.6, 1.4)
    ax.set_yticks([])
    ax.set_xlabel("µs of one 20 ms loop iteration (16 MHz UNO, I2C at the real bus clock)")
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    fig.tight_layout()
    return fig


def error_readout(runs: Mapping[tuple[str, str], onboard_pointing.ArchRun], motion: str,
                  architecture: str, t_from: float = 0.0) -> core.Readout:
    """The numbers the widget shows: the true error's statistics of one run from ``t_from``.

    The runs differ in length and the slider reaches the longest: a ``t_from`` past the end of
    this run is moved back to its last second (the readout's ``t_from_s`` is the one used, and
    ``note`` says so)."""
    r = runs[(motion, architecture)]
    t_end = float(r.t[-1])
    used = min(float(t_from), max(t_end - 1.0, float(r.t[0])))
    out = core.Readout(motion=motion, architecture=architecture, t_from_s=used)
    if used < float(t_from):
        out["note"] = (f"this run ends at {t_end:.1f} s: the window starts at {used:.1f} s, "
                       f"not {float(t_from):.1f} s")
    out.update(r.stats(used))
    return out


def show_error(runs, motion: str, architecture: str, t_from: float = 0.0) -> core.Readout:
    """Widget view: the run's true error with the window from ``t_from`` shaded."""
    import matplotlib.pyplot as plt

    out = error_readout(runs, motion, architecture, t_from)
    r = runs[(motion, architecture)]
    fig, ax = plt.subplots(figsize=(6.5, 2.8))
    ax.plot(r.t, np.degrees(r.error), color=COLORS.get(architecture), lw=1)
    ax.axvspan(out["t_from_s"], r.t[-1], color="0.9")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("true error (deg)")
    ax.set_title(f"{motion}, {architecture}: mean {out['mean_deg']:.2f}°, max {out['max_deg']:.2f}°")
    plt.show()
    return out


def make_widget(runs: Mapping[tuple[str, str], onboard_pointing.ArchRun]):
    """``interact`` over the computed runs: motion, architecture, start of the window (s)."""
    import ipywidgets

    motions = list(dict.fromkeys(m for m, _ in runs))
    archs = list(dict.fromkeys(a for _, a in runs))
    t_max = max(float(r.t[-1]) for r in runs.values())

    def view(motion: str, architecture: str, t_from: float):
        return show_error(runs, motion, architecture, t_from)

    return core.build_interact(
        view, motion=ipywidgets.Dropdown(options=motions, value=motions[0]),
        architecture=ipywidgets.Dropdown(options=archs, value=archs[0]),
        t_from=ipywidgets.FloatSlider(value=0.0, min=0.0, max=round(t_max, 1), step=0.5))


# ------------------------------------------------------------------ exercises
@core.check("the IK runs in the same iteration as the sensor read that sees the step; count how "
            "long the step can wait for that read, then how long after it the next frame starts",
            "The worst case: the step comes just after a sensor read. How long until the next "
            "read?",
            "The new widths go out with the first servo frame that starts after that "
            "iteration's work; PROTOCOL.md says when that frame starts, relative to the "
            "iteration.")
def check_worst_case_latency(answer) -> core.CheckResult:
    """Exercise 1: the worst-case delay (ms) from a base step to the first new servo pulse in
    onboard mode, from the firmware's timing alone (PROTOCOL.md "Main loop"): one loop period
    waiting for the next read, then the frame that starts ``FRAME_LEAD_MS`` after it."""
    want = LOOP_MS + FRAME_LEAD_MS
    return core.check_number(answer, want, 1.0, "worst case step -> first new pulse",
                             "up to one loop period (20 ms) until the next sensor read, then the "
                             "servo frame that starts 6 ms after that iteration's start sends "
                             "the new widths", " ms", slips=(),
                             mistakes=[(LOOP_MS, "that is only the wait for the next read; the "
                                                 "pulse comes later"),
                                       (2 * LOOP_MS, "the frame does not wait a whole loop: "
                                                     "see when it starts in PROTOCOL.md"),
                                       (FRAME_LEAD_MS, "that is only the frame's lead; the step "
                                                       "may first wait for a read")])


@core.check("at 100 kHz a bit takes 10 µs = 160 cycles; simavr charged 1 µs = 16 cycles",
            "Take the emulated bus time out of the emulated cycles, then put the real bus "
            "time in: both are bits × cycles per bit.",
            "onboard_pointing.I2C_BITS_PER_LOOP bit times per loop; 16 MHz clock.")
def check_sensor_phase_100khz(answer, emulated_cycles: float) -> core.CheckResult:
    """Exercise 2: the sensor phase (cycles) of the same loop on the thesis's 100 kHz bus.
    Right within 1 %."""
    bits = onboard_pointing.I2C_BITS_PER_LOOP
    want = emulated_cycles - bits * 16.0 + onboard_pointing.i2c_real_cycles(bits, 100_000.0)
    return core.check_number(answer, want, 0.01 * want, "sensor phase at 100 kHz",
                             f"{emulated_cycles:.0f} emulated cycles − {bits} bits × 16 + the "
                             "same bits × 160", " cycles", slips=(),
                             mistakes=[(emulated_cycles, "that is the emulated phase itself"),
                                       (emulated_cycles + bits * 160.0, "the emulated bus time "
                                        "is still in it: take it out first"),
                                       (bits * 160.0, "that is only the real bus time; the "
                                                      "phase also computes")])
