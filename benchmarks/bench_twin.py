"""Emulated prototype: emulation speed, base-step → servo latency (host in the loop), firmware cycles per phase.

Runs the real firmware ELF on the simavr harness (``thesis_lib.devices.twin``). Caveat for every timing:
simavr 1.6 times an I2C bit as 1 µs (~10× faster than a 100 kHz bus) and a UART byte as 11 bit
times (1.14 ms; a real 8N1 UART at 9600 baud takes 1.04 ms).

The latency is measured twice: in real time (the host's own compute and the machine's load
count; varies from run to run) and in lockstep (emulated time only, host IK charged 1 ms per
solve: the same number on every machine, what notebook 07 asserts).
"""
from __future__ import annotations

import math
import statistics
import time

from thesis_lib.devices import twin
from thesis_lib.devices.prototype import Prototype, wait_device
from thesis_lib.studies.hil import step_latency

CAVEAT = "simavr: I2C bit = 1 µs (~10x a 100 kHz bus), UART byte = 11 bits"


def emulated_speed(realtime: bool, wall_s: float = 2.0, repeats: int = 3) -> list[float]:
    """Emulated seconds per wall second of ``Prototype.open(port="emulated")``, ``repeats``
    runs of ``wall_s`` each (also used by bench_web)."""
    out = []
    for _ in range(repeats):
        with Prototype.open(port="emulated", realtime=realtime) as p:
            t0, w0 = p.twin.time(), time.monotonic()
            time.sleep(wall_s)
            out.append((p.twin.time() - t0) / (time.monotonic() - w0))
    return out


def run() -> list[dict]:
    twin.build()
    rows = []
    free = emulated_speed(False)
    rows.append({"metric": "emulation speed, free run", "value": statistics.median(free),
                 "unit": "emulated s / wall s", "target": ">= 1 (faster than real time)",
                 "pass": statistics.median(free) >= 1.0,
                 "note": f"median of {len(free)} x 2 s, firmware in its 50 Hz loop"})
    rt = emulated_speed(True, repeats=1)
    rows.append({"metric": "emulation speed, real-time mode", "value": rt[0],
                 "unit": "emulated s / wall s", "target": "1 +- 0.02",
                 "pass": abs(rt[0] - 1) <= 0.02, "note": "cycle-timer throttle"})
    # firmware cycles per loop iteration, by GPIOR0 phase
    with Prototype.open(port="emulated") as p:
        p.twin.profile(reset=True)
        wait_device(p, 4.0)
        prof = p.twin.profile()
    per = prof.per_loop()
    rows.append({"metric": "loop iteration (marker 1 to 1)", "value": prof.loop_mean,
                 "unit": "cycles", "target": "320000 (50 Hz at 16 MHz)",
                 "pass": abs(prof.loop_mean - 320000) < 320, "note": f"{prof.loops} loops"})
    for name in ("sensors", "attitude", "filters", "serial", "idle"):
        c = per.get(name, float("nan"))
        rows.append({"metric": f"phase {name}", "value": c, "unit": "cycles/loop",
                     "target": "", "pass": None,
                     "note": f"{c / 16:.0f} µs" + ("; " + CAVEAT if name == "sensors" else "")})
    work = sum(per.get(k, 0.0) for k in ("sensors", "attitude", "filters", "serial"))
    rows.append({"metric": "work per loop (all but idle)", "value": work, "unit": "cycles/loop",
                 "target": "< 320000", "pass": work < 320000,
                 "note": f"{100 * work / 320000:.1f} % of the 20 ms period"})
    # base step -> first servo pulse change, host in the loop, real time
    steps = [(0.0, 0.0, 20.0), (0.0, 0.0, 0.0), (0.0, 15.0, 0.0), (0.0, 0.0, 0.0)]
    with Prototype.open(port="emulated", lockstep=True, ack=False, seed=2016) as p:
        wait_device(p, 3.0)
        lat = step_latency(p, steps, hold_s=2.5, read="R", ik_time_s=0.001)
    first = [x["first_s"] for x in lat if math.isfinite(x["first_s"])]
    rows.append({"metric": "base step -> first servo change, thesis (R + silent U), lockstep",
                 "value": statistics.median(first) * 1e3, "unit": "ms (median)",
                 "target": "< 500", "pass": statistics.median(first) < 0.5,
                 "note": f"n={len(first)}, range {min(first) * 1e3:.0f}-{max(first) * 1e3:.0f} ms; "
                         f"host cycle {statistics.median(x['dev_total'] for x in lat) * 1e3:.0f} ms "
                         "device time (IK charged 1 ms); deterministic; " + CAVEAT})
    for label, kw, ack in (("driver (F + acknowledged U)", {"read": "F"}, True),
                           ("thesis (R + silent U)", {"read": "R"}, False)):
        label += ", real time"
        with Prototype.open(port="emulated", realtime=True, ack=ack) as p:
            wait_device(p, 3.0)
            lat = step_latency(p, steps, hold_s=2.5, **kw)
        first = [x["first_s"] for x in lat if math.isfinite(x["first_s"])]
        rows.append({"metric": f"base step -> first servo change, {label}",
                     "value": statistics.median(first) * 1e3, "unit": "ms (median)",
                     "target": "< 500", "pass": statistics.median(first) < 0.5,
                     "note": f"n={len(first)}, range {min(first) * 1e3:.0f}-{max(first) * 1e3:.0f} ms; "
                             + CAVEAT})
        rows.append({"metric": f"base step -> servos settled (1 deg), {label}",
                     "value": statistics.median(x["settled_s"] for x in lat), "unit": "s (median)",
                     "target": "", "pass": None,
                     "note": "dominated by the sketch's Kalman step response"})
        rows.append({"metric": f"host cycle (read + IK + send), {label}",
                     "value": statistics.median(x["total"] for x in lat) * 1e3, "unit": "ms",
                     "target": "", "pass": None,
                     "note": f"read {statistics.median(x['read'] for x in lat) * 1e3:.1f}, "
                             f"IK {statistics.median(x['ik'] for x in lat) * 1e3:.2f}, "
                             f"send {statistics.median(x['send'] for x in lat) * 1e3:.1f} ms"})
    return rows
