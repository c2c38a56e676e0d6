"""Onboard pointing in the firmware (protocol 2, issue 11): the AVR's closed-form IK, its
servo pulses, the EEPROM record and the T / P commands, compiled for the host and checked
against independent references.

* ``firmware/basecomp/ik_closed.cpp`` against :func:`thesis_lib.arm.ik.solve_closed_form` (double
  precision, the library's joint limits) on shared float32 vectors made here: >= 10 000 random
  targets and base attitudes, with and without a continuity reference ``theta0``, plus the edges
  (elevation +-90 deg, targets behind the arm, targets on the theta1 = +-90 deg limit, narrower
  limits where directions are unreachable and the library flags them).
* the onboard pulse against the thesis's Servo.write
  formula; the CRC-8 against its published check value; every single-bit corruption of an
  EEPROM record detected.
* ``T`` / ``P`` against the PROTOCOL.md model of ``tests/test_firmware.py`` (examples and
  hypothesis streams), and the libFuzzer target on T lines (slow).
* The real ELF on the emulated prototype (slow): onboard pointing within 1.5 deg of the target by
  the true attitude, EEPROM restore across a reset, a corrupted copy ignored and flagged, a
  sensor fault holding the servos, a half-received T never acting, U back to host mode.
"""
from __future__ import annotations

import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from thesis_lib.arm import ik
from thesis_lib.arm.kinematics import Arm
from thesis_lib.paths import FIRMWARE

from test_firmware import HOSTCHECK, _make, _proto, _run, _table

F32 = np.float32
HALF_PI = math.pi / 2


@pytest.fixture(scope="module")
def host() -> Path:
    _make("host")
    assert HOSTCHECK.exists()
    return HOSTCHECK


# --------------------------------------------------------------------------- closed-form IK

def _ik_c(rows: np.ndarray) -> np.ndarray:
    """Run ``hostcheck ik`` on float32 rows (yaw_d, pitch_d, roll, pitch, yaw, has_t0, t0 x3,
    limits x6), exactly (C99 hex floats); returns (N, 4): theta1..3, flags."""
    text = "\n".join(" ".join(float(v).hex() for v in r) for r in rows.astype(F32)) + "\n"
    return np.array([[float(v) for v in ln.split()] for ln in _run("ik", data=text).splitlines()])


def _ik_py(row: np.ndarray, arm: Arm):
    r = row.astype(F32).astype(float)           # the very inputs the C saw
    limits = ((r[9], r[10]), (r[11], r[12]), (r[13], r[14]))
    base = (r[2], r[3], r[4])                   # (roll, pitch, yaw)
    return ik.solve_closed_form(arm, (r[0], r[1]), base, theta0=r[6:9] if r[5] else None,
                                limits=limits)


def _zyx(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) (Eq 2.6), written out here."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def _direction(theta: np.ndarray, row: np.ndarray, arm: Arm) -> np.ndarray:
    r = row.astype(F32).astype(float)
    y, p = arm.pointing(theta, (r[2], r[3], r[4]))
    return np.array([math.cos(y) * math.cos(p), math.sin(y) * math.cos(p), -math.sin(p)])


