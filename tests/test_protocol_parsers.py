"""The reply parsers of ``thesis_lib.devices.protocol`` (pure functions, no port) on the replies
the firmware's own protocol code gives: ``firmware/basecomp/protocol.cpp`` built for the host
(``hostcheck proto``, fixed telemetry: roll 0.25, pitch -1.5, yaw 3.0, t 12.345678 s,
loops 42, overruns 1, dt 20000 us, dropped 3, rx_lost 4, i2c 5, 6, 7), checksummed and bare.
"""
from __future__ import annotations

import math

import pytest

from thesis_lib.devices import protocol as wire
from test_firmware import _run, host  # noqa: F401  (the fixture)


def _replies(sent: bytes, flags: int = 0) -> list[str]:
    out = _run("proto", str(flags), data=f"0 {sent.hex()}\n")
    return [ln for ln in out.split("\r\n") if ln and not ln.startswith("#")]


def _framed(line: str) -> bytes:
    return wire.frame(line, True)


def test_read_replies(host):  # noqa: F811
    r, f, i, q = _replies(b"RFIQ")
    assert wire.parse_thesis_read(r, 1.0).base == (0.25, -1.5, 3.0)
    a = wire.parse_attitude(f, 2.0)
    assert (a.t_us, a.flags, a.host_time) == (12345678, 0, 2.0)
    assert a.base == pytest.approx((0.25, -1.5, 3.0), abs=1e-6)
    ident = wire.parse_identity(i)
    assert ident["name"] == "basecomp" and int(ident["proto"]) == wire.PROTOCOL_VERSION
    st = wire.parse_status(q)
    assert (st.loops, st.overruns, st.dt_us, st.dropped, st.rx_lost) == (42, 1, 20000, 3, 4)
    assert (st.i2c_timeouts, st.i2c_nacks, st.bus_clears) == (5, 6, 7)
    # the other parsers refuse these lines
    for parse in (wire.parse_status, wire.parse_joint_ack, wire.parse_target, wire.parse_error):
        assert parse(f) is None


def test_flagged_replies(host):  # noqa: F811
    e, f, q = _replies(b"RFQ", flags=256 | 8)
    assert wire.parse_error(e) == (7, "R", "fault")
    assert wire.parse_attitude(f, 0.0).faults == ["HMC_NACK", "SATURATED"]
    assert wire.parse_status(q).latched_faults == ["HMC_NACK", "SATURATED"]


def test_checksummed_command_replies(host):  # noqa: F811
    sent = b"".join(_framed(c) for c in ("V1", "U100 -5 -300", "T-90 60", "S5", "O1", "U1 2"))
    lines = _replies(sent + b"P")
    bodies = []
    for ln in lines[:-1]:
        body, summed = wire.unframe(ln)        # each reply carries a valid *hh
        assert summed, ln
        bodies.append(body)
    v, u, t, s, o, e = bodies
    assert wire.parse_echo("V", 1)(v) == 1 and wire.parse_echo("S", 5)(s) == 5
    assert wire.parse_echo("O", 1)(o) == 1 and wire.parse_echo("O", 0)(o) is None
    ack = wire.parse_joint_ack(u)
    assert ack == wire.expected_ack("U100 -5 -300") and ack.clamped_joints == [1, 3]
    assert wire.parse_target(t) == pytest.approx((-math.pi / 2, math.radians(60)))
    assert wire.parse_error(e) == (3, "U", "count")
    p = wire.parse_onboard_status(lines[-1], 0.0)             # P takes no checksum
    assert p.onboard and p.target == pytest.approx((-math.pi / 2, math.radians(60)))


def test_rows_and_damaged_lines(host):  # noqa: F811
    assert wire.is_row("1000,1,2,3,4,5,6,7,8,9,1") and not wire.is_row("1000,1,2")
    bad = _replies(b"U45 -45 30*00\n")
    assert bad == ["E 8 U checksum"] and wire.unframe(bad[0]) == ("E 8 U checksum", False)
