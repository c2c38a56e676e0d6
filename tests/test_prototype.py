"""The prototype driver: error handling against fake devices on a pty (fast), and the whole
host-in-the-loop path against the emulated prototype running the real firmware (slow).

References: the emulated attitude the test sets, the forward kinematics of
``thesis_lib.arm.kinematics.Arm`` (independent of the driver), the protocol's clamping rule, the
sketch's conditioning constants written out here.

No assertion depends on the machine's speed: the end-to-end tests share a lockstep emulation
(its clock is emulated time, so a loaded machine makes it slower, never different), and the
fake-device timeouts are long enough for a loaded machine where a reply is expected.
"""
from __future__ import annotations

import math
import os
import select
import threading
import time

import numpy as np
import pytest

from thesis_lib.devices import twin as twin_mod
from thesis_lib.arm.kinematics import Arm
from thesis_lib.devices.prototype import DeviceError, GarbledReplyError, NoDeviceError, NoReplyError, Prototype, WrongFirmwareError, flag_names
from proc_util import pid_alive
from thesis_lib.devices.twin import Twin




class FakeDevice:
    """A scripted device behind a pty: ``replies`` maps a received command to bytes."""

    def __init__(self, boot: bytes = b"a\r\n", replies: dict[bytes, bytes] | None = None,
                 after_a: bytes = (b"Initializing I2C devices...\r\nMPU6050 connection successful"
                                   b"\r\nHMC5883l connection successful\r\n")):
        self.master, slave = os.openpty()
        self.port = os.ttyname(slave)
        import tty
        tty.setraw(slave)
        os.close(slave)
        self.boot, self.after_a = boot, after_a
        self.replies = {b"I": b"I basecomp 1.0.0 proto=1 loop_hz=50 baud=9600\r\n",
                        b"V1\n": b"V 1\r\n", b"V0\n": b"V 0\r\n"}
        self.replies.update(replies or {})
        self.received = b""
        self._stop = False
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()

    def _run(self) -> None:
        opened = False
        buf = b""
        while not self._stop:
            r, _, _ = select.select([self.master], [], [], 0.02)
            ev = select.poll()
            ev.register(self.master, select.POLLIN)
            hup = any(e & select.POLLHUP for _, e in ev.poll(0))
            if not hup and not opened:
                opened = True
                time.sleep(0.2)           # after pyserial's input flush on open
                os.write(self.master, self.boot)
            if not r or hup:
                continue
            try:
                data = os.read(self.master, 100)
            except OSError:
                continue
            self.received += data
            buf += data
            while buf:
                for cmd, reply in sorted(self.replies.items(), key=lambda kv: -len(kv[0])):
                    if buf.startswith(cmd):
                        buf = buf[len(cmd):]
                        if reply:
                            os.write(self.master, reply)
                        break
                else:
                    if buf.startswith(b"a"):
                        buf = buf[1:]
                        os.write(self.master, self.after_a)
                    elif b"\n" in buf or len(buf) == 1 and buf not in (b"U", b"S", b"V"):
                        buf = buf[1:]
                    else:
                        break

    def close(self) -> None:
        self._stop = True
        self._t.join(1)
        os.close(self.master)


@pytest.fixture
def fake(request):
    devs = []

    def make(**kw):
        d = FakeDevice(**kw)
        devs.append(d)
        return d
    yield make
    for d in devs:
        d.close()


FAST = dict(timeout=1.0, boot_timeout=1.5)
"""Timeouts for the fake devices: their replies come within ~0.2 s; where a test expects a
timeout it costs this much."""


# ----------------------------------------------------------------------------- fast
def test_no_device():
    with pytest.raises(NoDeviceError, match="/dev/does-not-exist"):
        Prototype.open(port="/dev/does-not-exist")


def test_twin_options_are_refused_for_a_real_port():
    with pytest.raises(TypeError, match="emulated prototype only"):
        Prototype.open(port="/dev/ttyACM0", scenario="x")


def test_silent_device_is_no_reply(fake):
    d = fake(boot=b"", replies={b"I": b"", b"V1\n": b""})
    with pytest.raises(NoReplyError, match="no reply to 'I'"):
        Prototype.open(port=d.port, **FAST)


def test_other_firmware_is_wrong_firmware(fake):
    d = fake(boot=b"hello from another sketch\r\n", replies={b"I": b""})
    with pytest.raises(WrongFirmwareError, match="another sketch"):
        Prototype.open(port=d.port, **FAST)
    d2 = fake(replies={b"I": b"I basecomp 4.0.0 proto=4\r\n"})   # a protocol newer than the driver's
    with pytest.raises(WrongFirmwareError, match="protocol 4"):
        Prototype.open(port=d2.port, **FAST)


