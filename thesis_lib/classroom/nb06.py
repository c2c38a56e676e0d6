"""Notebook 06 (the Kalman filter of the thesis and its tuning, §3.3, §5.3): widget, exercises.

The widget runs the thesis's three filters (the Appendix C sketch, ``form="thesis"``) with
the σ1, σ2 and R the student picks on a segment of BROAD trial 02 (real myon IMU, optical
motion capture as truth; Laidig et al. 2021, CC BY 4.0) and shows the output and its RMSE
against the motion capture. The exercises go from "change a number" to "write the filter".
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from thesis_lib.estimators import tuning
from thesis_lib.studies import kalman_tuning
from thesis_lib.data.datasets import DatasetError
from thesis_lib.classroom import core

__all__ = ["SEGMENT", "LEAD_IN_S", "segment_inputs", "kalman_on_segment", "show_kalman",
           "make_widget", "check_large_q_rmse", "check_scaling", "check_kalman_step",
           "study_grid", "plot_grid", "rmse_of", "train_mean", "rows_text", "cases_text"]

SEGMENT = kalman_tuning.FIG_WINDOW
"""Scored window (s) of BROAD trial 02: the slow roll swing to −175° of figures 32–35."""
LEAD_IN_S = 8.0
"""The filters start this long before the window (from the first measurement, §5.3.2)."""


@lru_cache(maxsize=1)
def segment_inputs() -> "tuning.FilterInputs":
    """Filter inputs of BROAD trial 02 from ``SEGMENT[0] − LEAD_IN_S`` to ``SEGMENT[1]``;
    ``mask`` selects the scored window (rows with optical truth only)."""
    full = tuning.broad_inputs(kalman_tuning.FIG_TRIAL)
    keep = (full.t >= SEGMENT[0] - LEAD_IN_S) & (full.t <= SEGMENT[1])
    t = full.t[keep]
    truth = full.truth[keep]
    mask = (t >= SEGMENT[0]) & np.all(np.isfinite(truth), axis=1)
    dt = full.dt if np.ndim(full.dt) == 0 else np.asarray(full.dt)[keep]
    return tuning.FilterInputs(name=full.name, t=t, z=full.z[keep], rate=full.rate[keep],
                               dt=dt, truth=truth, mask=mask,
                               note=full.note + f", {t[0]:.0f}–{t[-1]:.0f} s", meta=full.meta)


def kalman_on_segment(sigma1: float = 0.003, sigma2: float = 0.03, r_angle: float = 0.23 ** 2,
                      *, inputs: "tuning.FilterInputs | None" = None) -> core.Readout:
    """The thesis's filters (sketch form, roll/yaw wrapped) with σ1, σ2, R on the segment.

    Returns
    -------
    Readout
        ``rmse_deg`` (3,) of the filter and ``rmse_meas_deg`` (3,) of the raw acc/mag angles
        against the motion capture (roll, pitch, yaw) over the scored window; ``t``, ``est``,
        ``meas``, ``truth`` (N, 3) rad there; ``params`` (σ1, σ2, R).
    """
    inp = segment_inputs() if inputs is None else inputs
    est = tuning.run_filter(inp, sigma1, sigma2, r_angle, init="first")
    m = np.asarray(inp.mask, bool)
    return core.Readout(rmse_deg=np.degrees(tuning.rmse(est[m], inp.truth[m])),
                        rmse_meas_deg=np.degrees(tuning.rmse(inp.z[m], inp.truth[m])),
                        params=(float(sigma1), float(sigma2), float(r_angle)),
                        t=inp.t[m], est=est[m], meas=inp.z[m], truth=inp.truth[m])


def _for_plot(angle_rad: np.ndarray) -> np.ndarray:
    """Degrees, with a gap where a wrapped angle jumps by more than 180° (no vertical line)."""
    y = np.degrees(np.asarray(angle_rad, float))
    out = y.copy()
    out[1:][np.abs(np.diff(y)) > 180.0] = np.nan
    return out


def show_kalman(sigma1: float = 0.003, sigma2: float = 0.03, sqrt_r: float = 0.23
                ) -> core.Readout:
    """Widget view: roll of the filter, the accelerometer and the motion capture.

    ``sqrt_r`` is √R (rad; the sketch's 0.23): the filter gets ``R = sqrt_r²``. Returns the
    RMSEs only (the trajectories stay out of the printed readout).
    """
    import matplotlib.pyplot as plt

    res = kalman_on_segment(sigma1, sigma2, sqrt_r ** 2)
    f = res["rmse_deg"]
    fig, ax = plt.subplots(figsize=(9, 3.4))
    ax.plot(res["t"], _for_plot(res["meas"][:, 0]), lw=0.5, color="0.6",
            label=f"accelerometer (RMSE {res['rmse_meas_deg'][0]:.2f}°)")
    ax.plot(res["t"], _for_plot(res["truth"][:, 0]), lw=1.0, color="k", label="motion capture")
    ax.plot(res["t"], _for_plot(res["est"][:, 0]), lw=1.2, color="tab:red",
            label=f"Kalman (RMSE {f[0]:.2f}°)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("roll [deg]")
    ax.set_ylim(-200, 200)
    ax.legend(fontsize=8, loc="upper center", ncol=3)
    ax.set_title(f"BROAD trial 02, thesis filter: σ1 = {sigma1:.2g}, σ2 = {sigma2:.2g}, "
                 f"R = {sqrt_r:.2g}²; RMSE roll/pitch/yaw {f[0]:.2f} / {f[1]:.2f} / {f[2]:.2f}°",
                 fontsize=9)
    fig.tight_layout()
    core.close_figure(fig)
    return core.Readout(rmse_deg=res["rmse_deg"], rmse_meas_deg=res["rmse_meas_deg"],
                        params=res["params"])


def make_widget():
    """``interact`` over σ1, σ2 and √R: log sliders in tenth-decade steps through the
    thesis's 0.003, 0.03, 0.23, so that these and exercise 2's ten times larger values (0.03,
    0.3, 2.3) are slider positions."""
    from ipywidgets import FloatLogSlider

    def slider(name, value, below, above, fmt):
        lo = math.log10(value) - below
        return FloatLogSlider(value=value, base=10, min=lo, max=lo + below + above, step=0.1,
                              description=name, readout_format=fmt, continuous_update=False)

    return core.build_interact(show_kalman, sigma1=slider("σ1", 0.003, 3, 2, ".1e"),
                               sigma2=slider("σ2", 0.03, 4, 1.5, ".1e"),
                               sqrt_r=slider("√R (rad)", 0.23, 2, 1.5, ".2g"))


# ------------------------------------------------------------------------------- the study
def study_grid(full: bool) -> tuple[np.ndarray, np.ndarray]:
    """The (σ1, σ2) grid of the BROAD search: the full 20 × 20 (``full``, ``make reproduce``)
    or every other value, 10 × 10 — both contain the thesis's 0.003 and 0.03 exactly."""
    if full:
        return kalman_tuning.GRID_Q_ANGLE, kalman_tuning.GRID_Q_GYRO
    return kalman_tuning.GRID_Q_ANGLE[::2], kalman_tuning.GRID_Q_GYRO[::2]


def plot_grid(grid: "tuning.GridResult") -> None:
    """Train-mean RMSE over the (σ1, σ2) grid per axis, the best point and the thesis's."""
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 3, figsize=(13, 3.8))
    for a, ax in enumerate(axs):
        im = ax.pcolormesh(np.log10(grid.q_gyro), np.log10(grid.q_angle),
                           np.degrees(grid.mean[..., a]), shading="nearest", cmap="viridis")
        fig.colorbar(im, ax=ax, label="train-mean RMSE (deg)")
        s1, s2, _ = grid.best(a)
        ax.plot(np.log10(s2), np.log10(s1), "r*", ms=12, label="best")
        ax.plot(np.log10(0.03), np.log10(0.003), "wo", ms=7, label="thesis")
        ax.set_title(tuning.AXES[a])
        ax.set_xlabel("log10 σ2")
        ax.set_ylabel("log10 σ1")
    axs[0].legend(fontsize=8)
    fig.suptitle(f"BROAD trials 02 + 11: RMSE over the {grid.rmse.shape[1]} × "
                 f"{grid.rmse.shape[2]} (σ1, σ2) grid (R = 0.23²)", fontsize=10)
    fig.tight_layout()
    core.close_figure(fig)


