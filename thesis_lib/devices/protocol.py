"""The wire protocol of the firmware (``firmware/PROTOCOL.md``, versions 1 to 3) as pure Python.

The replies of ``firmware/basecomp/protocol.cpp`` parsed into values — :class:`Attitude` (the
``F`` and ``R`` replies), :class:`Status` (``Q``), :class:`JointAck` (the ``U``
acknowledgement), the fault flags (:data:`FLAGS`) —, the v3 framing (:func:`checksum`,
:func:`frame`, :func:`unframe`), the acknowledgement the firmware must give to a ``U`` line
(:func:`expected_ack`), and the errors a driver raises. Every function here is pure (text in,
values out; no port), so it is tested without a device; the driver that speaks it over serial is
:class:`thesis_lib.devices.prototype.Prototype` (which re-exports these names).

Firmware: `protocol.cpp`, `format.cpp`, `health.cpp`
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation

__all__ = ["parse_calibration_field", "format_number", "PROTOCOL_VERSION", "SUPPORTED_PROTOCOLS", "CHECKSUM_PROTOCOL", "FLAGS", "POINT_FLAGS",
           "OnboardStatus", "BANNER", "flag_names", "PrototypeError",
           "NoDeviceError", "NoReplyError", "WrongFirmwareError", "GarbledReplyError",
           "DeviceError", "AckMismatchError", "Attitude", "Status", "JointAck",
           "checksum", "frame", "unframe", "expected_ack", "is_row", "parse_error",
           "parse_attitude", "parse_thesis_read", "parse_identity", "parse_status",
           "parse_joint_ack", "parse_target", "parse_onboard_status", "parse_echo",
           "hdt_sentence", "parse_hdt", "HEADING_SOURCES", "HDT_TIMEOUT_S"]

PROTOCOL_VERSION = 3
"""The newest protocol the driver speaks; version 2 adds the onboard pointing mode (T, P),
version 3 the framing (``*hh`` checksums, lost bytes discard a line), the longer ``Q`` (the
receive and I2C bus counters), the magnetometer in ``I`` (``mag=``) and the calibration ``K``."""
SUPPORTED_PROTOCOLS = (1, 2, 3)
"""Protocols the driver accepts (a board with protocol 1 firmware has no onboard mode)."""
CHECKSUM_PROTOCOL = 3
"""From this protocol on the driver sends every command line with a ``*hh`` checksum."""
FLAGS = {1: "MPU_NACK", 2: "MPU_FROZEN", 4: "MPU_ID", 8: "HMC_NACK", 16: "HMC_FROZEN",
         32: "HMC_OVERFLOW", 64: "HMC_ID", 128: "OVERRUN", 256: "SATURATED",
         512: "CAL_DEFAULT", 1024: "HDT_STALE", 2048: "BUS_STUCK"}
"""Fault flag bits of the ``F`` and ``Q`` replies (``firmware/PROTOCOL.md``)."""
POINT_FLAGS = {1: "UNREACHABLE", 2: "HOLD", 4: "EEPROM_BAD", 8: "RESTORED", 16: "EEPROM_BUSY"}
"""Onboard pointing flag bits of the ``P`` reply (protocol 2, ``firmware/PROTOCOL.md``)."""
BANNER = ("Initializing I2C devices...",)
HEADING_SOURCES = {"magnetometer": 0, "gyrocompass": 1}
"""(v3) ``H<n>``: the heading source the firmware's estimators use (PROTOCOL.md "Heading")."""
HDT_TIMEOUT_S = 1.0
"""(v3) ``HDT_STALE`` is set when no valid HDT came for this long with ``H1``
(``firmware/basecomp/nmea_hdt.h``, ``HDT_TIMEOUT_MS``)."""
"""The first line the firmware prints after a reset (the I2Cdev library's banner)."""


class PrototypeError(RuntimeError):
    """Base class of the driver's errors."""


class NoDeviceError(PrototypeError):
    """The serial port cannot be opened (nothing attached, wrong name, no permission)."""


class NoReplyError(PrototypeError, TimeoutError):
    """The device sent nothing, or not the expected reply, within the timeout."""


class WrongFirmwareError(PrototypeError):
    """Something answers on the port, but it is not basecomp protocol 1 or 2."""


class GarbledReplyError(PrototypeError):
    """Bytes that are not a line of the protocol (noise, wrong baud rate, a broken reply)."""


class DeviceError(PrototypeError):
    """The firmware answered ``E <code> <cmd> <name>``."""

    def __init__(self, code: int, cmd: str, name: str, sent: str):
        self.code, self.cmd, self.name, self.sent = code, cmd, name, sent
        super().__init__(f"firmware error E {code} {cmd} {name} in reply to {sent!r}")


