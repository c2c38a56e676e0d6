"""Drive the prototype from a notebook cell: the real board over serial, or the emulated one.

One class, :class:`Prototype`, and one call that differs only in the port (as
``MakeHardwareStation(hardware=False)`` in Tedrake's *manipulation*)::

    from thesis_lib.devices.prototype import Prototype
    with Prototype.open() as proto:          # the one attached UNO (found by its USB IDs)
        ...
    with Prototype.open(port="/dev/ttyACM0") as proto:        # the real UNO + GY-87
        ...
    with Prototype.open(port="emulated", attitude=(0.1, 0, 0)) as proto:   # simavr twin
        att = proto.read_attitude()          # filtered roll, pitch, yaw (rad) from the firmware
        proto.send_joints([0.1, 0.5, 0.5])   # joint angles (rad) -> servo pulses
        res = proto.point(0.0, -math.pi / 3) # host-side IK of the thesis (§4.3), then send
        proto.point_onboard(0.0, math.pi / 3)  # protocol 2: the UNO points by itself

The host-in-the-loop architecture of the thesis (§4.3, Figure 21): the Arduino reads the GY-87,
computes the attitude (Eq 3.6, 3.7, 3.11) and three Kalman filters; the PC (MATLAB in the thesis,
Python here) asks for the filtered angles over the 9600-baud link, solves the inverse kinematics
(§2.5.3) and sends the three joint angles back; the Arduino drives the servos. With protocol 2
firmware the loop can close on the board instead (:meth:`Prototype.point_onboard`: the UNO
solves the closed-form IK every 20 ms loop; :meth:`Prototype.leave_onboard` returns to host mode).

The wire protocol is ``firmware/PROTOCOL.md`` (versions 1 to 3): boot line ``a``, handshake
byte ``a``, the thesis's ``R`` (2 decimals) and ``U`` commands, and the extensions ``F`` (full
precision with fault flags), ``I`` (identity), ``Q`` (status), ``S`` (raw-count streaming in the
:mod:`thesis_lib.data.recordings` row syntax), ``V`` (acknowledged ``U``) and, in version 2, ``T``
(onboard pointing) and ``P`` (its status). To a protocol 3 board every command line goes with
its ``*hh`` checksum, every reply's checksum is checked and every acknowledgement is compared
with the command sent (:class:`AckMismatchError`); the parsers are the pure functions of
:mod:`thesis_lib.devices.protocol`, this module keeps the serial and lockstep handling.

Without a port the board is found with ``serial.tools.list_ports``
(:func:`thesis_lib.devices.ports.find_board`: an UNO R3 or an ATmega328P clone by its USB
IDs; none, several or an UNO R4 are errors that list what is attached); ``python -m
thesis_lib.prototype --list`` shows what it sees, ``python -m thesis_lib.prototype [--port P]``
opens the board and prints its identity and status.

Errors are specific: :class:`NoDeviceError` (the port cannot be opened; its subclasses in
:mod:`thesis_lib.devices.ports` say no board, several boards, the wrong board, or permission
denied with the ``dialout`` fix),
:class:`NoReplyError` (nothing, or not the expected line, within the timeout),
:class:`WrongFirmwareError` (something answers, but not basecomp protocol 1, 2 or 3),
:class:`GarbledReplyError` (bytes that are not a line of the protocol), :class:`DeviceError`
(the firmware's ``E <code> <cmd> <name>`` reply); they and the reply types are defined in
:mod:`thesis_lib.devices.protocol`. The experiments that drive this class are
:mod:`thesis_lib.studies.hil`. Length (~600 lines): one concern, the driver.

Firmware: `protocol.cpp`, `servo_map.cpp`, `servo_timer1.cpp`, `pointing.cpp`
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from thesis_lib.arm import ik
from thesis_lib.arm.kinematics import Arm
from thesis_lib.devices import protocol as wire
from thesis_lib.devices.protocol import BANNER, CHECKSUM_PROTOCOL, FLAGS, POINT_FLAGS, PROTOCOL_VERSION, SUPPORTED_PROTOCOLS, AckMismatchError, Attitude, DeviceError, GarbledReplyError, JointAck, NoDeviceError, NoReplyError, OnboardStatus, PrototypeError, Status, WrongFirmwareError, flag_names
from thesis_lib.core import hardware as hw
from thesis_lib.data.conditioning import BoardCalibration
from thesis_lib.devices import calibrate as calibration
from thesis_lib.devices import selftest
from thesis_lib.data.recordings import COLUMNS, Recording, parse_row, write_recording
from thesis_lib.devices.twin import Twin, TwinError
from thesis_lib.devices.ports import check_port, describe, find_board, is_permission_error, permission_error

__all__ = ["Prototype", "PrototypeError", "NoDeviceError", "NoReplyError",
           "WrongFirmwareError", "GarbledReplyError", "DeviceError", "AckMismatchError",
           "Attitude", "Status",
           "JointAck", "PointResult", "FLAGS", "flag_names", "PROTOCOL_VERSION", "EMULATED",
           "SUPPORTED_PROTOCOLS", "POINT_FLAGS", "OnboardStatus",
           "device_time", "wait_device", "settle", "main"]

EMULATED = "emulated"
"""The port name that starts the emulated prototype (``port=None`` finds the real board)."""

@dataclass
class PointResult:
    """One host-in-the-loop cycle of :meth:`Prototype.point`."""

    attitude: Attitude
    target: tuple[float, float]
    ik: object
    """The :class:`thesis_lib.arm.ik.IKResult`."""
    sent_deg: tuple[float, float, float] | None
    """The angles as sent on the wire (2 decimals, degrees); None if nothing was sent (see
    ``unsent``)."""
    ack: JointAck | None
    unsent: str | None = None
    """Why nothing was sent (the servos kept their angles): non-finite joints, an IK that did
    not converge, or a pointing error above the bound; None when the joints were sent."""
    timing: dict[str, float] = field(default_factory=dict)
    """Wall seconds: ``read`` (F round trip), ``ik``, ``send`` (U round trip), ``total``."""
    device_timing: dict[str, float] = field(default_factory=dict)
    """The same in emulated seconds, lockstep emulation only (else empty): a function of the
    seed and of ``ik_time_s``, not of the host machine's speed."""


