"""Notebook 09 (the ship at sea): its widget headless, its exercise checks, and the numbers its
prose quotes, read from the notebook's markdown and compared with the library."""
from __future__ import annotations

import json
import math
import re

import pytest

from thesis_lib.core import satellite
from thesis_lib.data import sea
from thesis_lib.classroom import nb09
from thesis_lib.paths import ROOT
from thesis_lib.studies import sea_pointing

NB = ROOT / "notebooks" / "09_sea.ipynb"


def _markdown() -> str:
    cells = json.loads(NB.read_text())["cells"]
    return "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")


def _number(pattern: str) -> float:
    m = re.search(pattern, _markdown())
    assert m, f"notebook 09 no longer says {pattern!r}"
    return float(m.group(1))


def test_prose_numbers():
    assert _number(r"12 GHz that is ([0-9.]+)°") == pytest.approx(sea_pointing.beamwidth_deg(),
                                                                   abs=0.05)
    assert _number(r"below half of it, ([0-9.]+)°") == pytest.approx(sea_pointing.HALF_BEAM_DEG,
                                                                     abs=0.005)
    assert _number(r"\(([0-9.]+) s for the default 30 m vessel") == pytest.approx(
        sea.Vessel().roll_tn, abs=0.05)
    assert _number(r"\\mu = ([0-9.]+)\$\)\. The waves") == sea.Vessel().pitch_damping
    d = satellite.declination(*satellite.RIO_OFFSHORE, 2026.5)
    assert _number(r"about ([0-9]+)° \*\*west\*\*") == pytest.approx(-d, abs=0.5)
    assert _number(r"r = 42\\,([0-9]+)\$ km") == pytest.approx(satellite.GEO_RADIUS_KM - 42000,
                                                               abs=1)


def test_exercise_checks(capsys):
    assert not nb09.check_yaw_target(...)
    assert "hint" in capsys.readouterr().out
    assert nb09.check_yaw_target(-164.607)
    assert not nb09.check_yaw_target(164.607)          # the sign of the thesis's yaw
    assert not nb09.check_yaw_target("south")
    # exercise 2, by hand: λ = 0.0256233 m, 70 λ / 0.9 = 1.9929°
    assert nb09.check_beamwidth(1.993)
    assert not nb09.check_beamwidth(2.9)


def test_widget_headless():
    ui = nb09.make_widget()
    ui.widget.children[0].value = 6
    ui.widget.children[1].value = 0.0               # head seas: no roll
    head = ui.widget.result
    assert head["roll_rms_deg"] < 1e-9 and head["hs_m"] == sea.SEA_STATES[6].hs_m
    ui.widget.children[1].value = 90.0
    beam = ui.widget.result
    assert beam["roll_rms_deg"] > 3.0
    assert beam == nb09.sea_motion_view(6, 90.0, 6.7)
    assert math.isfinite(beam["none_rms_deg"]) and 0 <= beam["none_in_beam"] <= 1


def test_conclusions_match_the_precomputed_table():
    """Section 6 quotes data/sea_pointing.csv (the table the notebook shows by default)."""
    from thesis_lib.paths import DATA

    rows = {(r["strategy"], r["sea_state"]): r for r in sea_pointing.read_csv(DATA /
                                                                            "sea_pointing.csv")}
    assert len(rows) == 15
    pct = lambda s, c: 100 * rows[(s, c)]["in_beam"]                     # noqa: E731
    assert _number(r"in the\s+beam ([0-9]+) % of the time at sea state 2") == round(pct("none", 2))
    assert _number(r"and ([0-9]+) % at sea state 5") == round(pct("none", 5))
    assert _number(r"95th-percentile error of\s+([0-9]+)°") == round(rows[("none", 5)]["p95_deg"])
    assert _number(r"\(([0-9.]+)° RMS instead of") == round(rows[("host", 5)]["rms_deg"], 1)
    assert _number(r"RMS instead of ([0-9.]+)° at sea") == round(rows[("none", 5)]["rms_deg"], 1)
    assert _number(r"more than ([0-9]+) % of the time") == round(
        max(pct("host", c) for c in range(2, 7)))
    assert rows[("host", 2)]["rms_deg"] > rows[("none", 2)]["rms_deg"]   # "no better" at SS2
    assert _number(r"in the beam ([0-9]+) % of the time up to sea state 6") == round(
        min(pct("onboard", c) for c in range(2, 7)))
    assert _number(r"at ([0-9.]+)° RMS: the") == round(
        max(rows[("onboard", c)]["rms_deg"] for c in (5, 6)), 1)
    # "that alone costs 1.58°": the truncated level-ship joints (tests/test_sea_pointing.py)
    calm = sea.ShipMotion(hs_m=1e-4, tp_s=8.0, seed=1, vessel=sea.Vessel(yaw_noise_deg=1e-6))
    lost = sea_pointing.summarize(sea_pointing.run_none(calm, sea_pointing.ship_target(),
                                                        10.0))["rms_deg"]
    assert _number(r"alone costs ([0-9.]+)° for this") == round(lost, 2)
    assert lost > sea_pointing.HALF_BEAM_DEG


