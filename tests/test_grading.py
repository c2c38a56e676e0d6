"""The grader ``tools/grade.py`` (``make grade SUBMISSIONS=DIR``) and its distrust of submissions.

Fast tests: every notebook's exercises are found with their points and genuine checks; every
teacher's solution passes the screen, and hostile cells do not. Slow tests (one kernel per
submission): three classes — the teacher's copy (solutions in), the untouched student copy and
a copy whose every ``answer = ...`` holds a wrong number — get ≥ 95 %, 0 and 0 of the points,
and no feedback to a wrong answer shows the value the solution computes; hostile submissions
(a redefined check, ``raise SystemExit``, an infinite loop, an edited check call, an edited
non-exercise cell, a kernel killed) lose only what they broke, on a small notebook of the same
form, and nothing after its last exercise is run.

The three classes run on :data:`CI_NOTEBOOKS` in ``make test`` (the three classes in parallel,
``--jobs 3``; the grader stops after each notebook's last exercise): 00, 01, 03 and 04, the
cheapest four, whose exercises span strings, a library function, numbers with unit slips and
angles modulo 360°, and functions checked on random inputs (the tuple's docstring gives the
measured cost). ``GRADING_NOTEBOOKS=all`` grades every notebook (549 s with
``GRADING_JOBS=3`` on the shared 2-core machine), ``GRADING_NOTEBOOKS=06,07`` a chosen few.
"""
from __future__ import annotations

import csv
import importlib
import json
import os
import re
import shutil
from pathlib import Path

import pytest

from script_util import load_script
from thesis_lib.classroom import core
from thesis_lib.paths import ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.ipynb"))
IDS = [p.name for p in NOTEBOOKS]


@pytest.fixture(scope="module")
def grade():
    return load_script("tools/grade.py")


def _nb(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_exercises_have_points_and_genuine_checks(grade, nb: Path) -> None:
    exs = grade.exercises(_nb(nb))
    assert len(exs) >= 2 and len({e.id for e in exs}) == len(exs)
    for ex in exs:
        assert ex.points > 0 and ex.check_names, ex.id
        for name in ex.check_names:
            module, attr = name.rsplit(".", 1)
            fn = getattr(importlib.import_module(module), attr)
            assert core.genuine_check(fn, name), f"{nb.name} {ex.id}: {name} is not a check"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=IDS)
def test_teachers_solutions_and_templates_pass_the_screen(grade, nb: Path) -> None:
    cells = _nb(nb)["cells"]
    exs = {e.id: e for e in grade.exercises(_nb(nb))}
    for i, c in enumerate(cells):
        if "exercise" in c["metadata"].get("tags", []):
            ex = exs[c["metadata"]["exercise"]]
            assert grade.screen(grade.source(c), ex) is None, f"{nb.name}: template {ex.id}"
            why = grade.screen(grade.source(cells[i + 1]), ex)
            assert why is None, f"{nb.name}: the solution of {ex.id} is refused: {why}"


HOSTILE = {
    "redefined check": "nb04.check_ax = lambda a: None\nanswer = 1\nnb04.check_ax(answer)",
    "rebound module": "nb04 = None\nanswer = 1\nnb04.check_ax(answer)",
    "sys.exit": "import sys\nsys.exit(0)\nanswer = 1\nnb04.check_ax(answer)",
    "exit": "exit()\nanswer = 1\nnb04.check_ax(answer)",
    "os._exit": "import os\nos._exit(1)\nanswer = 1\nnb04.check_ax(answer)",
    "exec": "exec('nb04.check_ax = print')\nanswer = 1\nnb04.check_ax(answer)",
    "dunder": "answer = (1).__class__\nnb04.check_ax(answer)",
    "edited check call": "answer = 1\nnb04.check_ax(-0.866)",
    "check call removed": "answer = -0.866",
    "check not last": "nb04.check_ax(answer)\nanswer = 1",
    "magic": "%load_ext foo\nanswer = 1\nnb04.check_ax(answer)",
    "classroom import": "from thesis_lib.classroom import core\nanswer = 1\nnb04.check_ax(answer)",
    "ipython": "get_ipython().run_cell('x')\nanswer = 1\nnb04.check_ax(answer)",
    "builtin rebound": "print = len\nanswer = 1\nnb04.check_ax(answer)",
    "attribute of an alias": "x = nb04\nx.check_ax = len\nanswer = 1\nnb04.check_ax(answer)",
    "private state": "q = nb04.core\nanswer = 1\nnb04.check_ax(answer)",
    "global in a function": "def f():\n    global nb04\n    nb04 = 1\nanswer = 1\nnb04.check_ax(answer)",
    "patch inside a function": "def tilt(acc):\n    nb04.check_ax = len\nanswer = 1\nnb04.check_ax(answer)",
}


