"""Grade a class's submitted notebooks: ``make grade SUBMISSIONS=DIR``.

``python tools/grade.py DIR [--notebooks notebooks] [--time-limit 900] [--jobs 1]`` grades every
``DIR/<student>/<notebook>.ipynb`` against the teacher's notebook of the same name and writes
``DIR/grades.csv`` (``student, notebook, exercise, points, max_points``) and
``DIR/feedback/<student>/<notebook>.ipynb``: the notebook as it was graded, executed, with the
feedback the student sees under each exercise, a line from the grader after it, and a summary.
A notebook runs only up to its last grading cell (what follows cannot change a grade; a note in
the feedback says so); ``--jobs n`` grades n submissions at once, each in its own kernel.

Why a small runner on nbclient, not nbgrader 0.9.6 or otter-grader 7.0.0 (both in the registry;
judged from their documentation, neither installed): both can grade offline, but nbgrader needs
its own course directory, gradebook database and cell ids (``nbgrader generate_assignment`` /
``autograde``) and grades with hidden test cells of its own, and otter needs its own assignment
format (``otter assign``) and grades in Docker containers by default (its non-container mode is
the documented fallback for machines without Docker); both would mean rewriting every exercise
and a system service or a second copy of each notebook for this package. The
notebooks already carry everything a grader needs — exercise cells tagged ``exercise`` with
their ``points`` and ``exercise`` id in the metadata, each ending with a ``check_…`` call of
``thesis_lib.classroom`` — and the project already has a stall-free nbclient client
(``tools/nbexec.py``). This runner works offline, with the venv alone, and grades any notebook
whose cells follow that form (``tests/test_notebook_rules.py``), also ones added later.

A submission is not trusted:

* only its **exercise cells** are taken (matched by the ``exercise`` id; a cell tagged
  ``solution`` right after one, as in the teacher's copy, answers it instead, under the same
  rules); every other cell is the teacher's (an edited one is reported and the original run);
* an exercise cell is **refused** (0 points, the template runs instead) if it does not parse,
  if its check call is edited, moved or missing (it must end with the teacher's check
  statements, unchanged), or if it touches the machinery: rebinds a name the notebook's own
  cells define (``nb04``, ``np``, ...) or a builtin, assigns to an attribute or into a module,
  declares ``global``, uses ``exec``/``eval``/``setattr``/``getattr``/``globals``/
  ``__import__``/private or dunder attributes/``sys``/``os``/``builtins``/IPython magics, exits
  (``sys.exit``, ``exit``, ``quit``), or imports ``thesis_lib.classroom``. The screen is a
  static guard against tampering by a student, not a sandbox against an attacker: the kernel
  runs with the teacher's rights (run ``make grade`` in a throw-away account or container for
  untrusted strangers' files);
* the points come from a **grading cell** inserted after each exercise cell: it re-runs the
  teacher's check statements inside :class:`thesis_lib.classroom.core.recording` and counts
  only genuine checks of the package (:func:`~thesis_lib.classroom.core.genuine_check`) that
  said right; it prints one ``GRADE`` line with a token the submission never sees;
* an exercise cell that **raises** gets 0; one that **runs too long** (``--cell-limit``) is
  interrupted and gets 0; a kernel that **dies** is restarted and the notebook is run again
  with the guilty exercise refused; the rest is still graded. Each notebook has a **time
  limit** (``--time-limit``): cells not reached get 0.
"""
from __future__ import annotations

import argparse
import ast
import builtins
import csv
import importlib.util
import json
import os
import secrets
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parent.parent
EXERCISE_TAG, SOLUTION_TAG, GRADING_TAG = "exercise", "solution", "grading"
CELL_LIMIT_S = 60.0
NOTEBOOK_LIMIT_S = 900.0

#: Names an exercise cell may not use (the machinery, the process, introspection).
FORBIDDEN_NAMES = frozenset({
    "exec", "eval", "compile", "__import__", "globals", "locals", "vars", "setattr", "getattr",
    "delattr", "open", "exit", "quit", "input", "breakpoint", "help", "__builtins__",
    "builtins", "sys", "os", "subprocess", "importlib", "ctypes", "signal", "inspect", "gc",
    "threading", "multiprocessing", "get_ipython", "core", "_grading_core", "classroom"})
