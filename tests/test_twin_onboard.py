"""Servo dynamics and the true pointing error of the emulated prototype, and the firmware's
onboard mode (protocol 2) on it (issue 11). All runs are lockstep (a function of the seed).

References, independent of the harness code:
* the HS-422 step response written out here in closed form from the model's definition
  (a ramp at the datasheet speed, then an exponential with time constant tau, stopping at the
  edge of the deadband) and the datasheet speeds (0.21 s/60 deg at 4.8 V, 0.16 s/60 deg at 6 V);
* the true pointing error against ``thesis_lib.arm.kinematics.Arm.pointing`` (the DH model's
  forward kinematics) of the actual joints on the true base attitude;
* onboard pointing: the arm within 1.5 deg of the target by that same true error, the servo
  pulses within a pulse-rounding of ``thesis_lib.arm.ik.solve_closed_form`` on the firmware's own
  estimate (``F``).
"""
from __future__ import annotations

import math
import re
import time

import numpy as np
import pytest
import serial

from thesis_lib.devices import twin as twin_mod
from thesis_lib.arm.kinematics import Arm
from thesis_lib.devices.twin import Twin, hs422_speed_dps, read_servo_log, read_truth_log

DB_US = 8.0
US_PER_DEG = 1856 / 180


@pytest.fixture(scope="module", autouse=True)
def built():
    twin_mod.build()


class Link:
    """Raw bytes to the lockstep twin: send, advance emulated time, collect whole lines."""

    def __init__(self, tw: Twin):
        self.tw = tw
        self.port = serial.Serial(tw.port, 9600, timeout=0)
        self.carry = b""
        time.sleep(0.3)          # the harness holds the MCU in reset for boot_ms after the open

    def step(self, data: bytes = b"", secs: float = 0.3) -> str:
        if data:
            self.port.write(data)
            self.port.flush()
        self.tw.run(secs)
        out, quiet = self.carry, 0
        while quiet < 3:
            chunk = self.port.read(4096)
            out += chunk
            quiet = 0 if chunk else quiet + 1
            if not chunk:
                time.sleep(0.02)
        cut = out.rfind(b"\n") + 1
        self.carry = out[cut:]
        return out[:cut].decode("latin-1")

    def handshake(self) -> None:
        assert self.step(b"", 0.2) == "a\r\n"
        assert "HMC5883l connection successful" in self.step(b"a", 0.3)


def hs422_step(t: np.ndarray, start: float, cmd: float, speed: float, tau: float,
               db_deg: float) -> np.ndarray:
    """Closed-form position after a command step at t = 0 (t >= 0), from the model definition
    d theta/dt = clamp((cmd - theta)/tau, +-speed) outside the deadband |cmd - theta| <= db/2."""
    e0, half = abs(cmd - start), db_deg / 2
    sgn = math.copysign(1.0, cmd - start)
    knee = max(speed * tau, half)
    t_ramp = max(e0 - knee, 0.0) / speed
    e = np.where(t < t_ramp, e0 - speed * t, min(e0, knee) * np.exp(-(t - t_ramp) / tau))
    return cmd - sgn * np.maximum(e, half)