def _random_rows(n: int, seed: int, limits=(-HALF_PI, HALF_PI) * 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rows = np.empty((n, 15))
    rows[:, 0] = rng.uniform(-math.pi, math.pi, n)                 # yaw_d
    rows[:, 1] = np.arcsin(rng.uniform(-1, 1, n)) * 0.9999         # pitch_d, uniform on sphere
    rows[:, 2] = rng.uniform(-math.pi, math.pi, n)                 # roll
    rows[:, 3] = rng.uniform(-1.2, 1.2, n)                         # pitch
    rows[:, 4] = rng.uniform(-math.pi, math.pi, n)                 # yaw
    rows[:, 5] = rng.integers(0, 2, n)                             # theta0 given?
    rows[:, 6:9] = rng.uniform(-HALF_PI, HALF_PI, (n, 3))
    rows[:, 9:15] = limits
    return rows


def _edge_rows() -> np.ndarray:
    """Elevation +-90 deg, straight behind, on the theta1 = +-90 deg limit, base level and
    tilted, with and without theta0."""
    rows = []
    for pd in (-HALF_PI * 0.99999994, HALF_PI * 0.99999994, -1.0, 0.0, 0.7):
        for yd in (0.0, HALF_PI, -HALF_PI, math.pi, -math.pi, 3.0):
            for base in ((0, 0, 0), (0.3, -0.2, 0.1), (0, 0, math.pi), (0.5236, 0.5236, 0.0),
                         (-0.5236, 0.5236, 2.0), (0, HALF_PI * 0.999, 0)):
                for t0 in (None, (0.5, -0.3, 0.2), (-1.5, 1.5, 1.5)):
                    rows.append([yd, pd, *base, 0 if t0 is None else 1, *(t0 or (0, 0, 0)),
                                 *(-HALF_PI, HALF_PI) * 3])
    return np.array(rows, dtype=float)


def _on_a_jump(row: np.ndarray, arm: Arm, res) -> bool:
    """The library's own solution jumps there: a 1e-6 rad nudge of the target and attitude
    moves it by > 1e-3 rad (a branch switch: straight behind and level, theta1 on its limit,
    near-ties of the continuity cost). Any rounding picks either side of such a point."""
    for sign in (1.0, -1.0):
        nudged = row.astype(F32).astype(float).copy()
        nudged[0:5] += sign * 1e-6 * np.array([1.0, -0.7, 0.4, 0.9, -0.3])
        if np.max(np.abs(_ik_py(nudged, arm).theta - res.theta)) > 1e-3:
            return True
    return False


def test_ik_matches_library_on_random_and_edge_targets(host: Path) -> None:
    """>= 10 000 random targets and attitudes plus 540 edges (float32 inputs): the joints
    within 1e-4 rad of the library's double-precision closed form, except (a) within 1e-3 of
    the vertical of the arm frame, where theta1 is undetermined, and (b) on the jumps of the
    library's own solution (see _on_a_jump); there the pointing of both (forward kinematics)
    agrees within 1e-4 rad. The random cases have no exception in practice."""
    arm = Arm()
    n_random = 10_000
    rows = np.vstack([_random_rows(n_random, 11), _edge_rows()])
    got = _ik_c(rows)
    assert got.shape == (len(rows), 4)
    worst_joint = worst_dir = 0.0
    excepted = []
    for i, (row, g) in enumerate(zip(rows, got)):
        res = _ik_py(row, arm)
        assert res.converged, res.reason          # every direction reachable with +-90 deg
        assert int(g[3]) & 1 == 0                 # and the C does not flag it
        assert np.all(np.abs(g[:3]) <= HALF_PI + 1e-6)
        cosang = float(np.clip(_direction(g[:3], row, arm) @ _direction(res.theta, row, arm), -1, 1))
        worst_dir = max(worst_dir, math.acos(cosang))
        diff = float(np.max(np.abs(g[:3] - res.theta)))
        if diff < 1e-4:
            worst_joint = max(worst_joint, diff)
            continue
        r = row.astype(F32).astype(float)
        d = np.array([math.cos(r[0]) * math.cos(r[1]), math.sin(r[0]) * math.cos(r[1]),
                      -math.sin(r[1])])
        u = _zyx(r[2], r[3], r[4]).T @ d
        assert math.hypot(u[0], u[1]) < 1e-3 or _on_a_jump(row, arm, res), (row, g, res.theta)
        excepted.append(i)
    n_rand_exc = sum(i < n_random for i in excepted)
    print(f"IK: {len(rows)} cases, worst joint difference {worst_joint:.2e} rad; "
          f"{len(excepted)} vertical/jump cases ({n_rand_exc} random), worst pointing "
          f"difference {worst_dir:.2e} rad")
    assert worst_dir < 1e-4
    assert n_rand_exc <= n_random // 1000 and len(excepted) < 0.25 * (len(rows) - n_random)


def test_ik_unreachable_targets_clamped_and_flagged_as_library(host: Path) -> None:
    """Narrower limits (theta1 in [-60, 45] deg, theta2/theta3 in [-30, 50] deg): where the
    library finds no solution (converged = False, "unreachable"), the C flags IK_UNREACHABLE and
    returns the same clipped candidate; where it finds one, the C does too, with the same joints."""
    arm = Arm()
    lim = (-1.0472, 0.7854, -0.5236, 0.8727, -0.5236, 0.8727)
    rows = _random_rows(3000, 12, limits=lim)
    got = _ik_c(rows)
    n_unreach = 0
    for row, g in zip(rows, got):
        res = _ik_py(row, arm)
        lo, hi = np.array(lim[0::2]), np.array(lim[1::2])
        assert np.all(g[:3] >= lo.astype(F32) - 1e-6) and np.all(g[:3] <= hi.astype(F32) + 1e-6)
        assert bool(int(g[3]) & 1) == (not res.converged)
        if not res.converged:
            n_unreach += 1
        assert np.max(np.abs(g[:3] - res.theta)) < 1e-4, (row, g, res.theta)
    assert 300 < n_unreach < 2700  # both outcomes well represented


def test_onboard_pulse_is_servo_write_at_full_resolution(host: Path) -> None:
    th = np.concatenate([np.linspace(-2.0, 2.0, 4001), [HALF_PI, -HALF_PI, 0.0]]).astype(F32)
    got = np.array([int(v) for v in _run("pulse", data="".join(f"{float(v).hex()}\n" for v in th)).split()])
    deg = np.clip(np.degrees(th.astype(float)), -90, 90)
    want = 544 + (90 - deg) * (2400 - 544) / 180     # Servo.write: 544 + pos * 1856 / 180
    assert np.all(np.abs(got - want) <= 0.5 + 1e-3)
    assert got.min() == 544 and got.max() == 2400
    assert got[-3:].tolist() == [544, 2400, 1472]


def test_onboard_step_holds_on_a_sensor_fault(host: Path) -> None:
    """In onboard mode every step with valid sensors solves and gives new pulses; a step with a
    sensor fault gives none (the servos stay where they were) and raises PF_HOLD (2)."""
    script = "t 0 6000\ns 0.1 -0.2 0.3 1\ns 0.1 -0.2 0.3 0\ns 0.5 0.5 0.5 0\ns 0.1 -0.2 0.3 1\n"
    out = [ln.split() for ln in _run("onboard", data=script).splitlines()]
    assert out[0][0] == "1" and int(out[0][4]) & 2 == 0
    for held in out[1:3]:
        assert held[0] == "0" and int(held[4]) & 2 and held[5:] == out[0][5:]  # joints kept
    assert out[3][0] == "1" and int(out[3][4]) & 2 == 0 and out[3][1:4] == out[0][1:4]
    # the pulses are those of the library's closed form for that attitude, target (0, 60 deg)
    res = ik.solve_closed_form(Arm(), (0.0, -math.radians(60)), (0.1, -0.2, 0.3), theta0=(0, 0, 0))
    want = 544 + (90 - np.degrees(res.theta)) * 1856 / 180
    assert np.all(np.abs(np.array(out[0][1:4], dtype=float) - want) <= 0.51)


# --------------------------------------------------------------------------- EEPROM record

def _crc8_smbus(data: bytes) -> int:
    """CRC-8/SMBUS written from its definition (poly 0x07, init 0, no reflection, no xorout)."""
    crc = 0
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x07) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc


