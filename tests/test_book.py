"""The HTML book (``make book``) opened in Debian's headless Chromium, offline.

Executed notebooks: this test runs last (conftest orders it after the notebooks) and builds
the book from the notebooks **nbval executed in this same session** — one execution pass
feeds both (``make test``: all of them). Run without notebooks in the session it uses
``build/notebooks`` of ``make reproduce`` when that holds every notebook, else it executes
them here (nbclient, through tools/nbexec.py).

Every page of the book: it loads, every image has a non-zero natural size, every equation is
typeset by the local MathJax (each ``.math`` element holds a rendered SVG, no raw ``$$``, no
MathJax error), every request is ``file:`` or ``data:``, and the console shows no error and
no exception. A screenshot of the start page is saved as ``build/book-start.png``. Pages
copied in from ``web/dist`` (the prototype in the browser) must load without network too.
"""
from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from script_util import load_script
from thesis_lib.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.ipynb"))
SETTLE_JS = """(() => {
  if (document.querySelector('.math') === null) return true;
  if (!(window.MathJax && MathJax.isReady && MathJax.Hub && MathJax.Hub.queue)) return false;
  const q = MathJax.Hub.queue, msg = document.getElementById('MathJax_Message');
  return q.pending === 0 && !q.running && !(msg && msg.innerText.trim());
})()"""
PAGE_JS = """(() => ({
  href: location.href,
  title: document.title,
  images: Array.from(document.images).map(i => [i.currentSrc || i.src, i.complete,
                                                 i.naturalWidth, i.naturalHeight]),
  math: document.querySelectorAll('.math').length,
  unrendered: Array.from(document.querySelectorAll('.math')).filter(
      m => !m.querySelector('.MathJax_SVG, .MathJax_SVG_Display')).map(
      m => m.textContent.slice(0, 80)),
  errors: document.querySelectorAll('.MathJax_Error, [data-mjx-error], .merror').length,
  raw: document.body.innerText.includes('$$'),
  mathjax_error_text: document.body.innerText.includes('Math Processing Error'),
}))()"""


def _executed(dest: Path) -> tuple[list[Path], str]:
    from conftest import executed_notebooks

    dest.mkdir(parents=True, exist_ok=True)
    got = executed_notebooks(dest)
    if got:
        return got, "executed by nbval in this session"
    rep = ROOT / "build" / "notebooks"
    if all((rep / nb.name).is_file() and (rep / nb.name).stat().st_mtime >= nb.stat().st_mtime
           for nb in NOTEBOOKS):
        for nb in NOTEBOOKS:
            shutil.copy2(rep / nb.name, dest / nb.name)
        return sorted(dest.glob("*.ipynb")), "build/notebooks of `make reproduce`"
    import os

    import nbformat

    nbexec = load_script("tools/nbexec.py")

    saved = os.environ.pop("MPLBACKEND", None)      # inline figures, as `make reproduce`
    try:
        for nb in NOTEBOOKS:
            data = nbformat.read(str(nb), as_version=4)
            nbexec.execute_notebook(data, nb.parent, cell_timeout=600)
            nbformat.write(data, str(dest / nb.name))
    finally:
        if saved is not None:
            os.environ["MPLBACKEND"] = saved
    return sorted(dest.glob("*.ipynb")), "executed here (nbclient)"


@pytest.fixture(scope="module")
def book(tmp_path_factory):
    work = tmp_path_factory.mktemp("book")
    nbs, source = _executed(work / "notebooks")
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "build_book.py"), "--notebooks",
                        str(work / "notebooks"), "--out", str(work / "out")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    print(f"book built from notebooks {source}")
    return work / "out" / "html", nbs


def _has_figure(nbs: list[Path], page: str) -> bool:
    """True if the executed notebook behind ``page`` has an image output."""
    nb = json.loads(next(p for p in nbs if p.stem == page).read_text(encoding="utf-8"))
    return any(k.startswith("image/") for c in nb["cells"] for o in c.get("outputs", [])
               for k in o.get("data", {}))


@pytest.mark.slow
@pytest.mark.book
def test_book_opens_offline_in_chromium(book):
    from cdp import Browser

    html, nbs = book
    toc = (html.parent / "src" / "_toc.yml").read_text()
    chapters = re.findall(r"file: (\S+)", toc)
    root = re.search(r"root: (\S+)", toc).group(1)
    pages = [root] + chapters
    assert [p for p in pages if p[:2].isdigit()] == [nb.stem for nb in nbs]
    problems: list[str] = []
    with Browser() as b:
        # the start page: index.html forwards to the book's root page
        b.open((html / "index.html").as_uri())
        start = (html / f"{root}.html").as_uri()
        r = b.open(start, settle_js=SETTLE_JS)
        (ROOT / "build").mkdir(exist_ok=True)
        b.screenshot(ROOT / "build" / "book-start.png")
        visited, math = 0, {}
        for page in pages + ["genindex", "search"]:
            url = (html / f"{page}.html").as_uri()
            assert (html / f"{page}.html").is_file(), page
            r = b.open(url, settle_js=SETTLE_JS)
            info = b.evaluate(PAGE_JS)
            visited += 1
            math[page] = info["math"]
            away = [u for u in r["requests"] if not u.startswith(("file:", "data:"))]
            if away:
                problems.append(f"{page}: requests leave the machine: {away[:5]}")
            if r["console_errors"] or r["exceptions"]:
                problems.append(f"{page}: console errors {json.dumps(r['console_errors'])[:400]}"
                                f" exceptions {json.dumps(r['exceptions'])[:400]}")
            bad = [i for i in info["images"] if not (i[1] and i[2] > 0 and i[3] > 0)]
            if bad:
                problems.append(f"{page}: images without size: {bad[:5]}")
            if info["unrendered"] or info["errors"] or info["raw"] or info["mathjax_error_text"]:
                problems.append(f"{page}: math not typeset: {info['unrendered'][:3]}, "
                                f"errors {info['errors']}, raw $$ {info['raw']}")
            if page[:2].isdigit() and not info["images"] and _has_figure(nbs, page):
                problems.append(f"{page}: its executed notebook draws figures, the page shows "
                                f"none")
        # pages copied in from web/dist (the prototype in the browser, issue 14): they load and
        # stay offline (their own behaviour is tested by web/'s tests)
        for extra in sorted(set(p.stem for p in html.glob("*.html")) - set(pages)
                            - {"index", "genindex", "search"}):
            r = b.open((html / f"{extra}.html").as_uri())
            away = [u for u in r["requests"] if not u.startswith(("file:", "data:", "blob:"))]
            if away:
                problems.append(f"{extra}: requests leave the machine: {away[:5]}")
    assert not problems, "\n".join(problems)
    assert visited == len(pages) + 2
    # not vacuous: the notebooks' equations are there (and were all typeset, above)
    assert sum(v for k, v in math.items() if k[:2].isdigit()) > 20, math
    assert (ROOT / "build" / "book-start.png").stat().st_size > 10_000

