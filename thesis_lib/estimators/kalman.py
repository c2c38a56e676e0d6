"""The 2-state (angle, gyro bias) Kalman filter of the thesis (§3.3.3, Appendix C).

One filter per Euler angle (roll, pitch, yaw). The state is ``x = [θ, θ̇_b]`` (angle and
gyro bias), the gyro rate ``θ̇`` is the control input, the angle measured by the
accelerometer/magnetometer is the only observation (Eq 3.24–3.31, after Lauszus 2012):

    x̄_k = A x_{k-1} + B θ̇_k,   A = [[1, -Δt], [0, 1]],  B = [Δt, 0]ᵀ          (3.25)
    P̄_k = A P_{k-1} Aᵀ + Q                                                    (3.26)
    ỹ_k = z_k - H x̄_k,  H = [1, 0]                                           (3.27)
    S_k = P̄00 + R,  K_k = [P̄00, P̄10]ᵀ / S_k                                  (3.28–3.29)
    x_k = x̄_k + K_k ỹ_k,  P_k = (I - K_k H) P̄_k                             (3.30–3.31)

Forms
-----
The printed equations, the Arduino sketch of Appendix C and Lauszus's article differ in
two places: how ``Q`` enters (3.26) and how the covariance update (3.31) is coded.
:data:`FORMS` names the combinations:

``"thesis"`` — exactly what the sketch (``kalmanFilterX/Y/Z``) computes:

* ``P00 += Q_angle * Q_angle`` once per step, **not** multiplied by ``DT``, while
  ``P11 += Q_gyro * Q_gyro * DT``. So ``Q = diag(σ1², σ2²·Δt)``: Eq 3.18 (σ², the parameters
  are standard deviations) but only half of Eq 3.26 (which multiplies all of ``Q`` by Δt).
  The angle process noise is therefore per loop iteration, and the filter's behaviour
  depends on the loop rate.
* The covariance update overwrites entries in place and reuses them::

      XP_00 -= K_0 * XP_00;  XP_01 -= K_0 * XP_01;
      XP_10 -= K_1 * XP_00;  XP_11 -= K_1 * XP_01;     // XP_00, XP_01 already updated

  so ``P10 ← P̄10 − K1·P̄00·(1−K0)`` and ``P11 ← P̄11 − K1·P̄01·(1−K0)`` instead of Eq 3.31's
  ``P̄10 − K1·P̄00`` and ``P̄11 − K1·P̄01``. ``P`` becomes asymmetric (``P10 ≠ P01``) and the
  bias gain ``K1 = P10/S`` stays larger than the optimal one. Lauszus (2012) saves the prior
  entries in temporaries first; the sketch dropped the temporaries.
* ``P0 = diag(0.01, 0.01)``, state starts at zero, ``Q_angle = 0.003``, ``Q_gyro = 0.03``,
  ``R_angle = 0.23²`` (a variance), ``DT`` in seconds, measured per loop (initially 0.05 s),
  angles in rad and the rate in the sketch's units (``G/2500``, which is not rad/s for the
  MPU6050's default ±250 °/s range: 131 LSB/(°/s) = 7506 LSB/(rad/s); the sensor module
  documents that; this filter takes whatever rate unit ``z/Δt`` has).
* No angle wrapping: a yaw crossing ±π makes a 2π innovation.

``"thesis_corrected"`` — the sketch's ``Q`` with the textbook update (3.31); isolates the
effect of the in-place overwrite.

``"equations"`` — the thesis as printed: ``Q = diag(σ1², σ2²)·Δt`` (Eq 3.18 with 3.26) and the
update of Eq 3.31.

``"lauszus"`` — Lauszus (2012): ``Q = diag(Q_angle, Q_bias)·Δt`` with the parameters being
variance rates (not squared), textbook update (with temporaries). Written from the
equations, not from his code. His defaults are :data:`LAUSZUS_TUNING` (``Q_bias`` is the
``q_gyro`` argument here); he starts from ``P = 0`` with the angle set to the first
measurement and the bias 0 (``P0=(0, 0)``, ``angle0=z[0]``), where the sketch uses
``P0 = diag(0.01, 0.01)`` and a zero angle.

Units: radians inside; ``rate`` in rad/s (or whatever unit the caller's angle/seconds is).

The scalar :class:`AngleKalman` follows the sketch's arithmetic statement by statement (it
can run in ``float32`` to match the AVR/C++ firmware); :func:`run_batch` runs the same
recursion over a whole recording, vectorised over axes and parameter sets;
:func:`make_filterpy` / :func:`run_filterpy` build the equivalent
``filterpy.kalman.KalmanFilter`` (textbook update only). Angle wrapping is
:func:`thesis_lib.core.angles.wrap_angle` (re-exported here as ``kalman.wrap_angle``).

The three forms (scalar, batch, filterpy) are tested against each other and stay in one
module so that they cannot drift apart.

Firmware: `kalman.cpp`, `estimator.cpp`
"""
from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from thesis_lib.core.angles import wrap_angle, wrap_angle_f32, wrap_angle_scalar

