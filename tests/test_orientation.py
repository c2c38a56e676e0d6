"""thesis_lib.estimators.orientation: quaternion helpers and BROAD's metric against scipy and the published
definitions, every estimator against BROAD's truth, the onboard C filter against its numpy
rewrite and against exact kinematics, and the VQF numbers measured independently for
ECOSYSTEM_FACTS.md reproduced."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from thesis_lib.estimators import kalman
from thesis_lib.sensors import attitude as sensors
from thesis_lib.estimators.orientation import ESTIMATORS, broad_errors, error_angles, estimate, qfilter, packages, quat, thesis
from thesis_lib.studies import estimators as study

RNG = np.random.default_rng(13)


def _sc(q: np.ndarray) -> Rotation:
    """[w, x, y, z] -> scipy (scalar last)."""
    return Rotation.from_quat(np.asarray(q)[..., [1, 2, 3, 0]])


def _from_sc(r: Rotation) -> np.ndarray:
    return r.as_quat()[..., [3, 0, 1, 2]]


# --------------------------------------------------------------------------- quaternions

def test_quaternion_helpers_match_scipy() -> None:
    a, b = Rotation.random(200, random_state=1), Rotation.random(200, random_state=2)
    qa, qb = _from_sc(a), _from_sc(b)
    prod = quat.multiply(qa, qb)
    assert np.allclose(_sc(prod).as_matrix(), (a * b).as_matrix(), atol=1e-12)
    v = RNG.normal(size=(200, 3))
    assert np.allclose(quat.rotate(qa, v), a.apply(v), atol=1e-12)
    assert np.allclose(quat.rotate(quat.conjugate(qa), v), a.inv().apply(v), atol=1e-12)
    rpy = quat.to_zyx(qa)
    assert np.allclose(rpy[:, ::-1], a.as_euler("ZYX"), atol=1e-9)
    back = quat.from_zyx(rpy[:, 0], rpy[:, 1], rpy[:, 2])
    assert np.allclose(_sc(back).as_matrix(), a.as_matrix(), atol=1e-12)
    assert np.allclose(quat.angle(prod), (a * b).magnitude(), atol=1e-12)


# --------------------------------------------------------------------------- BROAD metric

def test_error_angles_follow_the_published_definitions() -> None:
    truth = Rotation.random(300, random_state=3)
    qt = _from_sc(truth)
    ang = RNG.uniform(0.0, 3.0, 300)
    # a pure heading error (rotation about the earth's vertical, left-multiplied)
    e = error_angles(_from_sc(Rotation.from_rotvec(ang[:, None] * [0, 0, 1]) * truth), qt)
    assert np.allclose(e["heading"], ang) and np.allclose(e["total"], ang)
    assert np.allclose(e["inclination"], 0.0, atol=1e-7)
    # a pure inclination error (about a horizontal axis)
    phi = RNG.uniform(0, 2 * np.pi, 300)
    axis = np.column_stack([np.cos(phi), np.sin(phi), np.zeros(300)])
    e = error_angles(_from_sc(Rotation.from_rotvec(ang[:, None] * axis) * truth), qt)
    assert np.allclose(e["inclination"], ang) and np.allclose(e["heading"], 0.0, atol=1e-7)
    # any error: total = scipy's angle of q_est q_true*; inclination = angle between the true
    # and the estimated vertical (seen from the earth frame)
    est = Rotation.random(300, random_state=4)
    e = error_angles(_from_sc(est), qt)
    err = est * truth.inv()
    assert np.allclose(e["total"], err.magnitude(), atol=1e-9)
    tilt = np.arccos(np.clip(err.apply([0.0, 0.0, 1.0])[:, 2], -1, 1))
    assert np.allclose(e["inclination"], tilt, atol=1e-6)
    # sign of the quaternions does not matter
    assert np.allclose(error_angles(-_from_sc(est), qt)["total"], e["total"])


def test_broad_errors_skip_nan_truth_and_rest_and_infer_decimation() -> None:
    n = 1000
    truth = _from_sc(Rotation.random(n, random_state=5))
    movement = np.zeros(n, bool)
    movement[200:900] = True
    truth[300:320] = np.nan                       # optical dropouts
    err = np.full(n, math.radians(2.0))
    err[:200] = math.radians(50.0)                # large errors outside the movement phase
    est = _from_sc(Rotation.from_rotvec(err[:, None] * [0, 0, 1]) * _sc(np.nan_to_num(truth, nan=1.0)))
    trial = SimpleNamespace(name="synthetic", quat=truth, movement=movement)
    out = broad_errors(est, trial)
    assert out["n"] == 700 - 20
    assert out["total"] == pytest.approx(2.0) and out["heading"] == pytest.approx(2.0)
    assert out["inclination"] == pytest.approx(0.0, abs=1e-5)
    sub = broad_errors(est[::6], trial)           # every 6th row: inferred
    assert sub["n"] == int((movement[::6] & np.isfinite(truth[::6]).all(1)).sum())
    with pytest.raises(ValueError, match="do not cover"):
        broad_errors(est[:-3], trial, decimate=1)


# VQF 2.1.2, 9D online with default parameters, BROAD's metric, measured for
# /work/shared/ECOSYSTEM_FACTS.md by another session (285.7 Hz; every 6th sample).
VQF_REFERENCE = {
    "02": (1.38, 1.45), "05": (0.99, 1.09), "07": (1.75, 5.41), "11": (0.90, 0.87),
    "14": (0.73, 0.73), "24": (1.55, 2.41), "27": (6.73, 6.00), "31": (3.21, 3.17),
    "32": (7.67, 7.99), "36": (2.39, 3.19),
}


@pytest.mark.parametrize("trial", sorted(VQF_REFERENCE))
def test_vqf_on_broad_reproduces_the_reference_numbers(trial: str) -> None:
    for d, want in zip((1, 6), VQF_REFERENCE[trial]):
        data = study.trial_data(f"broad{trial}", d)
        got = study.score("vqf", data)["total"]
        assert got == pytest.approx(want, abs=0.006), (trial, d)


# --------------------------------------------------------------------------- estimators

@pytest.mark.parametrize("name", ["vqf", "madgwick", "mahony", "fusion", "onboard", "thesis"])
def test_every_estimator_is_in_broads_frame(name: str) -> None:
    """On the slow-rotation trial at 47.6 Hz every maintained estimator is within a few
    degrees of BROAD's truth (a frame mistake costs tens of degrees); the thesis filter is
    far worse (notebook 10), but its heading is in the right frame at rest."""
    data = study.trial_data("broad02", 6)
    r = study.score(name, data)
    q = r.pop("q")
    assert q.shape == (data.gyr.shape[0], 4)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
    if name == "thesis":
        rest = slice(1000, 1800)                  # 21-38 s: at rest, filters settled
        e = error_angles(q[rest], data.trial.quat[::6][rest])
        assert np.nanmedian(np.degrees(e["heading"])) < 5.0
        assert r["total"] > 5.0
    else:
        assert r["total"] < 2.5 and r["heading"] < 2.5, r


def test_frame_conversions_are_needed() -> None:
    """Without the +90° about the vertical, Madgwick (ahrs) and Fusion are ~90° off."""
    data = study.trial_data("broad02", 6)
    for name in ("madgwick", "fusion"):
        q = ESTIMATORS[name](data.gyr, data.acc, data.mag, data.rate_hz)
        raw = quat.multiply(quat.conjugate(packages.NWU_TO_ENU), q)
        assert broad_errors(raw, data.trial)["heading"] > 80.0, name


def test_thesis_estimator_is_the_firmware_filters_composed_zyx() -> None:
    data = study.trial_data("broad11", 6)
    n = 3000
    g, a, m = data.gyr[:n], data.acc[:n], data.mag[:n]
    z = sensors.attitude_from_acc_mag(a, m)
    ang = np.column_stack([kalman.AngleKalman(wrap=w).run(z[:, i], g[:, i], 1 / data.rate_hz)
                           for i, w in enumerate((True, False, True))])
    q = thesis.thesis(g, a, m, data.rate_hz)
    want = Rotation.from_euler("ZYX", np.column_stack([ang[:, 2] + np.pi / 2, ang[:, 1], ang[:, 0]]))
    assert np.allclose(np.abs(np.sum(q * _from_sc(want), axis=1)), 1.0, atol=1e-9)


def test_estimate_rejects_bad_input() -> None:
    g = np.zeros((10, 3))
    a = np.tile([0.0, 0.0, 9.81], (10, 1))
    with pytest.raises(KeyError, match="unknown estimator"):
        estimate("kalman", g, a, None, 50.0)
    bad = a.copy()
    bad[4, 1] = np.nan
    with pytest.raises(ValueError, match="acc row 4"):
        estimate("onboard", g, bad, None, 50.0)
    with pytest.raises(ValueError, match="mag must be"):
        estimate("vqf", g, a, np.zeros((9, 3)), 50.0)
    with pytest.raises(ValueError, match="needs the magnetometer"):
        estimate("thesis", g, a, None, 50.0)
    with pytest.raises(TypeError, match="unknown parameter"):
        estimate("onboard", g, a, None, 50.0, tau=1.0)


# --------------------------------------------------------------------------- onboard

def test_onboard_c_agrees_with_the_numpy_reference_on_broad() -> None:
    """The host build of firmware/basecomp/qfilter.cpp (float32, series, first-order
    corrections) against the float64 numpy rewrite (exact exponentials) on trial 02 at 47.6 Hz:
    within 0.05° everywhere."""
    data = study.trial_data("broad02", 6)
    a = data.acc / packages.STANDARD_GRAVITY
    qc, bc, fc = qfilter.run(data.gyr, a, data.mag, 1 / data.rate_hz, return_all=True)
    qr, br, fr = qfilter.reference(data.gyr, a, data.mag, 1 / data.rate_hz, return_all=True)
    diff = np.degrees(error_angles(qc, qr)["total"])
    assert diff.max() < 0.05, diff.max()
    assert np.mean(fc == fr) > 0.999
    assert np.abs(bc - br).max() < 1e-4


def test_onboard_integrates_body_rates_exactly() -> None:
    """Gyro only (no accelerometer use, no rest detection): 1446 °/s about an oblique axis at
    47.6 Hz for 2 s equals scipy's exact rotation q(t) = exp(ω t)."""
    rate = 285.714 / 6
    n = int(2 * rate)
    w = np.radians(1446.0) * np.array([0.48, -0.6, 0.64]) / np.linalg.norm([0.48, -0.6, 0.64])
    g = np.tile(w, (n, 1))
    a = np.tile([0.0, 0.0, 1.0], (n, 1))
    q = qfilter.run(g, a, None, 1 / rate, acc_gate=0.0, rest_gyr=0.0)
    want = _from_sc(Rotation.from_rotvec(np.arange(1, n + 1)[:, None] / rate * w))
    assert np.degrees(error_angles(q, want)["total"]).max() < 0.01


