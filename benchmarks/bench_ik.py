"""Inverse kinematics: Appendix B as it ran (sympy subs in the loop) vs the fast solvers.

Rows: one Case I solve (level base, θ0 = 0, goal (π/6, -π/6)) and the whole Case II loop
(71 base attitudes, restarting from the previous θ), for
(a) the thesis method the way the thesis ran it — symbolic expressions evaluated with
    ``subs`` at every iteration (:func:`thesis_lib.ik.solve_thesis_sympy`, few repeats);
(a') the same algorithm on floats (:func:`thesis_lib.ik.solve_thesis`);
(b) damped least squares (:func:`thesis_lib.ik.solve_dls`);
(c) the closed form (:func:`thesis_lib.ik.solve_closed_form`).
Times are medians of wall-clock repeats (``time.perf_counter``), CPython, one core.
Targets (CPython): closed form ≤ 20 µs per solve, DLS ≤ 200 µs per Case I solve.
"""
from __future__ import annotations

import statistics
import time

from thesis_lib import ik
from thesis_lib.kinematics import Arm

ARM = Arm()
TARGETS_US = {("Case I solve", "closed_form"): 20.0, ("Case I solve", "dls"): 200.0}


def _median_per_call(fn, calls: int, repeats: int):
    """Median over ``repeats`` of the mean time of ``calls`` calls (s), and the last result."""
    out = []
    res = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            res = fn()
        out.append((time.perf_counter() - t0) / calls)
    return statistics.median(out), res


def run(quick: bool = False) -> list[dict]:
    """Measure and return the table rows (``quick`` cuts repeats, for smoke tests)."""
    from thesis_lib.ik_sympy import thesis_symbolic_model

    t0 = time.perf_counter()
    thesis_symbolic_model()
    build = time.perf_counter() - t0

    goal, level = ik.CASE_I_GOAL, (0.0, 0.0, 0.0)
    methods = [
        ("thesis_sympy (a)", lambda: ik.solve_thesis_sympy(ARM, goal, level), 1, 3 if quick else 5,
         lambda: ik.run_case2(ARM, ik.solve_thesis_sympy), 1 if quick else 2),
        ("thesis_float (a')", lambda: ik.solve_thesis(ARM, goal, level), 20 if quick else 200,
         5, lambda: ik.run_case2(ARM, ik.solve_thesis), 5),
        ("dls", lambda: ik.solve_dls(ARM, goal, level), 200 if quick else 2000, 7,
         lambda: ik.run_case2(ARM, ik.solve_dls), 7),
        ("closed_form", lambda: ik.solve_closed_form(ARM, goal, level), 200 if quick else 5000,
         7, lambda: ik.run_case2(ARM, ik.solve_closed_form), 7),
    ]
    rows: list[dict] = []
    ref = {}
    for name, one, calls, reps, loop, loop_reps in methods:
        t_one, res = _median_per_call(one, calls, reps)
        t_loop, run2 = _median_per_call(loop, 1, loop_reps)
        for case, t, n_rep, iters, err in (
                ("Case I solve", t_one, reps, res.iterations, res.error),
                ("Case II loop (71 steps)", t_loop, loop_reps, int(run2.iterations.sum()),
                 float(run2.error.max()))):
            key = (case, name.split(" ")[0])
            ref.setdefault(case, t)
            target = TARGETS_US.get(key)
            rows.append({
                "case": case, "method": name, "median_us": t * 1e6, "repeats": n_rep,
                "updates": iters, "max_err_rad": err, "speedup_vs_a": ref[case] / t,
                "target_us": target,
                "pass": None if target is None else ("PASS" if t * 1e6 <= target else "FAIL"),
            })
    rows.append({"case": "sympy model build (once)", "method": "thesis_sympy (a)",
                 "median_us": build * 1e6, "repeats": 1})
    return rows


if __name__ == "__main__":
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run import format_table

    print(format_table(run()))
