"""Saving helper shared by every figure function."""
from __future__ import annotations

from pathlib import Path

from thesis_lib.paths import figure_path


def save(fig, name: str, *, vector: bool = True) -> Path:
    """Save ``fig`` as ``figures/<name>.png`` (and ``.svg`` when ``vector``); return the PNG path."""
    png = figure_path(name, "png")
    fig.savefig(png)
    if vector:
        fig.savefig(figure_path(name, "svg"))
    return png