class AckMismatchError(PrototypeError):
    """(v3 driver) An acknowledgement does not match the command that was sent: the link
    changed a command or a reply, so the servos may not be where the host thinks."""


def flag_names(flags: int) -> list[str]:
    """Names of the bits set in a flag mask, e.g. ``[\"HMC_OVERFLOW\"]``."""
    return [n for b, n in FLAGS.items() if flags & b]


@dataclass(frozen=True)
class Attitude:
    """Filtered base attitude reported by the firmware (``F`` or ``R``)."""

    roll: float
    pitch: float
    yaw: float
    """Radians (Kalman filter outputs)."""
    t_us: int | None
    """Firmware ``micros()`` of the sensor read (``F`` only)."""
    flags: int
    """Fault flags (``F`` only; 0 for ``R``)."""
    host_time: float
    """``time.monotonic()`` when the reply arrived."""

    @property
    def base(self) -> tuple[float, float, float]:
        """``(roll, pitch, yaw)``: the base argument of :mod:`thesis_lib.arm.kinematics`/``ik``."""
        return (self.roll, self.pitch, self.yaw)

    @property
    def faults(self) -> list[str]:
        return flag_names(self.flags)


@dataclass(frozen=True)
class Status:
    """The ``Q`` reply."""

    flags: int
    latched: int
    loops: int
    overruns: int
    dt_us: int
    dropped: int
    clamps: int
    rx_lost: int | None = None
    """Protocol 3: received bytes the firmware lost (issue 18's framing); None before."""
    i2c_timeouts: int | None = None
    """Protocol 3: I2C bus steps that timed out (25 ms) since boot; None before."""
    i2c_nacks: int | None = None
    """Protocol 3: I2C transactions not acknowledged (no timeout) since boot; None before."""
    bus_clears: int | None = None
    """Protocol 3: I2C bus clears that found SDA held low since boot; None before."""

    @property
    def faults(self) -> list[str]:
        return flag_names(self.flags)

    @property
    def latched_faults(self) -> list[str]:
        return flag_names(self.latched)


@dataclass(frozen=True)
class JointAck:
    """The ``U`` acknowledgement (``V1`` mode): applied integer joint angles and clamp mask."""

    applied_deg: tuple[int, int, int]
    clamped: int

    @property
    def clamped_joints(self) -> list[int]:
        """Joints (1–3) whose value was clamped to ±90°."""
        return [j + 1 for j in range(3) if self.clamped >> j & 1]


@dataclass(frozen=True)
class OnboardStatus:
    """The ``P`` reply (protocol 2): the onboard pointing mode's state."""

    onboard: bool
    """The board points by itself (after ``T``; a ``U`` ends it)."""
    target: tuple[float, float]
    """(yaw_e, elevation), rad, Table 6 convention (kept after a ``U``)."""
    flags: int
    """:data:`POINT_FLAGS` bits."""
    theta: tuple[float, float, float]
    """Joints of the last onboard solve, rad (before any: the ones it starts from)."""
    solves: int
    """IK solves since reset."""
    host_time: float
    """``time.monotonic()`` when the reply arrived."""

    @property
    def flag_names(self) -> list[str]:
        """Names of the pointing flags set, e.g. ``["HOLD"]``."""
        return [n for b, n in POINT_FLAGS.items() if self.flags & b]


# ============================================================================ framing (v3)
_SUM_RE = re.compile(r"^(.*)\*([0-9A-Fa-f]{2})$")


def checksum(text: str) -> str:
    """The NMEA-style checksum of ``text``: XOR of its bytes as two upper-case hex digits.

    For a command line ``text`` is the line from its letter up to (without) the ``*``; for a
    reply, the reply up to the ``*`` (``firmware/PROTOCOL.md`` "Framing").
    """
    x = 0
    for b in text.encode("ascii"):
        x ^= b
    return f"{x:02X}"


def frame(line: str, with_checksum: bool) -> bytes:
    """The bytes that send the command ``line`` (letter and arguments, no EOL): ``line*hh\n``
    with a checksum, ``line\n`` without."""
    if any(c in line for c in "*\r\n"):
        raise ValueError(f"frame: a command line has no '*', CR or LF: {line!r}")
    return ((line + "*" + checksum(line)) if with_checksum else line).encode("ascii") + b"\n"


