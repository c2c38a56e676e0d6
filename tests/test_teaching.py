"""The teaching filters of notebook 10 (``orientation.teaching``) against independent references:
``ahrs`` 0.4.0's Mahony and Madgwick and VQF 2.1.2's rest detector and bias on the same BROAD
samples, scipy's rotations, the textbook one-axis complementary filter, the first-order
low-pass's gain formula, and BROAD's motion-capture truth."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from thesis_lib.estimators.orientation import error_angles, packages, quat, teaching
from thesis_lib.studies import estimators as study


def _deg_between(a, b) -> np.ndarray:
    return np.degrees(quat.angle(quat.multiply(a, quat.conjugate(b))))


@pytest.fixture(scope="module")
def fast() -> tuple:
    """Trial 07 (fast rotation), 2000 samples at 285.7 Hz from its movement phase."""
    d = study.trial_data("broad07", 1)
    sl = slice(3000, 5000)
    return d.gyr[sl], d.acc[sl], d.mag[sl], d.rate_hz, d.trial.quat[sl]


def test_exp_step_is_scipys_rotation_vector() -> None:
    rng = np.random.default_rng(10)
    for w in rng.normal(size=(5, 3)):
        x, y, z, s = Rotation.from_rotvec(w * 0.02).as_quat()
        assert np.allclose(teaching.exp_step(w, 0.02), [s, x, y, z], atol=1e-12)
    assert np.array_equal(teaching.exp_step([0.0, 0.0, 0.0], 0.02), [1.0, 0.0, 0.0, 0.0])


def test_gyro_only_follows_the_truth_for_a_second(fast) -> None:
    gyr, _, _, rate, truth = fast
    q = teaching.gyro_only(gyr[1:287], rate, q0=truth[0])
    assert _deg_between(q, truth[1:287]).max() < 2.0
    # body rates: the same as composing scipy rotations on the right
    r = Rotation.from_quat(np.roll(truth[0], -1))
    for w in gyr[1:287]:
        r = r * Rotation.from_rotvec(w / rate)
    x, y, z, s = r.as_quat()
    assert _deg_between(q[-1], [s, x, y, z]) < 1e-9


def test_complementary_about_one_axis_is_the_textbook_filter() -> None:
    """Roll only: θ ← (1 − k)(θ + ω Δt) + k θ_acc with k = Δt/τ, θ_acc = atan2(a_y, a_z)."""
    rng = np.random.default_rng(3)
    rate, tau, n = 50.0, 0.5, 400
    roll = 0.6 * np.sin(np.arange(n) / rate * 2.0)
    omega = np.gradient(roll, 1 / rate) + 0.05 + rng.normal(0, 0.02, n)     # biased, noisy gyro
    theta_acc = roll + rng.normal(0, 0.05, n)
    acc = np.stack([np.zeros(n), np.sin(theta_acc), np.cos(theta_acc)], axis=1)
    gyr = np.stack([omega, np.zeros(n), np.zeros(n)], axis=1)
    q = teaching.complementary(gyr, acc, None, rate, tau_acc=tau, q0=[1.0, 0.0, 0.0, 0.0])
    k, theta, want = 1 / (rate * tau), 0.0, []
    for w, ta in zip(omega, theta_acc):
        theta = (1 - k) * (theta + w / rate) + k * ta
        want.append(theta)
    assert np.allclose(quat.to_zyx(q)[:, 0], want, atol=1e-9)


def test_complementary_with_slow_corrections_is_gyro_only(fast) -> None:
    gyr, acc, mag, rate, truth = fast
    slow = teaching.complementary(gyr, acc, mag, rate, tau_acc=1e12, tau_mag=1e12, q0=truth[0])
    assert _deg_between(slow, teaching.gyro_only(gyr, rate, truth[0])).max() < 1e-6
    fused = teaching.complementary(gyr, acc, mag, rate, q0=truth[0])
    incl = np.degrees(error_angles(fused, truth)["inclination"])
    assert np.sqrt(np.mean(incl ** 2)) < 2.0


@pytest.mark.parametrize("with_mag", [False, True])
def test_mahony_is_ahrs_mahony(fast, with_mag: bool) -> None:
    from ahrs.filters import Mahony

    gyr, acc, mag, rate, truth = fast
    m = mag if with_mag else None
    ref = Mahony(gyr=gyr, acc=acc, mag=m, frequency=rate, q0=truth[0])
    mine, bias = teaching.mahony(gyr[1:], acc[1:], None if m is None else m[1:], rate,
                                 q0=truth[0], return_bias=True)
    assert _deg_between(mine, ref.Q[1:]).max() < 1e-6
    assert np.allclose(bias[-1], ref.b, atol=1e-9)


def test_madgwick_is_ahrs_madgwick(fast) -> None:
    """6D: identical. 9D: ``ahrs`` works in Madgwick's frame (x = magnetic north) and writes
    the rotation-matrix entries as ``1 − 2(y² + z²)``-style polynomials; written the same way
    about ENU's north (y) they differ off the unit sphere, so the two normalised gradients and
    hence the estimates differ slightly (measured: < 0.1° on this segment)."""
    from ahrs.filters import Madgwick

    gyr, acc, mag, rate, truth = fast
    q0_nwu = quat.multiply(quat.conjugate(packages.NWU_TO_ENU), truth[0])
    ref = quat.multiply(packages.NWU_TO_ENU,
                        Madgwick(gyr=gyr, acc=acc, frequency=rate, q0=q0_nwu).Q)
    mine = teaching.madgwick(gyr[1:], acc[1:], None, rate, q0=truth[0])
    assert _deg_between(mine, ref[1:]).max() < 1e-6
    ref9 = quat.multiply(packages.NWU_TO_ENU, Madgwick(gyr=gyr, acc=acc, mag=mag, frequency=rate).Q)
    mine9 = teaching.madgwick(gyr[1:], acc[1:], mag[1:], rate, q0=ref9[0])
    assert _deg_between(mine9, ref9[1:]).max() < 0.15


def test_initial_orientation_against_the_truth() -> None:
    tr = study.trial_data("broad02", 1).trial
    k = int(np.flatnonzero(tr.valid)[0])
    e = error_angles(teaching.initial(tr.acc[k], tr.mag[k]), tr.quat[k])
    assert math.degrees(float(e["inclination"])) < 1.5 and math.degrees(float(e["heading"])) < 5.0
    e6 = error_angles(teaching.initial(tr.acc[k]), tr.quat[k])
    assert math.degrees(float(e6["inclination"])) < 1.5


@pytest.mark.parametrize("trial", ["broad05", "broad14"])
def test_rest_detection_and_bias_are_vqfs(trial: str) -> None:
    from vqf import VQF

    d = study.trial_data(trial, 6)
    out = VQF(1.0 / d.rate_hz).updateBatch(d.gyr, d.acc, d.mag)
    rest = teaching.rest_detect(d.gyr, d.acc, d.rate_hz)
    assert 0.2 < rest.mean() < 0.8
    assert np.mean(rest == out["restDetected"].astype(bool)) > 0.99
    # at rest the gyro reads its bias: the mean over the rests is VQF's bias estimate
    assert np.allclose(d.gyr[rest].mean(axis=0), out["bias"][-1], atol=math.radians(0.05))


def test_earth_lowpass_attenuates_like_a_first_order_filter() -> None:
    """A sensor held level and shaken sideways at f: the low-passed horizontal specific force
    has the amplitude a / sqrt(1 + (2π f τ)²); gravity passes."""
    rate, f, tau, amp = 100.0, 1.0, 2.0, 3.0
    t = np.arange(0, 40, 1 / rate)
    acc = np.stack([amp * np.sin(2 * np.pi * f * t), np.zeros_like(t), np.full_like(t, 9.81)], 1)
    lp = teaching.earth_lowpass(np.tile([1.0, 0, 0, 0], (len(t), 1)), acc, rate, tau)
    late = t > 20
    gain = np.ptp(lp[late, 0]) / 2 / amp
    assert gain == pytest.approx(1 / math.hypot(1, 2 * np.pi * f * tau), rel=0.05)
    assert np.allclose(lp[late, 2], 9.81)