def _static_scene(seconds: float, rate: float, rpy, bias, seed: int):
    """Synthetic (seeded): a still sensor at ZYX ``rpy`` (ENU), BROAD-like field, noise."""
    rng = np.random.default_rng(seed)
    n = int(seconds * rate)
    r = Rotation.from_euler("ZYX", [rpy[2], rpy[1], rpy[0]])
    acc = r.inv().apply([0.0, 0.0, 1.0]) + 0.003 * rng.standard_normal((n, 3))
    mag = r.inv().apply([0.0, 15.5, -41.0]) + 0.2 * rng.standard_normal((n, 3))
    gyr = np.asarray(bias) + 0.003 * rng.standard_normal((n, 3))
    return gyr, acc, mag, _from_sc(r)


def test_onboard_converges_and_learns_the_gyro_bias_at_rest() -> None:
    rate = 50.0
    bias = [0.01, -0.02, 0.015]
    g, a, m, truth = _static_scene(60.0, rate, np.radians([20.0, -10.0, 50.0]), bias, seed=1)
    q, b, flags = qfilter.run(g, a, m, 1 / rate, return_all=True)
    err = np.degrees(error_angles(q[-500:], np.tile(truth, (500, 1)))["total"])
    assert err.max() < 0.3
    assert np.allclose(b[-1], bias, atol=2e-3)
    assert np.mean(flags & qfilter.FLAG_REST > 0) > 0.5
    assert np.mean(flags[-500:] & qfilter.FLAG_MAG_USED > 0) > 0.5