if TYPE_CHECKING:
    import filterpy.kalman

__all__ = [
    "FORMS", "INITS", "THESIS_TUNING", "LAUSZUS_TUNING", "P0_THESIS", "DT0_THESIS",
    "AngleKalman", "wrap_angle", "process_noise", "dt_from_timestamps",
    "run_batch", "iter_batch", "BatchResult", "make_filterpy", "set_filterpy_dt", "run_filterpy",
]

FORMS: dict[str, tuple[str, str]] = {
    "thesis": ("sketch", "inplace"),
    "thesis_corrected": ("sketch", "standard"),
    "equations": ("equations", "standard"),
    "lauszus": ("lauszus", "standard"),
}
"""Form name → (process-noise convention, covariance-update convention)."""

INITS = ("zero", "first")
"""``"zero"``: angle = bias = 0 (the sketch). ``"first"``: angle = first measurement, bias =
first gyro reading (§5.3.2, valid when the sensor starts at rest)."""

THESIS_TUNING = {"q_angle": 0.003, "q_gyro": 0.03, "r_angle": 0.23 ** 2}
"""Appendix C / §5.3.1 final tuning: σ1 = 0.003, σ2 = 0.03, R = 0.23²."""

LAUSZUS_TUNING = {"q_angle": 0.001, "q_gyro": 0.003, "r_angle": 0.03}
"""Lauszus (2012)'s published defaults (``Q_angle``, ``Q_bias``, ``R_measure``) for
``form="lauszus"``."""

P0_THESIS = (0.01, 0.01)
"""Initial covariance diagonal of the sketch (``XP_00 = 0.01, XP_11 = 0.01``)."""

DT0_THESIS = 0.05
"""Initial ``DT`` of the sketch (s), used by the very first loop iteration."""


def _check_form(form: str) -> tuple[str, str]:
    try:
        return FORMS[form]
    except KeyError:
        raise ValueError(f"unknown Kalman form {form!r}; choose one of {sorted(FORMS)}") from None


def _check_init(init: str) -> None:
    if init not in INITS:
        raise ValueError(f"unknown init {init!r}; choose one of {INITS}")


