"""Every notebook in a real client: JupyterLab (the pinned ``jupyterlab``) in Debian's headless
``chromium``, driven over the DevTools protocol (``tests/cdp.py``).

For each notebook (a copy in a temporary folder, so JupyterLab's autosave never writes outputs
into the repository): open it, *Run All*, wait until every code cell has run, then play its
widgets the way a student does (each slider to its last position with the keyboard, each
dropdown to its last option, with a change event) and wait again; fail on any traceback or
"Error displaying widget" on the page, naming the notebook and the cell. The server listens on
127.0.0.1 only, with a random token. It executes every notebook once more: 27 min for the
eleven on a 2-core machine shared with other jobs (JupyterLab itself took a minute to load), so
it is marked ``client`` as well as ``slow`` and runs only with ``pytest --slow --client``.
"""
from __future__ import annotations

import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from thesis_lib.paths import ROOT

import cdp  # noqa: E402  (tests/cdp.py)

pytestmark = [pytest.mark.slow, pytest.mark.client]

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.ipynb"))
RUN_TIMEOUT_S = 420.0
"""Per notebook: the slowest default runs take about a minute on two free cores."""

CELLS_JS = """(() => {
  const nb = window.jupyterapp && window.jupyterapp.shell.currentWidget;
  if (!nb || !nb.content || !nb.sessionContext || !nb.sessionContext.session) return null;
  const cells = nb.content.widgets.filter(c => c.model.type === 'code');
  const status = nb.sessionContext.session.kernel ? nb.sessionContext.session.kernel.status : 'none';
  return {status: status, total: cells.length,
          pending: cells.filter(c => c.model.executionCount === null || c.model.executionState === 'running' || (c.promptNode !== null && c.promptNode.textContent.includes('*'))).length};
})()"""

ERRORS_JS = """(() => {
  const out = [];
  const nb = window.jupyterapp.shell.currentWidget;
  nb.content.widgets.forEach((cell, i) => {
    const text = cell.node.innerText || '';
    for (const marker of ['Traceback (most recent call last)', 'Error displaying widget']) {
      if (text.includes(marker)) out.push({cell: i, marker: marker,
                                           text: text.slice(Math.max(0, text.indexOf(marker) - 400), text.indexOf(marker) + 600)});
    }
    if (cell.model.type === 'code') {
      const outputs = cell.model.outputs.toJSON();
      outputs.filter(o => o.output_type === 'error').forEach(o => out.push(
        {cell: i, marker: 'error output', text: o.ename + ': ' + o.evalue}));
    }
  });
  return out;
})()"""

PLAY_JS = """(() => {
  let n = 0;
  document.querySelectorAll('.jp-Notebook select').forEach(sel => {
    if (sel.options.length > 1) {
      sel.selectedIndex = sel.options.length - 1;
      sel.dispatchEvent(new Event('change', {bubbles: true})); n++;
    }
  });
  return n;
})()"""

SLIDER_HANDLES_JS = """(() => Array.from(document.querySelectorAll('.jp-Notebook .noUi-handle')).length)()"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab server on a copy of the notebooks; yields ``(base_url, token, folder)``."""
    if shutil.which("chromium") is None and not Path(cdp.CHROMIUM).exists():
        pytest.fail("chromium is missing: `apt-get install -y chromium` (tools/ensure_system_deps.sh)")
    folder = tmp_path_factory.mktemp("lab")
    for nb in NOTEBOOKS:
        shutil.copy(nb, folder / nb.name)
    port, token = _free_port(), secrets.token_hex(16)
    home = tmp_path_factory.mktemp("labhome")
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
               HOME=str(home), JUPYTER_CONFIG_DIR=str(home / "config"),
               JUPYTER_RUNTIME_DIR=str(home / "runtime"), MPLBACKEND="module://matplotlib_inline.backend_inline")
    log = open(home / "lab.log", "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", "--ip=127.0.0.1", f"--port={port}",
         f"--ServerApp.token={token}", f"--ServerApp.root_dir={folder}",
         "--LabApp.expose_app_in_browser=True", "--allow-root", "--LabApp.extension_manager=readonly",
         "--LabApp.news_url=", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"],
        cwd=folder, env=env, stdout=log, stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    end = time.monotonic() + 90
    while True:
        try:
            urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=2).read()
            break
        except OSError:
            if proc.poll() is not None or time.monotonic() > end:
                log.close()
                proc.kill()
                pytest.fail("jupyter lab did not start:\n" + (home / "lab.log").read_text()[-3000:])
            time.sleep(0.5)
    yield base, token, folder
    proc.terminate()
    try:
        proc.wait(20)
    except subprocess.TimeoutExpired:
        proc.kill()
    log.close()


