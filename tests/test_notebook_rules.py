"""The shape rules of issue 9, for every ``notebooks/[0-9]*.ipynb`` (also ones added later).

Per notebook: no code cell over 25 lines; at most 6 ``assert`` lines in all; at least one
ipywidgets widget (built in a cell marked ``# NBVAL_IGNORE_OUTPUT``); at least two cells tagged
``exercise``, each immediately followed by its worked solution, a code cell tagged ``solution``
with its source collapsed (``"jupyter": {"source_hidden": true}``); one exercise form (issue 20:
metadata ``"exercise": "nbNN-name"`` and ``"points"``, ``answer = ...`` or the function the text
names, the cell ending with its ``nbNN.check_…`` call, which the solution ends with too, unchanged,
so ``tools/grade.py`` can grade it); the first statement of the
first code cell is ``from thesis_lib import nbsetup``; no committed outputs; no single-letter
aliases (``import x as S``), and one alias means one module across all notebooks.
"""
from __future__ import annotations

import ast
import json
import re
from pathlib import Path

import pytest

from thesis_lib.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.ipynb"))
MAX_CELL_LINES = 25
MAX_ASSERTS = 6
WIDGET_CALL = re.compile(r"\binteract(?:ive)?\s*\(|\bmake_widget\s*\(|\b\w+_widget\s*\(")
IDS = [p.name for p in NOTEBOOKS]


def cells(nb: Path) -> list[dict]:
    return json.loads(nb.read_text(encoding="utf-8"))["cells"]


def src(cell: dict) -> str:
    return "".join(cell["source"])


def tags(cell: dict) -> list[str]:
    return list(cell.get("metadata", {}).get("tags", []))


def python_source(cell: dict) -> str:
    """Cell source with IPython magics / shell lines blanked (so ``ast`` can parse it)."""
    return "\n".join("" if line.lstrip().startswith(("%", "!")) else line
                     for line in src(cell).splitlines())


def code_lines(cell: dict) -> int:
    return len(src(cell).rstrip().splitlines())


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_no_long_code_cell(nb: Path) -> None:
    long = [(i, code_lines(c)) for i, c in enumerate(cells(nb))
            if c["cell_type"] == "code" and code_lines(c) > MAX_CELL_LINES]
    assert not long, (f"{nb.name}: code cells over {MAX_CELL_LINES} lines (cell, lines): {long}; "
                      "move the logic into the library")


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_few_asserts(nb: Path) -> None:
    where = [i for i, c in enumerate(cells(nb)) if c["cell_type"] == "code"
             for line in src(c).splitlines() if re.match(r"\s*assert\b", line)]
    assert len(where) <= MAX_ASSERTS, (
        f"{nb.name}: {len(where)} assert lines (cells {sorted(set(where))}), at most "
        f"{MAX_ASSERTS}; checks of quoted numbers go to tests/test_claims_*.py")


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_has_a_widget(nb: Path) -> None:
    widget_cells = [i for i, c in enumerate(cells(nb))
                    if c["cell_type"] == "code" and WIDGET_CALL.search(src(c))]
    assert widget_cells, f"{nb.name}: no widget (ui = interact(f, ...) or nbNN.make_widget())"
    unmarked = [i for i in widget_cells
                if not src(cells(nb)[i]).lstrip().startswith("# NBVAL_IGNORE_OUTPUT")]
    assert not unmarked, f"{nb.name}: widget cells {unmarked} must start with # NBVAL_IGNORE_OUTPUT"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_exercises_followed_by_solutions(nb: Path) -> None:
    cs = cells(nb)
    exercises = [i for i, c in enumerate(cs) if "exercise" in tags(c)]
    assert len(exercises) >= 2, f"{nb.name}: {len(exercises)} cells tagged 'exercise', need >= 2"
    for i in exercises:
        nxt = cs[i + 1] if i + 1 < len(cs) else None
        assert nxt is not None and "solution" in tags(nxt), (
            f"{nb.name}: exercise cell {i} is not followed by a cell tagged 'solution'")
    for i, c in enumerate(cs):
        if "solution" not in tags(c):
            continue
        assert i > 0 and "exercise" in tags(cs[i - 1]), (
            f"{nb.name}: solution cell {i} does not follow an exercise cell")
        assert c["cell_type"] == "code", f"{nb.name}: solution cell {i} is not a code cell"
        hidden = c.get("metadata", {}).get("jupyter", {}).get("source_hidden")
        assert hidden is True, (f"{nb.name}: solution cell {i} not collapsed; set metadata "
                                '"jupyter": {"source_hidden": true}')


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_nbsetup_is_the_first_import(nb: Path) -> None:
    code = [c for c in cells(nb) if c["cell_type"] == "code"]
    assert code, f"{nb.name}: no code cell"
    tree = ast.parse(python_source(code[0]))
    first = tree.body[0] if tree.body else None
    ok = (isinstance(first, ast.ImportFrom) and first.module == "thesis_lib"
          and [a.name for a in first.names] == ["nbsetup"])
    assert ok, f"{nb.name}: the first statement must be `from thesis_lib import nbsetup`"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_no_committed_outputs(nb: Path) -> None:
    dirty = [i for i, c in enumerate(cells(nb)) if c["cell_type"] == "code"
             and (c.get("outputs") or c.get("execution_count"))]
    assert not dirty, f"{nb.name}: cells {dirty} have outputs; run `make strip`"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_prose_names_no_issue_numbers(nb: Path) -> None:
    """A student reads the course, not the project's tracker: no "issue N" in the prose."""
    hits = [(i, m.group(0)) for i, c in enumerate(cells(nb)) if c["cell_type"] == "markdown"
            for m in re.finditer(r"\bissues? #?\d+", "".join(c["source"]), re.I)]
    assert not hits, f"{nb.name}: markdown cells name tracker issues: {hits}"