def test_lever_arm_section_claims():
    """Section 7's words about the accelerometer's tilt on sea state 6 (computed by
    nb09.lever_arm_numbers, itself checked against finite differences in test_sea_6dof)."""
    md = _markdown()
    assert "Even at the motion centre the sway and heave accelerations tilt the apparent" in md
    la = nb09.lever_arm_numbers(6, heights=(0.0, 5.0, 15.0), seconds=120.0)
    roll_rms = math.degrees(float(la["roll"].std()))
    assert 1.0 < la["rms_deg"][0.0] < 5.0                 # "a few degrees"
    assert la["rms_deg"][15.0] > roll_rms                  # "larger than the roll it should measure"
    assert la["rms_deg"][0.0] < la["rms_deg"][5.0] < la["rms_deg"][15.0]
    assert _number(r"full performance up to ([0-9]+) m at a 4 s roll period") == 12


def test_lever_arm_conclusions_match_the_precomputed_table():
    """Section 8 quotes data/sea_pointing_6dof.csv (the table section 7 shows by default)."""
    from thesis_lib.paths import DATA

    path = DATA / nb09.PRECOMPUTED_6DOF
    rows = {(r["strategy"], r["sea_state"], r["mount_height_m"], r["estimator"],
             r["heading"] if r["strategy"] != "none" else "magnetometer"): r
            for r in sea_pointing.read_csv(path)}
    pct = lambda c, h, e="thesis", hd="magnetometer": 100 * rows[("onboard", c, h, e, hd)]["in_beam"]   # noqa: E731
    md = _markdown()
    partial = path.read_text().startswith("# PARTIAL")
    assert ("The committed table is **partial**" in md) == partial
    m = re.search(r"sea\s+state 6 keeps the 0.6 m dish in the beam ([0-9]+) % of the time with "
                  r"the sensor at the motion\s+centre, ([0-9]+) % at 5 m and ([0-9]+) % at 15 m "
                  r"\(([0-9.]+)° RMS\)", md)
    assert m, "section 8 no longer quotes sea state 6"
    assert [int(m.group(i)) for i in (1, 2, 3)] == [round(pct(6, h)) for h in (0.0, 5.0, 15.0)]
    assert float(m.group(4)) == round(rows[("onboard", 6, 15.0, "thesis", "magnetometer")]["rms_deg"], 2)
    assert _number(r"in the beam\s+([0-9]+) % of the time at 0 m") == round(pct(2, 0.0))
    assert _number(r"of the time at 0 m and ([0-9]+) % at 15 m") == round(pct(2, 15.0))
    env = [100 * r["in_beam"] for k, r in rows.items() if k[1] == "envelope"]
    assert _number(r"\(at most ([0-9]+) % in the beam\)") == round(max(env))
    sea_ob = [rows[("onboard", c, h, "onboard", "magnetometer")] for c in (4, 6)
              for h in (0.0, 5.0, 15.0)]
    flat = " ".join(md.split())
    m = re.search(r"on sea states 4 and 6 it is in the beam ([0-9]+)–([0-9]+) % of the time at "
                  r"every height \(([0-9]+) % in the beam at best, ([0-9.]+)–([0-9.]+)° RMS\)", flat)
    assert m, "section 8 no longer quotes the onboard filter with the magnetometer"
    beam = [100 * r["in_beam"] for r in sea_ob]
    assert [int(m.group(i)) for i in (1, 2, 3)] == [round(min(beam)), round(max(beam)),
                                                     round(max(beam))]
    assert [float(m.group(i)) for i in (4, 5)] == [round(min(r["rms_deg"] for r in sea_ob), 2),
                                                   round(max(r["rms_deg"] for r in sea_ob), 2)]
    # (issue 19) the gyrocompass rows: onboard pointing, the heading from NMEA HDT (H1)
    m = re.search(r"With the gyrocompass heading \(`H1`\) sea state 6 at 15 m is in the beam "
                  r"([0-9]+) % of the time with the thesis's filters \(([0-9.]+)° RMS\) and "
                  r"([0-9]+) % with the onboard filter \(([0-9.]+)° RMS\)", " ".join(md.split()))
    assert m, "section 8 no longer quotes the gyrocompass rows"
    for (k, e) in ((1, "thesis"), (3, "onboard")):
        r = rows[("onboard", 6, 15.0, e, "gyrocompass")]
        assert int(m.group(k)) == round(100 * r["in_beam"])
        assert float(m.group(k + 1)) == round(r["rms_deg"], 2)


@pytest.mark.slow
def test_the_cold_start_claim():
    """Section 8 and ``nb09.FULL_6DOF_SETTLE_S``: counted from 10 s after switch-on instead of
    30 s, sea state 6 at 15 m with the gyrocompass (onboard pointing, onboard filter) is the
    quoted share in the beam — below the target, which the committed row (after 30 s) meets.
    One lockstep run of the emulated prototype (about 6 s)."""
    flat = " ".join(_markdown().split())
    m = re.search(r"counted from ([0-9]+) s after switch-on the same row is ([0-9]+) % in the beam",
                  flat)
    assert m, "section 8 no longer quotes the cold start"
    settle, quoted = float(m.group(1)), int(m.group(2))
    assert f"40 s per run after {nb09.FULL_6DOF_SETTLE_S:.0f} s of settling" in flat
    assert settle < nb09.FULL_6DOF_SETTLE_S
    r = sea_pointing.run_row(6, "onboard", mount_height_m=15.0, estimator="onboard",
                             duration_s=nb09.FULL_6DOF_DURATION_S, seed=2016, settle_s=settle,
                             heading="gyrocompass")
    assert round(100 * r["in_beam"]) == quoted
    assert r["in_beam"] < 0.95
