#!/usr/bin/env python3
"""Build the static HTML book of the executed notebooks (``make book``), working offline.

    python tools/build_book.py [--notebooks build/notebooks] [--out build/book]

* Source: the executed notebooks (default ``build/notebooks``, written by ``make reproduce``),
  in file-name order, after a start page (``00_*`` when present, else a landing page written
  here), plus a *Figures* page (``figures/INDEX.md`` and every ``figures/figNN.png``) and, when
  ``web/dist/prototype.html`` exists, the prototype in the browser.
* Toolchain: jupyter-book 1.0.4.post1 (Sphinx 7.4, sphinx-book-theme, myst-nb; pinned in
  environment.txt) with ``execute_notebooks: off`` — nothing is executed here.
* Offline: MathJax 2.7 is copied from Debian's ``libjs-mathjax`` (SVG output: no web fonts)
  into the book's ``_static/mathjax``; the widget manager and require.js (CDN by default in
  myst-nb) are not loaded (widget outputs show their text form); no launch buttons,
  no repository buttons. ``tests/test_book.py`` opens every page in headless Chromium and
  checks that no request leaves the machine.

Writes ``<out>/html/index.html``. Exit status 1 with a message naming what is missing.
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MATHJAX_SRC = Path("/usr/share/javascript/mathjax")
MATHJAX_PARTS = ("MathJax.js", "config/TeX-AMS_SVG.js", "config/local", "extensions",
                 "jax/input/TeX", "jax/output/SVG", "jax/element", "localization/en")
MATHJAX_URL = "mathjax/MathJax.js?config=TeX-AMS_SVG"
"""Relative to ``_static`` (Sphinx's rule for a relative ``mathjax_path``)."""
OFFLINE_EXT = '''"""Sphinx extension of the offline book: drop sphinx-thebe's scripts (live kernels need
the network; jupyter-book 1.0.4 also declares them twice, a SyntaxError in the console)."""


def _strip(app, pagename, templatename, context, doctree):
    keep = []
    for js in context.get("script_files", []):
        body = getattr(js, "attributes", {}).get("body", "") or ""
        if "thebe" in str(js).lower() or "THEBE" in body:
            continue
        keep.append(js)
    context["script_files"] = keep


def setup(app):
    app.connect("html-page-context", _strip, priority=900)
    return {"parallel_read_safe": True}
'''


def fail(msg: str) -> "NoReturn":  # noqa: F821
    print(f"build_book: {msg}", file=sys.stderr)
    raise SystemExit(1)


def notebook_title(nb: Path) -> str:
    cells = json.loads(nb.read_text(encoding="utf-8"))["cells"]
    for c in cells:
        if c["cell_type"] == "markdown":
            for line in "".join(c["source"]).splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    return nb.stem


def write_sources(src: Path, nb_dir: Path, figures: Path, web_dist: Path | None) -> list[str]:
    """Stage the book's sources in ``src``; return the toc's chapter file stems."""
    if src.exists():
        shutil.rmtree(src)
    src.mkdir(parents=True)
    nbs = sorted(nb_dir.glob("[0-9]*.ipynb"))
    if not nbs:
        fail(f"no executed notebooks in {nb_dir}; run `make reproduce` first")
    for nb in nbs:
        data = json.loads(nb.read_text(encoding="utf-8"))
        if not any(c.get("outputs") for c in data["cells"] if c["cell_type"] == "code"):
            fail(f"{nb} has no outputs: the book needs executed notebooks (`make reproduce`)")
        data.get("metadata", {}).pop("widgets", None)   # the widget state needs the CDN manager
        (src / nb.name).write_text(json.dumps(data), encoding="utf-8")
    chapters = [nb.stem for nb in nbs]
    start = chapters[0] if chapters[0].startswith("00_") else None
    if start is None:
        lines = ["# Base-motion compensation of a pointing RRR arm", "",
                 "A reproduction of G. M. Maciel, *Compensação de Posicionamento Angular de um "
                 "Manipulador Robótico Sobre uma Base com Três Graus de Liberdade* (UFJF, 2016), "
                 "as executed notebooks.", "", "Chapters:", ""]
        lines += [f"1. [{notebook_title(nb_dir / (c + '.ipynb'))}]({c}.ipynb)" for c in chapters]
        lines += ["", "See also [the figures](figures.md)."]
        (src / "intro.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    # figures page: the index table and every figure
    (src / "figures").mkdir()
    figs = sorted(figures.glob("fig*.png"), key=lambda p: int(re.sub(r"\D", "", p.stem) or 0))
    for p in figs:
        shutil.copy2(p, src / "figures" / p.name)
    page = ["# Figures", ""]
    index = figures / "INDEX.md"
    if index.is_file():
        text = index.read_text(encoding="utf-8").split("\n", 1)[1]
        text = re.sub(r"\[(png|svg)\]\(fig\d+\.(png|svg)\)(, )?", "", text)
        text = re.sub(r"\[([^]]+\.ipynb)\]\(\.\./notebooks/([^)]+)\.ipynb\)", r"[\1](\2.ipynb)",
                      text)
        page += [text, ""]
    for p in figs:
        page += [f"## {p.stem}", "", f"![{p.stem}](figures/{p.name})", ""]
    (src / "figures.md").write_text("\n".join(page), encoding="utf-8")
    extra = ["figures"]
    if web_dist is not None:
        shutil.copytree(web_dist, src / "_extra_web")
        (src / "browser_prototype.md").write_text(
            "# The prototype in the browser\n\n"
            "The emulated prototype running the real firmware in the browser (`web/`):\n\n"
            '<p><a href="prototype.html">open prototype.html</a></p>\n', encoding="utf-8")
        extra.append("browser_prototype")
        if start is None:
            with open(src / "intro.md", "a", encoding="utf-8") as fh:
                fh.write("\nAnd [the prototype in the browser](browser_prototype.md).\n")
    toc = {"format": "jb-book", "root": start or "intro",
           "chapters": [{"file": c} for c in chapters if c != start] +
                       [{"file": e} for e in extra]}
    (src / "_ext").mkdir()
    (src / "_ext" / "offline_book.py").write_text(OFFLINE_EXT, encoding="utf-8")
    import yaml

    (src / "_toc.yml").write_text(yaml.safe_dump(toc, sort_keys=False), encoding="utf-8")
    config = {
        "title": "Maciel (2016) reproduced: pointing RRR arm on a moving base",
        "author": "thesis_lib contributors",
        "copyright": "2016 G. M. Maciel (thesis); reproduction: thesis_lib contributors",
        "only_build_toc_files": True,
        "execute": {"execute_notebooks": "off"},
        "html": {"use_repository_button": False, "use_issues_button": False,
                 "use_edit_page_button": False, "use_download_button": False},
        "launch_buttons": {"notebook_interface": "classic", "binderhub_url": "",
                           "jupyterhub_url": "", "thebe": False, "colab_url": ""},
        "sphinx": {"local_extensions": {"offline_book": "_ext"}, "config": {
            "html_context": {"default_mode": "light"},
            "mathjax_path": MATHJAX_URL,
            "mathjax3_config": None,
            # myst-nb marks sections tex2jax_ignore and the math "math": MathJax 2 must be
            # told (its v3 counterpart is myst-nb's processHtmlClass)
            "mathjax2_config": {"tex2jax": {"inlineMath": [["\\(", "\\)"]],
                                            "displayMath": [["\\[", "\\]"]],
                                            "processEscapes": True,
                                            "ignoreClass": "tex2jax_ignore|mathjax_ignore",
                                            "processClass": "tex2jax_process|mathjax_process|"
                                                            "math|output_area"},
                                "SVG": {"font": "TeX"}},
            "nb_ipywidgets_js": {},
            "html_extra_path": ["_extra_web"] if web_dist is not None else [],
            "suppress_warnings": ["mystnb.unknown_mime_type"],
        }},
    }
    (src / "_config.yml").write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    return chapters


def copy_mathjax(html: Path) -> None:
    if not (MATHJAX_SRC / "MathJax.js").is_file():
        fail(f"{MATHJAX_SRC}/MathJax.js missing: install Debian's libjs-mathjax "
             "(tools/ensure_system_deps.sh does)")
    dst = html / "_static" / "mathjax"
    if dst.exists():
        shutil.rmtree(dst)
    for part in MATHJAX_PARTS:
        s, d = MATHJAX_SRC / part, dst / part
        d.parent.mkdir(parents=True, exist_ok=True)
        if s.is_dir():
            shutil.copytree(s, d, symlinks=False)
        else:
            shutil.copy2(s, d)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--notebooks", type=Path, default=ROOT / "build" / "notebooks")
    ap.add_argument("--figures", type=Path, default=ROOT / "figures")
    ap.add_argument("--out", type=Path, default=ROOT / "build" / "book")
    ap.add_argument("--web-dist", type=Path, default=ROOT / "web" / "dist")
    args = ap.parse_args(argv)
    web = args.web_dist if (args.web_dist / "prototype.html").is_file() else None
    src = args.out / "src"
    write_sources(src, args.notebooks, args.figures, web)
    build = args.out / "_build"
    jb = Path(sys.executable).parent / "jupyter-book"
    r = subprocess.run([str(jb), "build", str(src), "--path-output",
                        str(args.out), "--builder", "html", "--keep-going"],
                       capture_output=True, text=True)
    log = args.out / "build.log"
    log.write_text(r.stdout + r.stderr, encoding="utf-8")
    html_built = build / "html"
    if r.returncode != 0 or not (html_built / "index.html").is_file():
        fail(f"jupyter-book failed (exit {r.returncode}); see {log}:\n{r.stderr[-2000:]}")
    html = args.out / "html"
    if html.exists():
        shutil.rmtree(html)
    shutil.move(str(html_built), str(html))
    copy_mathjax(html)
    print(f"build_book: {html / 'index.html'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