def _series(z: ArrayLike, rate: ArrayLike, dt: ArrayLike
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One axis's inputs as float arrays: ``z``, ``rate`` (1-D, equal length) and ``dt``
    broadcast to them; ``ValueError`` naming the shapes otherwise."""
    z = np.asarray(z, dtype=float)
    rate = np.asarray(rate, dtype=float)
    if z.ndim != 1 or rate.shape != z.shape:
        raise ValueError(f"z and rate must be 1-D of equal length, got {z.shape} and {rate.shape}")
    return z, rate, np.broadcast_to(np.asarray(dt, dtype=float), z.shape)


def _noise(qmode: str, q_angle, q_gyro, dt):
    """``(q00, q11)`` for a process-noise convention of :data:`FORMS` (the one place it is
    computed; the operation order is the sketch's, so float32 inputs round as on the AVR)."""
    if qmode == "sketch":       # XP_00 += ... + Q_angle * Q_angle;  XP_11 += Q_gyro * Q_gyro * DT
        return q_angle * q_angle, q_gyro * q_gyro * dt
    if qmode == "equations":    # Eq 3.18 with 3.26: Q = diag(σ1², σ2²)·Δt
        return q_angle * q_angle * dt, q_gyro * q_gyro * dt
    return q_angle * dt, q_gyro * dt  # lauszus: variance rates times Δt


def process_noise(form: str, q_angle: ArrayLike, q_gyro: ArrayLike, dt: ArrayLike
                  ) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Diagonal of the discrete process noise ``Q_k`` added to ``P̄`` at one step.

    Parameters
    ----------
    form : str
        One of :data:`FORMS` (see the module docstring for the conventions).
    q_angle, q_gyro : float or array_like
        The filter's process-noise parameters.
    dt : float or array_like
        Step length in s.

    Returns
    -------
    (q00, q11) : tuple
        Angle and bias process noise of the step, broadcast over the inputs.
    """
    qmode, _ = _check_form(form)
    q00, q11 = _noise(qmode, q_angle, q_gyro, dt)
    return q00 + 0.0 * np.asarray(dt), q11


def _check_params(q_angle, q_gyro, r_angle) -> None:
    for name, v in (("q_angle", q_angle), ("q_gyro", q_gyro), ("r_angle", r_angle)):
        a = np.asarray(v, dtype=float)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be finite, got {v!r}")
        if name == "r_angle" and np.any(a <= 0):
            raise ValueError(f"r_angle (measurement variance) must be > 0, got {v!r}")
        if np.any(a < 0):
            raise ValueError(f"{name} must be >= 0, got {v!r}")


def dt_from_timestamps(t: ArrayLike, dt0: float | None = DT0_THESIS, *,
                       sketch_lag: bool = False) -> np.ndarray:
    """Per-step Δt (s) from sample timestamps ``t``.

    ``dt[k] = t[k] − t[k−1]`` for ``k ≥ 1`` (0 for equal stamps: the sketch's ``DT`` is 0 too
    when a loop takes under 1 ms of ``millis()``) and ``dt[0] = dt0`` (the sketch's 0.05 s; ``None``
    uses the median step). With ``sketch_lag=True`` the sequence is shifted by one sample, as
    in the sketch, which measures ``DT`` at the END of loop ``k`` and uses it in loop ``k+1``.
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"timestamps must be a 1-D array of >= 2 samples, got shape {t.shape}")
    d = np.diff(t)
    if not np.all(np.isfinite(d)) or np.any(d < 0):
        k = int(np.flatnonzero(~(np.isfinite(d) & (d >= 0)))[0]) + 1
        raise ValueError(f"timestamps must be finite and non-decreasing; t[{k}] = {t[k]!r} "
                         f"after t[{k - 1}] = {t[k - 1]!r}")
    first = float(np.median(d)) if dt0 is None else float(dt0)
    if sketch_lag:
        return np.concatenate([[first], [first], d[:-1]])
    return np.concatenate([[first], d])


class AngleKalman:
    """One 2-state angle/bias Kalman filter, stepped one sample at a time.

    Parameters
    ----------
    q_angle, q_gyro : float
        Process-noise parameters: standard deviations σ1, σ2 for the ``"thesis"``,
        ``"thesis_corrected"`` and ``"equations"`` forms; variance rates for ``"lauszus"``.
    r_angle : float
        Measurement-noise variance of the angle (the sketch's ``R_angle = 0.23*0.23``).
    form : str
        One of :data:`FORMS` (default ``"thesis"``: the Appendix C sketch, exactly).
    init : {"zero", "first"}
        ``"zero"``: angle = bias = 0 (the sketch). ``"first"``: at the first :meth:`step`,
        the state is set to (first measurement, first gyro reading) before the usual
        predict/update (§5.3.2), so the first output equals the first measurement.
    wrap : bool
        Wrap the innovation to (−π, π] and keep the angle in (−π, π] (for yaw). The sketch
        does not wrap (default ``False``).
    P0 : (float, float)
        Initial covariance diagonal (sketch: 0.01, 0.01).
    angle0, bias0 : float
        Initial state for ``init="zero"`` (default 0).
    dtype : numpy float type
        ``np.float64`` (default) or ``np.float32`` (every operation rounded to float32 in the
        sketch's order, to compare with the C++/AVR firmware; the float32 wrap subtracts whole
        turns of ``float(2π)`` like a C ``while`` loop).

    Attributes
    ----------
    angle, bias : float
        Current posterior state.
    P00, P01, P10, P11 : float
        Current covariance entries (``P`` returns them as a 2×2 array).
    K : (float, float)
        Gains of the last update.
    """

    def __init__(self, q_angle: float = 0.003, q_gyro: float = 0.03, r_angle: float = 0.23 ** 2,
                 form: str = "thesis", *, init: str = "zero", wrap: bool = False,
                 P0: Sequence[float] = P0_THESIS, angle0: float = 0.0, bias0: float = 0.0,
                 dtype=np.float64) -> None:
        self.qmode, self.pmode = _check_form(form)
        _check_init(init)
        _check_params(q_angle, q_gyro, r_angle)
        if np.dtype(dtype) not in (np.dtype(np.float64), np.dtype(np.float32)):
            raise ValueError(f"dtype must be float64 or float32, got {dtype!r}")
        if len(P0) != 2 or not all(np.isfinite(P0)) or min(P0) < 0:
            raise ValueError(f"P0 must be two finite non-negative variances, got {P0!r}")
        self.form, self.init, self.wrap = form, init, bool(wrap)
        self._f = float if np.dtype(dtype) == np.float64 else np.float32
        f = self._f
        self.q_angle, self.q_gyro, self.r_angle = f(q_angle), f(q_gyro), f(r_angle)
        self.P0 = (float(P0[0]), float(P0[1]))
        self._angle0, self._bias0 = float(angle0), float(bias0)
        self.reset()

    def reset(self) -> None:
        """Back to the initial state and covariance."""
        f = self._f
        self.angle, self.bias = f(self._angle0), f(self._bias0)
        self.P00, self.P01, self.P10, self.P11 = f(self.P0[0]), f(0.0), f(0.0), f(self.P0[1])
        self.K = (f(0.0), f(0.0))
        self.n_steps = 0

    @property
    def P(self) -> np.ndarray:
        """Covariance as a 2×2 array ``[[P00, P01], [P10, P11]]`` (asymmetric in ``"thesis"``)."""
        return np.array([[self.P00, self.P01], [self.P10, self.P11]], dtype=float)

    @property
    def x(self) -> np.ndarray:
        """State ``[angle, bias]``."""
        return np.array([self.angle, self.bias], dtype=float)

    def step(self, z: float, rate: float, dt: float) -> float:
        """One loop iteration: predict with ``rate`` over ``dt``, then update with ``z``.

        The statements follow ``kalmanFilterX`` of Appendix C one by one.

        Parameters
        ----------
        z : float
            Measured angle (rad; accelerometer or magnetometer angle).
        rate : float
            Gyro rate of the same axis (rad/s), the control input.
        dt : float
            Loop time in s (the sketch's ``DT``); 0 is allowed.

        Returns
        -------
        float
            The posterior angle (rad).

        Raises
        ------
        ValueError
            If ``z`` or ``rate`` is not finite, or ``dt`` is negative or not finite (the
            message names the step number).
        """
        f = self._f
        if not (math.isfinite(z) and math.isfinite(rate)):
            raise ValueError(f"step {self.n_steps}: measurement z={z!r} and rate={rate!r} "
                             "must be finite")
        if not (math.isfinite(dt) and dt >= 0):
            raise ValueError(f"step {self.n_steps}: dt must be finite and >= 0, got {dt!r}")
        z, rate, DT = f(z), f(rate), f(dt)
        wrap = None
        if self.wrap:
            wrap = wrap_angle_f32 if f is np.float32 else wrap_angle_scalar
            z = wrap(z)
        if self.n_steps == 0 and self.init == "first":
            self.angle, self.bias = z, rate

        # KFangleX += DT * (gyroRate - x_bias);
        self.angle = self.angle + DT * (rate - self.bias)
        # XP_00 += - DT * (XP_10 + XP_01) + XP_11 * DT * DT + Q_angle * Q_angle;  (thesis)
        q00, q11 = _noise(self.qmode, self.q_angle, self.q_gyro, DT)
        self.P00 = self.P00 + ((-DT) * (self.P10 + self.P01) + self.P11 * DT * DT + q00)
        # XP_01 += - DT * XP_11;  XP_10 += - DT * XP_11;  XP_11 += + Q_gyro * Q_gyro * DT;
        self.P01 = self.P01 + (-DT) * self.P11
        self.P10 = self.P10 + (-DT) * self.P11
        self.P11 = self.P11 + q11

        # y = accAngleX - KFangleX;  S = XP_00 + R_angle;  K_0 = XP_00 / S;  K_1 = XP_10 / S;
        y = z - self.angle
        if wrap is not None:
            y = wrap(y)
        S = self.P00 + self.r_angle
        K0 = self.P00 / S
        K1 = self.P10 / S

        # KFangleX += K_0 * y;  x_bias += K_1 * y;
        self.angle = self.angle + K0 * y
        self.bias = self.bias + K1 * y
        if wrap is not None:
            self.angle = wrap(self.angle)
        if self.pmode == "inplace":
            # XP_00 -= K_0 * XP_00; XP_01 -= K_0 * XP_01; XP_10 -= K_1 * XP_00; XP_11 -= K_1 * XP_01;
            self.P00 = self.P00 - K0 * self.P00
            self.P01 = self.P01 - K0 * self.P01
            self.P10 = self.P10 - K1 * self.P00
            self.P11 = self.P11 - K1 * self.P01
        else:
            p00, p01 = self.P00, self.P01
            self.P00 = p00 - K0 * p00
            self.P01 = p01 - K0 * p01
            self.P10 = self.P10 - K1 * p00
            self.P11 = self.P11 - K1 * p01
        self.K = (K0, K1)
        self.n_steps += 1
        return float(self.angle)

    def run(self, z: ArrayLike, rate: ArrayLike, dt: ArrayLike) -> np.ndarray:
        """Call :meth:`step` for every sample of 1-D ``z``, ``rate`` (``dt`` scalar or per step).

        Returns
        -------
        ndarray (N,)
            The posterior angle after every step (rad).
        """
        z, rate, dts = _series(z, rate, dt)
        return np.array([self.step(zi, ri, di) for zi, ri, di in zip(z, rate, dts)])


# --------------------------------------------------------------------------------------------
# Batch: whole recordings, many axes and parameter sets at once
# --------------------------------------------------------------------------------------------

@dataclass
class BatchResult:
    """Output of :func:`run_batch` with ``return_all=True``.

    ``angle`` and ``bias`` have shape (N, P, A) (or (N, P) for 1-D input); ``P`` is the final
    covariance, shape (P, 2, 2); ``K`` the final gains, shape (P, 2).
    """

    angle: np.ndarray
    bias: np.ndarray
    P: np.ndarray
    K: np.ndarray


def _prepare(z, rate, dt, q_angle, q_gyro, r_angle, form, init, wrap, P0):
    qmode, pmode = _check_form(form)
    _check_init(init)
    _check_params(q_angle, q_gyro, r_angle)
    z = np.asarray(z, dtype=float)
    rate = np.asarray(rate, dtype=float)
    if z.ndim not in (1, 2):
        raise ValueError(f"z must have shape (N,) or (N, axes), got {z.shape}")
    if rate.shape != z.shape:
        raise ValueError(f"rate shape {rate.shape} differs from z shape {z.shape}")
    if z.shape[0] < 1:
        raise ValueError("z is empty")
    one_d = z.ndim == 1
    z2 = z[:, None] if one_d else z
    r2 = rate[:, None] if one_d else rate
    for name, a in (("z", z2), ("rate", r2)):
        bad = ~np.isfinite(a)
        if bad.any():
            k, j = np.argwhere(bad)[0]
            raise ValueError(f"{name}[{k}{'' if one_d else f', {j}'}] is not finite ({a[k, j]!r}); "
                             "remove or interpolate NaN rows before filtering")
    N, A = z2.shape
    dt = np.asarray(dt, dtype=float)
    if dt.ndim == 0:
        dts = None
        dt_const = float(dt)
        if not (np.isfinite(dt_const) and dt_const >= 0):
            raise ValueError(f"dt must be finite and >= 0, got {dt_const!r}")
    else:
        if dt.shape != (N,):
            raise ValueError(f"dt must be a scalar or shape ({N},), got {dt.shape}")
        bad = ~(np.isfinite(dt) & (dt >= 0))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(f"dt[{k}] = {dt[k]!r}: every dt must be finite and >= 0")
        dts, dt_const = dt, None
    qa, qg, ra = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float))
                                       for v in (q_angle, q_gyro, r_angle)))
    if qa.ndim != 1:
        raise ValueError(f"parameters must be scalars or 1-D arrays of one length, got {qa.shape}")
    wrap_arr = np.broadcast_to(np.asarray(wrap, dtype=bool), (A,)).copy()
    if len(P0) != 2 or not all(np.isfinite(P0)) or min(P0) < 0:
        raise ValueError(f"P0 must be two finite non-negative variances, got {P0!r}")
    return dict(init=init, qmode=qmode, pmode=pmode, z=z2, rate=r2, N=N, A=A, dts=dts, dt_const=dt_const,
                qa=qa.copy(), qg=qg.copy(), ra=ra.copy(), wrap=wrap_arr, one_d=one_d,
                P0=(float(P0[0]), float(P0[1])))