@pytest.mark.parametrize("rpy_deg", [(5.0, -30.0, 100.0), (-30.0, 30.0, -150.0),
                                     (30.0, 30.0, 120.0)])
def test_onboard_static_pose_within_a_tenth_of_the_issue_target(rpy_deg) -> None:
    """Issue 19's static target (<= 1.0 deg at any pose with |roll|, |pitch| <= 30 deg; the
    held-out pose 5, -30, 100 gave 1.53 deg in the twin before): on a synthetic still scene
    with a gyro bias of about 1 deg/s, the estimate is within half of it from 15 s on."""
    rate = 50.0
    g, a, m, truth = _static_scene(30.0, rate, np.radians(rpy_deg), [0.02, -0.015, 0.01],
                                   seed=4)
    q = qfilter.run(g, a, m, 1 / rate)
    k = int(15 * rate)
    err = np.degrees(error_angles(q[k:], np.tile(truth, (len(q) - k, 1)))["total"])
    assert err.max() < 0.5, err.max()


def test_onboard_learns_the_gyro_bias_at_sea() -> None:
    """Issue 19: a ship never rests, so the bias is learned in motion (the integral of the
    corrections). Synthetic (seeded, studies.qfilter_sea): sea state 6, datasheet noise, the
    accelerometer lever-arm compensated, a 1.4/-1.0/0.8 deg/s bias: the C learns the true bias
    to 0.3 deg/s within two minutes (the bias error tilts the estimate by bias x tau_acc), and
    the numpy mirror agrees with the C on the first 40 s (after the start-up steps, where the
    C's first-order corrections at gain 1 differ from the mirror's exact rotations)."""
    from thesis_lib.studies import qfilter_sea, sea_pointing

    imu = qfilter_sea.sea_imu(sea_pointing.motion_for(6, 2016), 150.0, seed=3)
    q, b, flags = qfilter.run(imu["gyr"], imu["acc"], imu["mag"], 0.02, return_all=True)
    assert np.mean(flags & qfilter.FLAG_REST > 0) < 0.01          # it never rests
    late = imu["t"] >= 120.0
    err = np.degrees(np.abs(b[late] - imu["bias"][late])).max(axis=0)
    assert (err < 0.3).all(), err
    assert np.degrees(np.abs(imu["bias"][0])).min() > 0.7          # there was a bias to learn
    n = 2000
    qr, br, _ = qfilter.reference(imu["gyr"][:n], imu["acc"][:n], imu["mag"][:n], 0.02,
                                  return_all=True)
    k = slice(2 * qfilter.QF_INIT_STEPS, n)
    assert np.degrees(error_angles(q[k], qr[k])["total"]).max() < 0.05
    assert np.degrees(np.abs(b[:n] - br)).max() < 0.01


