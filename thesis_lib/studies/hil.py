"""Host-in-the-loop experiments on the emulated prototype (§4.3, §5.4; notebook 07).

Appendix B's Case II closed through the
host (:func:`case2_experiment`, a :class:`HILRun`), the latency from a base step to the servo
pulses (:func:`step_latency`), the servo sweep behind Figure 17 (:func:`servo_sweep`), a short
host-in-the-loop run with the firmware's loop profile behind Figure 21 (:func:`pointing_cycles`)
and where a cycle's time goes (:func:`cycle_budget`). Each starts or drives the emulated
prototype through :class:`thesis_lib.devices.prototype.Prototype`; the figures only draw the results.
Times are *device* times (emulated seconds, :func:`thesis_lib.devices.prototype.device_time`).
"""
from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import Sequence

import numpy as np

from thesis_lib.arm import ik
from thesis_lib.core.angles import wrap_angle_scalar
from thesis_lib.devices.prototype import Prototype, PrototypeError, device_time, settle, wait_device
from thesis_lib.devices.twin import read_servo_log
from thesis_lib.studies.case2 import case2_base_trajectory

__all__ = ["HILRun", "case2_experiment", "step_latency", "servo_sweep",
           "pointing_cycles", "cycle_budget"]


@dataclass
class HILRun:
    """A host-in-the-loop run on the emulated prototype (device times, s; angles, rad)."""

    target: tuple[float, float]
    scenario: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    """(t, roll, pitch, yaw) of the base as played (device time)."""
    cycles: list[dict]
    """Per host cycle: ``t`` (device time after the cycle), ``base_est`` (roll, pitch, yaw),
    ``theta`` sent, ``read``/``ik``/``send``/``total`` wall seconds and, in lockstep,
    ``dev_read``/``dev_ik``/``dev_send``/``dev_total`` emulated seconds."""
    t: np.ndarray
    """Time grid of the servo frames (20 ms)."""
    joints: np.ndarray
    """(N, 3) joint angles decoded from the servo pulses at ``t``."""
    base: np.ndarray
    """(N, 3) true base (roll, pitch, yaw) at ``t``."""
    pointing: np.ndarray
    """(N, 2) end-effector (yaw_e, pitch_e) from the decoded joints on the true base."""
    error: np.ndarray
    """(N,) pointing error ‖x_d − x_e‖ (yaw wrapped), rad."""
    ideal_error: np.ndarray
    """(N,) error of an instantaneous host (closed-form IK on the true base), 1° servo steps."""
    lag_s: float
    """Delay of the servo joint-1 trajectory behind the ideal one (cross-correlation)."""


def _servo_series(proto: Prototype, t_grid: np.ndarray) -> np.ndarray:
    """Joint angles (deg) at each grid time from the servo log (last pulse before t)."""
    log = read_servo_log(proto.twin.servo_log)
    out = np.empty((len(t_grid), 3))
    for ch in (1, 2, 3):
        sel = log["servo"] == ch
        ts, js = log["t"][sel], log["joint_deg"][sel]
        idx = np.searchsorted(ts, t_grid, side="right") - 1
        out[:, ch - 1] = np.where(idx >= 0, js[np.clip(idx, 0, None)], 0.0)
    return out


