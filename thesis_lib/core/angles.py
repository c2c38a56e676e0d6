"""The one home of angle utilities: wrapping and vectorised Euler ZYX matrices.

Wrap range. Every wrap of the package returns an angle in **(−π, π]**: ``π`` stays ``π`` and
``−π`` becomes ``π``, as the firmware's ``wrap_pi`` (``firmware/basecomp/kalman.cpp``) and
the Kalman filters do. Three flavours, one range:

:func:`wrap_angle`
    Arrays (and scalars, returned as a 0-d array): ``π − mod(π − a, 2π)``.
:func:`wrap_angle_scalar`
    One Python float, on the hot paths of the inverse kinematics (no numpy call):
    ``math.remainder(a, 2π)``, which is exact, with ``−π`` mapped to ``π``.
:func:`wrap_angle_f32`
    One ``numpy.float32`` by whole-turn subtraction, statement for statement what the float C
    code of the firmware does (the float32 mirror of :class:`thesis_lib.estimators.kalman.AngleKalman`).

Base attitude. The package's public order for a base attitude is **(roll, pitch, yaw)** in
radians (γ, β, α of the thesis), the order of ``Twin.set_attitude``, of the firmware's ``F``
reply and of :func:`zyx_matrices` here. The matrix is always ``Rz(yaw) Ry(pitch) Rx(roll)``
(Eq 2.6, body → world).

Firmware: `kalman.cpp` (`wrap_pi`)
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["TWO_PI", "wrap_angle", "wrap_angle_scalar", "wrap_angle_f32", "zyx_matrices",
           "zyx_products"]

TWO_PI = 2.0 * math.pi
"""One turn, rad."""


def wrap_angle(a: ArrayLike) -> np.ndarray:
    """Wrap angle(s) to (−π, π].

    Parameters
    ----------
    a : array_like
        Angle(s) in rad.

    Returns
    -------
    ndarray
        ``a`` shifted by whole turns into (−π, π] (``π`` stays ``π``, ``−π`` becomes ``π``).
    """
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2.0 * np.pi)


def wrap_angle_scalar(a: float) -> float:
    """One float wrapped to (−π, π] (exact: ``math.remainder``, then ``−π → π``)."""
    r = math.remainder(a, TWO_PI)
    return math.pi if r == -math.pi else r


_PI32 = np.float32(math.pi)
_TWO_PI32 = np.float32(TWO_PI)


def wrap_angle_f32(a: np.float32) -> np.float32:
    """Float32 wrap to (−π, π] by whole-turn subtraction, as the firmware's C does it
    (``while (a > PI) a -= TWO_PI; while (a <= -PI) a += TWO_PI;``). Values beyond ±1e6 (and
    NaN) are returned unchanged, as the loops would take forever on them."""
    if not (-1.0e6 < a < 1.0e6):
        return a
    while a > _PI32:
        a = np.float32(a - _TWO_PI32)
    while a <= -_PI32:
        a = np.float32(a + _TWO_PI32)
    return a


def zyx_matrices(*, roll: Any, pitch: Any, yaw: Any) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` (Eq 2.6), vectorised; body → world.

    Keyword-only, so the order cannot be mixed up. The scalar version, with validation, is
    :func:`thesis_lib.core.rotations.euler_zyx_to_matrix`; both write out the same entries.

    Parameters
    ----------
    roll, pitch, yaw : float or array_like
        γ, β, α in rad; broadcast against each other.

    Returns
    -------
    ndarray
        Shape ``broadcast_shape + (3, 3)``: (3, 3) for scalars, (N, 3, 3) for (N,) arrays.
    """
    g, b, a = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (roll, pitch, yaw)))
    e = zyx_products(np.cos(g), np.sin(g), np.cos(b), np.sin(b), np.cos(a), np.sin(a))
    return np.stack(e, axis=-1).reshape(g.shape + (3, 3))


def zyx_products(cr, sr, cp, sp, cy, sy) -> tuple:
    """The nine entries of Eq 2.6, row-major, from the cosines and sines of roll, pitch, yaw.

    The one place the Euler ZYX matrix is written out. Works on floats (the inverse-kinematics
    kernels, through :func:`thesis_lib.core.rotations.zyx_entries`) and on arrays
    (:func:`zyx_matrices`) alike.

    Returns
    -------
    tuple
        ``(R11, R12, R13, R21, R22, R23, R31, R32, R33)``.
    """
    return (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
            -sp, cp * sr, cp * cr)
