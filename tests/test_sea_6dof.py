"""Six degrees of freedom of thesis_lib.data.sea (issue 19): the analytic body rates and
specific force against central finite differences of the rotation matrices and positions
(an independent route: no analytic derivative is used), the datasheet envelope's amplitudes,
and the accelerometer at rest."""
from __future__ import annotations

import numpy as np
import pytest

from thesis_lib.core import angles
from thesis_lib.data import sea

G = 9.80665


def _R(att):
    return angles.zyx_matrices(roll=att[:, 0], pitch=att[:, 1], yaw=att[:, 2]).reshape(-1, 3, 3)


MOTIONS = {
    "ss5_quartering": lambda: sea.for_sea_state(5, seed=3, heading_deg=30.0,
                                                heading_to_waves_deg=60.0),
    "ss6_beam_speed": lambda: sea.for_sea_state(6, seed=4, heading_deg=200.0,
                                                heading_to_waves_deg=100.0, speed_m_s=4.0),
    "envelope": lambda: sea.ShipMotion.envelope(heading_deg=45.0),
}


@pytest.mark.parametrize("name", sorted(MOTIONS))
def test_angular_rate_is_the_derivative_of_the_rotation(name):
    m = MOTIONS[name]()
    t = np.linspace(3.0, 200.0, 400)
    h = 1e-4
    Rp, Rm, R0 = _R(m.attitude(t + h)), _R(m.attitude(t - h)), _R(m.attitude(t))
    S = np.einsum("nji,njk->nik", R0, (Rp - Rm) / (2 * h))     # Rᵀ Ṙ = [ω]×
    w_fd = np.column_stack([S[:, 2, 1], S[:, 0, 2], S[:, 1, 0]])
    w = m.angular_rate(t)
    assert np.abs(w).max() > 0.01
    assert np.allclose(w, w_fd, atol=2e-6 * max(1.0, np.abs(w).max()) + 1e-7)


@pytest.mark.parametrize("name", sorted(MOTIONS))
@pytest.mark.parametrize("arm", [(0.0, 0.0, 0.0), (2.0, -1.0, 15.0)])
def test_specific_force_is_what_a_point_of_the_body_feels(name, arm):
    """f = Rᵀ(p̈ − g) with p = c + R r the sensor's world position, p̈ by central differences."""
    m = MOTIONS[name]()
    t = np.linspace(3.0, 200.0, 300)
    h = 2e-3
    r = np.array(arm)

    def p(tt):
        return m.position(tt) + np.einsum("nij,j->ni", _R(m.attitude(tt)), r)

    acc = (p(t + h) - 2 * p(t) + p(t - h)) / h ** 2
    f_fd = np.einsum("nji,nj->ni", _R(m.attitude(t)), acc - np.array([0.0, 0.0, -G]))
    f = m.specific_force(t, lever_arm_m=arm)
    assert np.allclose(f, f_fd, atol=2e-4)
    # the lever arm matters: a 15 m mast feels more than the motion centre
    if arm[2]:
        f0 = m.specific_force(t)
        assert np.std(f[:, 1] - f0[:, 1]) > 0.05


def test_position_finite_differences_match_the_analytic_acceleration():
    m = sea.for_sea_state(4, seed=9, heading_deg=75.0)
    t = np.linspace(0.0, 300.0, 500)
    h = 2e-3
    pos = m.position
    acc_fd = (pos(t + h) - 2 * pos(t) + pos(t - h)) / h ** 2
    assert np.allclose(m.acceleration(t), acc_fd, atol=1e-4)


def test_heave_follows_long_waves_and_translations_have_sensible_size():
    """Heave RAO → 1 for long waves: a sea of long swell (Tp 20 s, far below the 4 s heave
    resonance, waves ≫ the hull) heaves the ship with the wave; the surge/sway of head and beam
    seas lie along the ship's axes."""
    m = sea.ShipMotion(hs_m=2.0, tp_s=20.0, seed=5, heading_to_waves_deg=0.0)
    t = np.arange(0.0, 1200.0, 0.5)
    z = m.position(t)[:, 2]
    eta = m.elevation(t)
    assert np.corrcoef(z, eta)[0, 1] > 0.97
    assert np.std(z) == pytest.approx(np.std(eta), rel=0.1)
    head = m.position(t)
    assert np.std(head[:, 1]) < 1e-9 * np.std(head[:, 0])      # head seas: no sway
    beam = sea.ShipMotion(hs_m=2.0, tp_s=20.0, seed=5, heading_to_waves_deg=90.0).position(t)
    assert np.std(beam[:, 0]) < 1e-9 * np.std(beam[:, 1])      # beam seas: no surge


def test_envelope_has_the_amplitudes_it_claims():
    e = sea.ShipMotion.envelope()
    T = 120.0                              # a common multiple of 8, 6 and 15 s
    t = np.arange(0.0, T, 0.005)
    att = e.attitude(t)
    assert np.degrees(np.abs(att).max(axis=0)) == pytest.approx([25.0, 15.0, 8.0], abs=0.01)
    h = 1e-3
    acc = (e.position(t + h) - 2 * e.position(t) + e.position(t - h)) / h ** 2
    assert np.abs(acc).max(axis=0) / G == pytest.approx([0.2, 0.2, 0.5], abs=1e-3)
    # the periods: zero crossings of roll every half period
    sgn = np.signbit(att[:, 0]).astype(int)
    assert np.count_nonzero(np.diff(sgn)) == pytest.approx(2 * T / 8.0, abs=1)


def test_at_rest_an_accelerometer_reads_plus_g_up():
    still = sea.ShipMotion.envelope(roll_deg=0, pitch_deg=0, yaw_deg=0, heave_g=0, surge_g=0,
                                    sway_g=0, heading_deg=123.0)
    t = np.linspace(0.0, 50.0, 11)
    for arm in ((0, 0, 0), (3.0, -2.0, 15.0)):
        assert np.allclose(still.specific_force(t, arm), [0.0, 0.0, G], atol=1e-12)
    assert np.allclose(still.angular_rate(t), 0.0)


def test_six_dof_scenario_file(tmp_path):
    m = sea.for_sea_state(4, seed=7)
    path = m.write_scenario(tmp_path / "s6.txt", 10.0, 0.05, lever_arm_m=(0.0, 0.0, 5.0))
    rows = np.loadtxt(path)
    assert rows.shape == (201, 10)
    text = path.read_text()
    assert "synthetic: yes" in text and "lever_arm_m=0,0,5" in text
    f, w = m.imu(rows[:, 0], (0.0, 0.0, 5.0))
    assert np.allclose(rows[:, 4:7], f, atol=1e-5)
    assert np.allclose(rows[:, 7:10], w, atol=1e-6)
    old = np.loadtxt(m.write_scenario(tmp_path / "s4.txt", 10.0, 0.05))
    assert old.shape == (201, 4) and np.allclose(old, rows[:, :4])
    with pytest.raises(ValueError, match="lever_arm_m"):
        m.specific_force([0.0], lever_arm_m=(0.0, float("nan"), 1.0))
    with pytest.raises(ValueError, match="roll_period_s"):
        sea.ShipMotion.envelope(roll_period_s=0.0)
