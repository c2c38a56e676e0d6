"""I2C traffic of the emulated prototype: the bus trace decoded into transactions (Figure 19).

The harness (``firmware/twin``, option ``--i2c-log``, :class:`thesis_lib.devices.twin.Twin`
``i2c_log=``) writes every message of simavr's emulated TWI bus, one line each::

    t_s dir msg addr data        # e.g. "0.1234567 M 01 d0 00"

``dir`` is ``M`` for a message of the master (the ATmega328P running the firmware) and ``S``
for a slave's answer (an ACK bit or a byte read); ``msg`` is simavr's ``TWI_COND_*`` mask
(:data:`START` …), ``addr`` the 8-bit address byte (7-bit address << 1 | R/W) and ``data`` the
byte. simavr models bytes, not SCL/SDA edges: the decoder works at that level.

Three levels, each a pure function of the previous one:

* :func:`read_trace` → :class:`BusMessage` list (file checked line by line);
* :func:`decode` → :class:`Transaction` list: START … STOP, each holding one
  :class:`Transfer` per (repeated) START — address, direction, bytes and every ACK/NACK;
* :func:`register_accesses` → :class:`RegisterAccess` list: the register-level meaning of a
  transaction (``write reg, value`` or ``set pointer, repeated START, read n``) with the
  register names of the MPU6050 (0x68) and HMC5883L (0x1E) maps (:data:`DEVICES`), whose
  auto-increment rules (the HMC5883L's data registers wrap 8 → 3) name every byte.

:func:`sample_counts` turns a data-register read into the raw counts the firmware uses.

Firmware: `firmware/twin/i2c_trace.c`; `i2c_regs.cpp`, `mpu6050.cpp`, `hmc5883l.cpp`
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

__all__ = ["START", "STOP", "ADDR", "ACK", "WRITE", "READ", "BusMessage", "Transfer",
           "Transaction", "RegisterAccess", "Device", "DEVICES", "TraceError", "read_trace",
           "parse_trace", "decode", "register_accesses", "sample_counts"]

START, STOP, ADDR, ACK, WRITE, READ = 0x01, 0x02, 0x04, 0x08, 0x10, 0x20
"""simavr's ``TWI_COND_*`` message bits (``simavr/avr_twi.h``)."""


class TraceError(ValueError):
    """A trace line (or a message sequence) that is not what the harness writes."""


@dataclass(frozen=True)
class BusMessage:
    """One message on the emulated bus."""

    t: float
    """Emulated time, s since the harness started."""
    source: str
    """``"M"`` master (the firmware's TWI), ``"S"`` slave answer."""
    msg: int
    """``TWI_COND_*`` bit mask."""
    addr: int
    """8-bit address byte (7-bit address << 1 | R/W)."""
    data: int


@dataclass(frozen=True)
class Transfer:
    """One address phase: (repeated) START, address byte, then the data bytes."""

    t: float
    address: int
    """7-bit slave address."""
    read: bool
    """R/W bit: True = master reads."""
    address_ack: bool
    """The addressed slave acknowledged."""
    data: tuple[int, ...]
    acks: tuple[bool, ...]
    """Per data byte: the slave's ACK (write) or the master's ACK (read; NACK = last byte)."""
    repeated_start: bool
    """This START came without a STOP before it (Sr)."""

    @property
    def address_byte(self) -> int:
        """The byte on the wire: ``address << 1 | R/W``."""
        return (self.address << 1) | int(self.read)


@dataclass(frozen=True)
class Transaction:
    """START … STOP: the transfers in between (a register read has two: write, then read)."""

    t_start: float
    t_stop: float | None
    """Time of the STOP (None if the trace ends first)."""
    transfers: tuple[Transfer, ...]


@dataclass(frozen=True)
class Device:
    """A slave's register map: names, and how its register pointer auto-increments."""

    name: str
    address: int
    registers: dict[int, str]
    wrap: dict[int, int]
    """``{register: next}`` where the pointer does not just go to register + 1."""
    size: int
    """Number of registers (the pointer wraps to 0 after the last)."""

    def next_register(self, reg: int) -> int:
        return self.wrap.get(reg, (reg + 1) % self.size)

    def reg_name(self, reg: int) -> str:
        return self.registers.get(reg, f"0x{reg:02X}")


# Register names from the public datasheets (InvenSense RM-MPU-6000A-00 rev 4.2;
# Honeywell HMC5883L rev E), restricted to the registers the firmware touches plus the data
# block it reads (firmware/PROTOCOL.md, "Sensors and I2C traffic").
MPU6050 = Device("MPU6050", 0x68, {
    0x19: "SMPLRT_DIV", 0x1A: "CONFIG", 0x1B: "GYRO_CONFIG", 0x1C: "ACCEL_CONFIG",
    0x37: "INT_PIN_CFG", 0x3A: "INT_STATUS",
    0x3B: "ACCEL_XOUT_H", 0x3C: "ACCEL_XOUT_L", 0x3D: "ACCEL_YOUT_H", 0x3E: "ACCEL_YOUT_L",
    0x3F: "ACCEL_ZOUT_H", 0x40: "ACCEL_ZOUT_L", 0x41: "TEMP_OUT_H", 0x42: "TEMP_OUT_L",
    0x43: "GYRO_XOUT_H", 0x44: "GYRO_XOUT_L", 0x45: "GYRO_YOUT_H", 0x46: "GYRO_YOUT_L",
    0x47: "GYRO_ZOUT_H", 0x48: "GYRO_ZOUT_L", 0x6A: "USER_CTRL", 0x6B: "PWR_MGMT_1",
    0x75: "WHO_AM_I"}, {}, 128)
