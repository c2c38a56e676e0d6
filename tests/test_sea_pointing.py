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
             "p95_deg": 2.5, "in_beam": 0.5, "mount_height_m": 5.0, "estimator": "-",
             "heading": "-"},
            {"strategy": "onboard", "sea_state": "envelope", "hs_m": float("nan"),
             "tp_s": float("nan"), "rms_deg": 0.5, "p95_deg": 1.0, "in_beam": 0.97,
             "mount_height_m": 15.0, "estimator": "onboard", "heading": "magnetometer"}]
    p = sp.write_csv(rows, tmp_path / "t.csv", comments=["synthetic: yes"])
    text = p.read_text().splitlines()
    assert text[0] == "# synthetic: yes"
    assert text[1] == ("strategy,sea_state,hs_m,tp_s,mount_height_m,estimator,heading,rms_deg,"
                       "p95_deg,in_beam")
    back = sp.read_csv(p)
    assert back[0]["sea_state"] == 3 and back[0]["rms_deg"] == pytest.approx(1.235)
    assert back[1]["sea_state"] == "envelope" and math.isnan(back[1]["hs_m"])
    assert back[1]["mount_height_m"] == 15.0 and back[1]["estimator"] == "onboard"
    # issue 12's table (seven columns) still reads, as the thesis estimator without lever arm
    old = tmp_path / "v1.csv"
    old.write_text("strategy,sea_state,hs_m,tp_s,rms_deg,p95_deg,in_beam\nhost,5,3.25,9.7,2.5,"
                   "4.0,0.29\n")
    v1 = sp.read_csv(old)[0]
    assert v1["estimator"] == "thesis" and math.isnan(v1["mount_height_m"])
    (tmp_path / "bad.csv").write_text("strategy,x\nnone,1\n")
    with pytest.raises(ValueError, match="header"):
        sp.read_csv(tmp_path / "bad.csv")


def test_study_grid_and_parallel_rows_match_serial():
    """The table's rows: every case × height for ``none`` (computed once per case: no sensor
    is involved, so every height has the same numbers), and the same rows from 2 processes as
    from 1 (runs are functions of their arguments)."""
    kw = {"strategies": ("none",), "duration_s": 20.0, "settle_s": 0.0,
          "heights": (0.0, 15.0)}
    serial = sp.study((2, "envelope"), jobs=1, **kw)
    assert [(r["sea_state"], r["mount_height_m"]) for r in serial] == [
        (2, 0.0), (2, 15.0), ("envelope", 0.0), ("envelope", 15.0)]
    assert serial[0]["rms_deg"] == serial[1]["rms_deg"]
    env = sp.run_none(sea.ShipMotion.envelope(heading_deg=sp.HEADING_DEG), sp.ship_target(), 20.0)
    assert serial[2]["rms_deg"] == pytest.approx(sp.summarize(env)["rms_deg"])
    par = sp.study((2, "envelope"), jobs=2, **kw)
    def strip(rows):             # NaN (the envelope's Hs, Tp) compares as None
        return [{k: (None if isinstance(v, float) and math.isnan(v) else v)
                 for k, v in r.items() if k != "wall_s"} for r in rows]

    assert strip(par) == strip(serial)
    with pytest.raises(ValueError, match="estimator"):
        sp.study((2,), ("host",), estimators=("best",))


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


@pytest.mark.slow
def test_six_dof_run_on_a_mast_through_the_emulator():
    """Six degrees of freedom, the sensor 15 m up, the onboard estimator (O1), datasheet
    sensors: the run completes, its error is the harness's own, and the base the error is
    computed on is the played motion's attitude."""
    tgt = sp.ship_target()
    m = sp.motion_for("envelope")
    run = sp.run_onboard(m, tgt, 12.0, settle_s=4.0, mount_height_m=15.0, estimator="onboard")
    assert np.allclose(run.error_deg, run.info["harness_error_deg"], atol=1e-3)
    # the true base is the motion's attitude at the run's times (rows every 20 ms, linear)
    assert np.allclose(run.base, m.attitude(run.t), atol=1e-4)
    assert np.max(np.abs(run.base[:, 0])) > np.radians(20)        # the envelope's 25° roll
    row = sp.summarize(run)
    assert 0.0 <= row["in_beam"] <= 1.0 and np.isfinite(row["rms_deg"])


