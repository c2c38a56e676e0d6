"""Execute notebooks in order and write the executed copies (``make reproduce``).

    python tools/run_notebooks.py --out build/notebooks notebooks/00_start_here.ipynb ...

Each notebook runs in a fresh kernel started in ``notebooks/`` (as Jupyter does), with the
inline matplotlib backend (``MPLBACKEND`` removed, so figures land in the outputs). A cell may
take ``--cell-timeout`` seconds; a notebook that fails or times out is run once more, and the
run says so, before the command fails naming the notebook and the cell.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError


def run_one(path: Path, out_dir: Path, cell_timeout: float) -> None:
    """Execute ``path`` top to bottom and write it to ``out_dir``; raise on an error."""
    nb = nbformat.read(str(path), as_version=4)
    NotebookClient(nb, timeout=cell_timeout, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    nbformat.write(nb, str(out_dir / path.name))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebooks", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, required=True, help="folder for the executed copies")
    ap.add_argument("--cell-timeout", type=float, default=1800.0)
    args = ap.parse_args(argv)
    os.environ.pop("MPLBACKEND", None)
    args.out.mkdir(parents=True, exist_ok=True)
    for path in args.notebooks:
        for attempt in (1, 2):
            t0 = time.perf_counter()
            print(f"== {path.name}" + (" (retry)" if attempt == 2 else ""), flush=True)
            try:
                run_one(path, args.out, args.cell_timeout)
            except (CellExecutionError, CellTimeoutError, DeadKernelError, RuntimeError) as err:
                print(f"{path}: {type(err).__name__}: {str(err)[-2000:]}", file=sys.stderr)
                if attempt == 2:
                    print(f"{path}: failed twice; stopping", file=sys.stderr)
                    return 1
                continue
            print(f"   {time.perf_counter() - t0:.1f} s -> {args.out / path.name}", flush=True)
            break
    return 0


if __name__ == "__main__":
    sys.exit(main())