def case2_experiment(proto: Prototype, *, step_s: float = 0.2, k_max: int = 70,
                     target=None, solver: str = "thesis", lead_s: float = 1.0,
                     tail_s: float = 1.0, **solver_kwargs) -> HILRun:
    """Appendix B's Case II base oscillation played on the emulated prototype, closed through
    the host (read ``F`` → IK → ``U``) as fast as the 9600-baud link allows.

    The base follows ``case2_base_trajectory`` with one step ``k`` every ``step_s`` device
    seconds (linear between steps). Needs a Twin started with ``servo_log=`` (the decoded
    pulses give the joint trajectory). With ``lockstep=True`` the whole run is a function of
    the seed (the host's compute is charged ``ik_time_s`` emulated seconds per solve, default
    0); with ``realtime=True`` the host's real compute time counts, and so does the machine's
    load (demonstration only: its numbers vary from run to run).
    """
    tw = proto.twin
    if tw is None or tw.servo_log is None:
        raise PrototypeError("case2_experiment needs the emulated prototype with servo_log=...")
    target = ik.CASE_I_GOAL if target is None else tuple(target)
    k, roll, pitch, yaw = case2_base_trajectory(k_max)
    ts = np.concatenate([[0.0], lead_s + k * step_s])
    sc = [np.concatenate([[0.0], a]) for a in (roll, pitch, yaw)]
    proto.point(*target, solver=solver, **solver_kwargs)   # start from the goal pose
    wait_device(proto, 0.2)                                  # ... reached by the servos
    t0 = tw.play(ts, *sc)
    cycles = []
    t_end = t0 + ts[-1] + tail_s
    while True:
        r = proto.point(*target, solver=solver, **solver_kwargs)
        t_now = device_time(proto)
        cycles.append({"t": t_now, "base_est": r.attitude.base, "theta": r.ik.theta,
                       "iterations": r.ik.iterations, **r.timing,
                       **{f"dev_{k}": v for k, v in r.device_timing.items()}})
        if t_now >= t_end:
            break
    wait_device(proto, 0.1)
    grid = np.arange(t0, t_end, 0.02)
    joints = np.radians(_servo_series(proto, grid))
    tr = grid - t0
    base = np.column_stack([np.interp(tr, ts, sc[0]), np.interp(tr, ts, sc[1]),
                            np.interp(tr, ts, sc[2])])
    pointing = np.array([proto.arm.pointing(j, b) for j, b in zip(joints, base)])
    err = np.hypot([wrap_angle_scalar(target[0] - y) for y in pointing[:, 0]],
                   target[1] - pointing[:, 1])
    ideal = np.empty_like(joints)
    for i, b in enumerate(base):
        th = ik.solve_closed_form(proto.arm, target, tuple(b)).theta
        ideal[i] = np.radians(np.clip(np.trunc(np.degrees(th)), -90, 90))
    ip = np.array([proto.arm.pointing(j, b) for j, b in zip(ideal, base)])
    ierr = np.hypot([wrap_angle_scalar(target[0] - y) for y in ip[:, 0]], target[1] - ip[:, 1])
    a = joints[:, 0] - joints[:, 0].mean()
    b = ideal[:, 0] - ideal[:, 0].mean()
    lags = np.arange(0, min(len(a) // 3, 150))
    xc = [np.dot(a[L:], b[:len(b) - L]) for L in lags]
    lag = float(lags[int(np.argmax(xc))] * 0.02)
    return HILRun(target, (ts + t0, *sc), cycles, grid, joints, base, pointing, err, ierr, lag)


def step_latency(proto: Prototype, steps_deg: Sequence[Sequence[float]] | None = None, *,
                 target=None, solver: str = "thesis", hold_s: float = 8.0,
                 settled_deg: float = 1.0, **solver_kwargs) -> list[dict]:
    """Latency from a base step to the servo pulses, the host-in-the-loop running meanwhile.

    For each base step (roll, pitch, yaw in degrees, applied at device time ``t_step``):
    ``first_s`` is the delay to the first servo pulse of a new whole degree, ``settled_s`` the
    delay until every joint stays within ``settled_deg`` of its final value (the firmware's
    Kalman filters take most of it). Host cycle timings are averaged over the hold (medians;
    ``dev_*`` keys: emulated seconds, lockstep only). Deterministic with ``lockstep=True``.
    """
    tw = proto.twin
    if tw is None:
        raise PrototypeError("step_latency needs the emulated prototype (it steps the base)")
    target = ik.CASE_I_GOAL if target is None else tuple(target)
    steps = steps_deg or [(0.0, 0.0, 20.0), (0.0, 0.0, 0.0), (0.0, 15.0, 0.0), (0.0, 0.0, 0.0)]
    out = []
    for st in steps:
        before = tw.joints_deg()
        t_step = tw.set_attitude(*(math.radians(v) for v in st))
        cyc = []
        while device_time(proto) - t_step < hold_s:
            r = proto.point(*target, solver=solver, **solver_kwargs)
            cyc.append({**r.timing, **{f"dev_{k}": v for k, v in r.device_timing.items()}})
        evs = [e for e in list(tw.servo_events) if e.t > t_step]
        # first pulse of a new whole degree on any joint (pulse jitter is < 0.6°)
        first = min((e.t for e in evs if abs(e.joint_deg - before[e.channel - 1]) > 0.6),
                    default=float("nan")) - t_step
        final = {ch: np.median([e.joint_deg for e in evs if e.channel == ch][-3:])
                 if any(e.channel == ch for e in evs) else None for ch in (1, 2, 3)}
        settled = 0.0
        for e in evs:
            f = final[e.channel]
            if f is not None and abs(e.joint_deg - f) > settled_deg:
                settled = e.t - t_step
        out.append({"step_deg": tuple(st), "first_s": first, "settled_s": settled,
                    "events": len(evs), "host_cycles": len(cyc),
                    **{k: float(np.median([c[k] for c in cyc])) for k in cyc[0]}})
    return out


def servo_sweep(sweep_deg: Sequence[float] = (-90, -45, 0, 30, 45, 90), hold_s: float = 0.2,
                log_path=None) -> dict:
    """Command each angle of ``sweep_deg`` on all three joints of the emulated prototype and
    decode the pulses. Returns ``{"log": read_servo_log(...), "sweep": [(θ, t0, t1)], ...}``.

    Runs the emulation in lockstep: the pulses (and so Figure 17) are a function of the
    commands only, not of the host machine's speed."""
    tmp = None
    if log_path is None:
        tmp = tempfile.TemporaryDirectory(prefix="fig17_")
        log_path = Path(tmp.name) / "servo.log"
    marks = []
    with Prototype.open(port="emulated", servo_log=log_path, lockstep=True) as p:
        wait_device(p, 0.1)
        for th in sweep_deg:
            p.send_joints([th, -th / 2, th / 3], degrees=True)
            t0 = wait_device(p, 0.05)
            t1 = wait_device(p, hold_s)
            marks.append((float(th), t0, t1))
        wait_device(p, 0.05)
    log = read_servo_log(log_path)
    if tmp is not None:
        tmp.cleanup()
    return {"log": log, "sweep": marks}


def pointing_cycles(seconds: float = 3.0, target: Sequence[float] = ik.CASE_I_GOAL) -> tuple:
    """A ``seconds`` host-in-the-loop run (lockstep) on a level base, with the firmware's
    GPIOR0 loop profile: the measurements behind Figure 21 when no :class:`HILRun` is given.

    Returns
    -------
    (run, profile)
        ``run.cycles`` as in :class:`HILRun` (``read``/``ik``/``send``/``total`` wall seconds,
        ``dev_*`` emulated seconds) and the :class:`thesis_lib.devices.twin.Profile`.
    """
    with Prototype.open(port="emulated", lockstep=True) as p:
        cyc = []
        p.twin.profile(reset=True)
        t_end = device_time(p) + seconds
        while device_time(p) < t_end:
            r = p.point(*target)
            cyc.append({**r.timing, **{f"dev_{k}": v for k, v in r.device_timing.items()}})
        profile = p.twin.profile()
    return SimpleNamespace(cycles=cyc), profile


def cycle_budget(run=None, profile=None) -> dict:
    """Where one host-in-the-loop cycle's time goes, from a :class:`HILRun`'s host timings and
    the firmware's GPIOR0 profile. Wire times are counted in characters × byte time.

    For a lockstep run (cycles carry ``dev_*`` emulated times) the read and send round trips
    are the emulated ones (deterministic) and ``ik`` is the solve's wall time on this machine
    plus whatever was charged to the emulation; ``host["clock"]`` says which."""
    cyc = run.cycles if run is not None else []
    med = {}
    if cyc:
        m = lambda k: float(np.median([c[k] for c in cyc]))   # noqa: E731
        if "dev_read" in cyc[0]:
            med = {"read": m("dev_read"), "send": m("dev_send"),
                   "ik": m("ik") + m("dev_ik"), "clock": "emulated (lockstep)"}
            med["total"] = med["read"] + med["ik"] + med["send"]
        else:
            med = {k: m(k) for k in ("read", "ik", "send", "total")}
            med["clock"] = "wall"
    out = {"host": med}
    if profile is not None:
        out["firmware_ms"] = {k: v / 16e3 for k, v in profile.per_loop().items()}
        out["loop_ms"] = profile.loop_mean / 16e3
    return out