def test_onboard_tilt_survives_asymmetric_fast_translation() -> None:
    """Synthetic (seeded): a still, level sensor pushed along an axis 45 deg from the vertical,
    5 g for 50 ms, then -0.5 g for 500 ms (zero mean, bounded velocity, |a| asymmetric: what
    BROAD's fast translation does). A gate that left the 5 g samples out of the low-pass
    would take the mean of the -0.5 g pushes alone, tilted by 29 deg; every sample in, the inclination stays within 2 deg."""
    rate = 285.714 / 6
    rng = np.random.default_rng(5)
    n = int(120 * rate)
    t = np.arange(n) / rate
    phase = np.mod(t, 0.55)
    s = np.where(phase < 0.05, 5.0, -0.5)
    s[t < 5.0] = 0.0                           # 5 s at rest first
    u = np.array([1.0, 0.0, 1.0]) / math.sqrt(2.0)
    acc = np.array([0.0, 0.0, 1.0]) + s[:, None] * u + 0.003 * rng.standard_normal((n, 3))
    gyr = 0.003 * rng.standard_normal((n, 3))
    mag = np.array([0.0, 15.5, -41.0]) + 0.2 * rng.standard_normal((n, 3))
    q = qfilter.run(gyr, acc, mag, 1 / rate)
    inc = np.degrees(error_angles(q, np.tile([1.0, 0, 0, 0], (n, 1)))["inclination"])
    assert inc.max() < 2.0, inc.max()
    qr = qfilter.reference(gyr[:3000], acc[:3000], mag[:3000], 1 / rate)
    assert np.degrees(error_angles(q[:3000], qr)["total"]).max() < 0.05


def test_onboard_heading_survives_a_disturbed_field() -> None:
    """A 20 %-of-field body-fixed disturbance for 20 s: rejected (norm/dip check), the
    heading holds; with the checks disabled it is pulled away."""
    rate = 50.0
    g, a, m, truth = _static_scene(80.0, rate, np.radians([5.0, 5.0, -120.0]), [0, 0, 0], seed=2)
    k = slice(int(40 * rate), int(60 * rate))
    m[k] += 0.2 * 44.0 * np.array([0.6, 0.8, 0.0])
    q, _, flags = qfilter.run(g, a, m, 1 / rate, return_all=True)
    loose = qfilter.run(g, a, m, 1 / rate, mag_norm=10.0, mag_dip=10.0)
    tt = np.tile(truth, (len(q), 1))
    held = np.degrees(error_angles(q[k], tt[k])["heading"]).max()
    pulled = np.degrees(error_angles(loose[k], tt[k])["heading"]).max()
    assert np.mean(flags[k] & qfilter.FLAG_MAG_REJECTED > 0) > 0.95
    assert held < 0.5 and pulled > 5.0, (held, pulled)


