"""Shared machinery of the notebooks' exercises and widgets.

Conventions (every ``thesis_lib/classroom/nbNN.py`` and every notebook follow them)
----------------------------------------------------------------------------------
**Exercises.** An exercise cell (tagged ``exercise``) leaves the student's answer as
``answer = ...`` (Python's ``Ellipsis``) and ends with a check, e.g.::

    answer = ...          # your number here (degrees)
    nb01.check_gimbal_roll(answer)

Its worked solution follows in a cell tagged ``solution`` (source collapsed: cell metadata
``"jupyter": {"source_hidden": true}``). ``make student`` writes copies without the solution
cells, which must still run top to bottom, so:

* a check called with an unanswered exercise (``...`` anywhere in the answer) prints a hint
  and returns a falsy :class:`CheckResult`; it never raises;
* a check whose answer is a function the student wrote calls it inside a guard
  (:func:`call_student`): an exception raised by the student's code is reported
  ("✘ not yet: … because your function raised …"), not propagated, and a function still
  returning the template's ``...`` counts as unanswered;
* later cells never use names that only an exercise or a solution defines.

A check prints ``✔ right: …`` or ``✘ not yet: … because …`` (and, if given, a hint) and
returns a :class:`CheckResult` (truthy if right), so tests can call it too.

**Widgets.** A notebook's widget is ``ui = nbNN.make_widget()`` (or a named builder), in a
cell whose first line is ``# NBVAL_IGNORE_OUTPUT``. The builder returns what
``ipywidgets.interact(view, **controls)`` returns: the view function with ``.widget``, the
``interactive`` box whose ``children`` are the controls and whose ``result`` is the view's
return value. The view draws, and returns the numbers it shows as a :class:`Readout`
computed by a plain function of the same module (no widget, no figure), which the tests call
directly; the widget tests set ``ui.widget.children[i].value`` headless and read
``ui.widget.result``.
"""
from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["RIGHT", "NOT_YET", "CheckResult", "Readout", "is_unanswered", "check", "right",
           "not_yet", "unanswered", "check_number", "call_student", "build_interact",
           "close_figure"]

RIGHT = "✔ right"
NOT_YET = "✘ not yet"


@dataclass(frozen=True)
class CheckResult:
    """Outcome of a ``check_…`` call: truthy if right.

    Attributes
    ----------
    ok : bool
        The answer is right.
    answered : bool
        ``False`` if the exercise was left as ``...`` (then ``ok`` is ``False``).
    message : str
        What was printed.
    """

    ok: bool
    answered: bool
    message: str

    def __bool__(self) -> bool:
        return self.ok

    def __repr__(self) -> str:
        state = "right" if self.ok else ("unanswered" if not self.answered else "not yet")
        return f"<check: {state}>"

    def _ipython_display_(self) -> None:
        """Nothing: the message is already printed (no echo as a cell's last value)."""


class Readout(dict):
    """The numbers a widget view shows: a ``dict`` that prints as aligned ``name = value`` lines."""

    def __repr__(self) -> str:
        if not self:
            return "Readout()"
        width = max(len(str(k)) for k in self)
        lines = []
        for k, v in self.items():
            if isinstance(v, float):
                text = f"{v:.6g}"
            elif isinstance(v, np.ndarray):
                text = np.array2string(v, precision=4, suppress_small=True)
            else:
                text = str(v)
            lines.append(f"{str(k).ljust(width)} = {text}")
        return "\n".join(lines)

    def _repr_pretty_(self, p: Any, cycle: bool) -> None:  # IPython display
        p.text(repr(self))


def is_unanswered(answer: Any) -> bool:
    """``True`` if ``answer`` is ``...`` or contains ``...`` (in a tuple, list, dict or array)."""
    if answer is Ellipsis:
        return True
    if isinstance(answer, dict):
        return any(is_unanswered(v) for v in answer.values())
    if isinstance(answer, (tuple, list)):
        return any(is_unanswered(v) for v in answer)
    if isinstance(answer, np.ndarray) and answer.dtype == object:
        return any(is_unanswered(v) for v in answer.ravel())
    return False


def _emit(result: CheckResult) -> CheckResult:
    print(result.message)
    return result


def right(what: str) -> CheckResult:
    """Print and return ``✔ right: what``."""
    return _emit(CheckResult(True, True, f"{RIGHT}: {what}"))