def iter_batch(z: ArrayLike, rate: ArrayLike, dt: ArrayLike, q_angle: ArrayLike = 0.003,
               q_gyro: ArrayLike = 0.03, r_angle: ArrayLike = 0.23 ** 2, *, form: str = "thesis",
               init: str = "zero", wrap: bool | Sequence[bool] = False,
               P0: Sequence[float] = P0_THESIS) -> Iterator[tuple[int, np.ndarray, np.ndarray]]:
    """Run the recursion and yield ``(k, angle, bias)`` after every step.

    ``angle`` and ``bias`` are (P, A) arrays **reused in place** between steps (copy them to
    keep them). This is the engine of :func:`run_batch`; use it to reduce on the fly (e.g. an
    RMSE) without storing N×P×A values. Arguments as for :func:`run_batch`.
    """
    c = _prepare(z, rate, dt, q_angle, q_gyro, r_angle, form, init, wrap, P0)
    yield from _engine(c)


def _engine(c):
    zs, rs, N, A = c["z"], c["rate"], c["N"], c["A"]
    qa, qg, ra = c["qa"], c["qg"], c["ra"]
    Pn = qa.shape[0]
    dts, dt_const = c["dts"], c["dt_const"]
    inplace = c["pmode"] == "inplace"
    wrap = c["wrap"]
    wrap_any = bool(wrap.any())
    wrap_all = bool(wrap.all())
    widx = np.flatnonzero(wrap)

    if wrap_any:
        zs = zs.copy()
        zs[:, widx] = wrap_angle(zs[:, widx])

    angle = np.zeros((Pn, A))
    bias = np.zeros((Pn, A))
    if c["init"] == "first":
        angle[:] = zs[0]
        bias[:] = rs[0]
    Pm = np.zeros((4, Pn))                      # rows: P00, P01, P10, P11 (views below)
    Pm[0], Pm[3] = c["P0"][0], c["P0"][1]
    P00, P01, P10, P11 = Pm
    Pprev = np.empty_like(Pm)
    frozen = False                              # covariance reached an exact fixed point
    K0 = np.zeros(Pn)
    K1 = np.zeros(Pn)
    K0c, K1c = K0[:, None], K1[:, None]         # column views (follow K0, K1 in place)
    tmp = np.empty((Pn, A))
    y = np.empty((Pn, A))
    qm = c["qmode"]

    if dt_const is not None:
        q00, q11 = _noise(qm, qa, qg, dt_const)
    c["_state"] = (P00, P01, P10, P11, K0, K1)
    for k in range(N):
        if dt_const is None:
            dt = dts[k]
            q00, q11 = _noise(qm, qa, qg, dt)
        else:
            dt = dt_const
        # ---- covariance (depends on parameters and dt only, not on the axis) ----
        # With a constant dt the covariance map is the same every step: once P is an exact
        # (bitwise) fixed point it stays there, so the remaining steps skip it. This changes
        # nothing in the results, only the speed.
        if not frozen:
            check = dt_const is not None and (k & 63) == 63     # test every 64th step only
            if check:
                Pprev[:] = Pm
            P00 += (-dt) * (P10 + P01) + P11 * dt * dt + q00
            P01 -= dt * P11
            P10 -= dt * P11
            P11 += q11
            S = P00 + ra
            np.divide(P00, S, out=K0)
            np.divide(P10, S, out=K1)
            if inplace:
                P00 -= K0 * P00
                P01 -= K0 * P01
                P10 -= K1 * P00
                P11 -= K1 * P01
            else:
                t01 = K1 * P01
                P10 -= K1 * P00
                P00 -= K0 * P00
                P01 -= K0 * P01
                P11 -= t01
            if check and np.array_equal(Pm, Pprev):
                frozen = True
                c["_frozen_at"] = k
        # ---- state, all axes and parameter sets ----
        np.subtract(rs[k], bias, out=tmp)
        tmp *= dt
        angle += tmp
        np.subtract(zs[k], angle, out=y)
        if wrap_any and (y.max() > np.pi or y.min() <= -np.pi):   # cheap test, rare wrap
            _wrap_columns(y, wrap_all, widx)
        np.multiply(K1c, y, out=tmp)
        bias += tmp
        y *= K0c
        angle += y
        if wrap_any and (angle.max() > np.pi or angle.min() <= -np.pi):
            _wrap_columns(angle, wrap_all, widx)
        yield k, angle, bias


