"""The I2C trace of the emulated bus and its decoder (Figure 19).

Fast tests: the decoder on hand-written message sequences (the byte sequences of the I2C
specification: START, address+W, ACK, register, ACK, Sr, address+R, bytes ACKed by the master
but the last, STOP). Slow tests: a real capture of the firmware's traffic, checked against
the firmware's source (the register writes its drivers make) and against the raw counts the
firmware itself reports over serial.
"""
from __future__ import annotations

import re

import pytest

from thesis_lib.devices import i2c
from thesis_lib.paths import FIRMWARE

M, S = "M", "S"


def _msg(src, msg, addr, data=0, t=0.0):
    return i2c.BusMessage(t, src, msg, addr, data)


def _read_regs(addr7, reg, values, t=0.0):
    """The message sequence of ``i2c_read_regs`` as simavr's TWI emits it."""
    out = [_msg(M, i2c.START, addr7 << 1, t=t), _msg(S, i2c.ACK, addr7 << 1, 1),
           _msg(M, i2c.WRITE, addr7 << 1, reg), _msg(S, i2c.ACK, addr7 << 1, 1),
           _msg(M, i2c.START, addr7 << 1 | 1), _msg(S, i2c.ACK, addr7 << 1 | 1, 1)]
    for k, v in enumerate(values):
        last = k == len(values) - 1
        out += [_msg(M, i2c.READ | (0 if last else i2c.ACK), addr7 << 1 | 1),
                _msg(S, i2c.READ, addr7 << 1 | 1, v)]
    return out + [_msg(M, i2c.STOP, addr7 << 1 | 1, 1)]


def test_decode_register_read_and_write():
    msgs = _read_regs(0x68, 0x75, [0x68])
    msgs += [_msg(M, i2c.START, 0xD0), _msg(S, i2c.ACK, 0xD0, 1), _msg(M, i2c.WRITE, 0xD0, 0x6B),
             _msg(S, i2c.ACK, 0xD0, 1), _msg(M, i2c.WRITE, 0xD0, 0x01), _msg(S, i2c.ACK, 0xD0, 1),
             _msg(M, i2c.STOP, 0xD0, 1)]
    txs = i2c.decode(msgs)
    assert len(txs) == 2
    rd = txs[0].transfers
    assert [t.address for t in rd] == [0x68, 0x68] and [t.read for t in rd] == [False, True]
    assert rd[1].repeated_start and not rd[0].repeated_start
    assert rd[1].address_byte == 0xD1 and rd[1].data == (0x68,) and rd[1].acks == (False,)
    acc = i2c.register_accesses(txs)
    assert (acc[0].kind, acc[0].register, acc[0].names, acc[0].values) == \
        ("read", 0x75, ("WHO_AM_I",), (0x68,))
    assert (acc[1].kind, acc[1].names, acc[1].values, acc[1].acked) == \
        ("write", ("PWR_MGMT_1",), (0x01,), True)


def test_missing_slave_is_a_nack():
    msgs = [_msg(M, i2c.START, 0x1E << 1), _msg(M, i2c.STOP, 0x1E << 1, 1)]
    acc = i2c.register_accesses(i2c.decode(msgs))
    assert acc[0].kind == "nack" and acc[0].device == "HMC5883L" and not acc[0].acked


def test_hmc_data_registers_wrap_and_counts():
    """The HMC5883L's pointer wraps 8 -> 3 (datasheet); its X, Z, Y words decode as int16."""
    vals = [0xFF, 0x8D, 0x00, 0x10, 0x01, 0x00, 0xAB, 0xCD]   # 8 bytes: wraps to X again
    acc = i2c.register_accesses(i2c.decode(_read_regs(0x1E, 0x03, vals)))[0]
    assert acc.names[:7] == ("DATA_X_MSB", "DATA_X_LSB", "DATA_Z_MSB", "DATA_Z_LSB",
                             "DATA_Y_MSB", "DATA_Y_LSB", "DATA_X_MSB")
    c = i2c.sample_counts(i2c.register_accesses(i2c.decode(_read_regs(0x1E, 3, vals[:6])))[0])
    assert c == {"mx": 0xFF8D - 0x10000, "mz": 16, "my": 256}
    mpu = [0x80, 0x00, 0x7F, 0xFF, 0, 1, 0, 0, 0xFF, 0xFF, 0, 2, 0, 3]
    c = i2c.sample_counts(i2c.register_accesses(i2c.decode(_read_regs(0x68, 0x3B, mpu)))[0])
    assert c == {"ax": -32768, "ay": 32767, "az": 1, "temp": 0, "gx": -1, "gy": 2, "gz": 3}


