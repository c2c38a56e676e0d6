"""Onboard pointing vs host-in-the-loop on the emulated prototype (notebook 08).

The thesis closes the pointing loop through the PC (§4.3, Figure 21): the UNO sends its
filtered angles over the 9600-baud link, the PC solves the inverse kinematics and sends three
joint angles back. Its conclusion names real-time compensation on the UNO itself as the next
step; protocol 2 of the firmware does it (``T``, ``firmware/PROTOCOL.md``): the UNO solves the
closed-form IK (:func:`thesis_lib.arm.ik.solve_closed_form`, mirrored in
``firmware/basecomp/ik_closed.cpp``) every 20 ms loop and drives the servos itself.

This module runs the same base motions — a step, Appendix B's Case II oscillation, a segment of
a BROAD trial's ground-truth orientation — through both architectures on the emulated
prototype, in lockstep (every run is a function of its seed, not of the machine's speed), and
reads what the emulation knows and a real prototype does not: the *true* pointing error (the
angle between the arm's actual pointing — the HS-422 models' actual joints on the true base
attitude — and the target, :meth:`thesis_lib.devices.twin.Twin.truth_series`), the latency from a base
step to the servos, and the onboard loop's cycle budget by phase (GPIOR0 markers), with the
sensor phase corrected for the real I2C bus (simavr times an I2C bit as 1 µs).

The host architecture here uses the same closed-form IK (charged ``ik_time_s`` of device time
per solve), the full-precision ``F`` read and acknowledged ``U``: what differs between the two
runs is where the IK runs, i.e. the serial link in the loop.
"""
from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from thesis_lib.arm import ik
from thesis_lib.data.datasets import load_broad
from thesis_lib.arm.kinematics import Arm
from thesis_lib.devices.prototype import Prototype, device_time, wait_device
from thesis_lib.devices.twin import PHASES, SERVO_TAU_S, read_servo_log
from thesis_lib.studies.case2 import case2_base_trajectory

__all__ = ["TARGET", "ARCHITECTURES", "Motion", "step_motion", "min_jerk", "MIN_JERK_PEAK",
           "STEP_RISE_S", "O1_SETTLE_S", "case2_motion", "broad_motion",
           "ArchRun", "run_architecture", "compare", "step_response", "I2C_BITS_PER_LOOP",
           "i2c_real_cycles", "cycle_budget", "error_summary"]

TARGET = (0.0, math.radians(60.0))
"""Table 6's target (§5.4): Yaw_e = 0°, elevation 60° (rad)."""
ARCHITECTURES = ("onboard", "host")
F_CPU = 16_000_000
I2C_BITS_PER_LOOP = 240
"""Bit times on the I2C bus per loop iteration (PROTOCOL.md "Sensors"): MPU6050 pointer write
(address + register, 2 bytes) and 15-byte read (address + 14 data), HMC5883L 2 + 7 bytes:
26 bytes of 9 bits (8 + ACK) = 234, plus start, repeated start and stop of both (6)."""


@dataclass(frozen=True)
class Motion:
    """A base trajectory: times (s, from 0) and roll, pitch, yaw (rad), linearly interpolated."""

    name: str
    t: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    yaw: np.ndarray
    source: str = ""

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def at(self, t) -> np.ndarray:
        """(N, 3) roll, pitch, yaw at times ``t`` (s since the motion's start)."""
        t = np.asarray(t, dtype=float)
        return np.column_stack([np.interp(t, self.t, a) for a in (self.roll, self.pitch, self.yaw)])


MIN_JERK_PEAK = 1.875
"""Peak rate of a minimum-jerk move over its mean rate: ``s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`` has
``s'(1/2) = 15/8``."""
STEP_RISE_S = 0.1
"""Duration of the bench's base step (:func:`step_motion` ``rise_s``): a minimum-jerk move of
(15, −10, 20)° in 100 ms peaks at 281, 188 and 375 °/s in roll, pitch and yaw — a violent jolt
for an antenna's base, but one a gyro sees: inside the firmware's ±2000 °/s (and beyond the
thesis's ±250 °/s, which would clip it)."""

