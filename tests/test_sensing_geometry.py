"""DH frame assignment, sensing physics, topocentric look angles and the hardware tables
(the models behind Figures 1, 6, 9, 10, 15, 16, 18)."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st
from scipy.integrate import solve_ivp

from thesis_lib.arm import dh
from thesis_lib.core import hardware, topocentric
from thesis_lib.sensors import mems as sensing, attitude as sensors
from thesis_lib.arm.kinematics import Arm, dh_transform, pointing_vector
from thesis_lib.paths import FIRMWARE
from thesis_lib.core.rotations import euler_zyx_to_matrix

unit = st.floats(-1, 1, allow_nan=False)
coord = st.floats(-5, 5, allow_nan=False)


@settings(max_examples=60)
@given(p=st.tuples(coord, coord, coord), z=st.tuples(unit, unit, unit),
       ang=st.tuples(st.floats(-3, 3), st.floats(-1.4, 1.4), st.floats(-3, 3)),
       o=st.tuples(coord, coord, coord))
def test_dh_assignment_is_the_dh_procedure(p, z, ang, o):
    """Frame {1} = T0·A(θ, d, a, α) (Eq 2.9); z1 on the axis; x1 ⟂ z0, z1 and meets z0."""
    if np.linalg.norm(z) < 0.1:
        return
    T0 = np.eye(4)
    T0[:3, :3] = euler_zyx_to_matrix(roll=ang[0], pitch=ang[1], yaw=ang[2])
    T0[:3, 3] = o
    # axes a hair from parallel (0 < angle < 1 mrad) put the common normal's feet ~1/angle² away:
    # the closest-point solve loses ~1/angle² of float precision there, so 1e-9 cannot hold;
    # exactly parallel axes take the parallel branch and stay in the test
    sin_angle = np.linalg.norm(np.cross(T0[:3, 2], np.asarray(z) / np.linalg.norm(z)))
    assume(not (1e-9 < sin_angle < 1e-3))
    r = dh.assign(T0, p, z)
    assert np.allclose(r.frame, T0 @ dh_transform(*r.params), atol=1e-9)
    assert np.allclose(r.steps[-1], r.frame, atol=1e-9)
    x1, z1, o1 = r.frame[:3, 0], r.frame[:3, 2], r.frame[:3, 3]
    zu = np.asarray(z) / np.linalg.norm(z)
    assert np.allclose(z1, zu) and np.linalg.norm(np.cross(o1 - np.asarray(p), zu)) < 1e-7
    assert abs(x1 @ T0[:3, 2]) < 1e-9 and abs(x1 @ z1) < 1e-9
    foot = o1 - r.a * x1                        # walking back along x1 lands on z0
    assert np.linalg.norm(np.cross(foot - T0[:3, 3], T0[:3, 2])) < 1e-7
    assert r.a >= 0


@pytest.mark.parametrize("theta", [(0, 0, 0), (0.4, -0.7, 1.1), (-1.2, 0.3, -0.5)])
def test_dh_assignment_on_the_rrr_axes_gives_table_1(theta):
    """Assigning frames to the RRR's actual joint axes reproduces Table 1 and θ."""
    arm = Arm()
    Ts = arm.frames(theta)
    chain = dh.assign_chain(np.eye(4), [(T[:3, 3], T[:3, 2]) for T in Ts[1:]])
    got = np.array([c.params for c in chain])
    want = np.array([(th + off, d, a, al) for th, (off, d, a, al) in zip(theta, arm.dh_table())])
    assert np.allclose(got, want, atol=1e-9)
    assert [c.case for c in chain] == ["intersecting", "parallel", "parallel"]


def test_accelerometer_tilt_round_trip_and_ode_equilibrium():
    """f = Rᵀ[0,0,g]: |f| = g; Eq 3.6–3.7 recover roll and pitch; the mass–spring ODE settles
    at the static deflection −m f/k."""
    roll, pitch = 0.4, -0.3
    R = euler_zyx_to_matrix(roll=roll, pitch=pitch, yaw=1.0)
    r = sensing.accelerometer_response(R, mass=2e-9, stiffness=0.5)
    assert math.isclose(np.linalg.norm(r["specific_force"]), sensing.G)
    got = sensors.tilt_from_accel(r["g_units"])
    assert np.allclose(got, (roll, pitch), atol=1e-12)
    m, k, c = 2e-9, 0.5, 5e-5
    # housing at rest; mass: m x'' = -k x - c x' - m f (gravity pulls it against f)
    for i in range(3):
        sol = solve_ivp(lambda t, y: [y[1], (-k * y[0] - c * y[1]) / m - r["specific_force"][i]],
                        (0, 0.05), [0, 0], rtol=1e-9, atol=1e-15)
        assert math.isclose(sol.y[0, -1], r["deflection"][i], rel_tol=1e-4, abs_tol=1e-15)
    with pytest.raises(ValueError, match="3x3"):
        sensing.accelerometer_response(np.eye(2))


