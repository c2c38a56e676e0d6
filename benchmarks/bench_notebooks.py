"""Notebooks: wall time of a top-to-bottom run, short default and full run (THESIS_FULL_RUN=1).

Each ``notebooks/[0-9]*.ipynb`` is executed in a fresh kernel (nbclient, as nbval and
``make reproduce`` do; kernel start-up included) once in the default mode — what a class opens
and ``make test`` runs, target ≤ 60 s — and once with ``THESIS_FULL_RUN=1`` — what
``make reproduce`` runs, every figure the thesis's way (shown, no target). Wall clock,
``time.perf_counter``, one run each: the machine's load shows in the numbers.
``BENCH_NOTEBOOKS=01,03`` limits the run to those notebooks, ``BENCH_NOTEBOOK_MODES=default``
to one mode.
"""
from __future__ import annotations

import os
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET_DEFAULT_S = 60.0
"""Issue 9: a lab has no dead minutes — each notebook runs top to bottom in ≤ 60 s by default."""


def time_notebook(path: Path, full_run: bool) -> float:
    """Execute one notebook in a fresh kernel; return the wall time (s). Raises on a cell error."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    saved = os.environ.get("THESIS_FULL_RUN")
    saved_backend = os.environ.pop("MPLBACKEND", None)
    os.environ["THESIS_FULL_RUN"] = "1" if full_run else "0"
    try:
        t0 = time.perf_counter()
        NotebookClient(nb, timeout=1800, kernel_name="python3",
                       resources={"metadata": {"path": str(path.parent)}}).execute()
        return time.perf_counter() - t0
    finally:
        if saved is None:
            os.environ.pop("THESIS_FULL_RUN", None)
        else:
            os.environ["THESIS_FULL_RUN"] = saved
        if saved_backend is not None:
            os.environ["MPLBACKEND"] = saved_backend


def run(quick: bool = False) -> list[dict]:
    """One row per notebook and mode (``quick``: default mode only)."""
    wanted = [w for w in os.environ.get("BENCH_NOTEBOOKS", "").split(",") if w]
    modes = os.environ.get("BENCH_NOTEBOOK_MODES", "default" if quick else "default,full")
    modes = [m.strip() for m in modes.split(",")]
    rows = []
    for nb in sorted((ROOT / "notebooks").glob("[0-9]*.ipynb")):
        if wanted and not any(nb.name.startswith(w) for w in wanted):
            continue
        for mode in modes:
            if mode not in ("default", "full"):
                raise ValueError(f"BENCH_NOTEBOOK_MODES: unknown mode {mode!r} (default, full)")
            try:
                wall, note = time_notebook(nb, mode == "full"), ""
            except Exception as err:  # noqa: BLE001 — a failing notebook is a row, not a crash
                wall, note = None, f"failed: {type(err).__name__}"
            target = TARGET_DEFAULT_S if mode == "default" else None
            rows.append({"notebook": nb.stem, "mode": mode, "wall_s": wall, "target_s": target,
                         "pass": (None if target is None or wall is None
                                  else ("PASS" if wall <= target else "FAIL")),
                         "note": note})
    return rows


if __name__ == "__main__":
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run import format_table

    print(format_table(run()))
