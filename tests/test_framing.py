"""Protocol v3 framing (issue 18): the pure wire functions of ``thesis_lib.devices.protocol``
(no port), the driver against scripted protocol-3 devices, and a burst of hundreds of commands
at once on the emulated UNO running the real firmware (slow).

References: the checksum is checked on the NMEA 0183 example sentence of the standard's
documentation (``$GPGGA,...*47``) and with ``functools.reduce(operator.xor, ...)``; the
acknowledgement rule with ``fractions.Fraction`` and ``math.trunc`` (PROTOCOL.md "U"); the
burst's verdict with the commands actually sent and the servo pulses the harness decoded.
"""
from __future__ import annotations

import collections
import functools
import math
import operator
from fractions import Fraction

import numpy as np
import pytest

from thesis_lib.devices import protocol as wire
from thesis_lib.devices.prototype import AckMismatchError, GarbledReplyError, Prototype
from test_prototype import FAST, fake  # noqa: F401  (the fixture)


def _xor(text: str) -> str:
    return f"{functools.reduce(operator.xor, text.encode(), 0):02X}"


# ----------------------------------------------------------------------------- pure functions
def test_checksum_is_nmea_0183():
    # the NMEA documentation's GGA example: "$GPGGA,123519,...,M,,*47"
    assert wire.checksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,") == "47"
    for text in ("U45 -45 30", "V1", "T-90.00 60.00", "U 45 -45 30 0"):
        assert wire.checksum(text) == _xor(text)


def test_frame_and_unframe():
    assert wire.frame("U45 -45 30", True) == b"U45 -45 30*" + _xor("U45 -45 30").encode() + b"\n"
    assert wire.frame("U45 -45 30", False) == b"U45 -45 30\n"
    with pytest.raises(ValueError, match="no"):
        wire.frame("U1 2 3\nU4 5 6", True)
    body = "U 45 -45 30 0"
    assert wire.unframe(f"{body}*{_xor(body)}") == (body, True)
    assert wire.unframe(f"{body}*{_xor(body).lower()}") == (body, True)
    assert wire.unframe(body) == (body, False)
    with pytest.raises(GarbledReplyError, match="checksum"):
        wire.unframe("U 5 -45 30 0*" + _xor(body))          # a reply that lost a byte


def _ref_ack(values: list[str]) -> tuple[tuple[int, ...], int]:
    applied, mask = [], 0
    for i, v in enumerate(values):
        t = math.trunc(Fraction(v))
        c = max(-90, min(90, t))
        applied.append(c)
        mask |= (c != t) << i
    return tuple(applied), mask


@pytest.mark.parametrize("values", [["45", "-45", "30"], ["90.7", "-90.9", "0.99999999"],
                                    ["100", "-5", "-300"], ["-9999.00", "9999.00", "-0.50"],
                                    ["-20.9", "+.5", "7."]])
def test_expected_ack_follows_the_truncation_and_clamp_rule(values):
    ack = wire.expected_ack("U" + " ".join(values) + "*00")
    assert (ack.applied_deg, ack.clamped) == _ref_ack(values)


def test_status_parses_protocol_2_and_3():
    old = wire.parse_status("Q 0 8 100 1 20000 0 2")
    assert old.clamps == 2 and old.rx_lost is None
    new = wire.parse_status("Q 256 256 100 1 20000 0 2 17 0 0 0")
    assert new.rx_lost == 17 and new.i2c_nacks == 0 and new.faults == ["SATURATED"]
    assert wire.parse_status("Q 0 0 1 2 3 4 5 6") is None          # neither 7 nor 11 fields


# ----------------------------------------------------------------------------- driver (fake device)
V3 = b"I basecomp 1.2.0 proto=3 loop_hz=50 baud=9600\r\n"


def _line(text: str) -> bytes:
    return f"{text}*{_xor(text)}".encode()


def test_driver_sends_checksums_and_checks_the_acknowledgement(fake):  # noqa: F811
    u = "U45.00 -45.00 30.00"
    d = fake(replies={b"I": V3, _line("V1") + b"\n": _line("V 1") + b"\r\n",
                      _line(u) + b"\n": _line("U 45 -45 30 0") + b"\r\n"})
    with Prototype.open(port=d.port, **FAST) as proto:
        ack = proto.send_joints([45, -45, 30], degrees=True)
    assert ack.applied_deg == (45, -45, 30)
    assert _line("V1") + b"\n" in d.received and _line(u) + b"\n" in d.received


@pytest.mark.parametrize("reply", [_line("U 5 -45 30 0"),            # the splice of issue 18
                                   _line("U 45 -45 90 4")])
