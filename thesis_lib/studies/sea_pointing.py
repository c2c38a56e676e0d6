"""At sea, pointing at a satellite: how well the arm keeps a geostationary satellite in its beam.

The end-to-end study of the thesis's motivation (Chapter 1): a ship off Rio de Janeiro
(:data:`thesis_lib.core.satellite.RIO_OFFSHORE`) points a small dish at a geostationary satellite
(70° W by default) while it rolls, pitches and yaws on sea states 2–6
(:mod:`thesis_lib.data.sea`). For each strategy the *actual* pointing of the arm (forward kinematics
of the servo positions on the *true* ship attitude) is compared with the satellite's direction
(:func:`thesis_lib.core.satellite.arm_target`, Table 6 convention: yaw about z up from magnetic
north, elevation above the horizontal); the error is the angle between the two directions.

Strategies

* ``none`` — no compensation: the servos hold the joints that point at the satellite from a
  level ship on its mean heading (θ1 = Yaw_e − ψ̄, θ2 = θ3 = E_l/2), truncated to whole
  degrees as the firmware does. Computed from the same ship motion without the emulator (the
  firmware would only hold the pulses; a held servo does not move).
* ``host`` — the thesis's architecture (§4.3): the emulated prototype (real firmware ELF on
  simavr, emulated GY-87, :mod:`thesis_lib.devices.twin`) plays the ship motion; the host reads the
  filtered attitude with the thesis's ``R`` command, solves the thesis's IK
  (:func:`thesis_lib.arm.ik.solve_thesis`, charged ``ik_time_s`` of emulated time) and sends the
  joints with the silent ``U`` over 9600 baud, as fast as the link allows.
* ``onboard`` — protocol 2's ``T`` mode: the host sends the target once; the firmware solves the
  pointing in closed form on its own estimate every 50 Hz loop and drives the servos at 1 µs
  resolution (``firmware/PROTOCOL.md``).

For ``host`` and ``onboard`` the joints are the positions of the twin's HS-422 servo models
(speed-limited, first-order, 8 µs deadband: ``firmware/twin/servo_model.h``) every 10 ms of
its truth log, and the base is the true attitude played; lockstep emulation, so a run is a
function of the seed. The twin computes the same error itself (``truth`` log, in C); the
tests compare the two.

The dish: ``θ3dB ≈ 70 λ/D`` degrees (the usual rule for a parabolic antenna with a typical
illumination taper, e.g. Maral & Bousquet, *Satellite Communications Systems*, §2.2.5); a
0.6 m dish at 12 GHz (Ku-band downlink) has θ3dB ≈ 2.9°; the satellite counts as "in the beam"
while the pointing error is below θ3dB/2 (the −3 dB edge).
"""
from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from thesis_lib.core import angles, satellite
from thesis_lib.data import sea

__all__ = ["SAT_LON_DEG", "HEADING_DEG", "WAVES_FROM_DEG", "DISH_D_M", "FREQ_HZ",
           "beamwidth_deg", "HALF_BEAM_DEG", "SeaRun", "pointing_error_deg", "run_none",
           "run_host", "run_onboard", "summarize", "study", "write_csv", "read_csv",
           "CSV_COLUMNS", "STRATEGIES", "ship_target"]

SAT_LON_DEG = -70.0
"""Satellite longitude (70° W; a Ku-band slot over South America)."""
HEADING_DEG = 0.0
"""Mean compass heading of the ship (magnetic north: the base yaw oscillates about 0)."""
WAVES_FROM_DEG = 60.0
"""Waves from 60° off the starboard bow (both roll and pitch are excited)."""
DISH_D_M = 0.6
FREQ_HZ = 12e9
C_M_S = 299_792_458.0
CSV_COLUMNS = ("strategy", "sea_state", "hs_m", "tp_s", "rms_deg", "p95_deg", "in_beam")
STRATEGIES = ("none", "host", "onboard")


def beamwidth_deg(diameter_m: float = DISH_D_M, freq_hz: float = FREQ_HZ) -> float:
    """3 dB beamwidth of a parabolic dish, ``70 λ/D`` degrees."""
    return 70.0 * (C_M_S / freq_hz) / diameter_m


