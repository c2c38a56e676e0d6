"""Tuning and evaluation of the thesis's Kalman filters on real recordings (§5.3).

The thesis tuned ``Q`` by eye (§5.3.1, figures 32–35). Here the tuning is judged by numbers:
roll/pitch/yaw RMSE against the optical motion capture of the BROAD benchmark (Laidig et al.
2021, CC BY 4.0), over BROAD's ``movement`` phase with the rows without ground truth skipped.

Frames and conventions
----------------------
BROAD's truth is the sensor frame relative to ENU (x east, y north = magnetic north, z up);
its ZYX roll/pitch/yaw come from :func:`thesis_lib.datasets.quat_to_rpy`. The accelerometer
angles (Eq 3.6–3.7) use the same axes, so roll and pitch compare directly. The thesis's
tilt-compensated heading (Eq 3.11) is a yaw in NWU (x north, y west, z up, the thesis's world
frame of Ch. 4); the same body in ENU has yaw + 90° (``YAW_NWU_TO_ENU``), as BROAD's README says.
Each filter takes the body-frame gyro component of its axis as the rate of its Euler angle,
exactly as the sketch does (``kalmanFilterX(AccXangle, GyX)`` ...); that is only true for
small tilts — a modelling error of the thesis that shows up on the fast, large-angle trials.

Parameter scale: for the ``"thesis"`` form the gains depend on ``Q`` and ``R`` only through
``Q/R`` (multiplying σ1, σ2 by ``s`` and ``R`` by ``s²`` leaves every gain unchanged apart from
the effect of the fixed ``P0``), so the search varies (σ1, σ2) with ``R`` fixed at the thesis's
0.23².
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from . import kalman as K
from .datasets import YAW_NWU_TO_ENU  # noqa: F401  (re-exported: tuning.YAW_NWU_TO_ENU)
from .kalman import wrap_angle

if TYPE_CHECKING:
    from .recordings import Recording
    from .sensors import Conditioning

__all__ = [
    "AXES", "WRAP_RPY", "YAW_NWU_TO_ENU", "TRAIN_TRIALS", "HELD_OUT_TRIALS", "FilterInputs",
    "broad_inputs", "recording_inputs", "angle_error", "rmse", "batch_rmse", "GridResult",
    "grid_search", "settling_time", "THESIS_CASES", "FIG_TRIAL", "FIG_WINDOW", "REST_RECORDING",
    "rest_inputs", "run_filter", "CaseResult", "tuning_case", "tuning_cases", "DisturbanceResult",
    "disturbance_case", "BiasResult", "bias_dynamics", "bias_settling_vs_dt",
    "GRID_Q_ANGLE", "GRID_Q_GYRO", "euler_rate_input", "evaluate", "measured_r",
]

AXES = ("roll", "pitch", "yaw")
WRAP_RPY = (True, False, True)
"""Roll and yaw live on (−π, π] and are wrapped; pitch (in [−π/2, π/2]) is not."""
TRAIN_TRIALS = ("02_undisturbed_slow_rotation_B", "11_undisturbed_slow_translation_B")
"""BROAD trials the tuning search sees."""
HELD_OUT_TRIALS = ("07_undisturbed_fast_rotation_B", "32_disturbed_attached_magnet_1cm")
"""BROAD trials reported separately, never seen by the search."""


@dataclass
class FilterInputs:
    """Everything a filter run needs, for three axes (roll, pitch, yaw).

    ``z`` (N, 3): measured angles (rad, accelerometer/magnetometer); ``rate`` (N, 3): body gyro
    (rad/s); ``dt``: scalar or (N,) s; ``truth`` (N, 3) or ``None``; ``mask`` (N,) rows to score.
    """

    name: str
    t: np.ndarray
    z: np.ndarray
    rate: np.ndarray
    dt: float | np.ndarray
    truth: np.ndarray | None = None
    mask: np.ndarray | None = None
    note: str = ""
    meta: dict = field(default_factory=dict)


def broad_inputs(name: str, decimate: int = 1) -> FilterInputs:
    """Filter inputs of one BROAD trial (needs the external data; see ``thesis_lib.datasets``).

    ``decimate = d > 1`` keeps every d-th sample (the last of each block of ``d``): the
    accelerometer/magnetometer angle of that sample, the mean gyro rate over the block (so the
    integrated angle is preserved) and the truth of that sample; ``dt = d / f_s``.
    """
    from . import datasets

    if int(decimate) != decimate or decimate < 1:
        raise ValueError(f"decimate must be a positive integer, got {decimate!r}")
    d = int(decimate)
    tr = datasets.load_broad(name)
    z = datasets.broad_acc_mag_attitude(tr)          # Eq 3.6, 3.7, 3.11 (+90°: NWU -> ENU)
    truth = tr.rpy
    mask = tr.movement & tr.valid
    rate = tr.gyr
    if d > 1:
        n = (len(z) // d) * d
        keep = np.arange(d - 1, n, d)
        rate = rate[:n].reshape(-1, d, 3).mean(axis=1)
        z, truth, mask = z[keep], truth[keep], mask[keep]
        t = tr.t[keep]
    else:
        t = tr.t
    return FilterInputs(name=tr.name, t=t, z=z, rate=np.asarray(rate, float),
                        dt=d / tr.sampling_rate, truth=truth, mask=mask,
                        note=f"BROAD {tr.name}, {tr.sampling_rate / d:.1f} Hz"
                             + (f" (decimated by {d})" if d > 1 else ""),
                        meta={"sampling_rate": tr.sampling_rate / d, "decimate": d})


def recording_inputs(rec: "Recording", conditioning: "Conditioning | str | None" = None, *, dt0: float | None = None,
                     yaw_offset: float = 0.0) -> FilterInputs:
    """Filter inputs of a ``gy87-csv`` :class:`~thesis_lib.recordings.Recording`.

    Counts are conditioned with ``conditioning`` (default: the recording's header), angles by
    Eq 3.6, 3.7, 3.11 (+ ``yaw_offset``), ``dt`` from the timestamps (``dt0`` for the first
    step, default the median). Rows before the first fresh magnetometer sample are dropped.
    """
    from . import sensors

    acc, gyr, mag = rec.conditioned(conditioning)
    ok = np.asarray(rec.mag_valid, bool)
    if not ok.any():
        raise ValueError(f"recording {rec.metadata.get('source', '?')!r} has no magnetometer "
                         "sample (mag_new is never 1)")
    t = np.asarray(rec.t, float)[ok]
    acc, gyr, mag = acc[ok], gyr[ok], mag[ok]
    roll, pitch = sensors.tilt_from_accel(acc)
    yaw = wrap_angle(sensors.heading_from_mag(mag, roll, pitch) + yaw_offset)
    dt = K.dt_from_timestamps(t, dt0)
    return FilterInputs(name=str(rec.metadata.get("source", "recording")), t=t - t[0],
                        z=np.column_stack([roll, pitch, yaw]), rate=np.asarray(gyr, float),
                        dt=dt, note=("synthetic " if rec.synthetic else "") + "gy87 recording",
                        meta=dict(rec.metadata))


def angle_error(est: ArrayLike, truth: ArrayLike) -> np.ndarray:
    """Wrapped difference ``est − truth`` in (−π, π]."""
    return wrap_angle(np.asarray(est, float) - np.asarray(truth, float))


def rmse(est: ArrayLike, truth: ArrayLike, mask: ArrayLike | None = None, axis: int = 0
         ) -> np.ndarray:
    """RMSE (rad) of the wrapped error along ``axis`` (time), over ``mask`` rows, NaN-skipping."""
    e = angle_error(est, truth)
    if mask is not None:
        e = np.compress(np.asarray(mask, bool), e, axis=axis)
    return np.sqrt(np.nanmean(e * e, axis=axis))


def batch_rmse(inp: FilterInputs, q_angle: ArrayLike, q_gyro: ArrayLike,
               r_angle: ArrayLike = 0.23 ** 2, *, form: str = "thesis",
               init: str = "zero", wrap: Sequence[bool] | bool = WRAP_RPY,
               rate_scale: float = 1.0) -> np.ndarray:
    """RMSE of P parameter sets × A axes on ``inp``, without storing the trajectories.

    Parameters
    ----------
    inp : FilterInputs
        With ``truth`` and ``mask``; rows with NaN truth are skipped.
    q_angle, q_gyro, r_angle : float or array_like (P,)
        Parameter sets, broadcast as in :func:`thesis_lib.kalman.run_batch`.
    form, init, wrap :
        As for :func:`thesis_lib.kalman.run_batch`.
    rate_scale : float
        Multiplies the gyro (3.0 reproduces the sketch's ``G/2500`` scale error, see
        :func:`thesis_lib.sensors.sketch_gyro_scale_error`).

    Returns
    -------
    ndarray (P, A)
        RMSE in rad of the wrapped error over the scored rows.
    """
    if inp.truth is None or inp.mask is None:
        raise ValueError(f"{inp.name}: no ground truth to score against")
    truth = np.asarray(inp.truth, float)
    mask = np.asarray(inp.mask, bool)
    if mask.shape != (len(inp.z),) or truth.shape != np.shape(inp.z):
        raise ValueError(f"{inp.name}: mask {mask.shape} / truth {truth.shape} do not match "
                         f"z {np.shape(inp.z)}")
    mask = mask & np.all(np.isfinite(truth), axis=1)       # rows without truth are skipped
    n = int(mask.sum())
    if n == 0:
        raise ValueError(f"{inp.name}: the scoring mask selects no rows")
    idx = np.flatnonzero(mask)
    block = 256                                  # scored angles are buffered, then reduced
    buf = None
    acc = None
    j = 0

    def flush(nrows):
        nonlocal acc
        e = buf[:nrows] - truth[idx[done:done + nrows]][:, None, :]
        if e.max() > np.pi or e.min() <= -np.pi:
            e = wrap_angle(e)
        e *= e
        s2 = e.sum(axis=0)
        acc = s2 if acc is None else acc + s2

    done = 0
    for k, angle, _bias in K.iter_batch(inp.z, inp.rate * rate_scale, inp.dt, q_angle, q_gyro,
                                        r_angle, form=form, init=init, wrap=wrap):
        if mask[k]:
            if buf is None:
                buf = np.empty((block,) + angle.shape)
            buf[j] = angle
            j += 1
            if j == block:
                flush(j)
                done += j
                j = 0
    if j:
        flush(j)
    return np.sqrt(acc / n)


@dataclass
class GridResult:
    """RMSE over a (σ1, σ2) grid: ``rmse[trial, i_angle, i_gyro, axis]`` in rad."""

    q_angle: np.ndarray
    q_gyro: np.ndarray
    r_angle: float
    form: str
    trials: tuple[str, ...]
    rmse: np.ndarray

    @property
    def mean(self) -> np.ndarray:
        """Mean RMSE over the trials, shape (n_angle, n_gyro, 3)."""
        return self.rmse.mean(axis=0)

    def best(self, axis: int | None = None) -> tuple[float, float, float]:
        """``(σ1, σ2, mean RMSE)`` minimising the trial-mean RMSE of one axis (0, 1, 2), or of
        the mean over the three axes when ``axis`` is ``None`` (one tuning for all filters, as
        the thesis chose)."""
        m = self.mean.mean(axis=-1) if axis is None else self.mean[..., axis]
        i, j = np.unravel_index(np.argmin(m), m.shape)
        return float(self.q_angle[i]), float(self.q_gyro[j]), float(m[i, j])


def grid_search(inputs: Sequence[FilterInputs], q_angle_grid: ArrayLike, q_gyro_grid: ArrayLike,
                r_angle: float = 0.23 ** 2, *, form: str = "thesis", init: str = "zero",
                wrap: bool | Sequence[bool] = WRAP_RPY) -> GridResult:
    """Full grid over (σ1, σ2) on each of ``inputs`` (all grid points run in one batch).

    Parameters
    ----------
    inputs : sequence of FilterInputs
        The trials the search sees (each with truth and mask).
    q_angle_grid, q_gyro_grid : array_like (1-D)
        Grid values of σ1 and σ2.
    r_angle, form, init, wrap :
        As for :func:`batch_rmse` (``R`` is fixed, see the module docstring).

    Returns
    -------
    GridResult
        ``rmse[trial, i_angle, i_gyro, axis]`` (rad) and :meth:`GridResult.best`.
    """
    qa = np.asarray(q_angle_grid, float)
    qg = np.asarray(q_gyro_grid, float)
    if qa.ndim != 1 or qg.ndim != 1 or qa.size == 0 or qg.size == 0:
        raise ValueError("q_angle_grid and q_gyro_grid must be non-empty 1-D sequences")
    A, G = np.meshgrid(qa, qg, indexing="ij")
    out = []
    for inp in inputs:
        r = batch_rmse(inp, A.ravel(), G.ravel(), r_angle, form=form, init=init, wrap=wrap)
        out.append(r.reshape(qa.size, qg.size, -1))
    return GridResult(q_angle=qa, q_gyro=qg, r_angle=float(r_angle), form=form,
                      trials=tuple(i.name for i in inputs), rmse=np.array(out))


def settling_time(t: ArrayLike, x: ArrayLike, *, tol: float, final: float | None = None, tail: float = 0.2) -> float:
    """First time after which ``x`` stays within ``tol`` of its final value.

    ``final`` defaults to the mean of the last ``tail`` fraction of the signal. Returns ``nan``
    if ``x`` never settles.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if t.shape != x.shape or t.ndim != 1:
        raise ValueError(f"t and x must be 1-D of equal length, got {t.shape} and {x.shape}")
    if final is None:
        final = float(np.mean(x[int((1 - tail) * x.size):]))
    out = np.abs(x - final) > tol
    if not out.any():
        return float(t[0])
    last = int(np.flatnonzero(out)[-1])
    return float(t[last + 1]) if last + 1 < t.size else float("nan")


# --------------------------------------------------------------------------------------------
# The thesis's tuning cases (§5.3.1, figures 32-35) and the bias study (§5.3.2, figure 36)
# --------------------------------------------------------------------------------------------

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
REST_RECORDING = "set2_unmoved-with-x-pointing-forward-10min"
"""sunsided MPU6050/HMC5883L at rest (same chips as the GY-87): noise and bias."""


def rest_inputs(duration: float | None = 120.0) -> FilterInputs:
    """The sunsided stationary MPU6050/HMC5883L recording as filter inputs (first
    ``duration`` s; ``None`` = all 655 s). Conditioning: :data:`thesis_lib.sensors.SUNSIDED`
    (counts → g, rad/s, gauss), heading in NWU. No hard-iron offset is removed (unlike
    :func:`thesis_lib.datasets.sunsided_conditioning`, used in notebook 05): the heading is then
    about 137° instead of 163° and its noise 0.40° instead of 0.58°; roll and pitch are equal."""
    from . import datasets

    inp = recording_inputs(datasets.load_sunsided(REST_RECORDING).to_recording())
    if duration is not None:
        keep = inp.t <= duration
        inp = FilterInputs(name=inp.name, t=inp.t[keep], z=inp.z[keep], rate=inp.rate[keep],
                           dt=np.asarray(inp.dt)[keep], note=inp.note + f", first {duration} s",
                           meta=inp.meta)
    return inp


def run_filter(inp: FilterInputs, q_angle: ArrayLike = 0.003, q_gyro: ArrayLike = 0.03,
               r_angle: ArrayLike = 0.23 ** 2, *,
               use_gyro: bool = True, form: str = "thesis", init: str = "zero",
               wrap: bool | Sequence[bool] = WRAP_RPY, rate_scale: float = 1.0,
               return_all: bool = False) -> "np.ndarray | K.BatchResult":
    """Three filters (roll, pitch, yaw) over ``inp``, one parameter set; angles (N, 3).

    ``use_gyro=False`` sets the control input to zero (``u_k = 0``, figure 32).
    """
    rate = inp.rate * rate_scale if use_gyro else np.zeros_like(inp.rate)
    res = K.run_batch(inp.z, rate, inp.dt, q_angle, q_gyro, r_angle, form=form, init=init,
                      wrap=wrap, return_all=return_all)
    if return_all:
        return K.BatchResult(angle=res.angle[:, 0], bias=res.bias[:, 0], P=res.P[0], K=res.K[0])
    return res[:, 0]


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
                 rest: FilterInputs | None = None, window: tuple[float, float] = FIG_WINDOW, rest_from: float = 20.0,
                 init: str = "first") -> dict[str, CaseResult]:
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
    """Roll with a knock at iteration 350 (``thesis_lib.synthetic.figure33_motion``, 20 Hz).

    ``gyro_scale="mpu6050"`` makes the counts those of a real MPU6050 at ±250 °/s, so the
    sketch's ``G/2500`` decodes 3.0× the true rate, as on the prototype. ``recovery[c]`` is
    the time after the knock until the roll error stays below ``tol_deg``.
    """
    from . import synthetic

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