class Prototype:
    """The prototype (real or emulated) behind one API.

    Parameters
    ----------
    port : str or None
        Serial port of a real board (``/dev/ttyACM0``, ``COM3``, a pty), ``None`` to find the
        one attached UNO (:func:`thesis_lib.devices.ports.find_board`), or ``"emulated"`` to
        start the emulated prototype (:class:`thesis_lib.devices.twin.Twin`).
    baudrate : int
        9600 (the thesis).
    timeout : float, optional
        Seconds to wait for a reply. Default 2 s for a real board and for the lockstep
        emulation (whose clock is emulated time, so a loaded host machine cannot make it
        expire); 15 s (wall) for the free-running emulation, which a loaded machine slows.
    boot_timeout : float, optional
        Seconds to wait for the boot line ``a`` after opening (a UNO resets on DTR and its
        bootloader waits ~1–2 s). Default 4 s (real board, lockstep), 30 s (free run).
    handshake : bool
        Perform the handshake on open.
    ack : bool
        Ask for ``U`` acknowledgements (``V1``); ``False`` keeps the thesis's silent ``U``.
    arm : Arm
        Kinematic model for :meth:`point`.
    **twin_options
        For the emulated prototype: passed to :class:`thesis_lib.devices.twin.Twin` (``attitude``,
        ``scenario``, ``seed``, ``realtime``, ``servo_log``, ``faults`` ...).
    """

    def __init__(self, port: str | None = None, *, baudrate: int = 9600,
                 timeout: float | None = None, boot_timeout: float | None = None,
                 handshake: bool = True,
                 ack: bool = True, arm: Arm | None = None, **twin_options):
        import serial  # pyserial

        self._serial_mod = serial
        self.arm = arm if arm is not None else Arm()
        self.twin = None
        self.identity: dict[str, str] = {}
        self.banner: list[str] = []
        self.sensors_ok: dict[str, bool] = {}
        self.unsolicited: list[str] = []
        self._rows: list[str] = []
        self._buf = bytearray()
        self._ser = None
        self._ack = False
        self._sum = False            # v3 firmware: every command line carries *hh
        self._streaming = 0
        self._theta = np.zeros(3)
        self.last_sent_deg: tuple[float, float, float] | None = None
        self.closed = False
        self.emulated = port == EMULATED
        self._lockstep = False
        self._t_emu = 0.0
        self._tx = self._rx = 0
        if not self.emulated and twin_options:
            raise TypeError(f"options {sorted(twin_options)} are for the emulated prototype only")
        free_run = self.emulated and not twin_options.get("lockstep", False)
        self.timeout = float(timeout if timeout is not None else 15.0 if free_run else 2.0)
        self.boot_timeout = float(boot_timeout if boot_timeout is not None
                                  else 30.0 if free_run else 4.0)
        try:
            if self.emulated:
                self.twin = Twin(**twin_options)
                port = self.twin.port
                self._lockstep = self.twin.lockstep
            elif port is None:
                port = find_board()
            else:
                port = check_port(port)
            self.port = port
            try:
                self._ser = serial.Serial(port, baudrate, timeout=0.02, write_timeout=self.timeout)
            except (serial.SerialException, OSError, ValueError) as exc:
                if is_permission_error(exc):
                    raise permission_error(port, str(exc)) from None
                raise NoDeviceError(f"cannot open serial port {port!r}: {exc}") from None
            if self._lockstep:       # the reset on open happens at a stopped cycle
                self.twin.wait_for(lambda: len(self.twin.resets) > 0, 60.0, "reset on open")
                self._t_emu = self.twin.time()
            if handshake:
                self.handshake()
                self.set_ack(ack)
        except BaseException:
            self.close()
            raise

    @classmethod
    def open(cls, port: str | None = None, **kwargs) -> "Prototype":
        """Open (and hand-shake with) the prototype on ``port``: ``None`` finds the one attached
        UNO by its USB IDs, ``"emulated"`` starts the twin."""
        return cls(port, **kwargs)

    # ------------------------------------------------------------------ line I/O
    LOCKSTEP_STEP_S = 0.005
    """Emulated seconds advanced per wait in lockstep mode before the harness could stop a
    run at a line end (kept for callers; waiting for a reply now runs until the line is
    complete: the host sees it at the cycle its last byte was sent)."""
    LOCKSTEP_WALL_S = 60.0
    """Wall seconds a lockstep exchange may take (harness reply, bytes crossing the pty)
    before it is an error: generous, since a loaded machine only makes it slower, never
    changes its result."""

    def _clock(self) -> float:
        """Deadline clock: emulated seconds in lockstep mode, else ``time.monotonic()``."""
        return self._t_emu if self._lockstep else time.monotonic()

    def _advance(self, seconds: float, until_line: bool = False) -> float:
        """(lockstep) Run the emulation ``seconds`` (or, ``until_line``, until the MCU has sent
        a line end) and collect every byte it sent."""
        try:
            self._t_emu = self.twin.run(seconds, host_bytes=self._tx,
                                        timeout=self.LOCKSTEP_WALL_S + 60.0,
                                        until_newline=until_line)
        except TwinError as exc:
            raise NoReplyError(f"lockstep emulation: {exc}") from None
        lost = int(self.twin.last_run.get("undelivered", 0))
        if lost:
            raise PrototypeError(f"lockstep emulation: the harness could not keep {lost} host "
                                 f"bytes (more than 4 MiB written ahead of the UART); they "
                                 f"never reach the firmware")
        want = int(self.twin.last_run.get("tx", 0))
        end = time.monotonic() + self.LOCKSTEP_WALL_S
        while self._rx < want:
            if time.monotonic() >= end:
                raise NoReplyError(f"lockstep emulation: the harness sent {want} bytes, only "
                                   f"{self._rx} arrived on {self.port!r} within "
                                   f"{self.LOCKSTEP_WALL_S:g} s")
            n = self._ser.in_waiting
            chunk = self._ser.read(n if n else 1)
            self._rx += len(chunk)
            self._buf += chunk
        return self._t_emu

    def _write(self, data: bytes) -> None:
        try:
            self._ser.write(data)
            self._ser.flush()
            self._tx += len(data)
        except (self._serial_mod.SerialException, OSError) as exc:
            raise NoDeviceError(f"writing to {self.port!r} failed: {exc}") from None

    def _readline(self, deadline: float) -> str | None:
        """Next complete line (without ``\\r\\n``) or None at the deadline."""
        while True:
            i = self._buf.find(b"\n")
            if i >= 0:
                raw = bytes(self._buf[:i + 1])
                del self._buf[:i + 1]
                text = raw.rstrip(b"\r\n")
                if any(b < 0x20 or b > 0x7E for b in text.replace(b"\t", b" ")):
                    raise GarbledReplyError(f"garbled line from {self.port!r}: {raw!r} "
                                            "(not printable ASCII; wrong baud rate or noise?)")
                return text.decode("ascii")
            if self._clock() >= deadline:
                return None
            if self._lockstep:
                self._advance(max(deadline - self._t_emu, 1e-6), until_line=True)
                continue
            try:
                chunk = self._ser.read(max(1, self._ser.in_waiting))
            except (self._serial_mod.SerialException, OSError) as exc:
                raise NoDeviceError(f"reading {self.port!r} failed: {exc}") from None
            if chunk:
                self._rx += len(chunk)
                self._buf += chunk
                if len(self._buf) > 4096 and b"\n" not in self._buf:
                    bad = bytes(self._buf[:40])
                    self._buf.clear()
                    raise GarbledReplyError(f"{self.port!r} sent 4 kB without a line end "
                                            f"(starts {bad!r})")

    def _is_row(self, line: str) -> bool:
        return wire.is_row(line)

    def _send_line(self, line: str) -> str:
        """Send a command line (letter and arguments, no EOL), with its ``*hh`` checksum on a
        protocol 3 board; returns what was sent (without the EOL), for messages."""
        data = wire.frame(line, self._sum)
        self._write(data)
        return data.decode("ascii").rstrip("\n")

    def _expect(self, sent: str, parse: Callable[[str], object], timeout: float | None = None):
        """Read lines until ``parse`` accepts one (its value is returned); stream rows are
        kept, ``E`` lines raise. A reply's ``*hh`` is checked (and required when ``sent``
        carried one, except on the errors the firmware gives to lines it could not trust)."""
        deadline = self._clock() + (self.timeout if timeout is None else timeout)
        summed = "*" in sent
        while True:
            line = self._readline(deadline)
            if line is None:
                raise NoReplyError(f"no reply to {sent!r} from {self.port!r} within "
                                   f"{self.timeout if timeout is None else timeout:g} s")
            if self._is_row(line):
                self._rows.append(line)
                continue
            try:
                body, had_sum = wire.unframe(line)
            except GarbledReplyError as exc:
                raise GarbledReplyError(f"reply to {sent!r} from {self.port!r}: {exc}") from None
            e = wire.parse_error(body)
            if e is not None:
                raise DeviceError(*e, sent)
            value = parse(body)
            if value is not None:
                if summed and not had_sum:
                    raise GarbledReplyError(f"reply {line!r} to {sent!r} from {self.port!r} "
                                            "lacks the checksum a checksummed command gets")
                return value
            raise GarbledReplyError(f"unexpected reply to {sent!r} from {self.port!r}: {line!r}")

    def drain(self, seconds: float = 0.05) -> list[str]:
        """Read and return whatever lines arrive within ``seconds`` (stream rows kept)."""
        out, deadline = [], self._clock() + seconds
        while (line := self._readline(deadline)) is not None:
            (self._rows if self._is_row(line) else out).append(line)
        return out

    # ------------------------------------------------------------------ handshake
    def handshake(self) -> dict[str, str]:
        """Boot line ``a``, send ``a``, read the banner, check ``I`` = basecomp protocol 1.

        Raises
        ------
        NoReplyError, WrongFirmwareError
        """
        deadline = self._clock() + self.boot_timeout
        seen: list[str] = []
        got_a = False
        while not got_a:
            try:
                line = self._readline(deadline)
            except GarbledReplyError as exc:
                raise WrongFirmwareError(f"{self.port!r} sent non-protocol bytes at boot "
                                         f"({exc}); is this the basecomp firmware at 9600 baud?"
                                         ) from None
            if line is None:
                break
            if line == "a":
                got_a = True
            else:
                seen.append(line)
        if got_a:
            self._write(b"a")
            for i in range(3):
                line = self._readline(self._clock() + self.timeout)
                if line is None:
                    raise NoReplyError(f"handshake: no banner line {i + 1} of 3 from "
                                       f"{self.port!r} after sending 'a'")
                self.banner.append(line)
            if self.banner[0] != BANNER[0]:
                raise WrongFirmwareError(f"handshake: expected {BANNER[0]!r}, got "
                                         f"{self.banner[0]!r}")
            # the third line names the magnetometer fitted: the thesis's HMC5883L, or a
            # clone's QMC5883L (protocol 3); its health is under "hmc5883l" for both
            for name, line in (("mpu6050", self.banner[1]), ("hmc5883l", self.banner[2])):
                ok = line.endswith("connection successful")
                if not ok and not line.endswith("connection failed"):
                    raise WrongFirmwareError(f"handshake: unexpected banner line {line!r}")
                self.sensors_ok[name] = ok
        # identity: also covers a board that did not reset on open (no boot line)
        self._write(b"I")
        try:
            ident = self._expect("I", wire.parse_identity)
        except NoReplyError:
            what = (f"saw {seen[:3]!r}" if seen else "nothing") if not got_a else "a boot line"
            raise (NoReplyError if not (got_a or seen) else WrongFirmwareError)(
                f"{self.port!r}: no reply to 'I' (identity) after {what}; expected the basecomp "
                f"firmware (firmware/PROTOCOL.md) at 9600 baud") from None
        except (GarbledReplyError, DeviceError) as exc:
            raise WrongFirmwareError(f"{self.port!r} is not basecomp protocol "
                                     f"{' or '.join(map(str, SUPPORTED_PROTOCOLS))}: {exc}"
                                     ) from None
        name, version, proto = ident["name"], ident["version"], int(ident["proto"])
        if name != "basecomp" or proto not in SUPPORTED_PROTOCOLS:
            raise WrongFirmwareError(f"{self.port!r} runs {name} {version} protocol {proto}; "
                                     f"this driver speaks basecomp protocols "
                                     f"{', '.join(map(str, SUPPORTED_PROTOCOLS))}")
        self.identity = ident
        self._sum = proto >= CHECKSUM_PROTOCOL
        return self.identity

    @property
    def magnetometer(self) -> str:
        """The magnetometer the firmware found: ``"hmc5883l"``, ``"qmc5883l"`` or ``"none"``.

        From ``I``'s ``mag=`` field (protocol 3); older firmware drives only the HMC5883L, so
        its banner's third line says whether it answered.
        """
        if "mag" in self.identity:
            return self.identity["mag"]
        return "hmc5883l" if self.sensors_ok.get("hmc5883l") else "none"

    @property
    def acknowledging(self) -> bool:
        """``U`` commands are acknowledged (``V1``)."""
        return self._ack

    def self_test(self, *, sweep_deg: float = 20.0, sweep_s: float = 3.0):
        """Bring-up check: sensors present and alive, loop rate, a slow servo sweep (all joints
        ±``sweep_deg``, then 0), fault flags (:func:`thesis_lib.devices.selftest.self_test`)."""
        return selftest.self_test(self, sweep_deg=sweep_deg, sweep_s=sweep_s)

    def set_ack(self, on: bool) -> None:
        """``V1``: acknowledge every ``U`` (default); ``V0``: the thesis's silent ``U``."""
        sent = self._send_line(f"V{int(bool(on))}")
        self._expect(sent, wire.parse_echo("V", int(bool(on))))
        self._ack = bool(on)

    def select_estimator(self, which: int) -> None:
        """``O<which>``: the orientation estimator the firmware runs (``0`` the thesis's Kalman
        filters, the default; ``1`` the onboard quaternion filter; PROTOCOL.md "O")."""
        if which not in (0, 1):
            raise ValueError(f"select_estimator: which must be 0 (thesis) or 1 (onboard), "
                             f"got {which!r}")
        sent = self._send_line(f"O{which}")
        self._expect(sent, wire.parse_echo("O", which))

    def select_heading(self, source: str) -> None:
        """``H0``/``H1`` (protocol 3): the heading the estimators use, ``"magnetometer"``
        (default) or ``"gyrocompass"`` (NMEA HDT sentences, :meth:`send_heading`); kept in
        the calibration record by ``K8`` (PROTOCOL.md "Heading")."""
        if source not in wire.HEADING_SOURCES:
            raise ValueError(f"select_heading: source must be one of "
                             f"{tuple(wire.HEADING_SOURCES)}, got {source!r}")
        self._need_protocol(3, "the gyrocompass heading (H)")
        n = wire.HEADING_SOURCES[source]
        sent = self._send_line(f"H{n}")
        self._expect(sent, wire.parse_echo("H", n))

    def send_heading(self, heading_deg: float, talker: str = "HE") -> None:
        """Send one gyrocompass sentence ``$HEHDT,<deg>,T*hh`` (true heading, degrees
        clockwise from north; written with pynmea2, :func:`thesis_lib.devices.protocol.hdt_sentence`).
        The firmware does not answer a valid one; with ``H1`` its estimators take it."""
        self._need_protocol(3, "the gyrocompass heading (HDT)")
        self._write((wire.hdt_sentence(heading_deg, talker) + "\r\n").encode("ascii"))

    # ------------------------------------------------------------------ commands
    def read_attitude(self) -> Attitude:
        """Filtered attitude at full precision with its fault flags (``F``)."""
        self._write(b"F")
        return self._expect("F", lambda line: wire.parse_attitude(line, time.monotonic()))

    def read_thesis(self) -> Attitude:
        """The thesis's read command ``R`` (2 decimals). Raises DeviceError(7) on a fault."""
        self._write(b"R")
        return self._expect("R", lambda line: wire.parse_thesis_read(line, time.monotonic()))

    def status(self) -> Status:
        """Fault flags, latched flags, loop counters (``Q``)."""
        self._write(b"Q")
        return self._expect("Q", wire.parse_status)

    def send_joints(self, theta: Sequence[float], *, degrees: bool = False) -> JointAck | None:
        """Send joint angles θ1..θ3 (rad, or degrees with ``degrees=True``) with ``U``.

        The firmware truncates to whole degrees and clamps to ±90° (the thesis's sketch);
        with acknowledgements on, the applied values and the clamp mask come back, and they
        are compared with what the firmware must answer to the line sent
        (:func:`thesis_lib.devices.protocol.expected_ack`).

        Raises
        ------
        AckMismatchError
            The acknowledgement names other joints than the ones sent (the link changed the
            command or the reply): the servos may be elsewhere.
        """
        th = [float(v) for v in theta]
        if len(th) != 3 or not all(math.isfinite(v) for v in th):
            raise ValueError(f"send_joints: need three finite angles, got {theta!r}")
        deg = th if degrees else [math.degrees(v) for v in th]
        # PROTOCOL.md: at most 10 characters per number; 2 decimals as the thesis's MATLAB
        deg = [max(-9999.0, min(9999.0, d)) for d in deg]
        text = [f"{d:.2f}" for d in deg]
        line = "U" + " ".join(text)
        sent = self._send_line(line)
        self._theta = np.radians(deg)
        self.last_sent_deg = tuple(float(t) for t in text)
        if not self._ack:
            return None
        ack = self._expect(sent, wire.parse_joint_ack)
        want = wire.expected_ack(line)
        if ack != want:
            raise AckMismatchError(f"{self.port!r} acknowledged {sent!r} with joints "
                                   f"{ack.applied_deg} mask {ack.clamped}; that line gives "
                                   f"{want.applied_deg} mask {want.clamped}")
        return ack

    def point(self, yaw: float, pitch: float, *, solver: str | Callable = "thesis",
              theta0: Sequence[float] | None = None, read: str = "F",
              round_to_degree: bool = False, ik_time_s: float = 0.0,
              allow_unconverged: bool = False, max_error: float = math.radians(2.0),
              **solver_kwargs) -> PointResult:
        """One host-in-the-loop cycle (§4.3): read the base, solve the IK, send the joints.

        Parameters
        ----------
        yaw, pitch : float
            Target pointing of the end-effector x axis, rad, as :meth:`Arm.pointing` defines
            it (pitch = β of Eq 2.7, positive *below* the horizon; Table 6's "Pitch_e = 60°"
            is an elevation, i.e. ``pitch = -60°`` here).
        solver : {"thesis", "dls", "closed_form"} or callable
            :func:`thesis_lib.arm.ik.solve_thesis` (Appendix B, η = 0.4, ζ = 5e-4), ``solve_dls``
            or ``solve_closed_form``; or any ``f(arm, target, base, theta0=..., **kw)``.
        theta0 : optional
            Start of the iteration (default: the last joints sent, as Appendix B restarts
            from the previous θ).
        read : {"F", "R"}
            ``F``: full precision (6 decimals, with fault flags); ``R``: the thesis's read
            (2 decimals of a radian, i.e. the base quantised to 0.57°, but 18 instead of 44
            characters on the 9600-baud link).
        round_to_degree : bool
            Send θ rounded to whole degrees (the firmware truncates what it gets toward zero,
            as the thesis's ``int(th)``, which loses up to 1° per joint).
        ik_time_s : float
            Lockstep emulation only: emulated seconds charged for the solve. The lockstep
            emulation stands still while the host computes, so by default the IK costs no
            device time; a fixed charge models a host of a given speed (e.g. the thesis's
            MATLAB) and keeps the run a function of the seed. Ignored otherwise.
        allow_unconverged : bool
            Send the solver's joints even when it did not converge (``IKResult.converged``
            False: bound reached, diverged, outside the joint limits) or when their pointing
            error exceeds ``max_error``. Default False: such joints are not sent, the servos
            keep their angles and the result's ``unsent`` says why (an unconverged Appendix B
            iteration can end at θ1 = 10⁴ rad, which the firmware clamps to ±90°).
        max_error : float
            Bound on the pointing error ‖x_d − x_e‖ of the joints to send, rad, by forward
            kinematics on the base just read (default 2°: above √(2ζ) = 1.8° of the thesis's
            stopping rule).
        """
        if not (isinstance(max_error, (int, float)) and math.isfinite(max_error) and max_error > 0):
            raise ValueError(f"point: max_error must be a finite angle > 0 (rad), got {max_error!r}")
        solvers = {"thesis": ik.solve_thesis, "dls": ik.solve_dls,
                   "closed_form": ik.solve_closed_form}
        f = solvers[solver] if isinstance(solver, str) else solver
        if read not in ("F", "R"):
            raise ValueError(f"point: read must be 'F' or 'R', got {read!r}")
        if not (math.isfinite(ik_time_s) and ik_time_s >= 0):
            raise ValueError(f"point: ik_time_s must be a finite number >= 0, got {ik_time_s!r}")
        d0 = self._t_emu
        t0 = time.perf_counter()
        att = self.read_attitude() if read == "F" else self.read_thesis()
        t1 = time.perf_counter()
        d1 = self._t_emu
        start = self._theta if theta0 is None else np.asarray(theta0, dtype=float)
        res = f(self.arm, (yaw, pitch), att.base, theta0=start, **solver_kwargs)
        t2 = time.perf_counter()
        if self._lockstep and ik_time_s > 0:
            self._advance(ik_time_s)
        d2 = self._t_emu
        th = np.asarray(res.theta, dtype=float)
        if round_to_degree:
            th = np.radians(np.round(np.degrees(th)))
        why = None
        if not np.all(np.isfinite(th)):   # a diverged IK: nothing sensible to send
            why = f"the solver gave non-finite joints {th.tolist()}"
        elif not allow_unconverged:
            ey, ep = ik.pointing_error(self.arm, th, (yaw, pitch), att.base)
            err = math.hypot(ey, ep)
            if not res.converged:
                why = f"the IK did not converge ({res.reason})"
            elif not err <= max_error:
                why = (f"pointing error {math.degrees(err):.3g} deg > max_error "
                       f"{math.degrees(max_error):.3g} deg")
        if why is None:
            ack = self.send_joints(th)
            sent = self.last_sent_deg
        else:                             # keep the servos where they are
            ack, sent = None, None
        t3 = time.perf_counter()
        d3 = self._t_emu
        dev = ({"read": d1 - d0, "ik": d2 - d1, "send": d3 - d2, "total": d3 - d0}
               if self._lockstep else {})
        return PointResult(att, (yaw, pitch), res, sent, ack, why,
                           {"read": t1 - t0, "ik": t2 - t1, "send": t3 - t2, "total": t3 - t0},
                           dev)

    # ------------------------------------------------------------------ onboard mode (protocol 2)
    def point_onboard(self, yaw_e: float, elevation: float) -> tuple[float, float]:
        """Let the board point by itself (``T``, protocol 2): the UNO solves the closed-form IK
        on its own filtered attitude every 20 ms loop and drives the servos.

        Parameters
        ----------
        yaw_e, elevation : float
            Target direction, rad, in Table 6's convention: yaw_e about z up from the reference
            heading, elevation above the horizon (= −pitch of :meth:`point`). yaw_e is wrapped
            to (−π, π]; the firmware keeps hundredths of a degree.

        Returns
        -------
        (yaw_e, elevation)
            The values the board accepted (its ``T`` reply), rad.

        Raises
        ------
        PrototypeError
            The firmware speaks protocol 1 (no onboard mode).
        DeviceError
            The board rejected the command (e.g. ``E 4 T range`` for |elevation| > 90°); the
            message names the reply and the line sent.
        """
        if not (math.isfinite(yaw_e) and math.isfinite(elevation)):
            raise ValueError(f"point_onboard: need finite yaw_e and elevation (rad), got "
                             f"{yaw_e!r}, {elevation!r}")
        self._need_protocol(2, "point_onboard")
        y = math.degrees(math.remainder(yaw_e, 2 * math.pi))
        e = math.degrees(elevation)
        line = f"T{y:.2f} {max(-9999.0, min(9999.0, e)):.2f}"
        sent = self._send_line(line)
        accepted = self._expect(sent, wire.parse_target)
        want = [math.radians(float(v)) for v in line[1:].split()]
        if any(abs(a - w) > math.radians(0.006) for a, w in zip(accepted, want)):
            raise AckMismatchError(f"{self.port!r} accepted {sent!r} as target "
                                   f"{[round(math.degrees(a), 2) for a in accepted]} deg")
        if self.twin is not None:                # the emulated prototype tracks the true error
            self.twin.set_target(*accepted)
        return accepted

    def onboard_status(self) -> OnboardStatus:
        """Mode, target, pointing flags, last onboard joints and solve count (``P``)."""
        self._need_protocol(2, "onboard_status")
        self._write(b"P")
        return self._expect("P", lambda line: wire.parse_onboard_status(line, time.monotonic()))

    def leave_onboard(self, theta: Sequence[float] | None = None, *,
                      degrees: bool = False) -> JointAck | None:
        """Back to the thesis's host mode: a ``U`` with ``theta`` (default: the board's last
        onboard joints, from ``P``, so the arm stays where it is up to the ``U``'s whole-degree
        truncation). Returns the acknowledgement (``V1`` mode)."""
        if theta is None:
            st = self.onboard_status()
            theta, degrees = st.theta, False
        return self.send_joints(theta, degrees=degrees)

    def _need_protocol(self, version: int, what: str) -> None:
        have = int(self.identity.get("proto", "0"))
        if have < version:
            raise PrototypeError(f"{what} needs basecomp protocol {version}; {self.port!r} runs "
                                 f"{self.identity.get('line', '(no handshake)')!r}")

    # ------------------------------------------------------------------ calibration (v3)
    def read_calibration(self) -> BoardCalibration:
        """The calibration the firmware uses now (``K0`` … ``K7``, protocol 3).

        The heading source has no ``K`` field: it is returned as 0 (magnetometer).
        """
        self._need_protocol(3, "read_calibration")
        vals: dict[int, tuple[float, float, float]] = {}
        for f in range(8):
            sent = self._send_line(f"K{f}")
            got_f, vals[f] = self._expect(sent, wire.parse_calibration_field)
            if got_f != f:
                raise GarbledReplyError(f"K{f}: the reply names field {got_f}")
        return BoardCalibration(acc_offset=vals[0], acc_scale=vals[1], gyro_bias=vals[2],
                                mag_offset=vals[3], soft_iron=vals[4] + vals[5] + vals[6],
                                lever_arm=vals[7])

    def write_calibration(self, cal: BoardCalibration, *, store: bool = True) -> None:
        """Send a calibration to the firmware (``K<field> a b c``; it is used at once) and, with
        ``store``, keep it in the board's EEPROM (``K8``; the record takes ~2.1 s to write, one
        byte per 20 ms loop: this waits for it). Each value is sent with as many decimals as fit
        the protocol's 10-character numbers, and the firmware's reply is checked."""
        self._need_protocol(3, "write_calibration")
        s = cal.soft_iron
        fields = [cal.acc_offset, cal.acc_scale, cal.gyro_bias, cal.mag_offset, s[0:3], s[3:6],
                  s[6:9], cal.lever_arm]
        for f, vals in enumerate(fields):
            self._send_calibration_field(f, vals)
        if store:
            self._store_calibration()

    def _send_calibration_field(self, f: int, vals: Sequence[float]) -> None:
        """``K<f> a b c``, and the firmware's echo of it checked."""
        texts = [wire.format_number(v) for v in vals]
        line = f"K{f} " + " ".join(texts)
        sent = self._send_line(line)
        got_f, got = self._expect(sent, wire.parse_calibration_field)
        # the firmware holds what was sent (at most 10 characters) as float32 and prints it
        # with 2, 3 or 6 decimals (calib_field_digits): within half a printed digit of the
        # sent text, plus float32's rounding
        tol = 10.0 ** -(2 if f in (0, 2, 3) else 3 if f == 7 else 6)
        if got_f != f or any(abs(a - float(b)) > 1.01 * tol / 2 + 1e-6 * abs(float(b))
                             for a, b in zip(got, texts)):
            raise GarbledReplyError(f"{line!r}: the firmware answered field {got_f} {got}")

    def _store_calibration(self) -> None:
        """``K8``: the RAM calibration into EEPROM; waits for the record (~2.1 s) to be written."""
        self._expect(self._send_line("K8"), lambda body: body == "K 8" or None)
        self.wait_device(2.5)

    def set_lever_arm(self, lever_arm_m: Sequence[float], *, store: bool = False) -> None:
        """``K7 x y z`` (protocol 3, issue 19): where the sensor sits from the ship's motion
        centre (m, body frame); the firmware then removes the tangential and centripetal
        accelerations of the rotation from the accelerometer before both estimators
        (PROTOCOL.md "Lever-arm compensation"). ``(0, 0, 0)``: none (the thesis's behaviour).
        With ``store`` the calibration is kept in EEPROM (``K8``)."""
        self._need_protocol(3, "set_lever_arm")
        r = [float(v) for v in lever_arm_m]
        if len(r) != 3 or not all(math.isfinite(v) and abs(v) <= 100.0 for v in r):
            raise ValueError(f"set_lever_arm: need 3 finite values within +-100 m, got "
                             f"{lever_arm_m!r}")
        self._send_calibration_field(7, r)
        if store:
            self._store_calibration()

    def restore_thesis_calibration(self, *, store: bool = True) -> None:
        """Go back to the thesis's compiled-in calibration (``K9``; with ``store`` also kept in
        the EEPROM, ``K8``). The flag ``CAL_DEFAULT`` is set until another calibration is sent."""
        self._need_protocol(3, "restore_thesis_calibration")
        self._expect(self._send_line("K9"), lambda body: body == "K 9" or None)
        if store:
            self._expect(self._send_line("K8"), lambda body: body == "K 8" or None)
            self.wait_device(2.5)

    def calibrate_level(self, seconds: float = 4.0, json_path: str | os.PathLike | None = None,
                        *, store: bool = True):
        """Calibrate the gyro bias and accelerometer offsets with the board level and still
        (:func:`thesis_lib.devices.calibrate.calibrate_level`)."""
        return calibration.calibrate_level(self, seconds, json_path, store=store)

    def calibrate_magnetometer(self, seconds: float = 60.0,
                               json_path: str | os.PathLike | None = None, *,
                               store: bool = True, tumble: bool | None = None):
        """Calibrate the magnetometer's hard and soft iron while the board is turned through
        every heading and tilt (:func:`thesis_lib.devices.calibrate.calibrate_magnetometer`;
        the emulated board tumbles by itself)."""
        return calibration.calibrate_magnetometer(self, seconds, json_path, store=store,
                                                  tumble=tumble)

    # ------------------------------------------------------------------ recording
    def stream(self, hz: int) -> None:
        """Start (``hz`` in 1, 2, 5, 10) or stop (0) raw-count streaming (``S``)."""
        if hz not in (0, 1, 2, 5, 10):
            raise ValueError(f"stream: rate must be 0, 1, 2, 5 or 10 rows/s, got {hz!r}")
        sent = self._send_line(f"S{hz}")
        self._expect(sent, wire.parse_echo("S", hz))
        self._streaming = hz

    def rows(self) -> list[str]:
        """Take the stream rows received so far."""
        self.drain(0.0)
        out, self._rows = self._rows, []
        return out

    def record(self, seconds: float, hz: int = 10, path: str | os.PathLike | None = None):
        """Record ``seconds`` of raw counts (device time, from the rows' ``t_us``) into a
        :class:`thesis_lib.data.recordings.Recording`.

        The firmware's rows carry ``t_us``, the nine counts and ``mag_new`` (column 11 of the
        format); rows without it (10 fields, as PROTOCOL.md v1 first described them) get it
        derived here: 1 where the magnetometer triple differs from the previous row.
        Written to ``path`` (format ``gy87-csv 1``) when given.
        """
        self.rows()
        self.stream(hz)
        wall_end = self._clock() + 2.0 * seconds + self.timeout
        first = last = None
        while self._clock() < wall_end and (first is None or last - first < seconds * 1e6):
            self.drain(0.05)
            if self._rows:
                first = int(self._rows[0].split(",", 1)[0]) if first is None else first
                last = int(self._rows[-1].split(",", 1)[0])
        self.stream(0)
        lines = self.rows()
        if first is None:
            raise NoReplyError(f"record: no stream rows from {self.port!r} within "
                               f"{2.0 * seconds + self.timeout:g} s")
        parsed, prev_mag, prev_t, wrap, derived = [], None, None, 0, False
        for i, line in enumerate(lines, 1):
            f = [int(x) for x in line.split(",")]
            if prev_t is not None and f[0] + wrap < prev_t - 2**31:
                wrap += 2**32                       # micros() overflow (71.6 min)
            f[0] += wrap
            mag = tuple(f[7:10])
            if len(f) == 10:
                derived = True
                f.append(int(mag != prev_mag and (prev_mag is not None or any(mag))))
            prev_mag, prev_t = mag, f[0]
            parsed.append(parse_row(",".join(map(str, f)), i,
                                    f"{self.port} stream", None))
        a = np.array(parsed, dtype=np.int64).reshape(-1, len(COLUMNS))
        meta = {
            "format": "gy87-csv 1",
            "source": f"{self.identity.get('name', '?')} {self.identity.get('version', '?')} "
                      f"via thesis_lib.devices.prototype on {'the emulated prototype' if self.emulated else self.port}",
            "device": (f"emulated GY-87 with a {self.magnetometer.upper()} (thesis_lib.devices.twin "
                       f"sensor model, simavr)" if self.emulated
                       else f"GY-87 (MPU6050 + {self.magnetometer.upper()})"),
            "synthetic": "yes" if self.emulated else "no",
            "sample_rate_hz": str(hz),
            "conditioning": "firmware",
            # the firmware's full scale (firmware/hardware.json "mpu6050"); the conditioning's
            # counts are these words times 2**shift (thesis_lib.core.hardware.thesis_counts)
            "acc_range": f"+-{hw.FIRMWARE_ACC_FULL_SCALE_G:g} g (words x{1 << hw.ACC_WORD_SHIFT} "
                         "= counts at the sketch's +-2 g)",
            "gyr_range": f"+-{hw.FIRMWARE_GYRO_FULL_SCALE_DPS:g} dps (words "
                         f"x{1 << hw.GYRO_WORD_SHIFT} = counts at the sketch's +-250 dps)",
            "mag_range": "gain 1370 LSB/Ga",
        }
        if derived:
            meta["mag_new_rule"] = "host-derived: 1 where mx,my,mz differ from the previous row"
        if self.emulated and self.twin is not None:
            meta["twin_args"] = " ".join(self.twin.args[1:-1])
        rec = Recording(meta, a[:, 0], a[:, 1:4], a[:, 4:7], a[:, 7:10], a[:, 10])
        if path is not None:
            write_recording(path, rec)
        return rec

    # ------------------------------------------------------------------ shutdown
    # ------------------------------------------------------------------ device clock
    def device_time(self) -> float:
        """Device clock: emulated seconds for the emulated prototype, ``time.monotonic()`` else."""
        if self._lockstep:
            return self._t_emu
        return self.twin.time() if self.twin is not None else time.monotonic()

    def wait_device(self, seconds: float) -> float:
        """Let ``seconds`` of device time pass (the firmware keeps filtering); returns the time."""
        t0 = self.device_time()
        if self._lockstep:
            return self._advance(seconds)
        if self.twin is None:
            time.sleep(seconds)
            return self.device_time()
        while (t := self.device_time()) - t0 < seconds:
            time.sleep(min(0.05, max(0.005, (seconds - (t - t0)) / 4)))
        return t

    def close(self) -> None:
        """Stop streaming, close the port, stop the emulated prototype. Idempotent."""
        if self.closed:
            return
        self.closed = True
        if self._ser is not None:
            try:
                if self._streaming:
                    self._ser.write(b"S0\n")
                    self._ser.flush()
            except Exception:
                pass
            try:
                self._ser.close()
            except Exception:
                pass
        if self.twin is not None:
            self.twin.close()

    def __enter__(self) -> "Prototype":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        # at interpreter shutdown the twin's own finalizer (run at exit) has already stopped
        # the harness; nothing here may wait on buffered I/O then
        if sys.is_finalizing():
            return
        try:
            self.close()
        except Exception:
            pass

    def __repr__(self) -> str:
        what = "emulated" if self.emulated else self.port
        return f"<Prototype {what} {self.identity.get('line', '(no handshake)')}>"


