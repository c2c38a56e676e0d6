"""Load one of the repository's scripts (``tools/``, ``benchmarks/``) as a module.

They are scripts run by ``make``, not a package; the tests import them by path.
"""
from __future__ import annotations

import importlib.util
import sys
from types import ModuleType

from thesis_lib.paths import ROOT


def load_script(relpath: str) -> ModuleType:
    """Import ``ROOT/relpath`` (e.g. ``"tools/nbexec.py"``) and return it as a module."""
    path = ROOT / relpath
    spec = importlib.util.spec_from_file_location(path.stem, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load {path}")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(spec.name, mod)      # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod
