"""Notebook 07 (the prototype from a notebook cell, §4.3, §5.4): widget and exercises.

The widget's sliders set the base attitude of the emulated prototype: the emulated GY-87
feels it, the real firmware (simavr) filters it, the host reads it, solves the IK and sends
the joints, and the decoded servo pulses are shown. :func:`drive_base` is the whole callback
as a plain function of a :class:`~thesis_lib.devices.prototype.Prototype` and the attitude, so a
test drives it headless.
"""
from __future__ import annotations

import math
from functools import partial
from typing import TYPE_CHECKING

import numpy as np

from thesis_lib.devices import twin
from thesis_lib.classroom import core

if TYPE_CHECKING:
    from thesis_lib.devices.prototype import Prototype
    from thesis_lib.studies.hil import HILRun

__all__ = ["TARGET_DEG", "drive_base", "show_base", "make_widget", "check_r_quantum",
           "check_pulse_width", "check_lag_error"]

TARGET_DEG = (0.0, 60.0)
"""§5.4's target: yaw_e = 0°, elevation 60° (β = −60° of Eq 2.7)."""


def drive_base(proto: "Prototype", roll_deg: float, pitch_deg: float, yaw_deg: float, *,
               target_deg: tuple[float, float] = TARGET_DEG, settle_s: float = 6.0,
               solver: str = "thesis") -> core.Readout:
    """Tilt the emulated base, let the firmware filter it, close one host cycle, read servos.

    Parameters
    ----------
    proto : Prototype
        An emulated prototype (lockstep or free-running).
    roll_deg, pitch_deg, yaw_deg : float
        The true base attitude set on the emulated GY-87.
    target_deg : (yaw_e, elevation)
        Pointing target, degrees (§5.4: 0°, 60°).
    settle_s : float
        Device seconds the firmware's Kalman filters get before the host reads (their step
        response settles in a few seconds).
    solver : str
        Host IK (:meth:`Prototype.point`; default Appendix B's gradient descent).

    Returns
    -------
    Readout
        Degrees: ``base`` (set), ``firmware`` (its filtered estimate, read with ``F``),
        ``sent`` (θ sent with ``U``), ``servo`` (decoded from the pulses), ``pointing``
        (yaw_e, elevation of the arm on the *true* base, forward kinematics) and ``error``
        (pointing error); ``iterations`` of the IK.
    """
    from thesis_lib.devices.prototype import wait_device
    from thesis_lib.studies.table6 import lib_base, pointing_error

    if proto.twin is None:
        raise ValueError("drive_base sets the attitude of the emulated prototype; on a real "
                         "board tilt the base by hand and call proto.point()")
    rpy = [math.radians(v) for v in (roll_deg, pitch_deg, yaw_deg)]
    proto.twin.set_attitude(*rpy)
    wait_device(proto, settle_s)
    yaw_t, elev_t = (math.radians(v) for v in target_deg)
    res = proto.point(yaw_t, -elev_t, solver=solver)
    wait_device(proto, 0.15)                         # > 5 servo frames of 20 ms
    servo = np.asarray(proto.twin.joints_deg(), float)
    base = lib_base(*rpy)
    ye, pe = proto.arm.pointing(np.radians(servo), base)
    err = pointing_error(proto.arm, np.radians(servo), base, target_deg)
    a = res.attitude
    sent = res.sent_deg if res.sent_deg is not None else (math.nan,) * 3
    return core.Readout(base=np.array([roll_deg, pitch_deg, yaw_deg], float),
                        firmware=np.degrees([a.roll, a.pitch, a.yaw]),
                        sent=np.asarray(sent, float), servo=servo,
                        pointing=np.array([math.degrees(ye), -math.degrees(pe)]), error=err,
                        iterations=int(res.ik.iterations))


def show_base(proto: "Prototype", roll_deg: float = 0.0, pitch_deg: float = 0.0,
              yaw_deg: float = 0.0) -> core.Readout:
    """Widget view: :func:`drive_base`, its readout printed (no figure: the numbers are the
    servo commands). Once the prototype is closed (the notebook's last cells close it) the
    slider says so instead of failing."""
    if getattr(proto, "closed", False):
        note = ("the emulated prototype was closed (proto.close()); run the cell that opens it "
                "(Prototype.open(port=\"emulated\", ...)) and the one that builds the widget "
                "again to move the base")
        print(note)
        return core.Readout(note=note)
    return drive_base(proto, roll_deg, pitch_deg, yaw_deg)