@pytest.fixture(scope="module")
def gyro_runs():
    step = lambda t: np.where(t >= 0.01, 1.0, 0.0)   # noqa: E731
    shock = lambda t: np.where((t > 0.03) & (t < 0.04), 20.0, 0.0)   # noqa: E731
    return (sensing.vibratory_gyro(step), sensing.vibratory_gyro(step, shock),
            sensing.vibratory_gyro(lambda t: -2.5 + 0 * t))


def test_gyro_output_is_proportional_to_rate(gyro_runs):
    base, _, neg = gyro_runs
    p = base.params
    late = base.t > 0.05
    assert np.allclose(base.rate_estimate[late], 1.0, atol=0.01)
    assert np.allclose(neg.rate_estimate[neg.t > 0.05], -2.5, atol=0.025)
    # Coriolis amplitude of each mass: |H(ωd)|·2Ω·X0·ωd (steady-state response, Eq 3.1)
    wd, ws = 2 * math.pi * p.drive_hz, 2 * math.pi * p.sense_hz
    H = 1 / abs(complex(ws * ws - wd * wd, wd * ws / p.sense_q))
    amp = H * 2 * 1.0 * p.drive_amplitude * wd
    assert math.isclose(np.abs(base.y1[late]).max(), amp, rel_tol=0.02)
    assert np.allclose(base.y1[late], -base.y2[late], atol=1e-3 * amp)


def test_gyro_rejects_linear_acceleration(gyro_runs):
    base, shocked, _ = gyro_runs
    assert np.abs(shocked.y1 - base.y1).max() > 10 * np.abs(base.y1).max()
    assert np.allclose(shocked.y1 - shocked.y2, base.y1 - base.y2, rtol=0, atol=1e-15)
    assert np.allclose(shocked.rate_estimate, base.rate_estimate, atol=1e-9)


@settings(max_examples=50)
@given(az=st.floats(0, 2 * math.pi - 1e-6), el=st.floats(-1.5, 1.5))
def test_look_angles_are_the_arms_pointing(az, el):
    """Azimuth from north towards east, elevation up; world x N, y W, z U (§4): the arm's
    pointing vector with (yaw, pitch) = (−A_z, −E_l) is the look vector."""
    d = topocentric.look_vector(az, el)
    east, north, up = -d[1], d[0], d[2]
    assert math.isclose(math.atan2(east, north) % (2 * math.pi), az, abs_tol=1e-9) or \
        math.isclose(abs(math.atan2(east, north) % (2 * math.pi) - az), 2 * math.pi, abs_tol=1e-9)
    assert math.isclose(math.asin(up), el, abs_tol=1e-9)
    assert np.allclose(pointing_vector(*topocentric.pointing_from_look(az, el)), d)
    a2, e2 = topocentric.look_angles_of(d)
    assert math.isclose(math.cos(a2 - az), 1.0, abs_tol=1e-9) and math.isclose(e2, el, abs_tol=1e-9)


def test_servo_law_matches_the_harness_decoder_and_firmware():
    """hardware.servo_pulse_us is the firmware's U mapping: the harness's independent decoder
    (twin.joint_from_width) reads back int θ within the 1856/180 µs quantisation."""
    from thesis_lib.devices.twin import joint_from_width

    th = np.linspace(-95, 95, 1901)
    back = joint_from_width(hardware.servo_pulse_us(th))
    want = np.clip(np.trunc(th), -90, 90)
    assert np.all(np.abs(back - want) < 180 / 1856 + 1e-9)
    assert hardware.servo_pulse_us(90) == 544 and hardware.servo_pulse_us(-90) == 2400
    src = (FIRMWARE / "basecomp" / "servo_map.h").read_text()
    assert re.search(r"#define SERVO_MIN_US HW_SERVO_MIN_US\b", src)
    assert re.search(r"#define SERVO_MAX_US HW_SERVO_MAX_US\b", src)
    facts = (FIRMWARE / "basecomp" / "hw_facts.h").read_text()
    assert re.search(rf"#define HW_SERVO_MIN_US {hardware.SERVO_MIN_US}\b", facts)
    assert re.search(rf"#define HW_SERVO_MAX_US {hardware.SERVO_MAX_US}\b", facts)


def test_pin_use_matches_the_firmware():
    """Servo pins 9–11 are PB1–PB3 in the Timer1 driver; I2C uses the TWI (A4/A5 on a UNO)."""
    src = (FIRMWARE / "basecomp" / "servo_timer1.cpp").read_text()
    assert re.search(r"DDRB \|= _BV\(PB1\) \| _BV\(PB2\) \| _BV\(PB3\)", src)
    for k, pin in enumerate(("D9", "D10", "D11")):
        assert f"θ{k + 1}" in hardware.UNO_PIN_USE[pin] and f"PB{k + 1}" in hardware.UNO_PIN_USE[pin]
    assert "i2c_begin(" in (FIRMWARE / "basecomp" / "basecomp.ino").read_text()
    assert "TWCR" in (FIRMWARE / "basecomp" / "i2c_regs.cpp").read_text()  # the TWI itself
    assert "SDA" in hardware.UNO_PIN_USE["A4"] and "SCL" in hardware.UNO_PIN_USE["A5"]
    assert {c["address"] for c in hardware.GY87_CHIPS.values()} == {0x68, 0x1E}
