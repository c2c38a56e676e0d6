"""Inverse kinematics: Appendix B as it ran (sympy subs in the loop) vs the fast solvers.

Rows: one Case I solve (level base, θ0 = 0, goal (π/6, -π/6)) and the whole Case II loop
(71 base attitudes, restarting from the previous θ), for
(a) the thesis method the way the thesis ran it — symbolic expressions evaluated with
    ``subs`` at every iteration (:func:`thesis_lib.arm.ik.solve_thesis_sympy`, few repeats);
(a') the same algorithm on floats (:func:`thesis_lib.arm.ik.solve_thesis`);
(b) damped least squares (:func:`thesis_lib.arm.ik.solve_dls`);
(c) the closed form (:func:`thesis_lib.arm.ik.solve_closed_form`).
Times are medians of wall-clock repeats (``time.perf_counter``), CPython, one core; sympy's
memo cache is emptied before each repeat of (a) (a repeated identical solve would hit it).
``per_solve_us`` divides a Case II loop by its steps (the loop's bookkeeping included); the
row "Case II solves only" times the closed-form calls alone over the Case II attitudes.
Targets (CPython): closed form ≤ 20 µs per solve (Case I, and per Case II solve), DLS
≤ 200 µs per Case I solve.
"""
from __future__ import annotations

import statistics
import time

from thesis_lib.arm import ik
from thesis_lib.studies import case2
from thesis_lib.arm.kinematics import Arm

ARM = Arm()
TARGETS_US = {"closed_form": 20.0, "dls": 200.0}
"""Targets per solve, µs (issue 2): closed form ≤ 20, fast iterative ≤ 200 (Case I)."""


def _median_per_call(fn, calls: int, repeats: int, setup=None):
    """Median over ``repeats`` of the mean time of ``calls`` calls (s), and the last result.

    ``setup`` (untimed) runs before each repeat.
    """
    out = []
    res = None
    for _ in range(repeats):
        if setup is not None:
            setup()
        t0 = time.perf_counter()
        for _ in range(calls):
            res = fn()
        out.append((time.perf_counter() - t0) / calls)
    return statistics.median(out), res


def run(quick: bool = False) -> list[dict]:
    """Measure and return the table rows (``quick`` cuts repeats, for smoke tests)."""
    from thesis_lib.arm.ik import clear_sympy_cache, thesis_symbolic_model

    t0 = time.perf_counter()
    thesis_symbolic_model()
    build = time.perf_counter() - t0

    goal, level = ik.CASE_I_GOAL, (0.0, 0.0, 0.0)
    methods = [
        # sympy's memo cache is emptied before each repeat: repeating the very same solve
        # would otherwise be ~3x cheaper than a loop meeting new values
        ("thesis_sympy (a)", lambda: ik.solve_thesis_sympy(ARM, goal, level), 1, 3 if quick else 5,
         lambda: case2.run_case2(ARM, ik.solve_thesis_sympy), 1 if quick else 2, clear_sympy_cache),
        ("thesis_float (a')", lambda: ik.solve_thesis(ARM, goal, level), 20 if quick else 200,
         5, lambda: case2.run_case2(ARM, ik.solve_thesis), 5, None),
        ("dls", lambda: ik.solve_dls(ARM, goal, level), 200 if quick else 2000, 7,
         lambda: case2.run_case2(ARM, ik.solve_dls), 7, None),
        ("closed_form", lambda: ik.solve_closed_form(ARM, goal, level), 200 if quick else 5000,
         7, lambda: case2.run_case2(ARM, ik.solve_closed_form), 7, None),
    ]
    rows: list[dict] = []
    ref = {}
    for name, one, calls, reps, loop, loop_reps, setup in methods:
        t_one, res = _median_per_call(one, calls, reps, setup)
        t_loop, run2 = _median_per_call(loop, 1, loop_reps, setup)
        n_steps = len(run2.k)
        for case, t, n_solves, n_rep, iters, err in (
                ("Case I solve", t_one, 1, reps, res.iterations, res.error),
                (f"Case II loop ({n_steps} steps)", t_loop, n_steps, loop_reps,
                 int(run2.iterations.sum()), float(run2.error.max()))):
            method = name.split(" ")[0]
            ref.setdefault(case, t)
            per_solve = t * 1e6 / n_solves
            # the whole loop (run_case2 bookkeeping included) is shown, not judged
            target = TARGETS_US.get(method) if n_solves == 1 else None
            rows.append({
                "case": case, "method": name, "median_us": t * 1e6, "per_solve_us": per_solve,
                "repeats": n_rep, "updates": iters, "max_err_rad": err,
                "speedup_vs_a": ref[case] / t, "target_us_per_solve": target,
                "pass": None if target is None else ("PASS" if per_solve <= target else "FAIL"),
            })
    # the closed-form target per solve, on the Case II attitudes (solver calls only)
    _, roll, pitch, yaw = case2.case2_base_trajectory()
    bases = [(float(r), float(p), float(y)) for r, p, y in zip(roll, pitch, yaw)]

    def cf_steps():
        th = (0.0, 0.0, 0.0)
        for b in bases:
            th = ik.solve_closed_form(ARM, goal, b, theta0=th).theta
        return th

    t_cf, _ = _median_per_call(cf_steps, 20 if quick else 200, 7)
    per = t_cf * 1e6 / len(bases)
    rows.append({"case": f"Case II solves only ({len(bases)} steps)", "method": "closed_form",
                 "median_us": t_cf * 1e6, "per_solve_us": per, "repeats": 7, "updates": 0,
                 "target_us_per_solve": TARGETS_US["closed_form"],
                 "pass": "PASS" if per <= TARGETS_US["closed_form"] else "FAIL"})
    rows.append({"case": "sympy model build (once)", "method": "thesis_sympy (a)",
                 "median_us": build * 1e6, "repeats": 1})
    return rows


if __name__ == "__main__":
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run import format_table

    print(format_table(run()))
