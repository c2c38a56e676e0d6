"""Orientation filters written to be read and changed: complementary, Mahony, Madgwick, and two
of VQF's ideas (rest detection, an accelerometer low-passed in the earth frame), plain numpy.

Notebook 10 teaches them in this order. Each filter is one short loop over the samples, with
the same conventions as the rest of :mod:`thesis_lib.estimators.orientation`: unit quaternions
``[w, x, y, z]`` sensor → earth, earth = ENU (x east, y magnetic north, z up), gyro in rad/s,
accelerometer as specific force (any unit: only its direction is used, except by
:func:`rest_detect`), magnetometer any unit or ``None`` (6D: the heading is left to the gyro).
``out[k]`` is the estimate after sample ``k``; ``q0`` is the estimate before sample 0 (default:
:func:`initial`, from the first accelerometer and magnetometer samples).

They are slow (a Python loop, some 20 µs per sample) and not tuned: they show the ideas. The
maintained implementations are :mod:`.packages` (``tests/test_teaching.py`` runs ``ahrs``
0.4.0's ``Mahony`` and ``Madgwick`` on the same BROAD samples and finds the same quaternions);
the filter the firmware runs, which combines the ideas, is :mod:`.qfilter` (its
:func:`~.qfilter.reference` is the numpy version of the C).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from thesis_lib.estimators.orientation import quat

__all__ = ["UP", "exp_step", "initial", "gyro_only", "tilt_correction", "heading_correction",
           "complementary", "mahony", "madgwick", "rest_detect", "earth_lowpass"]

UP = np.array([0.0, 0.0, 1.0])
"""The earth's vertical in ENU: where a level accelerometer's specific force points."""


# One-sample quaternion helpers: the same as :mod:`.quat`'s (which are vectorised over many
# samples and so slower on one), written out to keep the loops below fast enough for a class.

def _multiply(p, q) -> np.ndarray:
    """Hamilton product ``p ⊗ q`` of two quaternions (as :func:`.quat.multiply`)."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return np.array([pw * qw - px * qx - py * qy - pz * qz, pw * qx + px * qw + py * qz - pz * qy,
                     pw * qy - px * qz + py * qw + pz * qx, pw * qz + px * qy - py * qx + pz * qw])


def _cross(a, b) -> np.ndarray:
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _rotate(q, v) -> np.ndarray:
    """``q ⊗ v ⊗ q*`` (as :func:`.quat.rotate`)."""
    u = q[1:]
    t = 2.0 * _cross(u, v)
    return np.asarray(v, float) + q[0] * t + _cross(u, t)


def _conjugate(q) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]])


def exp_step(omega, dt: float) -> np.ndarray:
    """``exp(ω Δt / 2)``: the rotation by the body rate ``omega`` (rad/s) during ``dt`` (s).

    Its axis is ``ω/|ω|`` and its angle ``|ω| Δt``; ``q ⊗ exp_step(ω, Δt)`` turns the sensor
    about its **own** axes (the gyro measures body rates).
    """
    rotvec = np.asarray(omega, dtype=float) * dt
    angle = float(np.linalg.norm(rotvec))
    if angle == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.array([np.cos(angle / 2), *(np.sin(angle / 2) / angle * rotvec)])


def initial(acc, mag=None) -> np.ndarray:
    """Orientation from one accelerometer sample (tilt) and one magnetometer sample (heading;
    ``None``: heading 0): the earth's axes up = a/|a|, east = m × up, north = up × east, written
    in sensor coordinates, are the rows of the sensor → earth rotation matrix."""
    up = np.asarray(acc, float) / np.linalg.norm(acc)
    m = np.array([0.0, 1.0, 0.0]) if mag is None else np.asarray(mag, float)
    if mag is None:          # any horizontal direction will do as "north"
        m = _cross(up, _cross([1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 1.0, 0.0], up))
    east = _cross(m, up)
    east /= np.linalg.norm(east)
    north = _cross(up, east)
    x, y, z, w = Rotation.from_matrix(np.array([east, north, up])).as_quat()
    return np.array([w, x, y, z])


