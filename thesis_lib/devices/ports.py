"""Find the real board: which attached serial port is an ATmega328P UNO that can run the firmware.

The firmware (``firmware/basecomp``) runs on an ATmega328P: the Arduino UNO R3 and its clones.
A board is recognised by the USB IDs of its serial bridge, as ``serial.tools.list_ports``
reports them (``vid:pid``, hexadecimal)::

    2341:0043  Arduino UNO R3 (ATmega16U2 bridge)       2341:0001  Arduino UNO (older)
    2A03:0043  Arduino UNO R3 (arduino.org)             1A86:7523  CH340 clone (UNO, Nano)
    0403:6001  FTDI FT232R clone (Duemilanove, Nano)

An UNO R4 (``2341:1002`` Minima, ``2341:0069`` WiFi) is a Renesas RA4M1 (ARM Cortex-M4)
board: the AVR firmware cannot run there, and :func:`find_board` and :func:`check_port` say
so instead of flashing it. Opening a port needs read/write permission on it; on Debian and
Ubuntu that is membership of the ``dialout`` group (:data:`DIALOUT_HINT`).

Used by :mod:`thesis_lib.devices.upload` (``make upload``) and by
:meth:`thesis_lib.devices.prototype.Prototype.open` without a port; ``python -m
thesis_lib.prototype --list`` prints :func:`describe` of what is attached.

Firmware: `basecomp.ino`
"""
from __future__ import annotations

import errno
import os
import stat
from dataclasses import dataclass
from typing import Iterable, Sequence

from thesis_lib.devices.protocol import NoDeviceError

__all__ = ["UNO_IDS", "NOT_AVR_IDS", "DIALOUT_HINT", "Board", "BoardNotFoundError",
           "SeveralBoardsError", "WrongBoardError", "PortPermissionError", "list_ports",
           "boards", "find_board", "check_port", "describe", "permission_error",
           "is_permission_error"]

UNO_IDS: dict[tuple[int, int], str] = {
    (0x2341, 0x0043): "Arduino UNO R3",
    (0x2341, 0x0001): "Arduino UNO (older bridge)",
    (0x2A03, 0x0043): "Arduino UNO R3 (arduino.org)",
    (0x1A86, 0x7523): "CH340 serial bridge (UNO/Nano clone)",
    (0x0403, 0x6001): "FTDI FT232R serial bridge (UNO/Nano clone)",
}
"""USB ``(vid, pid)`` of the serial bridges of ATmega328P boards that run the firmware."""

NOT_AVR_IDS: dict[tuple[int, int], str] = {
    (0x2341, 0x1002): "Arduino UNO R4 Minima (Renesas RA4M1, ARM)",
    (0x2341, 0x0069): "Arduino UNO R4 WiFi (Renesas RA4M1, ARM)",
}
"""USB IDs of boards that look like an UNO but are not an ATmega328P: the firmware cannot run."""

DIALOUT_HINT = ("add yourself to the 'dialout' group: `sudo usermod -aG dialout $USER`, then "
                "log out and in again (or reboot) so that the new group applies")
"""What fixes "permission denied" on a serial port on Debian/Ubuntu."""


class BoardNotFoundError(NoDeviceError):
    """No attached serial port is an ATmega328P UNO (or compatible)."""


class SeveralBoardsError(NoDeviceError):
    """More than one UNO-compatible board is attached: the port must be named."""


class WrongBoardError(NoDeviceError):
    """The board on the port is not an ATmega328P (e.g. an UNO R4): the firmware cannot run."""


class PortPermissionError(NoDeviceError, PermissionError):
    """The port exists but this user may not open it (not in the ``dialout`` group)."""


@dataclass(frozen=True)
class Board:
    """One attached serial port, classified by its USB IDs."""

    device: str
    """Port name (``/dev/ttyACM0``, ``COM3``)."""
    vid: int | None
    pid: int | None
    description: str
    """What the operating system calls it."""
    kind: str
    """``"uno"`` (an ATmega328P board: :data:`UNO_IDS`), ``"not-avr"`` (:data:`NOT_AVR_IDS`)
    or ``"unknown"`` (any other serial port)."""
    serial_number: str | None = None

    @property
    def usb_id(self) -> str:
        """``"2341:0043"`` (or ``"-"`` for a port without USB IDs)."""
        if self.vid is None or self.pid is None:
            return "-"
        return f"{self.vid:04X}:{self.pid:04X}"

    @property
    def name(self) -> str:
        """The board's name from its USB IDs, else the system's description."""
        key = (self.vid, self.pid)
        return UNO_IDS.get(key) or NOT_AVR_IDS.get(key) or self.description or "serial port"

    def line(self) -> str:
        """One line for a listing: port, USB ID, name, verdict."""
        verdict = {"uno": "runs the firmware",
                   "not-avr": "NOT an ATmega328P: cannot run this firmware",
                   "unknown": "unknown board"}[self.kind]
        sn = f" serial {self.serial_number}" if self.serial_number else ""
        return f"{self.device}  {self.usb_id}  {self.name}{sn}  [{verdict}]"


def _kind(vid: int | None, pid: int | None) -> str:
    if (vid, pid) in UNO_IDS:
        return "uno"
    if (vid, pid) in NOT_AVR_IDS:
        return "not-avr"
    return "unknown"