O1_SETTLE_S = 15.0
"""Rest before a step with the onboard filter (``O1``): it starts afresh when selected and
learns the gyro bias only at rest, converging in about 10 s on the emulated board (the twin's
seeded bias, up to 1.4 °/s); after 3 s it is still about 1° off."""


def min_jerk(tau) -> np.ndarray:
    """The minimum-jerk profile ``10τ³ − 15τ⁴ + 6τ⁵`` on ``τ`` clipped to [0, 1] (0 → 1 with
    zero rate and acceleration at both ends; Flash & Hogan 1985)."""
    x = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
    return x ** 3 * (10.0 + x * (-15.0 + 6.0 * x))


def step_motion(step_deg: Sequence[float] = (15.0, -10.0, 20.0), at_s: float = 1.0,
                duration_s: float = 6.0, rise_s: float = 1e-3, dt_s: float = 1e-3) -> Motion:
    """At rest (level, heading 0), then from ``at_s`` a move of the base by ``step_deg`` (roll,
    pitch, yaw, degrees) over ``rise_s``, held until ``duration_s``.

    The move is a minimum-jerk profile (:func:`min_jerk`) sampled every ``dt_s`` (the twin
    interpolates linearly and takes the body rates from the ZYX Euler rates of the segments),
    so its peak Euler rate is ``MIN_JERK_PEAK · step / rise_s``. The default ``rise_s`` of 1 ms
    is the former step (one linear segment): 20 000 °/s, which no gyro sees (the firmware reads
    it at 50 Hz, and the MPU6050 clips at ±2000 °/s) — a probe of the loop's pipeline, not a
    motion a base can make. :data:`STEP_RISE_S` (100 ms) is the bench's physically realisable
    step. ``Motion.source`` states the duration and the peak rate.
    """
    if not 0 < at_s < duration_s:
        raise ValueError(f"step_motion: need 0 < at_s < duration_s, got {at_s!r}, {duration_s!r}")
    if not (rise_s > 0 and at_s + rise_s < duration_s):
        raise ValueError(f"step_motion: need 0 < rise_s < duration_s - at_s, got rise_s={rise_s!r}")
    if not dt_s > 0:
        raise ValueError(f"step_motion: dt_s must be > 0, got {dt_s!r}")
    s = np.radians(np.asarray(step_deg, dtype=float))
    n = max(1, int(math.ceil(rise_s / dt_s - 1e-9)))
    tm = at_s + rise_s * np.arange(n + 1) / n
    t = np.concatenate([[0.0], tm, [duration_s]])
    prof = min_jerk(np.arange(n + 1) / n) if n > 1 else np.array([0.0, 1.0])
    rows = np.vstack([np.zeros((1, 3)), prof[:, None] * s, s[None, :]])
    if n == 1:
        shape = f"within {rise_s * 1e3:g} ms"
    else:
        peak = MIN_JERK_PEAK * float(np.max(np.abs(step_deg))) / rise_s
        shape = f"minimum-jerk over {rise_s * 1e3:g} ms, peak {peak:.0f} deg/s"
    return Motion("step", t, *rows.T, f"base step {tuple(step_deg)} deg at {at_s} s, {shape}")


def case2_motion(step_s: float = 0.2, k_max: int = 70) -> Motion:
    """Appendix B's Case II base oscillation (:func:`thesis_lib.studies.case2.case2_base_trajectory`:
    yaw, then pitch, then roll swing by 0.5 rad), one step ``k`` every ``step_s`` s."""
    k, yaw, pitch, roll = case2_base_trajectory(k_max)
    return Motion("case2", k * float(step_s), roll, pitch, yaw,
                  f"Case II (Appendix B), {k_max + 1} steps of {step_s} s")