def _wrap_columns(a: np.ndarray, wrap_all: bool, widx: np.ndarray) -> None:
    """:func:`wrap_angle` in place on the columns ``widx`` of ``a`` (all of them if ``wrap_all``)."""
    if wrap_all:
        np.subtract(np.pi, a, out=a)
        np.mod(a, 2.0 * np.pi, out=a)
        np.subtract(np.pi, a, out=a)
    else:
        a[:, widx] = wrap_angle(a[:, widx])


def run_batch(z: ArrayLike, rate: ArrayLike, dt: ArrayLike, q_angle: ArrayLike = 0.003,
              q_gyro: ArrayLike = 0.03, r_angle: ArrayLike = 0.23 ** 2, *, form: str = "thesis",
              init: str = "zero", wrap: bool | Sequence[bool] = False,
              P0: Sequence[float] = P0_THESIS, return_all: bool = False,
              dtype: type = np.float64) -> "np.ndarray | BatchResult":
    """Run the filter over whole recordings for many axes and parameter sets at once.

    Parameters
    ----------
    z, rate : array, shape (N,) or (N, A)
        Measured angles (rad) and gyro rates, one column per axis (e.g. roll, pitch, yaw).
    dt : float or array (N,)
        Step length(s) in s (``dt[k]`` is used in step ``k``).
    q_angle, q_gyro, r_angle : float or array (P,)
        Parameters, broadcast against each other: ``P`` parameter sets run side by side.
    form, init, P0 :
        As for :class:`AngleKalman`.
    wrap : bool or sequence of A bools
        Per-axis angle wrapping, e.g. ``[False, False, True]`` for roll, pitch, yaw.
    return_all : bool
        Return a :class:`BatchResult` (angles, biases, final P and K) instead of the angles.
    dtype :
        Storage dtype of the output (computation is float64).

    Returns
    -------
    angle : ndarray, shape (N, P, A) (or (N, P) if ``z`` is 1-D)
        Posterior angle after every step; equal to :meth:`AngleKalman.step` run per column.
    """
    c = _prepare(z, rate, dt, q_angle, q_gyro, r_angle, form, init, wrap, P0)
    N, A, Pn = c["N"], c["A"], c["qa"].shape[0]
    out = np.empty((N, Pn, A), dtype=dtype)
    outb = np.empty((N, Pn, A), dtype=dtype) if return_all else None
    for k, angle, bias in _engine(c):
        out[k] = angle
        if return_all:
            outb[k] = bias
    if c["one_d"]:
        out = out[:, :, 0]
        outb = outb[:, :, 0] if return_all else None
    if not return_all:
        return out
    P00, P01, P10, P11, K0, K1 = c["_state"]
    Pm = np.stack([np.stack([P00, P01], -1), np.stack([P10, P11], -1)], -2)
    return BatchResult(angle=out, bias=outb, P=Pm, K=np.stack([K0, K1], -1))