def list_ports() -> list:
    """``serial.tools.list_ports.comports()``: the serial ports the system sees now."""
    from serial.tools import list_ports as lp

    return list(lp.comports())


def boards(ports: Iterable | None = None) -> list[Board]:
    """Every serial port (``ports``: entries with ``device``, ``vid``, ``pid``, ``description``
    as ``serial.tools.list_ports`` gives them; default: the attached ones), classified."""
    out = []
    for p in (list_ports() if ports is None else ports):
        vid, pid = getattr(p, "vid", None), getattr(p, "pid", None)
        out.append(Board(str(p.device), vid, pid, str(getattr(p, "description", "") or ""),
                         _kind(vid, pid), getattr(p, "serial_number", None)))
    return sorted(out, key=lambda b: b.device)


def describe(ports: Iterable | None = None) -> str:
    """A listing of the attached serial ports and what each is (``--list``)."""
    bs = boards(ports)
    if not bs:
        return "no serial ports found (is the board plugged in? try another USB cable: some carry power only)"
    return "\n".join(b.line() for b in bs)


def find_board(ports: Iterable | None = None) -> str:
    """The port of the one attached ATmega328P board.

    Raises
    ------
    BoardNotFoundError
        No UNO-compatible board (the message lists what is attached; an UNO R4 is named as
        the wrong board).
    SeveralBoardsError
        More than one: the message lists them; name one with ``port=`` / ``PORT=``.
    """
    bs = boards(ports)
    unos = [b for b in bs if b.kind == "uno"]
    if len(unos) == 1:
        return unos[0].device
    if len(unos) > 1:
        raise SeveralBoardsError(
            f"{len(unos)} UNO-compatible boards attached; name one (Prototype.open(port=...), "
            "`make upload PORT=...`):\n" + "\n".join("  " + b.line() for b in unos))
    wrong = [b for b in bs if b.kind == "not-avr"]
    if wrong:
        raise WrongBoardError(
            "no ATmega328P board attached; found " + "; ".join(
                f"{b.device} ({b.usb_id}, {b.name})" for b in wrong)
            + ": an UNO R4 is an ARM board, this firmware needs an UNO R3 or a compatible "
            "ATmega328P board")
    seen = ("; attached serial ports:\n" + "\n".join("  " + b.line() for b in bs)) if bs else (
        "; no serial ports at all (plugged in? a power-only USB cable?)")
    raise BoardNotFoundError(
        "no Arduino UNO (ATmega328P) found by its USB IDs (" + ", ".join(
            f"{v:04X}:{p:04X}" for v, p in UNO_IDS) + ")" + seen
        + "\nname the port if it is a board with another serial bridge")


def permission_error(port: str, detail: str = "") -> PortPermissionError:
    """The error for a port this user may not open, with the ``dialout`` fix."""
    extra = f" ({detail})" if detail else ""
    return PortPermissionError(f"permission denied opening {port!r}{extra}; {DIALOUT_HINT}")


def check_port(port: str, ports: Iterable | None = None, *, access=os.access,
               must_exist: bool = True) -> str:
    """Check a port given by name before it is opened; returns it.

    A port that :func:`boards` knows as an UNO R4 raises :class:`WrongBoardError`; a device
    file without read/write permission raises :class:`PortPermissionError` (with the
    ``dialout`` fix); a missing one :class:`BoardNotFoundError` (unless ``must_exist`` is
    false: a port just listed by the system). Other ports (a pty, a board with an unknown
    bridge) pass: the bootloader or the handshake tells next.
    """
    for b in boards(ports if ports is not None else _safe_list()):
        if b.kind == "not-avr" and _same(b.device, port):
            raise WrongBoardError(f"{port} is an {b.name} ({b.usb_id}): this firmware needs an "
                                  "ATmega328P board (UNO R3 or a compatible clone)")
    if port.startswith("/dev/") or os.path.isabs(port):
        if not os.path.exists(port):
            if not must_exist:
                return port
            raise BoardNotFoundError(f"serial port {port!r} does not exist (unplugged? "
                                     "`python -m thesis_lib.prototype --list` shows the ports)")
        if not access(port, os.R_OK | os.W_OK):
            try:
                grp = _group_of(port)
            except OSError:
                grp = ""
            raise permission_error(port, f"owned by group {grp!r}" if grp else "")
    return port


def is_permission_error(exc: BaseException) -> bool:
    """True when ``exc`` (an ``OSError`` or pyserial's ``SerialException``) is EACCES/EPERM."""
    if getattr(exc, "errno", None) in (errno.EACCES, errno.EPERM):
        return True
    text = str(exc)
    return "Permission denied" in text or "[Errno 13]" in text


def _safe_list() -> Sequence:
    try:
        return list_ports()
    except Exception:       # no pyserial backend for this platform: name-based checks only
        return []


def _same(a: str, b: str) -> bool:
    try:
        return os.path.realpath(a) == os.path.realpath(b)
    except OSError:
        return a == b


def _group_of(path: str) -> str:
    import grp

    st = os.stat(path)
    if not stat.S_ISCHR(st.st_mode):
        return ""
    try:
        return grp.getgrgid(st.st_gid).gr_name
    except KeyError:
        return str(st.st_gid)
