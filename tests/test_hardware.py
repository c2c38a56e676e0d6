"""Acceptance suite of a board on the desk: flash it, find it, talk to it (issue 22).

``pytest -m hardware --port /dev/ttyACM0`` runs these checks on a real UNO that
``make upload`` flashed (GY-87 and servos attached, base at rest). Without ``--port`` (``make
test``: ``pytest --slow``) the same checks run on the emulated UNO: the harness starts in
Debian's optiboot with the application flash erased, ``make upload PORT=<its pty>`` flashes
``firmware/build/basecomp.hex`` through the bootloader with avrdude exactly as on hardware, and
the board then boots the firmware it received.

References: ``firmware/PROTOCOL.md`` (handshake, ``I``, ``Q``, ``R``, ``V1``/``U`` and its
truncate-then-clamp rule, written out here); on the emulated board also the firmware's own
image (``avr-objcopy`` of the ELF, compared byte for byte with what avrdude wrote) and the
servo pulses the harness decodes (joint angle from the pulse width, Arduino's 544–2400 µs).
"""
from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest

from thesis_lib.devices.prototype import SUPPORTED_PROTOCOLS, Prototype
from thesis_lib.devices.twin import DEFAULT_ELF, STACK_MIN_FREE, Twin
from thesis_lib.paths import ROOT

pytestmark = pytest.mark.hardware


def _make_upload(port: str) -> str:
    """``make upload PORT=port`` of the top Makefile (the venv step assumed done: this test
    runs inside it), its output."""
    r = subprocess.run(["make", "-s", "-o", ".venv/.installed", "upload", f"PORT={port}",
                        f"PY={sys.executable}"], cwd=ROOT, capture_output=True, text=True,
                       timeout=300)
    out = r.stdout + r.stderr
    assert r.returncode == 0, f"make upload PORT={port} failed:\n{out[-3000:]}"
    return out


@pytest.fixture(scope="module")
def board(request):
    """``(port, twin)``: the real board of ``--port`` (twin None), or the emulated UNO flashed
    through optiboot by ``make upload``."""
    port = request.config.getoption("--port")
    if port:
        yield port, None
        return
    with Twin(bootloader=True, flash_empty=True, realtime=True) as tw:
        assert tw.boot()["app_empty"] == 1          # nothing to run before the upload
        out = _make_upload(tw.port)
        m = re.search(r"wrote and verified (\d+) bytes", out)
        assert m, out
        # the image's size, independently: the ELF's .text + .data (avr-size)
        sizes = subprocess.run(["avr-size", "-A", str(DEFAULT_ELF)], capture_output=True,
                               text=True, check=True).stdout
        sec = {l.split()[0]: int(l.split()[1]) for l in sizes.splitlines()
               if l.startswith(".")}
        assert int(m.group(1)) == sec[".text"] + sec[".data"]
        tw.wait_app_start(0, timeout=60)              # optiboot's watchdog reset into it
        yield tw.port, tw


@pytest.fixture(scope="module")
def proto(board):
    port, tw = board
    kw = {} if tw is None else dict(timeout=15.0, boot_timeout=30.0)
    with Prototype.open(port=port, **kw) as p:
        yield p


def test_the_flashed_firmware_boots_and_hand_shakes(board, proto):
    port, tw = board
    assert proto.port == port
    assert proto.banner[0] == "Initializing I2C devices..."
    assert all(proto.sensors_ok.values()), proto.banner
    assert proto.identity["name"] == "basecomp"
    assert int(proto.identity["proto"]) in SUPPORTED_PROTOCOLS
    if tw is not None:
        b = tw.boot()
        # the flash holds exactly the ELF's image: avrdude through optiboot wrote every byte
        assert b["flash_is_elf"] == 1 and b["app_empty"] == 0
        # opening the port reset the board into optiboot (EXTRF) and it went on to the
        # application: the DTR path of a real UNO, not a harness shortcut
        assert b["dtr_resets"] >= 2 and b["app_starts"] >= 2