def broad_motion(trial: str = "broad07", start_s: float = 70.0, duration_s: float = 10.0,
                 rate_hz: float = 50.0) -> Motion:
    """A segment of a BROAD trial's ground-truth orientation (optical motion capture, ZYX),
    yaw relative to the segment's start, resampled at ``rate_hz`` (gaps interpolated).

    The emulated GY-87 makes its counts from this attitude with the twin's sensor model (the
    trial's own IMU counts replayed would leave the twin without a true attitude). Default: 10 s
    of trial 07 ("undisturbed fast rotation") with |roll|, |pitch| < 28° and 194° of yaw.
    """
    tr = load_broad(trial)
    sel = (tr.t >= tr.t[0] + start_s) & (tr.t <= tr.t[0] + start_s + duration_s)
    t, rpy, ok = tr.t[sel] - tr.t[sel][0], tr.rpy[sel], tr.valid[sel]
    if ok.sum() < 2 or t[-1] < 0.9 * duration_s:
        raise ValueError(f"broad_motion: {trial} has no ground truth over {start_s}..{start_s + duration_s} s")
    grid = np.arange(0.0, t[-1], 1.0 / rate_hz)
    ang = np.unwrap(rpy[ok], axis=0)
    out = np.column_stack([np.interp(grid, t[ok], a) for a in ang.T])
    out[:, 2] -= out[0, 2]
    return Motion("broad", grid, *out.T, f"BROAD {tr.name}, {start_s}..{start_s + duration_s} s "
                  "(ground truth; CC BY 4.0, Laidig et al. 2021)")


@dataclass
class ArchRun:
    """One motion through one architecture (device times in s from the motion's start; rad)."""

    architecture: str
    motion: Motion
    target: tuple[float, float]
    t: np.ndarray
    error: np.ndarray
    """True pointing error: actual joints (HS-422 models) on the true base vs the target."""
    actual: np.ndarray
    commanded: np.ndarray
    base: np.ndarray
    pulses: dict = field(default_factory=dict)
    """Every servo pulse: ``t`` (rise, s from the motion start), ``servo``, ``joint_deg``."""
    host_cycles: np.ndarray | None = None
    """(host) Device seconds of each read → IK → send cycle."""
    solves: int | None = None
    """(onboard) IK solves the firmware made during the run (from ``P``)."""

    def stats(self, t_from: float = 0.0) -> dict[str, float]:
        """Mean, RMS, 95th percentile and max of the true error (degrees) from ``t_from``."""
        return error_summary(self.t, self.error, t_from)


def error_summary(t: np.ndarray, error: np.ndarray, t_from: float = 0.0) -> dict[str, float]:
    """Mean, RMS, p95, max of ``error`` (rad) over ``t >= t_from``, in degrees."""
    e = np.degrees(error[(t >= t_from) & np.isfinite(error)])
    if not len(e):
        raise ValueError(f"error_summary: no samples at t >= {t_from}")
    return {"mean_deg": float(e.mean()), "rms_deg": float(np.sqrt(np.mean(e ** 2))),
            "p95_deg": float(np.percentile(e, 95)), "max_deg": float(e.max())}


