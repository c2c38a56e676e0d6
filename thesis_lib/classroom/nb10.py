"""Notebook 10 (orientation estimators): the lesson's runs of the teaching filters
(:mod:`thesis_lib.estimators.orientation.teaching`) on BROAD, the thesis filter's failures on
BROAD segments, the comparison plots, the two widgets and the exercises' checks.

Every ``*_demo`` function is plain (numbers, no figure) and is what the tests call; the
``show_*`` functions draw what it returns.
"""
from __future__ import annotations

import math
import os

import numpy as np

from thesis_lib.core import hardware
from thesis_lib.estimators import kalman
from thesis_lib.sensors import attitude as sensors
from thesis_lib.data.datasets import YAW_NWU_TO_ENU
from thesis_lib.data import datasets
from thesis_lib.estimators.orientation import error_angles, estimate, qfilter, quat, teaching
from thesis_lib.studies import estimators as study
from thesis_lib.classroom import core

__all__ = ["TRANSLATION_TRIAL", "NEEDED", "TEACHING_FILTERS", "lesson_segment", "filters_demo",
           "show_filters", "rest_demo", "reference_demo", "show_filter", "make_filter_widget",
           "full_run", "gimbal_demo", "euler_rate_demo", "wrap_demo", "magnet_demo",
           "linear_acc_demo", "show_demo", "comparison_rows", "table_text", "show_comparison",
           "error_traces", "show_errors", "make_widget", "check_total_error",
           "check_thesis_yaw_rate"]


def full_run() -> bool:
    """``nbsetup.FULL_RUN`` (env ``THESIS_FULL_RUN=1``)."""
    from thesis_lib import nbsetup

    flag = getattr(nbsetup, "FULL_RUN", None)
    if flag is None:
        flag = os.environ.get("THESIS_FULL_RUN", "").lower() in ("1", "true", "yes", "on")
    return bool(flag)


def _deg(x):
    return np.degrees(np.asarray(x, float))


def _window(t, centre, half):
    return (t >= centre - half) & (t <= centre + half)


# --------------------------------------------------------------------------- teaching filters

TRANSLATION_TRIAL = ("15_undisturbed_fast_translation_A"
                     if "15_undisturbed_fast_translation_A" in datasets.REGISTRY
                     else "11_undisturbed_slow_translation_B")
"""The lesson's translation case: BROAD's fast translation (trial 15) where the registry has
it, else the slow one (trial 11)."""

NEEDED = tuple(sorted({*study.TUNE_TRIALS, *study.HELDOUT_TRIALS, TRANSLATION_TRIAL}))
"""The BROAD trials the notebook reads (for ``nbsetup.require``)."""

TEACHING_FILTERS = {
    "gyro only": lambda g, a, m, r, s: teaching.gyro_only(g, r, teaching.initial(a[0], m[0])),
    "complementary": lambda g, a, m, r, s: teaching.complementary(g, a, m, r, tau_acc=2.0 / s,
                                                                  tau_mag=5.0 / s),
    "mahony": lambda g, a, m, r, s: teaching.mahony(g, a, m, r, k_p=1.0 * s, k_i=0.3 * s),
    "madgwick": lambda g, a, m, r, s: teaching.madgwick(g, a, m, r, beta=0.041 * s),
}
"""Name → ``f(gyr, acc, mag, rate_hz, gain_scale)``: the teaching filters with their default
gains times ``gain_scale`` (complementary: 1/τ; Mahony: k_p and k_i; Madgwick: β)."""


def lesson_segment(trial: str | None = None, decimate: int = 6, move_s: float = 30.0) -> dict:
    """The start of a trial up to ``move_s`` s into its movement phase, every ``decimate``-th
    sample: the rest before the movement lets every filter settle first."""
    data = study.trial_data(trial or TRANSLATION_TRIAL, decimate)
    tr = data.trial
    t = tr.t[::decimate]
    moving = tr.movement[::decimate]
    end = int(np.searchsorted(t, t[moving][0] + move_s))
    truth = tr.quat[::decimate][:end]
    return {"name": tr.name, "t": t[:end], "gyr": data.gyr[:end], "acc": data.acc[:end],
            "mag": data.mag[:end], "rate_hz": data.rate_hz, "truth": truth,
            "scored": moving[:end] & np.isfinite(truth).all(axis=1)}


