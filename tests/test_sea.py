"""thesis_lib.data.sea: the synthetic sea against its formulas, checked by independent methods
(numerical integration of the JONSWAP formula, scipy's Welch estimate of the generated
records, scipy.signal.lsim of the roll ODE driven by the generated wave slope)."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from scipy import integrate, signal

from thesis_lib.data import sea


def test_jonswap_integrates_to_hs():
    """∫S df = Hs²/16 (the (1 − 0.287 ln γ) factor normalises to within ~1 %)."""
    for gamma in (1.0, 3.3, 7.0):
        m0, _ = integrate.quad(sea.jonswap, 0.01, 5.0, args=(2.0, 8.0, gamma), limit=400,
                               points=[1 / 8.0])
        assert 4 * math.sqrt(m0) == pytest.approx(2.0, rel=0.02)


def test_pierson_moskowitz_is_gamma_one():
    """γ = 1: S = (5/16) Hs² fp⁴ f⁻⁵ exp(−1.25 (fp/f)⁴) (Bretschneider / PM form)."""
    f = np.linspace(0.05, 1.0, 50)
    fp = 1 / 9.0
    pm = 5 / 16 * 3.0 ** 2 * fp ** 4 * f ** -5 * np.exp(-1.25 * (fp / f) ** 4)
    assert np.allclose(sea.jonswap(f, 3.0, 9.0, gamma=1.0), pm, rtol=1e-12)


@pytest.mark.parametrize("code", sorted(sea.SEA_STATES))
def test_hs_recovered_from_elevation(code):
    m = sea.for_sea_state(code, seed=code)
    t = np.arange(0.0, 3600.0, 0.25)
    eta = m.elevation(t)
    assert 4 * eta.std() == pytest.approx(m.hs_m, rel=0.04)
    s = sea.SEA_STATES[code]
    assert s.hs_range_m[0] <= s.hs_m <= s.hs_range_m[1]


def _band_powers(f, p, edges):
    return np.array([np.trapezoid(p[(f >= a) & (f < b)], f[(f >= a) & (f < b)])
                     for a, b in zip(edges[:-1], edges[1:])])


def test_welch_spectrum_of_elevation_and_motion_matches_formula():
    m = sea.ShipMotion(hs_m=2.0, tp_s=8.0, seed=11, heading_to_waves_deg=60.0)
    fs = 4.0
    t = np.arange(0.0, 7200.0, 1 / fs)
    eta = m.elevation(t)
    att = m.attitude(t)
    f, p_eta = signal.welch(eta, fs=fs, nperseg=4096)
    edges = np.array([0.09, 0.11, 0.125, 0.14, 0.16, 0.2, 0.25])
    assert np.allclose(_band_powers(f, p_eta, edges), _band_powers(f, m.spectrum(f), edges),
                       rtol=0.15)
    for i, which in ((0, "roll"), (1, "pitch")):
        _, p = signal.welch(att[:, i], fs=fs, nperseg=4096)
        ref = m.response_spectrum(f, which)
        assert np.allclose(_band_powers(f, p, edges), _band_powers(f, ref, edges), rtol=0.15)
        # and the totals (the variance of the record)
        assert np.var(att[:, i]) == pytest.approx(np.trapezoid(ref, f), rel=0.1)


def test_roll_is_the_second_order_response_to_the_slope():
    """A time-domain simulation (scipy lsim) of φ'' + 2ζωφ' + ω²φ = ω² · slope_roll(t) gives the
    same roll as the per-component steady-state sum, once the start transient has decayed."""
    m = sea.ShipMotion(hs_m=2.0, tp_s=8.0, seed=5, heading_to_waves_deg=90.0,
                       vessel=sea.Vessel(beam_m=1e-6))     # no beam averaging: slope itself
    t = np.arange(0.0, 400.0, 0.01)
    slope = m.wave_slope(t)
    v = m.vessel
    wn = 2 * math.pi / v.roll_tn
    sys_ = signal.lti([wn ** 2], [1.0, 2 * v.roll_damping * wn, wn ** 2])
    _, y, _ = signal.lsim(sys_, slope, t)               # starts at rest
    roll = m.attitude(t)[:, 0]
    late = t > 200.0                # 1/(ζ ωn) = 13 s: the start transient has decayed
    assert np.max(np.abs(y[late] - roll[late])) < 0.02 * np.max(np.abs(roll))


def test_reproducible_by_seed():
    a = sea.ShipMotion(hs_m=1.0, tp_s=7.0, seed=3).attitude(np.arange(0, 60, 0.5))
    b = sea.ShipMotion(hs_m=1.0, tp_s=7.0, seed=3).attitude(np.arange(0, 60, 0.5))
    c = sea.ShipMotion(hs_m=1.0, tp_s=7.0, seed=4).attitude(np.arange(0, 60, 0.5))
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_heading_and_yaw_noise():
    m = sea.ShipMotion(hs_m=0.3, tp_s=7.5, seed=2, heading_deg=300.0, heading_to_waves_deg=0.0)
    yaw = np.unwrap(m.attitude(np.arange(0.0, 3600.0, 0.5))[:, 2])
    assert np.degrees(np.mean(yaw)) % 360 == pytest.approx(60.0, abs=0.5)   # ccw = -300°
    assert np.degrees(np.std(yaw)) == pytest.approx(m.vessel.yaw_noise_deg, rel=0.25)


def test_head_seas_do_not_roll_and_beam_seas_do_not_pitch():
    t = np.arange(0.0, 300.0, 0.5)
    head = sea.ShipMotion(hs_m=2.0, tp_s=8.0, seed=1, heading_to_waves_deg=0.0).attitude(t)
    beam = sea.ShipMotion(hs_m=2.0, tp_s=8.0, seed=1, heading_to_waves_deg=90.0).attitude(t)
    assert np.max(np.abs(head[:, 0])) < 1e-12 and np.std(head[:, 1]) > 0.005
    assert np.max(np.abs(beam[:, 1])) < 1e-12 and np.std(beam[:, 0]) > 0.02


def test_imo_roll_period():
    # hand computation: C = 0.373 + 0.023*8/3 - 0.043*0.3 = 0.42143; T = 2*C*8/1
    assert sea.imo_roll_period(8.0, 3.0, 30.0, 1.0) == pytest.approx(6.7429, abs=1e-3)


def test_bad_input_named():
    with pytest.raises(ValueError, match="hs_m"):
        sea.ShipMotion(hs_m=-1.0, tp_s=8.0)
    with pytest.raises(ValueError, match="sea state 9"):
        sea.for_sea_state(9)


def test_scenario_file_and_cli(tmp_path):
    out = tmp_path / "s.txt"
    r = subprocess.run([sys.executable, "-m", "thesis_lib.data.sea", "--sea-state", "4", "--seed",
                        "7", "--duration", "20", "--dt", "0.02", "-o", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = np.loadtxt(out)
    head = [ln for ln in out.read_text().splitlines() if ln.startswith("#")]
    assert any("synthetic: yes" in ln for ln in head)
    assert rows.shape == (1001, 4) and np.all(np.diff(rows[:, 0]) > 0)
    m = sea.for_sea_state(4, seed=7)
    att = np.degrees(m.attitude(rows[:, 0]))
    assert np.allclose(rows[:, 1:3], att[:, :2], atol=1e-5)
    r = subprocess.run([sys.executable, "-m", "thesis_lib.data.sea", "--hs", "1", "-o", str(out)],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "--hs needs --tp" in r.stderr
