"""Repository hygiene: notebooks committed clean, set-up module first, figure registry sane."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from script_util import load_script
from thesis_lib.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.ipynb"))


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_committed_without_outputs(nb: Path) -> None:
    cells = json.loads(nb.read_text())["cells"]
    dirty = [i for i, c in enumerate(cells) if c["cell_type"] == "code"
             and (c.get("outputs") or c.get("execution_count"))]
    assert not dirty, f"{nb.name}: cells {dirty} have outputs; run `make strip`"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_cells_have_unique_ids(nb: Path) -> None:
    # nbformat 4.5 wants an id on every cell (a cell added by a script once had none: nbformat
    # warned, and will refuse such notebooks)
    data = json.loads(nb.read_text())
    ids = [c.get("id") for c in data["cells"]]
    if (data["nbformat"], data["nbformat_minor"]) >= (4, 5):
        missing = [i for i, v in enumerate(ids) if not v]
        assert not missing, f"{nb.name}: cells {missing} have no id"
        assert len(set(ids)) == len(ids), f"{nb.name}: duplicate cell ids"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_imports_setup_first(nb: Path) -> None:
    data = json.loads(nb.read_text())
    code = [c for c in data["cells"] if c["cell_type"] == "code"]
    assert code, f"{nb.name} has no code cell"
    first = "".join(code[0]["source"])
    assert re.search(r"from thesis_lib import nbsetup|import thesis_lib\.nbsetup", first), (
        f"{nb.name}: the first code cell must import thesis_lib.nbsetup, found {first[:80]!r}")
    assert data["metadata"].get("kernelspec", {}).get("name") == "python3", nb.name


def test_figure_functions_are_named_after_thesis_numbers() -> None:
    import thesis_lib.figures as figs

    names = [n for n in dir(figs) if n.startswith("fig")]
    for n in names:
        assert re.fullmatch(r"fig\d+[a-z]?", n), f"figure function {n} not named figNN"
        assert callable(getattr(figs, n))


def test_benchmark_table_formatting() -> None:
    mod = load_script("benchmarks/run.py")
    text = mod.format_table([{"case": "a", "median_us": 12.5}, {"case": "bb", "median_us": 3.0,
                                                               "extra": "x"}])
    lines = text.splitlines()
    assert lines[0].split() == ["case", "median_us", "extra"]
    assert len(lines) == 4 and "12.5" in lines[2] and lines[3].split()[-1] == "x"
    # numbers right-aligned, text (even text starting with a digit) left-aligned
    text = mod.format_table([{"v": 1.0, "note": "604 us"}, {"v": 100.0, "note": "a much longer note"}])
    body = text.splitlines()[2:]
    assert body[0].index("1") > body[1].index("1")
    assert body[0].index("604") == body[1].index("a much")


def test_nbsetup_rejects_old_versions(monkeypatch: pytest.MonkeyPatch) -> None:
    from thesis_lib import nbsetup

    assert nbsetup._version_tuple("1.26.4") < nbsetup._version_tuple("2.0")
    monkeypatch.setitem(nbsetup.MIN_VERSIONS, "numpy", "999.0")
    with pytest.raises(RuntimeError, match="numpy"):
        nbsetup.check_versions()


def _thesis_text_readers(source: str) -> list[str]:
    """Names of the ``test_*`` functions of ``source`` that reach the thesis text without the
    ``thesis_text`` marker: they use ``THESIS_TEXT`` or ``SHARED``, a module-level name made
    from them, or a module-level helper that does."""
    import ast

    tree = ast.parse(source)
    funcs = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    roots = {"THESIS_TEXT", "SHARED"}

    def names_in(node: ast.AST) -> set[str]:
        return {n.id for n in ast.walk(node) if isinstance(n, ast.Name)} | {
            n.attr for n in ast.walk(node) if isinstance(n, ast.Attribute)}

    tainted = set(roots)
    for node in tree.body:
        if isinstance(node, (ast.Assign, ast.AnnAssign)) and node.value is not None \
                and names_in(node.value) & roots:
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            tainted |= {t.id for t in targets if isinstance(t, ast.Name)}

    def uses(fn: ast.FunctionDef, seen: set[str]) -> bool:
        for node in ast.walk(fn):
            if isinstance(node, ast.Name) and node.id in funcs and node.id not in seen:
                seen.add(node.id)
                if uses(funcs[node.id], seen):
                    return True
            if (isinstance(node, ast.Name) and node.id in tainted) or (
                    isinstance(node, ast.Attribute) and node.attr in roots):
                return True
        return False

    def marked(fn: ast.FunctionDef) -> bool:
        return any(isinstance(d, ast.Attribute) and d.attr == "thesis_text"
                   for d in fn.decorator_list)

    return [name for name, fn in funcs.items()
            if name.startswith("test_") and uses(fn, {name}) and not marked(fn)]


def test_thesis_text_readers_are_marked() -> None:
    # Without ../shared the marked ones are deselected (conftest); an unmarked reader fails in
    # every fresh clone, which only a run without ../shared would show.
    planted = ("from thesis_lib.paths import THESIS_TEXT\nimport pytest\n"
               "def _lines():\n    return THESIS_TEXT.read_text()\n"
               "def test_a():\n    assert _lines()\n"
               "@pytest.mark.thesis_text\ndef test_b():\n    assert _lines()\n"
               "def test_c():\n    assert 1\n"
               "from thesis_lib.paths import SHARED\nTEXT = SHARED / 'seed' / 'x.txt'\n"
               "def test_d():\n    assert TEXT.read_text()\n")
    assert _thesis_text_readers(planted) == ["test_a", "test_d"]
    found = {f.name: _thesis_text_readers(f.read_text(encoding="utf-8"))
             for f in sorted((ROOT / "tests").glob("test_*.py"))}
    bad = {k: v for k, v in found.items() if v}
    assert not bad, f"tests reading the thesis text without @pytest.mark.thesis_text: {bad}"
