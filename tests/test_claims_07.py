"""Numbers quoted in notebook 07's prose, recomputed on the emulated prototype (slow).

The emulation runs in lockstep, so each run is a function of its seed: the test repeats the
notebook's runs (a fresh prototype, seed 2016, for Table 6; another for Case II and the step
latencies) and compares with the numbers the prose quotes. References: the forward kinematics
of ``kinematics.Arm`` on the true base, the harness's servo decoding, the Arduino ``Servo``
pulse convention.
"""
from __future__ import annotations

import math
import os

import numpy as np
import pytest
from claim_rounding import assert_quoted

from thesis_lib.devices import twin
from thesis_lib.devices.prototype import Prototype
from thesis_lib.studies import table6
from thesis_lib.studies.hil import case2_experiment, step_latency
from thesis_lib.studies.table6 import table6_experiment

NB = "07_prototype"
SEED = 2016
pytestmark = pytest.mark.slow


def test_pulse_range() -> None:
    assert_quoted(twin.SERVO_MIN_US, NB, "pulse_min_us")
    assert_quoted(twin.SERVO_MAX_US, NB, "pulse_max_us")
    assert twin.joint_from_width(twin.SERVO_MIN_US) == 90 and twin.joint_from_width(2400) == -90


@pytest.fixture(scope="module")
def table6_rows() -> list[dict]:
    with Prototype.open(port="emulated", lockstep=True, seed=SEED) as bench:
        return table6_experiment(bench)


def test_table6(table6_rows: list[dict]) -> None:
    assert [r["pose"] for r in table6_rows] == [1, 2, 3, 4]
    assert all(r["ik_converged"] for r in table6_rows)
    assert_quoted(max(r["error_deg"] for r in table6_rows), NB, "table6_max_error")
    assert_quoted(table6_rows[3]["theta1"], NB, "pose4_theta1")
    # a converged solver with rounding leaves only the servos' 1° steps (+ the filters)
    assert all(r["dls_round"] < 1.5 for r in table6.pointing_by_solver(table6_rows))
    both = table6.theta1_insensitivity(table6_rows[3])
    assert abs(both["thesis"][1] - both["emulated"][1]) < 1.5


@pytest.fixture(scope="module")
def hil_runs(tmp_path_factory) -> dict:
    log = os.path.join(tmp_path_factory.mktemp("hil"), "servo.log")
    with Prototype.open(port="emulated", lockstep=True, ack=False, seed=SEED,
                        servo_log=log) as hil:
        hil.twin.profile(reset=True)
        run = case2_experiment(hil, step_s=0.15, read="R", ik_time_s=0.001)
        prof = hil.twin.profile()
        lat = step_latency(hil, [(0.0, 0.0, 20.0), (0.0, 0.0, 0.0)], hold_s=3.0, read="R",
                           ik_time_s=0.001)
        slow = step_latency(hil, [(0.0, 0.0, 20.0)], hold_s=6.0, read="R", ik_time_s=1.0)[0]
    return {"run": run, "profile": prof, "lat": lat, "slow": slow}


def test_case2_cycle_and_lag(hil_runs: dict) -> None:
    run = hil_runs["run"]
    cycle = np.median([c["dev_total"] for c in run.cycles])
    assert_quoted(cycle, NB, "cycle_ms", scale=1e3)
    assert_quoted(run.lag_s, NB, "lag_ms", scale=1e3)
    assert np.degrees(run.ideal_error.max()) < 2.5            # "within the servos' 1° steps"
    assert np.degrees(run.error.mean()) > np.degrees(run.ideal_error.mean())
    assert abs(hil_runs["profile"].loop_mean / 16e3 - 20.0) < 0.05
    # the notebook's exercise: rate × lag is the right order of the measured peak error
    assert 0.5 < 60.0 * run.lag_s / math.degrees(run.error.max()) < 1.5


def test_step_latency(hil_runs: dict) -> None:
    lat, slow = hil_runs["lat"], hil_runs["slow"]
    assert_quoted(lat[0]["settled_s"], NB, "settle_s")
    assert all(0.02 < step["first_s"] < 0.5 and step["settled_s"] > 1.0 for step in lat)
    assert slow["first_s"] > 1.0 + lat[0]["first_s"] - 0.1    # a 1 s IK delays the servos > 1 s


def test_servo_frame_period() -> None:
    """"every 20 ms": the period of the pulses the harness decodes from the firmware's pins."""
    with Prototype.open(port="emulated", lockstep=True, seed=SEED) as bench:
        from thesis_lib.devices.prototype import wait_device

        wait_device(bench, 1.0)
        s = bench.twin.servo()
    for k in (1, 2, 3):
        assert_quoted(s[f"period{k}"] / 1000.0, NB, "frame_ms")


def test_the_firmware_sees_the_base() -> None:
    """Was an ``assert`` in the notebook's first prototype cell: after 6 s of device time the
    firmware's filtered attitude is within 1° (roll, pitch) and 1.5° (yaw) of the set one."""
    from thesis_lib.devices.prototype import wait_device

    set_deg = np.array([10.0, -5.0, 30.0])
    with Prototype.open(port="emulated", lockstep=True, seed=SEED) as bench:
        bench.twin.set_attitude(*np.radians(set_deg))
        wait_device(bench, 7.0)
        a = bench.read_attitude()
    got = np.degrees([a.roll, a.pitch, a.yaw])
    assert np.all(np.abs(got - set_deg) < [1.0, 1.0, 1.5]), got