# --------------------------------------------------------------------------------------------
# filterpy equivalent (textbook update)
# --------------------------------------------------------------------------------------------

def make_filterpy(q_angle: float = 0.003, q_gyro: float = 0.03, r_angle: float = 0.23 ** 2,
                  form: str = "lauszus", dt: float = DT0_THESIS, *,
                  P0: Sequence[float] = P0_THESIS, x0: Sequence[float] = (0.0, 0.0)
                  ) -> "filterpy.kalman.KalmanFilter":
    """A ``filterpy.kalman.KalmanFilter`` configured as the 2-state angle/bias filter.

    ``F = [[1, -Δt], [0, 1]]``, ``B = [[Δt], [0]]`` (the gyro rate is the control input ``u``),
    ``H = [[1, 0]]``, ``R = [[r_angle]]``, ``Q = diag(process_noise(form, ...))``.
    filterpy's update is the textbook one (Joseph form), so the sketch's in-place covariance
    overwrite (``form="thesis"``) cannot be expressed: use ``"thesis_corrected"`` for the
    sketch's Q with the textbook update. Call :func:`set_filterpy_dt` when Δt changes.
    """
    from filterpy.kalman import KalmanFilter

    _check_params(q_angle, q_gyro, r_angle)
    if _check_form(form)[1] != "standard":
        raise ValueError(f"form {form!r} uses the sketch's in-place covariance update, which a "
                         "filterpy KalmanFilter cannot reproduce; use 'thesis_corrected'")
    kf = KalmanFilter(dim_x=2, dim_z=1, dim_u=1)
    kf.x = np.array([[float(x0[0])], [float(x0[1])]])
    kf.P = np.diag([float(P0[0]), float(P0[1])])
    kf.H = np.array([[1.0, 0.0]])
    kf.R = np.array([[float(r_angle)]])
    kf._thesis_params = (form, float(q_angle), float(q_gyro))
    set_filterpy_dt(kf, dt)
    return kf