def _rms_deg(e: np.ndarray, m: np.ndarray) -> float:
    return float(_deg(np.sqrt(np.mean(e[m] ** 2))))


def filters_demo(trial: str | None = None, names=tuple(TEACHING_FILTERS), gain_scale: float = 1.0,
                 decimate: int = 6, move_s: float = 30.0, reference=("onboard", "vqf")) -> dict:
    """The teaching filters (and, for reference, the onboard filter and VQF) on
    :func:`lesson_segment`: inclination and heading error traces (deg) and their RMSEs over the
    movement."""
    seg = lesson_segment(trial, decimate, move_s)
    g, a, m, r = seg["gyr"], seg["acc"], seg["mag"], seg["rate_hz"]
    qs = {n: TEACHING_FILTERS[n](g, a, m, r, gain_scale) for n in names}
    qs.update({n: estimate(n, g, a, m, r) for n in reference})
    out = {"trial": seg["name"], "t": seg["t"], "scored": seg["scored"], "inclination": {},
           "heading": {}, "rms_deg": {},
           "lin_acc": np.abs(np.linalg.norm(a, axis=1) - 9.81)}
    for n, q in qs.items():
        e = error_angles(q, seg["truth"])
        out["inclination"][n], out["heading"][n] = _deg(e["inclination"]), _deg(e["heading"])
        out["rms_deg"][n] = {k: _rms_deg(e[k], seg["scored"]) for k in ("inclination", "heading")}
    return out


def show_filters(demo: dict, kind: str = "inclination") -> dict:
    """Error traces of :func:`filters_demo` (``kind``: ``"inclination"`` or ``"heading"``),
    with the linear acceleration |‖a‖ − g| underneath; returns the RMSEs."""
    import matplotlib.pyplot as plt

    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 4.2), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1]})
    for i, (n, e) in enumerate(demo[kind].items()):
        ax.plot(demo["t"], e, f"C{i}", lw=0.8, label=n)
    ax.set_ylabel(f"{kind} error (°)")
    ax.set_yscale("log")
    ax.set_ylim(0.05, 90)
    ax.legend(fontsize=7, ncol=3)
    ax.set_title(demo["trial"])
    ax2.plot(demo["t"], demo["lin_acc"], "k", lw=0.5)
    ax2.set_ylabel("|‖a‖−g|\n(m/s²)")
    ax2.set_xlabel("t (s)")
    core.close_figure(fig)
    return {n: round(v[kind], 2) for n, v in demo["rms_deg"].items()}


def rest_demo(trial: str = "broad05", decimate: int = 6) -> dict:
    """Rest detection (:func:`teaching.rest_detect`) against VQF's own, and the gyro bias read
    off the rests against VQF's estimate (°/s)."""
    from vqf import VQF

    data = study.trial_data(trial, decimate)
    rest = teaching.rest_detect(data.gyr, data.acc, data.rate_hz)
    vqf_out = VQF(1.0 / data.rate_hz).updateBatch(data.gyr, data.acc, data.mag)
    return {"t": data.trial.t[::decimate], "rest": rest, "gyr": _deg(data.gyr),
            "agreement": float(np.mean(rest == vqf_out["restDetected"].astype(bool))),
            "rest_fraction": float(rest.mean()),
            "bias_deg_s": _deg(data.gyr[rest].mean(axis=0)),
            "vqf_bias_deg_s": _deg(vqf_out["bias"][-1])}


def reference_demo(trial: str = "broad02", seconds: float = 20.0) -> dict:
    """The onboard filter's numpy mirror (:func:`qfilter.reference`, float64) against its C
    (:func:`qfilter.run`, float32, the firmware's code) on the first ``seconds`` of a trial at
    47.6 Hz: the largest angle between them (deg)."""
    data = study.trial_data(trial, 6)
    n = int(seconds * data.rate_hz)
    args = (data.gyr[:n], data.acc[:n] / hardware.STANDARD_GRAVITY, data.mag[:n], 1.0 / data.rate_hz)
    q_c, q_py = qfilter.run(*args), qfilter.reference(*args)
    return {"samples": n, "max_deg": float(_deg(quat.angle(quat.multiply(q_c, quat.conjugate(q_py))).max()))}