# ============================================================================ device clock
# Times are *device* times: emulated seconds since the harness started (the Twin's clock).
# The experiments that use them are in thesis_lib.studies.hil.

def device_time(proto: Prototype) -> float:
    """Device clock: emulated seconds for the emulated prototype, ``time.monotonic()`` else."""
    return proto.device_time()


def wait_device(proto: Prototype, seconds: float) -> float:
    """Let ``seconds`` of device time pass (the firmware keeps filtering); returns the time."""
    return proto.wait_device(seconds)


def settle(proto: Prototype, tol_deg: float = 0.3, window_s: float = 1.5,
           max_s: float = 20.0, period_s: float = 0.25) -> tuple[Attitude, float]:
    """Read ``F`` every ``period_s`` until every angle stays within ``tol_deg`` (peak to peak)
    over ``window_s``, or ``max_s`` passed. Returns the last reading and the time it took."""
    t0 = device_time(proto)
    hist: list[tuple[float, np.ndarray]] = []
    n_win = max(2, int(round(window_s / period_s)) + 1)
    while True:
        a = proto.read_attitude()
        t = device_time(proto)
        hist.append((t, np.degrees([a.roll, a.pitch, a.yaw])))
        if len(hist) >= n_win:
            w = np.array([h[1] for h in hist[-n_win:]])
            w[:, 2] = np.unwrap(np.radians(w[:, 2])) * 180 / np.pi
            if np.all(w.max(axis=0) - w.min(axis=0) <= tol_deg) or t - t0 >= max_s:
                return a, t - t0
        wait_device(proto, period_s)