@pytest.mark.slow
@pytest.mark.parametrize("supply,tau", [(4.8, 0.03), (6.0, 0.05)])
def test_servo_step_response_is_the_hs422_model(supply: float, tau: float) -> None:
    """A 0 -> 60 deg command on joint 1: the actual angle follows the closed form (ramp at the
    datasheet speed of the supply, exponential lag, stop at the deadband edge) within 0.15 deg;
    the ramp's slope is the datasheet speed within 1 %."""
    with Twin(lockstep=True, servo_supply=supply, servo_tau=tau, truth_dt=0.002) as tw:
        link = Link(tw)
        link.handshake()
        link.step(b"", 0.5)
        assert np.allclose([tw.truth()[f"act{k}"] for k in (1, 2, 3)], 0.0, atol=1e-9)
        t_send = tw.time()
        link.step(b"U60 0 0\n", 1.0)
        tr = tw.truth_series()
    speed = hs422_speed_dps(supply)
    assert speed == pytest.approx(60 / {4.8: 0.21, 6.0: 0.16}[supply])
    # the command steps at the end of the first new pulse: take it from the truth log itself
    cmd = np.degrees(tr.commanded[:, 0])
    k0 = int(np.argmax(cmd > 30.0))
    assert tr.t[k0] > t_send
    t_c = tr.t[k0 - 1]                        # the step is between rows k0-1 and k0
    want_cmd = 90 - (544 + 30 * 1856 // 180 - 544) * 180 / 1856
    assert cmd[k0] == pytest.approx(want_cmd, abs=0.2)    # pulse jitter of the ISR: ~1 us
    act = np.degrees(tr.actual[:, 0])
    t = tr.t[k0:] - t_c
    # the step time is known to one log row (2 ms): compare within that uncertainty
    lo = hs422_step(t, 0.0, cmd[k0], speed, tau, DB_US / US_PER_DEG)
    hi = hs422_step(t - 0.002, 0.0, cmd[k0], speed, tau, DB_US / US_PER_DEG)
    err = np.minimum(np.abs(act[k0:] - lo), np.abs(act[k0:] - hi))
    err = np.where((act[k0:] - lo) * (act[k0:] - hi) <= 0, 0.0, err)   # in between: fine
    assert err.max() < 0.15, f"max deviation from the closed form {err.max():.3f} deg"
    ramp = (act[k0:] > 5) & (act[k0:] < cmd[k0] - speed * tau - 3)
    slope = np.polyfit(tr.t[k0:][ramp], act[k0:][ramp], 1)[0]
    assert slope == pytest.approx(speed, rel=0.01)
    # at rest it stands inside the deadband, near its edge where the motor stopped (the pulse
    # jitter of the firmware's ISR, ~1 us = 0.1 deg, moves the command a little afterwards)
    gap = abs(cmd[-1] - act[-1])
    assert DB_US / US_PER_DEG / 2 - 0.12 <= gap <= DB_US / US_PER_DEG / 2 + 0.02


@pytest.mark.slow
def test_true_error_is_forward_kinematics_of_the_actual_joints() -> None:
    """Joints (20, 30, -10) deg on a base at roll 10, pitch -20, yaw 30 deg: the harness's
    actual pointing and its angle to a target equal those of thesis_lib's DH forward
    kinematics of the actual joints on the true base."""
    rpy = np.radians([10.0, -20.0, 30.0])
    target = (math.radians(25.0), math.radians(40.0))
    with Twin(lockstep=True, attitude=rpy, target=target) as tw:
        link = Link(tw)
        link.handshake()
        link.step(b"U20 30 -10\n", 1.0)
        now = tw.truth()
        series = tw.truth_series()
    arm = Arm()
    act = np.array([now["act1"], now["act2"], now["act3"]])
    assert np.allclose(np.degrees(act), [20, 30, -10], atol=0.5)        # arrived (deadband)
    assert np.allclose([now["roll"], now["pitch"], now["yaw"]], rpy, atol=1e-6)
    ye, pe = arm.pointing(act, tuple(rpy))                              # (roll, pitch, yaw)
    assert now["yaw_e"] == pytest.approx(ye, abs=2e-4)
    assert now["elev"] == pytest.approx(-pe, abs=2e-4)                  # elevation = -beta
    d = np.array([math.cos(ye) * math.cos(pe), math.sin(ye) * math.cos(pe), -math.sin(pe)])
    tv = np.array([math.cos(target[0]) * math.cos(target[1]),
                   math.sin(target[0]) * math.cos(target[1]), math.sin(target[1])])
    assert now["error"] == pytest.approx(math.acos(np.clip(d @ tv, -1, 1)), abs=2e-4)
    assert series.targets and series.targets[0][1:] == pytest.approx(target, abs=1e-6)
    # the series holds the same quantities every truth_dt
    assert np.all(np.diff(series.t) > 0) and np.median(np.diff(series.t)) == pytest.approx(0.01, abs=3e-4)
    assert series.error[-1] == pytest.approx(now["error"], abs=0.01)


def test_read_truth_log_names_file_and_line(tmp_path) -> None:
    p = tmp_path / "truth.log"
    p.write_text("# t_s ...\n0.1 0 0 0 0 0 0 0 0 0 0 0 nan\n0.2 0 0\n")
    with pytest.raises(ValueError, match=r"truth.log:3: expected 13 fields"):
        read_truth_log(p)
    p.write_text("# t_s ...\n0.1 0 0 0 0 0 0 0 0 0 0 0 nan\n0.2 0 0")   # still being written
    assert len(read_truth_log(p).t) == 1
    with pytest.raises(ValueError, match="4.8..6.0"):
        hs422_speed_dps(7.2)


# --------------------------------------------------------------------------- onboard mode

def _p(line: str) -> list[str]:
    m = re.search(r"^P (\d) (\S+) (\S+) (\d+) (\S+) (\S+) (\S+) (\d+)\r$", line, re.M)
    assert m, line
    return list(m.groups())


@pytest.mark.slow
def test_onboard_mode_on_the_real_elf() -> None:
    """T on the emulated UNO: pointing within 1.5 deg of the target by the true error at rest
    at roll/pitch up to 30 deg; the pulses are the library's closed form on the firmware's own
    estimate; the target survives a reset (EEPROM) and a corrupted copy is ignored and flagged;
    a sensor fault holds the servos; a half-received T never acts; U returns to host mode."""
    arm = Arm()
    target = (0.0, math.radians(60.0))
    with Twin(lockstep=True, attitude=np.radians([30.0, -30.0, 20.0]), target=target) as tw:
        link = Link(tw)
        link.handshake()
        assert link.step(b"T0 60\n", 0.1) == "T 0.00 60.00\r\n"
        assert tw.stats()["twbr"] == 12                     # 400 kHz bus in onboard mode
        link.step(b"", 8.0)                                 # filters settle
        p1 = _p(link.step(b"P", 0.1))
        assert p1[:4] == ["1", "0.00", "60.00", "0"] and int(p1[7]) > 300
        err = tw.truth()["error"]
        assert math.degrees(err) <= 1.5, f"true pointing error {math.degrees(err):.2f} deg"
        f = link.step(b"F", 0.1).split()
        est = (float(f[2]), float(f[3]), float(f[4]))       # (roll, pitch, yaw)
        from thesis_lib.arm import ik
        res = ik.solve_closed_form(arm, (0.0, -target[1]), est, theta0=np.radians(
            [float(v) for v in p1[4:7]]))
        sv = tw.servo()
        want = 544 + (90 - np.degrees(res.theta)) * 1856 / 180
        # the estimate moves a little between the F and the pulses (noise): 2 us ~ 0.2 deg
        assert np.all(np.abs(np.array([sv["med1"], sv["med2"], sv["med3"]]) - want) < 3.5), (sv, want)

        # a half-received T (no EOL, then 1 s of silence) never acts
        before = [tw.servo()[f"med{k}"] for k in (1, 2, 3)]
        assert link.step(b"T90 0", 1.5) == "E 5 T timeout\r\n"
        assert _p(link.step(b"P", 0.1))[1:3] == ["0.00", "60.00"]
        assert np.allclose([tw.servo()[f"med{k}"] for k in (1, 2, 3)], before, atol=4)

        # sensor fault: servos held (no pulse change, flag HOLD), then resumed
        tw.fault("noack-mpu", True)
        p2 = _p(link.step(b"P", 0.3))
        held = [tw.servo()[f"us{k}"] for k in (1, 2, 3)]
        tw.set_attitude(*np.radians([0.0, 0.0, 0.0]))        # the base moves meanwhile
        link.step(b"", 1.0)
        p3 = _p(link.step(b"P", 0.1))
        assert int(p2[3]) & 2 and int(p3[3]) & 2 and p3[7] == p2[7]   # HOLD, no solve
        assert np.allclose([tw.servo()[f"us{k}"] for k in (1, 2, 3)], held, atol=4)
        tw.fault("noack-mpu", False)
        link.step(b"", 8.0)
        assert int(_p(link.step(b"P", 0.1))[3]) & 2 == 0
        assert math.degrees(tw.truth()["error"]) <= 1.5

        # the target survives a reset: restored from EEPROM, pointing without a host
        rec = [tw.eeprom(a) for a in range(0x10, 0x18)]
        assert rec[:5] == [0xB7, 1, 1, 0, 0] and rec[5:7] == list((6000).to_bytes(2, "little"))
        tw.reset()
        assert link.step(b"", 0.2) == "a\r\n"
        banner = link.step(b"", 3.5)                         # no 'a' sent: stops waiting at 3 s
        assert "HMC5883l connection successful" in banner
        link.step(b"", 8.0)
        p5 = _p(link.step(b"P", 0.1))
        assert p5[0] == "1" and int(p5[3]) & 8                # onboard, RESTORED
        assert math.degrees(tw.truth()["error"]) <= 1.5

        # U returns to the thesis's host mode (and the EEPROM says so)
        assert link.step(b"V1\nU0 0 0\n", 0.5) == "V 1\r\nU 0 0 0 0\r\n"
        assert _p(link.step(b"P", 0.1))[0] == "0" and tw.stats()["twbr"] == 72
        assert tw.eeprom(0x12) == 0

        # a corrupted record is ignored and flagged (host mode after the reset)
        assert link.step(b"T10 20\n", 0.5) == "T 10.00 20.00\r\n"
        tw.eeprom(0x13, tw.eeprom(0x13) ^ 0x04)
        tw.reset()
        assert link.step(b"", 0.2) == "a\r\n"
        link.step(b"a", 0.3)
        p4 = _p(link.step(b"P", 0.1))
        assert p4[0] == "0" and int(p4[3]) & 4 and p4[1:3] == ["0.00", "0.00"]


_HALF_DEADBAND_DEG = 0.5 * DB_US / US_PER_DEG
_JITTER_DEG = DB_US / US_PER_DEG                             # pulse-edge jitter allowed: 8 us
_REST_BOUND_DEG = 2 * (_JITTER_DEG + _HALF_DEADBAND_DEG)     # elevation = joint 2 + joint 3


def _check_rest_truth(cmd_deg, act_deg, err_deg: float) -> None:
    """The servos commanded to 0°, and the reported true error equal to the geometry of the
    actual joints on a level base (Eq 2.10: x axis [C23 C1, C23 S1, S23]) against the target
    (yaw 0°, elevation 60°).

    The error is 60° only to within what the servos do at rest: the firmware's pulse edges
    jitter by a few microseconds when another interrupt delays the servo ISR (seen: 3 µs on one
    servo, as the Arduino Servo library does on hardware), and a servo that moves stops at the
    edge of its 8 µs deadband, so it may rest up to half the deadband from its command."""
    cmd, act = np.asarray(cmd_deg, float), np.asarray(act_deg, float)
    assert np.all(np.abs(cmd) <= _JITTER_DEG), cmd
    assert np.all(np.abs(act) <= _JITTER_DEG + _HALF_DEADBAND_DEG), act
    t1, t23 = np.radians(act[0]), np.radians(act[1] + act[2])
    u = np.array([np.cos(t23) * np.cos(t1), np.cos(t23) * np.sin(t1), np.sin(t23)])
    target = np.array([np.cos(np.radians(60.0)), 0.0, np.sin(np.radians(60.0))])
    expect = np.degrees(np.arctan2(np.linalg.norm(np.cross(u, target)), u @ target))
    assert err_deg == pytest.approx(expect, abs=2e-3)
    assert abs(err_deg - 60.0) <= _REST_BOUND_DEG


@pytest.mark.slow
def test_cli_reports_the_true_error(tmp_path) -> None:
    """``python -m thesis_lib.twin --target 0,60 --truth-log``: with the servos at 0° after the
    handshake the arm's x axis is horizontal at heading 0 on a level base, so the true error
    to a target at elevation 60° is 60° (geometry) to within the servos' pulse jitter and
    deadband, in the log, in ``truth`` and on exit (:func:`_check_rest_truth`)."""
    import subprocess
    import sys

    from thesis_lib.paths import ROOT

    log = tmp_path / "truth.log"
    p = subprocess.Popen([sys.executable, "-m", "thesis_lib.devices.twin", "--fast", "--quiet",
                          "--target", "0,60", "--truth-log", str(log)], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        port = p.stdout.readline().split()[2]
        p.stdout.readline()
        with serial.Serial(port, 9600, timeout=0.05) as s:
            end = time.monotonic() + 60
            while b"a\r\n" not in s.read(100):
                assert time.monotonic() < end
            s.write(b"a")
            end = time.monotonic() + 60
            while True:                      # until the truth log has a second of rows
                p.stdin.write("truth\n")
                p.stdin.flush()
                while (line := p.stdout.readline()).startswith("event"):
                    pass                     # open / reset events come on the same output
                assert line.startswith("ok truth"), line
                if float(line.split("t=")[1].split()[0]) > 1.5:
                    break
                assert time.monotonic() < end
                time.sleep(0.1)
            reply = dict(kv.split("=") for kv in line.split()[2:])
            _check_rest_truth([float(reply[f"cmd{i}"]) for i in (1, 2, 3)],
                              [float(reply[f"act{i}"]) for i in (1, 2, 3)],
                              float(reply["err_deg"]))
        p.stdin.write("quit\n")
        p.stdin.flush()
        out = p.stdout.read()
        assert p.wait(60) == 0
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    m = re.search(r"true pointing error .*mean ([0-9.]+) deg, max ([0-9.]+) deg", out)
    assert m and abs(float(m.group(1)) - 60.0) <= _REST_BOUND_DEG, out
    tr = read_truth_log(log)
    assert len(tr.t) > 50
    for k in range(0, len(tr.t), 5):
        _check_rest_truth(np.degrees(tr.commanded[k]), np.degrees(tr.actual[k]),
                          float(np.degrees(tr.error[k])))