def make_widget(proto: "Prototype"):
    """``interact`` of :func:`show_base` on ``proto``: base roll, pitch, yaw sliders (degrees),
    applied on release (each change runs about 6 s of emulated firmware)."""
    def slider(name: str, limit: float):
        return core.degree_slider(name, 0.0, limit)

    return core.build_interact(partial(show_base, proto), roll_deg=slider("roll γ", 30.0),
                               pitch_deg=slider("pitch β", 30.0),
                               yaw_deg=slider("yaw α", 90.0))


# ------------------------------------------------------------------------------- exercises
@core.check("R prints radians with two decimals: what is one step of the last decimal, in "
            "degrees?",
            "Two decimals of a radian: the smallest change the host can see is 0.01 rad.",
            "1 rad = 180/π degrees.")
def check_r_quantum(answer) -> core.CheckResult:
    """Exercise 1: the base resolution (degrees) the host gets from ``R``'s two decimals."""
    result = core.check_number(answer, math.degrees(0.01), 5e-3, "R's resolution",
                               "0.01 rad × 180/π", unit="°",
                               mistakes=[(0.01, "that is the step in radians; the question "
                                                "asks for degrees"),
                                         (0.1, "that is one decimal; R prints two")])
    if result:
        print("  finer than the servo's 1° steps: the thesis's short reply costs almost "
              "nothing in pointing and saves 26 characters (≈ 27 ms at 9600 baud) per read")
    return result


@core.check("The joints trail the base by run.lag_s seconds; at the base's peak rate "
            "(°/s), how far does it turn in that time?",
            "An angle is a rate times a time: keep the rate in °/s and the lag in seconds.",
            "Use the measured lag run.lag_s (seconds), not the 20 ms loop period.")
def check_lag_error(answer, run: "HILRun", peak_rate_deg_s: float = 60.0) -> core.CheckResult:
    """Exercise 3: predicted peak pointing error (deg) of the Case II run from the base's
    peak rate (0.5 rad sines of 3 s period: 0.5·2π/3 rad/s ≈ 60°/s) and the measured lag.
    Right within 10 %."""
    want = peak_rate_deg_s * run.lag_s
    measured = math.degrees(float(np.max(run.error)))
    result = core.check_number(answer, want, 0.1 * want, "rate × lag",
                               f"{peak_rate_deg_s:g}°/s × {run.lag_s:.3f} s", unit="°",
                               mistakes=[(run.lag_s, "that is the lag itself (seconds), not "
                                                     "an angle"),
                                         (peak_rate_deg_s * 0.02, "that uses the 20 ms loop "
                                          "period, not the measured lag")])
    if result:
        print(f"  the run's measured peak error is {measured:.1f}° (the servo's 1° steps and "
              "the filters' own lag add to the estimate)")
    return result


@core.check("Clamp to ±90°, truncate with int(), map 90…−90 to servo position 0…180, then "
            "544 µs + position·(2400 − 544)/180.",
            "The map runs backwards: joint +90° is servo position 0, joint −90° is 180.",
            "Clamp before the map, and truncate toward zero (int), do not round.")
def check_pulse_width(answer, seed: int | None = None) -> core.CheckResult:
    """Exercise 2: a function ``theta_deg -> µs`` reproducing the firmware's pulse width,
    checked through the harness's own decoding (:func:`thesis_lib.devices.twin.joint_from_width`)
    on the edge cases and fresh random commands; the reference joint is computed here."""
    refused = core.student_function(answer, "your pulse function")
    if refused is not None:
        return refused
    rng = np.random.default_rng(seed)
    commands = [-120.0, -90.0, -45.7, -0.4, 0.0, 0.9, 30.0, 44.99, 60.0, 90.0, 135.0]
    commands += [float(v) for v in np.round(rng.uniform(-130, 130, 20), 2)]
    for th in commands:
        verdict, w = core.call_written(answer, "your pulse function", check_pulse_width.hint, th)
        if verdict is not None:
            return verdict
        try:
            w = float(w)
        except (TypeError, ValueError):
            return core.not_yet("your pulse function", f"it returned {w!r}, not µs")
        joint = float(twin.joint_from_width(w)) if math.isfinite(w) else math.nan
        want = max(-90, min(90, int(th)))
        if not abs(joint - want) <= 0.6:
            why = ("clamp to ±90° first" if abs(th) > 90 else
                   "int() truncates toward zero; yours rounds" if abs(joint - round(th)) < 0.6
                   else "the map runs the other way" if abs(joint + want) < 0.6 else
                   "it does not decode to the firmware's joint")
            return core.not_yet("your pulse function", f"θ = {th}° gives {w:.0f} µs: {why}")
    return core.right(f"your pulse widths decode to the firmware's joints for all "
                      f"{len(commands)} commands (544–2400 µs, not the 1–2 ms of the thesis's "
                      "Figure 17)")
