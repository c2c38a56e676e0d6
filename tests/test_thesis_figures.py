"""Figures 1, 2, 6, 9, 10, 15, 16, 18, 19, 20, 37: each is made (PNG + SVG) and what it draws
is the model's (the drawn lines are compared with an independent computation)."""
from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from thesis_lib.arm import dh
from thesis_lib import figures, paths
from thesis_lib.core import hardware
from thesis_lib.sensors import attitude as sensors  # noqa: E402
from thesis_lib.studies.table6 import load_table6  # noqa: E402
from thesis_lib.arm.kinematics import Arm  # noqa: E402


@pytest.fixture(autouse=True)
def figdir(tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "FIGURES", tmp_path)
    yield tmp_path
    plt.close("all")


def _made(figdir, name):
    for ext in ("png", "svg"):
        p = figdir / f"{name}.{ext}"
        assert p.is_file() and p.stat().st_size > 1000, p


def _lines3d(ax):
    return [np.array(ln.get_data_3d()).T for ln in ax.lines]


def _has_segment(ax, a, b, tol=1e-9):
    for pts in _lines3d(ax):
        if len(pts) == 2 and np.allclose(pts[0], a, atol=tol) and np.allclose(pts[1], b, atol=tol):
            return True
    return False


def test_fig1_direction_is_the_look_vector(figdir):
    az, el = math.radians(200), math.radians(35)
    fig = figures.fig1(az, el)
    _made(figdir, "fig1")
    ax = fig.axes[0]
    d = np.array([math.cos(el) * math.cos(az), -math.cos(el) * math.sin(az), math.sin(el)])
    h = d * [1, 1, 0] / math.cos(el)
    assert _has_segment(ax, np.zeros(3), h)            # the azimuth's ray on the horizon
    assert _has_segment(ax, h, d)                      # dropped to it from the satellite
    assert "yaw_e = −A_z = 160°" in fig.texts[0].get_text()


def test_fig2_draws_the_arm_by_forward_kinematics(figdir):
    theta = (0.3, 0.5, -0.4)
    fig = figures.fig2(theta)
    _made(figdir, "fig2")
    P = Arm().joint_positions(theta)
    assert any(p.shape == P.shape and np.allclose(p, P) for p in _lines3d(fig.axes[0]))


def test_fig6_frames_are_the_dh_products(figdir):
    fig = figures.fig6()
    _made(figdir, "fig6")
    r = dh.assign(np.eye(4), *figures.diagram_figs.DH_EXAMPLE)
    from thesis_lib.arm.kinematics import dh_transform

    # each panel's solid frame is T0·(partial product of Rz Tz Tx Rx); the last is {1}
    partial = [dh_transform(r.theta, 0, 0, 0), dh_transform(r.theta, r.d, 0, 0),
               dh_transform(r.theta, r.d, r.a, 0), dh_transform(*r.params)]
    for ax, T in zip(fig.axes[1:], partial):
        o = T[:3, 3]
        for k in range(3):
            assert _has_segment(ax, o, o + T[:3, k])
    assert np.allclose(partial[-1], r.frame)


def test_fig9_readings_are_the_decomposition_of_gravity(figdir):
    fig = figures.fig9(roll=0.0, pitch=math.radians(30))
    _made(figdir, "fig9")
    ax = fig.axes[1]
    x, ax_read = ax.lines[0].get_data()
    beta = np.radians(x)
    assert np.allclose(ax_read, -np.sin(beta))                     # A_x = −sin β
    assert np.allclose(ax.lines[4].get_ydata(), np.cos(beta))      # A_z = cos β (roll 0)


def test_fig10_draws_the_simulated_gyro(figdir):
    from thesis_lib.sensors import mems as sensing

    run = sensing.vibratory_gyro(lambda t: 0.5 + 0 * t, duration=0.03)
    fig = figures.fig10(run)
    _made(figdir, "fig10")
    assert np.allclose(fig.axes[2].lines[1].get_ydata(), run.rate_estimate)
    assert np.allclose(fig.axes[1].lines[0].get_ydata(), run.y1 * 1e9)


def test_fig15_highlights_the_pins_the_firmware_uses(figdir):
    fig = figures.fig15()
    _made(figdir, "fig15")
    gold = [p for p in fig.axes[0].patches
            if matplotlib.colors.to_hex(p.get_facecolor()) == matplotlib.colors.to_hex("gold")]
    on_header = sum(hardware.UNO_POWER.count(n) if n in hardware.UNO_POWER else 1
                    for n in hardware.UNO_PIN_USE)
    assert len(gold) == on_header            # both GND pins of the power header
    texts = " ".join(t.get_text() for t in fig.axes[0].texts)
    assert "D9: servo 1 (θ1) pulse, PB1" in texts and "rendering" in fig.axes[0].get_title()


