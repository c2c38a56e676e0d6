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

Motion as it is (issue 19). With ``mount_height_m`` set, a run plays the ship motion in six
degrees of freedom (:meth:`thesis_lib.data.sea.ShipMotion.scenario6`): the GY-87 sits that high
above the ship's motion centre (lever arm ``(0, 0, h)``, body frame), so its accelerometer
reads ``f = Rᵀ(a_c − g) + α × r + ω × (ω × r)`` — the heave, surge and sway accelerations and
the roll's tangential and centripetal terms — not gravity alone, and its gyroscope the body
rates; the sensors are the datasheet model (``Twin(sensor_model="datasheet",
calibrated=True)``: MPU6050 and HMC5883L noise densities, gyro bias walk; accelerometer
offsets and hull iron taken as calibrated away), and the firmware is told where it sits
(``K7 0 0 h``): it removes ``α × r + ω × (ω × r)`` from the accelerometer before both
estimators, as marine motion sensors do (protocol 3, PROTOCOL.md "Lever-arm compensation").
``estimator`` selects what the firmware's ``R``/``F`` and its onboard pointing use:
``"thesis"`` (the three Kalman filters, ``O0``) or ``"onboard"`` (the quaternion filter,
``O1``). ``heading`` is ``"magnetometer"`` (``H0``) or ``"gyrocompass"`` (``H1``: the twin
feeds NMEA ``$HEHDT`` sentences of the true heading, :data:`GYROCOMPASS_HZ`). Without
``mount_height_m`` a run is issue 12's (the attitude only, the sensors at rest on it, the
thesis's noise model).

The table (:func:`study`, :data:`CSV_COLUMNS`): sea states 2, 4, 6 and ``"envelope"`` (the
datasheet test motion, :class:`thesis_lib.data.sea.SinusoidalMotion`), mount heights 0, 5 and
15 m, strategies none / host / onboard, estimators thesis / onboard; independent runs go to
``jobs`` worker processes.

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
from typing import Sequence

import numpy as np

from thesis_lib.core import angles, satellite
from thesis_lib.data import sea

__all__ = ["SAT_LON_DEG", "HEADING_DEG", "WAVES_FROM_DEG", "DISH_D_M", "FREQ_HZ",
           "beamwidth_deg", "HALF_BEAM_DEG", "SeaRun", "pointing_error_deg", "run_none",
           "run_host", "run_onboard", "summarize", "study", "write_csv", "read_csv",
           "CSV_COLUMNS", "STRATEGIES", "ship_target", "ESTIMATORS", "HEADINGS", "SEA_CASES",
           "MOUNT_HEIGHTS_M", "motion_for", "run_row", "CSV_COLUMNS_V1", "GYROCOMPASS_HZ",
           "GYROCOMPASS_NOISE_DEG", "GYROCOMPASS_STRATEGIES", "grid"]

SAT_LON_DEG = -70.0
"""Satellite longitude (70° W; a Ku-band slot over South America)."""
HEADING_DEG = 0.0
"""Mean compass heading of the ship (magnetic north: the base yaw oscillates about 0)."""
WAVES_FROM_DEG = 60.0
"""Waves from 60° off the starboard bow (both roll and pitch are excited)."""
DISH_D_M = 0.6
FREQ_HZ = 12e9
C_M_S = 299_792_458.0
CSV_COLUMNS = ("strategy", "sea_state", "hs_m", "tp_s", "mount_height_m", "estimator",
               "heading", "rms_deg", "p95_deg", "in_beam")