def _dec(rec: bytes) -> list[int]:
    return [int(v) for v in _run("eeprom", data="dec " + " ".join(f"{b:02x}" for b in rec) + "\n").split()]


def test_eeprom_record_roundtrip_and_corruption(host: Path) -> None:
    assert _crc8_smbus(b"123456789") == 0xF4   # the published check value of CRC-8/SMBUS
    for active, y, e in [(1, 0, 6000), (0, -18000, -9000), (1, 18000, 9000), (1, -1234, 567)]:
        rec = bytes.fromhex(_run("eeprom", data=f"enc {active} {y} {e}\n").replace(" ", ""))
        assert len(rec) == 8 and rec[0] == 0xB7 and rec[1] == 1 and rec[2] == active
        assert int.from_bytes(rec[3:5], "little", signed=True) == y
        assert int.from_bytes(rec[5:7], "little", signed=True) == e
        assert rec[7] == _crc8_smbus(rec[:7])
        assert _dec(rec) == [1, active, y, e]
        # every single-bit flip is detected (corrupt: status 2), and a torn write too
        flips = [bytes(b ^ (1 << k) if i == j else b for i, b in enumerate(rec))
                 for j in range(8) for k in range(8)]
        text = "".join("dec " + " ".join(f"{b:02x}" for b in f) + "\n" for f in flips)
        assert {int(ln.split()[0]) for ln in _run("eeprom", data=text).splitlines()} == {2}
    assert _dec(b"\xff" * 8)[0] == 0                       # blank: nothing stored, no flag
    bad_range = bytes([0xB7, 1, 1]) + (18001).to_bytes(2, "little", signed=True) + bytes(2)
    assert _dec(bad_range + bytes([_crc8_smbus(bad_range)]))[0] == 2


# --------------------------------------------------------------------------- T and P commands

