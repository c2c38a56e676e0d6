"""The Kalman-filter studies of §5.3: the thesis's tuning cases, the bias study, the RMSE study.

* :data:`THESIS_CASES` / :func:`tuning_cases` — figures 32–35: the thesis's (σ1, σ2) on a BROAD
  trial with motion-capture truth and on the sunsided rest recording (§5.3.1);
* :func:`disturbance_case` — figure 33's knock on seeded synthetic data;
* :func:`bias_dynamics`, :func:`bias_settling_vs_dt` — figure 36, the bias state (§5.3.2);
* :func:`evaluate` over a :func:`thesis_lib.estimators.tuning.grid_search` on :data:`GRID_Q_ANGLE` ×
  :data:`GRID_Q_GYRO` — the RMSE table of notebook 06 (trained on :data:`TRAIN_TRIALS`,
  reported on :data:`HELD_OUT_TRIALS` too).

The tools they use (filter inputs, RMSE, grid search) are :mod:`thesis_lib.estimators.tuning`.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from thesis_lib.estimators import kalman as K
from thesis_lib.sensors import attitude as sensors
from thesis_lib.data import synthetic
from thesis_lib.estimators.tuning import WRAP_RPY, FilterInputs, GridResult, angle_error, batch_rmse, broad_inputs, euler_rate_input, recording_inputs, rest_inputs, rmse, run_filter, settling_time

__all__ = [
    "TRAIN_TRIALS", "HELD_OUT_TRIALS", "THESIS_CASES", "FIG_TRIAL", "FIG_WINDOW", "CaseResult",
    "tuning_case", "tuning_cases", "DisturbanceResult", "disturbance_case", "BiasResult",
    "bias_dynamics", "bias_settling_vs_dt", "GRID_Q_ANGLE", "GRID_Q_GYRO", "evaluate",
]

TRAIN_TRIALS = ("02_undisturbed_slow_rotation_B", "11_undisturbed_slow_translation_B")
"""BROAD trials the tuning search sees."""
HELD_OUT_TRIALS = ("07_undisturbed_fast_rotation_B", "32_disturbed_attached_magnet_1cm")
"""BROAD trials reported separately, never seen by the search."""


THESIS_CASES: dict[str, dict] = {
    "fig32": dict(label="Q too small, no gyro (u = 0)", q_angle=0.0003, q_gyro=0.003,
                  use_gyro=False),
    "fig33": dict(label="Q too small, with gyro", q_angle=0.0003, q_gyro=0.003, use_gyro=True),
    "fig34": dict(label="Q too large", q_angle=0.03, q_gyro=0.3, use_gyro=True),
    "fig35": dict(label="final tuning", q_angle=0.003, q_gyro=0.03, use_gyro=True),
}
"""σ1, σ2 of §5.3.1 (the thesis's values; R = 0.23² throughout)."""

FIG_TRIAL = "02_undisturbed_slow_rotation_B"
"""BROAD trial shown in figures 32-35 (a hand-like slow rotation, real data with truth)."""
FIG_WINDOW = (48.0, 62.0)
"""Time window (s) of that trial shown: a roll swing of about -175..+10 deg at small pitch."""


@dataclass
class CaseResult:
    """One tuning case on real data: a BROAD window (with truth) and the sunsided rest data."""

    name: str
    label: str
    q_angle: float
    q_gyro: float
    use_gyro: bool
    t: np.ndarray
    meas: np.ndarray
    est: np.ndarray
    truth: np.ndarray
    rmse_window: np.ndarray
    rmse_meas_window: np.ndarray
    rest_t: np.ndarray
    rest_meas: np.ndarray
    rest_est: np.ndarray
    rest_std: np.ndarray
    rest_std_meas: np.ndarray


def _run_cases(inp: FilterInputs, names: Sequence[str], init: str) -> dict[str, np.ndarray]:
    """All cases in one batch: parameter sets × (gyro columns, zero-rate columns)."""
    qa = np.array([THESIS_CASES[c]["q_angle"] for c in names])
    qg = np.array([THESIS_CASES[c]["q_gyro"] for c in names])
    z = np.hstack([inp.z, inp.z])
    rate = np.hstack([inp.rate, np.zeros_like(inp.rate)])
    out = K.run_batch(z, rate, inp.dt, qa, qg, 0.23 ** 2, init=init, wrap=list(WRAP_RPY) * 2)
    return {c: out[:, i, 0:3] if THESIS_CASES[c]["use_gyro"] else out[:, i, 3:6]
            for i, c in enumerate(names)}


def tuning_cases(names: Sequence[str] | None = None, *, moving: FilterInputs | None = None,
                 rest: FilterInputs | None = None, window: tuple[float, float] = FIG_WINDOW,
                 rest_from: float = 20.0, init: str = "first") -> dict[str, CaseResult]:
    """Run :data:`THESIS_CASES` on BROAD (whole trial, scored in ``window``) and at rest.

    ``rest_std`` is the standard deviation of the filtered angles at rest after ``rest_from``
    s (noise left by the filter); ``init="first"`` (§5.3.2) so the start-up does not dominate.
    All cases run side by side in one batch per recording.
    """
    names = list(THESIS_CASES) if names is None else list(names)
    for c in names:
        if c not in THESIS_CASES:
            raise KeyError(f"unknown tuning case {c!r}; choose from {list(THESIS_CASES)}")
    moving = broad_inputs(FIG_TRIAL) if moving is None else moving
    rest = rest_inputs() if rest is None else rest
    est_all = _run_cases(moving, names, init)
    rest_all = _run_cases(rest, names, init)
    w = (moving.t >= window[0]) & (moving.t <= window[1])
    ok = w & np.all(np.isfinite(moving.truth), axis=1)
    r = rest.t >= rest_from
    out = {}
    for name in names:
        c = THESIS_CASES[name]
        est, rest_est = est_all[name], rest_all[name]
        out[name] = CaseResult(
            name=name, label=c["label"], q_angle=c["q_angle"], q_gyro=c["q_gyro"],
            use_gyro=c["use_gyro"], t=moving.t[w], meas=moving.z[w], est=est[w],
            truth=moving.truth[w], rmse_window=rmse(est[ok], moving.truth[ok]),
            rmse_meas_window=rmse(moving.z[ok], moving.truth[ok]), rest_t=rest.t,
            rest_meas=rest.z, rest_est=rest_est, rest_std=np.std(rest_est[r], axis=0),
            rest_std_meas=np.std(rest.z[r], axis=0))
    return out


def tuning_case(name: str, **kw) -> CaseResult:
    """One of :data:`THESIS_CASES` (see :func:`tuning_cases`)."""
    return tuning_cases([name], **kw)[name]


@dataclass
class DisturbanceResult:
    """Figure 33's disturbance on synthetic data (labelled synthetic)."""

    t: np.ndarray
    truth: np.ndarray
    meas: np.ndarray
    est: dict
    t_knock: float
    max_err_after: dict
    recovery: dict
    gyro_scale: str
    metadata: dict


def disturbance_case(gyro_scale: str = "conditioning", *, seed: int = 2016,
                     cases: Sequence[str] = ("fig33", "fig35", "fig34"), tol_deg: float = 1.0,
                     duration: float = 30.0) -> DisturbanceResult:
    """Roll with a knock at iteration 350 (``thesis_lib.data.synthetic.figure33_motion``, 20 Hz).

    ``gyro_scale="mpu6050"`` makes the counts those of a real MPU6050 at ±250 °/s, so the
    sketch's ``G/2500`` decodes 3.0× the true rate, as on the prototype. ``recovery[c]`` is
    the time after the knock until the roll error stays below ``tol_deg``.
    """
    model = synthetic.SensorModel(gyro_scale=gyro_scale)
    res = synthetic.generate(synthetic.figure33_motion(), duration, rate_hz=20.0, seed=seed,
                             model=model)
    inp = recording_inputs(res.recording, dt0=0.05)
    valid = np.asarray(res.recording.mag_valid, bool)
    truth = res.truth.angles[valid]
    t_knock = 350 * 0.05
    est, mx, rec = {}, {}, {}
    after = inp.t >= t_knock
    for c in cases:
        p = THESIS_CASES[c]
        e = run_filter(inp, p["q_angle"], p["q_gyro"], use_gyro=p["use_gyro"], init="first")
        est[c] = e
        err = np.degrees(np.abs(angle_error(e[:, 0], truth[:, 0])))
        mx[c] = float(err[after].max())
        rec[c] = settling_time(inp.t[after], err[after], tol=tol_deg, final=0.0) - t_knock
    return DisturbanceResult(t=inp.t, truth=truth, meas=inp.z, est=est, t_knock=t_knock,
                             max_err_after=mx, recovery=rec, gyro_scale=gyro_scale,
                             metadata=dict(res.recording.metadata))


@dataclass
class BiasResult:
    """Figure 36: the bias state at rest (real MPU6050, sunsided) for both initialisations."""

    t: np.ndarray
    rate: np.ndarray
    bias: dict
    angle: dict
    meas: np.ndarray
    settle: dict
    final_bias: np.ndarray


def bias_dynamics(rest: FilterInputs | None = None, *, duration: float = 40.0,
                  q_angle: float = 0.003, q_gyro: float = 0.03,
                  tol_frac: float = 0.1, tol_abs: float = np.radians(0.05)) -> BiasResult:
    """Bias estimate at rest, thesis tuning, ``init="zero"`` (the sketch) vs ``"first"``.

    ``settle[init]`` (3,): time after which the bias stays within ``tol_frac·|b| + tol_abs``
    of its final value (the mean of the bias over the whole rest recording's last 20 %).
    """
    rest = rest_inputs(max(duration, 120.0)) if rest is None else rest
    out_b, out_a, settle = {}, {}, {}
    for init in ("zero", "first"):
        r = run_filter(rest, q_angle, q_gyro, init=init, return_all=True)
        out_b[init], out_a[init] = r.bias, r.angle
    final = out_b["zero"][int(0.8 * len(rest.t)):].mean(axis=0)
    sel = rest.t <= duration
    for init in ("zero", "first"):
        settle[init] = np.array([settling_time(rest.t[sel], out_b[init][sel, a],
                                               tol=tol_frac * abs(final[a]) + tol_abs,
                                               final=final[a]) for a in range(3)])
    return BiasResult(t=rest.t[sel], rate=rest.rate[sel],
                      bias={k: v[sel] for k, v in out_b.items()},
                      angle={k: v[sel] for k, v in out_a.items()}, meas=rest.z[sel],
                      settle=settle, final_bias=final)


def bias_settling_vs_dt(dts: Sequence[float], *, bias: float = np.radians(4.5),
                        q_angle: float = 0.003, q_gyro: float = 0.03, r_angle: float = 0.23 ** 2,
                        tol_frac: float = 0.1, form: str = "thesis", horizon: float = 40.0
                        ) -> np.ndarray:
    """Settling time (s) of the bias state at rest vs a constant loop time ``DT``.

    Noise-free: angle 0, gyro reading the constant ``bias``; zero initialisation; each run
    lasts ``horizon`` s (``nan`` if the bias has not settled by then).

    Returns
    -------
    ndarray (len(dts),)
        Time after which the bias stays within ``tol_frac·|bias|`` of ``bias``.
    """
    out = []
    for dt in dts:
        n = int(np.ceil(horizon / dt))
        b = K.run_batch(np.zeros(n), np.full(n, bias), float(dt), q_angle, q_gyro, r_angle,
                        form=form, return_all=True).bias[:, 0]
        t = np.arange(1, n + 1) * dt
        out.append(settling_time(t, b, tol=tol_frac * abs(bias), final=bias))
    return np.array(out)


GRID_Q_ANGLE = 0.003 * 10.0 ** ((np.arange(20) - 10) / 5)
"""σ1 grid: 20 values, 5 per decade, 3e-5 … 0.19, containing the thesis's 0.003 exactly."""
GRID_Q_GYRO = 0.03 * 10.0 ** ((np.arange(20) - 14) / 3)
"""σ2 grid: 20 values, 3 per decade, 6.5e-7 … 1.4, containing the thesis's 0.03 exactly (below
~1e-4 the bias state is effectively frozen)."""


def evaluate(inputs: dict[str, FilterInputs], grid: GridResult, *,
             gyro_scale_error: float | None = None,
             r_measured: Sequence[float] | None = None) -> list[dict]:
    """RMSE table rows (degrees) for every trial in ``inputs``.

    Methods: acc/mag alone; the thesis filter and tuning as the sketch runs it (no wrap);
    the same with roll/yaw wrapped; with the sketch's gyro scale error; the per-axis and the
    common best tuning of ``grid``; and (beyond the thesis) Euler-rate input. ``split`` says
    whether the search saw the trial. With ``r_measured`` (3 variances, rad²) a row with the
    thesis's σ1, σ2 and that per-axis R is added. The variants run as extra columns of one
    batch (the filters of different columns are independent), up to 8 parameter sets × 12
    columns per trial.
    """
    scale = sensors.sketch_gyro_scale_error() if gyro_scale_error is None else gyro_scale_error
    th = K.THESIS_TUNING
    best = [grid.best(a) for a in range(3)]
    common = grid.best(None)
    qa_set = np.array([th["q_angle"], best[0][0], best[1][0], best[2][0], common[0]])
    qg_set = np.array([th["q_gyro"], best[0][1], best[1][1], best[2][1], common[1]])
    r_set = np.full(5, th["r_angle"])
    if r_measured is not None:
        rm = np.asarray(r_measured, float)
        if rm.shape != (3,) or np.any(rm <= 0):
            raise ValueError(f"r_measured must be 3 positive variances, got {r_measured!r}")
        qa_set = np.r_[qa_set, np.full(3, th["q_angle"])]
        qg_set = np.r_[qg_set, np.full(3, th["q_gyro"])]
        r_set = np.r_[r_set, rm]
    rows = []
    for name, inp in inputs.items():
        split = "train" if name in grid.trials else "held-out"
        m = np.asarray(inp.mask, bool)
        eul = euler_rate_input(inp).rate
        stacked = FilterInputs(
            name=inp.name, t=inp.t, z=np.tile(inp.z, (1, 4)),
            rate=np.hstack([inp.rate, inp.rate, inp.rate * scale, eul]), dt=inp.dt,
            truth=np.tile(inp.truth, (1, 4)), mask=m)
        wrap = [False] * 3 + list(WRAP_RPY) * 3
        r = batch_rmse(stacked, qa_set, qg_set, r_set, wrap=wrap)   # (5 or 8, 12)

        def row(method, r_rad):
            v = np.degrees(np.asarray(r_rad, float))
            rows.append({"trial": name[:2], "split": split, "method": method,
                         "roll": float(v[0]), "pitch": float(v[1]), "yaw": float(v[2])})

        row("acc/mag only (Eq 3.6, 3.7, 3.11)", rmse(inp.z[m], inp.truth[m]))
        row("sketch as written (thesis tuning, no wrap)", r[0, 0:3])
        row("thesis filter + tuning (roll/yaw wrapped)", r[0, 3:6])
        row(f"  same, gyro x{scale:.2f} (sketch's G/2500)", r[0, 6:9])
        row("tuned per axis (grid on train)", [r[1, 3], r[2, 4], r[3, 5]])
        row("tuned, one (s1, s2) for all axes", r[4, 3:6])
        if r_measured is not None:
            row("thesis s1, s2 with R = measured variance", [r[5, 3], r[6, 4], r[7, 5]])
        row("beyond thesis: Euler-rate input, thesis tuning", r[0, 9:12])
        row("beyond thesis: Euler-rate input, tuned per axis", [r[1, 9], r[2, 10], r[3, 11]])
    return rows