def unframe(line: str) -> tuple[str, bool]:
    """Split a reply line into its text and whether it carried a checksum.

    Raises
    ------
    GarbledReplyError
        The line ends in ``*hh`` that does not match its text (a reply damaged on the link).
    """
    m = _SUM_RE.match(line)
    if m is None:
        return line, False
    body, hh = m.group(1), m.group(2)
    if checksum(body) != hh.upper():
        raise GarbledReplyError(f"reply {line!r} fails its checksum (expected *{checksum(body)})")
    return body, True


def expected_ack(line: str) -> JointAck:
    """The acknowledgement the firmware gives in ``V1`` mode to the ``U`` command ``line``
    (e.g. ``"U10 -20.9 300"``, with or without ``*hh``): each number's integer part, exactly
    from its decimal digits (truncation toward zero), clamped to [−90, 90]; bit i of the mask
    set when joint i+1 was clamped (``firmware/PROTOCOL.md`` "U")."""
    body = line.split("*", 1)[0].strip()
    if not body.startswith("U"):
        raise ValueError(f"expected_ack: not a U command: {line!r}")
    tokens = [t for t in re.split(r"[ \t,]+", body[1:]) if t]
    if len(tokens) != 3:
        raise ValueError(f"expected_ack: a U needs three numbers, got {line!r}")
    applied, mask = [], 0
    for i, t in enumerate(tokens):
        try:
            v = int(Decimal(t))            # toward zero, exact
        except (InvalidOperation, ValueError):
            raise ValueError(f"expected_ack: {t!r} in {line!r} is not a number") from None
        c = max(-90, min(90, v))
        mask |= (c != v) << i
        applied.append(c)
    return JointAck((applied[0], applied[1], applied[2]), mask)


# ============================================================================ reply parsers
# Each takes one reply line (without CR LF and without its checksum: see unframe) and returns
# the value, or None when the line is not that reply.
_NUM = r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)"
_ROW_RE = re.compile(r"^-?[0-9]+(,-?[0-9]+){9,10}$")
_F_RE = re.compile(rf"^F ([0-9]+) ({_NUM}) ({_NUM}) ({_NUM}) ([0-9]+)$")
_R_RE = re.compile(rf"^({_NUM}) ({_NUM}) ({_NUM})$")
_I_RE = re.compile(r"^I (\S+) (\S+) proto=([0-9]+)(.*)$")
_Q_RE = re.compile(r"^Q((?: [0-9]+){7}|(?: [0-9]+){11})$")
_U_RE = re.compile(r"^U (-?[0-9]+) (-?[0-9]+) (-?[0-9]+) ([0-7])$")
_T_RE = re.compile(rf"^T ({_NUM}) ({_NUM})$")
_P_RE = re.compile(rf"^P ([01]) ({_NUM}) ({_NUM}) ([0-9]+) ({_NUM}) ({_NUM}) ({_NUM}) ([0-9]+)$")
_E_RE = re.compile(r"^E ([0-9]+) (\S) (\S+)$")
_K_RE = re.compile(rf"^K ([0-7]) ({_NUM}) ({_NUM}) ({_NUM})$")


def is_row(line: str) -> bool:
    """A stream row (``S``): ``t_us`` and nine counts, optionally ``mag_new`` (11th)."""
    return bool(_ROW_RE.match(line))


def parse_error(line: str) -> tuple[int, str, str] | None:
    """``E <code> <cmd> <name>`` → (code, cmd, name)."""
    m = _E_RE.match(line)
    return (int(m.group(1)), m.group(2), m.group(3)) if m else None


def parse_attitude(line: str, host_time: float) -> Attitude | None:
    """The ``F`` reply."""
    m = _F_RE.match(line)
    if m is None:
        return None
    return Attitude(float(m.group(2)), float(m.group(3)), float(m.group(4)), int(m.group(1)),
                    int(m.group(5)), host_time)


def parse_thesis_read(line: str, host_time: float) -> Attitude | None:
    """The thesis's ``R`` reply (three radians with 2 decimals)."""
    m = _R_RE.match(line)
    if m is None:
        return None
    return Attitude(float(m.group(1)), float(m.group(2)), float(m.group(3)), None, 0, host_time)


def parse_identity(line: str) -> dict[str, str] | None:
    """The ``I`` reply → ``{"name", "version", "proto", "line"}``."""
    m = _I_RE.match(line)
    if m is None:
        return None
    out = {"name": m.group(1), "version": m.group(2), "proto": m.group(3), "line": m.group(0)}
    for field_ in m.group(4).split():           # protocol 3: mag=<chip> and later key=value
        key, eq, value = field_.partition("=")
        if eq and key not in out:
            out[key] = value
    return out


