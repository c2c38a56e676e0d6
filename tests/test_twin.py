"""The emulated prototype (firmware/twin + thesis_lib.devices.twin), talked to with raw bytes.

References are independent of the harness code: the thesis sketch's conditioning constants
(Appendix C) and attitude equations (Eq 3.6, 3.7, 3.11) written out here, scipy's rotations,
the servo pulse-width formula of the Arduino convention (firmware/PROTOCOL.md), the protocol's
fixed 50 Hz loop. End-to-end tests run the real firmware ELF and are marked slow.

No assertion depends on the host machine's speed: waits are counted in emulated time
(:func:`wait_emulated`), wall-clock limits are only generous guards against a hang (60 s),
and the byte-for-byte test runs in lockstep.
"""
from __future__ import annotations

import math
import subprocess
import sys
import time

import numpy as np
import pytest
import serial
from scipy.spatial.transform import Rotation

from thesis_lib.devices import twin as twin_mod
from thesis_lib.paths import ROOT
from proc_util import pid_alive
from thesis_lib.devices.twin import Twin, TwinError, joint_from_width, read_servo_log


@pytest.fixture(scope="module", autouse=True)
def built():
    twin_mod.build()




WALL_GUARD_S = 60.0
"""Wall seconds before a wait is declared hung (a loaded CI machine is slow, not wrong)."""


JITTER_US = 10.0
"""Pulse-width tolerance. A pin edge is set in the firmware's Timer1 ISR; another interrupt in
progress (Timer0, UART, TWI) delays it: up to ±6 µs seen, also on several frames in a row
(the 50 Hz loop and the 20 ms servo frame keep their phase). 10 µs is under one servo degree
(1856/180 = 10.3 µs), so a wrong angle or mapping is still caught."""


def wait_emulated(tw: Twin, seconds: float) -> float:
    """Let ``seconds`` of *emulated* time pass (however fast the machine runs it)."""
    t0, end = tw.time(), time.monotonic() + WALL_GUARD_S
    while (t := tw.time()) - t0 < seconds:
        assert time.monotonic() < end, f"emulation stalled at t={t} s"
        time.sleep(0.02)
    return t


def readline(s: serial.Serial, timeout: float = WALL_GUARD_S) -> bytes:
    end = time.monotonic() + timeout
    buf = b""
    while time.monotonic() < end:
        buf += s.read(1)
        if buf.endswith(b"\n"):
            return buf
    raise AssertionError(f"no line within {timeout} s (got {buf!r})")


def handshake(s: serial.Serial) -> list[bytes]:
    assert readline(s) == b"a\r\n"
    s.write(b"a")
    return [readline(s) for _ in range(3)]