CSV_COLUMNS_V1 = ("strategy", "sea_state", "hs_m", "tp_s", "rms_deg", "p95_deg", "in_beam")
"""Issue 12's table (no lever arm, the thesis's estimator, magnetometer heading): still read."""
STRATEGIES = ("none", "host", "onboard")
ESTIMATORS = ("thesis", "onboard")
"""``O0`` (the thesis's Kalman filters) and ``O1`` (the onboard quaternion filter)."""
HEADINGS = ("magnetometer", "gyrocompass")
"""Heading sources: the GY-87's magnetometer (``H0``) or the ship's gyrocompass (``H1``: the
twin sends ``$HEHDT`` sentences of the true heading at :data:`GYROCOMPASS_HZ` with
:data:`GYROCOMPASS_NOISE_DEG` of white noise)."""
GYROCOMPASS_HZ = 10.0
"""HDT sentences per second (marine gyrocompasses: 1 Hz or faster, often 10 Hz)."""
GYROCOMPASS_NOISE_DEG = 0.1
"""White noise of the emulated gyrocompass heading, degrees RMS (a marine gyrocompass's
settle-point error is of this order, e.g. ±0.1–0.25° secant latitude in IMO A.424(XI)
terms; illustrative)."""
GYROCOMPASS_STRATEGIES = ("onboard",)
"""Strategies with gyrocompass rows: the issue's target is onboard pointing; the host strategy's
heading enters the same estimator (``R``) but its error is dominated by the link (the 9600-baud
round trip per update), so its gyrocompass rows would repeat the onboard ones' lesson at twice
the emulation time."""
SEA_CASES = (2, 4, 6, "envelope")
"""Rows of the table: WMO sea states and the datasheet test motion."""
MOUNT_HEIGHTS_M = (0.0, 5.0, 15.0)
"""Heights of the GY-87 above the ship's motion centre (SAILOR 900-class installation manuals
limit it by the roll period: 12 m at 4 s ... 48 m at 8 s)."""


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


def _scenario(motion: sea.ShipMotion, duration_s: float, dt_s: float = 0.02,
              mount_height_m: float | None = None):
    if mount_height_m is None:
        return motion.scenario(duration_s, dt_s)
    return motion.scenario6(duration_s, dt_s, lever_arm_m=(0.0, 0.0, float(mount_height_m)))


def _base_at(scn, t: np.ndarray) -> np.ndarray:
    """True base at times t (linear interpolation between the scenario rows, as the twin)."""
    ts, r, p, y = scn[:4]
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


def _open(seed: int, target: satellite.ArmTarget, mount_height_m: float | None = None,
          estimator: str = "thesis", gyro_bias=None, heading: str = "magnetometer"):
    from thesis_lib.devices.prototype import Prototype

    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator must be one of {ESTIMATORS}, got {estimator!r}")
    if heading not in HEADINGS:
        raise ValueError(f"heading must be one of {HEADINGS}, got {heading!r}")
    sensors = {} if mount_height_m is None else {"sensor_model": "datasheet", "calibrated": True}
    if gyro_bias is not None:
        sensors["gyro_bias"] = tuple(gyro_bias)
    proto = Prototype.open(port="emulated", lockstep=True, seed=seed, ack=False,
                           target=(target.yaw_e, target.elevation), **sensors)
    if estimator == "onboard":
        proto.select_estimator(1)
    if mount_height_m is not None:      # lever-arm compensation: the firmware knows where it is
        proto.set_lever_arm((0.0, 0.0, float(mount_height_m)))
    if heading == "gyrocompass":
        proto.twin.gyrocompass(GYROCOMPASS_HZ, GYROCOMPASS_NOISE_DEG)
        proto.select_heading("gyrocompass")
    return proto


def run_host(motion: sea.ShipMotion, target: satellite.ArmTarget, duration_s: float, *,
             seed: int = 2016, settle_s: float = 20.0, solver: str = "thesis",
             read: str = "R", ik_time_s: float = 0.001, mount_height_m: float | None = None,
             estimator: str = "thesis", heading: str = "magnetometer") -> SeaRun:
    """The thesis's host-in-the-loop architecture on the emulated prototype (lockstep).

    The emulated ship motion starts at the first host cycle; the first ``settle_s`` seconds
    (the sketch's Kalman filters settling from boot) are excluded from the statistics. The
    joints are the HS-422 models' positions (the twin's truth log, every 10 ms).
    ``mount_height_m``: six degrees of freedom, the sensor that high above the motion centre
    (module docstring, with the firmware's lever-arm compensation set to it, ``K7``);
    ``estimator``: ``"thesis"`` or ``"onboard"`` (``O1``); ``heading``: ``"magnetometer"`` or
    ``"gyrocompass"`` (``H1`` and the twin's NMEA HDT feed).
    """
    from thesis_lib.devices.prototype import device_time, wait_device

    wall0 = time.perf_counter()
    scn = _scenario(motion, duration_s + 1.0, mount_height_m=mount_height_m)
    cycles = 0
    with _open(seed, target, mount_height_m, estimator, heading=heading) as proto:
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
                seed: int = 2016, settle_s: float = 20.0, mount_height_m: float | None = None,
                estimator: str = "thesis", gyro_bias=None,
                heading: str = "magnetometer") -> SeaRun:
    """Onboard pointing (protocol 2 ``T``): the firmware solves the IK on its own estimate every
    50 Hz loop and drives the servos at 1 µs; the host only sets the target once.
    ``mount_height_m``, ``estimator`` and ``heading`` as :func:`run_host`; ``gyro_bias`` (counts) overrides
    the twin's seeded constant gyro bias."""
    from thesis_lib.devices.prototype import wait_device

    wall0 = time.perf_counter()
    scn = _scenario(motion, duration_s + 1.0, mount_height_m=mount_height_m)
    with _open(seed, target, mount_height_m, estimator, gyro_bias, heading) as proto:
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