def gyro_only(gyr, rate_hz: float, q0=(1.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    """Integrate the body rates alone, ``q ← q ⊗ exp(ω Δt/2)``: no correction, so every gyro
    error (bias, noise, the step) accumulates."""
    q, dt = np.asarray(q0, float), 1.0 / rate_hz
    out = np.empty((len(gyr), 4))
    for k, w in enumerate(np.asarray(gyr, float)):
        q = _multiply(q, exp_step(w, dt))
        out[k] = q
    return out


def tilt_correction(q, acc) -> np.ndarray:
    """Rotation vector (earth frame) that turns the measured vertical, the specific force
    rotated to the earth, ``v = q a q*``, onto the true one (+z): axis ``v × z``, angle between
    them. It is horizontal, so it never changes the heading."""
    v = _rotate(q, acc)
    v = v / np.linalg.norm(v)
    axis = _cross(v, UP)
    s = float(np.linalg.norm(axis))
    return np.zeros(3) if s == 0.0 else axis / s * np.arctan2(s, float(v @ UP))


def heading_correction(q, mag) -> np.ndarray:
    """Rotation vector (earth frame) about the vertical that turns the horizontal part of the
    measured field, ``h = q m q*``, onto magnetic north (+y)."""
    h = _rotate(q, mag)
    return np.array([0.0, 0.0, np.arctan2(h[0], h[1])])


def _rotate_by(rotvec, q) -> np.ndarray:
    """``exp(e/2) ⊗ q``: turn the estimate by the earth-frame rotation vector ``e``."""
    return _multiply(exp_step(rotvec, 1.0), q)


def complementary(gyr, acc, mag, rate_hz: float, *, tau_acc: float = 2.0,
                  tau_mag: float = 5.0, q0=None) -> np.ndarray:
    """The complementary filter on quaternions: the gyro for the fast motion, the accelerometer
    (tilt) and the magnetometer (heading) for the slow truth.

    Each step: predict with the gyro, then turn a fraction ``k = Δt/τ`` of the way towards the
    tilt the accelerometer shows and the heading the magnetometer shows. About one axis this is
    the textbook ``θ ← (1 − k)(θ + ω Δt) + k θ_acc`` (``tests/test_teaching.py``): a low-pass
    on the accelerometer's angle plus a high-pass on the gyro's, crossing over at ``1/(2π τ)``.
    """
    dt = 1.0 / rate_hz
    q = initial(acc[0], None if mag is None else mag[0]) if q0 is None else np.asarray(q0, float)
    out = np.empty((len(gyr), 4))
    for k in range(len(gyr)):
        q = _multiply(q, exp_step(gyr[k], dt))                         # predict
        q = _rotate_by(min(dt / tau_acc, 1.0) * tilt_correction(q, acc[k]), q)
        if mag is not None:
            q = _rotate_by(min(dt / tau_mag, 1.0) * heading_correction(q, mag[k]), q)
        out[k] = q
    return out


def mahony(gyr, acc, mag, rate_hz: float, *, k_p: float = 1.0, k_i: float = 0.3, q0=None,
           return_bias: bool = False):
    """Mahony's explicit complementary filter: a PI controller on the direction errors.

    The error ``e`` (sensor frame) is the rotation that would bring the directions the estimate
    predicts (gravity, and the field's north–up plane) onto the measured ones, ``a × v_a`` (+
    ``m × v_m``). The gyro rate is corrected by ``k_p e + k_i ∫e dt``: the proportional term
    pulls the attitude, the integral one learns the gyro bias (``-k_i ∫e``, returned with
    ``return_bias``). Defaults ``k_p = 1``, ``k_i = 0.3`` are ``ahrs``'s.
    """
    dt = 1.0 / rate_hz
    q = initial(acc[0], None if mag is None else mag[0]) if q0 is None else np.asarray(q0, float)
    integral, out, bias = np.zeros(3), np.empty((len(gyr), 4)), np.empty((len(gyr), 3))
    for k in range(len(gyr)):
        a = acc[k] / np.linalg.norm(acc[k])
        e = _cross(a, _rotate(_conjugate(q), UP))           # gravity: measured × predicted
        if mag is not None:
            m = mag[k] / np.linalg.norm(mag[k])
            h = _rotate(q, m)                                        # field in the earth frame
            v_m = _rotate(_conjugate(q), [0.0, np.hypot(h[0], h[1]), h[2]])
            e = e + _cross(m, v_m / np.linalg.norm(v_m))
        integral = integral + e * dt
        q = _multiply(q, exp_step(gyr[k] + k_p * e + k_i * integral, dt))
        out[k], bias[k] = q, -k_i * integral
    return (out, bias) if return_bias else out


def _predicted(q, d) -> tuple[np.ndarray, np.ndarray]:
    """``f = R(q)ᵀ d`` (the earth vector ``d = [0, d_n, d_u]`` seen in the sensor frame) and its
    Jacobian ``∂f/∂q`` (3 × 4), the rotation matrix entries written as Madgwick does."""
    w, x, y, z = q
    _, dn, du = d
    f = dn * np.array([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)]) \
        + du * np.array([2 * (x * z - w * y), 2 * (w * x + y * z), 1 - 2 * (x * x + y * y)])
    jac = dn * np.array([[2 * z, 2 * y, 2 * x, 2 * w],
                         [0.0, -4 * x, 0.0, -4 * z],
                         [-2 * x, -2 * w, 2 * z, 2 * y]]) \
        + du * np.array([[-2 * y, 2 * z, -2 * w, 2 * x],
                         [2 * x, 2 * w, 2 * z, 2 * y],
                         [0.0, -4 * x, -4 * y, 0.0]])
    return f, jac


def madgwick(gyr, acc, mag, rate_hz: float, *, beta: float | None = None, q0=None) -> np.ndarray:
    """Madgwick's filter: the gyro's rate of change of ``q``, minus a step of fixed length
    ``β`` down the gradient of ``½|f(q)|²``, where ``f`` is what the estimate predicts the
    accelerometer (and magnetometer) should read minus what they read.

    ``β`` (rad/s) is how fast the correction may turn the estimate; defaults 0.033 (6D) and
    0.041 (with magnetometer), ``ahrs``'s, from Madgwick's report.
    """
    beta = (0.033 if mag is None else 0.041) if beta is None else beta
    dt = 1.0 / rate_hz
    q = initial(acc[0], None if mag is None else mag[0]) if q0 is None else np.asarray(q0, float)
    out = np.empty((len(gyr), 4))
    for k in range(len(gyr)):
        q_dot = 0.5 * _multiply(q, [0.0, *gyr[k]])
        f, jac = _predicted(q, UP)
        grad = jac.T @ (f - acc[k] / np.linalg.norm(acc[k]))
        if mag is not None:
            m = mag[k] / np.linalg.norm(mag[k])
            h = _rotate(q, m)
            f, jac = _predicted(q, [0.0, np.hypot(h[0], h[1]), h[2]])
            grad = grad + jac.T @ (f - m)
        norm = np.linalg.norm(grad)
        if norm > 0:
            q_dot = q_dot - beta * grad / norm
        q = q + q_dot * dt
        q = q / np.linalg.norm(q)
        out[k] = q
    return out


def _lowpass(x, rate_hz: float, tau: float) -> np.ndarray:
    """First-order low-pass ``y ← y + (Δt/τ)(x − y)`` of the rows of ``x``, from ``x[0]``."""
    x = np.asarray(x, float)
    k = min(1.0 / (rate_hz * tau), 1.0)
    y, out = x[0].copy(), np.empty_like(x)
    for i, row in enumerate(x):
        y = y + k * (row - y)
        out[i] = y
    return out


def rest_detect(gyr, acc, rate_hz: float, *, th_gyr: float = np.radians(2.0),
                th_acc: float = 0.5, tau: float = 0.5, min_s: float = 1.5) -> np.ndarray:
    """VQF's rest detection, simplified: the sensor is at rest once the gyro (rad/s) and the
    accelerometer (m/s²) have stayed within ``th_gyr``, ``th_acc`` of their own ``tau``-s
    low-pass for ``min_s`` seconds. (Not "the gyro reads 0": an unknown bias would hide the
    rest.) At rest the gyro reads its bias, so the bias can be learnt: the low-pass of the
    gyro over a rest is the estimate."""
    quiet = ((np.linalg.norm(gyr - _lowpass(gyr, rate_hz, tau), axis=1) < th_gyr)
             & (np.linalg.norm(acc - _lowpass(acc, rate_hz, tau), axis=1) < th_acc))
    rest, run = np.zeros(len(quiet), bool), 0
    for k, ok in enumerate(quiet):
        run = run + 1 if ok else 0
        rest[k] = run >= min_s * rate_hz
    return rest


def earth_lowpass(q, acc, rate_hz: float, tau: float) -> np.ndarray:
    """The specific force rotated to the earth frame with the estimate ``q`` (N, 4), then
    low-passed (time constant ``tau`` s). There the linear acceleration averages out, because a
    hand-held or ship-borne sensor's velocity stays bounded (its mean is Δv/T → 0), while
    gravity stays: the low-pass points up even while the sensor is shaken. (VQF does this in
    an almost-inertial frame that also turns with the gyro-integrated heading.)"""
    return _lowpass(quat.rotate(q, acc), rate_hz, tau)