def test_an_acknowledgement_of_another_command_raises(fake, reply):  # noqa: F811
    u = "U45.00 -45.00 30.00"
    d = fake(replies={b"I": V3, _line("V1") + b"\n": _line("V 1") + b"\r\n",
                      _line(u) + b"\n": reply + b"\r\n"})
    with Prototype.open(port=d.port, **FAST) as proto:
        with pytest.raises(AckMismatchError, match=r"\(45, -45, 30\)"):
            proto.send_joints([45, -45, 30], degrees=True)


def test_a_reply_that_fails_its_checksum_or_lacks_it_raises(fake):  # noqa: F811
    u = "U45.00 -45.00 30.00"
    d = fake(replies={b"I": V3, _line("V1") + b"\n": _line("V 1") + b"\r\n",
                      _line(u) + b"\n": b"U 45 -45 30 0*00\r\n",
                      _line("U1.00 2.00 3.00") + b"\n": b"U 1 2 3 0\r\n"})
    with Prototype.open(port=d.port, **FAST) as proto:
        with pytest.raises(GarbledReplyError, match="checksum"):
            proto.send_joints([45, -45, 30], degrees=True)
        with pytest.raises(GarbledReplyError, match="lacks the checksum"):
            proto.send_joints([1, 2, 3], degrees=True)


# ----------------------------------------------------------------------------- burst (emulated UNO)
BURST = 500
"""Commands written at once (issue 18: 500 x ``U45 -45 30`` in V1 mode)."""


@pytest.mark.slow
@pytest.mark.parametrize("checksummed", [False, True])
def test_burst_never_executes_a_command_nobody_sent(tmp_path, checksummed):
    """500 commands written at once to the lockstep emulation (5.5 kB: 90x the firmware's
    receive buffer and past the harness's old 4 kB buffer): the firmware drops what it cannot
    hold, but every acknowledgement is of the command sent, every servo pulse is 0 deg (boot)
    or the commanded angle, the drops are counted (Q rx_lost) and the link works afterwards."""
    log = tmp_path / "servo.log"
    sent = "U45 -45 30"
    data = (wire.frame(sent, checksummed)) * BURST
    with Prototype.open("emulated", lockstep=True, seed=5, servo_log=log) as p:
        p._write(data)                               # all at once, as a careless host does
        quiet, got = 0, bytearray()
        while quiet < 2:                             # until 2 s without a byte
            n = len(p._buf)
            p._advance(1.0)
            quiet = quiet + 1 if len(p._buf) == n else 0
        got, _ = bytes(p._buf), p._buf.clear()
        lines = [ln for ln in got.decode("ascii").split("\r\n") if ln]
        status = p.status()
        after = p.send_joints([10, 20, -30], degrees=True)
        stats = p.twin.stats()
    kinds = collections.Counter(wire.unframe(ln)[0] for ln in lines)
    print(f"burst checksummed={checksummed}: {dict(kinds)}, rx_lost={status.rx_lost}")
    acks = [ln for ln in kinds if ln.startswith("U")]
    assert acks == ["U 45 -45 30 0"], kinds                    # nothing but the command sent
    allowed = {"U 45 -45 30 0", "E 9 U overrun", "E 9 ? overrun", "E 5 U timeout"}
    assert set(kinds) <= allowed, kinds
    assert kinds["U 45 -45 30 0"] >= 50 and status.rx_lost > 0
    assert after.applied_deg == (10, 20, -30)
    assert int(stats.get("rx_undelivered", 0)) == 0
    # every decoded pulse within 1.5 deg (interrupt-latency jitter of the decoded edges: a
    # few us, 1 deg = 10.3 us) of 0 (boot), the burst's angle or the one sent after it
    rows = np.loadtxt(log, comments="#", ndmin=2)
    for ch, ok in ((1, [0, 45, 10]), (2, [0, -45, 20]), (3, [0, 30, -30])):
        j = rows[rows[:, 1] == ch, 4]
        off = np.min(np.abs(j[:, None] - np.array(ok)[None, :]), axis=1)
        assert j.size > 100 and off.max() < 1.5, (ch, j[off >= 1.5][:5])


@pytest.mark.slow
def test_harness_takes_far_more_than_its_old_4k_buffer():
    """The lockstep harness used to drop what did not fit its 4096-byte buffer without
    counting it, and a run waiting for those bytes never came back. 20 kB written at once:
    the run waits for all of them, gets them, and reports nothing undelivered."""
    import os

    from thesis_lib.devices.twin import Twin
    with Twin(lockstep=True) as tw:
        fd = os.open(tw.port, os.O_RDWR | os.O_NOCTTY)
        try:
            tw.wait_for(lambda: len(tw.resets) > 0, 60.0, "reset on open")
            data = b"xyz\n" * 5000
            n = 0
            while n < len(data):
                n += os.write(fd, data[n:])
            t = tw.run(0.5, host_bytes=len(data))
            assert t > 0 and int(tw.last_run["rx"]) == len(data)
            assert int(tw.last_run["undelivered"]) == 0
        finally:
            os.close(fd)