HALF_BEAM_DEG = beamwidth_deg() / 2.0
"""Half the 3 dB beamwidth of the 0.6 m Ku-band dish (≈ 1.46°)."""


def ship_target(date=2026.5) -> satellite.ArmTarget:
    """The arm's target for the default station and satellite."""
    return satellite.arm_target(*satellite.RIO_OFFSHORE, SAT_LON_DEG, date=date)


def pointing_error_deg(joints_rad: np.ndarray, base_rpy: np.ndarray,
                       target: satellite.ArmTarget) -> np.ndarray:
    """Angle (°) between the arm's x axis and the target, per row.

    The x axis in the world is ``R_zyx(base) · [C23 C1, C23 S1, S23]`` (Eq 4.1 with Eq 2.10);
    ``joints_rad`` (N, 3) θ1..θ3, ``base_rpy`` (N, 3) true roll, pitch, yaw.
    """
    th = np.asarray(joints_rad, dtype=float).reshape(-1, 3)
    b = np.asarray(base_rpy, dtype=float).reshape(-1, 3)
    t1, t23 = th[:, 0], th[:, 1] + th[:, 2]
    u = np.column_stack([np.cos(t23) * np.cos(t1), np.cos(t23) * np.sin(t1), np.sin(t23)])
    R = angles.zyx_matrices(roll=b[:, 0], pitch=b[:, 1], yaw=b[:, 2])
    d = np.einsum("nij,nj->ni", R.reshape(-1, 3, 3), u)
    tv = target.direction()
    cross = np.linalg.norm(np.cross(d, tv), axis=1)
    return np.degrees(np.arctan2(cross, d @ tv))


@dataclass
class SeaRun:
    """One strategy on one sea: the pointing error on the 20 ms servo-frame grid."""

    strategy: str
    motion: sea.ShipMotion
    t: np.ndarray
    """Seconds since the ship motion started (the statistics skip ``settle_s``)."""
    joints_deg: np.ndarray
    base: np.ndarray
    """(N, 3) true roll, pitch, yaw, rad."""
    error_deg: np.ndarray
    settle_s: float = 0.0
    wall_s: float = 0.0
    info: dict = field(default_factory=dict)


def _scenario(motion: sea.ShipMotion, duration_s: float, dt_s: float = 0.02):
    return motion.scenario(duration_s, dt_s)


def _base_at(scn, t: np.ndarray) -> np.ndarray:
    """True base at times t (linear interpolation between the scenario rows, as the twin)."""
    ts, r, p, y = scn
    return np.column_stack([np.interp(t, ts, r), np.interp(t, ts, p), np.interp(t, ts, y)])


def run_none(motion: sea.ShipMotion, target: satellite.ArmTarget, duration_s: float,
             settle_s: float = 0.0) -> SeaRun:
    """No compensation: fixed joints for a level ship on its mean heading (whole degrees)."""
    t0 = time.perf_counter()
    psi = -math.radians(motion.heading_deg)
    half_el = math.degrees(target.elevation) / 2.0
    th_deg = np.trunc([satellite.wrap_deg(math.degrees(target.yaw_e - psi)), half_el, half_el])
    th = np.radians(th_deg)
    if abs(th[0]) > math.pi / 2:
        raise ValueError(f"run_none: the satellite is {math.degrees(th[0]):.1f}° off the bow, "
                         "outside θ1's ±90°; choose another heading")
    scn = _scenario(motion, duration_s)
    t = np.arange(0.0, duration_s, 0.02)
    base = _base_at(scn, t)
    joints = np.tile(th, (len(t), 1))
    err = pointing_error_deg(joints, base, target)
    return SeaRun("none", motion, t, np.tile(th_deg, (len(t), 1)), base, err, settle_s,
                  time.perf_counter() - t0)


def _truth_run(strategy: str, proto, scn, t0: float, duration_s: float, target,
               settle_s: float, wall0: float, info: dict) -> SeaRun:
    """A SeaRun from the twin's truth log: HS-422 servo positions on the true base."""
    tr = proto.twin.truth_series()
    sel = (tr.t >= t0) & (tr.t < t0 + duration_s)
    t = tr.t[sel] - t0
    base = _base_at(scn, t)
    joints = tr.actual[sel]
    err = pointing_error_deg(joints, base, target)
    info = {**info, "harness_error_deg": np.degrees(tr.error[sel])}
    return SeaRun(strategy, None, t, np.degrees(joints), base, err,
                  settle_s, time.perf_counter() - wall0, info)