@pytest.mark.slow
def test_onboard_estimator_learns_a_gyro_bias_on_a_moving_ship():
    """Notebook 09 §8's diagnosis of the O1 rows: on sea state 4 the onboard quaternion filter
    keeps the dish in the beam with a bias-free gyroscope; with a constant bias of 0.9 °/s per
    axis (in the chip's counts: the datasheet's 131 LSB/(°/s)) it first loses the beam, then
    learns the bias in motion (a ship is never at rest) and, after 30 s, points within half a
    degree of the bias-free run's RMS error."""
    from thesis_lib.core.hardware import GYRO_COUNTS_PER_RAD_S

    tgt = sp.ship_target()
    m = sp.motion_for(4)
    clean = sp.summarize(sp.run_onboard(m, tgt, 40.0, settle_s=10.0, estimator="onboard",
                                        gyro_bias=(0, 0, 0)))
    counts = round(math.radians(0.9) * GYRO_COUNTS_PER_RAD_S)
    biased = sp.run_onboard(m, tgt, 40.0, settle_s=10.0, estimator="onboard",
                            gyro_bias=(counts, -counts, counts))
    assert clean["in_beam"] >= 0.95
    assert sp.summarize(biased)["in_beam"] < clean["in_beam"] - 0.2     # it costs the beam first
    late = biased.error_deg[biased.t >= 30.0]
    early = biased.error_deg[biased.t < 20.0]
    assert np.mean(late) < clean["rms_deg"] + 0.5                       # ... and is learnt
    assert np.mean(early) > np.mean(late) + 0.5


def test_grid_has_the_issue_19_rows():
    """Sea states 2, 4, 6 and the envelope × heights 0, 5, 15 m × strategies × estimators ×
    headings, gyrocompass rows for the onboard strategy only (the trim, GYROCOMPASS_STRATEGIES)."""
    tasks = sp.grid()
    key = {(t["case"], t["strategy"], t.get("mount_height_m"), t.get("estimator"),
            t.get("heading")) for t in tasks}
    assert len(key) == len(tasks) == 4 * (1 + 6 + 12)
    for case in sp.SEA_CASES:
        assert (case, "none", None, None, None) in key
        for h in sp.MOUNT_HEIGHTS_M:
            for e in sp.ESTIMATORS:
                assert (case, "host", h, e, "magnetometer") in key
                assert (case, "host", h, e, "gyrocompass") not in key
                for hd in sp.HEADINGS:
                    assert (case, "onboard", h, e, hd) in key
    with pytest.raises(ValueError, match="heading"):
        sp.study((2,), ("onboard",), headings=("sextant",))


@pytest.mark.slow
def test_lever_arm_compensation_helps_on_a_mast(monkeypatch):
    """The envelope's 25° / 8 s roll with the GY-87 15 m up (thesis filters, gyrocompass
    heading): with the firmware told its lever arm (K7) the pointing error is well below the
    uncompensated run's, whose accelerometer reads the roll's tangential acceleration as tilt
    (short runs for the test's time; the table has the long ones)."""
    from thesis_lib.devices.prototype import Prototype

    tgt = sp.ship_target()
    m = sp.motion_for("envelope")
    kw = dict(settle_s=4.0, mount_height_m=15.0, estimator="thesis", heading="gyrocompass")
    on = sp.summarize(sp.run_onboard(m, tgt, 8.0, **kw))
    monkeypatch.setattr(Prototype, "set_lever_arm", lambda self, r, store=False: None)
    off = sp.summarize(sp.run_onboard(m, tgt, 8.0, **kw))
    # measured 14.5 deg against 23.2 deg (8 s after 4 s: the thesis filters still settling)
    assert on["rms_deg"] < 0.75 * off["rms_deg"], (on, off)