def motion_for(case, seed: int = 2016):
    """The ship motion of a table row: a WMO sea state (seeded ``seed + code``, the study's
    heading and wave direction) or ``"envelope"`` (the datasheet test motion)."""
    if case == "envelope":
        return sea.ShipMotion.envelope(heading_deg=HEADING_DEG)
    code = int(case)
    return sea.for_sea_state(code, seed=seed + code, heading_deg=HEADING_DEG,
                             heading_to_waves_deg=WAVES_FROM_DEG)


def run_row(case, strategy: str, mount_height_m: float | None = None,
            estimator: str = "thesis", duration_s: float = 600.0, seed: int = 2016,
            settle_s: float = 20.0, heading: str = "magnetometer") -> dict:
    """One row of the table (a function of its arguments only: runs in any process)."""
    if strategy not in _RUNNERS:
        raise ValueError(f"study: unknown strategy {strategy!r} (use {STRATEGIES})")
    motion = motion_for(case, seed)
    target = ship_target()
    if strategy == "none":
        run = run_none(motion, target, duration_s + settle_s, settle_s=settle_s)
        est = heading = "-"
    else:
        run = _RUNNERS[strategy](motion, target, duration_s, settle_s=settle_s, seed=seed,
                                 mount_height_m=mount_height_m, estimator=estimator,
                                 heading=heading)
        est = estimator
    st = summarize(run)
    return {"strategy": strategy, "sea_state": case if case == "envelope" else int(case),
            "hs_m": float(motion.hs_m), "tp_s": float(motion.tp_s),
            "mount_height_m": float("nan") if mount_height_m is None else float(mount_height_m),
            "estimator": est, "heading": heading, "rms_deg": st["rms_deg"],
            "p95_deg": st["p95_deg"], "in_beam": st["in_beam"], "wall_s": run.wall_s}


def _run_task(task: dict) -> dict:
    return run_row(**task)


def grid(sea_states=SEA_CASES, strategies=STRATEGIES, duration_s: float = 600.0,
         seed: int = 2016, settle_s: float = 20.0, *, heights=MOUNT_HEIGHTS_M,
         estimators=ESTIMATORS, headings=HEADINGS) -> list[dict]:
    """The runs of :func:`study`, as keyword arguments of :func:`run_row` (``none`` once per
    sea case; gyrocompass rows only for :data:`GYROCOMPASS_STRATEGIES` and a mount height)."""
    common = {"duration_s": duration_s, "seed": seed, "settle_s": settle_s}
    tasks = []
    for case in sea_states:
        for st in strategies:
            if st == "none":
                tasks.append({"case": case, "strategy": st, **common})
                continue
            for hd in headings:
                if hd == "gyrocompass" and st not in GYROCOMPASS_STRATEGIES:
                    continue
                for h in heights:
                    if hd == "gyrocompass" and h is None:
                        continue                  # issue 12's table: magnetometer only
                    for e in estimators:
                        tasks.append({"case": case, "strategy": st, "mount_height_m": h,
                                      "estimator": e, "heading": hd, **common})
    return tasks