def expected_counts(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Noise-free counts: inverse of the sketch's conditioning, attitude by scipy."""
    R = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix()   # body -> world
    f = R.T @ [0.0, 0.0, 1.0]                                         # specific force, g
    incl = math.radians(-36.0)
    b = R.T @ [math.cos(incl), 0.0, -math.sin(incl)]
    return np.array([16400 * f[0] + 200, 16500 * f[1] + 200, 16600 * f[2] - 800,
                     0, 0, 0,
                     354 * b[0] - 390, 365 * b[1] + 302, 348 * b[2] - 302])


def sketch_attitude(c) -> tuple[float, float, float]:
    """Appendix C: conditioning then Eq 3.6, 3.7, 3.11 (roll, pitch, yaw)."""
    ax, ay, az = (c[0] - 200) / 16400, (c[1] - 200) / 16500, (c[2] + 800) / 16600
    mx, my, mz = (c[6] + 390) / 354, (c[7] - 302) / 365, (c[8] + 302) / 348
    roll = math.atan2(ay, az)
    pitch = math.atan2(-ax, math.sqrt(az * az + ay * ay))
    yaw = math.atan2(mz * math.sin(roll) - my * math.cos(roll),
                     mx * math.cos(pitch) + my * math.sin(pitch) * math.sin(roll)
                     + mz * math.sin(pitch) * math.cos(roll))
    return roll, pitch, yaw


# the firmware's MPU6050 words (+-8 g, +-2000 deg/s) -> counts at the thesis's +-2 g, +-250
# deg/s, which the model above is in: x 16384/4096 and x 131/16.4 (datasheet sensitivities)
WORD_TO_COUNTS = np.array([4, 4, 4, 8, 8, 8, 1, 1, 1])


def pulse_us(theta_deg: float) -> int:
    """PROTOCOL.md / Arduino Servo.write: val = int(θ) clamped, 544 + (90 − val)·1856/180."""
    val = max(-90, min(90, int(theta_deg)))
    return 544 + (90 - val) * 1856 // 180


# ----------------------------------------------------------------------------- fast
def test_joint_from_width_matches_the_pulse_formula():
    for th in (-90, -45, -1, 0, 1, 30, 89, 90):
        assert abs(joint_from_width(pulse_us(th)) - th) < 0.1


def test_harness_rejects_a_bad_scenario_file_naming_file_and_line(tmp_path):
    bad = tmp_path / "scn.txt"
    bad.write_text("# t roll pitch yaw\n0 0 0 0\n1 0 zero 0\n")
    r = subprocess.run([str(twin_mod.TWIN_BIN), "--scenario", str(bad), str(twin_mod.DEFAULT_ELF)],
                       capture_output=True, text=True, timeout=WALL_GUARD_S)
    assert r.returncode == 2
    assert f"{bad}:3: field 3 is not a number" in r.stderr
    bad.write_text("0 0 0 0\n0 1 1 1\n")
    r = subprocess.run([str(twin_mod.TWIN_BIN), "--scenario", str(bad), str(twin_mod.DEFAULT_ELF)],
                       capture_output=True, text=True, timeout=WALL_GUARD_S)
    assert "does not increase" in r.stderr


def test_harness_refuses_a_missing_firmware(tmp_path):
    r = subprocess.run([str(twin_mod.TWIN_BIN), str(tmp_path / "nope.elf")],
                       capture_output=True, text=True, timeout=WALL_GUARD_S)
    assert r.returncode == 2 and "cannot read firmware" in r.stderr
    with pytest.raises(TwinError, match="not found"):
        Twin(tmp_path / "nope.elf")


def test_control_channel_errors_are_clear_and_harness_stops_on_close():
    with Twin() as tw:               # no client: the MCU is held in reset, costs no CPU
        with pytest.raises(TwinError, match="not a number"):
            tw.command("set 1 two 3")
        with pytest.raises(TwinError, match="unknown command"):
            tw.command("fly")
        with pytest.raises(TwinError, match="expected 'fault"):
            tw.command("fault gremlins on")
        with pytest.raises(TwinError, match="only with --lockstep"):
            tw.command("run 1")
        pid = tw.pid
        assert pid_alive(pid)
    assert not pid_alive(pid)


def test_harness_exits_when_its_controller_goes_away():
    tw = Twin()
    pid = tw.pid
    tw._proc.stdin.close()           # as if the Python process had died
    tw._proc.wait(WALL_GUARD_S)
    assert not pid_alive(pid)
    tw.close()


def test_read_servo_log_rejects_a_short_line(tmp_path):
    p = tmp_path / "servo.log"
    p.write_text("# t_rise_s servo width_us servo_deg joint_deg period_us\n0.1 1 1472 90 0\n")
    with pytest.raises(ValueError, match=r"servo.log:2: expected 6 fields"):
        read_servo_log(p)


# ----------------------------------------------------------------------------- slow
@pytest.mark.slow
def test_counts_on_the_bus_are_the_inverse_of_the_sketch_conditioning():
    """Noise-free model: the firmware's streamed raw counts equal the scipy reference, and the
    sketch's own equations on them return the emulated attitude."""
    att = (math.radians(12.0), math.radians(-20.0), math.radians(35.0))
    with Twin(attitude=att, noise=(0, 0, 0), gyro_bias=(0, 0, 0)) as tw, \
            serial.Serial(tw.port, 9600, timeout=0.05) as s:
        banner = handshake(s)
        assert banner[1:] == [b"MPU6050 connection successful\r\n",
                              b"HMC5883l connection successful\r\n"]
        s.write(b"S10\n")
        assert readline(s) == b"S 10\r\n"
        rows = [readline(s).decode().strip() for _ in range(4)]
    want = expected_counts(*att)
    for row in rows:
        f = [int(x) for x in row.split(",")]
        counts = np.array(f[1:10]) * WORD_TO_COUNTS
        # rounded to a word: half a word (2 counts accel, 0.5 magnetometer; gyro 0 at rest)
        assert np.all(np.abs(counts - want) <= WORD_TO_COUNTS / 2 + 1e-9), (counts, want)
        got = sketch_attitude(counts)
        assert np.allclose(got, att, atol=2e-3), (np.degrees(got), np.degrees(att))


@pytest.mark.slow
def test_replayed_counts_come_back_through_the_firmware_in_order(tmp_path):
    """Raw counts replayed by the harness are what the firmware streams (register order X, Z, Y
    of the HMC5883L undone, big-endian bytes, signs): counts at the thesis's ranges, read out
    by the chip at the firmware's +-8 g and +-2000 deg/s as / 4 and / 8."""
    counts = tmp_path / "counts.txt"
    counts.write_text("# t ax ay az gx gy gz mx my mz\n"
                      "0 1236 -2344 15000 -72 88 -96 -111 222 -333\n")
    with Twin(counts=counts) as tw, serial.Serial(tw.port, 9600, timeout=0.05) as s:
        handshake(s)
        s.write(b"S10\n")
        assert readline(s) == b"S 10\r\n"
        row = readline(s).decode().strip().split(",")
    assert [int(x) for x in row[1:10]] == [309, -586, 3750, -9, 11, -12, -111, 222, -333]
    # the same from a thesis_lib.data.recordings.Recording (what a user replays)
    from thesis_lib.data.recordings import Recording
    rec = Recording({"format": "gy87-csv 1", "source": "test", "device": "test", "synthetic": "yes",
                     "sample_rate_hz": "10", "conditioning": "sketch"},
                    [0, 100_000], [[4, 8, 12], [16, 20, 24]], [[56, 64, 72], [80, 88, 96]],
                    [[13, 14, 15], [16, 17, 18]], [1, 1])
    with Twin(counts=rec) as tw, serial.Serial(tw.port, 9600, timeout=0.05) as s:
        handshake(s)
        wait_emulated(tw, 0.2)                # past t = 0.1 s of the replay: the second row
        s.write(b"S10\n")
        assert readline(s) == b"S 10\r\n"
        row = readline(s).decode().strip().split(",")
    assert [int(x) for x in row[1:10]] == [4, 5, 6, 10, 11, 12, 16, 17, 18]


@pytest.mark.slow
def test_servo_pulses_clamping_garbled_commands_and_frame(tmp_path):
    log = tmp_path / "servo.log"
    with Twin(servo_log=log) as tw, serial.Serial(tw.port, 9600, timeout=0.05) as s:
        handshake(s)
        s.write(b"V1\n")
        assert readline(s) == b"V 1\r\n"
        for cmd, applied, mask in ((b"U10 -20.5 30\n", (10, -20, 30), 0),
                                   (b"U100 -5 -300\n", (90, -5, -90), 5)):
            t_cmd = tw.time()
            s.write(cmd)
            assert readline(s) == f"U {applied[0]} {applied[1]} {applied[2]} {mask}\r\n".encode()
            wait_emulated(tw, 0.12)               # > 5 frames: the median is the new pulse
            sv = tw.servo()
            for ch, th in enumerate(applied, 1):
                assert abs(sv[f"med{ch}"] - pulse_us(th)) <= JITTER_US, (ch, sv)
                assert abs(sv[f"period{ch}"] - 20000) <= JITTER_US       # 50 Hz frame
                ev = tw.wait_servo(ch, t_cmd, timeout=WALL_GUARD_S,   # seen as an event too
                                   predicate=lambda e, w=pulse_us(th): abs(e.width_us - w) <= JITTER_US)
                assert ev.t > t_cmd
        # garbled input: one error line each, servos unchanged
        before = tw.servo()
        for bad, reply in ((b"x", b"E 1 x unknown\r\n"), (b"U10 20\n", b"E 3 U count\r\n"),
                           (b"U1 2 zz\n", b"E 2 U number\r\n")):
            s.write(bad)
            assert readline(s) == reply
        wait_emulated(tw, 0.12)
        after = tw.servo()
        for ch in (1, 2, 3):
            assert abs(after[f"med{ch}"] - before[f"med{ch}"]) <= JITTER_US
    data = read_servo_log(log)
    assert set(np.unique(data["servo"])) == {1, 2, 3}
    last = {ch: np.median(data["width_us"][data["servo"] == ch][-5:]) for ch in (1, 2, 3)}
    assert abs(last[1] - 544) <= JITTER_US and abs(last[3] - 2400) <= JITTER_US


@pytest.mark.slow
def test_opening_the_port_resets_the_mcu():
    with Twin() as tw:
        with serial.Serial(tw.port, 9600, timeout=0.05) as s:
            handshake(s)
            wait_emulated(tw, 0.5)
            s.write(b"Q")
            loops_first = int(readline(s).split()[3])
        assert loops_first > 5
        n = len(tw.resets)
        with serial.Serial(tw.port, 9600, timeout=0.05) as s:
            banner = handshake(s)        # the boot line again: the MCU restarted
            s.write(b"Q")
            loops_again = int(readline(s).split()[3])
        assert len(tw.resets) == n + 1
        assert banner[0] == b"Initializing I2C devices...\r\n"
        assert loops_again < loops_first


@pytest.mark.slow
def test_fault_injection_is_reported_by_the_firmware():
    with Twin() as tw, serial.Serial(tw.port, 9600, timeout=0.05) as s:
        handshake(s)

        def flags(wait: float = 0.3) -> int:
            wait_emulated(tw, wait)           # emulated seconds: 15 loops of 20 ms
            s.write(b"F")
            return int(readline(s).split()[-1])

        assert flags() == 0
        for name, bit in (("noack-mpu", 1), ("noack-hmc", 8), ("mag-overflow", 32)):
            tw.fault(name, True)
            assert flags() & bit, name
            if bit == 1:
                s.write(b"R")
                assert readline(s) == b"E 7 R fault\r\n"
            tw.fault(name, False)
            for _ in range(10):               # up to 2 emulated s
                if not flags(0.2) & bit:
                    break
            assert not flags(0) & bit, f"{name} did not clear"
        tw.fault("freeze-mpu", True)      # 50 identical reads (1 s of loops) flag it
        for _ in range(10):                   # up to 3 emulated s
            if flags(0.3) & 2:
                break
        assert flags(0) & 2
        tw.clear_faults()


@pytest.mark.slow
def test_lockstep_runs_are_identical_byte_for_byte():
    def one_run() -> bytes:
        with Twin(lockstep=True, seed=7, boot_ms=0) as tw, \
                serial.Serial(tw.port, 9600, timeout=0.5) as s:
            tw.wait_for(lambda: len(tw.resets) > 0, WALL_GUARD_S, "reset on open")
            out, sent = b"", 0

            def step(data: bytes, seconds: float) -> None:
                nonlocal out, sent
                s.write(data)
                sent += len(data)
                tw.run(seconds, host_bytes=sent)       # harness waits for our bytes first
                want = int(tw.last_run["tx"])         # ... and says how many it sent us
                end = time.monotonic() + WALL_GUARD_S
                while len(out) < want:
                    assert time.monotonic() < end, "harness reported bytes that never arrived"
                    out += s.read(want - len(out))
            step(b"", 0.2)
            step(b"a", 0.5)
            step(b"S10\n", 1.0)
            step(b"F", 0.1)
        return out
    a, b = one_run(), one_run()
    assert a.startswith(b"a\r\nInitializing I2C devices...")
    assert a.count(b"\n") > 12
    assert a == b


@pytest.mark.slow
def test_lockstep_run_is_refused_when_the_host_bytes_did_not_arrive():
    """A lockstep run never proceeds on a partial input (that would silently break
    determinism): announced host bytes missing -> an error naming the counts, time unchanged."""
    with Twin(lockstep=True, boot_ms=0, lockstep_wait_s=0.3) as tw, \
            serial.Serial(tw.port, 9600, timeout=0.05):
        tw.wait_for(lambda: len(tw.resets) > 0, WALL_GUARD_S, "reset on open")
        t0 = tw.time()
        with pytest.raises(TwinError, match="only 0 of 5 host bytes arrived"):
            tw.run(0.1, host_bytes=5)
        assert tw.time() == t0
        assert tw.run(0.1, host_bytes=0) == pytest.approx(t0 + 0.1, abs=1e-6)


@pytest.mark.slow
def test_profile_reports_the_fixed_50_hz_loop_split_by_phase():
    with Twin() as tw, serial.Serial(tw.port, 9600, timeout=0.05) as s:
        handshake(s)
        wait_emulated(tw, 0.5)
        prof = tw.profile()
    assert prof.loops > 10
    assert abs(prof.loop_mean - 16e6 / 50) < 16e6 / 50 * 1e-3    # 20 ms of 16 MHz cycles
    for name in ("sensors", "attitude", "filters", "serial", "idle"):
        assert prof.phases[name]["n"] >= prof.loops
    work = sum(prof.per_loop()[k] for k in ("sensors", "attitude", "filters", "serial"))
    assert work + prof.per_loop()["idle"] == pytest.approx(prof.loop_mean, rel=0.01)


@pytest.mark.slow
def test_cli_prints_the_port_and_writes_the_servo_log(tmp_path):
    import queue
    import threading

    log = tmp_path / "servo.log"
    p = subprocess.Popen([sys.executable, "-m", "thesis_lib.devices.twin", "--fast", "--servo-log",
                          str(log), "--quiet"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                         text=True, cwd=ROOT)
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(x) for x in p.stdout] + [lines.put("")],
                     daemon=True).start()

    def next_line() -> str:
        try:
            return lines.get(timeout=WALL_GUARD_S)
        except queue.Empty:
            raise AssertionError("the CLI printed nothing within the guard time") from None

    def reply(cmd: str) -> str:
        p.stdin.write(cmd + "\n")
        p.stdin.flush()
        while not (line := next_line()).startswith(("ok", "error")):
            assert line, "the CLI exited"
        assert line.startswith("ok"), line
        return line

    try:
        first = next_line()
        assert first.startswith("serial port: /dev/pts/")
        port = first.split()[2]
        with serial.Serial(port, 9600, timeout=0.05) as s:
            handshake(s)
        end = time.monotonic() + WALL_GUARD_S
        while float((line := reply("servo")).split("pulses1=")[1].split()[0]) < 5:
            assert time.monotonic() < end, line      # until 5 pulses decoded (emulated time)
            time.sleep(0.05)
        # joint 0° after the handshake: servo position 90°, 544 + 90·1856/180 = 1472 µs
        assert abs(float(line.split("med1=")[1].split()[0]) - 1472) <= JITTER_US
        p.stdin.write("quit\n")
        p.stdin.flush()
        assert p.wait(WALL_GUARD_S) == 0
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert read_servo_log(log)["width_us"].size > 3


