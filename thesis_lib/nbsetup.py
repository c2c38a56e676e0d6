"""Imported first by every notebook: plot style, print options, seed, version check.

Usage, as the first code cell of a notebook::

    from thesis_lib import nbsetup   # noqa: F401  (side effects: style, seeds, checks)

Like ``book_format.py`` in Labbe's *Kalman and Bayesian Filters in Python*: a thin module
with no computation of its own.
"""
from __future__ import annotations

import os
import random
import sys
import warnings

import numpy as np

SEED = 2016
"""Seed of every random draw a notebook makes (the thesis's year)."""

MIN_VERSIONS = {"numpy": "2.0", "scipy": "1.11", "sympy": "1.12", "matplotlib": "3.8",
                "filterpy": "1.4"}


def _version_tuple(v: str) -> tuple[int, ...]:
    out = []
    for part in v.split(".")[:3]:
        digits = "".join(ch for ch in part if ch.isdigit())
        out.append(int(digits) if digits else 0)
    return tuple(out)


def check_versions() -> dict[str, str]:
    """Raise ``RuntimeError`` naming the package if an installed version is too old."""
    import importlib

    found = {}
    if sys.version_info < (3, 11):
        raise RuntimeError(f"Python >= 3.11 needed, this is {sys.version.split()[0]}; "
                           "run `make setup` and use the .venv kernel")
    for name, minimum in MIN_VERSIONS.items():
        mod = importlib.import_module(name)
        found[name] = mod.__version__
        if _version_tuple(mod.__version__) < _version_tuple(minimum):
            raise RuntimeError(f"{name} {mod.__version__} is older than {minimum}; "
                               "run `make setup` (pins in environment.txt)")
    return found


def set_style() -> None:
    """Matplotlib style shared by every figure of the package."""
    import matplotlib

    if "MPLBACKEND" not in os.environ and "ipykernel" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({
        "figure.figsize": (8.0, 4.5),
        "figure.dpi": 100,
        "savefig.dpi": 150,
        "savefig.bbox": "tight",
        "axes.grid": True,
        "grid.alpha": 0.3,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "font.size": 10,
        "legend.frameon": False,
        "lines.linewidth": 1.4,
    })


def seed_everything(seed: int = SEED) -> np.random.Generator:
    """Seed Python's and NumPy's global generators; return a fresh ``Generator``."""
    random.seed(seed)
    np.random.seed(seed)
    return np.random.default_rng(seed)


np.set_printoptions(precision=5, suppress=True, linewidth=110)
warnings.filterwarnings("ignore", category=DeprecationWarning, module="jupyter_client")
VERSIONS = check_versions()
set_style()
rng = seed_everything()
