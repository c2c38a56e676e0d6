"""Imported first by every notebook: plot style, print options, seed, version check, the
full-run switch and the "what is missing" report.

Usage, as the first code cell of a notebook::

    from thesis_lib import nbsetup   # noqa: F401  (side effects: style, seeds, checks)
    nbsetup.require(datasets=("broad02",), firmware=True)   # prints what is missing, if anything

* **Seeding** (one convention for every notebook): :data:`SEED` seeds Python's and NumPy's global
  generators at import, and :data:`rng` is a ``numpy.random.Generator`` seeded with it; a
  notebook draws its random numbers from ``nbsetup.rng`` (or passes ``seed=nbsetup.SEED``).
* **Full run** (as Tedrake's ``running_as_notebook``): :data:`FULL_RUN` is ``True`` when the
  environment variable ``THESIS_FULL_RUN`` is ``1`` (``make reproduce`` sets it). By default a
  notebook runs its short version (≤ 60 s, what ``make test`` executes); long studies test
  ``if nbsetup.FULL_RUN:`` to run the thesis's full length.
* **Prerequisites**: :func:`require` checks data files, the firmware build and the AVR
  toolchain, and prints what is missing and how to get it, so a notebook says so in its first
  cells instead of failing later with a traceback.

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

FULL_RUN_ENV = "THESIS_FULL_RUN"
"""Environment variable of the full-run switch (``1``/``true``/``yes`` = on)."""


def full_run_from_env(environ: dict[str, str] | None = None) -> bool:
    """``True`` if ``THESIS_FULL_RUN`` is set to 1/true/yes/on (any case), else ``False``.

    Raises
    ------
    ValueError
        For any other non-empty value (``THESIS_FULL_RUN=2`` is a typo, not a mode).
    """
    env = os.environ if environ is None else environ
    raw = env.get(FULL_RUN_ENV, "").strip().lower()
    if raw in ("", "0", "false", "no", "off"):
        return False
    if raw in ("1", "true", "yes", "on"):
        return True
    raise ValueError(f"${FULL_RUN_ENV}={env.get(FULL_RUN_ENV)!r}: use 1 (full run, what "
                     "`make reproduce` sets) or 0/unset (the short default)")


FULL_RUN: bool = full_run_from_env()
"""Run the long studies at the thesis's full length (``THESIS_FULL_RUN=1``, ``make reproduce``)."""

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


def missing_prerequisites(datasets: tuple[str, ...] | list[str] = (), firmware: bool = False,
                          toolchain: bool = False, web: bool = False) -> list[str]:
    """What a notebook needs and does not find, one paragraph per missing item.

    Parameters
    ----------
    datasets : sequence of str
        Names or aliases of :data:`thesis_lib.data.datasets.REGISTRY` files (``"broad02"``, ...).
    firmware : bool
        The firmware ELF and the simavr harness of the emulated prototype are needed.
    toolchain : bool
        The AVR toolchain (``avr-gcc``, ``avr-objcopy``, ``avr-size``) is needed.
    web : bool
        The browser prototype (``web/dist/widget.js``, built by ``make web``) is needed.

    Returns
    -------
    list of str
        Empty when everything is there. Each entry names the missing thing and how to get it
        (the make command, or the registry's where-to-get text for a data file).
    """
    import shutil

    from thesis_lib.data import datasets as registry
    from thesis_lib.paths import FIRMWARE

    out: list[str] = []
    for name in datasets:
        try:
            registry.dataset_path(name)
        except KeyError as err:
            out.append(f"data set {name!r}: not a registered name ({err})")
        except registry.DatasetError as err:
            out.append(f"data set {name!r}: {err}")
    if toolchain:
        tools = [t for t in ("avr-gcc", "avr-objcopy", "avr-size") if shutil.which(t) is None]
        if tools:
            out.append(f"AVR toolchain: {', '.join(tools)} not on PATH. Install it with "
                       "`make sysdeps` (Debian packages gcc-avr, binutils-avr, avr-libc, "
                       "arduino-core-avr, simavr; tools/ensure_system_deps.sh)")
    if firmware:
        for path, what in ((FIRMWARE / "build" / "basecomp.elf", "firmware ELF"),
                           (FIRMWARE / "twin" / "build" / "twin", "simavr harness")):
            if not path.exists():
                out.append(f"{what} {path}: not built. Build it with `make firmware` "
                           "(needs the AVR toolchain and libsimavr: `make sysdeps`)")
    if web:
        from thesis_lib.paths import ROOT

        bundle = ROOT / "web" / "dist" / "widget.js"
        if not bundle.is_file():
            out.append(f"browser prototype {bundle}: not built. Build it with `make web` (needs "
                       "Node.js and npm, Debian packages nodejs npm; it runs `npm ci` in web/ "
                       "once, then esbuild; web/README.md). Only the live prototype cell needs it")
    return out


def require(datasets: tuple[str, ...] | list[str] = (), firmware: bool = False,
            toolchain: bool = False, web: bool = False) -> bool:
    """Print what the notebook needs and does not find, and how to get it; ``True`` if all there.

    Meant for a notebook's first cells: ``READY = nbsetup.require(datasets=(...,))``. It never
    raises for a missing item (a student sees the message, not a traceback); the cells that
    need the item test ``READY`` (or ``nbsetup.have(...)``) and say they were skipped.

    Parameters
    ----------
    datasets, firmware, toolchain, web
        As in :func:`missing_prerequisites`.

    Returns
    -------
    bool
        ``True`` if nothing is missing.
    """
    missing = missing_prerequisites(datasets, firmware, toolchain, web)
    if not missing:
        wanted = [*datasets] + (["firmware"] if firmware else []) + \
            (["AVR toolchain"] if toolchain else []) + (["browser prototype (make web)"] if web else [])
        if wanted:
            print("prerequisites found: " + ", ".join(wanted))
        return True
    print(f"MISSING ({len(missing)}) — the cells that need it say so and skip; how to get each:")
    for item in missing:
        print("\n- " + item)
    return False


np.set_printoptions(precision=5, suppress=True, linewidth=110)
warnings.filterwarnings("ignore", category=DeprecationWarning, module="jupyter_client")
VERSIONS = check_versions()
set_style()
rng = seed_everything()
"""The notebook's random generator, seeded with :data:`SEED` (one seeding convention)."""
if FULL_RUN:
    print(f"{FULL_RUN_ENV}=1: full run (the thesis's full-length studies)")
