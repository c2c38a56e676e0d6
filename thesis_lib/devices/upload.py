"""Flash the firmware onto the board through its bootloader with avrdude (``make upload``).

``make upload [PORT=...] [VARIANT=...]`` builds ``firmware/build/basecomp.hex`` and runs this
module's command line, which runs::

    avrdude -c arduino -p m328p -P <port> -b 115200 -U flash:w:firmware/build/basecomp.hex:i

Without a port it flashes the one attached ATmega328P board
(:func:`thesis_lib.devices.ports.find_board`: none, several, or an UNO R4 are errors that say
what is attached); a port given by name is used as given (a pty of the emulated UNO with
optiboot included, ``python -m thesis_lib.twin --bootloader``). The errors name the fix:
avrdude missing (``make sysdeps``), permission denied (the ``dialout`` group), a bootloader
that does not answer (wrong board or variant, or another program holding the port), an image
larger than the flash beside the bootloader.

``VARIANT`` is the board's bootloader: ``uno`` (optiboot at 115 200 baud: the UNO R3, its
clones, a Nano with the new bootloader; the default) or ``nano-old`` (ATmegaBOOT at 57 600
baud: Nano clones sold with the old bootloader).

Firmware: `basecomp.ino`
"""
from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Sequence

from thesis_lib.devices.ports import (check_port, describe, find_board,
                                      is_permission_error, permission_error)
from thesis_lib.devices.protocol import NoDeviceError
from thesis_lib.paths import FIRMWARE

__all__ = ["DEFAULT_HEX", "VARIANTS", "APP_FLASH_MAX", "UploadError", "UploadResult",
           "avrdude_command", "hex_extent", "upload", "main"]

DEFAULT_HEX: Path = FIRMWARE / "build" / "basecomp.hex"
"""The image ``make -C firmware`` builds."""
VARIANTS: dict[str, int] = {"uno": 115200, "nano-old": 57600}
"""Bootloader variant → its baud rate (``avrdude -b``)."""
APP_FLASH_MAX = 32256
"""Bytes of the ATmega328P's 32 KiB flash below optiboot (which occupies 0x7E00–0x7FFF)."""


class UploadError(NoDeviceError):
    """avrdude failed (the message says why and what to do) or the image does not fit."""


@dataclass
class UploadResult:
    """What an upload did."""

    port: str
    hex: Path
    bytes_written: int
    """Bytes avrdude wrote and verified (its ``N bytes of flash verified``)."""
    command: list[str]
    output: str


