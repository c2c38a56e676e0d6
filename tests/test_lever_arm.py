"""Lever-arm compensation (issue 19): the firmware's ``lever_arm.cpp`` against its Python
mirror (``thesis_lib.sensors.lever_arm``) on shared vectors, and the mirror against the
analytic rigid-body model (``ShipMotion.specific_force`` at the sensor and at the motion
centre): independent of both implementations."""
from __future__ import annotations

import subprocess

import numpy as np
import pytest

from thesis_lib.data import sea
from thesis_lib.sensors import lever_arm




def _run_c(hostcheck, r, dt, acc, gyr):
    rows = [" ".join(f"{v:.9g}" for v in r)]
    rows += [" ".join(f"{v:.9g}" for v in (d, *a, *g)) for d, a, g in zip(dt, acc, gyr)]
    out = subprocess.run([str(hostcheck), "lever"], input="\n".join(rows) + "\n",
                         capture_output=True, text=True, check=True).stdout
    v = np.array([[float(x) for x in ln.split()] for ln in out.splitlines()])
    return v[:, :3], v[:, 3:]


def test_c_matches_python_mirror(hostcheck) -> None:
    rng = np.random.default_rng(19)
    n = 400
    acc = (rng.normal(0, 0.3, (n, 3)) + [0, 0, 1]).astype(np.float32)
    gyr = np.cumsum(rng.normal(0, 0.05, (n, 3)), axis=0).astype(np.float32)  # smooth-ish rates
    dt = rng.uniform(0.018, 0.022, n).astype(np.float32)
    r = np.array([1.5, -2.0, 15.0], dtype=np.float32)
    a_c, al_c = _run_c(hostcheck, r, dt, acc, gyr)
    a_py, al_py = lever_arm.compensate(acc, gyr, dt, r, return_alpha=True)
    assert np.max(np.abs(al_c - al_py)) < 1e-4 * (1 + np.max(np.abs(al_py)))
    assert np.max(np.abs(a_c - a_py)) < 2e-5
    # and the correction is not nothing: tens of mg at 15 m
    assert np.max(np.abs(a_py - acc)) > 0.05


def test_zero_lever_arm_is_bit_for_bit_unchanged(hostcheck) -> None:
    rng = np.random.default_rng(7)
    acc = rng.normal(0, 1, (50, 3)).astype(np.float32)
    gyr = rng.normal(0, 1, (50, 3)).astype(np.float32)
    a_c, al_c = _run_c(hostcheck, [0.0, 0.0, 0.0], np.full(50, 0.02), acc, gyr)
    assert np.array_equal(a_c.astype(np.float32), acc) and not np.any(al_c)
    assert np.array_equal(lever_arm.compensate(acc, gyr, 0.02, (0, 0, 0)), acc)


@pytest.mark.parametrize("motion", ["envelope", 6])
def test_compensation_recovers_the_motion_centre(motion) -> None:
    """Specific force at (0.5, -1, 15) m compensated with the gyro's rates gives the specific
    force at the motion centre: with a plain difference (tau 0) at 200 Hz to 1 % of the lever
    effect (0.2-0.3 % measured); with the firmware's low-pass at 50 Hz the residual is its lag,
    below 15 % (10-12 % measured)."""
    m = sea.ShipMotion.envelope() if motion == "envelope" else sea.for_sea_state(6, seed=3)
    r = (0.5, -1.0, 15.0)
    for dt, tau, bound in ((0.005, 0.0, 0.01), (0.02, lever_arm.TAU_ALPHA_S, 0.15)):
        t = np.arange(0.0, 30.0, dt)
        f_r, w = m.imu(t, r)
        f_0 = m.specific_force(t, (0.0, 0.0, 0.0))
        got = lever_arm.compensate(f_r / lever_arm.G0, w, dt, r, tau_alpha_s=tau)
        k = t > 2.0
        effect = np.sqrt(np.mean((f_r - f_0)[k] ** 2))
        resid = np.sqrt(np.mean((got * lever_arm.G0 - f_0)[k] ** 2))
        assert effect > 0.1                      # m/s²: the lever arm matters at 15 m
        assert resid < bound * effect, (motion, dt, resid, effect)


def test_lever_terms_are_finite_differences_of_the_position() -> None:
    """``lever_terms`` is the acceleration of the point r relative to the centre: the second
    difference of R(t) r in the world frame, turned into the body frame."""
    from thesis_lib.core import angles

    m = sea.ShipMotion.envelope()
    r = np.array([2.0, 1.0, 12.0])
    h = 1e-3
    t = np.array([3.0, 7.1, 11.3])
    tt = np.concatenate([t - h, t, t + h])
    att = m.attitude(tt)
    R = angles.zyx_matrices(roll=att[:, 0], pitch=att[:, 1], yaw=att[:, 2]).reshape(-1, 3, 3)
    p = R @ r
    n = len(t)
    acc_world = (p[2 * n:] - 2 * p[n:2 * n] + p[:n]) / h ** 2
    acc_body = np.einsum("nji,nj->ni", R[n:2 * n], acc_world)
    f_r, w = m.imu(t, r)
    f_0 = m.specific_force(t, (0, 0, 0))
    alpha = (m.angular_rate(t + h) - m.angular_rate(t - h)) / (2 * h)
    assert np.allclose(lever_arm.lever_terms(w, alpha, r), acc_body, atol=1e-4)
    assert np.allclose(f_r - f_0, acc_body, atol=1e-4)


def test_bad_lever_arm_is_named() -> None:
    with pytest.raises(ValueError, match="lever_arm_m"):
        lever_arm.compensate(np.zeros((2, 3)), np.zeros((2, 3)), 0.02, (0, 0, float("nan")))
