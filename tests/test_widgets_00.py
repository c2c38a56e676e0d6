"""Notebook 00 (start here): its map resolves against the library and the thesis; its widget
and checks work headless (``classroom.nb00``)."""
from __future__ import annotations

import inspect
import re

import pytest

from thesis_lib.classroom import nb00
from thesis_lib.paths import ROOT, THESIS_TEXT

CODE_NAME = re.compile(r"\b((?:rotations|kinematics|ik|kalman|sensors|symbolic|datasets|conditioning|estimators)"
                       r"(?:\.[A-Za-z_][A-Za-z0-9_]*)+)")


def test_supplement_names_exist() -> None:
    for eq, names in nb00.EQUATION_SUPPLEMENT.items():
        for name in names:
            nb00.resolve(name)     # raises LookupError naming the missing part


def test_generated_index_entries_cite_their_equation() -> None:
    index = nb00.equation_index(include_figures=True)
    for eq, names in index.items():
        for name in names:
            obj = nb00.resolve(name)
            if name in nb00.EQUATION_SUPPLEMENT.get(eq, ()):
                continue
            doc = inspect.getdoc(obj) or ""
            assert eq in nb00._cited(doc), f"{name} listed under Eq {eq} but its docstring does not cite it"
    # the equations a student meets in 01–03 all have a function
    for eq in ("2.1", "2.6", "2.7", "2.9", "2.10", "2.14", "2.19", "2.22", "4.1"):
        assert index.get(eq), f"Eq {eq} has no function in the index"


def test_equation_ranges_are_expanded() -> None:
    assert nb00._cited("Eq 3.6–3.7 and Eq 2.1") == {"3.6", "3.7", "2.1"}
    assert nb00._cited("Eqs 2.14-2.16") == {"2.14", "2.15", "2.16"}


def test_symbol_table_code_names_exist() -> None:
    for row in nb00.SYMBOLS:
        for name in CODE_NAME.findall(row[3]):
            nb00.resolve(name)


@pytest.mark.thesis_text
def test_symbol_table_thesis_names_are_in_the_thesis() -> None:
    text = THESIS_TEXT.read_text(encoding="utf-8")
    for sym, _, thesis_code, _ in nb00.SYMBOLS:
        for part in thesis_code.split(";"):
            names = re.findall(r"\b([A-Za-z_][A-Za-z0-9_]*)\b", part.split(":", 1)[-1])
            for name in names:
                if name in {"B", "C", "acc", "Kalman", "tilt", "compensated", "eye", "mean", "pi",
                            "millis"}:
                    continue
                assert re.search(rf"\b{re.escape(name)}\b", text), f"{sym}: {name!r} not in the thesis"


def test_every_notebook_is_in_the_course_list() -> None:
    listed = {n.number: n for n in nb00.NOTEBOOKS}
    for nb in sorted((ROOT / "notebooks").glob("[0-9]*.ipynb")):
        number = nb.name[:2]
        assert number in listed, f"{nb.name} is not listed in classroom.nb00.NOTEBOOKS"
    for n in nb00.NOTEBOOKS:
        if n.status == "ready":
            assert (ROOT / "notebooks" / n.file).is_file(), f"{n.file} listed as ready but absent"
        assert n.lab_minutes > 0


def test_widget_headless() -> None:
    ui = nb00.make_widget()
    box = ui.widget.children[0]
    box.value = "AccXangle"
    res = ui.widget.result
    assert any("roll" in v for v in res.values())
    box.value = "eq 2.6"
    assert "rotations.euler_zyx_to_matrix" in ui.widget.result["Eq 2.6"]
    box.value = "zzzz"
    assert ui.widget.result == {}


def test_checks(capsys: pytest.CaptureFixture) -> None:
    from thesis_lib.core.rotations import euler_zyx_to_matrix, rot_z

    assert nb00.check_eqm("Mean squared error") and not nb00.check_eqm("maximum error")
    assert nb00.check_eq26_function(euler_zyx_to_matrix)
    assert not nb00.check_eq26_function(rot_z)            # wrong signature: reported, not raised
    assert not nb00.check_eq26_function(lambda yaw, pitch, roll: rot_z(yaw))
    assert nb00.check_learning_rate_name("n") and not nb00.check_learning_rate_name("eta")
    assert not nb00.check_eqm(...)
    assert "not answered yet" in capsys.readouterr().out


