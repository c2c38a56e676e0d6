"""Onboard pointing (firmware protocol 2, issue 11): loop cycles by phase incl. the IK, step
latency, static pointing error, flash and SRAM — on the real ELF in the emulated prototype.

With ``O1`` (issue 19) also the onboard quaternion filter's static pointing error (target
<= 1.0° at every pose with |roll|, |pitch| <= 30°, the prototype powered up at the pose) and its
base-step latency (target <= 200 ms to within 1° of the new solution, from the start of a
physically realisable step: :data:`thesis_lib.studies.onboard_pointing.STEP_RISE_S`, a
minimum-jerk move of (15, −10, 20)° in 100 ms whose peak rate, 375 °/s, the firmware's
±2000 °/s gyro sees; the thesis filters' rows keep the 1 ms step, a probe of the loop's
pipeline that no gyro sees).

Every run is lockstep (a function of the seed, not of this machine). Cycle counts come from the
firmware's GPIOR0 phase markers (``firmware/PROTOCOL.md``). Caveat: simavr 1.6 times an I2C bit
as 1 µs whatever clock the firmware sets; the "real" numbers replace the 240 bit times of a
loop's two sensor reads by their duration at the clock the firmware set (TWBR: 400 kHz in
onboard mode, 100 kHz in host mode). Interrupts (UART, TWI, timers) are charged to the phase
they interrupt.
"""
from __future__ import annotations

import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from thesis_lib.devices import twin
from thesis_lib.paths import FIRMWARE
from thesis_lib.devices.prototype import Prototype, wait_device
from thesis_lib.studies import onboard_pointing

CAVEAT = "simavr I2C bit = 1 µs; corrected to the firmware's real bus clock"


def _size() -> tuple[int, int]:
    out = subprocess.run(["make", "-s", "-C", str(FIRMWARE)], capture_output=True, text=True,
                         check=True).stdout
    m = re.search(r"flash (\d+) / \d+ B .*static SRAM (\d+) / \d+ B", out)
    return int(m.group(1)), int(m.group(2))


def _onboard_sram() -> int:
    """Static SRAM of the onboard mode: its state inside ProtoState (sizeof(Pointing) + the
    store flag, measured by compiling a probe with avr-g++) and the sketch's EEPROM/bus statics."""
    with tempfile.TemporaryDirectory() as d:
        src, obj = Path(d) / "probe.cpp", Path(d) / "probe.o"
        src.write_text('#include "pointing.h"\nPointing probe_ob;\n')
        subprocess.run(["avr-g++", "-mmcu=atmega328p", "-Os", "-c", f"-I{FIRMWARE / 'basecomp'}",
                        str(src), "-o", str(obj)], check=True, capture_output=True)
        nm = subprocess.run(["avr-nm", "-S", str(obj)], capture_output=True, text=True).stdout
    ob = int(next(ln.split()[1] for ln in nm.splitlines() if "probe_ob" in ln), 16)
    nm = subprocess.run(["avr-nm", "-S", "-C", str(FIRMWARE / "build" / "basecomp.elf")],
                        capture_output=True, text=True).stdout
    extra = sum(int(f[1], 16) for f in (ln.split() for ln in nm.splitlines())
                if len(f) >= 4 and re.search(r"g_ee_img|g_ee_next|g_bus_onboard|g_grid_us", f[3]))
    return ob + 1 + extra


def _static_error(poses_deg, estimator: int = 0) -> list[float]:
    """True pointing error (deg) at rest, onboard, after the filters settle at each pose
    (``estimator``: 0 the thesis's Kalman filters, 1 the onboard quaternion filter, ``O1``)."""
    out = []
    with Prototype.open(port="emulated", lockstep=True, seed=2016) as p:
        if estimator:
            p.select_estimator(1)                          # PROTOCOL.md "O"
        p.point_onboard(*onboard_pointing.TARGET)
        for pose in poses_deg:
            p.twin.set_attitude(*np.radians(pose))
            wait_device(p, 7.0)
            t0 = p.twin.time()
            wait_device(p, 1.0)
            tr = p.twin.truth_series()
            out.append(float(np.degrees(np.mean(tr.error[tr.t >= t0]))))
    return out