def test_fig16_horn_angles_follow_the_pulse_law(figdir):
    pulses = (544, 1472, 2400)
    fig = figures.fig16(pulses)
    _made(figdir, "fig16")
    horns = [ln for ln in fig.axes[0].lines]
    for ln, w in zip(horns, pulses):
        x, y = ln.get_data()
        assert math.isclose(math.degrees(math.atan2(y[1], x[1])) % 360,
                            (w - 544) * 180 / 1856, abs_tol=1e-9)
    th, w = fig.axes[1].lines[0].get_data()
    assert np.array_equal(w, hardware.servo_pulse_us(th))
    assert "rendering" in fig.axes[0].get_title()


def test_fig18_readings_invert_to_the_attitude(figdir):
    """The readings drawn are the model's: Eq 3.6/3.7 and 3.11 on them give the attitude."""
    roll, pitch, yaw = 0.3, -0.2, 0.6
    fig = figures.fig18(roll, pitch, yaw)
    _made(figdir, "fig18")
    txt = fig.texts[-1].get_text()
    nums = [float(v) for v in txt.replace("+", " ").replace(",", " ").replace(";", " ").split()
            if v.lstrip("-").replace(".", "").isdigit()]
    acc, mag = np.array(nums[:3]), np.array(nums[3:6])
    r, p = sensors.tilt_from_accel(acc)
    assert abs(r - roll) < 0.02 and abs(p - pitch) < 0.02           # 2-decimal text
    assert abs(sensors.heading_from_mag(mag, roll, pitch) - yaw) < 0.03


def test_fig20_renders_the_kinematic_model(figdir):
    theta = (0.2, 0.6, 0.4)
    fig = figures.fig20(theta)
    _made(figdir, "fig20")
    P = Arm().joint_positions(theta)
    assert any(p.shape == P.shape and np.allclose(p, P) for p in _lines3d(fig.axes[0]))
    xs, zs = fig.axes[1].lines[0].get_data()
    assert np.allclose(zs, P[:, 2]) and np.allclose(np.hypot(P[:, 0], P[:, 1]), np.abs(xs))


def _table_rows():
    tab = load_table6()
    return [dict(pose=int(tab["pose"][i]), roll_b=float(tab["roll_b"][i]),
                 pitch_b=float(tab["pitch_b"][i]), yaw_b=float(tab["yaw_b"][i]),
                 theta1=float(tab["theta1"][i]), theta2=float(tab["theta2"][i]),
                 theta3=float(tab["theta3"][i]), yaw_e=0.0, pitch_e=60.0, error_deg=0.0)
            for i in range(len(tab["pose"]))]


def _check_fig37(fig, rows):
    arm = Arm()
    for ax, r in zip(fig.axes, rows):
        th = np.radians([r["theta1"], r["theta2"], r["theta3"]])
        base = np.radians([r["roll_b"], r["pitch_b"], r["yaw_b"]])
        P = arm.joint_positions(th, base)
        assert any(p.shape == P.shape and np.allclose(p, P) for p in _lines3d(ax))
        assert _has_segment(ax, P[-1], P[-1] + 8.0 * arm.pointing_direction(th, base))


def test_fig37_renders_the_rows_it_is_given(figdir):
    rows = _table_rows()
    fig = figures.fig37(rows)
    _made(figdir, "fig37")
    _check_fig37(fig, rows)
    assert "rendering" in fig._suptitle.get_text()
    with pytest.raises(ValueError, match="rows is empty"):
        figures.fig37([])


@pytest.mark.slow
def test_fig37_from_the_emulated_experiment(figdir):
    """One Table 6 pose through the real study on the emulated prototype, then drawn."""
    from thesis_lib.devices.prototype import Prototype
    from thesis_lib.studies.table6 import table6_experiment

    tab = {k: v[3:4] for k, v in load_table6().items()}
    with Prototype.open(port="emulated", lockstep=True, seed=2) as p:
        rows = table6_experiment(p, tab, min_settle_s=3.0)
    assert rows[0]["error_deg"] < 3.0
    _check_fig37(figures.fig37(rows), rows)


@pytest.mark.slow
def test_fig19_draws_the_decoded_transaction(figdir):
    from thesis_lib.devices import i2c
    from thesis_lib.studies.i2c_bus import capture_bus

    cap = capture_bus(0.05)
    fig = figures.fig19(cap)
    _made(figdir, "fig19")
    lanes = fig.axes[2]
    boxes = [t.get_text() for t in lanes.texts]
    tx = cap.transaction_of(cap.loop[0])
    data = [f"0x{b:02X}" for b in tx.transfers[1].data]
    i = boxes.index("0x68 R\n0xD1")
    assert [b for b in boxes[i:] if b.startswith("0x") and "\n" not in b][:14] == data
    assert f"ax {i2c.sample_counts(cap.loop[0])['ax']}" in " ".join(boxes)
    table = fig.axes[1].tables[0]
    cells = [table[r, 3].get_text().get_text() for r in range(1, len(cap.setup) + 1)]
    assert cells[1] == "0x6B PWR_MGMT_1" and cells[-1] == "0x02 MODE"
