"""Numbers quoted in a notebook's prose, read back for the claim tests.

Convention (for every notebook): in a markdown cell, a number that the text claims and that the
library must reproduce is wrapped as

    <span id="claim-NAME">VALUE</span>

(``NAME``: letters, digits, ``_``, ``-``; unique in the notebook). Jupyter and the HTML book render
it as plain text. ``VALUE`` is the number as a reader sees it, optionally followed by a unit:
``0.7°``, ``−60``, ``1 446``, ``12,500``, ``98 %``, ``5e-4``, ``8 × 10⁻⁴``. The test
``tests/test_claims_0N.py`` reads it with :func:`claim` and compares it with the library's
computation, so prose and code cannot drift: edit the number in the text and the test fails;
change the code and the test fails.
"""
from __future__ import annotations

import json
import re
from functools import lru_cache
from pathlib import Path

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
SPAN = re.compile(r'<span\s+id="claim-([A-Za-z0-9_\-]+)"\s*>(.*?)</span>', re.S)
_SUPERSCRIPT = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺", "0123456789-+")
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


class ClaimError(LookupError):
    """A claim is absent, duplicated, or not a number (the message names notebook and claim)."""


def _path(notebook: str) -> Path:
    name = notebook if notebook.endswith(".ipynb") else notebook + ".ipynb"
    p = Path(name) if Path(name).is_absolute() else NOTEBOOKS / name
    if not p.is_file():
        raise ClaimError(f"notebook {p} not found (claim lookup)")
    return p


@lru_cache(maxsize=None)
def _claims_text(path: Path, mtime: float) -> dict[str, str]:
    nb = json.loads(path.read_text(encoding="utf-8"))
    found: dict[str, str] = {}
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "markdown":
            continue
        for name, value in SPAN.findall("".join(cell["source"])):
            if name in found:
                raise ClaimError(f"{path.name}: claim {name!r} appears twice (cell {i} again)")
            found[name] = value
    return found


def claims_text(notebook: str) -> dict[str, str]:
    """Every claim of a notebook, ``NAME -> VALUE`` as written."""
    p = _path(notebook)
    return dict(_claims_text(p, p.stat().st_mtime))


def parse_number(text: str) -> float:
    """The number of a claim's text: unicode minus, thin/no-break spaces, thousands separators,
    ``×10⁻⁴`` powers and a trailing unit are understood.

    Raises
    ------
    ValueError
        If the text holds no number, or two.
    """
    t = text.replace("\u2212", "-").replace("\u2013", "-")
    for space in ("\u2009", "\u202f", "\u00a0", "\u2007"):
        t = t.replace(space, " ")
    t = re.sub(r"<[^>]+>", "", t).strip()
    t = re.sub(r"(?<=\d)[ ,](?=\d{3}(?!\d))", "", t)         # 12 500 / 12,500 → 12500
    t = t.translate(_SUPERSCRIPT)
    m = re.fullmatch(r"\s*(" + NUMBER.pattern + r")\s*[×x\*]\s*10\^?\s*([-+]?\d+)\s*(.*)", t)
    if m:
        value, unit = float(m.group(1)) * 10.0 ** int(m.group(2)), m.group(3)
    else:
        m = re.fullmatch(r"\s*(" + NUMBER.pattern + r")\s*(.*)", t)
        if not m:
            raise ValueError(f"no number at the start of {text!r}")
        value, unit = float(m.group(1)), m.group(2)
    if NUMBER.search(unit):
        raise ValueError(f"more than one number in {text!r}")
    return value


def claim(notebook: str, name: str) -> float:
    """The number the notebook's prose quotes as claim ``name``.

    Parameters
    ----------
    notebook : str
        File stem (``"03_inverse_kinematics"``) or path of the notebook.
    name : str
        The claim's name (the ``NAME`` of ``id="claim-NAME"``).

    Raises
    ------
    ClaimError
        The notebook has no such claim, or its text is not a number; the message names both.
    """
    text = claims_text(notebook)
    if name not in text:
        raise ClaimError(f"{Path(_path(notebook)).name}: no claim {name!r} in its markdown "
                         f"(claims there: {sorted(text) or 'none'}); quote it as "
                         f'<span id="claim-{name}">VALUE</span>')
    try:
        return parse_number(text[name])
    except ValueError as err:
        raise ClaimError(f"{Path(_path(notebook)).name}: claim {name!r} = {text[name]!r} is not "
                         f"a number: {err}") from None