@pytest.mark.slow
def test_scenario_is_played_by_linear_interpolation_and_noise_has_its_sigma(tmp_path):
    scn = tmp_path / "scn.txt"
    t_k = np.array([0.0, 1.0, 2.0, 3.0])
    yaw_k = np.array([0.0, 30.0, 30.0, -10.0])
    scn.write_text("# t roll pitch yaw\n" + "".join(f"{t} 0 5 {y}\n" for t, y in zip(t_k, yaw_k)))
    with Twin(scenario=scn, noise=(60, 4, 3)) as tw, serial.Serial(tw.port, 9600, timeout=0.05) as s:
        handshake(s)
        s.write(b"S10\n")
        assert readline(s) == b"S 10\r\n"
        t0 = tw.resets[-1]
        seen = []
        end = time.monotonic() + WALL_GUARD_S
        while True:                          # sample the attitude through the 3 s scenario
            t, roll, pitch, yaw = tw.attitude()
            if t - t0 >= 3:
                break
            if t - t0 > 0:
                seen.append((t - t0, math.degrees(yaw)))
            assert time.monotonic() < end
            time.sleep(0.02)
        rows = [readline(s).decode().strip() for _ in range(60)]
    assert len(seen) >= 3
    for t, yaw in seen:
        assert yaw == pytest.approx(np.interp(t, t_k, yaw_k), abs=1e-3)
    ax = 4 * np.array([int(r.split(",")[1]) for r in rows])   # +-8 g words -> +-2 g counts
    # ax at 5° pitch = 16400·(−sin 5°) + 200 plus N(0, 60²) counts. 60 rows: the mean's
    # standard error is 7.7 counts, the sample std's 5.5 (bounds at > 5 standard errors)
    assert np.mean(ax) == pytest.approx(16400 * -math.sin(math.radians(5)) + 200, abs=40)
    assert 30 < np.std(ax, ddof=1) < 95
