"""Issue 18, "unconverged means unsent": ``Prototype.point`` sends no joints whose IK did not
converge or whose pointing error is above the bound (unless asked), says why, and the solver
options are validated. Scripted devices behind a pty (fast); references: the solver's own
``converged`` flag and forward kinematics (``thesis_lib.arm.ik.pointing_error``).
"""
from __future__ import annotations

import math

import pytest

from thesis_lib.arm import ik
from thesis_lib.arm.kinematics import Arm
from thesis_lib.devices.prototype import Prototype
from test_prototype import FAST, fake  # noqa: F401  (the fixture)

LEVEL = {b"F": b"F 1000 0.000000 0.000000 0.000000 0\r\n"}


def _received(d, what: bytes, wait_s: float = 1.0) -> bool:
    """Whether the fake device got ``what`` (its reader thread may be a moment behind)."""
    import time
    end = time.monotonic() + wait_s
    while what not in d.received and time.monotonic() < end:
        time.sleep(0.02)
    return what in d.received


def test_an_unconverged_solve_is_not_sent(fake):  # noqa: F811
    d = fake(replies={**LEVEL, b"U": b""})
    with Prototype.open(port=d.port, **FAST) as proto:
        res = proto.point(100.0, -0.5, solver="thesis")          # the case
    assert not res.ik.converged
    assert res.sent_deg is None and res.ack is None
    assert "did not converge" in res.unsent
    assert not _received(d, b"U", 0.3)


def test_unconverged_is_sent_only_when_asked(fake):  # noqa: F811
    d = fake(replies={**LEVEL, b"U": b""})
    with Prototype.open(port=d.port, ack=False, **FAST) as proto:
        res = proto.point(100.0, -0.5, solver="thesis", allow_unconverged=True)
        assert _received(d, b"U9999.00")          # (before the port closes)
    assert res.unsent is None and res.sent_deg is not None                          # θ1 ~ 1e4 rad, capped on the wire


def test_a_converged_solve_within_the_bound_is_sent(fake):  # noqa: F811
    d = fake(replies={**LEVEL})
    with Prototype.open(port=d.port, ack=False, **FAST) as proto:
        res = proto.point(0.0, math.radians(-60.0), solver="closed_form")
        assert _received(d, b"U")
    ey, ep = ik.pointing_error(Arm(), res.ik.theta, (0.0, math.radians(-60.0)))
    assert math.hypot(ey, ep) < math.radians(2.0)
    assert res.unsent is None


def test_a_pointing_error_above_the_bound_is_not_sent(fake):  # noqa: F811
    d = fake(replies={**LEVEL})
    with Prototype.open(port=d.port, ack=False, **FAST) as proto:
        # the thesis's stopping rule (EQM <= 5e-4) allows up to 1.8 deg: a 0.01 deg bound refuses
        res = proto.point(0.3, math.radians(-40.0), solver="thesis", max_error=math.radians(0.01))
        with pytest.raises(ValueError, match="max_error"):
            proto.point(0.0, -0.5, max_error=math.nan)
    err = math.hypot(*ik.pointing_error(Arm(), res.ik.theta, (0.3, math.radians(-40.0))))
    assert res.ik.converged and err > math.radians(0.01)
    assert "max_error" in res.unsent and not _received(d, b"U", 0.3)


@pytest.mark.parametrize("kw,name", [({"tol": math.nan}, "tol"), ({"tol": 0.0}, "tol"),
                                     ({"max_iter": math.inf}, "max_iter"),
                                     ({"max_iter": 2.5}, "max_iter"), ({"lam": math.nan}, "lam")])
def test_dls_options_are_validated(kw, name):
    with pytest.raises(ValueError, match=name):
        ik.solve_dls(Arm(), (0.1, -0.5), **kw)


def test_thesis_options_are_validated():
    for kw, name in (({"max_iter": math.inf}, "max_iter"), ({"delta": math.nan}, "delta"),
                     ({"eta": math.nan}, "eta")):
        with pytest.raises(ValueError, match=name):
            ik.solve_thesis(Arm(), (0.1, -0.5), **kw)
