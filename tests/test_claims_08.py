"""Numbers of notebook 08's prose, recomputed on the emulated prototype (slow, lockstep).

References: the prototype driver's own byte counters of the serial link (what crossed the
9600-baud line, both ways) and the true pointing error of the runs, recomputed by the study from
the actual joints and the true base (``Arm.pointing``, the DH model).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from claim_rounding import assert_quoted
from nbclaims import claim

from thesis_lib.devices.prototype import Prototype
from thesis_lib.studies import onboard_pointing

NB = "08_onboard"
pytestmark = pytest.mark.slow


def test_characters_per_host_cycle() -> None:
    """"some 75 characters per cycle": the ``F`` query and reply, the ``U`` line and its
    acknowledgement, counted on the link over host cycles at changing base attitudes."""
    per_cycle = []
    with Prototype.open(port="emulated", lockstep=True, seed=8) as proto:
        for k in range(6):
            proto.twin.set_attitude(*np.radians([10.0 * math.sin(k), -8.0 * k / 5, 30.0 - 9 * k]))
            tx, rx = proto._tx, proto._rx
            a = proto.read_attitude()
            proto.send_joints(np.radians([a.yaw * 57.3 % 90 - 45, -30.0 + k, 20.5]), degrees=False)
            per_cycle.append(proto._tx - tx + proto._rx - rx)
    assert abs(np.mean(per_cycle) - claim(NB, "host_chars")) <= 5, per_cycle


def test_static_error_at_rest_after_the_step() -> None:
    """"once the base is at rest again (2–3 s in the short run) its median error is 1.4°, while
    the onboard arm's median is 0.5°": the notebook's short step run (3 s, settle 3 s)."""
    runs = onboard_pointing.compare([onboard_pointing.step_motion(duration_s=3.0)], settle_s=3.0)
    rest = {}
    for arch in onboard_pointing.ARCHITECTURES:
        r = runs[("step", arch)]
        rest[arch] = np.degrees(r.error[(r.t > 2.0) & (r.t < 3.0)])
    assert_quoted(np.median(rest["host"]), NB, "host_rest_deg")
    assert_quoted(np.median(rest["onboard"]), NB, "onboard_rest_deg")


def test_onboard_first_pulse_within_a_loop_and_the_frame_lead() -> None:
    """Was an ``assert`` in the notebook's latency cell: onboard, a base step reaches the first
    servo pulse within one 20 ms loop + the 6 ms frame lead (PROTOCOL.md "Main loop")."""
    runs = onboard_pointing.compare([onboard_pointing.step_motion(duration_s=3.0)],
                                    architectures=("onboard",), settle_s=3.0)
    lat = onboard_pointing.step_response(runs[("step", "onboard")], 1.0)
    assert lat["first_change_s"] <= 0.020 + 0.006