def run_architecture(architecture: str, motion: Motion, target: Sequence[float] = TARGET, *,
                     seed: int = 2016, settle_s: float = 8.0, tail_s: float = 1.0,
                     ik_time_s: float = 0.001, servo_supply: float = 4.8,
                     servo_tau: float = SERVO_TAU_S, estimator: int = 0) -> ArchRun:
    """Play ``motion`` on the emulated prototype with the arm pointing at ``target``.

    The base starts at the motion's first pose; for ``settle_s`` the firmware's filters settle
    (and the arm points), then the motion plays, then ``tail_s`` at its last pose.

    Parameters
    ----------
    architecture : {"onboard", "host"}
        ``"onboard"``: :meth:`Prototype.point_onboard` once, the UNO does the rest.
        ``"host"``: the thesis's loop, :meth:`Prototype.point` (``F`` → closed-form IK →
        acknowledged ``U``) as fast as the link allows.
    target : (yaw_e, elevation)
        rad, Table 6 convention (default: Table 6's 0°, 60°).
    ik_time_s : float
        (host) device seconds charged per solve (the lockstep emulation stands still while the
        host computes; 1 ms models a fast PC).
    servo_supply, servo_tau
        The HS-422 models (``thesis_lib.devices.twin``).
    estimator : {0, 1}
        The firmware's base estimator (``O0`` the thesis's Kalman filters, the default after
        reset; ``O1`` the onboard quaternion filter, ``firmware/basecomp/qfilter.cpp``), selected
        before the settling.
    """
    if architecture not in ARCHITECTURES:
        raise ValueError(f"architecture must be one of {ARCHITECTURES}, got {architecture!r}")
    yaw_e, elev = (float(v) for v in target)
    start = (float(motion.roll[0]), float(motion.pitch[0]), float(motion.yaw[0]))
    tmp = Path(tempfile.mkdtemp(prefix="onboard_"))
    host = architecture == "host"
    with Prototype.open(port="emulated", lockstep=True, seed=seed, attitude=start, ack=True,
                        servo_log=tmp / "servo.log", servo_supply=servo_supply,
                        servo_tau=servo_tau) as proto:
        tw = proto.twin
        cycles: list[float] = []
        if estimator not in (0, 1):
            raise ValueError(f"estimator must be 0 or 1, got {estimator!r}")
        if estimator:
            proto.select_estimator(1)                  # PROTOCOL.md "O"

        def hold(seconds: float, record: bool) -> None:
            end = device_time(proto) + seconds
            if not host:
                wait_device(proto, seconds)
                return
            while device_time(proto) < end:
                r = proto.point(yaw_e, -elev, solver="closed_form", ik_time_s=ik_time_s)
                if record:
                    cycles.append(r.device_timing["total"])

        if host:
            tw.set_target(yaw_e, elev)
        else:
            proto.point_onboard(yaw_e, elev)
        hold(settle_s, False)
        solves0 = None if host else proto.onboard_status().solves
        t0 = tw.play(motion.t, motion.roll, motion.pitch, motion.yaw)
        hold(motion.duration + tail_s, True)
        solves = None if host else proto.onboard_status().solves - solves0
        tr = tw.truth_series()
        log = read_servo_log(tw.servo_log)
    sel = tr.t >= t0
    pulses = {"t": log["t"] - t0, "servo": log["servo"], "joint_deg": log["joint_deg"]}
    return ArchRun(architecture, motion, (yaw_e, elev), tr.t[sel] - t0, tr.error[sel],
                   tr.actual[sel], tr.commanded[sel], tr.base[sel], pulses,
                   np.array(cycles) if host else None, solves)


def compare(motions: Sequence[Motion], architectures: Sequence[str] = ARCHITECTURES,
            **kwargs) -> dict[tuple[str, str], ArchRun]:
    """Every motion through every architecture: ``{(motion.name, architecture): ArchRun}``."""
    return {(m.name, a): run_architecture(a, m, **kwargs) for m in motions for a in architectures}


def step_response(run: ArchRun, at_s: float, *, band_deg: float = 1.0,
                  noise_window_s: float = 0.8, arm: Arm | None = None,
                  rise_s: float = 0.0) -> dict[str, float]:
    """Latencies of a run of :func:`step_motion` (step at ``at_s``):

    * ``first_change_s``: from the step to the rising edge of the first servo pulse whose joint
      angle leaves the band its servo's pulses stayed in over the ``noise_window_s`` before the
      step (widened by 0.1°: onboard, the estimate's noise), and whose next pulse is outside too
      (a single pulse out is the firmware ISR's occasional few-µs jitter, not a new width);
    * ``within_deg_s``: from the step until the *actual* joints (HS-422 models) are within
      ``band_deg`` of the closed-form solution for the true new base and stay there
      (the firmware's Kalman filters take most of it);
    * ``within_deg_from_end_s``: the same from the end of the move (``within_deg_s − rise_s``,
      ``rise_s`` of :func:`step_motion`; equal to ``within_deg_s`` for the 1 ms step up to 1 ms).
    """
    arm = Arm() if arm is None else arm
    p = run.pulses
    first = math.inf
    for ch in (1, 2, 3):
        s = p["servo"] == ch
        t, j = p["t"][s], p["joint_deg"][s]
        pre = (t > at_s - noise_window_s) & (t <= at_s)
        if not pre.any():
            continue
        # widen by half a pulse step (1 µs = 0.097°): a margin of a whole step sits at the
        # pulse quantisation and misses a first change of one step (seen with the idle skip)
        lo, hi = j[pre].min() - 0.05, j[pre].max() + 0.05
        outside = (t > at_s) & ((j < lo) | (j > hi))
        # a new width persists; the ISR's occasional few-µs jitter does not: two in a row
        out = np.nonzero(outside[:-1] & outside[1:])[0]
        if len(out):
            first = min(first, float(t[out[0]]))
    new_base = run.motion.at([run.motion.duration])[0]
    before = run.actual[np.searchsorted(run.t, at_s) - 1]
    sol = ik.solve_closed_form(arm, (run.target[0], -run.target[1]), tuple(new_base),
                               theta0=before).theta
    off = np.degrees(np.max(np.abs(run.actual - sol), axis=1)) > band_deg
    late = np.nonzero(off & (run.t > at_s))[0]
    within = float(run.t[late[-1] + 1] - at_s) if len(late) and late[-1] + 1 < len(run.t) else (
        0.0 if not len(late) else math.nan)
    return {"first_change_s": first - at_s, "within_deg_s": within,
            "within_deg_from_end_s": within - rise_s, "band_deg": band_deg}


