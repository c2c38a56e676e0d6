"""At sea: look angles for 10⁶ stations (vectorised vs a Python loop), and one 10-minute sea run through the emulated prototype (ratio to real time).

The Python loop is timed on 10⁴ of the same stations and scaled by 100 (a full loop would
take minutes); the vectorised call does all 10⁶. The sea runs are lockstep (a function of the
seed, not of the machine's load, but their wall time is): "onboard" sets the target once
(``T``) and plays 600 s of sea state 5 (one ``run``); "host" closes the thesis's
host-in-the-loop (R + IK + silent U) for 600 s; the idle-skip row compares 60 s of host mode
with and without ``fastidle``. Both include the twin's HS-422 models and truth log.

The lever-arm rows (issue 19): onboard pointing on sea state 6 with the GY-87 15 m above the
ship's motion centre (six degrees of freedom, datasheet sensors, the firmware's lever-arm
compensation set to 15 m), with each estimator and each heading source (the GY-87's
magnetometer, ``H0``; the ship's gyrocompass, ``H1``, NMEA HDT fed by the twin); the target is
the 0.6 m Ku-band dish in its beam ≥ 95 % of the time (``LEVER_ARM_TARGET``) for onboard
pointing with the gyrocompass heading.
"""
from __future__ import annotations

import time

import numpy as np

from thesis_lib.core import satellite
from thesis_lib.data import sea
from thesis_lib.devices import twin
from thesis_lib.studies import sea_pointing

N = 1_000_000
N_LOOP = 10_000
LEVER_ARM_TARGET = 0.95
"""Share of time in the beam wanted on sea state 6 with a 15 m mast (onboard pointing)."""
LEVER_ARM_DURATION_S = 300.0


def _look_angle_rows() -> list[dict]:
    rng = np.random.default_rng(1)
    lat, lon = rng.uniform(-80, 80, N), rng.uniform(-180, 180, N)
    t0 = time.perf_counter()
    satellite.look_angles(lat, lon, -70.0)
    vec = time.perf_counter() - t0
    t0 = time.perf_counter()
    for i in range(N_LOOP):
        satellite.look_angles(float(lat[i]), float(lon[i]), -70.0)
    loop = (time.perf_counter() - t0) * (N / N_LOOP)
    return [{"metric": "look angles, 10^6 stations, vectorised", "value": vec, "unit": "s",
             "target": "", "pass": None, "note": "one numpy call"},
            {"metric": "look angles, Python loop over the same stations", "value": loop,
             "unit": "s", "target": "", "pass": None,
             "note": f"timed on {N_LOOP} stations, scaled x{N // N_LOOP}"},
            {"metric": "look angles: loop / vectorised", "value": loop / vec, "unit": "x",
             "target": ">= 100", "pass": loop / vec >= 100, "note": "same run"}]


def _emulation(seconds: float, fast_idle: bool, scn) -> float:
    from thesis_lib.devices.prototype import Prototype, wait_device

    with Prototype.open(port="emulated", lockstep=True, ack=False, fast_idle=fast_idle) as p:
        p.twin.play(*scn)
        t0 = time.perf_counter()
        wait_device(p, seconds)
        return time.perf_counter() - t0


def run() -> list[dict]:
    twin.build()
    rows = _look_angle_rows()
    m = sea.for_sea_state(5, seed=2021, heading_deg=sea_pointing.HEADING_DEG,
                          heading_to_waves_deg=sea_pointing.WAVES_FROM_DEG)
    scn = m.scenario(61.0, 0.02)
    slow = _emulation(60.0, False, scn)
    fast = _emulation(60.0, True, scn)
    # >= 2: the skip is on (it was silently off for a while: firmware/twin/fastidle.h "Fixed")
    rows.append({"metric": "idle skip (fastidle) speed-up, 60 s host mode", "value": slow / fast,
                 "unit": "x", "target": ">= 2 (skip on)", "pass": slow / fast >= 2,
                 "note": f"{60 / slow:.1f}x -> {60 / fast:.1f}x real time"})
    tgt = sea_pointing.ship_target()
    for label, fn in (("onboard pointing (T)", sea_pointing.run_onboard),
                      ("thesis host-in-the-loop", sea_pointing.run_host)):
        t0 = time.perf_counter()
        r = fn(m, tgt, 600.0)
        w = time.perf_counter() - t0
        s = sea_pointing.summarize(r)
        extra = (f"; {r.info['host_cycles']} host cycles of {r.info['cycle_s'] * 1e3:.0f} ms"
                 if "host_cycles" in r.info else "")
        rows.append({"metric": f"10-min sea run, {label}, lockstep", "value": 600.0 / w,
                     "unit": "x real time", "target": ">= 5 (<= 120 s wall)",
                     "pass": 600.0 / w >= 5,
                     "note": f"{w:.1f} s wall, sea state 5, RMS {s['rms_deg']:.2f} deg{extra}"})
    for est, hd in [(e, h) for h in sea_pointing.HEADINGS for e in sea_pointing.ESTIMATORS]:
        r = sea_pointing.run_row(6, "onboard", 15.0, est, duration_s=LEVER_ARM_DURATION_S,
                                 heading=hd)
        rows.append({"metric": f"in beam, sea state 6, 15 m mast (lever arm compensated), "
                               f"onboard pointing, {est} estimator, {hd} heading",
                     "value": 100 * r["in_beam"], "unit": "%",
                     "target": f">= {100 * LEVER_ARM_TARGET:.0f} %",
                     "pass": r["in_beam"] >= LEVER_ARM_TARGET,
                     "note": f"{LEVER_ARM_DURATION_S:.0f} s after 20 s settling, RMS "
                             f"{r['rms_deg']:.2f} deg, 6 DOF, datasheet sensors; "
                             f"{r['wall_s']:.0f} s wall"})
    return rows