def set_filterpy_dt(kf: "filterpy.kalman.KalmanFilter", dt: float) -> None:
    """Set ``F``, ``B`` and ``Q`` of a filter made by :func:`make_filterpy` for step ``dt``."""
    form, qa, qg = kf._thesis_params
    kf.F = np.array([[1.0, -dt], [0.0, 1.0]])
    kf.B = np.array([[dt], [0.0]])
    q00, q11 = process_noise(form, qa, qg, dt)
    kf.Q = np.diag([float(q00), float(q11)])


def run_filterpy(z: ArrayLike, rate: ArrayLike, dt: ArrayLike, q_angle: float = 0.003,
                 q_gyro: float = 0.03, r_angle: float = 0.23 ** 2, form: str = "lauszus", *,
                 init: str = "zero", P0: Sequence[float] = P0_THESIS) -> np.ndarray:
    """Run :func:`make_filterpy`'s filter over 1-D ``z``, ``rate``.

    Parameters
    ----------
    z, rate : array_like (N,)
        Measured angles (rad) and gyro rates (rad/s).
    dt : float or array_like (N,)
        Step length(s) in s; ``F``, ``B`` and ``Q`` are rebuilt whenever it changes.
    q_angle, q_gyro, r_angle, form, init, P0 :
        As for :class:`AngleKalman` (a form with the textbook update only).

    Returns
    -------
    ndarray (N,)
        filterpy's posterior angle after every step.
    """
    _check_init(init)
    z, rate, dts = _series(z, rate, dt)
    x0 = (z[0], rate[0]) if init == "first" else (0.0, 0.0)
    kf = make_filterpy(q_angle, q_gyro, r_angle, form, float(dts[0]), P0=P0, x0=x0)
    out = np.empty_like(z)
    last = float(dts[0])
    for k in range(z.size):
        if dts[k] != last:
            set_filterpy_dt(kf, float(dts[k]))
            last = float(dts[k])
        kf.predict(u=np.array([[rate[k]]]))
        kf.update(z[k])
        out[k] = kf.x[0, 0]
    return out