#: Attributes of the grading machinery an exercise cell may not reach.
MACHINERY = frozenset({"core", "grade_line", "genuine_check", "recording", "TRIES", "check",
                       "right", "not_yet", "unanswered"})
#: Modules an exercise cell may import (and ``thesis_lib`` outside ``thesis_lib.classroom``).
ALLOWED_IMPORTS = frozenset({"math", "cmath", "numpy", "fractions", "statistics", "itertools",
                             "functools", "scipy"})


def _load_nbexec():
    spec = importlib.util.spec_from_file_location("nbexec", ROOT / "tools" / "nbexec.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def tags(cell: dict) -> list[str]:
    """The cell's tags (``metadata.tags``), empty if none."""
    return list(cell.get("metadata", {}).get("tags", []))


def source(cell: dict) -> str:
    """The cell's source as one string."""
    src = cell.get("source", "")
    return "".join(src) if isinstance(src, list) else str(src)


@dataclass
class Exercise:
    """One graded exercise of the teacher's notebook."""

    id: str
    points: float
    template: str
    check_statements: list[str]
    """``ast.dump`` of the top-level statements that call a ``check_…`` (the cell's end)."""
    check_source: str
    """Their source text, run again by the grading cell."""
    check_names: list[str]
    """Full names of the checks they call (``thesis_lib.classroom.nb04.check_ax``)."""
    protected: frozenset = frozenset()


def _calls_check(node: ast.AST) -> bool:
    return any(isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)
               and n.func.attr.startswith("check_") for n in ast.walk(node))


def _module_aliases(tree: ast.AST) -> dict[str, str]:
    out = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            for a in node.names:
                out[a.asname or a.name] = f"{node.module}.{a.name}"
        elif isinstance(node, ast.Import):
            for a in node.names:
                out[a.asname or a.name.split(".")[0]] = a.name if a.asname else a.name.split(".")[0]
    return out


def _bound_names(tree: ast.AST) -> set[str]:
    """Names a cell binds at its top level (not the locals of the functions it defines)."""
    names: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.Name) and isinstance(node.ctx, (ast.Store, ast.Del)):
            names.add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
            for d in getattr(node, "decorator_list", []):
                visit(d)
            return
        elif isinstance(node, ast.Lambda):
            return
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, (ast.Global, ast.Nonlocal)):
            names.update(node.names)
        elif isinstance(node, ast.ExceptHandler) and node.name:
            names.add(node.name)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return names


def _parse(src: str) -> ast.Module:
    return ast.parse(src)


def exercises(nb: dict) -> list[Exercise]:
    """The graded exercises of a teacher's notebook, in order (cells tagged ``exercise``)."""
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    aliases: dict[str, str] = {}
    defined: set[str] = set()
    for c in code:
        if EXERCISE_TAG in tags(c) or SOLUTION_TAG in tags(c):
            continue
        try:
            tree = _parse(_python(source(c)))
        except SyntaxError:
            continue
        aliases.update(_module_aliases(tree))
        defined |= _bound_names(tree)
    out = []
    for k, c in enumerate(nb["cells"]):
        if EXERCISE_TAG not in tags(c):
            continue
        meta = c.get("metadata", {})
        src = source(c)
        tree = _parse(src)
        stmts = [s for s in tree.body if _calls_check(s)]
        names = []
        for s in stmts:
            for n in ast.walk(s):
                if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute) and \
                        n.func.attr.startswith("check_") and isinstance(n.func.value, ast.Name):
                    mod = aliases.get(n.func.value.id, n.func.value.id)
                    names.append(f"{mod}.{n.func.attr}")
        own = _bound_names(tree)
        out.append(Exercise(
            id=str(meta.get("exercise", f"cell-{k}")), points=float(meta.get("points", 1)),
            template=src, check_statements=[ast.dump(s) for s in stmts],
            check_source="\n".join(ast.get_source_segment(src, s) for s in stmts),
            check_names=names, protected=frozenset((defined | set(aliases)) - own)))
    return out


def _python(src: str) -> str:
    return "\n".join("" if line.lstrip().startswith(("%", "!")) else line
                     for line in src.splitlines())


