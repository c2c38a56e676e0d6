"""The firmware's memory budget on the UNO: flash beside optiboot, static SRAM, and the stack.

References: the bootloader image itself (Debian's optiboot_atmega328.hex: where it starts is
where the application must end), ``avr-size`` and ``avr-nm`` of the ELF, and the stack pointer
the emulated MCU actually reached (the harness records the lowest SP after every instruction
since the application started; ``firmware/twin/twin.c``, ``Twin.stack()``).
"""
from __future__ import annotations

import math
import re
import subprocess
from pathlib import Path

import pytest

from thesis_lib.devices.prototype import Prototype
from thesis_lib.devices.twin import DEFAULT_ELF, OPTIBOOT_HEX, RAM_START, STACK_MIN_FREE
from thesis_lib.devices.upload import APP_FLASH_MAX
from thesis_lib.paths import FIRMWARE

RAMEND = 0x8FF          # ATmega328P datasheet: 2 KiB SRAM at 0x100-0x8FF


def _makefile_value(name: str) -> int:
    text = (FIRMWARE / "Makefile").read_text()
    m = re.search(rf"^{name}\s*:=\s*(\d+)\s*$", text, re.M)
    assert m, f"firmware/Makefile has no {name} := N line"
    return int(m.group(1))


def test_flash_budget_ends_where_optiboot_begins():
    first = next(l for l in OPTIBOOT_HEX.read_text().splitlines() if l[7:9] == "00")
    boot_base = int(first[3:7], 16)
    assert boot_base == 0x7E00
    assert _makefile_value("FLASH_MAX") == boot_base == APP_FLASH_MAX == 32256


def test_static_sram_budget_leaves_the_stack_its_share():
    sram_max = _makefile_value("SRAM_MAX")
    assert sram_max == 1536
    assert (RAMEND + 1 - RAM_START) - sram_max >= 2 * STACK_MIN_FREE


@pytest.fixture(scope="module")
def built() -> None:
    subprocess.run(["make", "-s", "-C", str(FIRMWARE)], capture_output=True, check=True,
                   timeout=300)


def test_the_firmware_does_not_use_the_heap(built):
    """free = lowest SP - end of .bss holds only without malloc: no allocator in the ELF."""
    syms = subprocess.run(["avr-nm", str(DEFAULT_ELF)], capture_output=True, text=True,
                          check=True).stdout
    names = {l.split()[-1] for l in syms.splitlines() if l.strip()}
    assert not names & {"malloc", "calloc", "realloc", "free", "__brkval"}, names & {
        "malloc", "calloc", "realloc", "free", "__brkval"}
    bss_end = int(next(l.split()[0] for l in syms.splitlines() if l.endswith(" __bss_end")), 16)
    sizes = subprocess.run(["avr-size", "-A", str(DEFAULT_ELF)], capture_output=True,
                           text=True, check=True).stdout
    sec = {l.split()[0]: int(l.split()[1]) for l in sizes.splitlines() if l.startswith(".")}
    assert (bss_end & 0xFFFF) == RAM_START + sec[".data"] + sec[".bss"]


