"""The package's shape: data flows one way (ARCHITECTURE.md).

The import graph of ``thesis_lib`` is built from the code's own ``ast`` — every ``import`` and
``from … import`` anywhere in a file (top level, inside functions, under ``TYPE_CHECKING``),
relative or absolute — and checked against the one layer table :data:`LAYERS`:

* no circle (a strongly connected component of more than one module, or a self-import);
* no upward import (a module importing one of a higher layer);
* no private name (``_x``) imported from, or read off, another module (a private *module*,
  like ``figures/_common.py``, may be used by the modules of its own package only);
* every module of ``thesis_lib/`` is in the table.

:func:`test_checker_catches_planted_violations` plants each violation in a temporary package
and checks that the checker reports it, so the real check cannot pass vacuously.
"""
from __future__ import annotations

import ast
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from thesis_lib.paths import ROOT

import thesis_lib


def derive_layers(src: Path = ROOT, package: str = "thesis_lib") -> tuple[tuple[str, tuple[str, ...]], ...]:
    """The layer table, bottom → top, derived from the folders: one layer per sub-package named
    in ``thesis_lib.LAYERS`` (its order), the loose modules where ``thesis_lib.LOOSE`` puts
    them. ``"x.*"`` stands for ``x`` and every module below it."""
    loose = thesis_lib.LOOSE
    table = [("below the layers", (package,) + tuple(
        f"{package}.{m}" for m, at in loose.items() if at is None))]
    for name in thesis_lib.LAYERS:
        table.append((name, (f"{package}.{name}.*",) + tuple(
            f"{package}.{m}" for m, at in loose.items() if at == name)))
    return tuple(table)


LAYERS = derive_layers()


@dataclass(frozen=True)
class Edge:
    """``importer`` imports ``imported`` at ``line`` (``names``: the names it takes)."""

    importer: str
    imported: str
    line: int
    names: tuple[str, ...] = ()


def module_files(src: Path, package: str) -> dict[str, Path]:
    """Every module of ``package`` (a folder under ``src``): dotted name → file."""
    out = {}
    for f in sorted((src / package).rglob("*.py")):
        parts = f.relative_to(src).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = f
    return out


def _resolve(importer: str, is_pkg: bool, module: str | None, level: int) -> str:
    if level == 0:
        return module or ""
    base = importer.split(".") if is_pkg else importer.split(".")[:-1]
    base = base[:len(base) - (level - 1)]
    return ".".join(base + ([module] if module else []))


def import_graph(src: Path, package: str) -> tuple[dict[str, Path], list[Edge], list[Edge]]:
    """Edges between the modules of ``package``, and the attribute reads ``mod._x`` of them.

    Returns ``(modules, imports, private_reads)``. ``from a import b`` is an edge to ``a.b``
    when that is a module, else to ``a``; importing ``a.b.c`` from outside package ``a.b``
    also executes ``a.b``, so that is an edge too.
    """
    mods = module_files(src, package)
    edges: list[Edge] = []
    reads: list[Edge] = []
    for name, f in mods.items():
        is_pkg = f.name == "__init__.py"
        tree = ast.parse(f.read_text(encoding="utf-8"), filename=str(f))
        aliases: dict[str, str] = {}            # local name -> thesis_lib module it stands for
        for node in ast.walk(tree):
            targets: list[tuple[str, tuple[str, ...]]] = []
            if isinstance(node, ast.Import):
                for a in node.names:
                    targets.append((a.name, ()))
                    if a.name in mods:
                        aliases[a.asname or a.name.split(".")[0]] = (
                            a.name if a.asname else a.name.split(".")[0])
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(name, is_pkg, node.module, node.level)
                for a in node.names:
                    sub = f"{base}.{a.name}"
                    if sub in mods:
                        targets.append((sub, ()))
                        aliases[a.asname or a.name] = sub
                    else:
                        targets.append((base, (a.name,)))
            for target, names in targets:
                hit = next((m for m in (target, *_parents(target)) if m in mods), None)
                if hit is None or hit == name:          # outside the package, or itself
                    continue
                edges.append(Edge(name, hit, node.lineno, names))
                for parent in _parents(hit):       # executed first when imported from outside
                    if parent in mods and parent != package and not _inside(name, parent):
                        edges.append(Edge(name, parent, node.lineno))
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in aliases and _private(node.attr)):
                reads.append(Edge(name, aliases[node.value.id], node.lineno, (node.attr,)))
    return mods, edges, reads


def _parents(mod: str) -> list[str]:
    parts = mod.split(".")
    return [".".join(parts[:i]) for i in range(len(parts) - 1, 0, -1)]