def _static_error_o1(poses_deg, settle_s: float = 7.0) -> list[float]:
    """The same with the onboard quaternion filter (``O1``), the prototype powered up at each
    pose (a jump of the emulated base between poses is a rotation its gyro never sees, which
    the filter, trusting the gyro, corrects only at its tilt and heading time constants)."""
    out = []
    for pose in poses_deg:
        with Prototype.open(port="emulated", lockstep=True, seed=2016,
                            attitude=tuple(np.radians(pose))) as p:
            p.select_estimator(1)                          # PROTOCOL.md "O"
            p.point_onboard(*onboard_pointing.TARGET)
            wait_device(p, settle_s)
            t0 = p.twin.time()
            wait_device(p, 1.0)
            tr = p.twin.truth_series()
            out.append(float(np.degrees(np.mean(tr.error[tr.t >= t0]))))
    return out


def run() -> list[dict]:
    twin.build()
    rows = []
    for mode in ("onboard", "host"):
        budget = onboard_pointing.cycle_budget(mode=mode)
        for r in budget:
            if r["phase"] == "idle":
                continue
            busy = r["phase"] == "loop (busy)"
            rows.append({
                "metric": f"{mode} loop: {r['phase']}", "value": r["real_mean"],
                "unit": "cycles/loop (real bus)",
                "target": "<= 80000 (5 ms)" if busy and mode == "onboard" else "",
                "pass": (r["real_mean"] <= 80_000) if busy and mode == "onboard" else None,
                "note": (f"emulated {r['emulated_mean']:.0f}; {r['real_us']:.0f} µs; "
                         + (f"I2C {r['i2c_hz'] / 1e3:.0f} kHz; " + CAVEAT if busy else
                            "I2C corrected" if r["phase"] == "sensors" else ""))})
    # base step -> servos, at phases of the step spread over one 20 ms loop period. The 1 ms
    # step (20 000 deg/s, seen by no gyro) probes the loop's pipeline: its first servo change
    # is the latency target of the onboard mode. The O1 filter integrates the gyro, so its
    # step is the physically realisable move of onboard_pointing.STEP_RISE_S (minimum jerk,
    # 100 ms, peak 375 deg/s, inside the MPU6050's +-2000 deg/s), timed from its start (the
    # target row) and from its end.
    for arch, n_phase, est in (("onboard", 8, 0), ("host", 3, 0), ("onboard", 4, 1)):
        first, within, from_end, cycles = [], [], [], []
        rise = onboard_pointing.STEP_RISE_S if est else 1e-3
        for i in range(n_phase):
            at = 1.0 + i * 0.020 / n_phase
            step = onboard_pointing.step_motion(at_s=at, duration_s=at + (4.0 if est else 2.0),
                                                rise_s=rise)
            # O1 starts afresh when selected and learns the emulated gyro's seeded bias at
            # rest for ~10 s (about 1 deg off after 3 s): it settles O1_SETTLE_S first, as a
            # board that has been on does, so that the row times the step, not the start-up
            run_ = onboard_pointing.run_architecture(
                arch, step, settle_s=onboard_pointing.O1_SETTLE_S if est else 2.0, estimator=est)
            lat = onboard_pointing.step_response(run_, at, rise_s=rise)
            first.append(lat["first_change_s"] * 1e3)
            within.append(lat["within_deg_s"] * 1e3)
            from_end.append(lat["within_deg_from_end_s"] * 1e3)
            if run_.host_cycles is not None:
                cycles.append(float(np.median(run_.host_cycles)) * 1e3)
        label = f"{arch}, O1 onboard filter" if est else arch
        what = step.source.split(" at ")[0] + ("" if not est else ", " + step.source.split(" s, ", 1)[1])
        rows.append({"metric": f"base step -> first servo change, {label}, lockstep (max)",
                     "value": max(first), "unit": "ms",
                     "target": "<= 40" if arch == "onboard" and not est else "",
                     "pass": max(first) <= 40.0 if arch == "onboard" and not est else None,
                     "note": f"{n_phase} step phases over a 20 ms loop: median "
                             f"{np.median(first):.1f}, min {min(first):.1f} ms; {what}" + (
                                 f"; host cycle {np.median(cycles):.0f} ms (F + closed form "
                                 "charged 1 ms + acknowledged U)" if cycles else "") + (
                                 "; from the move's start (a minimum-jerk move starts slowly)"
                                 if est else "")})
        rows.append({"metric": f"base step -> arm within 1 deg of the new solution, {label}"
                               + (", from the move's start" if est else ""),
                     "value": float(np.median(within)), "unit": "ms (median)",
                     "target": "<= 200" if est else "",
                     "pass": (float(np.median(within)) <= 200.0) if est else None,
                     "note": f"max {max(within):.0f} ms; actual joints (HS-422 models, 4.8 V, "
                             "tau 0.03 s) vs the closed form on the true base; " + (
                                 f"{what}; the 1 ms step instead is never seen by the gyro"
                                 if est else "the sketch's Kalman filters dominate")})
        if est:
            rows.append({"metric": f"base step -> arm within 1 deg of the new solution, {label}"
                                   ", from the move's end",
                         "value": float(np.median(from_end)), "unit": "ms (median)",
                         "target": "", "pass": None,
                         "note": f"max {max(from_end):.0f} ms; the same runs, minus the "
                                 f"{rise * 1e3:.0f} ms of the move"})
    poses = [(r, p, 0.0) for r in (-30, 0, 30) for p in (-30, 0, 30)] + [(30, 30, 120.0),
                                                                       (-30, 30, -150.0)]
    err = _static_error(poses)
    worst = int(np.argmax(err))
    rows.append({"metric": "static true pointing error at rest, onboard (worst pose)",
                 "value": max(err), "unit": "deg", "target": "<= 1.5", "pass": max(err) <= 1.5,
                 "note": f"{len(poses)} poses, roll and pitch in -30..30 deg; worst "
                         f"{poses[worst]}; mean {np.mean(err):.2f} deg; target (0, 60 deg)"})
    poses1 = [(r, p, y) for r in (-30, 0, 30) for p in (-30, 0, 30) for y in (100.0,)] + [
        (5, -30, 100.0), (30, 30, 120.0), (-30, 30, -150.0)]
    err1 = _static_error_o1(poses1)
    worst1 = int(np.argmax(err1))
    rows.append({"metric": "static true pointing error at rest, O1 onboard filter (worst pose)",
                 "value": max(err1), "unit": "deg", "target": "<= 1.0", "pass": max(err1) <= 1.0,
                 "note": f"{len(poses1)} poses (powered up at each), |roll|, |pitch| <= 30 deg; "
                         f"worst {poses1[worst1]}; (5, -30, 100): {err1[poses1.index((5, -30, 100.0))]:.2f}"
                         f" deg; mean {np.mean(err1):.2f} deg"})
    flash, sram = _size()
    rows.append({"metric": "firmware flash", "value": flash, "unit": "B",
                 "target": "<= 28672", "pass": flash <= 28672, "note": "avr-size .text + .data"})
    rows.append({"metric": "firmware static SRAM", "value": sram, "unit": "B",
                 "target": "<= 1228", "pass": sram <= 1228, "note": ".data + .bss"})
    ob = _onboard_sram()
    rows.append({"metric": "static SRAM of the onboard mode", "value": ob, "unit": "B",
                 "target": "<= 100", "pass": ob <= 100,
                 "note": "sizeof(Pointing) + store flag + EEPROM image/index + bus mode + the "
                         "loop's grid point"})
    return rows