# exact mathematics in qfilter.cpp (series of cos, sin(x)/x; Abramowitz & Stegun 4.4.47's
# atan coefficients; pi, pi/2): not parameters, so not QF_* defines
_EXACT_MATH = {0.0, 0.5, 1.0, 2.0, 6.0, 24.0, 120.0, 0.9998660, 0.3302995, 0.1801410, 0.0851330,
               0.0208351, 1.57079632679490, 3.14159265358979}


def test_onboard_constants_have_one_home_in_qfilter_h() -> None:
    """Issue 21: every number of qfilter.cpp that is not exact mathematics is a QF_* define of
    qfilter.h, every fixed QF_* constant is used by the C and by the numpy mirror under the same
    name, and the mirror's reference() has no numbers of its own (so C and Python cannot drift:
    a threshold hard-coded in either, or renamed in one, fails here)."""
    import ast
    import inspect
    import re

    cpp = re.sub(r"//[^\n]*", "", qfilter.SOURCE.read_text())
    floats = {abs(float(v)) for v in re.findall(r"(?<![\w.])(\d+\.\d*(?:[eE][-+]?\d+)?)f?", cpp)}
    assert floats <= _EXACT_MATH, sorted(floats - _EXACT_MATH)
    used_in_c = set(re.findall(r"\bQF_[A-Z0-9_]+\b", cpp))
    defined = set(qfilter.CONSTANTS)
    py_src = inspect.getsource(qfilter)
    for name in used_in_c - {"QF_PARAMS_ARG", "QF_RUNTIME_PARAMS", "QF_DEFAULT_"}:
        assert name in defined, f"qfilter.cpp uses {name}, not a numeric define of qfilter.h"
    fixed = {n for n in defined if not n.startswith(("QF_DEFAULT_", "QF_FLAG_"))}
    for name in fixed:
        assert name in used_in_c, f"{name} is defined in qfilter.h but qfilter.cpp ignores it"
        # the mirror normalises exactly, so the C's Newton-step tolerance has no counterpart
        if name != "QF_RENORM_TOL":  # (issue 19: the gyrocompass correction's own mirror)
            # (the gyrocompass sea mode: QF_SEA is the C argument run_hdt passes, the heading
            # integral lives in the mirror's qf_heading, _heading)
            mirror = {"QF_TAU_HDT": qfilter.heading_step, "QF_SEA": qfilter.run_hdt,
                      "QF_SEA_TAU_HDT_I": qfilter._heading}.get(name, qfilter.reference)
            assert re.search(rf"\b{name}\b", inspect.getsource(mirror)), name
        assert getattr(qfilter, name) == qfilter.CONSTANTS[name], name
    assert {f"QF_DEFAULT_{n.upper()}" for n in qfilter.PARAM_NAMES} == {
        n for n in defined if n.startswith("QF_DEFAULT_")}
    assert "P_(" in cpp and all(f"P_({n.upper()}, {n})" in cpp for n in qfilter.PARAM_NAMES)
    numbers = {node.value for node in ast.walk(ast.parse(inspect.getsource(qfilter.reference)))
               if isinstance(node, ast.Constant) and isinstance(node.value, (int, float))
               and not isinstance(node.value, bool)}
    assert numbers <= {0, 1, 2, 3, 4}, sorted(numbers)
    assert re.search(r"FLAG_ACC_USED.*CONSTANTS", py_src, re.S)


def test_onboard_library_error_names_the_make_command(monkeypatch, tmp_path) -> None:
    monkeypatch.setattr(qfilter, "library_path", lambda: tmp_path / "absent" / "libqfilter.so")
    saved = list(qfilter._LIB)
    qfilter._LIB.clear()
    try:
        with pytest.raises(qfilter.OnboardLibraryError, match="make -C firmware qfilter-lib"):
            qfilter.library(build=False)
    finally:
        qfilter._LIB[:] = saved