def _inside(mod: str, package: str) -> bool:
    return mod == package or mod.startswith(package + ".")


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def layer_of(mod: str, layers=LAYERS) -> int | None:
    """Index in ``layers`` of the entry naming ``mod`` (the most specific one), or None."""
    best, best_len = None, -1
    for i, (_, entries) in enumerate(layers):
        for e in entries:
            stem = e[:-2] if e.endswith(".*") else e
            if (mod == stem or (e.endswith(".*") and mod.startswith(stem + "."))) \
                    and len(stem) > best_len:
                best, best_len = i, len(stem)
    return best


def cycles(nodes, edges: list[Edge]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), and self-loops."""
    adj: dict[str, set[str]] = {n: set() for n in nodes}
    for e in edges:
        adj.setdefault(e.importer, set()).add(e.imported)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(adj.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in adj.get(v, ()):
                out.append(sorted(comp))

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10000))
    for v in sorted(adj):
        if v not in index:
            visit(v)
    return out


def problems(src: Path, package: str, layers=LAYERS, short_names=()) -> list[str]:
    """Every violation of the rules above, one line each (empty when the package is clean).

    ``short_names``: the package's compatibility names (``thesis_lib.SHORT_NAMES``); the
    package's own modules must use the real names, or the graph would not see the edge."""
    mods, edges, reads = import_graph(src, package)
    out = []
    for m in mods:
        if layer_of(m, layers) is None:
            out.append(f"{m} is in no layer: put it in a layer folder (or name it in "
                       f"{package}.LOOSE), see ARCHITECTURE.md")
    for e in edges:
        if e.imported == package:
            for n in e.names:
                if n in short_names:
                    out.append(f"{e.importer} imports the short name {package}.{n} at line "
                               f"{e.line}: use the module's real name in the library")
    for comp in cycles(mods, edges):
        ring = [e for e in edges if e.importer in comp and e.imported in comp]
        where = "; ".join(f"{e.importer}:{e.line} imports {e.imported}" for e in ring)
        out.append(f"import circle {' <-> '.join(comp)} ({where})")
    for e in edges:
        a, b = layer_of(e.importer, layers), layer_of(e.imported, layers)
        if a is not None and b is not None and b > a:
            out.append(f"upward import: {e.importer} (layer {layers[a][0]!r}) imports "
                       f"{e.imported} (layer {layers[b][0]!r}) at {mods[e.importer].name}:{e.line}")
        for n in e.names:
            if _private(n) and e.imported != e.importer:
                out.append(f"private name {n} of {e.imported} imported by {e.importer} "
                           f"(line {e.line}): make it public or keep it in its module")
        last = e.imported.rsplit(".", 1)[-1]
        if _private(last) and not _inside(e.importer, e.imported.rsplit(".", 1)[0]):
            out.append(f"private module {e.imported} imported from outside its package by "
                       f"{e.importer} (line {e.line})")
    for r in reads:
        if r.imported != r.importer:
            out.append(f"private name {r.names[0]} of {r.imported} read by {r.importer} "
                       f"(line {r.line}): make it public or keep it in its module")
    return out


# ------------------------------------------------------------------ the real package
def test_thesis_lib_has_one_direction():
    found = problems(ROOT, "thesis_lib", short_names=thesis_lib.SHORT_NAMES)
    assert not found, "\n".join(found)


def test_folders_are_the_layers():
    """Every sub-package of thesis_lib is a layer of thesis_lib.LAYERS and every layer a
    folder; beside them only the few loose modules of thesis_lib.LOOSE."""
    pkg = ROOT / "thesis_lib"
    folders = {p.name for p in pkg.iterdir() if (p / "__init__.py").is_file()}
    assert folders == set(thesis_lib.LAYERS), (folders ^ set(thesis_lib.LAYERS))
    loose = {p.stem for p in pkg.glob("*.py")} - {"__init__"}
    assert loose == set(thesis_lib.LOOSE), loose ^ set(thesis_lib.LOOSE)
    assert len(loose) <= 5
    mods = module_files(ROOT, "thesis_lib")
    assert len(mods) > 30                     # the walk found the package (not vacuous)
    for m in mods:
        assert layer_of(m) is not None, m


def test_short_names_are_the_real_modules():
    """thesis_lib.<short> is the very module object of its folder, for every short name, and
    its sub-modules resolve too (one module, two names)."""
    import importlib
    for short, real in thesis_lib.SHORT_NAMES.items():
        a = importlib.import_module(f"thesis_lib.{short}")
        b = importlib.import_module(f"thesis_lib.{real}")
        assert a is b, short
        assert a.__spec__.name == f"thesis_lib.{real}", short
        assert a.__name__ == f"thesis_lib.{real}"
    from thesis_lib.ik import dls
    from thesis_lib.arm.ik import dls as dls_real
    assert dls is dls_real
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("thesis_lib.ik.no_such_solver")
    with pytest.raises(AttributeError, match="no_such_thing"):
        getattr(thesis_lib, "no_such_thing")