# --------------------------------------------------------------------------------------------
# The RMSE study on BROAD
# --------------------------------------------------------------------------------------------

GRID_Q_ANGLE = 0.003 * 10.0 ** ((np.arange(20) - 10) / 5)
"""σ1 grid: 20 values, 5 per decade, 3e-5 … 0.19, containing the thesis's 0.003 exactly."""
GRID_Q_GYRO = 0.03 * 10.0 ** ((np.arange(20) - 14) / 3)
"""σ2 grid: 20 values, 3 per decade, 6.5e-7 … 1.4, containing the thesis's 0.03 exactly (below
~1e-4 the bias state is effectively frozen)."""


def euler_rate_input(inp: FilterInputs, max_tan: float = 10.0) -> FilterInputs:
    """Beyond the thesis: body gyro → ZYX Euler rates using the *measured* roll/pitch.

    ``γ̇ = p + tanβ (q sinγ + r cosγ)``, ``β̇ = q cosγ − r sinγ``, ``α̇ = (q sinγ + r cosγ)/cosβ``;
    ``|tanβ|`` and ``1/|cosβ|`` are capped at ``max_tan`` near the pitch singularity. The sketch
    feeds the body rates straight in, which is right only at small tilt.
    """
    roll, pitch = inp.z[:, 0], inp.z[:, 1]
    p, q, r = inp.rate.T
    tb = np.clip(np.tan(pitch), -max_tan, max_tan)
    cb = np.cos(pitch)
    sec = np.sign(cb) / np.maximum(np.abs(cb), 1.0 / max_tan)
    sg, cg = np.sin(roll), np.cos(roll)
    rate = np.column_stack([p + tb * (q * sg + r * cg), q * cg - r * sg, (q * sg + r * cg) * sec])
    return FilterInputs(name=inp.name, t=inp.t, z=inp.z, rate=rate, dt=inp.dt, truth=inp.truth,
                        mask=inp.mask, note=inp.note + ", Euler-rate input", meta=inp.meta)


def measured_r(rest: FilterInputs, after: float = 20.0) -> np.ndarray:
    """Per-axis variance (rad²) of the acc/mag angles at rest after ``after`` s — the "R from
    the standard deviations of §5.2" that §5.3.1 describes."""
    sel = rest.t >= after
    return np.var(rest.z[sel], axis=0)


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
    from . import sensors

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
