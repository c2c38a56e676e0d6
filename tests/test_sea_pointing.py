"""The sea-pointing study (thesis_lib.studies.sea_pointing): its error measure against an
independent composition (scipy's rotations and the arm's own forward kinematics), its dish
beamwidth by hand, the CSV format, and a short end-to-end run through the emulated prototype."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from thesis_lib.core import satellite
from thesis_lib.data import sea
from thesis_lib.arm.kinematics import Arm, pointing_vector
from thesis_lib.studies import sea_pointing as sp


def test_pointing_error_against_scipy_and_forward_kinematics():
    rng = np.random.default_rng(4)
    tgt = sp.ship_target()
    arm = Arm()
    th = rng.uniform(-1.2, 1.2, (40, 3))
    rpy = rng.uniform(-0.4, 0.4, (40, 3))
    got = sp.pointing_error_deg(th, rpy, tgt)
    want_dir = pointing_vector(*tgt.pointing)
    for i in range(40):
        u = pointing_vector(*arm.pointing(th[i], (0.0, 0.0, 0.0)))      # Eq 2.10 x axis
        d = Rotation.from_euler("ZYX", rpy[i, ::-1]).apply(u)          # base: Rz Ry Rx
        ref = math.degrees(math.acos(np.clip(d @ want_dir, -1, 1)))
        assert got[i] == pytest.approx(ref, abs=1e-6)


def test_beamwidth_by_hand():
    # λ = c/f = 0.0249827 m; 70·λ/D = 2.9146° for D = 0.6 m
    assert sp.beamwidth_deg(0.6, 12e9) == pytest.approx(2.9146, abs=1e-3)
    assert sp.HALF_BEAM_DEG == pytest.approx(1.4573, abs=1e-3)


def test_none_on_a_calm_sea_only_loses_the_truncation():
    tgt = sp.ship_target()
    calm = sea.ShipMotion(hs_m=1e-4, tp_s=8.0, seed=1,
                          vessel=sea.Vessel(yaw_noise_deg=1e-6))
    run = sp.run_none(calm, tgt, 30.0)
    s = sp.summarize(run)
    assert np.all(run.joints_deg == np.trunc(run.joints_deg))
    # whole-degree joints (the firmware truncates): small-angle error of the lost fractions,
    # Δθ1 along the horizon (× cos E_l) and Δ(θ2 + θ3) in elevation
    th1 = math.degrees(tgt.yaw_e)                       # ship heading 0: θ1 = Yaw_e
    half = math.degrees(tgt.elevation) / 2
    d1, d23 = th1 - math.trunc(th1), 2 * (half - math.trunc(half))
    approx = math.hypot(d1 * math.cos(tgt.elevation), d23)
    assert s["rms_deg"] == pytest.approx(approx, abs=0.02)
    assert s["in_beam"] == float(approx < sp.HALF_BEAM_DEG)


def test_none_gets_worse_with_the_sea():
    tgt = sp.ship_target()
    rms = [sp.summarize(sp.run_none(sea.for_sea_state(c, seed=c), tgt, 300.0))["rms_deg"]
           for c in (2, 4, 6)]
    assert rms[0] < rms[1] < rms[2]


def test_unreachable_heading_is_refused():
    tgt = sp.ship_target()
    with pytest.raises(ValueError, match="outside θ1"):
        sp.run_none(sea.ShipMotion(hs_m=1.0, tp_s=8.0, heading_deg=180.0), tgt, 5.0)


def test_csv_round_trip(tmp_path):
    rows = [{"strategy": "none", "sea_state": 3, "hs_m": 0.88, "tp_s": 7.5, "rms_deg": 1.23456,
             "p95_deg": 2.5, "in_beam": 0.5}]
    p = sp.write_csv(rows, tmp_path / "t.csv")
    assert p.read_text().splitlines()[0] == "strategy,sea_state,hs_m,tp_s,rms_deg,p95_deg,in_beam"
    back = sp.read_csv(p)
    assert back[0]["sea_state"] == 3 and back[0]["rms_deg"] == pytest.approx(1.235)
    (tmp_path / "bad.csv").write_text("strategy,x\nnone,1\n")
    with pytest.raises(ValueError, match="header"):
        sp.read_csv(tmp_path / "bad.csv")


@pytest.mark.slow
def test_end_to_end_host_and_onboard():
    """Through the emulated prototype (lockstep, 25 s of a rough sea): the thesis's host loop
    keeps the error below the uncompensated arm's, the onboard mode below the host's; the
    error computed here from the HS-422 models' joints on the true base is the one the
    harness computes in C (its truth log)."""
    tgt = sp.ship_target()
    m = sea.for_sea_state(5, seed=7, heading_deg=sp.HEADING_DEG,
                          heading_to_waves_deg=sp.WAVES_FROM_DEG)
    none = sp.summarize(sp.run_none(m, tgt, 25.0, settle_s=10.0))
    host_run = sp.run_host(m, tgt, 25.0, settle_s=10.0)
    onboard_run = sp.run_onboard(m, tgt, 25.0, settle_s=10.0)
    host, onboard = sp.summarize(host_run), sp.summarize(onboard_run)
    assert onboard["rms_deg"] < host["rms_deg"] < none["rms_deg"]
    assert 0.03 < host_run.info["cycle_s"] < 0.1     # R + silent U at 9600 baud, 50 Hz loop
    assert onboard_run.info["accepted_target"] == pytest.approx(
        (tgt.yaw_e, tgt.elevation), abs=math.radians(0.006))     # 2 decimals of a degree
    for run in (host_run, onboard_run):
        late = run.t >= 10.0
        assert np.all(np.isfinite(run.error_deg[late]))
        assert np.allclose(run.error_deg, run.info["harness_error_deg"], atol=1e-3)
