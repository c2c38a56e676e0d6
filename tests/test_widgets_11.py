"""Notebook 11's widget driven headless and its exercise checks (``classroom.nb11``).

References: the heading of a level board with hard iron and unequal gains worked out here with
an independent formula (the field's horizontal components, atan2), the record length and the
two chips' sensitivities of ``firmware/PROTOCOL.md`` written out, a circle through three points.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from thesis_lib.classroom import nb11


def test_widget_headless_reads_out_the_heading_errors() -> None:
    ui = nb11.make_widget()
    off_x, off_y, ratio = ui.widget.children[:3]
    off_x.value, off_y.value, ratio.value = 200.0, 0.0, 1.0
    got = ui.widget.result
    # independent: a level board heading north-ish sees the field's horizontal part H along
    # (cos ψ, −sin ψ); an x offset d adds d/350 field units: the worst error is asin(d / (350 H))
    h = math.cos(math.radians(-36.0))
    assert got["uncorrected_max_deg"] == pytest.approx(math.degrees(math.asin(200 / (350 * h))),
                                                       abs=0.3)
    assert got["calibrated_max_deg"] < 0.5
    assert got["hard_iron_found"][0] == pytest.approx(200.0, abs=3.0)
    # no error at all: nothing to correct
    assert nb11.heading_error_readout(0.0, 0.0, 1.0)["uncorrected_max_deg"] < 1e-9
    # unequal gains alone: the error of atan2(-r sin, cos) against the heading, worked out here
    psi = np.radians(np.arange(0.0, 360.0, 2.0))
    want = np.degrees(np.abs(np.angle(np.exp(1j * (np.arctan2(-1.2 * np.sin(psi), np.cos(psi))
                                                      + psi))))).max()
    assert nb11.heading_error_readout(0.0, 0.0, 1.2)["uncorrected_max_deg"] == pytest.approx(want)


def test_exercise_checks(capsys) -> None:
    assert nb11.check_record_write_time(104 * 0.02)
    capsys.readouterr()
    res = nb11.check_record_write_time(100 * 0.02)    # the floats only
    out = capsys.readouterr().out
    assert not res and "CRC" in out and "2.08" not in out      # says what, never the value
    assert not nb11.check_record_write_time(104 * 0.0034)
    assert "20 ms" in capsys.readouterr().out
    assert not nb11.check_record_write_time(2080)      # milliseconds: the shared diagnosis
    out = capsys.readouterr().out
    assert "power of ten" in out and "2.08" not in out
    assert not nb11.check_qmc_factor(-1370 / 12000)
    assert "sign" in capsys.readouterr().out
    assert nb11.check_qmc_factor(1370 / 12000)
    assert not nb11.check_qmc_factor(12000 / 1370)
    assert "upside down" in capsys.readouterr().out
    res = nb11.check_qmc_factor(...)
    assert not res and not res.answered
    # a circle of radius 300 around (40, -70): the centre is right, a point on it is not
    t = np.linspace(0, 2 * np.pi, 90, endpoint=False)
    counts = np.column_stack([40 + 300 * np.cos(t), -70 + 300 * np.sin(t), np.zeros_like(t)])
    assert nb11.check_hard_iron((40.0, -70.0), counts)
    capsys.readouterr()
    res = nb11.check_hard_iron((40.0, 0.0), counts)
    out = capsys.readouterr().out
    assert not res and "y is wrong" in out and "x" not in out.split("because")[1].split("(")[0]
    assert "-70" not in out
    assert not nb11.check_hard_iron("north", counts)


def test_parts_and_board_port(monkeypatch) -> None:
    rows = nb11.parts_rows()
    assert any("HS-422" in r and r.strip().startswith("3") for r in rows)
    assert any("2 A" in r for r in rows)
    monkeypatch.delenv("THESIS_PORT", raising=False)
    assert nb11.board_port() == "emulated"
    monkeypatch.setenv("THESIS_PORT", "/dev/ttyACM0")
    assert nb11.board_port() == "/dev/ttyACM0"


def test_wiring_diagram_uses_the_pin_table() -> None:
    import matplotlib.pyplot as plt
    from thesis_lib.core import hardware as hw
    from thesis_lib.figures.wiring_figs import WIRES, wiring_diagram

    assert {w[0] for w in WIRES} <= set(hw.UNO_PIN_USE)
    fig = wiring_diagram()
    texts = {t.get_text().strip() for t in fig.axes[0].texts}
    assert {"A4", "A5", "D9", "D10", "D11", "5V", "GND"} <= texts
    plt.close(fig)
    with pytest.raises(ValueError, match="D9"):
        wiring_diagram({k: v for k, v in hw.UNO_PIN_USE.items() if k != "D9"})