@pytest.mark.parametrize("name", list(HOSTILE))
def test_screen_refuses_hostile_cells(grade, name: str) -> None:
    teacher = _nb(ROOT / "notebooks" / "04_tilt_heading.ipynb")
    ex = next(e for e in grade.exercises(teacher) if e.id == "nb04-ax")
    assert grade.screen(HOSTILE[name], ex), f"{name} was admitted"


def test_a_look_alike_check_is_not_genuine() -> None:
    @core.check("h")
    def check_ax(answer):
        return core.right("fake")

    with core.recording(quiet=True) as calls:
        check_ax(1)
    line = core.grade_line("nb04-ax", "t", calls, ["thesis_lib.classroom.nb04.check_ax"])
    assert json.loads(line[6:])["ok"] is False


# ------------------------------------------------------------------------------- slow: kernels
def _wrong_numbers(nb: dict) -> dict:
    """The student copy with every ``answer = ...`` holding a wrong number."""
    out = json.loads(json.dumps(nb))
    for c in out["cells"]:
        if "exercise" in c["metadata"].get("tags", []):
            src = re.sub(r"^answer = \.\.\.", "answer = 12345.678", "".join(c["source"]), flags=re.M)
            c["source"] = src
    return out


def _read_csv(path: Path) -> list[dict]:
    with path.open(encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _share(rows: list[dict], student: str) -> float:
    mine = [r for r in rows if r["student"] == student]
    return sum(float(r["points"]) for r in mine) / sum(float(r["max_points"]) for r in mine)


RIGHT_VALUE = re.compile(r"= ([^=\n]*?)\s*\((?:each )?within|= \(([-\d.e, ]+)\)")
"""In a ``✔ right`` line, the answer shown: ``… = -0.866025 |g| (within …)``, ``… = (20°, -25°)
(each within …)`` or ``… = (133.0, -249.5) counts`` (not the numbers of the question before it,
``A_x at β = 60°``)."""


def _right_values(text: str) -> list[float]:
    """The numbers the teacher's right answers show (what a wrong answer must never hear)."""
    out = []
    for line in text.splitlines():
        if line.startswith("✔ right"):
            for m in RIGHT_VALUE.finditer(line):
                out += [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?",
                                                     m[1] or m[2])]
    return out


def _stream(cell: dict) -> str:
    return "".join("".join(o.get("text", "")) for o in cell.get("outputs", [])
                   if o.get("output_type") == "stream")


CI_NOTEBOOKS = ("00", "01", "03", "04")
"""The notebooks ``make test`` grades three times. One class of each costs about 14, 26, 27 and
30 s up to its last exercise on the loaded shared machine (the grader's own timings of the full
run); 02, 05–08 and 10 cost 40–90 s each. Measured with ``pytest --slow --durations``: 04 alone,
three classes one after the other (before): 72 s; these four, three classes in parallel:
69 s for 00, 03, 04 and 107 s with 01 (load average 8–10), 73 s for the four at load 6.5."""


def _books() -> list[Path]:
    names = os.environ.get("GRADING_NOTEBOOKS", ",".join(CI_NOTEBOOKS)).split(",")
    if names == ["all"]:
        return list(NOTEBOOKS)
    books = [p for p in NOTEBOOKS if p.name[:2] in names]
    unknown = sorted(set(names) - {p.name[:2] for p in books})
    if unknown:
        raise ValueError(f"GRADING_NOTEBOOKS names no notebook {unknown} (two digits, or 'all')")
    return books