def screen(src: str, ex: Exercise) -> str | None:
    """Why the exercise cell ``src`` is refused, or ``None`` if it may run (see module doc)."""
    if any(line.lstrip().startswith(("%", "!")) for line in src.splitlines()):
        return "it uses an IPython magic or a shell command"
    try:
        tree = _parse(src)
    except SyntaxError as err:
        return f"it does not parse (line {err.lineno}: {err.msg})"
    body = [ast.dump(s) for s in tree.body]
    n = len(ex.check_statements)
    if n and body[-n:] != ex.check_statements:
        return "its check call was edited, moved or removed (it must end the cell, unchanged)"
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id in FORBIDDEN_NAMES:
            return f"it uses `{node.id}`"
        if isinstance(node, ast.Attribute) and (node.attr.startswith("_")
                                                or node.attr in MACHINERY):
            return f"it reaches into `{node.attr}`"
        if isinstance(node, (ast.Global, ast.Nonlocal)):
            return "it declares `global`/`nonlocal` names"
        if isinstance(node, ast.Attribute) and node.attr in ("exit", "_exit", "kill", "abort"):
            return f"it calls `{node.attr}`"
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] not in ALLOWED_IMPORTS:
                    return f"it imports `{a.name}`"
        if isinstance(node, ast.ImportFrom):
            mod = node.module or ""
            top = mod.split(".")[0]
            if node.level or (top not in ALLOWED_IMPORTS and top != "thesis_lib") or \
                    mod.startswith("thesis_lib.classroom") or mod == "thesis_lib" and any(
                        a.name in ("classroom", "nbsetup") for a in node.names):
                return f"it imports from `{mod or '.'}`"
            if any(a.name == "*" for a in node.names):
                return "it uses `import *`"
        if isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign, ast.Delete)):
            targets = node.targets if isinstance(node, (ast.Assign, ast.Delete)) else [node.target]
            for t in targets:
                if isinstance(t, ast.Attribute):
                    return "it assigns to an attribute (`x.name = ...`)"
                for sub in ast.walk(t):
                    if isinstance(sub, (ast.Attribute, ast.Subscript)):
                        base = sub.value
                        while isinstance(base, (ast.Attribute, ast.Subscript)):
                            base = base.value
                        if isinstance(base, ast.Name) and base.id in ex.protected:
                            return f"it changes `{base.id}`, which the notebook's own cells define"
    clash = sorted(_bound_names(tree) & (ex.protected | set(dir(builtins))))
    if clash:
        return f"it redefines `{clash[0]}`, which the notebook or Python defines"
    return None


def grading_cell(ex: Exercise, token: str) -> nbformat.NotebookNode:
    """The cell the grader runs after an exercise: the teacher's check statements, recorded."""
    body = "\n".join("    " + line for line in ex.check_source.splitlines()) or "    pass"
    src = (f"# grader: {ex.id} ({ex.points:g} point{'s' if ex.points != 1 else ''})\n"
           "from thesis_lib.classroom import core as _grading_core\n"
           "with _grading_core.recording(quiet=True) as _grading_calls:\n"
           f"{body}\n"
           f"print(_grading_core.grade_line({ex.id!r}, {token!r}, _grading_calls, "
           f"{ex.check_names!r}))")
    return nbformat.v4.new_code_cell(src, metadata={"tags": [GRADING_TAG], "exercise": ex.id})


@dataclass
class Outcome:
    """The grade of one exercise."""

    exercise: str
    points: float
    max_points: float
    note: str = ""


@dataclass
class Graded:
    """One graded submission: per-exercise outcomes and the executed feedback notebook."""

    outcomes: list[Outcome]
    notebook: nbformat.NotebookNode
    notes: list[str] = field(default_factory=list)


def _student_copy(teacher: dict) -> list[dict]:
    return [json.loads(json.dumps(c)) for c in teacher["cells"] if SOLUTION_TAG not in tags(c)]


