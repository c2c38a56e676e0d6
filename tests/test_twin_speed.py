"""Emulator speed features of the harness, checked to change the speed and not the results.

The idle skip (firmware/twin/fastidle.h) is on with the shipped firmware (its symbol lookup
finds the LTO-renamed ``g_next_tick_us``), and the same lockstep session with and without it
(``--no-fast-idle`` emulates every idle instruction) gives byte-identical boot lines and the
same serial bytes except the loop's time readings: the skip wakes the core a few µs before
the 50 Hz tick, so the loop starts within one idle-poll iteration of where it would have and
its micros() readings (the ``t_us`` of F) move by at most two 4 µs steps, the filter's dt
with them (angles within one printed digit). The servo pulses are the same pulses, their
edges within the ISR jitter of tests/test_twin.py. An ELF without the symbols makes the
harness say so (stderr) and :class:`Twin` warn. ``run S N nl``: a lockstep run that ends when
the reply line is complete.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import time

import numpy as np
import pytest

from thesis_lib.data import sea
from thesis_lib.devices.prototype import Prototype, wait_device
from thesis_lib.devices.twin import DEFAULT_ELF, Twin, read_servo_log

JITTER_US = 10.0   # as tests/test_twin.py: ISR latency moves a pulse edge by up to ~6 µs
F_LINE = re.compile(rb"F (\d+) (\S+) (\S+) (\S+) (\d+)\r\n")


def _uart_tx(path) -> bytes:
    """The bytes the MCU sent, from the harness's --uart-log ("t > hh" rows)."""
    return bytes(int(f[2], 16) for f in (ln.split() for ln in open(path)) if f[1] == ">")


def _run(tmp_path, fast: bool):
    """Boot, handshake, then 3 s of sea state 5 with an F request and a joint command every
    0.25 s (lockstep: a function of the seed)."""
    slog, ulog = tmp_path / f"servo_{fast}.log", tmp_path / f"uart_{fast}.log"
    scn = sea.for_sea_state(5, seed=2021).scenario(3.5, 0.02)
    with Prototype.open(port="emulated", lockstep=True, seed=5, servo_log=slog, uart_log=ulog,
                        fast_idle=fast) as p:
        p.twin.play(*scn)
        for k in range(12):
            p.read_attitude()
            p.send_joints([0.1 * k, 0.5, -0.2])
            wait_device(p, 0.25)
        stats = p.twin.stats()
        on = p.twin.fast_idle_on
    return _uart_tx(ulog), read_servo_log(slog), stats, on


@pytest.mark.slow
def test_the_idle_skip_is_on_and_computes_the_same(tmp_path):
    fast_tx, fast_log, fast_stats, fast_on = _run(tmp_path, True)
    slow_tx, slow_log, slow_stats, slow_on = _run(tmp_path, False)
    assert fast_on and fast_stats["fast_idle"] == 1 and fast_stats["idle_sleeps"] > 1000
    assert not slow_on and slow_stats["fast_idle"] == 0 and slow_stats["idle_sleeps"] == 0
    assert abs(fast_stats["t"] - slow_stats["t"]) < 1e-4 and slow_stats["t"] > 3.0
    # the boot lines (the corrupted text of the old fault: a NUL byte, then setup() again)
    boot = b"a\r\nInitializing I2C devices...\r\nMPU6050 connection successful\r\n" \
           b"HMC5883l connection successful\r\n"
    assert fast_tx.startswith(boot) and slow_tx.startswith(boot) and b"\0" not in fast_tx
    # every other byte the same but the F replies' time reading and the last printed digit
    # of their angles (dt follows the loop's start)
    fast_f, slow_f = F_LINE.findall(fast_tx), F_LINE.findall(slow_tx)
    assert len(fast_f) == len(slow_f) == 12
    assert F_LINE.sub(b"F", fast_tx) == F_LINE.sub(b"F", slow_tx)
    a, b = np.array(fast_f, dtype=float), np.array(slow_f, dtype=float)
    assert np.max(np.abs(a[:, 0] - b[:, 0])) <= 8             # sensor read time, µs
    assert np.max(np.abs(a[:, 1:4] - b[:, 1:4])) <= 2e-6      # filtered angles, rad
    assert np.array_equal(a[:, 4], b[:, 4])                   # flags
    n = len(slow_log["t"])
    assert len(fast_log["t"]) == n and n > 400
    assert np.array_equal(fast_log["servo"], slow_log["servo"])
    d = np.abs(fast_log["width_us"] - slow_log["width_us"])
    assert np.median(d) < 0.5 and d.max() < JITTER_US
    assert np.max(np.abs(fast_log["t"] - slow_log["t"])) < JITTER_US * 1e-6


def test_an_elf_without_the_symbols_runs_without_the_skip_and_says_so(tmp_path):
    """The harness looks ``g_next_tick_us`` up by its exact name (or LTO's renaming of the
    static); renamed away, the skip is off, stderr says why and Twin warns."""
    nm = subprocess.run(["avr-nm", str(DEFAULT_ELF)], capture_output=True, text=True, check=True)
    names = [ln.split()[-1] for ln in nm.stdout.splitlines() if "g_next_tick_us" in ln]
    assert len(names) == 1, names              # the one the harness finds on the shipped ELF
    elf = tmp_path / "renamed.elf"
    shutil.copy(DEFAULT_ELF, elf)
    subprocess.run(["avr-objcopy", f"--redefine-sym={names[0]}=g_next_tick_us_x", str(elf)],
                   check=True)
    with pytest.warns(RuntimeWarning, match="idle skip is off.*g_next_tick_us"):
        with Twin(elf, lockstep=True) as tw:
            assert not tw.fast_idle_on and tw.stats()["fast_idle"] == 0
    with Twin(lockstep=True) as tw:             # the shipped ELF: on
        assert tw.fast_idle_on and tw.stats()["fast_idle"] == 1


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