def test_wrong_baud_rate_noise_is_wrong_firmware(fake):
    d = fake(boot=b"\xf8\x80\x00\xfe\r\n")
    with pytest.raises(WrongFirmwareError, match="non-protocol bytes"):
        Prototype.open(port=d.port, **FAST)


def test_board_that_did_not_reset_is_accepted_via_identity(fake):
    d = fake(boot=b"")
    with Prototype.open(port=d.port, **FAST) as p:
        assert p.identity["name"] == "basecomp" and p.banner == []


def test_garbled_missing_and_error_replies(fake):
    d = fake(replies={b"F": b"F 12 \xff\xfe 0\r\n", b"R": b"E 7 R fault\r\n",
                      b"Q": b"Q 1 2 3\r\n", b"S10\n": b""})
    with Prototype.open(port=d.port, **FAST) as p:
        assert p.sensors_ok == {"mpu6050": True, "hmc5883l": True}
        with pytest.raises(GarbledReplyError, match="not printable ASCII"):
            p.read_attitude()
        with pytest.raises(DeviceError) as ei:
            p.read_thesis()
        assert (ei.value.code, ei.value.cmd, ei.value.name) == (7, "R", "fault")
        with pytest.raises(GarbledReplyError, match="unexpected reply to 'Q'"):
            p.status()
        with pytest.raises(NoReplyError, match="S10"):
            p.stream(10)
        with pytest.raises(ValueError, match="rate must be"):
            p.stream(3)
        with pytest.raises(ValueError, match="three finite angles"):
            p.send_joints([0.0, float("nan"), 0.0])


def test_sensor_failure_in_the_banner_is_reported(fake):
    d = fake(after_a=b"Initializing I2C devices...\r\nMPU6050 connection failed\r\n"
                     b"HMC5883l connection successful\r\n")
    with Prototype.open(port=d.port, **FAST) as p:
        assert p.sensors_ok == {"mpu6050": False, "hmc5883l": True}


def test_flag_names():
    assert flag_names(1 | 32) == ["MPU_NACK", "HMC_OVERFLOW"]


# ----------------------------------------------------------------------------- slow
@pytest.fixture(scope="module")
def proto():
    twin_mod.build()
    p = Prototype.open(port="emulated", attitude=(0.0, 0.0, 0.0), lockstep=True, seed=11)
    yield p
    p.close()


def settle(p: Prototype, seconds: float = 3.0):
    """Let ``seconds`` of emulated time pass (the firmware's filters run meanwhile)."""
    from thesis_lib.devices.prototype import wait_device
    wait_device(p, seconds)


@pytest.mark.slow
def test_readings_track_the_emulated_attitude(proto):
    assert proto.identity["proto"] == "3" and proto.sensors_ok == {"mpu6050": True,
                                                                   "hmc5883l": True}
    for deg in ((10.0, -5.0, 30.0), (-25.0, 15.0, -120.0)):
        att = np.radians(deg)
        proto.twin.set_attitude(*att)
        settle(proto, 6.0)
        a = proto.read_attitude()
        assert a.flags == 0
        got = np.array([a.roll, a.pitch, a.yaw])
        err = np.degrees(np.abs((got - att + np.pi) % (2 * np.pi) - np.pi))
        # tolerance: sensor noise through the sketch's Kalman filters, settled
        assert np.all(err < [1.0, 1.0, 1.5]), (deg, np.degrees(got))
        r = proto.read_thesis()                  # the thesis's R: 2 decimals of a radian
        assert np.allclose([r.roll, r.pitch, r.yaw], got, atol=0.02)


@pytest.mark.slow
def test_point_keeps_the_end_effector_on_target(proto):
    """Host IK → U → decoded servo pulses → forward kinematics with the *true* base attitude."""
    arm = Arm()
    target = (0.0, math.radians(-60.0))          # Table 6: Pitch_e = 60° elevation
    for deg, kw, tol in (((-0.61, -0.3, -3.4), {"solver": "dls", "round_to_degree": True}, 1.5),
                         ((11.5, 27.1, 20.4), {"solver": "dls", "round_to_degree": True}, 1.5),
                         ((-0.8, -0.2, 40.7), {}, 4.5)):     # Table 6 poses 1, 4, 2
        att = np.radians(deg)
        proto.twin.set_attitude(*att)
        settle(proto, 6.0)
        res = proto.point(*target, **kw)
        assert res.ik.converged
        assert res.ack.applied_deg == tuple(int(v) for v in res.sent_deg)
        settle(proto, 0.15)                      # > 5 servo frames: the median is the new pulse
        joints = np.radians(proto.twin.joints_deg())
        # a pulse edge is set in a timer ISR: its latency (other interrupts) jitters a width
        # by up to ~6 µs = 0.6° (1° = 10.3 µs); joints_deg() takes the median of five pulses
        assert np.allclose(np.degrees(joints), res.ack.applied_deg, atol=0.7)
        yaw_e, pitch_e = arm.pointing(joints, tuple(att))          # (roll, pitch, yaw)
        # DLS converges to 1e-10 rad; rounding to whole degrees leaves ≤ 0.5° per joint, the
        # filters ~0.3°. The thesis's solver stops at EQM < 5e-4 (‖e‖ < 1.8°) and the sketch
        # truncates (≤ 1° per joint): 4.5° in all.
        err = math.degrees(math.hypot(yaw_e - target[0], pitch_e - target[1]))
        assert err < tol, (deg, kw, math.degrees(yaw_e), math.degrees(pitch_e))


