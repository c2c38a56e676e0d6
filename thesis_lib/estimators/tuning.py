"""Scoring the thesis's Kalman filters against truth: inputs, RMSE, grid search (§5.3).

The thesis tuned ``Q`` by eye (§5.3.1, figures 32–35). Here the tuning is judged by numbers:
roll/pitch/yaw RMSE against the optical motion capture of the BROAD benchmark (Laidig et al.
2021, CC BY 4.0), over BROAD's ``movement`` phase with the rows without ground truth skipped.

Frames and conventions
----------------------
BROAD's truth is the sensor frame relative to ENU (x east, y north = magnetic north, z up);
its ZYX roll/pitch/yaw come from :func:`thesis_lib.data.datasets.quat_to_rpy`. The accelerometer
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

The thesis's tuning cases, the bias study and the RMSE study that use these tools are in
:mod:`thesis_lib.studies.kalman_tuning`.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from thesis_lib.data import datasets
from thesis_lib.sensors import attitude as sensors
from thesis_lib.estimators import kalman as K
from thesis_lib.core.angles import wrap_angle
from thesis_lib.data.conditioning import Conditioning
from thesis_lib.data.datasets import YAW_NWU_TO_ENU  # noqa: F401  (re-exported: tuning.YAW_NWU_TO_ENU)
from thesis_lib.data.recordings import Recording

__all__ = [
    "AXES", "WRAP_RPY", "YAW_NWU_TO_ENU", "FilterInputs", "broad_inputs", "recording_inputs",
    "REST_RECORDING", "rest_inputs", "angle_error", "rmse", "batch_rmse", "GridResult",
    "grid_search", "settling_time", "run_filter", "euler_rate_input", "measured_r",
]

AXES = ("roll", "pitch", "yaw")
WRAP_RPY = (True, False, True)
"""Roll and yaw live on (−π, π] and are wrapped; pitch (in [−π/2, π/2]) is not."""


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
    """Filter inputs of one BROAD trial (needs the external data; see ``thesis_lib.data.datasets``).

    ``decimate = d > 1`` keeps every d-th sample (the last of each block of ``d``): the
    accelerometer/magnetometer angle of that sample, the mean gyro rate over the block (so the
    integrated angle is preserved) and the truth of that sample; ``dt = d / f_s``.
    """
    if int(decimate) != decimate or decimate < 1:
        raise ValueError(f"decimate must be a positive integer, got {decimate!r}")
    d = int(decimate)
    tr = datasets.load_broad(name)
    z = sensors.broad_acc_mag_attitude(tr)          # Eq 3.6, 3.7, 3.11 (+90°: NWU -> ENU)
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


def recording_inputs(rec: Recording, conditioning: Conditioning | str | None = None, *,
                     dt0: float | None = None, yaw_offset: float = 0.0) -> FilterInputs:
    """Filter inputs of a ``gy87-csv`` :class:`~thesis_lib.data.recordings.Recording`.

    Counts are conditioned with ``conditioning`` (default: the recording's header), angles by
    Eq 3.6, 3.7, 3.11 (+ ``yaw_offset``), ``dt`` from the timestamps (``dt0`` for the first
    step, default the median). Rows before the first fresh magnetometer sample are dropped.
    """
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
        Parameter sets, broadcast as in :func:`thesis_lib.estimators.kalman.run_batch`.
    form, init, wrap :
        As for :func:`thesis_lib.estimators.kalman.run_batch`.
    rate_scale : float
        Multiplies the gyro (3.0 reproduces the sketch's ``G/2500`` scale error, see
        :func:`thesis_lib.sensors.attitude.sketch_gyro_scale_error`).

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


REST_RECORDING = "set2_unmoved-with-x-pointing-forward-10min"
"""sunsided MPU6050/HMC5883L at rest (same chips as the GY-87): noise and bias."""


def rest_inputs(duration: float | None = 120.0) -> FilterInputs:
    """The sunsided stationary MPU6050/HMC5883L recording as filter inputs (first
    ``duration`` s; ``None`` = all 655 s). Conditioning: :data:`thesis_lib.sensors.attitude.SUNSIDED`
    (counts → g, rad/s, gauss), heading in NWU. No hard-iron offset is removed (unlike
    :func:`thesis_lib.data.datasets.sunsided_conditioning`, used in notebook 05): the heading is then
    about 137° instead of 163° and its noise 0.40° instead of 0.58°; roll and pitch are equal."""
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
