"""Packaging: ``pip install -e .`` gets what thesis_lib imports, at versions environment.txt
satisfies, and the console scripts point at real command-line functions.

References: the library's own imports (``ast`` of every module), the import-name → distribution
map of the installed environment (``importlib.metadata.packages_distributions``), the
``packaging`` library's reading of the specifiers, and pip itself building the package.
"""
from __future__ import annotations

import ast
import importlib
import importlib.metadata as md
import subprocess
import sys
import tomllib
import zipfile

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

from thesis_lib.paths import ROOT

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
DEPS = [Requirement(r) for r in PYPROJECT["project"]["dependencies"]]


def _pins() -> dict[str, Version]:
    out = {}
    for i, line in enumerate((ROOT / "environment.txt").read_text().splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if line:
            name, sep, ver = line.partition("==")
            assert sep, f"environment.txt:{i}: not an exact pin: {line!r}"
            out[canonicalize_name(name)] = Version(ver)
    return out


def _third_party_imports() -> set[str]:
    names = set()
    for f in (ROOT / "thesis_lib").rglob("*.py"):
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            if isinstance(node, ast.Import):
                names |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return {n for n in names if n != "thesis_lib" and n not in sys.stdlib_module_names}


def test_every_dependency_is_pinned_in_environment_txt_within_its_specifier():
    pins = _pins()
    for req in DEPS:
        name = canonicalize_name(req.name)
        assert name in pins, f"pyproject dependency {req} has no pin in environment.txt"
        assert req.specifier.contains(pins[name]), (
            f"environment.txt pins {name}=={pins[name]}, outside pyproject's {req}")


def test_every_third_party_import_of_the_library_is_a_dependency():
    dist_of = md.packages_distributions()
    declared = {canonicalize_name(r.name) for r in DEPS}
    missing = {}
    for mod in sorted(_third_party_imports()):
        dists = {canonicalize_name(d) for d in dist_of.get(mod, [])}
        assert dists, f"thesis_lib imports {mod!r}, which no installed distribution provides"
        if not dists & declared:
            missing[mod] = sorted(dists)
    assert not missing, f"imported by thesis_lib but not in pyproject dependencies: {missing}"
    # and nothing declared that the library does not import
    provided = {canonicalize_name(d) for m in _third_party_imports() for d in dist_of.get(m, [])}
    assert declared <= provided, declared - provided


def test_console_scripts_are_command_line_mains():
    scripts = PYPROJECT["project"]["scripts"]
    assert {"thesis-upload", "thesis-prototype", "thesis-twin"} <= set(scripts)
    for name, target in scripts.items():
        mod, _, func = target.partition(":")
        fn = getattr(importlib.import_module(mod), func)
        with pytest.raises(SystemExit) as e:         # argparse's --help exits 0
            fn(["--help"])
        assert e.value.code == 0, name


@pytest.mark.slow
def test_pip_builds_the_package_with_its_scripts(tmp_path):
    """pip builds the wheel (the same backend as ``pip install -e .``): the package, its
    metadata's dependencies and the entry points are in it. Offline: the venv's own
    setuptools and wheel (wheel comes with sphinx-togglebutton of environment.txt; pip freeze
    leaves both out of the pins)."""
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                        "-q", "-w", str(tmp_path), str(ROOT)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    whl = next(tmp_path.glob("thesis_lib-*.whl"))
    with zipfile.ZipFile(whl) as z:
        names = z.namelist()
        assert "thesis_lib/devices/upload.py" in names and "thesis_lib/devices/ports.py" in names
        meta = z.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
        ep = z.read(next(n for n in names if n.endswith("entry_points.txt"))).decode()
    assert "thesis-upload = thesis_lib.devices.upload:main" in ep
    for req in DEPS:
        assert f"Requires-Dist: {req}" in meta
