"""Execute notebooks in order and write the executed copies (``make reproduce``).

    python tools/run_notebooks.py --out build/notebooks notebooks/00_start_here.ipynb ...

Each notebook runs in a fresh kernel started in ``notebooks/`` (as Jupyter does), with the
inline matplotlib backend (``MPLBACKEND`` removed, so figures land in the outputs), through
``tools/nbexec.py`` (nbclient with sliced channel waits: the plain nbclient/nbconvert run
stalled on a missed zmq wake-up, see there). A cell may take ``--cell-timeout`` seconds; a
notebook that fails is stopped at once, naming the notebook and the cell.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import nbformat
from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError
from nbexec import execute_notebook


def run_one(path: Path, out_dir: Path, cell_timeout: float) -> None:
    """Execute ``path`` top to bottom and write it to ``out_dir``; raise on an error."""
    nb = nbformat.read(str(path), as_version=4)
    execute_notebook(nb, path.parent, cell_timeout)
    nbformat.write(nb, str(out_dir / path.name))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebooks", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, required=True, help="folder for the executed copies")
    ap.add_argument("--cell-timeout", type=float, default=1800.0)
    args = ap.parse_args(argv)
    os.environ.pop("MPLBACKEND", None)
    args.out.mkdir(parents=True, exist_ok=True)
    from tqdm import tqdm

    for path in tqdm(args.notebooks, desc="notebooks", unit="nb", disable=None):
        t0 = time.perf_counter()
        tqdm.write(f"== {path.name}")
        try:
            run_one(path, args.out, args.cell_timeout)
        except (CellExecutionError, CellTimeoutError, DeadKernelError, RuntimeError) as err:
            print(f"{path}: {type(err).__name__}: {str(err)[-2000:]}", file=sys.stderr)
            print(f"{path}: stopped after {time.perf_counter() - t0:.0f} s; the notebooks "
                  "after it were not run", file=sys.stderr)
            return 1
        tqdm.write(f"   {time.perf_counter() - t0:.1f} s -> {args.out / path.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