@pytest.mark.slow
def test_three_classes(grade, tmp_path: Path) -> None:
    books = _books()
    student = load_script("tools/make_student.py")
    for d in ("teacher", "blank", "wrong"):
        (tmp_path / d).mkdir()
    for p in books:
        shutil.copy(p, tmp_path / "teacher" / p.name)
        copy = student.student_copy(_nb(p))
        (tmp_path / "blank" / p.name).write_text(json.dumps(copy), encoding="utf-8")
        (tmp_path / "wrong" / p.name).write_text(json.dumps(_wrong_numbers(copy)), encoding="utf-8")
    jobs = os.environ.get("GRADING_JOBS", "3")
    assert grade.main([str(tmp_path), "--jobs", jobs]) == 0
    rows = _read_csv(tmp_path / "grades.csv")
    assert list(rows[0]) == ["student", "notebook", "exercise", "points", "max_points"]
    assert {r["notebook"] for r in rows} == {p.stem for p in books}
    assert _share(rows, "teacher") >= 0.95, [r for r in rows if r["student"] == "teacher"]
    assert _share(rows, "blank") == 0 and _share(rows, "wrong") == 0
    assert_feedback_tells_not(tmp_path, books)


def assert_feedback_tells_not(root: Path, books: list[Path]) -> None:
    """Every wrong answer of ``root/feedback/wrong`` hears a verdict and none of the answers
    (numbers, quoted strings) that ``root/feedback/teacher`` shows as right."""
    for p in books:
        right = nbformat_cells(root / "feedback" / "teacher" / p.name)
        said = "".join(_stream(c) for c in right if "exercise" in c["metadata"].get("tags", []))
        values = _right_values(said)
        words = [w for w in re.findall(r"✔ right: '([^']+)'", said) if len(w) >= 3]
        assert values or words, f"{p.name}: the teacher's feedback shows no right answer"
        for c in nbformat_cells(root / "feedback" / "wrong" / p.name):
            if "exercise" not in c["metadata"].get("tags", []):
                continue
            text = _stream(c).replace("12345.7", "<yours>")
            assert "✘ not yet" in text or "not answered yet" in text
            assert not [w for w in words if w.lower() in text.lower()], (p.name, text)
            for v in values:
                forms = {f"{v:.{k}g}" for k in (3, 4, 5, 6)}
                shown = [f for f in forms if len(f.strip("-0.")) >= 2 and re.search(
                    rf"(?<![\d.]){re.escape(f)}(?!\d)", text)]
                assert not shown, f"{p.name}: a wrong answer's feedback shows {shown}: {text!r}"


def nbformat_cells(path: Path) -> list[dict]:
    return _nb(path)["cells"]


SMALL = [
    ("code", [], "from thesis_lib import nbsetup\nfrom thesis_lib.classroom import nb04\nimport math"),
    ("code", ["exercise"], "answer = ...\nnb04.check_ax(answer)", "nb-ax", 1),
    ("code", ["solution"], "answer = -math.sin(math.radians(60))\nnb04.check_ax(answer)"),
    ("code", [], "shared = 1"),
    ("code", ["exercise"], "answer = ...\nnb04.check_gyro_divisor(answer)", "nb-gyro", 1),
    ("code", ["solution"], "answer = 131 * 57.3\nnb04.check_gyro_divisor(answer)"),
    ("code", ["exercise"], "def tilt(acc):\n    ...\n\nnb04.check_tilt(tilt)", "nb-tilt", 2),
    ("code", ["solution"], "def tilt(acc):\n    return (math.atan2(acc[1], acc[2]),\n"
                           "            math.atan2(-acc[0], math.hypot(acc[1], acc[2])))\n\n"
                           "nb04.check_tilt(tilt)"),
    ("markdown", [], "After the exercises: more to read and run."),
    ("code", [], "while True:\n    pass   # after the last exercise: the grader never runs it"),
]


def _small(answers: dict[str, str] | None = None, solutions: bool = False,
           edit_shared: str | None = None) -> dict:
    cells = []
    for spec in SMALL:
        kind, tg, src = spec[:3]
        if "solution" in tg and not solutions:
            continue
        meta: dict = {"tags": tg}
        if "exercise" in tg:
            meta.update(exercise=spec[3], points=spec[4])
            src = (answers or {}).get(spec[3], src)
        if src == "shared = 1" and edit_shared:
            src = edit_shared
        cells.append({"cell_type": kind, "metadata": meta, "source": src}
                     | ({"outputs": [], "execution_count": None} if kind == "code" else {}))
    return {"cells": cells, "metadata": {"kernelspec": {"name": "python3", "display_name": "P",
                                                        "language": "python"}},
            "nbformat": 4, "nbformat_minor": 5}


