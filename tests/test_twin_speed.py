"""Emulator speed features of the harness, checked to change the speed and not the results.

The idle skip (firmware/twin/fastidle.h): the same lockstep run with and without it
(``--no-fast-idle`` emulates every idle instruction) gives the same attitude replies and the
same servo pulses, within the few microseconds by which the loop's start may move (one
idle-poll iteration). ``run S N nl``: a lockstep run that ends when the reply line is complete.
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
def test_fast_idle_computes_the_same(tmp_path):
    fast, fast_log, fast_stats = _run(tmp_path, True)
    slow, slow_log, slow_stats = _run(tmp_path, False)
    assert fast_stats["fast_idle"] == 1 and fast_stats["idle_sleeps"] > 1000
    assert slow_stats["fast_idle"] == 0 and slow_stats["idle_sleeps"] == 0
    assert np.max(np.abs(fast[:, 0] - slow[:, 0])) <= 8          # sensor read time, µs
    assert np.max(np.abs(fast[:, 1:] - slow[:, 1:])) < 1e-4      # filtered angles, rad
    n = len(slow_log["t"])
    assert len(fast_log["t"]) == n and n > 500
    assert np.array_equal(fast_log["servo"], slow_log["servo"])
    d = np.abs(fast_log["width_us"] - slow_log["width_us"])
    assert np.median(d) < 0.5 and d.max() < JITTER_US
    assert np.max(np.abs(fast_log["t"] - slow_log["t"])) < JITTER_US * 1e-6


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