def _open(seed: int, target: satellite.ArmTarget):
    from thesis_lib.devices.prototype import Prototype

    return Prototype.open(port="emulated", lockstep=True, seed=seed, ack=False,
                          target=(target.yaw_e, target.elevation))


def run_host(motion: sea.ShipMotion, target: satellite.ArmTarget, duration_s: float, *,
             seed: int = 2016, settle_s: float = 20.0, solver: str = "thesis",
             read: str = "R", ik_time_s: float = 0.001) -> SeaRun:
    """The thesis's host-in-the-loop architecture on the emulated prototype (lockstep).

    The emulated ship motion starts at the first host cycle; the first ``settle_s`` seconds
    (the sketch's Kalman filters settling from boot) are excluded from the statistics. The
    joints are the HS-422 models' positions (the twin's truth log, every 10 ms).
    """
    from thesis_lib.devices.prototype import device_time, wait_device

    wall0 = time.perf_counter()
    scn = _scenario(motion, duration_s + 1.0)
    cycles = 0
    with _open(seed, target) as proto:
        wait_device(proto, 0.5)
        t0 = proto.twin.play(*scn)
        t_end = t0 + duration_s
        while device_time(proto) < t_end:
            proto.point(*target.pointing, solver=solver, read=read, ik_time_s=ik_time_s)
            cycles += 1
        wait_device(proto, 0.05)
        run = _truth_run("host", proto, scn, t0, duration_s, target, settle_s, wall0,
                         {"host_cycles": cycles, "cycle_s": duration_s / max(cycles, 1)})
    run.motion = motion
    return run


def run_onboard(motion: sea.ShipMotion, target: satellite.ArmTarget, duration_s: float, *,
                seed: int = 2016, settle_s: float = 20.0) -> SeaRun:
    """Onboard pointing (protocol 2 ``T``): the firmware solves the IK on its own estimate every
    50 Hz loop and drives the servos at 1 µs; the host only sets the target once."""
    from thesis_lib.devices.prototype import wait_device

    wall0 = time.perf_counter()
    scn = _scenario(motion, duration_s + 1.0)
    with _open(seed, target) as proto:
        wait_device(proto, 0.5)
        accepted = proto.point_onboard(target.yaw_e, target.elevation)
        proto.twin.set_target(target.yaw_e, target.elevation)   # truth: the satellite itself
        t0 = proto.twin.play(*scn)
        left = duration_s + 0.05
        while left > 0:                   # runs of 10 s: each answers well within its timeout
            step = min(10.0, left)
            wait_device(proto, step)
            left -= step
        run = _truth_run("onboard", proto, scn, t0, duration_s, target, settle_s, wall0,
                         {"accepted_target": accepted})
    run.motion = motion
    return run


def summarize(run: SeaRun, half_beam_deg: float = HALF_BEAM_DEG) -> dict:
    """RMS, 95th percentile (°) and the share of time within ``half_beam_deg``."""
    e = run.error_deg[(run.t >= run.settle_s) & np.isfinite(run.error_deg)]
    if e.size == 0:
        raise ValueError(f"summarize: no samples after settle_s={run.settle_s} s")
    return {"strategy": run.strategy,
            "rms_deg": float(np.sqrt(np.mean(e ** 2))),
            "p95_deg": float(np.percentile(e, 95)),
            "in_beam": float(np.mean(e <= half_beam_deg))}


_RUNNERS = {"none": run_none, "host": run_host, "onboard": run_onboard}


