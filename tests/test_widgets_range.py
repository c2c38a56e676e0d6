"""Every notebook widget works over its whole range.

Generic: every ``make_widget`` / ``make_*_widget`` of ``thesis_lib/classroom/nbNN.py`` is built,
its controls are enumerated (a slider's two ends, a dropdown's every option, a checkbox's two
states, a text box's default and a few odd strings) and the widget's callback is called on the
combinations; any exception fails the test with the notebook, the builder and the arguments.
Combinations: all of them where there are at most :data:`MAX_COMBINATIONS`, else every value
of each control with the others at their defaults, plus the all-low and all-high corners.

Builders that take an argument get it from :data:`ARGUMENTS` (notebook 08's precomputed runs,
hand-made short ones here, shorter than the slider's end; notebook 07's emulated prototype, slow,
in its own test). A builder found here without a known argument fails the test, so a new
widget cannot be skipped silently.
"""
from __future__ import annotations

import importlib
import inspect
import itertools
import math
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from thesis_lib.paths import ROOT  # noqa: E402

MAX_COMBINATIONS = 64
SLOW_BUILDERS = {("10", "make_widget")}
"""Builders whose every call runs a whole BROAD trial (seconds each): marked slow."""


def _builders() -> list[tuple[str, str]]:
    out = []
    for path in sorted((ROOT / "thesis_lib" / "classroom").glob("nb[0-9][0-9].py")):
        mod = importlib.import_module(f"thesis_lib.classroom.{path.stem}")
        for name, obj in vars(mod).items():
            if (inspect.isfunction(obj) and obj.__module__ == mod.__name__
                    and re.fullmatch(r"make_(\w+_)?widget", name)):
                out.append((path.stem[2:], name))
    return out


def _nb08_runs() -> dict:
    """Short hand-made runs (4 s step, 6 s case II), so the slider's end (the longest run)
    lies past the end of the shorter one."""
    from thesis_lib.studies import onboard_pointing

    rng = np.random.default_rng(8)
    out = {}
    for name, motion, seconds in (("step", onboard_pointing.step_motion(), 4.0),
                                  ("case2", onboard_pointing.case2_motion(), 6.0)):
        for arch in ("onboard", "host"):
            t = np.arange(0.0, seconds, 0.01)
            z = np.zeros((len(t), 3))
            out[(name, arch)] = onboard_pointing.ArchRun(
                arch, motion, onboard_pointing.TARGET, t, np.radians(rng.random(len(t))), z, z, z)
    return out


ARGUMENTS = {("08", "make_widget"): lambda: (_nb08_runs(),)}
"""(notebook, builder) → arguments for builders that need them."""


def _values(w) -> list:
    """The values to try for one control."""
    import ipywidgets

    if isinstance(w, ipywidgets.FloatLogSlider):
        return [w.base ** w.min, w.base ** w.max]
    if isinstance(w, (ipywidgets.FloatSlider, ipywidgets.IntSlider, ipywidgets.FloatText,
                      ipywidgets.BoundedFloatText, ipywidgets.BoundedIntText)):
        return [w.min, w.max] if hasattr(w, "min") else [w.value]
    if isinstance(w, (ipywidgets.Checkbox, ipywidgets.ToggleButton)):
        return [False, True]
    if hasattr(w, "options") and hasattr(w, "index"):
        out = []
        for i in range(len(w.options)):
            w.index = i
            out.append(w.value)
        return out
    if isinstance(w, ipywidgets.Text):
        return [w.value, "", "zzzz", "eq 9.99", "γ", "  "]
    raise AssertionError(f"control {type(w).__name__} {getattr(w, 'description', '')!r}: "
                         "the range test does not know how to enumerate it")


def _combinations(controls: dict[str, list], defaults: dict) -> list[dict]:
    names = list(controls)
    n = math.prod(len(v) for v in controls.values())
    if n <= MAX_COMBINATIONS:
        return [dict(zip(names, combo)) for combo in itertools.product(*controls.values())]
    out = [{**defaults, name: v} for name in names for v in controls[name]]
    out.append({k: v[0] for k, v in controls.items()})
    out.append({k: v[-1] for k, v in controls.items()})
    return out


def _exercise(ui, label: str) -> int:
    """Call the callback of interactive ``ui`` on every combination; return how many."""
    widget = ui.widget
    controls = {w._kwarg: w for w in widget.kwargs_widgets}
    defaults = {k: w.get_interact_value() for k, w in controls.items()}
    values = {k: _values(w) for k, w in controls.items()}
    combos = _combinations(values, defaults)
    for kwargs in combos:
        try:
            widget.f(**kwargs)
        except Exception as exc:       # noqa: BLE001 - the point is to name any failure
            raise AssertionError(f"{label}: the callback raised {type(exc).__name__}: {exc} "
                                 f"with {kwargs}") from exc
        finally:
            plt.close("all")
    return len(combos)


def _params():
    out = []
    for nb, name in _builders():
        if (nb, name) == ("07", "make_widget"):
            continue        # needs the emulated prototype: test_nb07_widget_over_its_range
        marks = [pytest.mark.slow] if (nb, name) in SLOW_BUILDERS else []
        out.append(pytest.param(nb, name, marks=marks, id=f"nb{nb}.{name}"))
    return out


@pytest.mark.parametrize("nb,name", _params())
def test_widget_over_its_range(nb: str, name: str) -> None:
    mod = importlib.import_module(f"thesis_lib.classroom.nb{nb}")
    builder = getattr(mod, name)
    needs = [p for p in inspect.signature(builder).parameters.values()
             if p.default is inspect.Parameter.empty]
    if needs:
        assert (nb, name) in ARGUMENTS, (f"nb{nb}.{name} needs {[p.name for p in needs]}: add "
                                         "them to tests/test_widgets_range.py ARGUMENTS")
    ui = builder(*ARGUMENTS[(nb, name)]()) if needs else builder()
    assert _exercise(ui, f"notebook {nb} {name}") >= 2


def test_every_builder_is_covered() -> None:
    found = set(_builders())
    assert ("10", "make_filter_widget") in found and ("00", "make_widget") in found
    tested = {(p.values[0], p.values[1]) for p in _params()} | {("07", "make_widget")}
    assert found == tested


@pytest.mark.slow
def test_nb07_widget_over_its_range() -> None:
    """Notebook 07's widget on the emulated prototype, then once more after the prototype was
    closed (as the notebook's last cell does): it says so instead of raising."""
    from thesis_lib.classroom import nb07
    from thesis_lib.devices.prototype import Prototype

    proto = Prototype.open(port="emulated", lockstep=True, seed=7)
    try:
        ui = nb07.make_widget(proto)
        assert _exercise(ui, "notebook 07 make_widget") >= 2
    finally:
        proto.close()
    out = ui.widget.f(roll_deg=10.0, pitch_deg=0.0, yaw_deg=0.0)
    assert "closed" in str(out).lower()
