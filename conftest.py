"""Shared pytest configuration.

A plain ``pytest`` runs the fast tests; ``pytest --slow`` (what ``make test`` runs) adds the
tests marked ``slow``. Slow tests are *deselected*, never skipped, so a CI run reports no skips.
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


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--slow"):
        return
    keep, drop = [], []
    for item in items:
        (drop if item.get_closest_marker("slow") else keep).append(item)
    if drop:
        config.hook.pytest_deselected(items=drop)
        items[:] = keep
