"""Rewrite the tables of ``notebooks/00_start_here.ipynb`` from ``thesis_lib.classroom.nb00``.

The course list, the glossary and the symbol table live as data in ``classroom/nb00.py``
(``NOTEBOOKS``, ``GLOSSARY``, ``SYMBOLS``); the notebook shows them as markdown tables (readable
without running it) between marker comments ``<!-- table:NAME -->`` … ``<!-- /table:NAME -->``.
After editing the data (e.g. when notebook 08 lands), run ``python tools/start_here_tables.py``;
``tests/test_widgets_00.py`` fails while the notebook and the data differ.
"""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOK = ROOT / "notebooks" / "00_start_here.ipynb"


def tables() -> dict[str, str]:
    """The three markdown tables, by marker name."""
    sys.path.insert(0, str(ROOT))
    from thesis_lib.classroom import nb00

    course = ["| # | notebook | what it teaches | thesis | lab time | needs |",
              "|---|---|---|---|---|---|"]
    course += [f"| {n.number} | [{n.title}]({n.file}) | {n.teaches} | {n.sections} | "
               f"{n.lab_minutes} min{'' if n.status == 'ready' else ' — ' + n.status} | {n.needs} |"
               for n in nb00.NOTEBOOKS]
    gloss = ["| Portuguese | English |", "|---|---|"]
    gloss += [f"| {pt} | {en} |" for pt, en in nb00.GLOSSARY.items()]
    syms = ["| symbol | meaning | thesis code (B = MATLAB, C = sketch) | this package |",
            "|---|---|---|---|"]
    syms += [f"| {a} | {b} | {c.replace('|', '/')} | `{d}` |" for a, b, c, d in nb00.SYMBOLS]
    return {"course": "\n".join(course), "glossary": "\n".join(gloss), "symbols": "\n".join(syms)}


def render(source: str, generated: dict[str, str]) -> str:
    """``source`` with every marked table replaced by its generated version."""
    for name, table in generated.items():
        pattern = re.compile(rf"(<!-- table:{name} -->\n).*?(\n<!-- /table:{name} -->)", re.S)
        source = pattern.sub(lambda m: m.group(1) + table + m.group(2), source)
    return source


def main() -> int:
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    generated = tables()
    changed = False
    for cell in nb["cells"]:
        if cell["cell_type"] != "markdown":
            continue
        old = "".join(cell["source"])
        new = render(old, generated)
        if new != old:
            lines = new.split("\n")
            cell["source"] = [line + "\n" for line in lines[:-1]] + [lines[-1]]
            changed = True
    if changed:
        NOTEBOOK.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    print(f"{NOTEBOOK.relative_to(ROOT)}: {'updated' if changed else 'already up to date'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
