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
