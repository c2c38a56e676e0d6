"""Run every ``benchmarks/bench_*.py`` and print its results as a table.

Each benchmark module defines ``run() -> list[dict]``; every dict is one row and its keys
are the columns. ``python benchmarks/run.py [name ...]`` runs only the named modules
(``ik``, ``kalman``, ...).
"""
from __future__ import annotations

import importlib.util
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _is_number(text: str) -> bool:
    """True if a rendered cell is a number (right-aligned in the table)."""
    try:
        float(text)
    except ValueError:
        return False
    return True


def format_table(rows: list[dict]) -> str:
    """Render rows (dicts with the same keys) as an aligned plain-text table."""
    if not rows:
        return "(no rows)"
    cols = list(rows[0].keys())
    for r in rows[1:]:
        cols += [k for k in r if k not in cols]

    def cell(v) -> str:
        if isinstance(v, float):
            return f"{v:.4g}"
        return "" if v is None else str(v)

    table = [[cell(r.get(c)) for c in cols] for r in rows]
    widths = [max(len(c), *(len(t[i]) for t in table)) for i, c in enumerate(cols)]
    line = "  ".join(c.ljust(w) for c, w in zip(cols, widths))
    sep = "  ".join("-" * w for w in widths)
    body = ["  ".join(v.rjust(w) if _is_number(v) else v.ljust(w) for v, w in zip(t, widths)).rstrip()
            for t in table]
    return "\n".join([line, sep, *body])


def main(argv: list[str]) -> int:
    sys.path.insert(0, str(HERE))
    wanted = set(argv)
    for path in sorted(HERE.glob("bench_*.py")):
        name = path.stem.removeprefix("bench_")
        if wanted and name not in wanted:
            continue
        spec = importlib.util.spec_from_file_location(path.stem, path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        t0 = time.perf_counter()
        rows = mod.run()
        doc = (mod.__doc__ or "").strip().splitlines()
        print(f"\n## {name}: {doc[0] if doc else ''}  ({time.perf_counter() - t0:.1f} s)")
        print(format_table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