T_EXAMPLES = [
    (b"T0 60\n", "T 0.00 60.00\r\n"),
    (b"T-45.678 12.345\r\n", "T -45.68 12.35\r\n"),   # hundredths, half away from zero
    (b"T 180,-90\n", "T 180.00 -90.00\r\n"),
    (b"T-0.004 0.005\n", "T 0.00 0.01\r\n"),
    (b"T180.005 0\n", "E 4 T range\r\n"),
    (b"T0 90.01\n", "E 4 T range\r\n"),
    (b"T1\n", "E 3 T count\r\n"),
    (b"T1 2 3\n", "E 3 T count\r\n"),
    (b"T1 2e1\n", "E 2 T number\r\n"),
    (b"P", "P 0 0.00 0.00 0 0.00 0.00 0.00 0\r\n"),
    (b"V1\nU10 -20 30\nT5 45\nP", "V 1\r\nU 10 -20 30 0\r\nT 5.00 45.00\r\n"
     "P 1 5.00 45.00 0 10.00 -20.00 30.00 0\r\n"),
    (b"T5 45\nV1\nU1 2 3\nP", "T 5.00 45.00\r\nV 1\r\nU 1 2 3 0\r\nP 0 5.00 45.00 0 0.00 0.00 0.00 0\r\n"),
]


@pytest.mark.parametrize("sent,reply", T_EXAMPLES, ids=[repr(s)[2:16] for s, _ in T_EXAMPLES])
def test_t_and_p_examples(host: Path, sent: bytes, reply: str) -> None:
    got, model = _proto([(0, sent)])
    assert got == model, "host build and PROTOCOL.md model disagree"
    assert got.split("#STATE", 1)[0] == reply


def test_half_received_t_never_acts(host: Path) -> None:
    segs = [(0, b"T10 20\n"), (100, b"T-45 60"), (1200, b""), (1300, b"\n")]
    got, model = _proto(segs)
    assert got == model
    assert got.startswith("T 10.00 20.00\r\nE 5 T timeout\r\n")
    assert got.rstrip().endswith("#ONBOARD 1 1000 2000")          # the first target kept
    got, model = _proto([(0, b"T1 2"), (1000, b"0\n")])             # 1000 ms: still in time
    assert got == model and got.startswith("T 1.00 20.00")


_T_PIECES = st.one_of(
    st.sampled_from([b"P", b"T", b"T0 60\n", b"U0 0 0\n", b"V1\n", b"\n", b" ", b"R"]),
    st.from_regex(rb"\AT[ ,]?[+-]?[0-9]{0,3}(\.[0-9]{0,4})?([ ,\t]{1,2}[+-]?[0-9]{1,3}(\.[0-9]{0,4})?){0,2}[\r\n]?\Z"),
    st.binary(max_size=4),
)


@settings(max_examples=100, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(segments=st.lists(st.tuples(st.integers(0, 1500), st.lists(_T_PIECES, max_size=6).map(b"".join)),
                         max_size=8))
def test_t_matches_model_on_random_streams(host: Path, segments) -> None:
    t, segs = 0, []
    for gap, data in segments:
        t += gap
        segs.append((t, data))
    got, model = _proto(segs)
    assert got == model


@pytest.mark.slow
def test_fuzz_target_finds_a_planted_t_bug(tmp_path: Path) -> None:
    """The fuzz target's T reference can fail: a T accepted with one number is caught."""
    if shutil.which("clang++-14") is None:
        pytest.fail("clang++-14 (Debian clang-14 + libclang-rt-14-dev) is needed for the fuzzer")
    src = tmp_path / "src"
    shutil.copytree(FIRMWARE / "basecomp", src)
    f = src / "protocol.cpp"
    text = f.read_text()
    original = "letter_ == 'T' ? 2 :"
    assert text.count(original) == 1
    f.write_text(text.replace(original, "letter_ == 'T' ? 1 :"))
    exe = tmp_path / "fuzz_bad"
    subprocess.run(["clang++-14", "-std=c++17", "-O1", "-fsanitize=fuzzer", "-ffp-contract=off",
                    f"-I{src}", str(FIRMWARE / "host" / "fuzz_protocol.cpp"),
                    *(str(src / n) for n in ("protocol.cpp", "format.cpp", "servo_map.cpp",
                                             "pointing.cpp", "ik_closed.cpp", "magnetometer.cpp",
                                             "calib.cpp")),
                    "-o", str(exe)], check=True, capture_output=True, timeout=180)
    seed = tmp_path / "seed"
    seed.mkdir()
    (seed / "a").write_bytes(b"T5\n")
    res = subprocess.run([str(exe), "-runs=10", f"-artifact_prefix={tmp_path}/", str(seed)],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode != 0 and list(tmp_path.glob("crash-*")), res.stderr[-2000:]
