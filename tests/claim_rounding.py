"""Compare a computed number with the number a notebook's prose quotes (``nbclaims``).

A claim written with ``d`` decimals (``4.4``, ``0.17``, ``3``) states the value to half a unit
of its last digit; :func:`assert_quoted` fails when the computed value does not round to it, so
editing either the prose or the code breaks the test.
"""
from __future__ import annotations

import re

from nbclaims import claim, claims_text, parse_number


def decimals(text: str) -> int:
    """Digits after the decimal point of the claim's number as written (``4.40`` → 2)."""
    t = text.replace("\u2212", "-")
    m = re.search(r"\d+(?:\.(\d+))?", t)
    if m is None:
        raise ValueError(f"no number in {text!r}")
    return len(m.group(1) or "")


def quoted(notebook: str, name: str) -> tuple[float, float]:
    """``(value, half a unit of its last digit)`` of claim ``name``."""
    text = claims_text(notebook)[name] if name in claims_text(notebook) else None
    value = claim(notebook, name)            # raises a clear ClaimError if absent
    return value, 0.5 * 10.0 ** -decimals(text)


def assert_quoted(value: float, notebook: str, name: str, scale: float = 1.0) -> None:
    """``value * scale`` rounds to the quoted claim (a tiny slack for float rounding)."""
    q, half = quoted(notebook, name)
    v = float(value) * scale
    assert abs(v - q) <= half * (1 + 1e-9) + 1e-12, (
        f"{notebook}: the prose quotes {name} = {q:g}, the library gives {v:.6g} "
        f"(allowed ±{half:g}); update the text or find what changed")


__all__ = ["assert_quoted", "quoted", "decimals", "parse_number"]