# ============================================================================ command line
def main(argv: Sequence[str] | None = None) -> int:
    """``python -m thesis_lib.prototype`` (console script ``thesis-prototype``): list the
    serial ports (``--list``), or open the board (found, or ``--port``) and print its identity,
    status and attitude."""
    ap = argparse.ArgumentParser(
        prog="python -m thesis_lib.prototype",
        description="Find the prototype's Arduino UNO and talk to it: identity (I), status (Q), "
                    "attitude (F).")
    ap.add_argument("--list", action="store_true",
                    help="list the serial ports and what each is, then exit")
    ap.add_argument("--port", default=None,
                    help="serial port (default: the one attached UNO); 'emulated' for the twin")
    a = ap.parse_args(argv)
    if a.list:
        print(describe())
        return 0
    try:
        with Prototype.open(port=a.port) as p:
            st = p.status()
            att = p.read_attitude()
            print(f"{p.port}: {p.identity['line']}")
            print(f"sensors: " + ", ".join(f"{k} {'ok' if v else 'FAILED'}"
                                           for k, v in p.sensors_ok.items()))
            print(f"status: flags {st.flags} {st.faults or ''} loops {st.loops} "
                  f"overruns {st.overruns}")
            print("attitude (deg): roll {:.2f} pitch {:.2f} yaw {:.2f}".format(
                *np.degrees([att.roll, att.pitch, att.yaw])))
    except PrototypeError as exc:
        print(f"prototype: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