def parse_calibration_field(line: str) -> tuple[int, tuple[float, float, float]] | None:
    """The ``K<field>`` reply (protocol 3) → ``(field, (a, b, c))``."""
    m = _K_RE.match(line)
    if m is None:
        return None
    return int(m.group(1)), (float(m.group(2)), float(m.group(3)), float(m.group(4)))


def format_number(v: float) -> str:
    """``v`` as a protocol number (at most 10 characters, no exponent), as many decimals as fit.

    Raises
    ------
    ValueError
        When ``v`` is not finite or does not fit (|v| ≥ 1e6).
    """
    v = float(v)
    if not math.isfinite(v) or abs(v) >= 1e6:
        raise ValueError(f"calibration value {v!r} cannot be sent (|v| < 1e6, finite)")
    for d in range(8, -1, -1):
        s = f"{v:.{d}f}"
        if len(s) <= 10:
            return s
    raise ValueError(f"calibration value {v!r} does not fit 10 characters")


def parse_status(line: str) -> Status | None:
    """The ``Q`` reply: seven fields (protocols 1, 2) or eleven (v3)."""
    m = _Q_RE.match(line)
    return Status(*(int(v) for v in m.group(1).split())) if m else None


def parse_joint_ack(line: str) -> JointAck | None:
    """The ``U`` acknowledgement (``V1`` mode)."""
    m = _U_RE.match(line)
    if m is None:
        return None
    return JointAck((int(m.group(1)), int(m.group(2)), int(m.group(3))), int(m.group(4)))


def parse_target(line: str) -> tuple[float, float] | None:
    """The ``T`` reply → the accepted (yaw_e, elevation), rad."""
    m = _T_RE.match(line)
    return (math.radians(float(m.group(1))), math.radians(float(m.group(2)))) if m else None


def parse_onboard_status(line: str, host_time: float) -> OnboardStatus | None:
    """The ``P`` reply (protocol 2)."""
    m = _P_RE.match(line)
    if m is None:
        return None
    g = m.groups()
    return OnboardStatus(g[0] == "1", (math.radians(float(g[1])), math.radians(float(g[2]))),
                         int(g[3]), tuple(math.radians(float(v)) for v in g[4:7]), int(g[7]),
                         host_time)


def parse_echo(letter: str, value: int):
    """A parser for the one-value replies ``V``, ``S``, ``O``: accepts exactly
    ``"<letter> <value>"`` (what the firmware answers to a command it executed)."""
    want = f"{letter} {value}"
    return lambda line: value if line == want else None


def hdt_sentence(heading_deg: float, talker: str = "HE") -> str:
    """An NMEA 0183 true-heading sentence ``$<talker>HDT,<deg>,T*hh`` (no line end), written
    with :mod:`pynmea2` (the maintained NMEA package): what a gyrocompass sends and the
    firmware accepts with ``H1`` (PROTOCOL.md "Heading").

    Parameters
    ----------
    heading_deg : float
        True heading, degrees clockwise from north; wrapped to [0, 360) and written with two
        decimals (the firmware keeps hundredths).
    talker : str
        Two-character talker id (``HE``: a north-seeking gyro).

    Raises
    ------
    ValueError
        If the heading is not finite or the talker is not two characters.
    """
    import pynmea2

    if not math.isfinite(heading_deg):
        raise ValueError(f"hdt_sentence: heading_deg must be finite, got {heading_deg!r}")
    if len(talker) != 2 or not talker.isalnum():
        raise ValueError(f"hdt_sentence: talker must be two letters or digits, got {talker!r}")
    h = round(float(heading_deg) % 360.0, 2) % 360.0
    return str(pynmea2.HDT(talker, "HDT", (f"{h:.2f}", "T")))


def parse_hdt(line: str) -> float | None:
    """The true heading (degrees) of an NMEA ``$--HDT`` sentence, parsed and checksum-checked
    with :mod:`pynmea2`; ``None`` for a line that is not a valid HDT with a heading in
    [0, 360) and ``T`` (the rule of the firmware, PROTOCOL.md "Heading")."""
    import pynmea2

    try:
        msg = pynmea2.parse(line.strip(), check=True)
    except (pynmea2.ParseError, ValueError, AttributeError):
        return None
    if getattr(msg, "sentence_type", "") != "HDT" or len(getattr(msg, "talker", "")) != 2:
        return None
    if len(msg.data) != 2 or msg.data[1] != "T":
        return None
    txt = msg.data[0]
    if not re.fullmatch(r"\+?(\d+\.?\d*|\.\d+)", txt) or len(txt) > 10:
        return None
    v = float(Decimal(txt).quantize(Decimal("0.01"), rounding="ROUND_HALF_UP"))
    if float(Decimal(txt)) >= 360.0:
        return None
    return v % 360.0
