"""The shared exercise/widget machinery (``thesis_lib.classroom.core``) and ``nbsetup``'s
full-run switch and prerequisite report; the claim reader ``tests/nbclaims.py``."""
from __future__ import annotations

import json

import numpy as np
import pytest

from thesis_lib import nbsetup
from thesis_lib.classroom import core

import nbclaims


def test_unanswered_prints_hint_and_does_not_raise(capsys: pytest.CaptureFixture) -> None:
    @core.check(hint="think of cos(90°)")
    def check_x(answer):
        return core.check_number(answer, 0.0, 1e-9, "cos 90°", "cos(π/2) = 0")

    for blank in (..., (1.0, ...), [...], {"a": ...}, np.array([1, ...], dtype=object)):
        res = check_x(blank)
        assert not res and not res.answered
        assert "not answered yet" in capsys.readouterr().out
    bad = check_x(1.0)
    out = capsys.readouterr().out
    assert not bad and bad.answered and "✘ not yet" in out and "because" in out
    assert "cos(π/2)" not in out, "the explanation (with the value) waits for a right answer"
    good = check_x(0.0)
    assert good and good.answered and "✔ right" in capsys.readouterr().out
    assert "cos(π/2) = 0" in good.message


def test_check_number_names_non_numbers(capsys: pytest.CaptureFixture) -> None:
    assert not core.check_number("abc", 1.0, 0.1, "x", "why")
    assert "'abc' is not a number" in capsys.readouterr().out
    assert not core.check_number(float("nan"), 1.0, 0.1, "x", "why")
    assert core.check_number(np.float64(1.05), 1.0, 0.1, "x", "why")


def test_check_must_return_a_result() -> None:
    @core.check(hint="h")
    def broken(answer):
        return True

    with pytest.raises(TypeError, match="CheckResult"):
        broken(1)


def test_call_student_reports_exceptions() -> None:
    assert core.call_student(lambda x: 2 * x, 3) == (True, 6)
    ok, msg = core.call_student(lambda x: 1 / 0, 3)
    assert not ok and "ZeroDivisionError" in msg
    assert core.call_student(5)[0] is False


def test_call_written_stops_a_check_on_a_raise_or_an_unwritten_body(capsys) -> None:
    assert core.call_written(lambda x: 2 * x, "yours", "hint h", 3) == (None, 6)
    verdict, got = core.call_written(lambda x: 1 / 0, "yours", "hint h", 3)
    assert got is None and not verdict and verdict.answered and "ZeroDivisionError" in \
        verdict.message and "yours" in verdict.message
    for body in (lambda x: ..., lambda x: None, lambda x: (1.0, ...)):
        verdict, got = core.call_written(body, "yours", "hint h", 3)
        assert got is None and not verdict and not verdict.answered and "hint h" in \
            verdict.message
    assert core.call_written(lambda x: 0.0, "yours", "hint h", 3) == (None, 0.0)   # falsy, given


def test_readout_repr_aligned() -> None:
    text = repr(core.Readout(pitch=1.5, iterations=7, name="a"))
    assert text.splitlines() == ["pitch      = 1.5", "iterations = 7", "name       = a"]


def test_build_interact_headless() -> None:
    import ipywidgets

    def view(a: float = 1.0, b: int = 2):
        return core.Readout(total=a + b)

    ui1 = core.build_interact(view, a=ipywidgets.FloatSlider(value=1.0, min=0, max=5), b=(0, 5))
    ui2 = core.build_interact(view, a=(0.0, 5.0), b=(0, 5))
    assert ui1.widget is not ui2.widget
    ui1.widget.children[0].value = 3.0
    ui1.widget.children[1].value = 4
    assert ui1.widget.result["total"] == 7.0
    assert ui2.widget.result["total"] != 7.0


def test_full_run_switch() -> None:
    assert nbsetup.full_run_from_env({}) is False
    assert nbsetup.full_run_from_env({"THESIS_FULL_RUN": "1"}) is True
    assert nbsetup.full_run_from_env({"THESIS_FULL_RUN": "0"}) is False
    with pytest.raises(ValueError, match="THESIS_FULL_RUN"):
        nbsetup.full_run_from_env({"THESIS_FULL_RUN": "2"})


def test_require_reports_missing_without_raising(capsys: pytest.CaptureFixture,
                                                 monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))          # no avr-gcc on this PATH
    assert nbsetup.require(datasets=("no_such_set",), toolchain=True) is False
    out = capsys.readouterr().out
    assert "MISSING (2)" in out and "no_such_set" in out and "make sysdeps" in out


def test_require_names_where_to_get_a_missing_file(capsys: pytest.CaptureFixture,
                                                   monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    from thesis_lib.data import datasets

    name = datasets.names()[0]
    monkeypatch.setattr(datasets, "search_dirs", lambda: [tmp_path])
    assert nbsetup.require(datasets=(name,)) is False
    out = capsys.readouterr().out
    assert datasets.REGISTRY[name].source_url in out and "sha256" in out


def _write_nb(path, markdown: str) -> None:
    path.write_text(json.dumps({"cells": [{"cell_type": "markdown", "metadata": {},
                                           "source": [markdown]}], "metadata": {},
                                "nbformat": 4, "nbformat_minor": 5}))


def test_nbclaims_parses_quoted_numbers(tmp_path) -> None:
    nb = tmp_path / "99_x.ipynb"
    _write_nb(nb, 'a <span id="claim-a">−60</span>°, <span id="claim-b">12\u2009500</span>, '
                  '<span id="claim-c">1,446 deg/s</span> <span id="claim-d">0.7°</span> '
                  '<span id="claim-e">8 × 10⁻⁴</span> <span id="claim-f">98 %</span> '
                  '<span id="claim-g">5e-4</span> <span id="claim-h">1 and 2</span>')
    got = {k: nbclaims.claim(str(nb), k) for k in "abcdefg"}
    assert got == {"a": -60.0, "b": 12500.0, "c": 1446.0, "d": 0.7, "e": pytest.approx(8e-4),
                   "f": 98.0, "g": 5e-4}
    with pytest.raises(nbclaims.ClaimError, match="99_x.ipynb.*'h'.*not a number"):
        nbclaims.claim(str(nb), "h")
    with pytest.raises(nbclaims.ClaimError, match="99_x.ipynb: no claim 'zz'"):
        nbclaims.claim(str(nb), "zz")


def test_nbclaims_rejects_duplicates(tmp_path) -> None:
    nb = tmp_path / "98_x.ipynb"
    _write_nb(nb, '<span id="claim-a">1</span> <span id="claim-a">2</span>')
    with pytest.raises(nbclaims.ClaimError, match="twice"):
        nbclaims.claim(str(nb), "a")
