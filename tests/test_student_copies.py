"""``make student`` copies: no solution cell left, and each copy runs top to bottom.

The copies (``tools/make_student.py``, written to ``build/student/``) keep the exercise cells
unanswered (``answer = ...``); their checks must print a hint and not raise, and no later cell may
depend on a solution. The execution test is slow (one kernel run per notebook, default mode).
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from script_util import load_script
from thesis_lib.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.ipynb"))
OUT = ROOT / "build" / "student"
UNANSWERED = "not answered yet"


def _tool():
    return load_script("tools/make_student.py")


def test_student_copy_drops_solutions_only() -> None:
    tool = _tool()
    nb = {"cells": [
        {"cell_type": "markdown", "metadata": {}, "source": ["# t"]},
        {"cell_type": "code", "metadata": {"tags": ["exercise"]}, "source": ["answer = ..."],
         "outputs": [{"output_type": "stream", "name": "stdout", "text": "x"}],
         "execution_count": 3},
        {"cell_type": "code", "metadata": {"tags": ["solution"]}, "source": ["answer = 1"],
         "outputs": [], "execution_count": None},
        {"cell_type": "code", "metadata": {}, "source": ["print(2)"], "outputs": [],
         "execution_count": None}],
        "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
    out = tool.student_copy(nb)
    assert [c["source"] for c in out["cells"]] == [["# t"], ["answer = ..."], ["print(2)"]]
    assert out["cells"][1]["outputs"] == [] and out["cells"][1]["execution_count"] is None
    assert len(nb["cells"]) == 4, "the original is not modified"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_written_copy_has_exercises_and_no_solutions(nb: Path, tmp_path: Path) -> None:
    (copy,) = _tool().write_student_copies([nb], tmp_path)
    data = json.loads(copy.read_text(encoding="utf-8"))
    tags = [c.get("metadata", {}).get("tags", []) for c in data["cells"]]
    assert not any("solution" in t for t in tags), f"{copy.name}: a solution cell survived"
    assert sum("exercise" in t for t in tags) >= 2, f"{copy.name}: exercises missing"


@pytest.mark.slow
@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_student_copy_runs_top_to_bottom(nb: Path) -> None:
    import nbformat
    from nbclient.exceptions import CellExecutionError

    nbexec = load_script("tools/nbexec.py")

    (copy,) = _tool().write_student_copies([nb], OUT)
    book = nbformat.read(copy, as_version=4)
    env_full = os.environ.pop("THESIS_FULL_RUN", None)   # the short default, as in class
    try:
        try:
            nbexec.execute_notebook(book, ROOT / "notebooks", cell_timeout=600)
        except CellExecutionError as err:
            pytest.fail(f"build/student/{copy.name} stops with an error:\n{str(err)[-2000:]}")
    finally:
        if env_full is not None:
            os.environ["THESIS_FULL_RUN"] = env_full
    for i, cell in enumerate(book.cells):
        if "exercise" not in cell.get("metadata", {}).get("tags", []):
            continue
        text = "".join(o.get("text", "") for o in cell.get("outputs", [])
                       if o.get("output_type") == "stream")
        assert UNANSWERED in text, (f"build/student/{copy.name}: exercise cell {i} printed no "
                                    f"hint for an unanswered answer (got {text[:200]!r})")