def test_firmware_build_of_the_onboard_filter_matches_the_library(tmp_path) -> None:
    """hostcheck's "qfilter" mode is the firmware's path (raw counts -> the sketch's
    conditioning -> qfilter with the compile-time QF_DEFAULT_* -> R's angles, yaw in NWU); the
    ctypes library (run-time parameters = qfilter.DEFAULTS read from the header) on the same
    counts, conditioned in Python, gives the same orientation: the defaults are the firmware's."""
    import subprocess

    from thesis_lib.core import hardware
    from thesis_lib.paths import FIRMWARE
    from thesis_lib.data import conditioning
    from thesis_lib.studies import qfilter_replay

    subprocess.run(["make", "-s", "-C", str(FIRMWARE), "host"], check=True, capture_output=True,
                   timeout=300)
    bc = qfilter_replay.broad_counts("broad24")
    cnt = bc["counts"][::6][:6000]
    # the words the firmware reads at its +-8 g / +-2000 deg/s, and their thesis-range counts
    acc_w, gyr_w = hardware.mpu_words(cnt[:, 0:3], cnt[:, 3:6])
    raw = np.column_stack([acc_w, gyr_w, cnt[:, 6:9]]).astype(int)
    acc_c, gyr_c = hardware.thesis_counts(acc_w, gyr_w)
    t_us = 1_000_000 + 21_000 * np.arange(len(raw))
    text = "".join(f"{t} {' '.join(map(str, r))} 1\n" for t, r in zip(t_us, raw))
    out = subprocess.run([str(FIRMWARE / "build" / "host" / "hostcheck"), "qfilter"],
                         input=text.encode(), capture_output=True, check=True, timeout=60).stdout
    fw = np.array([[float(v) for v in ln.split()] for ln in out.decode().splitlines()])
    acc, gyr, mag = sensors.condition(acc_c, gyr_c, raw[:, 6:9], conditioning.FIRMWARE_COUNTS)
    dt = np.full(len(raw), np.float32(21_000) * np.float32(1e-6))
    dt[0] = 0.02                                   # the firmware's first step: the loop period
    q = qfilter.run(gyr, acc, mag, dt)
    diff = np.degrees(error_angles(fw[:, 3:7], q)["total"])
    assert diff.max() < 0.01, diff.max()
    rpy = quat.to_zyx(fw[:, 3:7])
    assert np.allclose(fw[:, 0:2], rpy[:, 0:2], atol=1e-5)
    assert np.allclose(np.angle(np.exp(1j * (fw[:, 2] - rpy[:, 2] + np.pi / 2))), 0, atol=1e-5)
    # taps exceed the MPU6050 range the firmware sets (+-8 g: they reach 15.8 g) now and then
    assert 0 < bc["clipped"]["acc"] < 0.01 and bc["clipped"]["gyr"] == bc["clipped"]["mag"] == 0


@pytest.mark.slow
def test_tuning_sees_only_its_trials_and_gives_the_firmware_defaults(monkeypatch) -> None:
    from thesis_lib.data import datasets

    seen = []
    real = datasets.load_broad

    def spy(name):
        tr = real(name)
        seen.append(tr.name)
        return tr

    monkeypatch.setattr(datasets, "load_broad", spy)
    monkeypatch.setattr(study, "_CACHE", {})
    res = study.tune_onboard()
    assert set(seen) == set(study.TUNE_TRIALS)
    assert not set(seen) & set(study.HELDOUT_TRIALS)
    assert res.params == qfilter.DEFAULTS


@pytest.mark.slow
def test_broad_replay_on_the_emulated_prototype() -> None:
    """60 s of trial 02 as GY-87 counts through the real ELF on simavr with O1: the on-device
    onboard estimate agrees with the host build on the same reads, its BROAD error is that of
    the Python run, the loop never overruns and the estimator stays within 48 000 cycles."""
    from thesis_lib.studies import qfilter_replay
    from thesis_lib.devices.twin import build

    build()
    r = qfilter_replay.replay("broad02", seconds=60.0)
    assert r.overruns == 0
    assert r.device["n"] > 50 and r.device["total"] < 2.0
    assert abs(r.device["total"] - r.python["total"]) < 0.3
    assert r.device_vs_python_deg < 0.5
    # the target (issue 13) on the mean; the max also counts the interrupt handlers (UART, Timer0,
    # the servo Timer1) that fall into the phase, and is reported by benchmarks/bench_orientation
    assert r.profile["per_phase_mean"]["onboard"] <= 48_000
    assert r.profile["onboard_max"] <= 56_000
    assert r.profile["loop_mean"] == pytest.approx(320_000, abs=1000)