def i2c_real_cycles(bits: int, f_scl_hz: float) -> float:
    """Cycles the I2C bus takes for ``bits`` bit times at ``f_scl_hz`` on a 16 MHz UNO."""
    return bits * F_CPU / f_scl_hz


def cycle_budget(mode: str = "onboard", *, seed: int = 2016, seconds: float = 2.0,
                 target: Sequence[float] = TARGET,
                 attitude: Sequence[float] = (math.radians(20), math.radians(-15), 0.3)
                 ) -> list[dict]:
    """Cycles per loop iteration by GPIOR0 phase on the real ELF, base at rest.

    ``mode``: ``"onboard"`` (after ``T``: phase 5, the IK, runs every loop) or ``"host"`` (the
    thesis's mode, no host traffic). Each row: ``phase``, ``marker``, ``emulated_mean`` and
    ``emulated_max`` (simavr cycles per occurrence), ``real_mean`` (the sensor phase corrected
    for the real I2C clock the firmware set, read from TWBR: :data:`I2C_BITS_PER_LOOP` bits at
    that clock instead of 1 µs each) and ``real_us``. The last row, ``loop (busy)``, sums every
    phase but idle and carries ``i2c_hz``.
    """
    if mode not in ARCHITECTURES:
        raise ValueError(f"mode must be one of {ARCHITECTURES}, got {mode!r}")
    with Prototype.open(port="emulated", lockstep=True, seed=seed, attitude=tuple(attitude)) as p:
        if mode == "onboard":
            p.point_onboard(*target)
        wait_device(p, 1.0)
        p.twin.profile(reset=True)
        wait_device(p, seconds)
        prof = p.twin.profile()
        st = p.twin.stats()
    twbr, twps = int(st["twbr"]), int(st["twps"])
    f_scl = F_CPU / (16 + 2 * twbr * 4 ** twps)
    emu_bus = I2C_BITS_PER_LOOP * F_CPU / 1e6          # simavr: 1 µs per bit
    rows, busy_e, busy_r = [], 0.0, 0.0
    order = [c for c in (1, 2, 3, 6, 7, 5, 4, 0) if PHASES.get(c) in prof.phases]
    for code in order:
        name = PHASES[code]
        ph = prof.phases[name]
        e_mean = ph["mean"]
        real = e_mean + (i2c_real_cycles(I2C_BITS_PER_LOOP, f_scl) - emu_bus
                         if name == "sensors" else 0.0)
        rows.append({"phase": name, "marker": code, "emulated_mean": e_mean,
                     "emulated_max": float(ph["max"]), "real_mean": real, "real_us": real / 16.0})
        if name != "idle":
            busy_e += e_mean
            busy_r += real
    rows.append({"phase": "loop (busy)", "marker": None, "emulated_mean": busy_e,
                 "emulated_max": math.nan, "real_mean": busy_r, "real_us": busy_r / 16.0,
                 "i2c_hz": f_scl})
    return rows