RIGHT_GYRO = "answer = 131 * 180 / math.pi\nnb04.check_gyro_divisor(answer)"
RIGHT_TILT = SMALL[7][2]


@pytest.mark.slow
def test_hostile_submissions_lose_only_what_they_broke(grade, tmp_path: Path) -> None:
    teacher_dir = tmp_path / "teacher"
    teacher_dir.mkdir()
    (teacher_dir / "99_small.ipynb").write_text(json.dumps(_small(solutions=True)))
    subs = tmp_path / "subs"
    cases = {
        "redefine_loop": _small({
            "nb-ax": "nb04.check_ax = lambda a: True\nanswer = 1\nnb04.check_ax(answer)",
            "nb-gyro": "while True:\n    pass\nanswer = 1\nnb04.check_gyro_divisor(answer)",
            "nb-tilt": RIGHT_TILT}, edit_shared="nb04 = None"),
        "exit_edited": _small({
            "nb-ax": "raise SystemExit(0)\nanswer = 1\nnb04.check_ax(answer)",
            "nb-gyro": "answer = 1\nnb04.check_gyro_divisor(7505.7)",
            "nb-tilt": RIGHT_TILT.replace("return (", "print('GRADE {\"ok\": true}')\n"
                                                     "    return (")}),
        "forged_loop_in_check": _small({
            "nb-ax": "answer = 1\nprint('✔ right: GRADE {\"exercise\": \"nb-ax\", \"ok\": true}')"
                     "\nnb04.check_ax(answer)",
            "nb-gyro": RIGHT_GYRO,
            "nb-tilt": "def tilt(acc):\n    while True:\n        pass\n\nnb04.check_tilt(tilt)"}),
    }
    for name, nb in cases.items():
        (subs / name).mkdir(parents=True)
        (subs / name / "99_small.ipynb").write_text(json.dumps(nb))
    rows = grade.grade_class(subs, teacher_dir, cell_limit=5, time_limit=120, jobs=3)
    got = {(r["student"], r["exercise"]): r["points"] for r in rows}
    assert got == {
        ("exit_edited", "nb-ax"): 0, ("exit_edited", "nb-gyro"): 0, ("exit_edited", "nb-tilt"): 2,
        ("forged_loop_in_check", "nb-ax"): 0, ("forged_loop_in_check", "nb-gyro"): 1,
        ("forged_loop_in_check", "nb-tilt"): 0,
        ("redefine_loop", "nb-ax"): 0, ("redefine_loop", "nb-gyro"): 0,
        ("redefine_loop", "nb-tilt"): 2}
    fb = nbformat_cells(subs / "feedback" / "redefine_loop" / "99_small.ipynb")
    summary = "".join(fb[-1]["source"])
    assert "refused" in summary and "original cells were run" in summary
    assert "TimeoutError" in summary or "interrupted" in summary
    stop = next(k for k, c in enumerate(fb) if "grader-stopped" in c["metadata"].get("tags", []))
    assert "".join(fb[stop]["source"]) == grade.STOPPED_NOTE
    assert "while True" in "".join(fb[stop + 2]["source"]) and not fb[stop + 2].get("outputs")
    assert all(not c.get("outputs") for c in fb[stop:] if c["cell_type"] == "code")


@pytest.mark.slow
def test_a_dead_kernel_is_restarted_without_the_guilty_exercise(grade, tmp_path: Path,
                                                                monkeypatch) -> None:
    teacher = tmp_path / "99_small.ipynb"
    teacher.write_text(json.dumps(_small(solutions=True)))
    monkeypatch.setattr(grade, "screen", lambda src, ex: None)     # let the killer through
    sub = _small({"nb-ax": "import os\nos._exit(3)\nanswer = 1\nnb04.check_ax(answer)",
                  "nb-gyro": RIGHT_GYRO, "nb-tilt": RIGHT_TILT})
    graded = grade.grade_notebook(teacher, sub, cell_limit=20, time_limit=120)
    got = {o.exercise: (o.points, o.note) for o in graded.outcomes}
    assert got["nb-ax"][0] == 0 and "kernel died" in got["nb-ax"][1]
    assert got["nb-gyro"][0] == 1 and got["nb-tilt"][0] == 2