def show_filter(name: str = "complementary", gain_scale: float = 1.0,
                trial: str | None = None) -> core.Readout:
    """Widget view: one teaching filter with its gains scaled, beside the onboard filter, on
    :func:`lesson_segment` of ``trial``; returns the RMSEs it shows (deg)."""
    d = filters_demo(trial, names=(name,), gain_scale=gain_scale, reference=("onboard",))
    show_filters(d)
    return core.Readout({f"{n} {k} RMSE": v[k] for n, v in d["rms_deg"].items()
                         for k in ("inclination", "heading")})


def make_filter_widget():
    """``interact`` over the teaching filter, a gain scale (0.1× to 10× its default, log) and
    the trial (the translation case, slow and fast rotation)."""
    from ipywidgets import Dropdown, FloatLogSlider

    trials = [(f"{t[:2]} {t[3:].replace('_', ' ')}", t) for t in
              (TRANSLATION_TRIAL, "02_undisturbed_slow_rotation_B", "07_undisturbed_fast_rotation_B")]
    return core.build_interact(
        show_filter,
        name=Dropdown(options=[n for n in TEACHING_FILTERS if n != "gyro only"],
                      value="complementary", description="filter"),
        gain_scale=FloatLogSlider(value=1.0, base=10, min=-1, max=1, step=0.1,
                                  description="gain ×", continuous_update=False),
        trial=Dropdown(options=trials, value=TRANSLATION_TRIAL, description="trial"))


# --------------------------------------------------------------------------- failures

def gimbal_demo(trial: str = "broad02", half_s: float = 4.0) -> dict:
    """Near pitch ±90° the accelerometer's roll (Eq 3.7, atan2 of two components that both
    vanish) and the magnetometer's yaw (Eq 3.11) lose their meaning: around the trial's
    steepest moment, the measured roll/yaw against the truth and the thesis filter's error."""
    data = study.trial_data(trial, 1)
    tr = data.trial
    ok = tr.valid & tr.movement
    k0 = int(np.nanargmax(np.where(ok, np.abs(tr.pitch), -1)))
    w = _window(tr.t, tr.t[k0], half_s)
    z = sensors.attitude_from_acc_mag(tr.acc[w], tr.mag[w])
    z[:, 2] = kalman.wrap_angle(z[:, 2] + YAW_NWU_TO_ENU)
    q = estimate("thesis", data.gyr, data.acc, data.mag, data.rate_hz)[w]
    e = error_angles(q, tr.quat[w])["total"]
    return {"t": tr.t[w], "pitch": tr.pitch[w], "roll": tr.roll[w], "yaw": tr.yaw[w],
            "roll_meas": z[:, 0], "yaw_meas": z[:, 2], "thesis_err": e,
            "max_pitch_deg": float(_deg(abs(tr.pitch[k0]))),
            "roll_meas_err_deg": float(np.nanmax(np.abs(_deg(kalman.wrap_angle(z[:, 0] - tr.roll[w])))))}