def assemble(teacher: dict, submission: dict, token: str, refused: dict[str, str]
             ) -> tuple[nbformat.NotebookNode, list[Exercise], list[str]]:
    """The notebook to run: teacher's cells, the submission's admitted exercise cells, a
    grading cell after each exercise. ``refused`` (id -> reason) is filled in."""
    exs = {e.id: e for e in exercises(teacher)}
    sub_ex = {}
    sub_other = []
    sub_cells = submission.get("cells", [])
    for k, c in enumerate(sub_cells):
        if EXERCISE_TAG in tags(c):
            nxt = sub_cells[k + 1] if k + 1 < len(sub_cells) else {}
            if SOLUTION_TAG in tags(nxt) and nxt.get("cell_type") == "code":
                c = nxt     # a worked solution (the teacher's copy) answers the exercise
            sub_ex.setdefault(str(c.get("metadata", {}).get("exercise")
                                  or sub_cells[k].get("metadata", {}).get("exercise")), c)
        elif c.get("cell_type") == "code" and not {GRADING_TAG, SOLUTION_TAG} & set(tags(c)):
            sub_other.append(source(c))
    notes = []
    teacher_other = [source(c) for c in _student_copy(teacher)
                     if c["cell_type"] == "code" and EXERCISE_TAG not in tags(c)]
    if sub_other != teacher_other:
        notes.append("cells outside the exercises differ from the original (edited, added or "
                     "removed): the original cells were run instead")
    cells = []
    for c in _student_copy(teacher):
        if EXERCISE_TAG not in tags(c):
            if c["cell_type"] == "code":
                c["outputs"], c["execution_count"] = [], None
            c["source"] = source(c)
            c.setdefault("id", secrets.token_hex(4))
            cells.append(nbformat.from_dict(c))
            continue
        ex = exs[str(c.get("metadata", {}).get("exercise", ""))] if \
            str(c.get("metadata", {}).get("exercise", "")) in exs else None
        if ex is None:
            continue
        mine = sub_ex.get(ex.id)
        src = ex.template
        if mine is None:
            refused.setdefault(ex.id, "the exercise cell is missing from the submission")
        elif ex.id not in refused:
            why = screen(source(mine), ex)
            if why:
                refused[ex.id] = why
            else:
                src = source(mine)
        cell = nbformat.v4.new_code_cell(src, metadata=c.get("metadata", {}))
        cells.append(cell)
        cells.append(grading_cell(ex, token))
    nb = nbformat.v4.new_notebook(cells=cells, metadata=teacher.get("metadata", {}))
    return nb, list(exs.values()), notes


def _error_of(cell: dict) -> str | None:
    for o in cell.get("outputs", []):
        if o.get("output_type") == "error":
            return f"{o.get('ename')}: {o.get('evalue')}"[:200]
    return None


def _grade_of(cell: dict, token: str) -> dict | None:
    for o in cell.get("outputs", []):
        if o.get("output_type") != "stream":
            continue
        for line in str(o.get("text", "")).splitlines():
            if line.startswith("GRADE "):
                try:
                    rec = json.loads(line[6:])
                except json.JSONDecodeError:
                    continue
                if rec.get("token") == token:
                    return rec
    return None


STOPPED_NOTE = ("*The grader stopped here: the cells below come after the last graded "
                "exercise, cannot change a grade, and were not run (open the notebook and run "
                "them yourself).*")


def last_graded(nb: nbformat.NotebookNode) -> int:
    """Index of the last grading cell of an assembled notebook (-1 if there is none)."""
    return max((i for i, c in enumerate(nb.cells) if GRADING_TAG in c.metadata.get("tags", [])),
               default=-1)


