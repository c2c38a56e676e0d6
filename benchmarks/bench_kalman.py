"""Kalman filter throughput (filter-steps/s) and a 20x20 (sigma1, sigma2) grid on one BROAD trial.

One "filter-step" is one predict+update of one 2-state filter (one axis, one parameter set).
Rows: the scalar ``AngleKalman.step`` (float64 and float32), ``run_batch`` with 1 and 400
parameter sets over 3 axes, filterpy's ``KalmanFilter``, and the tuning grid (20 x 20 parameter
sets x 3 axes over the whole of BROAD trial 02, RMSE accumulated on the fly), target <= 5 s.
Medians over repeats; this machine's 2 cores are shared, so numbers vary by tens of percent.
"""
from __future__ import annotations

import statistics
import time

import numpy as np

from thesis_lib.estimators import kalman as K

GRID_TARGET_S = 5.0


_CPU: list[float] = []


def _median_time(fn, repeats: int) -> float:
    """Median wall time; the median CPU time of this process goes to ``_CPU[-1]`` (on a
    shared machine wall > CPU tells that other jobs took the cores)."""
    times, cpu = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    _CPU.append(statistics.median(cpu))
    return statistics.median(times)


def _signals(n: int, axes: int = 3, seed: int = 0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.0035
    truth = 0.5 * np.sin(2 * np.pi * 0.2 * t)[:, None] * np.ones(axes)
    rate = np.gradient(truth, 0.0035, axis=0) + 0.02 + 0.01 * rng.standard_normal((n, axes))
    z = truth + 0.03 * rng.standard_normal((n, axes))
    return z, rate


def run() -> list[dict]:
    rows = []
    n = 20000
    z, rate = _signals(n)

    for dtype, name in ((np.float64, "float64"), (np.float32, "float32")):
        kf = K.AngleKalman(dtype=dtype)
        zz, rr = z[:, 0].tolist(), rate[:, 0].tolist()

        def scalar():
            kf.reset()
            for a, b in zip(zz, rr):
                kf.step(a, b, 0.0035)

        m = _median_time(scalar, 3)
        rows.append({"case": f"AngleKalman.step ({name}, thesis form)", "filters": 1,
                     "samples": n, "median_s": m, "cpu_s": _CPU[-1], "filter_steps_per_s": n / m,
                     "target": "", "pass": ""})

    for P in (1, 400):
        qa = np.full(P, 0.003) * np.linspace(0.5, 2, P)
        qg = np.full(P, 0.03)
        m = _median_time(lambda: K.run_batch(z, rate, 0.0035, qa, qg, 0.23 ** 2,
                                             wrap=[True, False, True]), 3)
        rows.append({"case": f"run_batch, {P} parameter set(s) x 3 axes", "filters": 3 * P,
                     "samples": n, "median_s": m, "cpu_s": _CPU[-1],
                     "filter_steps_per_s": 3 * P * n / m,
                     "target": "", "pass": ""})

    nf = 4000
    m = _median_time(lambda: K.run_filterpy(z[:nf, 0], rate[:nf, 0], 0.0035,
                                            form="thesis_corrected"), 3)
    rows.append({"case": "filterpy KalmanFilter (thesis_corrected)", "filters": 1, "samples": nf,
                 "median_s": m, "cpu_s": _CPU[-1], "filter_steps_per_s": nf / m, "target": "",
                 "pass": ""})

    from thesis_lib.data import datasets
    from thesis_lib.estimators import tuning
    from thesis_lib.studies import kalman_tuning
    trial = kalman_tuning.TRAIN_TRIALS[0]
    if datasets.available(trial):
        inp = tuning.broad_inputs(trial)
        N = len(inp.t)
        m = _median_time(lambda: tuning.grid_search([inp], kalman_tuning.GRID_Q_ANGLE,
                                                    kalman_tuning.GRID_Q_GYRO), 3)
        rows.append({"case": f"20x20 grid, BROAD {trial[:2]} (whole trial), 3 axes, RMSE",
                     "filters": 1200, "samples": N, "median_s": m, "cpu_s": _CPU[-1],
                     "filter_steps_per_s": 1200 * N / m, "target": f"<= {GRID_TARGET_S} s",
                     "pass": "PASS" if m <= GRID_TARGET_S else "FAIL"})
    else:
        rows.append({"case": f"20x20 grid, BROAD {trial[:2]}: data not found", "filters": 1200,
                     "samples": 0, "median_s": float("nan"), "cpu_s": float("nan"),
                     "filter_steps_per_s": float("nan"),
                     "target": f"<= {GRID_TARGET_S} s", "pass": "not run"})
    return rows