def test_start_here_markdown_matches_the_data() -> None:
    import json

    from script_util import load_script

    tool = load_script("tools/start_here_tables.py")
    nb = json.loads((ROOT / "notebooks" / "00_start_here.ipynb").read_text(encoding="utf-8"))
    text = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")
    generated = tool.tables()
    for name, table in generated.items():
        assert f"<!-- table:{name} -->\n{table}\n<!-- /table:{name} -->" in text, (
            f"00_start_here: the {name} table differs from classroom.nb00; run "
            "`python tools/start_here_tables.py`")


def test_listed_file_names_match_the_notebooks_present() -> None:
    present = {nb.name[:2]: nb.name for nb in (ROOT / "notebooks").glob("[0-9]*.ipynb")}
    for n in nb00.NOTEBOOKS:
        if n.number in present:
            assert n.file == present[n.number] and n.status == "ready", (
                f"notebook {present[n.number]} is here: set its entry in classroom.nb00.NOTEBOOKS "
                f"to file={present[n.number]!r}, status='ready', then run "
                "`python tools/start_here_tables.py`")


def test_lab_times_have_one_source_the_notebooks_headers() -> None:
    """00's course map shows each notebook's own header lab time (issue 20): every notebook
    present states one, and no entry of classroom.nb00.NOTEBOOKS keeps a second number."""
    import json

    for nb in sorted((ROOT / "notebooks").glob("[0-9]*.ipynb")):
        minutes = nb00.header_lab_minutes(nb)
        assert minutes and minutes > 0, f"{nb.name}: no 'Lab time about N min' in its header"
        entry = next(n for n in nb00.NOTEBOOKS if n.number == nb.name[:2])
        assert entry.lab_minutes == minutes
        assert entry.lab_minutes_fallback is None, (
            f"{nb.name} exists: its lab time is its header's, drop the number in NOTEBOOKS")
        text = "".join("".join(c["source"]) for c in json.loads(
            (ROOT / "notebooks" / "00_start_here.ipynb").read_text(encoding="utf-8"))["cells"])
        assert re.search(rf"\| {entry.number} \| \[.*\| {minutes} min", text), (
            f"00_start_here's course map does not show {nb.name}'s {minutes} min")
    assert nb00.LAB_TIME.search("**Lab time:** about 40\nminutes").group(1) == "40"


def test_every_equation_a_notebook_cites_is_in_the_index() -> None:
    """Each notebook 01–11 that cites "Eq N.M" in its text is listed for it in 00's equation
    index: as the notebook that teaches it (``sections``) or one that uses it (``uses``)."""
    import json

    cite = re.compile(r"\bEqs?\.? ?(\d\.\d+(?:\s*[–-]\s*(?:\d\.)?\d+)?(?:(?:,| and| \+| or)\s*"
                      r"(?:Eq )?\d\.\d+(?:\s*[–-]\s*(?:\d\.)?\d+)?)*)")
    listed = nb00.equation_notebooks(include_uses=True)
    for entry in nb00.NOTEBOOKS[1:]:
        cells = json.loads((ROOT / "notebooks" / entry.file).read_text(encoding="utf-8"))["cells"]
        text = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
        cited = {eq for m in cite.finditer(text) for eq in nb00._equation_numbers("Eq " + m[1])}
        missing = sorted(eq for eq in cited
                         if entry.number not in {n.split()[0] for n in listed.get(eq, [])})
        assert not missing, (f"{entry.file} cites Eq {', '.join(missing)}: add them to its "
                             "sections or uses in classroom.nb00.NOTEBOOKS")
    assert "08 (uses)" in listed["2.10"] and listed["2.10"][0] == "02"


def test_equations_map_to_the_notebooks_that_teach_them() -> None:
    taught = nb00.equation_notebooks()
    assert "04" in taught["5.1"] and "05" in taught["5.1"]
    assert taught["2.6"] == ["01"] and "10" in taught["3.25"]
    ui = nb00.make_widget()
    ui.widget.children[0].value = "eq 5.1"
    assert "notebook 04" in ui.widget.result["Eq 5.1 taught in"]
