"""Emulator speed features of the harness, checked to change the speed and not the results.

The idle skip (firmware/twin/fastidle.h) is on with the shipped firmware (its symbol lookup
finds the LTO-renamed ``g_next_tick_us``) and cycle-exact: the same lockstep session with and
without it (``--no-fast-idle`` emulates every idle instruction) writes byte-identical logs of
every GPIOR0 phase marker (with its cycle), every UART byte (with its emulated time) and every
decoded servo pulse, through boot and seconds of a sea scenario. An ELF without the symbols
makes the harness say so (stderr) and :class:`Twin` warn. ``run S N nl``: a lockstep run that
ends when the reply line is complete.
"""
from __future__ import annotations

import shutil
import subprocess
import time

import pytest

from thesis_lib.data import sea
from thesis_lib.devices.prototype import Prototype, wait_device
from thesis_lib.devices.twin import DEFAULT_ELF, Twin

BOOT = (b"a\r\nInitializing I2C devices...\r\nMPU6050 connection successful\r\n"
        b"HMC5883l connection successful\r\n")


def _run(tmp_path, fast: bool):
    """Boot, handshake, then 3 s of sea state 5 with an F request and a joint command every
    0.25 s (lockstep: a function of the seed). Returns the three logs' text and the stats."""
    logs = {k: tmp_path / f"{k}_{fast}.log" for k in ("servo", "uart", "marker")}
    scn = sea.for_sea_state(5, seed=2021).scenario(3.5, 0.02)
    with Prototype.open(port="emulated", lockstep=True, seed=5, servo_log=logs["servo"],
                        uart_log=logs["uart"], marker_log=logs["marker"], fast_idle=fast) as p:
        p.twin.play(*scn)
        for k in range(12):
            p.read_attitude()
            p.send_joints([0.1 * k, 0.5, -0.2])
            wait_device(p, 0.25)
        stats = p.twin.stats()
        on = p.twin.fast_idle_on
    return {k: v.read_text() for k, v in logs.items()}, stats, on


@pytest.mark.slow
def test_the_idle_skip_is_on_and_cycle_exact(tmp_path):
    fast, fast_stats, fast_on = _run(tmp_path, True)
    slow, slow_stats, slow_on = _run(tmp_path, False)
    assert fast_on and fast_stats["fast_idle"] == 1 and fast_stats["idle_sleeps"] > 1000
    assert not slow_on and slow_stats["fast_idle"] == 0 and slow_stats["idle_sleeps"] == 0
    assert fast_stats["t"] == slow_stats["t"] > 3.0
    tx = bytes(int(f[2], 16) for f in (ln.split() for ln in slow["uart"].splitlines())
               if f[1] == ">")
    # the session did what it should: boot lines (the old fault's corrupted text: a NUL
    # byte, then setup() again), 12 F replies, > 400 servo pulses, > 500 loop iterations
    assert tx.startswith(BOOT) and tx.count(b"\nF ") == 12 and b"\0" not in tx
    assert slow["servo"].count("\n") > 400 and slow["marker"].count(" 1\n") > 150
    for k in ("marker", "uart", "servo"):
        assert fast[k] == slow[k], f"{k} log differs with the idle skip"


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
