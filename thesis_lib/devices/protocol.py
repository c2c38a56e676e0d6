"""The wire protocol of the firmware (``firmware/PROTOCOL.md``, versions 1 and 2) as Python types.

The replies of ``firmware/basecomp/protocol.cpp`` parsed into values — :class:`Attitude` (the
``F`` and ``R`` replies), :class:`Status` (``Q``), :class:`JointAck` (the ``U``
acknowledgement), the fault flags (:data:`FLAGS`) — and the errors a driver raises. The driver
that speaks it is :class:`thesis_lib.devices.prototype.Prototype` (which re-exports these names).

Firmware: `protocol.cpp`, `format.cpp`, `health.cpp`
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["PROTOCOL_VERSION", "SUPPORTED_PROTOCOLS", "FLAGS", "POINT_FLAGS", "OnboardStatus",
           "BANNER", "flag_names", "PrototypeError",
           "NoDeviceError", "NoReplyError", "WrongFirmwareError", "GarbledReplyError",
           "DeviceError", "Attitude", "Status", "JointAck"]

PROTOCOL_VERSION = 3
"""The newest protocol the driver speaks; version 2 adds the onboard pointing mode (T, P),
version 3 the magnetometer in ``I`` (``mag=``), the bus counters in ``Q`` and ``K``."""
SUPPORTED_PROTOCOLS = (1, 2, 3)
"""Protocols the driver accepts (a board with protocol 1 firmware has no onboard mode)."""
FLAGS = {1: "MPU_NACK", 2: "MPU_FROZEN", 4: "MPU_ID", 8: "HMC_NACK", 16: "HMC_FROZEN",
         32: "HMC_OVERFLOW", 64: "HMC_ID", 128: "OVERRUN",
         512: "CAL_DEFAULT", 2048: "BUS_STUCK"}
"""Fault flag bits of the ``F`` and ``Q`` replies (``firmware/PROTOCOL.md``)."""
POINT_FLAGS = {1: "UNREACHABLE", 2: "HOLD", 4: "EEPROM_BAD", 8: "RESTORED", 16: "EEPROM_BUSY"}
"""Onboard pointing flag bits of the ``P`` reply (protocol 2, ``firmware/PROTOCOL.md``)."""
BANNER = ("Initializing I2C devices...",)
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