def rmse_of(rows: list[dict], trial: str, method: str) -> np.ndarray:
    """(roll, pitch, yaw) RMSE (deg) of the row of ``trial`` (``"02"``) whose method starts
    with ``method`` in :func:`thesis_lib.studies.kalman_tuning.evaluate`'s table."""
    found = [r for r in rows if r["trial"] == trial and r["method"].startswith(method)]
    if len(found) != 1:
        raise KeyError(f"{len(found)} rows for trial {trial!r}, method {method!r}")
    return np.array([found[0]["roll"], found[0]["pitch"], found[0]["yaw"]])


def train_mean(rows: list[dict], method: str) -> np.ndarray:
    """Mean over the training trials of :func:`rmse_of`."""
    return np.mean([rmse_of(rows, t[:2], method) for t in kalman_tuning.TRAIN_TRIALS], axis=0)


def rows_text(rows: list[dict]) -> str:
    """:func:`thesis_lib.studies.kalman_tuning.evaluate`'s rows as an aligned table (degrees)."""
    out = [f"{'trial':5} {'split':8} {'method':48} {'roll':>7} {'pitch':>7} {'yaw':>7}"
           "   (RMSE, deg)"]
    for r in rows:
        out.append(f"{r['trial']:5} {r['split']:8} {r['method']:48} {r['roll']:7.2f} "
                   f"{r['pitch']:7.2f} {r['yaw']:7.2f}")
    return "\n".join(out)