def study(sea_states=SEA_CASES, strategies=STRATEGIES, duration_s: float = 600.0,
          seed: int = 2016, settle_s: float = 20.0, progress=None, *,
          heights=MOUNT_HEIGHTS_M, estimators=ESTIMATORS, jobs: int = 2,
          headings=HEADINGS) -> list[dict]:
    """The table: one row per sea case, strategy, mount height and estimator (columns
    :data:`CSV_COLUMNS` plus ``wall_s``); ``none`` does not use the sensors, so it is run once
    per sea case and listed at every height (estimator and heading ``-``). The ship motion of a
    case is the same for every row (seeded). Independent runs go to ``jobs`` processes
    (lockstep emulation: the rows do not depend on ``jobs`` or on the order). ``headings``:
    the magnetometer rows for every strategy; gyrocompass rows for
    :data:`GYROCOMPASS_STRATEGIES` only (why: there)."""
    for st in strategies:
        if st not in _RUNNERS:
            raise ValueError(f"study: unknown strategy {st!r} (use {STRATEGIES})")
    for e in estimators:
        if e not in ESTIMATORS:
            raise ValueError(f"study: unknown estimator {e!r} (use {ESTIMATORS})")
    for hd in headings:
        if hd not in HEADINGS:
            raise ValueError(f"study: unknown heading {hd!r} (use {HEADINGS})")
    tasks = grid(sea_states, strategies, duration_s, seed, settle_s, heights=heights,
                 estimators=estimators, headings=headings)
    results: list[dict | None] = [None] * len(tasks)
    from tqdm.auto import tqdm

    bar = tqdm(total=len(tasks), desc="sea-pointing runs", unit="run", disable=None)
    user_progress = progress

    def progress(row: dict) -> None:                     # noqa: F811 (the bar, then the caller's)
        bar.update(1)
        if user_progress is not None:
            user_progress(row)

    if jobs > 1 and len(tasks) > 1:
        import concurrent.futures as cf
        import multiprocessing as mp

        with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=mp.get_context("spawn")) as ex:
            futs = {ex.submit(_run_task, t): i for i, t in enumerate(tasks)}
            for fut in cf.as_completed(futs):
                results[futs[fut]] = row = fut.result()
                progress(row)
    else:
        for i, t in enumerate(tasks):
            results[i] = row = _run_task(t)
            progress(row)
    rows = []
    for t, r in zip(tasks, results):
        if t["strategy"] == "none":
            rows += [{**r, "mount_height_m": float("nan") if h is None else float(h)}
                     for h in heights]
        else:
            rows.append(r)
    bar.close()
    return rows


def write_csv(rows: list[dict], path=None, comments: Sequence[str] = ()) -> Path:
    """Write the table as ``figures/sea_pointing.csv`` (columns :data:`CSV_COLUMNS`; ``#``
    comment lines first)."""
    from thesis_lib.paths import figure_path

    path = figure_path("sea_pointing", "csv") if path is None else Path(path)
    with open(path, "w", newline="") as fh:
        for c in comments:
            fh.write(f"# {c}\n")
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for r in rows:
            w.writerow([r["strategy"], r["sea_state"], f"{r['hs_m']:g}", f"{r['tp_s']:g}",
                        f"{r.get('mount_height_m', float('nan')):g}",
                        r.get("estimator", "thesis"), r.get("heading", "magnetometer"),
                        f"{r['rms_deg']:.3f}", f"{r['p95_deg']:.3f}", f"{r['in_beam']:.4f}"])
    return path


