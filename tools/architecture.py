#!/usr/bin/env python3
"""Write ARCHITECTURE.md from the package itself, so that it cannot go stale.

The layers and their order come from ``thesis_lib.LAYERS`` (the folders), each module's line
from the first paragraph of its docstring, its firmware counterpart from a docstring line
``Firmware: …`` when it has one, and the short names from ``thesis_lib.SHORT_NAMES``.

    python tools/architecture.py            # write ARCHITECTURE.md
    python tools/architecture.py --check    # exit 1 if ARCHITECTURE.md differs from what it would write

``tests/test_architecture.py`` runs the check.
"""
from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import thesis_lib  # noqa: E402

INTRO = """\
# Architecture

*Written by `tools/architecture.py` from the package itself (its folders and the first
paragraph of each module's docstring); do not edit by hand: run `python tools/architecture.py`.*

Data flows one way: raw counts are recorded, conditioned, turned into an attitude, filtered,
and the filtered base attitude goes through the kinematics into the inverse kinematics that
drives the (real or emulated) prototype; studies run all of that end to end and figures draw
what the studies return. **The folders of `thesis_lib/` are the layers**, bottom to top:

```
{chain}
```

A module imports only modules of its own layer or of a lower one — at top level, inside a
function or under `TYPE_CHECKING` alike — and never a private (`_name`) name of another
module; inside the library every import uses the module's real (folder) name.
`tests/test_architecture.py` builds the import graph from the code's `ast` and fails on a
circle, an upward import, a private import, a short name used inside the library, a folder
that is not a layer of `thesis_lib.LAYERS`, or a loose module not in `thesis_lib.LOOSE`.

Conventions every layer keeps: radians inside, degrees only at the edges (servo commands,
the thesis's tables); a base attitude is **(roll, pitch, yaw)** in radians everywhere in the
public API; a pointing target is **(yaw_e, pitch_e)** (x_d of Eq 2.22); every angle wrap
returns **(−π, π]**. A hardware fact (the servo law, the GY-87 model, the filter constants)
has one definition, `firmware/hardware.json`, read by Python and generated into C and
JavaScript (`tools/hardware_facts.py`).
"""

OUTRO = """\
## Short names

Before the folders, every module sat flat in `thesis_lib/`. Those names keep working for
users, notebooks and the command line (`from thesis_lib import ik`,
`thesis_lib.twin.Twin`, `python -m thesis_lib.twin`): `thesis_lib.<short>` *is* the module
of its folder (one object, two names), through `thesis_lib.SHORT_NAMES`:

| short name | module |
|---|---|
{short}

## Where a new capability goes

1. Find the lowest layer whose modules give it everything it needs; put it there, in its own
   module (one concern per module), with a docstring whose first paragraph says what it is
   (and a `Firmware:` line if the firmware has its counterpart).
2. Run `python tools/architecture.py` to list it here.
3. If it needs something from a higher layer, it is in the wrong place, or the needed piece
   belongs lower: move that piece down.

The firmware follows the same split: a pure module per concern in `firmware/basecomp/`
(host-compiled and cross-checked against its Python counterpart by `tests/test_firmware.py`
through `firmware/host/hostcheck.cpp`), the AVR-only drivers beside them, and the simavr
harness in `firmware/twin/` beside `thesis_lib.devices.twin`.
"""


def module_files(package: Path) -> dict[str, Path]:
    """Dotted module name → file, for every module under ``package``."""
    out = {}
    for f in sorted(package.rglob("*.py")):
        parts = f.relative_to(package.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return out


def describe(path: Path) -> tuple[str, str]:
    """(first paragraph of the docstring on one line, the ``Firmware:`` line's text)."""
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    if not doc.strip():
        raise SystemExit(f"architecture: {path.relative_to(ROOT)} has no docstring; "
                         "its first paragraph is its line in ARCHITECTURE.md")
    first = " ".join(doc.strip().split("\n\n")[0].split())
    firmware = ""
    for line in doc.splitlines():
        if line.strip().startswith("Firmware:"):
            firmware = line.strip().removeprefix("Firmware:").strip()
    return first.replace("|", "\\|"), firmware.replace("|", "\\|")


def layer_of(mod: str) -> str:
    name = mod.split(".")[1] if "." in mod else ""
    if name in thesis_lib.LAYERS:
        return name
    return thesis_lib.LOOSE.get(name) or "below"


def render() -> str:
    mods = module_files(ROOT / "thesis_lib")
    chain = "paths → " + " → ".join(thesis_lib.LAYERS) + " (+ nbsetup)"
    parts = [INTRO.format(chain=chain)]
    order = ["below", *thesis_lib.LAYERS]
    for layer in order:
        rows = [m for m in mods if layer_of(m) == layer
                and not m.rsplit(".", 1)[-1].startswith("_")]
        if not rows:
            continue
        title = "below the layers" if layer == "below" else f"`{layer}/`"
        parts.append(f"## {title}\n\n| module | what it is | firmware |\n|---|---|---|")
        for m in rows:
            what, fw = describe(mods[m])
            parts.append(f"| `{m}` | {what} | {fw} |")
        parts.append("")
    short = "\n".join(f"| `thesis_lib.{k}` | `thesis_lib.{v}` |"
                      for k, v in thesis_lib.SHORT_NAMES.items())
    parts.append(OUTRO.format(short=short))
    return "\n".join(parts)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="fail if ARCHITECTURE.md differs from what this would write")
    a = ap.parse_args(argv)
    text = render()
    out = ROOT / "ARCHITECTURE.md"
    if a.check:
        if out.read_text(encoding="utf-8") != text:
            print("architecture: ARCHITECTURE.md is stale; run `python tools/architecture.py`",
                  file=sys.stderr)
            return 1
        return 0
    out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