def aliases(nb: Path) -> list[tuple[int, str, str]]:
    """``(cell, alias, imported name)`` of every ``as`` alias in the notebook's code."""
    out = []
    for i, c in enumerate(cells(nb)):
        if c["cell_type"] != "code":
            continue
        try:
            tree = ast.parse(python_source(c))
        except SyntaxError as err:
            raise AssertionError(f"{nb.name}: cell {i} does not parse: {err}") from None
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                base = f"{node.module}." if isinstance(node, ast.ImportFrom) else ""
                out += [(i, a.asname, base + a.name) for a in node.names if a.asname]
    return out


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_no_single_letter_aliases(nb: Path) -> None:
    bad = [(i, a, name) for i, a, name in aliases(nb) if len(a) == 1]
    assert not bad, f"{nb.name}: single-letter aliases (cell, alias, name): {bad}; use readable names"


def test_one_alias_one_module_across_notebooks() -> None:
    seen: dict[str, tuple[str, str]] = {}
    clashes = []
    for nb in NOTEBOOKS:
        for _, a, name in aliases(nb):
            if a in seen and seen[a][1] != name:
                clashes.append(f"{a!r}: {seen[a][1]} in {seen[a][0]}, {name} in {nb.name}")
            seen.setdefault(a, (nb.name, name))
    assert not clashes, "the same alias names different things: " + "; ".join(clashes)


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_classroom_module_and_headless_widget_test(nb: Path) -> None:
    """Each notebook NN has ``thesis_lib/classroom/nbNN.py`` (callbacks, builder, checks) and a
    test that drives its widget headless (``tests/test_widgets_NN.py`` or another test file
    that imports ``classroom.nbNN`` and reads ``.widget.result``)."""
    number = nb.name[:2]
    module = ROOT / "thesis_lib" / "classroom" / f"nb{number}.py"
    assert module.is_file(), f"{nb.name}: no thesis_lib/classroom/nb{number}.py"
    drivers = [t.name for t in (ROOT / "tests").glob("test_*.py")
               if f"nb{number}" in (text := t.read_text(encoding="utf-8"))
               and ".widget.result" in text]
    assert drivers, f"{nb.name}: no test drives classroom.nb{number}'s widget headless"


EXERCISE_ID = re.compile(r"nb\d\d-[a-z0-9][a-z0-9-]*$")


def _check_statements(tree: ast.Module) -> list[str]:
    """``ast.dump`` of the top-level statements that call a ``….check_…(...)``."""
    def calls_check(node: ast.AST) -> bool:
        return any(isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)
                   and n.func.attr.startswith("check_") for n in ast.walk(node))
    return [ast.dump(st) for st in tree.body if calls_check(st)]


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_one_exercise_form(nb: Path) -> None:
    cs = cells(nb)
    seen = set()
    for i, c in enumerate(cs):
        if "exercise" not in tags(c):
            continue
        meta = c.get("metadata", {})
        ex_id, points = meta.get("exercise"), meta.get("points")
        where = f"{nb.name}: exercise cell {i}"
        assert isinstance(ex_id, str) and EXERCISE_ID.match(ex_id), (
            f'{where}: metadata "exercise" must be an id like "nb{nb.name[:2]}-name", got {ex_id!r}')
        assert ex_id.startswith(f"nb{nb.name[:2]}-"), f"{where}: id {ex_id!r} names another notebook"
        assert ex_id not in seen, f"{where}: exercise id {ex_id!r} twice"
        seen.add(ex_id)
        assert isinstance(points, (int, float)) and not isinstance(points, bool) and points > 0, (
            f'{where}: metadata "points" must be a positive number, got {points!r}')
        tree = ast.parse(python_source(c))
        answers = any(isinstance(st, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "answer" for t in st.targets) for st in tree.body)
        defines = any(isinstance(st, ast.FunctionDef) for st in tree.body)
        assert answers or defines, f"{where}: assign `answer = ...` or define the function asked for"
        checks = _check_statements(tree)
        assert checks, f"{where}: no check call (nb{nb.name[:2]}.check_…)"
        body = [ast.dump(st) for st in tree.body]
        assert body[-len(checks):] == checks, f"{where}: the check call must end the cell"
        assert f"nb{nb.name[:2]}.check_" in src(c), f"{where}: it must call its own nb{nb.name[:2]}'s check"
        sol = ast.parse(python_source(cs[i + 1]))
        assert [ast.dump(st) for st in sol.body][-len(checks):] == checks, (
            f"{nb.name}: solution cell {i + 1} must end with the exercise's check call, unchanged")
        bound = lambda tree: {t.id for st in tree.body for n in ast.walk(st)
                              if isinstance(st, ast.Assign) for t in [n]
                              if isinstance(t, ast.Name) and isinstance(t.ctx, ast.Store)}
        missing = bound(tree) - bound(sol)
        assert not missing, (f"{nb.name}: solution cell {i + 1} stands in for the exercise (the "
                             f"grader runs it instead) but does not define {sorted(missing)}")
