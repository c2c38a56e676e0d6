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

**Feedback that teaches without telling.** A wrong answer hears *what* is wrong — the sign, a
unit slip (radians for degrees: the answer matches after a conversion), the order of
magnitude, which equation or which variable (:func:`diagnose_number`, :func:`diagnose_vector`,
known mistakes named by the check) — and never the expected value, nor anything it is read
from (a difference to it, the solution's code). Its hints escalate: the *k*-th wrong try of
an exercise adds hint *k* (:func:`check`, per-exercise counter :data:`TRIES`). The worked
solution lives only in the solution cell; an explanation with numbers is printed only once
the answer is right. Any equivalent form within the stated tolerance is right (``131 * 57.3``
for ``131 * 180 / π``; angles modulo 360° where that is their meaning).

**Function exercises** are checked on fresh random inputs against a reference computed inside
the check (never a public name of the module: a student cannot import it), and a function
that is, wraps or calls the library's own implementation is not accepted
(:func:`student_function`, :func:`library_use`).

**Form.** One exercise is one code cell tagged ``exercise`` with ``"exercise": "nbNN-name"``
and ``"points": n`` in its metadata; it assigns ``answer = ...`` (or defines the function the
text names) and ends with its check call; the next cell, tagged ``solution``, is the worked
solution. ``tests/test_notebook_rules.py`` enforces it, and
the grader ``tools/grade.py`` (``make grade``) grades any notebook written so.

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

import contextlib
import functools
import io
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["RIGHT", "NOT_YET", "CheckResult", "Readout", "is_unanswered", "check", "right",
           "not_yet", "unanswered", "check_number", "check_numbers", "diagnose_number",
           "diagnose_vector", "angle_diff", "call_student", "call_written", "student_function", "library_use",
           "recording", "genuine_check", "grade_line", "TRIES", "UNIT_SLIPS", "build_interact", "close_figure"]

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


_DEPTH = [0]
"""How many decorated checks are running: inside one, results are printed by the decorator."""

TRIES: dict[str, int] = {}
"""Wrong tries so far, by exercise (the check's ``module.name``); a fresh kernel starts at 0."""

_RECORDERS: list[list] = []
"""Open recorders of :func:`recording` (the grader's): each decorated check appends to them."""


def _emit(result: CheckResult) -> CheckResult:
    if _DEPTH[0] == 0 and not _QUIET[0]:
        print(result.message)
    return result


def right(what: str) -> CheckResult:
    """Print and return ``✔ right: what``."""
    return _emit(CheckResult(True, True, f"{RIGHT}: {what}"))


def not_yet(what: str, because: str, hint: str | None = None) -> CheckResult:
    """Print and return ``✘ not yet: what because because`` (and the hint on its own line).

    ``because`` says what is wrong (a sign, a unit, a size, an equation), never the expected
    value: the worked solution lives in the solution cell only.
    """
    msg = f"{NOT_YET}: {what} because {because}"
    if hint:
        msg += f"\n  hint: {hint}"
    return _emit(CheckResult(False, True, msg))


def unanswered(hint: str) -> CheckResult:
    """Print the hint of an exercise left as ``...``; return a falsy result, never raise."""
    return _emit(CheckResult(False, False, f"… not answered yet (replace the ... ). hint: {hint}"))


class recording:
    """Context manager: collect ``(check, result)`` of every decorated check called inside.

    The grader (``tools/grade.py``) uses it, quiet (nothing printed, no try counted), to read
    the result of the real check rather than a printed line a submission could imitate.
    """

    def __init__(self, quiet: bool = False) -> None:
        self.quiet = quiet

    def __enter__(self) -> list:
        self.calls: list = []
        _RECORDERS.append(self.calls)
        if self.quiet:
            _QUIET[0] += 1
        return self.calls

    def __exit__(self, *exc: Any) -> None:
        _RECORDERS.remove(self.calls)
        if self.quiet:
            _QUIET[0] -= 1


_QUIET = [0]
"""Inside a quiet :class:`recording`: checks neither print nor count tries."""


def genuine_check(fn: Any, name: str) -> bool:
    """``fn`` is the decorated check ``name`` (``"thesis_lib.classroom.nb04.check_ax"``) of
    this package: made by :func:`check` here, wrapping a function written in the classroom
    package's own files (not a look-alike defined in a notebook)."""
    import os

    inner = getattr(fn, "__wrapped__", None)
    code = getattr(inner, "__code__", None)
    return (getattr(fn, "__code__", None) is _WRAPPER_CODE and code is not None
            and os.path.dirname(os.path.abspath(code.co_filename)) == _CLASSROOM_DIR
            and getattr(fn, "exercise_key", None) == name)


def grade_line(exercise: str, token: str, calls: list, names: Iterable[str]) -> str:
    """The grader's line for one exercise: ``GRADE {json}``, ``ok`` if a genuine check of
    ``names`` ran inside the recording and found the answer right."""
    import json

    names = list(names)
    ran = [(fn, res) for fn, res in calls if any(genuine_check(fn, n) for n in names)]
    return "GRADE " + json.dumps({"exercise": exercise, "token": token,
                                  "ran": len(ran), "ok": bool(ran) and all(r.ok for _, r in ran),
                                  "answered": any(r.answered for _, r in ran)})


def check(hint: str, *more_hints: str) -> Callable[[Callable[..., CheckResult]],
                                                     Callable[..., CheckResult]]:
    """Decorator of a ``check_…(answer)``: unanswered prints ``hint``; hints escalate per try.

    Parameters
    ----------
    hint : str
        The first hint: printed when the exercise is unanswered, and after the first wrong try.
    *more_hints : str
        Stronger hints, one more after each further wrong try (the last one then repeats).
        None of them gives the value or the solution's code.

    The decorated function only sees answered exercises; it returns :func:`right` or
    :func:`not_yet` (whose ``because`` names what is wrong). A non-``CheckResult`` return
    is a bug of the check, and raises. The decorator counts the wrong tries of its exercise
    (:data:`TRIES`) and adds hint *k* of *n* to the *k*-th wrong try.
    """
    hints = (hint, *more_hints)

    def deco(fn: Callable[..., CheckResult]) -> Callable[..., CheckResult]:
        key = f"{fn.__module__}.{fn.__qualname__}"

        @functools.wraps(fn)
        def wrapper(answer: Any, *args: Any, **kwargs: Any) -> CheckResult:
            said = io.StringIO()
            if is_unanswered(answer):
                out = CheckResult(False, False, f"… not answered yet (replace the ... ). "
                                                f"hint: {hints[0]}")
            else:
                _DEPTH[0] += 1
                said = io.StringIO()      # what the check prints goes after its verdict
                try:
                    with contextlib.redirect_stdout(said):
                        out = fn(answer, *args, **kwargs)
                finally:
                    _DEPTH[0] -= 1
                if not isinstance(out, CheckResult):
                    raise TypeError(f"{fn.__qualname__} returned {type(out).__name__}, "
                                    "not a CheckResult (use core.right / core.not_yet)")
                if out.answered and not out.ok and not _QUIET[0]:
                    TRIES[key] = n = TRIES.get(key, 0) + 1
                    k = min(n, len(hints))
                    out = CheckResult(False, True, f"{out.message}\n  try {n}; hint {k}/"
                                                   f"{len(hints)}: {hints[k - 1]}")
            for calls in _RECORDERS:
                calls.append((wrapper, out))
            _emit(out)
            if is_unanswered(answer) is False and said.getvalue() and not _QUIET[0]:
                print(said.getvalue(), end="")
            return out
        wrapper.hint = hints[0]
        wrapper.hints = hints
        wrapper.exercise_key = key
        return wrapper
    return deco


def _wrapper_code() -> Any:
    @check("")
    def probe(answer: Any) -> CheckResult:
        return right("")
    return probe.__code__


_WRAPPER_CODE = _wrapper_code()
_CLASSROOM_DIR = __import__("os").path.dirname(__import__("os").path.abspath(__file__))


#: Unit slips a number answer is tested for: (name of the slip, factor, fix).
UNIT_SLIPS: tuple[tuple[str, float, str], ...] = (
    ("radians where degrees are asked", 180.0 / math.pi, "convert radians to degrees"),
    ("degrees where radians are asked", math.pi / 180.0, "convert degrees to radians"),
)


def _close(a: float, b: float, tol: float, period: float | None) -> bool:
    d = a - b
    if period:
        d = math.remainder(d, period)
    return abs(d) <= tol


def diagnose_number(value: float, expected: float, tol: float, *, unit: str = "",
                    period: float | None = None,
                    slips: Iterable[tuple[str, float, str]] = UNIT_SLIPS,
                    mistakes: Iterable[tuple[float, str]] = ()) -> str:
    """What is wrong with ``value`` (not within ``tol`` of ``expected``), without the value.

    Tested in this order: a known mistake (``(wrong value, what it means)`` pairs), the sign,
    a unit slip (``value × factor`` would be right), a power of ten, close but outside the
    tolerance, and else the size of the miss as a ratio class (no direction: no bisection).
    """
    for wrong, meaning in mistakes:      # the tolerance scaled to the mistake's size
        scaled = tol * abs(wrong) / abs(expected) if expected != 0 else tol
        if _close(value, wrong, max(scaled, 1e-12 * abs(wrong)), period):
            return meaning
    if expected != 0 and _close(-value, expected, tol, period):
        return "the size is right but the sign is wrong"
    for name, factor, fix in slips:
        for sign, extra in ((1.0, ""), (-1.0, ", and the sign is wrong too")):
            if _close(sign * value * factor, expected, tol, period):
                return f"it looks like {name} ({fix}){extra}"
    if value != 0 and expected != 0 and value / expected > 0:
        ratio = value / expected
        k = round(math.log10(ratio))
        if k != 0 and abs(ratio / 10.0 ** k - 1) < 0.02:
            return ("the digits look right but the order of magnitude is not: check the "
                    "units and their prefixes (a power of ten)")
    miss = abs(math.remainder(value - expected, period) if period else value - expected)
    scale = abs(expected) if expected != 0 else 1.0
    if miss <= max(5 * tol, 0.02 * scale):
        return (f"it is close, but not within the tolerance (±{tol:g}{unit}): keep more "
                "digits, round only at the end")
    if value == 0 or expected == 0 or value / expected < 0:
        return "it does not have the right sign or size: check which equation you used"
    ratio = max(abs(value / expected), abs(expected / value))
    if ratio >= 10:
        return ("it is not even the right order of magnitude: check which equation and "
                "which variables you used")
    if ratio >= 1.5:
        return "its size is off by more than half: check which equation you used"
    return "it has the right sign and order of magnitude, but not the right value"


def check_number(answer: Any, expected: float, tol: float, what: str, explain: str = "",
                 unit: str = "", hint: str | None = None, *, period: float | None = None,
                 slips: Iterable[tuple[str, float, str]] = UNIT_SLIPS,
                 mistakes: Iterable[tuple[float, str]] = ()) -> CheckResult:
    """Compare a numeric answer with ``expected`` within ``tol`` (absolute).

    Parameters
    ----------
    answer : Any
        The student's answer; a non-number is "not yet" (named), never an exception.
    expected, tol : float
        The value and the stated tolerance: any equivalent form within it is right
        (e.g. ``131 * 57.3`` for ``131 * 180 / π``).
    what : str
        The quantity, as printed.
    explain : str
        Why the value is what it is: printed only once the answer is right.
    unit : str
        Printed after numbers.
    hint : str, optional
        Printed with a wrong answer.
    period : float, optional
        Compare modulo ``period`` (an angle: 360 for degrees, 2π for radians).
    slips, mistakes
        Passed to :func:`diagnose_number`, which says what is wrong without the value.
    """
    try:
        value = float(answer)
    except (TypeError, ValueError):
        return not_yet(what, f"{answer!r} is not a number", hint)
    if not math.isfinite(value):
        return not_yet(what, f"{value} is not a finite number", hint)
    if _close(value, expected, tol, period):
        same = (f" (the same angle, modulo {period:g}{unit})"
                if period and abs(value - expected) > tol else "")
        tail = f": {explain}" if explain else ""
        return right(f"{what} = {value:g}{unit} (within ±{tol:g}{unit}){same}{tail}")
    return not_yet(f"{what} = {value:g}{unit}",
                   diagnose_number(value, expected, tol, unit=unit, period=period, slips=slips,
                                   mistakes=mistakes), hint)


def check_numbers(answer: Any, expected: Iterable[float], tol: float, what: str,
                  names: Iterable[str], explain: str = "", unit: str = "",
                  period: float | None = None) -> CheckResult:
    """Compare a tuple of numbers with ``expected`` within ``tol``; say which entry is wrong.

    A wrong answer hears which entries are wrong and how (:func:`diagnose_number`), and whether
    the entries are right but in another order; never the expected values.
    """
    want = [float(v) for v in expected]
    names = list(names)
    try:
        got = [float(v) for v in np.asarray(answer, dtype=float).reshape(len(want))]
    except (TypeError, ValueError):
        return not_yet(f"{answer!r}", f"the answer must be {len(want)} numbers "
                                      f"({', '.join(names)})")
    if not all(math.isfinite(v) for v in got):
        return not_yet(f"{tuple(got)}", "not every entry is a finite number")
    shown = "(" + ", ".join(f"{v:g}{unit}" for v in got) + ")"
    if all(_close(g, w, tol, period) for g, w in zip(got, want)):
        return right(f"{what} = {shown} (each within ±{tol:g}{unit})"
                     + (f": {explain}" if explain else ""))
    if sorted(got) != got and all(_close(g, w, tol, period)
                                  for g, w in zip(sorted(got), sorted(want))):
        return not_yet(f"{what} = {shown}", "the numbers are right but not in the order "
                                            f"({', '.join(names)})")
    wrong = [f"{n}: {diagnose_number(g, w, tol, unit=unit, period=period)}"
             for n, g, w in zip(names, got, want) if not _close(g, w, tol, period)]
    return not_yet(f"{what} = {shown}", "; ".join(wrong))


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


def call_written(fn: Any, what: str, hint: str, *args: Any, **kwargs: Any
                 ) -> tuple[CheckResult | None, Any]:
    """Call the student's function inside a check: ``(None, value)``, or ``(verdict, None)``.

    The verdict (to return from the check) is "not yet" naming the exception if the function
    raised (:func:`call_student`), and unanswered with ``hint`` if it still returns the
    template's ``...`` (or ``None``: a body not written yet).

    Parameters
    ----------
    fn : Any
        The student's function.
    what : str
        How the verdict names it ("your tilt function").
    hint : str
        The exercise's first hint (the check's ``.hint``).
    *args, **kwargs
        Passed to ``fn``.
    """
    ok, got = call_student(fn, *args, **kwargs)
    if not ok:
        return not_yet(what, got), None
    if got is None or is_unanswered(got):
        return unanswered(hint), None
    return None, got


def _is_library(obj: Any) -> bool:
    """``obj`` is (part of) ``thesis_lib``, the classroom's own feedback excepted."""
    import types

    name = obj.__name__ if isinstance(obj, types.ModuleType) else getattr(obj, "__module__", None)
    if not isinstance(name, str):
        return False
    return name == "thesis_lib" or name.startswith("thesis_lib.")


def _code_objects(code: Any) -> Iterable[Any]:
    yield code
    for const in code.co_consts:
        if hasattr(const, "co_names"):
            yield from _code_objects(const)


def library_use(fn: Any) -> str | None:
    """Why ``fn`` is (or calls) the library's own implementation, or ``None`` if it does not.

    Detected: ``fn`` is a ``thesis_lib`` function or wraps one (``__wrapped__``,
    ``functools.partial``, a bound method), or its code — nested functions and lambdas included —
    names a global, a closure variable or a default bound to a ``thesis_lib`` module or object,
    imports ``thesis_lib`` or mentions it in a string.
    """
    seen = 0
    obj = fn
    while obj is not None and seen < 20:
        seen += 1
        if _is_library(obj):
            return f"it is thesis_lib's own {getattr(obj, '__qualname__', obj)!s}"
        if isinstance(obj, functools.partial):
            obj = obj.func
        elif hasattr(obj, "__func__"):
            obj = obj.__func__
        elif hasattr(obj, "__wrapped__"):
            obj = obj.__wrapped__
        else:
            break
    code = getattr(obj, "__code__", None)
    if code is None:
        return None
    glob = getattr(obj, "__globals__", {}) or {}
    bound = [c.cell_contents for c in (getattr(obj, "__closure__", None) or ())
             if _cell_filled(c)]
    bound += list(getattr(obj, "__defaults__", None) or ())
    bound += list((getattr(obj, "__kwdefaults__", None) or {}).values())
    for value in bound:
        if _is_library(value) or (callable(value) and value is not fn
                                  and library_use(value) is not None):
            return "it calls thesis_lib's implementation (through a variable it captured)"
    import builtins

    for co in _code_objects(code):
        for name in co.co_names:
            if name in ("__import__", "import_module") or name.split(".")[0] == "thesis_lib" \
                    or (name in glob and _is_library(glob[name])):
                return f"it calls thesis_lib's implementation (`{name}`)"
            if name in glob and callable(glob[name]) and glob[name] is not obj and \
                    not hasattr(builtins, name) and _calls_library_inside(glob[name]):
                return f"it calls thesis_lib's implementation (through `{name}`)"
        for const in co.co_consts:
            if isinstance(const, str) and "thesis_lib" in const:
                return "it imports thesis_lib's implementation"
    return None


def _calls_library_inside(fn: Any, depth: int = 0) -> bool:
    """A helper of the student's own (a notebook function) that itself uses the library."""
    code = getattr(fn, "__code__", None)
    if code is None or depth > 3 or not str(code.co_filename).startswith(("<", "/tmp/ipykernel")):
        return False
    return library_use(fn) is not None


def _cell_filled(cell: Any) -> bool:
    try:
        cell.cell_contents
    except ValueError:
        return False
    return True


def student_function(answer: Any, what: str) -> CheckResult | None:
    """``None`` if ``answer`` can be checked as the student's own function, else the result.

    Not accepted: something that is not a function, and a function that is or calls the
    library's own implementation (:func:`library_use`): the exercise is to write it.
    """
    if not callable(answer):
        return not_yet(what, f"{type(answer).__name__} is not a function (pass the function "
                             "itself, no parentheses)")
    why = library_use(answer)
    if why:
        return not_yet(what, f"{why}; the exercise is to write it yourself from the equations")
    return None


def angle_diff(a: Any, b: Any) -> np.ndarray:
    """``a − b`` wrapped to (−π, π] (radians), elementwise."""
    return np.angle(np.exp(1j * (np.asarray(a, float) - np.asarray(b, float))))


def diagnose_vector(got: np.ndarray, want: np.ndarray, tol: float, names: Iterable[str],
                    angles: bool = False) -> str:
    """What is wrong with a function's output ``got`` (vs ``want``), without ``want``.

    Names the wrong entries and, when it fits, the slip: a sign, swapped entries, degrees
    for radians (``angles``), a constant factor.
    """
    got, want = np.asarray(got, float).ravel(), np.asarray(want, float).ravel()
    names = list(names)
    diff = angle_diff if angles else (lambda a, b: np.asarray(a) - np.asarray(b))
    bad = [i for i in range(len(want)) if not abs(diff(got[i], want[i])) <= tol]
    which = ", ".join(names[i] for i in bad)
    if len(want) > 1 and np.all(np.abs(diff(got[::-1], want)) <= tol):
        return f"the entries are swapped ({', '.join(names)} is the order)"
    if np.all(np.abs(diff(-got, want)) <= tol):
        return f"the sign of {which} is wrong"
    if angles and np.all(np.abs(diff(np.radians(got), want)) <= tol):
        return f"{which} are in degrees; the function must return radians"
    for i in bad:
        if abs(diff(-got[i], want[i])) <= tol:
            return f"the sign of {names[i]} is wrong"
    return f"{which} {'is' if len(bad) == 1 else 'are'} wrong"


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
