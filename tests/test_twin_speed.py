"""Emulator speed features of the harness, checked to change the speed and not the results.

The idle skip (firmware/twin/fastidle.h) is off on the current firmware (a known regression:
see the test below). ``run S N nl``: a lockstep run that ends when the reply line is complete.
"""
from __future__ import annotations

import time

import numpy as np
import pytest

from thesis_lib.devices.prototype import Prototype, wait_device
from thesis_lib.devices.twin import read_servo_log

JITTER_US = 10.0   # as tests/test_twin.py: ISR latency moves a pulse edge by up to ~6 µs


def _run(tmp_path, fast: bool):
    log = tmp_path / f"servo_{fast}.log"
    with Prototype.open(port="emulated", lockstep=True, seed=5, servo_log=log,
                        fast_idle=fast) as p:
        ts = np.arange(0, 4, 0.01)
        p.twin.play(ts, 0.2 * np.sin(ts), 0.1 * np.sin(2 * ts), 0.3 * np.sin(0.5 * ts))
        rows = []
        for k in range(12):
            a = p.read_attitude()
            rows.append((a.t_us, a.roll, a.pitch, a.yaw))
            p.send_joints([0.1 * k, 0.5, -0.2])
            wait_device(p, 0.2)
        stats = p.twin.stats()
    return np.array(rows), read_servo_log(log), stats


@pytest.mark.slow
def test_the_idle_skip_is_off_on_this_firmware(tmp_path):
    """KNOWN REGRESSION (stated in firmware/twin/fastidle.h and the closing note): with the
    size options of protocol 3's heading and lever arm, LTO renames the sketch's static
    g_next_tick_us (``_ZL14g_next_tick_us.lto_priv.N``), so the harness no longer finds it and
    emulates every idle instruction (correct, slower). Making the symbol findable again turns
    the skip on and corrupts the boot lines (a NUL byte in place of text): a fault not yet
    understood, so the skip stays off. This test fails as soon as the skip is on again, so that
    the equivalence test it replaced (same replies and pulses with and without the skip) is
    brought back with it."""
    _, _, stats = _run(tmp_path, True)
    assert stats["fast_idle"] == 0 and stats["idle_sleeps"] == 0


def _session_until_newline():
    import serial

    from thesis_lib.devices.twin import Twin

    with Twin(lockstep=True, seed=3) as tw:
        s = serial.Serial(tw.port, 9600, timeout=0.05)
        tw.wait_for(lambda: len(tw.resets) > 0, 60, "reset on open")
        rx = bytearray()

        def collect():                       # every byte the harness says it has sent
            end = time.monotonic() + 60
            while len(rx) < int(tw.last_run["tx"]) and time.monotonic() < end:
                rx.extend(s.read(s.in_waiting or 1))

        tw.run(0.5)
        collect()
        s.write(b"a")
        tw.run(0.5, host_bytes=1)            # boot line, then the three banner lines
        collect()
        assert rx.count(b"\n") == 4, bytes(rx)
        n0 = len(rx)
        s.write(b"F")
        t0 = tw.time()
        t1 = tw.run(1.0, host_bytes=2, until_newline=True)
        collect()
        s.close()
        return t0, t1, bytes(rx[n0:])


@pytest.mark.slow
def test_run_until_newline_stops_at_the_reply():
    """``run S N nl`` ends when the reply line is complete (well before S), repeatably."""
    a0, a1, line = _session_until_newline()
    b0, b1, _ = _session_until_newline()
    assert line.startswith(b"F ") and line.endswith(b"\n") and line.count(b"\n") == 1
    # the 50 Hz loop answers within 20 ms; ~44 characters at 9600 baud take ~50 ms
    assert 0.02 < a1 - a0 < 0.2
    assert (a0, a1) == (b0, b1)