def euler_rate_demo(trial: str = "broad02", seconds: float = 3.0) -> dict:
    """Gyro only, from the truth: adding ``gx, gy, gz`` to roll, pitch, yaw (what the thesis's
    three filters do between measurements) against integrating them as body rates
    (``q ← q ⊗ exp(ω Δt/2)``), on the 3-s window (|pitch| < 60° throughout) where the two part
    most."""
    data = study.trial_data(trial, 1)
    tr = data.trial
    dt = 1.0 / data.rate_hz
    n = int(seconds * data.rate_hz)
    starts = np.flatnonzero(tr.movement & tr.valid)[::n // 2]
    best, finals = None, []
    for s in starts[:-2]:
        sl = slice(s, s + n)
        # away from pitch +-90 deg (that is 2.1's failure, not this one)
        if not tr.valid[sl].all() or np.abs(tr.pitch[sl]).max() > math.radians(60.0):
            continue
        g = tr.gyr[sl]
        rpy = np.array([tr.roll[s], tr.pitch[s], tr.yaw[s]]) + np.cumsum(g * dt, axis=0)
        q_e = quat.from_zyx(rpy[:, 0], rpy[:, 1], rpy[:, 2])
        q_b = qfilter.run(g, np.tile([0.0, 0.0, 1.0], (n, 1)), None, dt, acc_gate=0.0,
                          rest_gyr=0.0)
        q_b = quat.multiply(tr.quat[s], q_b)
        err_e = error_angles(q_e, tr.quat[sl])["total"]
        err_b = error_angles(q_b, tr.quat[sl])["total"]
        finals.append((err_e[-1], err_b[-1]))
        if best is None or err_e[-1] - err_b[-1] > best["gap"]:
            best = {"t": tr.t[sl] - tr.t[s], "euler_err": err_e, "body_err": err_b,
                    "gap": float(err_e[-1] - err_b[-1]), "t0": float(tr.t[s])}
    best["euler_final_deg"] = float(_deg(best["euler_err"][-1]))
    best["body_final_deg"] = float(_deg(best["body_err"][-1]))
    best["median_final_deg"] = tuple(float(v) for v in _deg(np.median(finals, axis=0)))
    return best


def wrap_demo(trial: str = "broad05", half_s: float = 6.0) -> dict:
    """The yaw filter of the sketch without the wrap (a heading crossing ±180° makes a 2π
    innovation) against the firmware's wrapped one, around the trial's first crossing."""
    data = study.trial_data(trial, 1)
    tr = data.trial
    z = sensors.attitude_from_acc_mag(tr.acc, tr.mag)[:, 2]
    cross = np.flatnonzero(np.abs(np.diff(z)) > 5.0)
    cross = cross[tr.movement[cross]]
    k0 = int(cross[0])
    yaws = {}
    for wrap in (False, True):
        yaws[wrap] = kalman.AngleKalman(wrap=wrap).run(z, tr.gyr[:, 2], 1.0 / data.rate_hz)
    w = _window(tr.t, tr.t[k0], half_s)
    truth = kalman.wrap_angle(tr.yaw[w] - YAW_NWU_TO_ENU)
    err = {k: np.abs(_deg(kalman.wrap_angle(v[w] - truth))) for k, v in yaws.items()}
    return {"t": tr.t[w], "truth": truth, "meas": z[w], "nowrap": yaws[False][w],
            "wrap": kalman.wrap_angle(yaws[True][w]), "nowrap_max_err_deg": float(np.nanmax(err[False])),
            "wrap_max_err_deg": float(np.nanmax(err[True]))}


def magnet_demo(trial: str = "broad31") -> dict:
    """A magnet in the room: the heading Eq 3.11 gives with the **true** tilt (so only the
    field is to blame), the thesis filter's and the onboard filter's heading errors, and where
    the onboard filter rejected the field."""
    data = study.trial_data(trial, 1)
    tr = data.trial
    ok = tr.valid
    yaw = np.full(len(tr.t), np.nan)
    yaw[ok] = sensors.heading_from_mag(tr.mag[ok], tr.roll[ok], tr.pitch[ok]) + YAW_NWU_TO_ENU
    q_meas = quat.from_zyx(tr.roll, tr.pitch, yaw)
    q_th = estimate("thesis", data.gyr, data.acc, data.mag, data.rate_hz)
    q_on, _, flags = qfilter.run(data.gyr, data.acc / hardware.STANDARD_GRAVITY, data.mag, 1.0 / data.rate_hz,
                                 return_all=True)
    h = {k: error_angles(v, tr.quat)["heading"] for k, v in
         (("Eq 3.11, true tilt", q_meas), ("thesis", q_th), ("onboard", q_on))}
    m = tr.movement & ok
    return {"t": tr.t, "heading_err": h, "rejected": (flags & qfilter.FLAG_MAG_REJECTED) > 0,
            "field_norm": np.linalg.norm(tr.mag, axis=1),
            "rms_deg": {k: float(_deg(np.sqrt(np.mean(v[m] ** 2)))) for k, v in h.items()}}


def linear_acc_demo(trial: str = "broad27", half_s: float = 15.0) -> dict:
    """Translation without rotation: the accelerometer's tilt (Eq 3.6–3.7) takes the linear
    acceleration for gravity; the thesis filter follows it, the onboard filter's earth-frame
    low-pass averages it out."""
    data = study.trial_data(trial, 1)
    tr = data.trial
    z = sensors.attitude_from_acc_mag(tr.acc, tr.mag)
    q_meas = quat.from_zyx(z[:, 0], z[:, 1], tr.yaw)       # the true heading: tilt only
    q_th = estimate("thesis", data.gyr, data.acc, data.mag, data.rate_hz)
    q_on = estimate("onboard", data.gyr, data.acc, data.mag, data.rate_hz)
    inc = {k: error_angles(v, tr.quat)["inclination"] for k, v in
           (("accelerometer", q_meas), ("thesis", q_th), ("onboard", q_on))}
    m = tr.movement & tr.valid
    centre = tr.t[m][len(tr.t[m]) // 2]
    w = _window(tr.t, centre, half_s)
    return {"t": tr.t[w], "inclination_err": {k: v[w] for k, v in inc.items()},
            "lin_acc": np.abs(np.linalg.norm(tr.acc[w], axis=1) - 9.81),
            "rms_deg": {k: float(_deg(np.sqrt(np.nanmean(v[m] ** 2)))) for k, v in inc.items()}}


def show_demo(name: str, demo: dict | None = None) -> dict:
    """Draw one of the five demos (``"gimbal"``, ``"euler_rate"``, ``"wrap"``, ``"magnet"``,
    ``"linear_acc"``); returns its numbers."""
    import matplotlib.pyplot as plt

    funcs = {"gimbal": gimbal_demo, "euler_rate": euler_rate_demo, "wrap": wrap_demo,
             "magnet": magnet_demo, "linear_acc": linear_acc_demo}
    d = funcs[name]() if demo is None else demo
    fig, ax = plt.subplots(figsize=(8, 3.4))
    if name == "gimbal":
        ax.plot(d["t"], _deg(d["pitch"]), "k", label="true pitch")
        ax.plot(d["t"], _deg(d["roll"]), "C0", label="true roll")
        ax.plot(d["t"], _deg(d["roll_meas"]), "C0.", ms=1, label="roll from acc (Eq 3.7)")
        ax.plot(d["t"], _deg(d["thesis_err"]), "C3", label="thesis filter: total error")
    elif name == "euler_rate":
        ax.plot(d["t"], _deg(d["euler_err"]), "C3", label="gyro added to Euler angles")
        ax.plot(d["t"], _deg(d["body_err"]), "C2", label="gyro as body rates (quaternion)")
        ax.set_xlabel(f"s after t = {d['t0']:.1f} s")
    elif name == "wrap":
        ax.plot(d["t"], _deg(d["truth"]), "k", label="true yaw (NWU)")
        ax.plot(d["t"], _deg(d["meas"]), "C7.", ms=1, label="Eq 3.11")
        ax.plot(d["t"], _deg(d["nowrap"]), "C3", label="sketch's filter (no wrap)")
        ax.plot(d["t"], _deg(d["wrap"]), "C2--", label="firmware's filter (wrapped)")
    elif name == "magnet":
        for k, c in (("Eq 3.11, true tilt", "C7"), ("thesis", "C3"), ("onboard", "C2")):
            ax.plot(d["t"], _deg(d["heading_err"][k]), c, lw=0.8, label=f"{k} heading error")
        ax.fill_between(d["t"], 0, 1, where=d["rejected"], color="C1", alpha=0.15,
                        transform=ax.get_xaxis_transform(), label="onboard: field rejected")
    else:
        for k, c in (("accelerometer", "C7"), ("thesis", "C3"), ("onboard", "C2")):
            ax.plot(d["t"], _deg(d["inclination_err"][k]), c, lw=0.8, label=f"{k} tilt error")
    ax.set_ylabel("deg")
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title(name.replace("_", " "))
    core.close_figure(fig)
    return d


# --------------------------------------------------------------------------- comparison

SLOW = ("thesis", "madgwick", "mahony")
"""Python loops per sample: at 285.7 Hz only in the full run."""


def comparison_rows(full: bool | None = None) -> list[dict]:
    """Every estimator on every trial at 47.6 Hz; at 285.7 Hz all but the per-sample Python
    loops (:data:`SLOW`) unless ``full`` (default :func:`full_run`)."""
    full = full_run() if full is None else full
    skip = () if full else tuple((e, 1) for e in SLOW)
    return study.comparison(skip=skip)


def table_text(rows: list[dict], rate: str) -> str:
    """Total RMSE (deg) per trial (rows) and estimator (columns) at one rate, plain text."""
    ests = [e for e in study.ESTIMATOR_NAMES if any(r["estimator"] == e for r in rows)]
    trials = sorted({r["trial"] for r in rows})
    by = {(r["estimator"], r["trial"], r["rate"]): r["total"] for r in rows}
    lines = [f"{'trial':<40}" + "".join(f"{e:>9}" for e in ests) + "  onboard/vqf"]
    for t in trials:
        vals = [by.get((e, t, rate)) for e in ests]
        cells = "".join(f"{v:9.2f}" if v is not None else f"{'-':>9}" for v in vals)
        ratio = by.get(("onboard", t, rate), math.nan) / by.get(("vqf", t, rate), math.nan)
        tag = " (tune)" if t in study.TUNE_TRIALS else ""
        lines.append(f"{t[:33] + tag:<40}{cells}  {ratio:11.2f}")
    return "\n".join(lines)


def show_comparison(rows: list[dict]) -> None:
    """Bars of total RMSE per trial and estimator, one panel per rate (log scale)."""
    import matplotlib.pyplot as plt

    rates = list(study.DECIMATIONS.values())
    trials = sorted({r["trial"] for r in rows})
    fig, axes = plt.subplots(len(rates), 1, figsize=(9, 6), sharex=True)
    for ax, rate in zip(axes, rates):
        for i, e in enumerate(study.ESTIMATOR_NAMES):
            vals = [next((r["total"] for r in rows if r["estimator"] == e and r["trial"] == t
                          and r["rate"] == rate), np.nan) for t in trials]
            ax.bar(np.arange(len(trials)) + (i - 2.5) * 0.13, vals, 0.13, label=e)
        ax.set_yscale("log")
        ax.set_ylabel(f"total RMSE (°)\n{rate}")
    axes[-1].set_xticks(np.arange(len(trials)), [t[:2] for t in trials])
    axes[-1].set_xlabel("BROAD trial")
    axes[0].legend(ncol=6, fontsize=7)
    core.close_figure(fig)


# --------------------------------------------------------------------------- widget

def error_traces(trial: str = "broad07", estimator: str = "onboard", decimate: int = 6) -> core.Readout:
    """Heading and inclination error over the trial of ``estimator`` and of VQF (deg)."""
    data = study.trial_data(trial, decimate)
    tr = data.trial
    out = core.Readout(trial=tr.name, estimator=estimator, rate_hz=round(data.rate_hz, 1))
    truth = tr.quat[::decimate]
    m = tr.movement[::decimate] & np.isfinite(truth).all(axis=1)
    for name in (estimator, "vqf"):
        e = error_angles(estimate(name, data.gyr, data.acc, data.mag, data.rate_hz), truth)
        out[f"{name}_heading"] = _deg(e["heading"])
        out[f"{name}_inclination"] = _deg(e["inclination"])
        out[f"{name}_total_rmse"] = float(_deg(np.sqrt(np.mean(e["total"][m] ** 2))))
    out["t"] = tr.t[::decimate]
    return out


def show_errors(trial: str = "broad07", estimator: str = "onboard", decimate: int = 6) -> core.Readout:
    """Widget view of :func:`error_traces`; returns the RMSEs it shows."""
    import matplotlib.pyplot as plt

    d = error_traces(trial, estimator, decimate)
    fig, axes = plt.subplots(2, 1, figsize=(8, 4), sharex=True)
    for ax, kind in zip(axes, ("heading", "inclination")):
        ax.plot(d["t"], d[f"vqf_{kind}"], "C7", lw=0.7, label="vqf")
        ax.plot(d["t"], d[f"{estimator}_{kind}"], "C3", lw=0.7, label=estimator)
        ax.set_ylabel(f"{kind} (°)")
    axes[0].legend(fontsize=7)
    axes[0].set_title(f"{d['trial']} at {d['rate_hz']} Hz")
    axes[1].set_xlabel("t (s)")
    core.close_figure(fig)
    return core.Readout({k: v for k, v in d.items() if k.endswith("rmse")})


def make_widget():
    """``interact`` over trial, estimator and rate."""
    from ipywidgets import Dropdown

    trials = [f"broad{t[:2]}" for t in study.TUNE_TRIALS + study.HELDOUT_TRIALS]
    return core.build_interact(
        show_errors,
        trial=Dropdown(options=sorted(trials), value="broad07", description="trial"),
        estimator=Dropdown(options=[e for e in study.ESTIMATOR_NAMES if e != "vqf"],
                           value="onboard", description="estimator"),
        decimate=Dropdown(options=[("285.7 Hz", 1), ("47.6 Hz", 6)], value=6,
                          description="rate"))


# --------------------------------------------------------------------------- exercises

@core.check("build q_e = R_z(20°) ⊗ R_x(10°) with orientation.quat.from_axis_angle and "
            "take its rotation angle; it is not 20 + 10",
            "The rotation angle t of a unit quaternion q = (w, x, y, z) has cos(t/2) = w.",
            "The w of a product of two rotations about perpendicular axes is the product of "
            "their w's.")
def check_total_error(answer) -> core.CheckResult:
    """Exercise 1: total error (deg) of ``q_e = R_z(20°) ⊗ R_x(10°)`` (heading 20°,
    inclination 10°)."""
    a, b = math.radians(20.0), math.radians(10.0)
    expected = math.degrees(2 * math.acos(math.cos(a / 2) * math.cos(b / 2)))
    return core.check_number(answer, expected, 0.05, "total error", "cos(total/2) = "
                             "cos(heading/2)·cos(inclination/2) for this pair, so the angles "
                             "add like sides of a right spherical triangle", "°",
                             mistakes=[(30.0, "rotation angles do not add"),
                                       (10.0, "that is the inclination alone"),
                                       (20.0, "that is the heading alone"),
                                       (expected / 2, "that is half the angle: cos(t/2) = w")])


@core.check("write the body rates of a pure turn about the vertical, ω = R(roll)ᵀ (0, 0, ψ̇), "
            "and read off the z component",
            "The gyro measures in the body frame; rolled by 60°, the body z axis is no longer "
            "vertical.",
            "Only the part of the earth-vertical rate along the body z axis reaches g_z: a "
            "projection, the cosine of the angle between the two axes.")
def check_thesis_yaw_rate(answer) -> core.CheckResult:
    """Exercise 2: at roll 60°, pitch 0, a turn of 10 °/s about the vertical: the rate (°/s)
    the thesis's yaw filter integrates (its ``gz``)."""
    roll = math.radians(60.0)
    return core.check_number(answer, 10.0 * math.cos(roll), 0.05,
                             "yaw rate the thesis integrates",
                             "the gyro measures body rates: gz = ψ̇ cos(roll) = 5 °/s, and the "
                             "other 8.7 °/s appear on gy, which the thesis adds to its pitch",
                             " °/s",
                             mistakes=[(10.0, "that is the rate about the vertical; the gyro "
                                              "measures about the body axes"),
                                       (10.0 * math.sin(roll), "that is the share on g_y"),
                                       (-10.0 * math.sin(roll), "that is the share on g_y")])
