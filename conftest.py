"""Shared pytest configuration.

A plain ``pytest`` runs the fast tests; ``pytest --slow`` (what ``make test`` runs) adds the
tests marked ``slow``. Slow tests are *deselected*, never skipped, so a CI run reports no skips.

Tests marked ``hardware`` are the acceptance suite of a real board (``tests/test_hardware.py``):
``pytest -m hardware --port /dev/ttyACM0`` runs them on the board on that port; without
``--port`` they run (with ``--slow``, as in ``make test``) on the emulated UNO, flashed through
its optiboot bootloader with ``make upload`` first. Nothing needs real hardware unless
``--port`` names it.

Tests marked ``thesis_text`` compare the package with the thesis text itself
(``../shared/seed/``, not redistributed with the repository). Where it is absent (a fresh
clone) they are deselected too, and the run ends with one line saying so.
"""
from __future__ import annotations

import os

import pytest
from hypothesis import settings

os.environ.setdefault("MPLBACKEND", "Agg")

# Property tests: no per-example deadline (a loaded 2-core CI machine is slow) and a
# derandomised search, so a CI run is repeatable; HYPOTHESIS_PROFILE=dev explores at random.
settings.register_profile("ci", deadline=None, derandomize=True, print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--slow", action="store_true", default=False,
                     help="also run tests marked slow (end-to-end)")
    parser.addoption("--port", default=None,
                     help="serial port of a real board for the tests marked hardware "
                          "(default: the emulated UNO, flashed through optiboot)")
    parser.addoption("--client", action="store_true", default=False,
                     help="also run the tests marked client (every notebook run again in "
                          "JupyterLab in chromium: tens of minutes on a loaded 2-core machine)")


_THESIS_TEXT_DESELECTED: list[str] = []
_CLIENT_DESELECTED: list[str] = []
_EXECUTED: dict[str, object] = {}
"""Notebooks nbval executed in this session (path -> notebook, outputs filled in)."""


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    from thesis_lib.paths import THESIS_TEXT

    slow = config.getoption("--slow")
    port = config.getoption("--port")
    have_text = THESIS_TEXT.is_file()
    keep, drop = [], []
    for item in items:
        if item.get_closest_marker("thesis_text") and not have_text:
            _THESIS_TEXT_DESELECTED.append(item.nodeid)
            drop.append(item)
        elif item.get_closest_marker("hardware") and not (slow or port):
            drop.append(item)
        elif item.get_closest_marker("client") and not config.getoption("--client"):
            _CLIENT_DESELECTED.append(item.nodeid)
            drop.append(item)
        elif item.get_closest_marker("slow") and not slow:
            drop.append(item)
        else:
            keep.append(item)
    if drop:
        config.hook.pytest_deselected(items=drop)
    # the book test reads the notebooks nbval executed in this session: it runs last
    keep.sort(key=lambda it: bool(it.get_closest_marker("book")))
    items[:] = keep


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item: pytest.Item):
    """nbval starts a notebook's kernel here: without MPLBACKEND (as `make reproduce` runs
    them), so figures are inline outputs that the book test can show."""
    saved = os.environ.pop("MPLBACKEND", None) if hasattr(item.parent, "nb") else None
    try:
        yield
    finally:
        if saved is not None:
            os.environ["MPLBACKEND"] = saved


def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo) -> None:
    """Keep what nbval executed (one execution pass feeds both nbval and the book test)."""
    nb = getattr(item.parent, "nb", None)
    outs = getattr(item, "test_outputs", None)
    if call.when == "call" and nb is not None and outs is not None:
        import nbformat

        _EXECUTED[str(item.parent.path)] = nb
        item.cell.outputs = [nbformat.from_dict(o) for o in outs]   # after nbval compared
        item.cell.execution_count = item.cell_num + 1


def executed_notebooks(dest) -> list:
    """Write the notebooks nbval executed in this session (with their outputs) to ``dest``;
    return the paths written (empty if nbval ran no notebook)."""
    from pathlib import Path

    import nbformat

    out = []
    for path, nb in sorted(_EXECUTED.items()):
        p = Path(dest) / Path(path).name
        nbformat.write(nb, str(p))
        out.append(p)
    return out


def pytest_terminal_summary(terminalreporter, exitstatus: int, config: pytest.Config) -> None:
    if _CLIENT_DESELECTED:
        terminalreporter.write_line(
            f"real-client tests deselected: {len(_CLIENT_DESELECTED)} notebooks in JupyterLab "
            "in chromium (tests/test_jupyterlab.py); run them with --slow --client")
    if _THESIS_TEXT_DESELECTED:
        from thesis_lib.paths import THESIS_TEXT

        terminalreporter.write_line(
            f"thesis-text tests deselected: {len(_THESIS_TEXT_DESELECTED)} tests compare with "
            f"the thesis text {THESIS_TEXT}, which is not here (../shared is not part of the "
            "repository)")


@pytest.fixture(scope="session")
def hostcheck():
    """``firmware/build/host/hostcheck``, built once per run: the firmware's modules compiled
    for the host (``firmware/host/hostcheck.cpp``), which tests feed shared vectors."""
    import subprocess

    from thesis_lib.paths import FIRMWARE

    subprocess.run(["make", "-s", "-C", str(FIRMWARE), "build/host/hostcheck"], check=True,
                   capture_output=True, timeout=300)
    return FIRMWARE / "build" / "host" / "hostcheck"