def not_yet(what: str, because: str, hint: str | None = None) -> CheckResult:
    """Print and return ``✘ not yet: what because because`` (and the hint on its own line)."""
    msg = f"{NOT_YET}: {what} because {because}"
    if hint:
        msg += f"\n  hint: {hint}"
    return _emit(CheckResult(False, True, msg))


def unanswered(hint: str) -> CheckResult:
    """Print the hint of an exercise left as ``...``; return a falsy result, never raise."""
    return _emit(CheckResult(False, False, f"… not answered yet (replace the ... ). hint: {hint}"))


def check(hint: str) -> Callable[[Callable[..., CheckResult]], Callable[..., CheckResult]]:
    """Decorator of a ``check_…(answer)``: an unanswered answer prints ``hint`` and returns.

    The decorated function only sees answered exercises; it returns :func:`right` or
    :func:`not_yet`. A non-``CheckResult`` return is a bug of the check, and raises.
    """
    def deco(fn: Callable[..., CheckResult]) -> Callable[..., CheckResult]:
        @functools.wraps(fn)
        def wrapper(answer: Any, *args: Any, **kwargs: Any) -> CheckResult:
            if is_unanswered(answer):
                return unanswered(hint)
            out = fn(answer, *args, **kwargs)
            if not isinstance(out, CheckResult):
                raise TypeError(f"{fn.__qualname__} returned {type(out).__name__}, "
                                "not a CheckResult (use core.right / core.not_yet)")
            return out
        wrapper.hint = hint
        return wrapper
    return deco


def check_number(answer: Any, expected: float, tol: float, what: str, why: str,
                 unit: str = "", hint: str | None = None) -> CheckResult:
    """Compare a numeric answer with ``expected`` within ``tol`` (absolute).

    ``why`` explains the right value (printed when the answer is wrong). A non-numeric answer
    is "not yet" (named), never an exception.
    """
    try:
        value = float(answer)
    except (TypeError, ValueError):
        return not_yet(what, f"{answer!r} is not a number", hint)
    if not math.isfinite(value):
        return not_yet(what, f"{value} is not a finite number", hint)
    if abs(value - expected) <= tol:
        return right(f"{what} = {value:g}{unit}")
    return not_yet(f"{what} = {value:g}{unit}",
                   f"it is {expected:.4g}{unit} (±{tol:g}): {why}", hint)


def call_student(fn: Any, *args: Any, **kwargs: Any) -> tuple[bool, Any]:
    """Call a student's function; ``(True, value)`` or ``(False, "raised X: msg")``.

    Never raises (the student copy must run top to bottom).
    """
    if not callable(fn):
        return False, f"{fn!r} is not a function"
    try:
        return True, fn(*args, **kwargs)
    except Exception as err:  # noqa: BLE001 — a student's bug is reported, not propagated
        return False, f"your function raised {type(err).__name__}: {err}"


def build_interact(view: Callable[..., Any], **controls: Any) -> Any:
    """``ipywidgets.interact(view, **controls)`` on a fresh wrapper of ``view``.

    ``interact`` attaches ``.widget`` to the function it is given; wrapping first means two
    widgets built from the same view do not overwrite each other's ``.widget``.
    """
    from ipywidgets import interact

    @functools.wraps(view)
    def bound(**kwargs: Any) -> Any:
        return view(**kwargs)

    return interact(bound, **controls)


def degree_slider(name: str, value: float, limit: float) -> Any:
    """A ``FloatSlider`` over ±``limit`` degrees in 1° steps, applied on release.

    Parameters
    ----------
    name : str
        The label; `` (°)`` is appended.
    value, limit : float
        Start value and symmetric range, degrees.
    """
    from ipywidgets import FloatSlider

    return FloatSlider(value=value, min=-limit, max=limit, step=1.0,
                       description=f"{name} (°)", continuous_update=False)


def close_figure(fig: Any) -> None:
    """Show ``fig`` inline in a notebook; close it elsewhere (tests, scripts: no figure leak)."""
    import sys

    import matplotlib.pyplot as plt

    backend = plt.get_backend().lower()
    if "ipykernel" in sys.modules and "inline" in backend:
        return  # the inline backend (and interact's output area) shows and closes it
    plt.close(fig)


def angles_text(values: Iterable[float], unit: str = "°") -> str:
    """``(a, b, c)`` formatted with two decimals and a unit, for readouts."""
    return "(" + ", ".join(f"{v:.2f}{unit}" for v in values) + ")"