HMC5883L = Device("HMC5883L", 0x1E, {
    0: "CONFIG_A", 1: "CONFIG_B", 2: "MODE", 3: "DATA_X_MSB", 4: "DATA_X_LSB",
    5: "DATA_Z_MSB", 6: "DATA_Z_LSB", 7: "DATA_Y_MSB", 8: "DATA_Y_LSB", 9: "STATUS",
    10: "ID_A", 11: "ID_B", 12: "ID_C"}, {8: 3}, 13)
DEVICES: dict[int, Device] = {MPU6050.address: MPU6050, HMC5883L.address: HMC5883L}
"""The GY-87's two chips on the bus (the HMC5883L through the MPU6050's bypass)."""


@dataclass(frozen=True)
class RegisterAccess:
    """What a transaction did at register level."""

    t: float
    device: str
    """Chip name (``"MPU6050"``, ``"HMC5883L"``) or ``"0xNN"`` for an unknown address."""
    address: int
    kind: str
    """``"write"`` (pointer + values), ``"read"`` (pointer, Sr, bytes) or ``"nack"``."""
    register: int
    """First register (the pointer the master wrote)."""
    values: tuple[int, ...]
    names: tuple[str, ...]
    """Register of each value, following the chip's auto-increment."""
    acked: bool
    """Every address and written byte was acknowledged."""