def read_csv(path=None) -> list[dict]:
    """Read a table written by :func:`write_csv` (numbers as floats, a sea state code as int,
    ``"envelope"`` as is); issue 12's table (:data:`CSV_COLUMNS_V1`) reads with
    ``mount_height_m`` NaN, the thesis's estimator and the magnetometer heading."""
    from thesis_lib.paths import figure_path

    path = figure_path("sea_pointing", "csv") if path is None else Path(path)
    with open(path, newline="") as fh:
        rd = csv.DictReader(ln for ln in fh if not ln.startswith("#"))
        cols = tuple(rd.fieldnames or ())
        if cols not in (CSV_COLUMNS, CSV_COLUMNS_V1):
            raise ValueError(f"{path}: header must be {','.join(CSV_COLUMNS)}, got "
                             f"{rd.fieldnames}")
        out = []
        for lineno, r in enumerate(rd, 2):     # line numbers count data lines only
            try:
                ss = r["sea_state"]
                row = {"strategy": r["strategy"],
                       "sea_state": ss if ss == "envelope" else int(ss),
                       **{k: float(r[k]) for k in ("hs_m", "tp_s", "rms_deg", "p95_deg",
                                                   "in_beam")}}
                if cols == CSV_COLUMNS:
                    row.update(mount_height_m=float(r["mount_height_m"]),
                               estimator=r["estimator"], heading=r["heading"])
                else:
                    row.update(mount_height_m=float("nan"), estimator="thesis",
                               heading="magnetometer")
                out.append(row)
            except (TypeError, ValueError):
                raise ValueError(f"{path}:{lineno}: not a number in {r}") from None
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m thesis_lib.studies.sea_pointing``: run the study, write the table."""
    import argparse
    import sys

    ap = argparse.ArgumentParser(prog="python -m thesis_lib.studies.sea_pointing",
                                 description="Pointing at a geostationary satellite from a ship "
                                             "off Rio de Janeiro: sea states and the datasheet "
                                             "envelope, mount heights, estimators (lockstep "
                                             "emulation; writes figures/sea_pointing.csv).")
    ap.add_argument("--duration", type=float, default=600.0, help="seconds per run (600)")
    ap.add_argument("--settle", type=float, default=20.0,
                    help="seconds of settling before each run's statistics (20)")
    ap.add_argument("--sea-states", default=",".join(map(str, SEA_CASES)),
                    help="comma list of WMO codes and/or 'envelope' (default 2,4,6,envelope)")
    ap.add_argument("--strategies", default=",".join(STRATEGIES))
    ap.add_argument("--heights", default=",".join(f"{h:g}" for h in MOUNT_HEIGHTS_M),
                    help="mount heights above the motion centre, m (default 0,5,15)")
    ap.add_argument("--estimators", default=",".join(ESTIMATORS))
    ap.add_argument("--headings", default=",".join(HEADINGS),
                    help="magnetometer and/or gyrocompass (gyrocompass rows: onboard only)")
    ap.add_argument("--at-rest", action="store_true",
                    help="issue 12's table: the sensors at rest on the attitude (no lever arm, "
                         "thesis noise model, thesis estimator); ignores --heights/--estimators")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--seed", type=int, default=2016)
    ap.add_argument("--out", help="CSV path (default figures/sea_pointing.csv)")
    a = ap.parse_args(argv)
    try:
        cases = [c if c == "envelope" else int(c) for c in a.sea_states.split(",")]
        strats = a.strategies.split(",")
        heights = [None] if a.at_rest else [float(h) for h in a.heights.split(",")]
        ests = ["thesis"] if a.at_rest else a.estimators.split(",")
        hdgs = ["magnetometer"] if a.at_rest else a.headings.split(",")
        t0 = time.perf_counter()
        rows = study(cases, strats, a.duration, a.seed, settle_s=a.settle, heights=heights,
                     estimators=ests,
                     jobs=a.jobs, headings=hdgs,
                     progress=lambda r: print(f"{r['strategy']:8s} {str(r['sea_state']):8s} "
                                              f"h {r['mount_height_m']:4g} m {r['estimator']:7s}"
                                              f" {r['heading']:12s}"
                                              f": RMS {r['rms_deg']:.2f}°, 95 % "
                                              f"{r['p95_deg']:.2f}°, in beam "
                                              f"{100 * r['in_beam']:.1f} % "
                                              f"({r['wall_s']:.1f} s wall)", flush=True))
        wall = time.perf_counter() - t0
        path = write_csv(rows, a.out, comments=[
            "synthetic: yes -- the sea-pointing table (issues 12, 19), seeded ship motion "
            "through the lockstep emulated prototype, six degrees of freedom",
            f"made by: python -m thesis_lib.studies.sea_pointing {' '.join(argv or sys.argv[1:])}"
            f" ({a.duration:g} s per run after {a.settle:g} s of settling, seed {a.seed}; "
            f"{wall:.0f} s wall, {a.jobs} jobs)",
            ("sensors at rest on the attitude (issue 12: no lever arm, thesis noise model)"
             if a.at_rest else
             "sensor at mount_height_m above the motion centre (lever arm 0,0,h), the "
             "firmware's lever-arm compensation set to it (K7), datasheet sensor model "
             "(calibrated); heading magnetometer (H0) or gyrocompass (H1: the twin's NMEA "
             f"HDT at {GYROCOMPASS_HZ:g} Hz, {GYROCOMPASS_NOISE_DEG:g} deg noise; onboard "
             "rows only); none: no sensors (same at every height)"),
            f"in_beam = share of time within half the 3 dB beamwidth of a 0.6 m dish at 12 GHz "
            f"({HALF_BEAM_DEG:.3f} deg)"])
    except (ValueError, NotImplementedError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path} ({wall:.0f} s wall)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