def test_short_names_catch_library_use(tmp_path):
    """A library module importing a short name is reported (the graph would miss its edge)."""
    src = _plant(tmp_path, {**CLEAN, "base.py": "from fake import shortcut\n"})
    found = problems(src, "fake", PLANTED_LAYERS, short_names={"shortcut": "pkg.inner"})
    assert any("short name fake.shortcut" in p for p in found), found


def test_graph_sees_function_level_and_type_checking_imports():
    """Edges the checker must see in the real code (found by reading it): a function-level
    import, a TYPE_CHECKING import and a relative import two levels up."""
    _, edges, _ = import_graph(ROOT, "thesis_lib")
    pairs = {(e.importer, e.imported) for e in edges}
    assert ("thesis_lib.devices.prototype", "thesis_lib.devices.twin") in pairs            # inside __init__
    assert ("thesis_lib.estimators.kalman", "thesis_lib.core.angles") in pairs
    assert ("thesis_lib.figures.sensor_figs", "thesis_lib.data.synthetic") in pairs   # in fig11
    assert ("thesis_lib.studies.case2", "thesis_lib.arm.ik") in pairs           # from ..ik import
    assert ("thesis_lib.arm.ik.sympy_loop", "thesis_lib.arm.ik.common") in pairs    # from .common


def test_architecture_md_is_written_by_the_tool():
    """ARCHITECTURE.md is what tools/architecture.py writes from the package (so it names every
    layer and module and cannot go stale), and every module has a docstring for it."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("architecture_tool", ROOT / "tools" / "architecture.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    text = (ROOT / "ARCHITECTURE.md").read_text(encoding="utf-8")
    assert text == tool.render(), "ARCHITECTURE.md is stale: run `python tools/architecture.py`"
    for layer in thesis_lib.LAYERS:
        assert f"## `{layer}/`" in text
    for m in module_files(ROOT, "thesis_lib"):
        if not m.rsplit(".", 1)[-1].startswith("_"):
            assert f"`{m}`" in text, m


# ------------------------------------------------------------------ the checker itself
PLANTED_LAYERS = (("low", ("fake.base", "fake.util", "fake.ring_a", "fake.ring_b", "fake.pkg.*")),
                  ("high", ("fake", "fake.top")))


def _plant(tmp_path: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = tmp_path / "fake" / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
    return tmp_path


CLEAN = {
    "__init__.py": "",
    "base.py": "import math\n\ndef f():\n    return math.pi\n",
    "util.py": "from .base import f\n_hidden = 1\n",
    "top.py": "from . import util\nfrom .base import f\n",
    "ring_a.py": "X = 1\n",
    "ring_b.py": "from .ring_a import X\n",
    "pkg/__init__.py": "from .inner import g\n",
    "pkg/inner.py": "from ._helpers import h\n\ndef g():\n    return h()\n",
    "pkg/_helpers.py": "def h():\n    return 1\n",
}


def test_checker_passes_a_clean_package(tmp_path):
    src = _plant(tmp_path, CLEAN)
    assert problems(src, "fake", PLANTED_LAYERS) == []


@pytest.mark.parametrize("change, expect", [
    # an upward import hidden inside a function
    ({"base.py": "def f():\n    from .top import util\n    return util\n"}, "upward import: fake.base"),
    # a circle through a TYPE_CHECKING import
    ({"ring_a.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                   "    from .ring_b import X\n"}, "import circle fake.ring_a <-> fake.ring_b"),
    # a circle through absolute, function-level imports
    ({"ring_a.py": "def g():\n    import fake.ring_b\n"}, "import circle fake.ring_a <-> fake.ring_b"),
    # a private name taken across modules, by import and by attribute
    ({"top.py": "from .util import _hidden\n"}, "private name _hidden of fake.util imported"),
    ({"top.py": "from . import util\nY = util._hidden\n"}, "private name _hidden of fake.util read"),
    # a private module used outside its package
    ({"top.py": "from .pkg._helpers import h\n"}, "private module fake.pkg._helpers"),
    # a module missing from the table
    ({"extra.py": "X = 1\n"}, "fake.extra is in no layer"),
    # importing a package's submodule from outside runs the package: an edge to it too
    ({"pkg/__init__.py": "from .inner import g\nfrom ..top import util\n"}, "upward import: fake.pkg"),
])
def test_checker_catches_planted_violations(tmp_path, change, expect):
    src = _plant(tmp_path, {**CLEAN, **change})
    found = problems(src, "fake", PLANTED_LAYERS)
    assert any(expect in p for p in found), found


@pytest.mark.parametrize("short", ["twin", "sea"])
def test_python_m_short_name_runs_the_real_module(short):
    """``python -m thesis_lib.<short>`` runs the real module's command line (its --help)."""
    import subprocess
    r = subprocess.run([sys.executable, "-m", f"thesis_lib.{short}", "--help"],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("usage:"), r.stdout[:200]
