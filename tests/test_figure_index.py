"""figures/INDEX.md: the catalog of the 38 thesis figures, the notebook scan, the check that
`make reproduce` runs at its end."""
from __future__ import annotations

import json
import re

import pytest

from script_util import load_script
from thesis_lib import figures
from thesis_lib.figures.catalog import CATALOG, KINDS
from thesis_lib.paths import ROOT, THESIS_TEXT


def _tool():
    return load_script("tools/figure_index.py")


def test_every_thesis_figure_has_a_function_and_a_kind():
    assert sorted(CATALOG) == list(range(1, 39))
    for n, f in CATALOG.items():
        assert callable(getattr(figures, f"fig{n}", None)), f"fig{n} has no function"
        assert f.kind in KINDS and f.caption_en
    photos = {n for n, f in CATALOG.items() if f.kind == "rendering"}
    assert photos == {15, 16, 18, 20, 37}
    for n in photos:      # each rendering says it is one
        assert "rendering" in getattr(figures, f"fig{n}").__doc__.lower()


@pytest.mark.thesis_text
def test_catalog_captions_are_the_thesis_list_of_figures():
    text = THESIS_TEXT.read_text(encoding="utf-8").splitlines()
    listed = {}
    for line in text:
        m = re.match(r"Figura (\d+) – (.*?)\t\d+\s*$", line)
        if m:
            listed[int(m.group(1))] = m.group(2)
    assert listed == {n: f.caption_pt for n, f in CATALOG.items()}


def _nb(path, sources):
    cells = [{"cell_type": "code", "metadata": {}, "source": s, "outputs": [],
              "execution_count": None} for s in sources]
    path.write_text(json.dumps({"cells": cells, "metadata": {}, "nbformat": 4,
                                "nbformat_minor": 5}))


def test_notebook_scan_and_missing_check(tmp_path):
    tool = _tool()
    nbs = tmp_path / "nb"
    nbs.mkdir()
    _nb(nbs / "01_a.ipynb", ["from thesis_lib import figures as F\nF.fig1()\nfig2(x)",
                             "# fig9() in a comment is not a call\nmyfig3()"])
    _nb(nbs / "02_b.ipynb", ["figures.diagram_figs.fig6(a, b)\nfig1()"])
    calls = tool.notebook_calls(nbs)
    assert calls == {1: ["01_a.ipynb", "02_b.ipynb"], 2: ["01_a.ipynb"], 6: ["02_b.ipynb"]}
    figdir = tmp_path / "figs"
    figdir.mkdir()
    for n in range(1, 39):
        if n != 17:
            (figdir / f"fig{n}.png").write_bytes(b"png")
    assert tool.main(["--figures", str(figdir), "--notebooks", str(nbs), "--check"]) == 1
    text = (figdir / "INDEX.md").read_text()
    assert "| 17 | Position control of the HS-422 servo by PWM |" in text
    assert "Missing: fig17." in text
    row1 = next(ln for ln in text.splitlines() if ln.startswith("| 1 |"))
    assert "01_a.ipynb" in row1 and "02_b.ipynb" in row1 and "diagram_figs.fig1" in row1
    (figdir / "fig17.png").write_bytes(b"png")
    assert tool.main(["--figures", str(figdir), "--notebooks", str(nbs), "--check"]) == 0
    assert "rendering in place of a photo" in next(
        ln for ln in (figdir / "INDEX.md").read_text().splitlines() if ln.startswith("| 37 |"))


def test_repository_notebooks_call_only_existing_figures():
    calls = _tool().notebook_calls(ROOT / "notebooks")
    assert calls and all(n in CATALOG for n in calls)


def test_every_thesis_figure_is_drawn_by_a_notebook():
    # `make reproduce` only runs the notebooks: a figure no notebook calls is missing after it
    # (fig31 was, once notebook 05 was rewritten), which this catches without running anything.
    calls = _tool().notebook_calls(ROOT / "notebooks")
    missing = sorted(set(CATALOG) - set(calls))
    assert not missing, f"no notebook calls fig{missing}: `make reproduce` would not write them"