def run(nb: nbformat.NotebookNode, cwd: Path, cell_limit: float, time_limit: float
        ) -> tuple[int | None, str]:
    """Execute ``nb`` cell by cell (outputs land in it); ``(dead_cell, why)`` if the kernel
    died at a cell, else ``(None, "")``. Cells past the time limit are not run, nor are the
    cells after the last grading cell (they cannot change a grade: a markdown cell
    :data:`STOPPED_NOTE` is inserted before them)."""
    from nbclient.exceptions import DeadKernelError

    nbexec = _load_nbexec()
    start = time.monotonic()
    stop = last_graded(nb)
    if 0 <= stop < len(nb.cells) - 1 and any(c.cell_type == "code" for c in nb.cells[stop + 1:]):
        nb.cells.insert(stop + 1, nbformat.v4.new_markdown_cell(
            STOPPED_NOTE, metadata={"tags": ["grader-stopped"]}))
    env = dict(os.environ)
    env.pop("THESIS_FULL_RUN", None)     # the studies at their default (short) length
    client = nbexec.SlicedPollClient(
        nb, timeout=cell_limit, kernel_name="python3", allow_errors=True,
        interrupt_on_timeout=True, resources={"metadata": {"path": str(cwd)}},
        error_on_timeout={"ename": "TimeoutError", "evalue": f"cell over {cell_limit:g} s",
                          "traceback": []}, store_widget_state=False)
    # No emulation of the widgets' Output areas: nbclient answers them with messages on the
    # shell channel while it waits on that channel for the cell's reply, and the grader stalled
    # after a widget cell (01's and 11's `make_widget()`, 2 of 36 runs; nbclient issue #312).
    # Without it a widget's printed view simply lands in the cell's outputs.
    client.comm_open_handlers = {}
    with client.setup_kernel(env=env):
        for i, cell in enumerate(nb.cells):
            if i > stop:
                break
            if cell.cell_type != "code":
                continue
            left = time_limit - (time.monotonic() - start)
            if left <= 1:
                cell.outputs = [nbformat.v4.new_output(
                    "error", ename="TimeLimit", evalue="the notebook's time limit was "
                    f"reached ({time_limit:g} s): not run", traceback=[])]
                continue
            graded = bool({EXERCISE_TAG, GRADING_TAG} & set(cell.metadata.get("tags", [])))
            if GRADING_TAG in cell.metadata.get("tags", []) and i > 0 and \
                    _error_of(nb.cells[i - 1]):
                cell.outputs = []       # the exercise stopped: nothing to grade
                continue
            client.timeout = int(max(1, min(cell_limit if graded else left, left)))
            t0 = time.monotonic()
            try:
                client.execute_cell(cell, i)
            except DeadKernelError:
                return i, "the kernel died"
            if time.monotonic() - t0 >= client.timeout - 0.5:
                cell.outputs = [o for o in cell.outputs if o.get("output_type") != "error"]
                cell.outputs.append(nbformat.v4.new_output(
                    "error", ename="TimeoutError", evalue=f"it ran over the time limit of "
                    f"a cell ({client.timeout} s) and was interrupted", traceback=[]))
    return None, ""


def grade_notebook(teacher_path: Path, submission: dict, cell_limit: float = CELL_LIMIT_S,
                   time_limit: float = NOTEBOOK_LIMIT_S) -> Graded:
    """Grade one submission (notebook JSON) against the teacher's notebook at ``teacher_path``."""
    teacher = json.loads(teacher_path.read_text(encoding="utf-8"))
    refused: dict[str, str] = {}
    for _attempt in range(len(exercises(teacher)) + 2):
        token = secrets.token_hex(16)
        nb, exs, notes = assemble(teacher, submission, token, refused)
        dead, why = run(nb, teacher_path.parent, cell_limit, time_limit)
        if dead is None:
            break
        ex_id = nb.cells[dead].metadata.get("exercise")
        if not ex_id or ex_id in refused:
            notes.append(f"the kernel died at cell {dead} ({why}); grading stopped there")
            break
        refused[ex_id] = f"{why} while it ran; it was graded 0 and the rest graded again"
    outcomes = []
    by_id = {}
    for k, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and EXERCISE_TAG in cell.metadata.get("tags", []):
            by_id[cell.metadata.get("exercise")] = (cell, nb.cells[k + 1])
    for ex in exs:
        cell, gcell = by_id[ex.id]
        rec = _grade_of(gcell, token)
        err = _error_of(cell)
        if ex.id in refused:
            out = Outcome(ex.id, 0.0, ex.points, f"refused: {refused[ex.id]}")
        elif err:
            out = Outcome(ex.id, 0.0, ex.points, f"the exercise cell stopped with {err}")
        elif rec is None:
            out = Outcome(ex.id, 0.0, ex.points, "no result from the check "
                          f"({_error_of(gcell) or 'it did not report'})")
        elif rec.get("ok"):
            out = Outcome(ex.id, ex.points, ex.points, "right")
        else:
            out = Outcome(ex.id, 0.0, ex.points, "not answered" if not rec.get("answered")
                          else "not right yet")
        outcomes.append(out)
        gcell.outputs = [nbformat.v4.new_output(
            "stream", name="stdout", text=f"grader: {ex.id}: {out.points:g}/{out.max_points:g}"
                                          f" — {out.note}\n")]
    total, most = sum(o.points for o in outcomes), sum(o.max_points for o in outcomes)
    lines = [f"## Grade: {total:g} / {most:g} points", "",
             "| exercise | points | note |", "|---|---|---|"]
    lines += [f"| {o.exercise} | {o.points:g} / {o.max_points:g} | {o.note} |" for o in outcomes]
    lines += [""] + [f"* {n}" for n in notes]
    nb.cells.append(nbformat.v4.new_markdown_cell("\n".join(lines)))
    return Graded(outcomes, nb, notes)