def study(sea_states=(2, 3, 4, 5, 6), strategies=STRATEGIES, duration_s: float = 600.0,
          seed: int = 2016, settle_s: float = 20.0, progress=None) -> list[dict]:
    """The table: one row per strategy and sea state (columns :data:`CSV_COLUMNS` plus
    ``wall_s``). The ship motion of a sea state is the same for every strategy (seeded)."""
    target = ship_target()
    rows = []
    for code in sea_states:
        motion = sea.for_sea_state(code, seed=seed + code, heading_deg=HEADING_DEG,
                                   heading_to_waves_deg=WAVES_FROM_DEG)
        for strat in strategies:
            if strat not in _RUNNERS:
                raise ValueError(f"study: unknown strategy {strat!r} (use {STRATEGIES})")
            fn = _RUNNERS[strat]
            kw = {"settle_s": settle_s} if strat == "none" else {"settle_s": settle_s,
                                                                  "seed": seed}
            run = fn(motion, target, duration_s + (settle_s if strat == "none" else 0.0), **kw)
            s = summarize(run)
            row = {"strategy": strat, "sea_state": code, "hs_m": motion.hs_m,
                   "tp_s": motion.tp_s, "rms_deg": s["rms_deg"], "p95_deg": s["p95_deg"],
                   "in_beam": s["in_beam"], "wall_s": run.wall_s}
            rows.append(row)
            if progress is not None:
                progress(row)
    return rows


def write_csv(rows: list[dict], path=None) -> Path:
    """Write the table as ``figures/sea_pointing.csv`` (columns :data:`CSV_COLUMNS`)."""
    from thesis_lib.paths import figure_path

    path = figure_path("sea_pointing", "csv") if path is None else Path(path)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for r in rows:
            w.writerow([r["strategy"], r["sea_state"], f"{r['hs_m']:g}", f"{r['tp_s']:g}",
                        f"{r['rms_deg']:.3f}", f"{r['p95_deg']:.3f}", f"{r['in_beam']:.4f}"])
    return path


def read_csv(path=None) -> list[dict]:
    """Read a table written by :func:`write_csv` (numbers as floats, sea_state as int)."""
    from thesis_lib.paths import figure_path

    path = figure_path("sea_pointing", "csv") if path is None else Path(path)
    with open(path, newline="") as fh:
        rd = csv.DictReader(ln for ln in fh if not ln.startswith("#"))
        if tuple(rd.fieldnames or ()) != CSV_COLUMNS:
            raise ValueError(f"{path}: header must be {','.join(CSV_COLUMNS)}, got "
                             f"{rd.fieldnames}")
        out = []
        for lineno, r in enumerate(rd, 2):     # line numbers count data lines only
            try:
                out.append({"strategy": r["strategy"], "sea_state": int(r["sea_state"]),
                            **{k: float(r[k]) for k in CSV_COLUMNS[2:]}})
            except (TypeError, ValueError):
                raise ValueError(f"{path}:{lineno}: not a number in {r}") from None
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m thesis_lib.studies.sea_pointing``: run the study, write the table."""
    import argparse
    import sys

    ap = argparse.ArgumentParser(prog="python -m thesis_lib.studies.sea_pointing",
                                 description="Pointing at a geostationary satellite from a ship "
                                             "off Rio de Janeiro, sea states 2-6 (lockstep "
                                             "emulation; writes figures/sea_pointing.csv).")
    ap.add_argument("--duration", type=float, default=600.0, help="seconds per run (600)")
    ap.add_argument("--sea-states", default="2,3,4,5,6")
    ap.add_argument("--strategies", default=",".join(STRATEGIES))
    ap.add_argument("--seed", type=int, default=2016)
    ap.add_argument("--out", help="CSV path (default figures/sea_pointing.csv)")
    a = ap.parse_args(argv)
    try:
        codes = [int(c) for c in a.sea_states.split(",")]
        strats = a.strategies.split(",")
        t0 = time.perf_counter()
        rows = study(codes, strats, a.duration, a.seed,
                     progress=lambda r: print(f"{r['strategy']:8s} sea state {r['sea_state']}: "
                                              f"RMS {r['rms_deg']:.2f}°, 95 % {r['p95_deg']:.2f}°, "
                                              f"in beam {100 * r['in_beam']:.1f} % "
                                              f"({r['wall_s']:.1f} s wall)", flush=True))
        path = write_csv(rows, a.out)
    except (ValueError, NotImplementedError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path} ({time.perf_counter() - t0:.0f} s wall)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
