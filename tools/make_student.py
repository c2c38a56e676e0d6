"""Write student copies of the notebooks: every cell tagged ``solution`` removed.

``python tools/make_student.py [--out build/student] [notebooks/01_x.ipynb ...]`` (default: every
``notebooks/[0-9]*.ipynb``). The copies keep the exercise cells (tagged ``exercise``), whose
checks print a hint when left unanswered, so a copy runs top to bottom
(``tests/test_student_copies.py`` executes them). Outputs are cleared in the copies.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOLUTION_TAG = "solution"
EXERCISE_TAG = "exercise"


def tags(cell: dict) -> list[str]:
    """The cell's tags (``metadata.tags``), empty if none."""
    return list(cell.get("metadata", {}).get("tags", []))


def student_copy(nb: dict) -> dict:
    """A copy of the notebook JSON without solution cells and without outputs."""
    out = json.loads(json.dumps(nb))
    cells = []
    for cell in out["cells"]:
        if SOLUTION_TAG in tags(cell):
            continue
        if cell["cell_type"] == "code":
            cell["outputs"] = []
            cell["execution_count"] = None
        cells.append(cell)
    out["cells"] = cells
    return out


def write_student_copies(notebooks: list[Path], out_dir: Path) -> list[Path]:
    """Write one student copy per notebook into ``out_dir``; return their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path in notebooks:
        try:
            nb = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as err:
            raise SystemExit(f"{path}: not valid notebook JSON (line {err.lineno}): {err.msg}")
        target = out_dir / path.name
        target.write_text(json.dumps(student_copy(nb), indent=1, ensure_ascii=False) + "\n",
                          encoding="utf-8")
        written.append(target)
    return written


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebooks", nargs="*", type=Path)
    ap.add_argument("--out", type=Path, default=ROOT / "build" / "student")
    args = ap.parse_args(argv)
    nbs = args.notebooks or sorted((ROOT / "notebooks").glob("[0-9]*.ipynb"))
    for p in write_student_copies(nbs, args.out):
        print(p.relative_to(ROOT) if p.is_relative_to(ROOT) else p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
