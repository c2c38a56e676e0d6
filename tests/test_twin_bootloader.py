"""The emulated UNO's bootloader (``firmware/twin/boot.c``): optiboot in flash, resets through
it as a real UNO's DTR does, and avrdude's verdicts against it (slow).

References: what a real UNO does (PROTOCOL.md boot sequence after a reset; optiboot's rule:
only an external reset stays in the bootloader), avrdude's own messages.
"""
from __future__ import annotations

import subprocess
import sys

import pytest

from thesis_lib.devices.prototype import NoReplyError, Prototype
from thesis_lib.devices.twin import Twin
from thesis_lib.devices.upload import UploadError, upload
from thesis_lib.paths import ROOT

pytestmark = pytest.mark.slow


def test_cli_prints_the_pty_of_the_bootloader_board():
    r = subprocess.run([sys.executable, "-m", "thesis_lib.twin", "--bootloader",
                        "--flash-empty", "--fast", "--duration", "0.5"], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "serial port: /dev/pts/" in r.stdout
    assert "make upload PORT=/dev/pts/" in r.stdout and "application erased" in r.stdout


def test_a_kept_application_boots_through_optiboot():
    with Twin(bootloader=True) as tw:
        with Prototype.open(port=tw.port, timeout=15.0, boot_timeout=30.0) as p:
            assert p.identity["name"] == "basecomp"
            b = tw.boot()
        assert b["dtr_resets"] >= 1 and b["app_starts"] >= 1 and b["wdt_fixes"] >= 1
        assert b["flash_is_elf"] == 1 and b["fast_idle"] == 1
        # optiboot waited for avrdude (its 1 s watchdog) before the firmware's "a"
        starts = [float(e.split("t=")[1].split()[0]) for _, e in tw.events
                  if e.startswith("appstart")]
        resets = [float(e.split("t=")[1].split()[0]) for _, e in tw.events
                  if e.startswith("reset")]
        assert 0.9 < starts[0] - resets[0] < 2.0


def test_erased_flash_runs_nothing_until_flashed():
    with Twin(bootloader=True, flash_empty=True) as tw:
        with pytest.raises(NoReplyError):
            Prototype.open(port=tw.port, timeout=1.0, boot_timeout=2.5)
        tw.wait_for(lambda: any(e.startswith("noapp") for _, e in list(tw.events)), 30.0,
                    "optiboot to give up on the erased application")
        assert tw.boot()["app_empty"] == 1


def test_avrdude_against_a_board_without_bootloader_says_so():
    """The plain twin starts the firmware at once (no optiboot): avrdude gets no STK500 sync."""
    with Twin() as tw:
        with pytest.raises(UploadError, match="bootloader did not answer"):
            upload(tw.port, timeout=90.0, attempts=1)
