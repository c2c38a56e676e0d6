"""``Prototype.point_onboard`` / ``onboard_status`` / ``leave_onboard`` (protocol 2): scripted
devices behind a pty (the replies written from PROTOCOL.md), and the emulated board (slow)."""
from __future__ import annotations

import math

import pytest

from thesis_lib.devices.prototype import DeviceError, Prototype, PrototypeError
from test_prototype import FAST, fake  # noqa: F401  (the fixture)

V2 = {b"I": b"I basecomp 1.1.0 proto=2 loop_hz=50 baud=9600\r\n"}


def test_point_onboard_sends_t_and_returns_the_accepted_values(fake):  # noqa: F811
    d = fake(replies={**V2, b"T-90.00 60.00\n": b"T -90.00 60.00\r\n",
                      b"P": b"P 1 -90.00 60.00 8 -90.00 27.50 27.50 1234\r\n"})
    with Prototype.open(port=d.port, **FAST) as proto:
        got = proto.point_onboard(1.5 * math.pi, math.radians(60.0))   # yaw wrapped: -90 deg
        assert got == pytest.approx((-math.pi / 2, math.radians(60.0)))
        st = proto.onboard_status()
    assert b"T-90.00 60.00\n" in d.received
    assert st.onboard and st.solves == 1234 and st.flag_names == ["RESTORED"]
    assert st.target == pytest.approx((-math.pi / 2, math.radians(60)))
    assert st.theta == pytest.approx(tuple(math.radians(v) for v in (-90.0, 27.5, 27.5)))


def test_a_rejected_t_names_the_reply_and_the_line(fake):  # noqa: F811
    d = fake(replies={**V2, b"T0.00 95.00\n": b"E 4 T range\r\n"})
    with Prototype.open(port=d.port, **FAST) as proto:
        with pytest.raises(DeviceError, match=r"E 4 T range in reply to 'T0.00 95.00'"):
            proto.point_onboard(0.0, math.radians(95.0))


def test_a_protocol_1_board_has_no_onboard_mode(fake):  # noqa: F811
    d = fake()                                            # I basecomp 1.0.0 proto=1
    with Prototype.open(port=d.port, **FAST) as proto:
        with pytest.raises(PrototypeError, match=r"needs basecomp protocol 2.*proto=1"):
            proto.point_onboard(0.0, 1.0)
    assert b"T" not in d.received.replace(b"I", b"")


def test_leave_onboard_sends_the_last_onboard_joints(fake):  # noqa: F811
    d = fake(replies={**V2, b"P": b"P 1 0.00 60.00 0 3.09 27.37 27.37 304\r\n",
                      b"U3.09 27.37 27.37\n": b"U 3 27 27 0\r\n"})
    with Prototype.open(port=d.port, **FAST) as proto:
        ack = proto.leave_onboard()
    assert ack.applied_deg == (3, 27, 27) and b"U3.09 27.37 27.37\n" in d.received


@pytest.mark.slow
def test_point_onboard_on_the_emulated_board() -> None:
    with Prototype.open(port="emulated", lockstep=True, attitude=(0.2, -0.1, 0.4)) as proto:
        assert proto.point_onboard(0.0, math.radians(45.0)) == pytest.approx((0.0, math.radians(45)))
        proto.wait_device(6.0)
        st = proto.onboard_status()
        assert st.onboard and st.solves > 250 and st.flags & 1 == 0
        assert math.degrees(proto.twin.truth()["error"]) < 1.5
        proto.leave_onboard()
        assert not proto.onboard_status().onboard
