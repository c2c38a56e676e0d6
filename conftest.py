"""Shared pytest configuration.

A plain ``pytest`` runs the fast tests; ``pytest --slow`` (what ``make test`` runs) adds the
tests marked ``slow``. Slow tests are *deselected*, never skipped, so a CI run reports no skips.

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


_THESIS_TEXT_DESELECTED: list[str] = []


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    from thesis_lib.paths import THESIS_TEXT

    slow = config.getoption("--slow")
    have_text = THESIS_TEXT.is_file()
    keep, drop = [], []
    for item in items:
        if item.get_closest_marker("thesis_text") and not have_text:
            _THESIS_TEXT_DESELECTED.append(item.nodeid)
            drop.append(item)
        elif item.get_closest_marker("slow") and not slow:
            drop.append(item)
        else:
            keep.append(item)
    if drop:
        config.hook.pytest_deselected(items=drop)
        items[:] = keep


def pytest_terminal_summary(terminalreporter, exitstatus: int, config: pytest.Config) -> None:
    if _THESIS_TEXT_DESELECTED:
        from thesis_lib.paths import THESIS_TEXT

        terminalreporter.write_line(
            f"thesis-text tests deselected: {len(_THESIS_TEXT_DESELECTED)} tests read the "
            f"thesis text {THESIS_TEXT} (../shared, not in the repository), which is absent")