def parse_trace(lines: Iterable[str], source: str = "<trace>") -> list[BusMessage]:
    """Parse trace lines (see the module docstring); ``#`` lines and blank lines are skipped.

    Raises
    ------
    TraceError
        Naming ``source:line`` and the field that is wrong.
    """
    out: list[BusMessage] = []
    for n, line in enumerate(lines, 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        f = s.split()
        if len(f) != 5:
            raise TraceError(f"{source}:{n}: expected 5 fields 't dir msg addr data', "
                             f"found {len(f)}: {s!r}")
        try:
            t = float(f[0])
        except ValueError:
            raise TraceError(f"{source}:{n}: time {f[0]!r} is not a number") from None
        if f[1] not in ("M", "S"):
            raise TraceError(f"{source}:{n}: direction {f[1]!r} is not M or S")
        vals = []
        for name, tok in zip(("msg", "addr", "data"), f[2:]):
            try:
                v = int(tok, 16)
            except ValueError:
                raise TraceError(f"{source}:{n}: {name} {tok!r} is not a hex byte") from None
            if not 0 <= v <= 0xFF:
                raise TraceError(f"{source}:{n}: {name} {tok!r} is not a byte")
            vals.append(v)
        out.append(BusMessage(t, f[1], *vals))
    return out


def read_trace(path: str | os.PathLike) -> list[BusMessage]:
    """Read a harness trace file (``--i2c-log``)."""
    p = Path(path)
    with open(p, encoding="ascii") as fh:
        return parse_trace(fh, str(p))


def _acked(msgs: Sequence[BusMessage], i: int) -> tuple[bool, int]:
    """Is message ``i + 1`` a slave ACK (bit = 1)? Returns (ack, index of the next message)."""
    if i + 1 < len(msgs) and msgs[i + 1].source == "S" and msgs[i + 1].msg & ACK:
        return bool(msgs[i + 1].data & 1), i + 2
    return False, i + 1                     # nobody answered: the line stays high = NACK


def decode(messages: Sequence[BusMessage]) -> list[Transaction]:
    """Group bus messages into transactions (START … STOP) of transfers with their ACKs.

    The master's messages drive the decoding: a START (with the address byte) opens a
    transfer — a repeated START when no STOP came since the last one —, WRITE adds a byte
    that the slave ACKs or not, READ asks for a byte (its ACK bit is the master's ACK) that
    the slave's READ answer carries, STOP closes the transaction.

    Raises
    ------
    TraceError
        On a data byte outside a transfer or a read that no slave answered after an ACKed
        address (which the emulated chips never do).
    """
    out: list[Transaction] = []
    transfers: list[Transfer] = []
    cur: dict | None = None
    t_start = 0.0
    open_txn = False

    def close_transfer() -> None:
        nonlocal cur
        if cur is not None:
            transfers.append(Transfer(cur["t"], cur["addr"] >> 1, bool(cur["addr"] & 1),
                                      cur["aack"], tuple(cur["data"]), tuple(cur["acks"]),
                                      cur["sr"]))
            cur = None

    i = 0
    while i < len(messages):
        m = messages[i]
        if m.source == "S":
            # answers are consumed with the master message they follow; a stray one (e.g. an
            # ACK to a STOP) carries nothing
            i += 1
            continue
        if m.msg & START:
            close_transfer()
            if not open_txn:
                t_start, transfers, open_txn = m.t, [], True
                sr = False
            else:
                sr = True
            ack, i = _acked(messages, i)
            cur = {"t": m.t, "addr": m.addr, "aack": ack, "data": [], "acks": [], "sr": sr}
            continue
        if m.msg & STOP:
            close_transfer()
            if open_txn:
                out.append(Transaction(t_start, m.t, tuple(transfers)))
            open_txn = False
            i += 1
            continue
        if m.msg & (WRITE | READ):
            if cur is None:
                raise TraceError(f"t={m.t:.7f}: data message 0x{m.msg:02x} outside a transfer")
            if m.msg & WRITE:
                ack, i = _acked(messages, i)
                cur["data"].append(m.data)
                cur["acks"].append(ack)
            else:
                nxt = messages[i + 1] if i + 1 < len(messages) else None
                if nxt is None or nxt.source != "S" or not nxt.msg & READ:
                    if cur["aack"]:
                        raise TraceError(f"t={m.t:.7f}: read from 0x{cur['addr'] >> 1:02X} "
                                         "not answered by the slave")
                    cur["data"].append(0xFF)        # released bus reads as ones
                    cur["acks"].append(bool(m.msg & ACK))
                    i += 1
                else:
                    cur["data"].append(nxt.data)
                    cur["acks"].append(bool(m.msg & ACK))
                    i += 2
            continue
        i += 1
    close_transfer()
    if open_txn:
        out.append(Transaction(t_start, None, tuple(transfers)))
    return out


def _names(dev: Device | None, reg: int, n: int) -> tuple[str, ...]:
    if dev is None:
        return tuple(f"0x{(reg + k) & 0xFF:02X}" for k in range(n))
    names, r = [], reg
    for _ in range(n):
        names.append(dev.reg_name(r))
        r = dev.next_register(r)
    return tuple(names)


def register_accesses(transactions: Sequence[Transaction]) -> list[RegisterAccess]:
    """The register-level meaning of each transaction.

    * one write transfer ``[reg, v0, v1 …]`` → ``"write"`` of v0… at reg, reg+1 …;
    * a write transfer ``[reg]`` followed (repeated START) by a read transfer of the same
      slave → ``"read"`` of its bytes from reg on;
    * an address the slave did not acknowledge → ``"nack"``.
    """
    out: list[RegisterAccess] = []
    for tx in transactions:
        trs = tx.transfers
        if not trs:
            continue
        first = trs[0]
        dev = DEVICES.get(first.address)
        name = dev.name if dev else f"0x{first.address:02X}"
        if not first.address_ack:
            out.append(RegisterAccess(tx.t_start, name, first.address, "nack", -1, (), (),
                                      False))
            continue
        if first.read or not first.data:
            vals = first.data
            out.append(RegisterAccess(tx.t_start, name, first.address,
                                      "read" if first.read else "write", -1, vals,
                                      ("?",) * len(vals), first.address_ack))
            continue
        reg = first.data[0]
        acked = first.address_ack and all(first.acks)
        if len(trs) >= 2 and trs[1].read and trs[1].address == first.address:
            vals = trs[1].data
            out.append(RegisterAccess(tx.t_start, name, first.address, "read", reg, vals,
                                      _names(dev, reg, len(vals)),
                                      acked and trs[1].address_ack))
        else:
            vals = first.data[1:]
            out.append(RegisterAccess(tx.t_start, name, first.address, "write", reg, vals,
                                      _names(dev, reg, len(vals)), acked))
    return out


def _s16(hi: int, lo: int) -> int:
    v = (hi << 8) | lo
    return v - 0x10000 if v & 0x8000 else v


def sample_counts(access: RegisterAccess) -> dict[str, int]:
    """Raw counts of a data-register read, decoded by the names of its bytes.

    MPU6050 from ``ACCEL_XOUT_H``: ``ax ay az temp gx gy gz``; HMC5883L from ``DATA_X_MSB``:
    ``mx my mz`` (the chip sends X, Z, Y). Big-endian two's-complement int16.

    Raises
    ------
    ValueError
        If ``access`` is not such a read.
    """
    pairs = {}
    for k in range(0, len(access.values) - 1):
        n = access.names[k]
        if n.endswith("_H") or n.endswith("_MSB"):
            pairs[n.rsplit("_", 1)[0]] = _s16(access.values[k], access.values[k + 1])
    keys = {"ACCEL_XOUT": "ax", "ACCEL_YOUT": "ay", "ACCEL_ZOUT": "az", "TEMP_OUT": "temp",
            "GYRO_XOUT": "gx", "GYRO_YOUT": "gy", "GYRO_ZOUT": "gz", "DATA_X": "mx",
            "DATA_Y": "my", "DATA_Z": "mz"}
    out = {keys[k]: v for k, v in pairs.items() if k in keys}
    if access.kind != "read" or not out:
        raise ValueError(f"{access.device} {access.kind} at register {access.register:#04x} "
                         "is not a read of data registers")
    return out