LAB_READY_JS = """(async () => {
  if (!window.jupyterapp) return false;
  await window.jupyterapp.restored;
  return window.jupyterapp.commands.hasCommand('docmanager:open');
})()"""
OPEN_JS = """(async () => {
  const app = window.jupyterapp;
  const w = await app.commands.execute('docmanager:open', {path: %s, factory: 'Notebook'});
  await w.context.ready;
  await w.sessionContext.ready;
  app.shell.activateById(w.id);
  return w.context.path;
})()"""
CLOSE_JS = """(async () => {
  const w = window.jupyterapp.shell.currentWidget;
  if (w && w.sessionContext) { await w.sessionContext.shutdown(); }
  if (w) { w.context.model.dirty = false; w.dispose(); }
  return true;
})()"""


@pytest.fixture(scope="module")
def page(lab):
    """One chromium with JupyterLab loaded once (loading it takes most of a minute on a busy
    machine); each test opens its notebook in it."""
    base, token, _ = lab
    with cdp.Browser(timeout=180.0) as browser:
        browser.call("Page.navigate", session=True, url=f"{base}/lab?token={token}")
        end = time.monotonic() + 240
        while True:
            try:
                if browser.evaluate(LAB_READY_JS):
                    break
            except RuntimeError:
                pass                  # the page is still loading
            if time.monotonic() > end:
                pytest.fail("JupyterLab did not load in chromium within 240 s")
            time.sleep(1.0)
        yield browser


def _wait_run(browser, name: str, timeout: float) -> dict:
    end = time.monotonic() + timeout
    state = None
    while time.monotonic() < end:
        state = browser.evaluate(CELLS_JS)
        if state and state["total"] and state["pending"] == 0 and state["status"] == "idle":
            return state
        time.sleep(1.0)
    raise AssertionError(f"{name}: not finished within {timeout:.0f} s (last state {state})")


def _errors(browser, name: str, when: str) -> None:
    errors = browser.evaluate(ERRORS_JS)
    assert not errors, f"{name} {when}: " + json.dumps(errors, ensure_ascii=False)[:4000]


def _play_sliders(browser, name: str) -> int:
    """Focus every slider handle and press End (its maximum), then Home (its minimum); after
    each, wait for the kernel and look for a traceback (the next move would clear it)."""
    n = browser.evaluate(SLIDER_HANDLES_JS) or 0
    for i in range(n):
        for key, code in (("End", 35), ("Home", 36)):
            browser.evaluate(f"document.querySelectorAll('.jp-Notebook .noUi-handle')[{i}].focus()")
            for kind in ("keyDown", "keyUp"):
                browser.call("Input.dispatchKeyEvent", session=True, type=kind, key=key, code=key,
                             windowsVirtualKeyCode=code)
            time.sleep(1.0)
            _wait_run(browser, name, RUN_TIMEOUT_S)
            _errors(browser, name, f"after slider {i} to its {key}")
    return n


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_in_jupyterlab(page, nb: Path) -> None:
    browser = page
    assert browser.evaluate(OPEN_JS % json.dumps(nb.name)) == nb.name
    try:
        # not awaited: the command's promise settles only when every cell has run
        browser.evaluate("void window.jupyterapp.commands.execute('notebook:run-all-cells'), true")
        time.sleep(2.0)
        state = _wait_run(browser, nb.name, RUN_TIMEOUT_S)
        assert state["total"] > 0
        _errors(browser, nb.name, "after Run All")
        if browser.evaluate(PLAY_JS):
            time.sleep(1.0)
            _wait_run(browser, nb.name, RUN_TIMEOUT_S)
            _errors(browser, nb.name, "after every dropdown to its last option")
        _play_sliders(browser, nb.name)
    finally:
        browser.evaluate(CLOSE_JS)
