"""The onboard-vs-host study (``thesis_lib.studies.onboard_pointing``, notebook 08).

References independent of the study's code: Appendix B's Case II trajectory and BROAD's ground
truth as loaded by ``thesis_lib.data.datasets``; the I2C bit arithmetic written out; a run's true error
recomputed here from its actual joints and true base by ``Arm.pointing`` (the DH model); the
9600-baud link's byte time as a lower bound of a host cycle; hand-made runs with known answers
for the step latencies. Runs on the emulated prototype are lockstep and marked slow.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from thesis_lib.data import datasets
from thesis_lib.arm.kinematics import Arm
from thesis_lib.studies import onboard_pointing
from thesis_lib.studies.case2 import case2_base_trajectory


def test_motions_are_their_sources() -> None:
    m = onboard_pointing.case2_motion(step_s=0.2)
    k, yaw, pitch, roll = case2_base_trajectory(70)
    assert np.allclose(m.t, 0.2 * k) and np.array_equal(m.yaw, yaw)
    assert np.array_equal(m.pitch, pitch) and np.array_equal(m.roll, roll)
    s = onboard_pointing.step_motion((10.0, -5.0, 30.0), at_s=1.0, duration_s=3.0)
    assert np.allclose(np.degrees(s.at([0.5, 0.9999, 1.01, 2.9])),
                       [[0, 0, 0], [0, 0, 0], [10, -5, 30], [10, -5, 30]], atol=1e-6)
    b = onboard_pointing.broad_motion("broad07", start_s=70.0, duration_s=5.0, rate_hz=50.0)
    tr = datasets.load_broad("broad07")
    sel = (tr.t >= tr.t[0] + 70.0) & (tr.t <= tr.t[0] + 75.0) & tr.valid
    t = tr.t[sel] - tr.t[sel][0]
    ref = np.unwrap(tr.rpy[sel], axis=0)
    ref[:, 2] -= ref[0, 2]
    inside = t < b.t[-1]
    got = b.at(t[inside])
    # resampling at 50 Hz of a 286 Hz truth: within the motion over one 20 ms step
    assert np.max(np.abs(got - ref[inside])) < math.radians(2.0)
    assert b.duration == pytest.approx(5.0, abs=0.05)
    with pytest.raises(ValueError, match="at_s"):
        onboard_pointing.step_motion(at_s=5.0, duration_s=3.0)


def test_i2c_correction_is_bits_times_bit_time() -> None:
    assert onboard_pointing.I2C_BITS_PER_LOOP == 26 * 9 + 6
    assert onboard_pointing.i2c_real_cycles(240, 100_000) == pytest.approx(240 * 10e-6 * 16e6)
    assert onboard_pointing.i2c_real_cycles(240, 400_000) == pytest.approx(240 * 2.5e-6 * 16e6)


def _fake_run(change_at: float, settle_at: float) -> onboard_pointing.ArchRun:
    """Pulses at 50 Hz, 1.0 deg on servo 1 until change_at, then 5 deg; actual joints reach the
    closed-form solution of the new base at settle_at."""
    motion = onboard_pointing.step_motion((0.0, 0.0, 20.0), at_s=1.0, duration_s=4.0)
    from thesis_lib.arm import ik
    arm = Arm()
    sol = ik.solve_closed_form(arm, (0.0, -math.radians(60)), tuple(motion.at([4.0])[0]),
                               theta0=(0.0, 0.0, 0.0)).theta
    t = np.arange(0.0, 4.0, 0.01)
    actual = np.where((t >= settle_at)[:, None], sol, sol + math.radians(3.0))
    pt = np.repeat(np.arange(0.0, 4.0, 0.02), 3)
    ch = np.tile([1, 2, 3], len(pt) // 3)
    jd = np.where((ch == 1) & (pt >= change_at), 5.0, 1.0)
    return onboard_pointing.ArchRun("onboard", motion, (0.0, math.radians(60)), t, np.zeros_like(t),
                           actual, actual, np.zeros((len(t), 3)),
                           {"t": pt, "servo": ch, "joint_deg": jd})


def test_step_response_on_a_hand_made_run() -> None:
    lat = onboard_pointing.step_response(_fake_run(change_at=1.031, settle_at=2.5), 1.0)
    assert lat["first_change_s"] == pytest.approx(0.04, abs=1e-9)   # first pulse at 1.04 s
    assert lat["within_deg_s"] == pytest.approx(1.5, abs=0.011)


@pytest.mark.slow
def test_cycle_budget_on_the_real_elf() -> None:
    rows = {r["phase"]: r for r in onboard_pointing.cycle_budget("onboard", seconds=1.0)}
    assert {"sensors", "attitude", "filters", "ik", "serial", "idle"} <= set(rows)
    busy = rows.pop("loop (busy)")
    assert busy["i2c_hz"] == pytest.approx(400_000)                 # TWBR 12 in onboard mode
    # the phases tile the 20 ms loop (320 000 cycles at 16 MHz)
    assert sum(r["emulated_mean"] for r in rows.values()) == pytest.approx(320_000, rel=2e-3)
    s = rows["sensors"]
    assert s["real_mean"] - s["emulated_mean"] == pytest.approx(240 * (40 - 16))
    host = {r["phase"]: r for r in onboard_pointing.cycle_budget("host", seconds=1.0)}
    assert "ik" not in host and host["loop (busy)"]["i2c_hz"] == pytest.approx(100_000)


@pytest.mark.slow
@pytest.mark.parametrize("arch", onboard_pointing.ARCHITECTURES)
def test_run_true_error_is_forward_kinematics_and_host_cycle_bounded_by_the_link(arch) -> None:
    run = onboard_pointing.run_architecture(arch, onboard_pointing.step_motion(duration_s=3.0), settle_s=3.0)
    arm = Arm()
    tv = np.array([math.cos(run.target[1]), 0.0, math.sin(run.target[1])])   # yaw_e = 0
    idx = np.arange(0, len(run.t), 25)
    for i in idx:
        ye, pe = arm.pointing(run.actual[i], tuple(run.base[i]))     # (roll, pitch, yaw)
        d = np.array([math.cos(ye) * math.cos(pe), math.sin(ye) * math.cos(pe), -math.sin(pe)])
        assert run.error[i] == pytest.approx(math.acos(np.clip(d @ tv, -1, 1)), abs=1e-3)
    assert np.allclose(run.base[-1], np.radians([15.0, -10.0, 20.0]), atol=1e-6)
    assert math.degrees(run.error[-1]) < 1.5 if arch == "onboard" else math.degrees(run.error[-1]) < 3
    if arch == "host":
        # F (1 + 43 bytes) + U line (~18) + its acknowledgement (~13) at 1.14 ms per byte
        assert np.median(run.host_cycles) >= 70 * 1.14e-3
        assert run.solves is None
    else:
        assert run.host_cycles is None and run.solves >= 0.9 * 50 * 4.0
