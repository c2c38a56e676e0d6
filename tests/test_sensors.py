"""thesis_lib.sensors.attitude against the printed equations, sympy, scipy's rotations and hand values."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from thesis_lib.sensors import attitude as S


def test_sketch_constants_are_the_printed_equations():
    # Appendix C: AcX = (AX - 200)/16400 ... MgZ = (MZ + 302)/348, GyX = GX/2500
    acc = S.condition_acc([16600, 16700, 15800])
    assert acc == pytest.approx([(16600 - 200) / 16400, (16700 - 200) / 16500,
                                 (15800 + 800) / 16600])
    mag = S.condition_mag([-36, 667, 46])
    assert mag == pytest.approx([(-36 + 390) / 354, (667 - 302) / 365, (46 + 302) / 348])
    assert S.condition_gyr([2500, -5000, 1]) == pytest.approx([1.0, -2.0, 1 / 2500])


def test_condition_vectorised_equals_single():
    rng = np.random.default_rng(0)
    counts = rng.integers(-20000, 20000, size=(7, 3))
    many = S.condition_acc(counts)
    for row, out in zip(counts, many):
        assert S.condition_acc(row) == pytest.approx(out)


def test_table5_derivation_and_mgy_swap():
    rows = {r["axis"]: r for r in S.table5_rows()}
    for axis in ("AcX", "AcY", "AcZ", "MgX"):
        r = rows[axis]
        assert (r["Vos_from_range"], r["gain_from_range"]) == (r["Vos_printed"], r["gain_printed"])
    # MgY: (615+5)/2 = 310 and (615-5)/2 = 305 -- the printed row has them swapped
    assert (rows["MgY"]["Vos_from_range"], rows["MgY"]["gain_from_range"]) == (310, 305)
    assert (rows["MgY"]["Vos_printed"], rows["MgY"]["gain_printed"]) == (305, 310)
    assert rows["MgZ"]["Vmax"] is None  # Table 5 has no MgZ row
    # the accelerometer rows agree with the sketch
    for k, axis in enumerate(("AcX", "AcY", "AcZ")):
        assert rows[axis]["Vos_printed"] == S.SKETCH.acc_offset[k]
        assert rows[axis]["gain_printed"] == S.SKETCH.acc_gain[k]


def test_table5_csv_matches_module():
    from thesis_lib.paths import DATA
    lines = [ln for ln in (DATA / "thesis_table5.csv").read_text().splitlines()
             if not ln.startswith("#")]
    header, *rows = lines
    assert header == "axis,vmax,vmin,vos,gain"
    for row in rows:
        axis, vmax, vmin, vos, gain = row.split(",")
        p = S.TABLE5_PRINTED[axis]
        assert (p["Vmax"], p["Vmin"], p["Vos"], p["gain"]) == tuple(map(int, (vmax, vmin, vos, gain)))


def test_gyro_scale_error():
    # MPU6050 at +-250 deg/s: 131 LSB/(deg/s) -> rad/s divisor 131 * 180/pi = 7505.75
    assert S.sketch_gyro_scale_error() == pytest.approx(131 * 180 / math.pi / 2500)
    assert 3.0 < S.sketch_gyro_scale_error() < 3.01


def test_conditioning_json_roundtrip_and_errors():
    for c in S.CONDITIONINGS.values():
        back = S.Conditioning.from_json(c.to_json())
        assert back == c and back.note == c.note
        assert S.get_conditioning(c.name) is c
    with pytest.raises(ValueError, match="zero"):
        S.Conditioning(name="bad", acc_gain=(1, 0, 1))
    with pytest.raises(ValueError, match="sign"):
        S.Conditioning(name="bad", mag_sign=(1, 2, 1))
    with pytest.raises(ValueError, match="unknown keys"):
        S.Conditioning.from_json('{"name": "x", "foo": 1}')
    with pytest.raises(ValueError, match="unknown conditioning"):
        S.get_conditioning("nope")


def test_counts_inverse_of_conditioning():
    rng = np.random.default_rng(1)
    v = rng.uniform(-1.2, 1.2, size=(50, 3))
    for c in (S.SKETCH, S.TABLE5, S.SUNSIDED):
        for sensor, fn in (("acc", S.condition_acc), ("mag", S.condition_mag)):
            counts = S.counts_from_values(v, c, sensor)
            assert counts.dtype == np.int16
            gain = np.asarray(getattr(c, f"{sensor}_gain"))
            assert np.all(np.abs(fn(counts, c) - v) <= 0.5 / gain + 1e-12)


def _random_attitudes(n, rng):
    roll = rng.uniform(-np.pi, np.pi, n)
    pitch = rng.uniform(-1.4, 1.4, n)
    yaw = rng.uniform(-np.pi, np.pi, n)
    return roll, pitch, yaw


def test_tilt_inverts_eq35_with_scipy_rotation():
    rng = np.random.default_rng(2)
    roll, pitch, yaw = _random_attitudes(200, rng)
    rot = Rotation.from_euler("ZYX", np.column_stack([yaw, pitch, roll]))  # body -> world
    acc = rot.inv().apply([0.0, 0.0, 9.81])  # specific force at rest, body frame
    r, p = S.tilt_from_accel(acc)
    assert np.allclose(r, roll, atol=1e-12) and np.allclose(p, pitch, atol=1e-12)
    assert np.allclose(S.accel_from_tilt(roll, pitch, 9.81), acc, atol=1e-12)
    r1, p1 = S.tilt_from_accel(acc[0])
    assert isinstance(r1, float) and r1 == pytest.approx(roll[0])


def test_heading_recovers_yaw_any_tilt_and_field():
    rng = np.random.default_rng(3)
    roll, pitch, yaw = _random_attitudes(300, rng)
    rot = Rotation.from_euler("ZYX", np.column_stack([yaw, pitch, roll]))
    for incl in (-1.2, -0.66, 0.0, 0.9):  # delta of Eq 3.8 (NWU, z up)
        field = 0.3 * np.array([math.cos(incl), 0.0, math.sin(incl)])
        mag = rot.inv().apply(field)
        est = S.heading_from_mag(mag, roll, pitch)
        err = np.angle(np.exp(1j * (est - yaw)))
        assert np.max(np.abs(err)) < 1e-10
        assert np.allclose(S.mag_from_attitude(roll, pitch, yaw, field), mag, atol=1e-12)
    att = S.attitude_from_acc_mag(rot.inv().apply([0, 0, 1.0]), rot.inv().apply([0.4, 0, 0.2]))
    assert np.allclose(np.angle(np.exp(1j * (att[:, 2] - yaw))), 0, atol=1e-10)


def test_heading_hand_case_flat():
    # level sensor, body x pointing 90 deg west of north (yaw +90 deg in NWU): field along -y
    assert S.heading_from_mag([0.0, -1.0, 0.5], 0.0, 0.0) == pytest.approx(math.pi / 2)
    assert S.heading_from_mag([1.0, 0.0, -0.5], 0.0, 0.0) == pytest.approx(0.0)


def test_shape_errors():
    with pytest.raises(ValueError, match="N x 3"):
        S.tilt_from_accel(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="mag"):
        S.heading_from_mag(np.zeros(4), 0.0, 0.0)
    with pytest.raises(ValueError, match="roll has 2 values for 3 magnetometer samples"):
        S.heading_from_mag(np.ones((3, 3)), [0.0, 0.1], 0.0)


def test_fit_hard_iron():
    rng = np.random.default_rng(5)
    d = rng.standard_normal((500, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    c0 = np.array([12.0, -137.0, 25.0])
    c, r = S.fit_hard_iron(c0 + 300 * d + rng.normal(0, 1, (500, 3)))
    assert np.allclose(c, c0, atol=0.5) and r == pytest.approx(300, abs=0.5)
    with pytest.raises(ValueError):
        S.fit_hard_iron(np.zeros((3, 3)))


def test_calibration_from_extremes_recovers_sketch_constants():
    from thesis_lib.data import synthetic as Y

    poses = [[np.pi, 0, 0], [np.pi / 2, 0, 0], [-np.pi / 2, 0, 0], [0, -np.pi / 2, 0],
             [0, np.pi / 2, 0], [0, 0, 0]]
    m = Y.steps([2, 4, 6, 8, 10, 12], poses, ramp=0.5)
    res = Y.generate(m, 14.0, 20.0, noise=False)
    vos, gain = S.calibration_from_extremes(res.recording.acc, q=0)
    assert np.allclose(vos, S.SKETCH.acc_offset, atol=1.0)
    assert np.allclose(gain, S.SKETCH.acc_gain, atol=1.0)
    # Table 5's own rows through the same formula
    assert S.table5_derived(16600, -16200) == (200, 16400)


@pytest.mark.thesis_text
def test_table5_module_is_the_printed_table():
    """TABLE5_PRINTED against the thesis text itself ("16.6k" = 16600; AcY's V_min is printed
    "-16.3" with the k lost, read as -16300)."""
    from thesis_lib.paths import THESIS_TEXT

    lines = THESIS_TEXT.read_text(encoding="utf-8").splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith("Tabela 5 –") and "\t" not in ln)
    assert lines[i + 2].split("\t") == ["ADC", "Vmax", "Vmin", "Vos", "Ganho"]

    def num(text):
        v = float(text.replace("k", "")) * (1000 if text.endswith("k") else 1)
        return v * 1000 if text == "-16.3" else v

    printed = {}
    for ln in lines[i + 3:i + 8]:
        axis, *vals = ln.split("\t")
        printed[axis] = dict(zip(("Vmax", "Vmin", "Vos", "gain"), map(num, vals)))
    assert printed == {k: {f: float(v) for f, v in d.items()} for k, d in S.TABLE5_PRINTED.items()}


@pytest.mark.parametrize("bad", [[0.0, 0.0, 0.0], [np.nan, 0.0, 1.0], [np.inf, 1.0, 0.0]])
def test_tilt_and_heading_reject_rows_without_direction(bad):
    from thesis_lib.sensors.attitude import heading_from_mag, tilt_from_accel

    good = [0.1, -0.2, 0.97]
    with pytest.raises(ValueError, match=r"acc: row 1 .*no direction"):
        tilt_from_accel(np.array([good, bad, good]))
    with pytest.raises(ValueError, match=r"mag: row 2 .*no direction"):
        heading_from_mag(np.array([good, good, bad]), [0.0] * 3, [0.0] * 3)
    # the good rows alone still work
    assert np.isfinite(tilt_from_accel(np.array([good, good]))[0]).all()