def test_identity_line_is_the_protocols(proto):
    proto._write(b"I")
    line = proto._readline(proto._clock() + proto.timeout)
    assert re.fullmatch(r"I basecomp [0-9]+\.[0-9]+\.[0-9]+ proto=[0-9]+ loop_hz=50 "
                        r"baud=9600.*", line), line


def test_status_flags_clear_and_loop_running(proto):
    s1 = proto.status()
    proto.wait_device(0.5)
    s2 = proto.status()
    assert s1.flags == 0 and s2.flags == 0, (s1.faults, s2.faults)
    assert s2.loops > s1.loops                       # the 50 Hz loop runs
    assert s2.latched == 0, s2.latched_faults


def test_R_and_F_are_finite_and_at_rest(board, proto):
    _, tw = board
    r = proto.read_thesis()
    f = proto.read_attitude()
    for a in (r, f):
        assert all(math.isfinite(v) and abs(v) <= math.pi + 0.01 for v in (a.roll, a.pitch, a.yaw))
    assert f.flags == 0
    # R prints 2 decimals of a radian
    assert all(abs(round(v, 2) - v) < 1e-9 for v in (r.roll, r.pitch, r.yaw))
    if tw is not None:          # the emulated base is level: the filters agree within 2 deg
        assert abs(math.degrees(f.roll)) < 2 and abs(math.degrees(f.pitch)) < 2


def test_slow_servo_sweep_round_trip_in_V1_mode(board, proto):
    """Sweep each joint -80..80 deg; every U is acknowledged with the truncated, clamped
    values (PROTOCOL.md: int(th) toward zero, then [-90, 90]); on the emulated board the
    servo pulses follow."""
    _, tw = board
    proto.set_ack(True)
    for joint in range(3):
        for deg in (-80.6, -45.2, 0.0, 30.9, 80.4):
            cmd = [0.0, 0.0, 0.0]
            cmd[joint] = deg
            ack = proto.send_joints(cmd, degrees=True)
            want = tuple(int(v) for v in cmd)          # truncation toward zero
            assert ack.applied_deg == want and ack.clamped == 0
            proto.wait_device(0.15)                    # slow: the servos move
            if tw is not None:
                th = tw.joints_deg()
                np.testing.assert_allclose(th, want, atol=0.5)
    ack = proto.send_joints([95.0, -120.0, 12.0], degrees=True)
    assert ack.applied_deg == (90, -90, 12) and ack.clamped_joints == [1, 2]
    ack = proto.send_joints([0.0, 0.0, 0.0], degrees=True)
    assert ack.applied_deg == (0, 0, 0)
    assert proto.status().flags == 0
    if tw is not None:          # the budget on the flashed board (tests/test_budget.py: modes)
        st = tw.stack()
        assert st["free"] >= STACK_MIN_FREE, st


def test_raw_counts_stream_at_10_hz(board, proto, tmp_path):
    """S10 rows for 1 s: about 10 rows 100 ms apart on the device clock, the accelerometer
    near 1 g at rest (AZ ~ 16600 / 4 words per g at the firmware's +-8 g), written as a
    recording the library reads back."""
    from thesis_lib.data.recordings import load_recording

    rec = proto.record(1.0, hz=10, path=tmp_path / "board.csv")
    dt = np.diff(rec.t_us) / 1e3
    assert rec.t_us.shape[0] >= 9
    np.testing.assert_allclose(np.median(dt), 100.0, atol=2.0)
    assert np.all(dt > 0)
    # the +-8 g words times 4: counts at the sketch's +-2 g (4096 vs 16384 LSB/g, datasheet)
    g = np.linalg.norm(4 * rec.acc.astype(float), axis=1)
    assert np.all((g > 0.5 * 16400) & (g < 1.5 * 16600)), g
    back = load_recording(tmp_path / "board.csv")
    np.testing.assert_array_equal(back.t_us, rec.t_us)

