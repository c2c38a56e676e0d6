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

# The ONE layer table, bottom → top. A module may import modules of its own layer or of a lower
# one, never of a higher one. ``"x.*"`` stands for ``x`` and every module below it. Modules not
# written yet are registered already (they land in parallel branches); a new module is added at
# its layer — see ARCHITECTURE.md, "Where a new capability goes".
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("foundation", ("thesis_lib", "thesis_lib.paths", "thesis_lib.angles", "thesis_lib.rotations",
                    "thesis_lib.symbolic", "thesis_lib.satellite.*", "thesis_lib.topocentric",
                    "thesis_lib.hardware")),
    ("data", ("thesis_lib.conditioning", "thesis_lib.recordings", "thesis_lib.datasets",
              "thesis_lib.synthetic", "thesis_lib.sea.*")),
    ("sensors", ("thesis_lib.sensors.*", "thesis_lib.sensing")),
    ("estimators", ("thesis_lib.normality", "thesis_lib.kalman", "thesis_lib.tuning",
                    "thesis_lib.orientation.*", "thesis_lib.onboard.*")),
    ("kinematics", ("thesis_lib.kinematics", "thesis_lib.dh")),
    ("ik", ("thesis_lib.ik.*",)),
    ("devices", ("thesis_lib.twin", "thesis_lib.i2c.*", "thesis_lib.protocol", "thesis_lib.prototype")),
    ("studies", ("thesis_lib.studies.*",)),
    ("figures", ("thesis_lib.figures.*",)),
    ("notebook support", ("thesis_lib.nbsetup", "thesis_lib.classroom.*",
                          "thesis_lib.webwidget.*")),
)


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


def problems(src: Path, package: str, layers=LAYERS) -> list[str]:
    """Every violation of the rules above, one line each (empty when the package is clean)."""
    mods, edges, reads = import_graph(src, package)
    out = []
    for m in mods:
        if layer_of(m, layers) is None:
            out.append(f"{m} is in no layer: add {m} to LAYERS at its layer, see ARCHITECTURE.md")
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
    found = problems(ROOT, "thesis_lib")
    assert not found, "\n".join(found)


def test_layer_table_names_every_module_once():
    mods = module_files(ROOT, "thesis_lib")
    assert len(mods) > 30                     # the walk found the package (not vacuous)
    entries = [e for _, es in LAYERS for e in es]
    assert len(entries) == len(set(entries)), "an entry of LAYERS appears twice"
    for m in mods:
        assert layer_of(m) is not None, f"add {m} to LAYERS at its layer, see ARCHITECTURE.md"


def test_graph_sees_function_level_and_type_checking_imports():
    """Edges the checker must see in the real code (found by reading it): a function-level
    import, a TYPE_CHECKING import and a relative import two levels up."""
    _, edges, _ = import_graph(ROOT, "thesis_lib")
    pairs = {(e.importer, e.imported) for e in edges}
    assert ("thesis_lib.prototype", "thesis_lib.twin") in pairs            # inside __init__
    assert ("thesis_lib.kalman", "thesis_lib.angles") in pairs
    assert ("thesis_lib.figures.sensor_figs", "thesis_lib.synthetic") in pairs   # in fig11
    assert ("thesis_lib.studies.case2", "thesis_lib.ik") in pairs           # from ..ik import
    assert ("thesis_lib.ik.sympy_loop", "thesis_lib.ik.common") in pairs    # from .common


def test_architecture_md_names_every_layer_and_module():
    text = (ROOT / "ARCHITECTURE.md").read_text(encoding="utf-8")
    for layer, _ in LAYERS:
        assert layer in text, f"ARCHITECTURE.md does not name the layer {layer!r}"
    for m in module_files(ROOT, "thesis_lib"):
        if m != "thesis_lib" and not m.rsplit(".", 1)[-1].startswith("_"):
            assert f"`{m.removeprefix('thesis_lib.')}`" in text or f"`{m}`" in text, \
                f"ARCHITECTURE.md does not list {m}"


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
    ({"extra.py": "X = 1\n"}, "add fake.extra to LAYERS at its layer, see ARCHITECTURE.md"),
    # importing a package's submodule from outside runs the package: an edge to it too
    ({"pkg/__init__.py": "from .inner import g\nfrom ..top import util\n"}, "upward import: fake.pkg"),
])
def test_checker_catches_planted_violations(tmp_path, change, expect):
    src = _plant(tmp_path, {**CLEAN, **change})
    found = problems(src, "fake", PLANTED_LAYERS)
    assert any(expect in p for p in found), found