def avrdude_command(port: str, hexfile: str | Path = DEFAULT_HEX, variant: str = "uno",
                    avrdude: str = "avrdude", attempts: int | None = None) -> list[str]:
    """The avrdude command line that flashes ``hexfile`` through the bootloader on ``port``
    (``attempts``: STK500 sync attempts, ``-x attempts=N``; avrdude's default is 10)."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown VARIANT {variant!r}: one of {', '.join(VARIANTS)}")
    extra = [] if attempts is None else ["-x", f"attempts={int(attempts)}"]
    return [avrdude, "-c", "arduino", "-p", "m328p", "-P", str(port), "-b",
            str(VARIANTS[variant]), *extra, "-U", f"flash:w:{hexfile}:i"]


def hex_extent(path: str | Path) -> int:
    """One past the highest flash address an Intel HEX file writes (bytes).

    Raises
    ------
    UploadError
        The file is missing or a line is not Intel HEX (the message names file and line).
    """
    p = Path(path)
    try:
        lines = p.read_text().splitlines()
    except OSError as exc:
        raise UploadError(f"firmware image {p} not readable ({exc}); build it with "
                          "`make -C firmware`") from None
    base, top = 0, 0
    for i, line in enumerate(lines, 1):
        line = line.strip()
        if not line:
            continue
        if not re.fullmatch(r":([0-9A-Fa-f]{2})+", line):
            raise UploadError(f"{p}:{i}: not an Intel HEX record: {line[:40]!r}")
        raw = bytes.fromhex(line[1:])
        n, addr, rtype = raw[0], int.from_bytes(raw[1:3], "big"), raw[3]
        if len(raw) != n + 5 or sum(raw) & 0xFF:
            raise UploadError(f"{p}:{i}: bad length or checksum in Intel HEX record")
        if rtype == 0:
            top = max(top, base + addr + n)
        elif rtype == 2:
            base = int.from_bytes(raw[4:6], "big") << 4
        elif rtype == 4:
            base = int.from_bytes(raw[4:6], "big") << 16
        elif rtype == 1:
            break
    return top


_HINTS = (
    (re.compile(r"not in sync|not responding|programmer is not responding|protocol error",
                re.I),
     "the bootloader did not answer on {port}: is it an UNO (or VARIANT=nano-old for a Nano "
     "with the old bootloader)? Close any other program that has the port open (a serial "
     "monitor, a notebook's Prototype), then try again; press the board's reset button just "
     "before the upload if its auto-reset is broken"),
    (re.compile(r"can't open device|cannot open port|No such file", re.I),
     "cannot open {port}: unplugged, or the wrong name (`python -m thesis_lib.prototype "
     "--list` shows the ports)"),
    (re.compile(r"Expected signature|signature.*mismatch", re.I),
     "the chip on {port} is not an ATmega328P (see the signature above)"),
)


def _run_echoing(cmd: list[str], timeout: float, **_) -> subprocess.CompletedProcess:
    """``subprocess.run`` that also copies the output to stderr as it comes (progress bars)."""
    import time

    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    out, end = bytearray(), time.monotonic() + timeout
    while True:
        chunk = p.stdout.read1(256) if hasattr(p.stdout, "read1") else p.stdout.read(1)
        if not chunk:
            break
        out += chunk
        sys.stderr.write(chunk.decode("utf-8", "replace"))
        sys.stderr.flush()
        if time.monotonic() > end:
            p.kill()
            raise subprocess.TimeoutExpired(cmd, timeout)
    rc = p.wait()
    return subprocess.CompletedProcess(cmd, rc, "", out.decode("utf-8", "replace"))


def upload(port: str | None = None, hexfile: str | Path = DEFAULT_HEX, *, variant: str = "uno",
           avrdude: str = "avrdude", ports: Iterable | None = None,
           run: Callable[..., subprocess.CompletedProcess] = subprocess.run,
           timeout: float = 120.0, attempts: int | None = None,
           echo: bool = False) -> UploadResult:
    """Flash ``hexfile`` onto the board on ``port`` (default: the one attached board).

    Parameters
    ----------
    port : str, optional
        Serial port; ``None`` finds the board (:func:`thesis_lib.devices.ports.find_board`).
    hexfile : path
        Intel HEX image (default ``firmware/build/basecomp.hex``).
    variant : {"uno", "nano-old"}
        Bootloader variant (:data:`VARIANTS`).
    ports : iterable, optional
        ``serial.tools.list_ports`` entries to choose from (default: the attached ones).
    run : callable
        Runs the avrdude command (``subprocess.run``'s signature).
    attempts : int, optional
        STK500 sync attempts before avrdude gives up (default avrdude's 10).
    echo : bool
        Also show avrdude's output (its progress bars) on stderr while it runs.

    Raises
    ------
    BoardNotFoundError, SeveralBoardsError, WrongBoardError, PortPermissionError
        From finding or checking the port.
    UploadError
        avrdude missing or failed, or an image larger than :data:`APP_FLASH_MAX`.
    """
    if variant not in VARIANTS:
        raise UploadError(f"unknown VARIANT {variant!r}: one of {', '.join(VARIANTS)}")
    hexfile = Path(hexfile)
    top = hex_extent(hexfile)
    if top > APP_FLASH_MAX:
        raise UploadError(f"{hexfile} writes up to byte {top}, beyond the {APP_FLASH_MAX} B of "
                          "flash below the bootloader: it would overwrite optiboot")
    if port is None:
        port = check_port(find_board(ports), ports, must_exist=False)
    else:
        port = check_port(port, ports)
    exe = shutil.which(avrdude) if run is subprocess.run else avrdude
    if exe is None:
        raise UploadError(f"{avrdude!r} not found: install it with `make sysdeps` "
                          "(tools/ensure_system_deps.sh; Debian package avrdude)")
    cmd = avrdude_command(port, hexfile, variant, exe, attempts)
    if echo and run is subprocess.run:
        run = _run_echoing
    try:
        r = run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise UploadError(f"avrdude did not finish within {timeout:g} s on {port}") from None
    out = (r.stdout or "") + (r.stderr or "")
    if r.returncode != 0:
        if is_permission_error(OSError(out)):
            raise permission_error(port, "avrdude") from None
        hint = next((h.format(port=port) for rx, h in _HINTS if rx.search(out)),
                    "see avrdude's output above")
        tail = "\n".join(out.strip().splitlines()[-12:])
        raise UploadError(f"avrdude failed (exit {r.returncode}) on {port}:\n{tail}\n{hint}")
    m = re.search(r"(\d+) bytes of flash verified", out)
    if m is None:
        raise UploadError(f"avrdude exited 0 but reported no verified flash on {port}:\n"
                          + "\n".join(out.strip().splitlines()[-8:]))
    return UploadResult(port, hexfile, int(m.group(1)), cmd, out)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m thesis_lib.devices.upload`` (``make upload``, console script
    ``thesis-upload``): flash the firmware, print what happened."""
    ap = argparse.ArgumentParser(
        prog="python -m thesis_lib.devices.upload",
        description="Flash firmware/build/basecomp.hex onto an Arduino UNO (ATmega328P) "
                    "through its bootloader with avrdude.")
    ap.add_argument("--port", default=None, help="serial port (default: find the one attached "
                    "UNO); a pty of the emulated UNO works too")
    ap.add_argument("--variant", default="uno", choices=sorted(VARIANTS),
                    help="bootloader: uno (optiboot, 115200; default) or nano-old (57600)")
    ap.add_argument("--hex", default=str(DEFAULT_HEX), help="Intel HEX image to flash")
    ap.add_argument("--list", action="store_true", help="list the serial ports and exit")
    a = ap.parse_args(argv)
    if a.list:
        print(describe())
        return 0
    try:
        res = upload(a.port or None, a.hex, variant=a.variant, echo=True)
    except (NoDeviceError, ValueError) as exc:
        print(f"upload: {exc}", file=sys.stderr)
        return 1
    print(f"upload: wrote and verified {res.bytes_written} bytes of {res.hex.name} on "
          f"{res.port} ({' '.join(res.command)})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
