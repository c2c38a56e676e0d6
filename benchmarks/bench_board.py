"""A real board's budget (issue 22): flash beside optiboot, static SRAM, the stack's free bytes
and the time of a `make upload` through optiboot — on the emulated UNO.

Flash and SRAM from ``make -C firmware`` (avr-size); the stack from the lowest SP the emulated
MCU reached (``Twin.stack()``, lockstep) in host mode (F, R, Q, acknowledged U) and in onboard
mode (T); the upload is avrdude through Debian's optiboot on the emulated board's pty
(``Twin(bootloader=True, flash_empty=True, realtime=True)``: real time, so the seconds are a
real UNO's order of magnitude at 115 200 baud, a loaded machine only making them longer).
"""
from __future__ import annotations

import math
import re
import subprocess
import time

from thesis_lib.devices import twin
from thesis_lib.devices.prototype import Prototype
from thesis_lib.devices.twin import STACK_MIN_FREE, Twin
from thesis_lib.devices.upload import APP_FLASH_MAX, upload
from thesis_lib.paths import FIRMWARE

SRAM_MAX = 1536


def _size() -> tuple[int, int]:
    out = subprocess.run(["make", "-s", "-C", str(FIRMWARE)], capture_output=True, text=True,
                         check=True).stdout
    m = re.search(r"flash (\d+) / \d+ B .*static SRAM (\d+) / \d+ B", out)
    return int(m.group(1)), int(m.group(2))


def _stack(mode: str) -> dict:
    with Prototype.open(port="emulated", lockstep=True, seed=22) as p:
        if mode == "host":
            for _ in range(5):
                p.read_attitude()
                p.read_thesis()
                p.status()
            for d in (-80.0, 0.0, 45.0, 95.0):
                p.send_joints([d, -d / 2, d / 3], degrees=True)
        else:
            p.point_onboard(0.3, math.radians(40))
            p.wait_device(1.0)
            p.onboard_status()
        return p.twin.stack()


def run() -> list[dict]:
    twin.build()
    flash, sram = _size()
    rows = [{"metric": "firmware flash", "value": flash, "unit": "B",
             "target": f"<= {APP_FLASH_MAX}", "pass": flash <= APP_FLASH_MAX,
             "note": "the UNO's 32 KB minus optiboot (0x7E00)"},
            {"metric": "firmware static SRAM", "value": sram, "unit": "B",
             "target": f"<= {SRAM_MAX}", "pass": sram <= SRAM_MAX, "note": ".data + .bss of 2048"}]
    for mode in ("host", "onboard"):
        st = _stack(mode)
        rows.append({"metric": f"stack free, {mode} mode", "value": st["free"], "unit": "B",
                     "target": f">= {STACK_MIN_FREE}", "pass": st["free"] >= STACK_MIN_FREE,
                     "note": f"lowest SP 0x{st['sp_min']:03X}, {st['used']} B used since boot"})
    with Twin(bootloader=True, flash_empty=True, realtime=True) as tw:
        t0, e0 = time.perf_counter(), tw.time()
        res = upload(tw.port)
        wall, emu = time.perf_counter() - t0, tw.time() - e0
    rows.append({"metric": "upload through optiboot (avrdude write + verify)", "value": wall,
                 "unit": "s (wall)", "target": "", "pass": None,
                 "note": f"{res.bytes_written} B at 115200 baud; {emu:.1f} s emulated"})
    return rows
