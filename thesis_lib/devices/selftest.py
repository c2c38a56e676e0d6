"""The bring-up self-test of a board: sensors present and alive, loop rate, a slow servo sweep,
fault flags — what to check before trusting a freshly wired prototype.

:func:`self_test` (``Prototype.self_test()``) works on the real board and on the emulated one
through the protocol only (``I``, ``Q``, ``S``, ``U``): it never needs the emulation's insides,
so a check that passes here passes for the same reason on the desk. Each check is a
:class:`Check` with a verdict and a one-line explanation of what was measured and, on a failure,
what to look at (wiring, supply, pull-ups).

Firmware: `basecomp.ino`, `protocol.cpp`, `i2c_regs.cpp`
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from thesis_lib.devices.protocol import flag_names

__all__ = ["Check", "SelfTestResult", "self_test", "LOOP_HZ", "CALIBRATION_FLAG"]

LOOP_HZ = 50.0
"""The firmware's fixed loop rate (PROTOCOL.md "Main loop")."""
CALIBRATION_FLAG = 512
"""``CAL_DEFAULT``: not a fault, a reminder that the board runs on the thesis's constants."""


@dataclass(frozen=True)
class Check:
    """One self-test check."""

    name: str
    ok: bool
    detail: str


@dataclass
class SelfTestResult:
    """All checks, and the measurements behind them."""

    checks: list[Check] = field(default_factory=list)
    loop_hz: float = float("nan")
    sweep_deg: tuple[float, ...] = ()
    flags: int = 0

    @property
    def ok(self) -> bool:
        """Every check passed."""
        return all(c.ok for c in self.checks)

    def __str__(self) -> str:
        lines = [f"{'ok  ' if c.ok else 'FAIL'} {c.name:13s} {c.detail}" for c in self.checks]
        return "\n".join(lines + [f"self-test {'passed' if self.ok else 'FAILED'}"])


def self_test(proto, *, sweep_deg: float = 20.0, sweep_s: float = 3.0,
              loop_window_s: float = 2.0) -> SelfTestResult:
    """Check a board: sensors present and alive, loop rate, a slow servo sweep, fault flags.

    Parameters
    ----------
    proto : thesis_lib.devices.prototype.Prototype
        An open (hand-shaken) board.
    sweep_deg : float
        Amplitude of the servo sweep (all three joints together, ±, degrees); the arm then goes
        back to 0°. Keep the arm free to move.
    sweep_s : float
        Duration of the sweep (device seconds; slow on purpose: a brown-out of the servo supply
        shows as a reset of the UNO, which the loop-rate check then catches).
    loop_window_s : float
        Device seconds over which the loop rate is measured.
    """
    res = SelfTestResult()
    add = res.checks.append
    ident = proto.identity
    add(Check("firmware", True, f"{ident.get('name', '?')} {ident.get('version', '?')} protocol "
                                f"{ident.get('proto', '?')}"))
    mpu_ok = proto.sensors_ok.get("mpu6050", False)
    mag = proto.magnetometer
    add(Check("MPU6050", mpu_ok, "answered at 0x68" if mpu_ok else
              "no answer at 0x68: check SDA→A4, SCL→A5, VCC→5V, GND"))
    add(Check("magnetometer", mag != "none", f"{mag} found" if mag != "none" else
              "neither an HMC5883L (0x1E) nor a QMC5883L (0x0D) answered (the MPU6050's bypass "
              "must be on: is the MPU6050 alive?)"))
    # alive: the counts move (noise) and the magnetometer delivers fresh samples
    rec = proto.record(1.0, hz=10)
    acc_sd = rec.acc.std(axis=0).max() if len(rec.t_us) > 1 else 0.0
    fresh = int(np.sum(rec.mag_new))
    add(Check("sensors alive", acc_sd > 0 and fresh > 0,
              f"{len(rec.t_us)} rows in 1 s, accelerometer noise {acc_sd:.1f} counts, "
              f"{fresh} fresh magnetometer samples"))
    # loop rate: loops counted by the firmware over a window of device time
    q0, t0 = proto.status(), proto.device_time()
    proto.wait_device(loop_window_s)
    q1, t1 = proto.status(), proto.device_time()
    res.loop_hz = (q1.loops - q0.loops) / (t1 - t0) if t1 > t0 else float("nan")
    rate_ok = abs(res.loop_hz - LOOP_HZ) < 0.1 * LOOP_HZ and q1.overruns == q0.overruns
    add(Check("loop rate", rate_ok, f"{res.loop_hz:.1f} Hz (target {LOOP_HZ:g}), "
                                    f"{q1.overruns - q0.overruns} overruns"))
    # a slow sweep of all three servos, acknowledged (V1), and back to 0
    steps = max(2, int(round(sweep_s / 0.2)))
    angles = sweep_deg * np.sin(np.linspace(0.0, 2.0 * math.pi, steps))
    acked = []
    for a in (*angles, 0.0):
        ack = proto.send_joints([a, a, a], degrees=True)
        if ack is not None:
            acked.append(ack)
        proto.wait_device(sweep_s / steps)
    q2 = proto.status()
    res.sweep_deg = tuple(float(a) for a in angles)
    reset = q2.loops < q1.loops                # the UNO restarted: a brown-out
    add(Check("servo sweep", not reset and (not proto.acknowledging or len(acked) == steps + 1),
              f"±{sweep_deg:g}° in {sweep_s:g} s, {len(acked)} acknowledged" +
              (" — the UNO RESET during the sweep: give the servos their own 5–6 V ≥ 2 A supply "
               "with a common ground" if reset else "")))
    # fault flags now and latched during the test (CAL_DEFAULT is a reminder, not a fault)
    res.flags = q2.flags | q2.latched
    faults = [n for n in flag_names(res.flags & ~CALIBRATION_FLAG)]
    add(Check("fault flags", not faults, "none" if not faults else
              f"{', '.join(faults)} (firmware/PROTOCOL.md 'Flags')"))
    if res.flags & CALIBRATION_FLAG:
        add(Check("calibration", True, "the thesis's constants (CAL_DEFAULT): run "
                                       "calibrate_level() and calibrate_magnetometer()"))
    return res