def cases_text(cases: dict) -> str:
    """The tuning cases of figures 32–35: σ1, σ2, RMSE in the window, std left at rest."""
    out = [f"{'case':6} {'':32} {'σ1':>7} {'σ2':>6}   RMSE roll/pitch/yaw (deg)   "
           "std at rest (deg)"]
    for c, r in cases.items():
        rm, st = np.degrees(r.rmse_window), np.degrees(r.rest_std)
        out.append(f"{c:6} {r.label:32} {r.q_angle:7.4f} {r.q_gyro:6.3f}   "
                   + " ".join(f"{v:6.2f}" for v in rm) + "      "
                   + " ".join(f"{v:6.3f}" for v in st))
    r = next(iter(cases.values()))
    out.append(f"{'acc/mag alone':39}   " + " ".join(f"{v:6.2f}" for v in
                                                    np.degrees(r.rmse_meas_window))
               + "      " + " ".join(f"{v:6.3f}" for v in np.degrees(r.rest_std_meas)))
    return "\n".join(out)


# ------------------------------------------------------------------------------- exercises
@core.check("Set the widget's σ1 to 0.03 and σ2 to 0.3 (keep √R = 0.23) and read the "
            "filter's roll RMSE.",
            "The widget prints the filter's RMSE and the accelerometer's: the answer is the "
            "filter's, for roll, in degrees.",
            "Check the two sliders once more: σ1 = 0.03 and σ2 = 0.3 are ten times the final "
            "tuning.")
def check_large_q_rmse(answer) -> core.CheckResult:
    """Exercise 1: roll RMSE (deg) on the segment with figure 34's "Q too large" tuning
    (σ1 = 0.03, σ2 = 0.3, R = 0.23²)."""
    try:
        big, final = kalman_on_segment(0.03, 0.3), kalman_on_segment(0.003, 0.03)
    except DatasetError as err:
        return core.not_yet("this check", f"it needs BROAD trial 02: {err}")
    result = core.check_number(
        answer, float(big["rmse_deg"][0]), 0.05, "roll RMSE with σ1 = 0.03, σ2 = 0.3",
        unit="°", mistakes=[(float(final["rmse_deg"][0]), "that is the final tuning's RMSE "
                                                          "(σ1 = 0.003, σ2 = 0.03)"),
                            (float(big["rmse_deg"][1]), "that is the pitch's RMSE"),
                            (float(big["rmse_meas_deg"][0]), "that is the accelerometer's "
                                                             "RMSE, not the filter's")])
    if result:
        print(f"  final tuning {final['rmse_deg'][0]:.2f}°, accelerometer alone "
              f"{final['rmse_meas_deg'][0]:.2f}°: a large Q says 'the model is poor', so the "
              "filter follows the accelerometer, its linear accelerations included")
    return result


@core.check("Multiply all three sliders by 10 (σ1 0.03, σ2 0.3, √R 2.3) and compare the "
            "roll RMSE with the thesis's values: answer = the change in degrees.",
            "The answer is a difference of two RMSEs (after − before), not an RMSE.",
            "The gains depend on Q and R only through Q/R (apart from P0): what does that "
            "predict for the change?")