def _load_submission(path: Path) -> dict:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        print(f"{path}: not notebook JSON ({err}); every exercise gets 0", file=sys.stderr)
        return {"cells": []}


def grade_class(submissions: Path, teacher_dir: Path, cell_limit: float = CELL_LIMIT_S,
                time_limit: float = NOTEBOOK_LIMIT_S, jobs: int = 1) -> list[dict]:
    """Grade ``submissions/<student>/<notebook>.ipynb``; write ``grades.csv`` and
    ``feedback/<student>/<notebook>.ipynb`` there; return the rows.

    ``jobs`` submissions are graded at once (each in its own kernel, each with its own time
    limit); the rows come in the same order whatever ``jobs`` is.
    """
    from concurrent.futures import ThreadPoolExecutor

    todo = []
    for student_dir in sorted(p for p in submissions.iterdir()
                              if p.is_dir() and p.name != "feedback"):
        for path in sorted(student_dir.glob("*.ipynb")):
            teacher = teacher_dir / path.name
            if not teacher.is_file():
                print(f"{path}: no teacher's notebook {teacher.name} in {teacher_dir}; skipped",
                      file=sys.stderr)
                continue
            todo.append((student_dir.name, path, teacher))

    def one(task: tuple[str, Path, Path]) -> Graded:
        student, path, teacher = task
        t0 = time.monotonic()
        graded = grade_notebook(teacher, _load_submission(path), cell_limit, time_limit)
        out = submissions / "feedback" / student / path.name
        out.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(graded.notebook, out)
        print(f"{student}/{path.name}: {sum(o.points for o in graded.outcomes):g}/"
              f"{sum(o.max_points for o in graded.outcomes):g} "
              f"({time.monotonic() - t0:.0f} s)", flush=True)
        return graded

    with ThreadPoolExecutor(max_workers=max(1, int(jobs))) as pool:
        results = list(pool.map(one, todo))
    rows = [{"student": student, "notebook": path.stem, "exercise": o.exercise,
             "points": o.points, "max_points": o.max_points}
            for (student, path, _), graded in zip(todo, results) for o in graded.outcomes]
    with (submissions / "grades.csv").open("w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=["student", "notebook", "exercise", "points",
                                           "max_points"])
        w.writeheader()
        w.writerows(rows)
    return rows


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("submissions", type=Path, help="DIR with DIR/<student>/<notebook>.ipynb")
    ap.add_argument("--notebooks", type=Path, default=ROOT / "notebooks",
                    help="the teacher's notebooks (default: notebooks/)")
    ap.add_argument("--cell-limit", type=float, default=CELL_LIMIT_S,
                    help="seconds an exercise cell may run")
    ap.add_argument("--time-limit", type=float, default=NOTEBOOK_LIMIT_S,
                    help="seconds a notebook may run")
    ap.add_argument("--jobs", type=int, default=1,
                    help="submissions graded at once, each in its own kernel (default 1)")
    args = ap.parse_args(argv)
    if not args.submissions.is_dir():
        raise SystemExit(f"grade: SUBMISSIONS={args.submissions} is not a directory")
    if args.jobs < 1:
        raise SystemExit(f"grade: --jobs must be 1 or more, got {args.jobs}")
    grade_class(args.submissions, args.notebooks, args.cell_limit, args.time_limit, args.jobs)
    print(f"wrote {args.submissions / 'grades.csv'} and {args.submissions / 'feedback'}/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
