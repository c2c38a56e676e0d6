"""Where things live: repository root, figures, data, firmware, and the shared folder."""
from __future__ import annotations

import os
from pathlib import Path

ROOT: Path = Path(__file__).resolve().parent.parent
"""Repository root (the folder holding ``thesis_lib/``)."""
FIGURES: Path = Path(os.environ.get("THESIS_FIGURES_DIR", ROOT / "figures"))
"""Output folder of the figure functions (``figures/figNN.png``)."""
DATA: Path = ROOT / "data"
"""Thesis tables as data and the synthetic recordings made by scripts in the repo."""
FIRMWARE: Path = ROOT / "firmware"
"""The Arduino sketch, its Makefile and the simavr harness."""
SHARED: Path = ROOT.parent / "shared"
"""``../shared`` beside the checkout (thesis text, external data)."""
THESIS_TEXT: Path = SHARED / "seed" / "000_d238d729ec0c6a45.txt"
"""The thesis text (Portuguese, extracted from the PDF); only the tests marked
``thesis_text`` read it, and they are deselected where it is absent."""


def figure_path(name: str, ext: str = "png") -> Path:
    """Return ``figures/<name>.<ext>``, creating ``figures/`` if needed."""
    FIGURES.mkdir(parents=True, exist_ok=True)
    return FIGURES / f"{name}.{ext}"