def check_scaling(answer) -> core.CheckResult:
    """Exercise 2: change of the roll RMSE (deg) when σ1, σ2 and √R are all multiplied by 10."""
    try:
        a = float(kalman_on_segment(0.003, 0.03, 0.23 ** 2)["rmse_deg"][0])
        b = float(kalman_on_segment(0.03, 0.3, 2.3 ** 2)["rmse_deg"][0])
    except DatasetError as err:
        return core.not_yet("this check", f"it needs BROAD trial 02: {err}")
    result = core.check_number(answer, b - a, 0.02, "change of the roll RMSE", unit="°",
                               mistakes=[(a, "that is the RMSE itself; the answer is its "
                                             "change"),
                                         (b, "that is the RMSE after scaling; the answer is "
                                             "the change")])
    if result:
        print(f"  roll RMSE {a:.3f}° → {b:.3f}°: the gains depend on Q and R only through Q/R "
              "(apart from the fixed P0, forgotten after a few steps), so only the ratios "
              "matter — which is why the search in section 6 keeps R fixed")
    return result


@core.check("Predict x̄ = A x + B u, P̄ = A P Aᵀ + Q with Q = diag(σ1², σ2²)·Δt; update "
            "K = P̄Hᵀ/(HP̄Hᵀ + R), x = x̄ + K (z − H x̄), P = (I − K H) P̄.",
            "The state is (angle, bias): the gyro rate minus the bias drives the angle, so "
            "A = [[1, −Δt], [0, 1]] and B = [Δt, 0]; H = [1, 0].",
            "Q is multiplied by Δt (Eq 3.26); the update uses the predicted x̄ and P̄, not "
            "the old x and P.")
def check_kalman_step(answer, n: int = 300, seed: int | None = None) -> core.CheckResult:
    """Exercise 3: ``f(x, P, z, rate, dt, sigma1, sigma2, r) -> (x, P)``, one predict + update
    of the 2-state filter as printed (Eq 3.24–3.31), over ``n`` steps of a fresh random
    synthetic motion, against the equations written out here."""
    refused = core.student_function(answer, "your filter step")
    if refused is not None:
        return refused
    rng = np.random.default_rng(seed)
    dt = float(rng.uniform(0.005, 0.03))
    s1, s2, r = (float(v) for v in rng.uniform([0.001, 0.01, 0.01], [0.01, 0.1, 0.1]))
    t = np.arange(n) * dt
    truth = rng.uniform(0.2, 0.8) * np.sin(2 * np.pi * rng.uniform(0.2, 0.6) * t)
    rate = np.gradient(truth, dt) + 0.05 + 0.01 * rng.standard_normal(n)
    z = truth + 0.03 * rng.standard_normal(n)
    A, H = np.array([[1.0, -dt], [0.0, 1.0]]), np.array([1.0, 0.0])
    ref_x, ref_P = np.zeros(2), np.diag([0.01, 0.01])
    x, P = ref_x.copy(), ref_P.copy()
    for k in range(n):
        xp = A @ ref_x + np.array([dt, 0.0]) * rate[k]
        Pp = A @ ref_P @ A.T + np.diag([s1 ** 2, s2 ** 2]) * dt
        K = Pp @ H / (H @ Pp @ H + r)
        ref_x, ref_P = xp + K * (z[k] - H @ xp), (np.eye(2) - np.outer(K, H)) @ Pp
        verdict, out = core.call_written(answer, "your filter step", check_kalman_step.hint,
                                         x.copy(), P.copy(), float(z[k]), float(rate[k]), dt,
                                         s1, s2, r)
        if verdict is not None:
            return verdict
        try:
            if len(out) != 2:
                raise ValueError
            x = np.asarray(out[0], float).reshape(2)
            P = np.asarray(out[1], float).reshape(2, 2)
        except (TypeError, ValueError, IndexError):
            return core.not_yet("your filter step", f"it returned {out!r}, not (x, P)")
        if not (np.allclose(x, ref_x, atol=1e-9) and np.allclose(P, ref_P, atol=1e-9)):
            what = ("the angle" if abs(x[0] - ref_x[0]) > 1e-9 else
                    "the bias" if abs(x[1] - ref_x[1]) > 1e-9 else "P")
            return core.not_yet("your filter step",
                                f"{what} differs from the printed equations"
                                + (" from the first step" if k == 0 else f" after {k} steps"),
                                hint="A = [[1, −Δt], [0, 1]], B = [Δt, 0]; Q is multiplied "
                                     "by Δt (Eq 3.26)")
    return core.right(f"{n} steps match the printed equations to 1e-9")
