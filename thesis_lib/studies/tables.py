"""Writing a study's result table: ``figures/<name>.csv`` and ``figures/<name>.md``.

The one writer of data tables (figures only draw). Used by notebook 07 for Table 6 on the
emulated prototype; any study that publishes a table next to its figure uses it too.
"""
from __future__ import annotations

from thesis_lib.paths import figure_path

__all__ = ["write_rows"]


def write_rows(rows: list[dict], name: str, floatfmt: str = "{:.2f}") -> tuple:
    """Write rows as ``figures/<name>.csv`` and a Markdown table ``figures/<name>.md``."""
    cols = list(rows[0])
    fmt = lambda v: floatfmt.format(v) if isinstance(v, float) else str(v)   # noqa: E731
    csv_p, md_p = figure_path(name, "csv"), figure_path(name, "md")
    csv_p.write_text("\n".join([",".join(cols)] + [",".join(fmt(r[c]) for c in cols)
                                                   for r in rows]) + "\n")
    md = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    md += ["| " + " | ".join(fmt(r[c]) for c in cols) + " |" for r in rows]
    md_p.write_text("\n".join(md) + "\n")
    return csv_p, md_p