def test_bad_trace_lines_name_file_and_line(tmp_path):
    p = tmp_path / "t.log"
    p.write_text("# header\n0.1 M 01 d0 00\n0.2 X 01 d0 00\n")
    with pytest.raises(i2c.TraceError, match=r"t\.log:3: direction 'X'"):
        i2c.read_trace(p)
    p.write_text("0.1 M 01 zz 00\n")
    with pytest.raises(i2c.TraceError, match=r"t\.log:1: addr 'zz' is not a hex byte"):
        i2c.read_trace(p)
    with pytest.raises(i2c.TraceError, match="outside a transfer"):
        i2c.decode([_msg(M, i2c.WRITE, 0xD0, 1)])


def _hw_value(expr: str) -> int:
    """A C constant expression of the drivers' set-up: hex/decimal literals, ``HW_*`` macros of
    ``hw_facts.h`` and ``<<`` (nothing else is accepted)."""
    facts = dict(re.findall(r"#define (HW_\w+) (-?\d+)\n",
                            (FIRMWARE / "basecomp" / "hw_facts.h").read_text()))
    text = re.sub(r"HW_\w+", lambda m: facts[m.group(0)], expr.strip())
    assert re.fullmatch(r"[0-9a-fA-Fx <]+", text), expr
    parts = [int(v, 0) for v in text.split("<<")]
    return parts[0] << parts[1] if len(parts) == 2 else parts[0]


def _firmware_setup() -> list[tuple[str, int, int]]:
    """(chip, register, value) of every ``i2c_write_reg`` of the drivers, in source order (the
    MPU6050's from its ``INIT_WRITES`` table of (register, value) pairs)."""
    out = []
    for chip, fname in (("MPU6050", "mpu6050.cpp"), ("HMC5883L", "hmc5883l.cpp")):
        src = (FIRMWARE / "basecomp" / fname).read_text()
        regs = {m[0]: int(m[1], 16) for m in re.findall(r"(REG_\w+) = (0x[0-9A-Fa-f]+)", src)}
        table = re.search(r"INIT_WRITES\[\]\[2\] PROGMEM = \{(.*?)\n\};", src, re.S)
        if table:
            for reg, val in re.findall(r"\{(REG_\w+), ([^}]+)\}", table.group(1)):
                out.append((chip, regs[reg], _hw_value(val)))
        for reg, val in re.findall(r"i2c_write_reg\(\w+_ADDR, (REG_\w+), (0x[0-9A-Fa-f]+)\)",
                                   src):
            out.append((chip, regs[reg], int(val, 16)))
    return out


@pytest.fixture(scope="module")
def capture():
    from thesis_lib.studies.i2c_bus import capture_bus

    return capture_bus(0.1, stream_s=0.5)


@pytest.mark.slow
def test_capture_setup_is_what_the_drivers_write(capture):
    writes = [(a.device, a.register, a.values[0]) for a in capture.setup if a.kind == "write"]
    assert writes == _firmware_setup()
    reads = [(a.device, a.names, bytes(a.values)) for a in capture.setup if a.kind == "read"]
    assert reads == [("MPU6050", ("WHO_AM_I",), b"\x68"),
                     ("HMC5883L", ("ID_A", "ID_B", "ID_C"), b"H43")]
    assert all(a.acked for a in capture.accesses)


@pytest.mark.slow
def test_capture_loop_reads_and_timing(capture):
    loop = capture.loop
    mpu = [a for a in loop if a.device == "MPU6050"]
    hmc = [a for a in loop if a.device == "HMC5883L"]
    assert all(a.kind == "read" and a.register == 0x3B and len(a.values) == 14 for a in mpu)
    assert all(a.kind == "read" and a.register == 0x03 and len(a.values) == 6 for a in hmc)
    # one MPU6050 + one HMC5883L read per 20 ms iteration (PROTOCOL.md: 50 Hz loop)
    t = [a.t for a in mpu]
    gaps = [b - a for a, b in zip(t, t[1:])]
    assert len(mpu) == len(hmc) >= 20 and all(abs(g - 0.020) < 0.001 for g in gaps)
    for a in mpu[:3]:
        tx = capture.transaction_of(a)
        assert tx.transfers[1].repeated_start and tx.transfers[1].acks[-1] is False
        assert all(tx.transfers[1].acks[:-1])


@pytest.mark.slow
def test_capture_counts_are_the_counts_the_firmware_reports(capture):
    """Every raw-count row the firmware streams (S10) is a sample decoded on the bus."""
    mpu = {tuple(i2c.sample_counts(a)[k] for k in ("ax", "ay", "az", "gx", "gy", "gz"))
           for a in capture.loop if a.device == "MPU6050"}
    hmc = {tuple(i2c.sample_counts(a)[k] for k in ("mx", "my", "mz"))
           for a in capture.loop if a.device == "HMC5883L"}
    assert len(capture.rows) >= 4
    for r in capture.rows:
        assert (r["ax"], r["ay"], r["az"], r["gx"], r["gy"], r["gz"]) in mpu
        assert (r["mx"], r["my"], r["mz"]) in hmc