def _exercise(p: Prototype, mode: str) -> None:
    if mode == "host":                       # the thesis's loop: R/F reads, U with and without V1
        for _ in range(5):
            p.read_thesis()
            p.read_attitude()
            p.status()
        for d in (-80.5, 0.0, 45.0, 95.0):
            p.send_joints([d, -d / 2, d / 3], degrees=True)
        p.set_ack(False)
        p.send_joints([10.0, 20.0, 30.0], degrees=True)
        p.wait_device(0.1)
        p.set_ack(True)
    elif mode == "stream":                   # raw-count rows at 10 Hz with reads in between
        p.stream(10)
        for _ in range(5):
            p.wait_device(0.2)
            p.read_attitude()
        p.stream(0)
    elif mode == "onboard":                  # protocol 2: the board points by itself
        p.point_onboard(0.3, math.radians(40))
        p.wait_device(1.0)
        p.onboard_status()
        p.leave_onboard()
    elif mode == "estimator":                # O1: the onboard quaternion filter
        p._write(b"O1\n")
        p.drain(0.05)
        p.wait_device(1.0)
        p.read_attitude()
        p.point_onboard(-0.5, math.radians(20))
        p.wait_device(0.5)
        p.read_attitude()
        p._write(b"O0\n")
        p.drain(0.05)
    elif mode == "heading":                  # issue 19: lever arm, gyrocompass HDT, both estimators
        p.set_lever_arm((0.5, -1.0, 15.0))
        p.select_heading("gyrocompass")
        p.twin.gyrocompass(10, 0.1)
        for est in (0, 1):
            p.select_estimator(est)
            p.point_onboard(0.3, math.radians(40))
            p.wait_device(1.0)
            p.read_attitude()
            p.leave_onboard()
        p.twin.gyrocompass(None)
        p.wait_device(1.2)                   # HDT_STALE
        p.read_attitude()
    elif mode == "faults":                   # the sensor-fault paths (E 7 on R, flags on F/Q)
        p.twin.fault("noack", True)
        p.wait_device(0.3)
        p.read_attitude()
        p.status()
        p.twin.fault("noack", False)
        p.wait_device(0.3)
        p.read_attitude()


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["host", "stream", "onboard", "estimator", "faults", "heading"])
def test_stack_high_water_mark_leaves_256_bytes(mode, record_property):
    with Prototype.open(port="emulated", lockstep=True, seed=22,
                        attitude=(0.2, -0.1, 0.4)) as p:
        tw = p.twin
        boot = tw.stack()                       # setup and the handshake
        assert boot["free"] >= STACK_MIN_FREE, boot
        tw.stack(reset=True)                    # from here: this mode only
        _exercise(p, mode)
        st = tw.stack()
        record_property("stack", st)
        print(f"stack at boot: used {boot['used']} B; {mode}: lowest SP 0x{st['sp_min']:03X}, used {st['used']} B, "
              f"free {st['free']} B above .bss end 0x{st['heap_start']:03X}")
        assert st["ramend"] == RAMEND
        assert st["used"] > 20                  # the measurement saw the calls and ISRs
        assert st["free"] >= STACK_MIN_FREE, st


def test_the_arduino_ide_build_fits_too():
    """The shipped sketch built as the Arduino IDE builds it: platform.txt's flags only (the
    size options the IDE cannot pass are in basecomp/size_opt.h; -mrelax is make's alone), the
    same flash and SRAM budget. Reference: the IDE's own platform.txt (Debian's arduino-core-avr)
    and avr-size of the ELF."""
    platform = re.search(r"^ARDUINO\s*\?=\s*(\S+)", (FIRMWARE / "Makefile").read_text(), re.M)
    assert platform, "firmware/Makefile has no ARDUINO ?= path"
    flags = (Path(platform.group(1)) / "platform.txt").read_text()
    elf_flags = re.search(r"^compiler\.c\.elf\.flags=(.*)$", flags, re.M).group(1)
    assert "-mrelax" not in elf_flags and "gcse" not in flags  # the IDE passes neither
    run = subprocess.run(["make", "-s", "-C", str(FIRMWARE), "ide-size"], capture_output=True,
                         text=True, timeout=600)
    assert run.returncode == 0, f"make -C firmware ide-size failed:\n{run.stdout}\n{run.stderr}"
    sizes = subprocess.run(["avr-size", "-A", str(FIRMWARE / "build-ide" / "basecomp.elf")],
                           capture_output=True, text=True, check=True).stdout
    sec = {l.split()[0]: int(l.split()[1]) for l in sizes.splitlines() if l.startswith(".")}
    assert sec[".text"] + sec[".data"] <= _makefile_value("FLASH_MAX")
    assert sec[".data"] + sec[".bss"] <= _makefile_value("SRAM_MAX")