@pytest.mark.slow
def test_clamping_through_the_driver(proto):
    ack = proto.send_joints([120.0, -5.5, -300.0], degrees=True)
    assert ack.applied_deg == (90, -5, -90) and ack.clamped_joints == [1, 3]
    settle(proto, 0.15)
    assert np.allclose(proto.twin.joints_deg(), [90, -5, -90], atol=0.7)


@pytest.mark.slow
def test_record_writes_a_loadable_recording(proto, tmp_path):
    from thesis_lib.data.recordings import load_recording

    proto.twin.set_attitude(*np.radians([5.0, 10.0, 0.0]))
    path = tmp_path / "rec.csv"
    rec = proto.record(1.0, hz=10, path=path)
    back = load_recording(path)
    assert back.n == rec.n >= 9 and back.synthetic
    dt = np.diff(back.t_us)
    assert np.all(np.abs(dt - 100_000) < 2_000)          # 10 rows/s of device time
    # +-8 g words x 4 = counts at the sketch's +-2 g (datasheet: 16384 / 4096 LSB/g)
    a4 = 4 * back.acc.astype(float)
    ax, ay, az = ((a4[:, 0] - 200) / 16400).mean(), ((a4[:, 1] - 200) / 16500).mean(), \
        ((a4[:, 2] + 800) / 16600).mean()
    # the recording names the conditioning of the words: the same numbers
    np.testing.assert_allclose(back.conditioned()[0].mean(axis=0), [ax, ay, az], rtol=1e-9)
    assert math.degrees(math.atan2(ay, az)) == pytest.approx(5.0, abs=0.5)
    assert math.degrees(math.atan2(-ax, math.hypot(ay, az))) == pytest.approx(10.0, abs=0.5)


@pytest.mark.slow
def test_faults_seen_through_the_driver(proto):
    proto.twin.fault("mag-overflow")
    settle(proto, 0.2)
    assert "HMC_OVERFLOW" in proto.read_attitude().faults
    proto.twin.clear_faults()
    settle(proto, 0.2)
    st = proto.status()
    assert st.flags == 0 and "HMC_OVERFLOW" in st.latched_faults


@pytest.mark.slow
def test_the_twin_port_opened_as_a_real_board_and_no_process_left():
    """The same driver on a plain port name (how a real board is opened), and cleanup."""
    with Twin() as tw:                  # free run: the timeouts are generous (loaded machine)
        with Prototype.open(port=tw.port, timeout=15.0, boot_timeout=30.0) as p:
            assert not p.emulated and p.read_attitude().flags == 0
    assert not pid_alive(tw.pid)
    with pytest.raises(RuntimeError, match="boom"):
        with Prototype.open(port="emulated") as p2:
            pid = p2.twin.pid
            raise RuntimeError("boom")
    assert not pid_alive(pid)
    p3 = Prototype.open(port="emulated")
    pid3 = p3.twin.pid
    p3.close()
    p3.close()                                           # idempotent
    assert not pid_alive(pid3)


@pytest.mark.slow
def test_lockstep_driver_runs_are_identical():
    """In lockstep the whole exchange (serial included) is a function of the seed only."""
    from thesis_lib.devices.prototype import wait_device

    def one():
        with Prototype.open(port="emulated", lockstep=True, seed=3) as p:
            p.twin.set_attitude(*np.radians([5.0, 10.0, 20.0]))
            wait_device(p, 6.0)                  # the filters' step response settles
            a = p.read_attitude()
            r = p.point(0.0, math.radians(-60.0))
            wait_device(p, 0.2)
            rec = p.record(0.5)
            return (a, r.sent_deg, r.ack, tuple(p.twin.joints_deg()), rec.acc.tolist(),
                    p.twin.time())
    first, second = one(), one()
    assert first[0].t_us == second[0].t_us and first[0].base == second[0].base
    assert first[1:] == second[1:]
    assert first[0].yaw == pytest.approx(math.radians(20.0), abs=math.radians(1.5))
