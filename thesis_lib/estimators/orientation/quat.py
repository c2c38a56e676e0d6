"""Unit quaternions ``[w, x, y, z]``, vectorised over leading axes (Hamilton convention).

A quaternion ``q`` here maps sensor to earth coordinates, ``v_E = q ⊗ v_S ⊗ q*`` (BROAD's
``opt_quat`` convention). Radians throughout.

Firmware: `qfilter.cpp` (the same operations in float32)
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["multiply", "conjugate", "normalize", "rotate", "from_axis_angle", "from_zyx",
           "to_zyx", "angle", "canonical"]


def _q(q: ArrayLike) -> np.ndarray:
    a = np.asarray(q, dtype=float)
    if a.shape[-1] != 4:
        raise ValueError(f"quaternions need a last axis of 4 ([w, x, y, z]), got shape {a.shape}")
    return a


def multiply(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` (broadcast over leading axes)."""
    a, b = _q(a), _q(b)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def conjugate(q: ArrayLike) -> np.ndarray:
    """``q*`` (the inverse of a unit quaternion)."""
    return _q(q) * np.array([1.0, -1.0, -1.0, -1.0])


def normalize(q: ArrayLike) -> np.ndarray:
    """``q / |q|`` (rows of zero norm become NaN)."""
    q = _q(q)
    with np.errstate(invalid="ignore", divide="ignore"):
        return q / np.linalg.norm(q, axis=-1, keepdims=True)


def rotate(q: ArrayLike, v: ArrayLike) -> np.ndarray:
    """``q ⊗ v ⊗ q*`` for vectors ``v`` (..., 3)."""
    q = _q(q)
    v = np.asarray(v, dtype=float)
    u, w = q[..., 1:], q[..., :1]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def from_axis_angle(axis: ArrayLike, angle: ArrayLike) -> np.ndarray:
    """Rotation by ``angle`` (rad) about the unit ``axis`` (..., 3)."""
    axis = np.asarray(axis, dtype=float)
    half = 0.5 * np.asarray(angle, dtype=float)[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * axis], axis=-1)


def from_zyx(roll: ArrayLike, pitch: ArrayLike, yaw: ArrayLike) -> np.ndarray:
    """``R_z(yaw) R_y(pitch) R_x(roll)`` (body → world, ZYX) as quaternions."""
    r, p, y = (0.5 * np.asarray(v, dtype=float) for v in (roll, pitch, yaw))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.stack([cy * cp * cr + sy * sp * sr,
                     cy * cp * sr - sy * sp * cr,
                     cy * sp * cr + sy * cp * sr,
                     sy * cp * cr - cy * sp * sr], axis=-1)


def to_zyx(q: ArrayLike) -> np.ndarray:
    """ZYX ``(roll, pitch, yaw)`` (..., 3) of unit quaternions (inverse of :func:`from_zyx`)."""
    w, x, y, z = np.moveaxis(_q(q), -1, 0)
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def angle(q: ArrayLike) -> np.ndarray:
    """Rotation angle in [0, π] of unit quaternions, ``2 atan2(|xyz|, |w|)``."""
    q = _q(q)
    return 2.0 * np.arctan2(np.linalg.norm(q[..., 1:], axis=-1), np.abs(q[..., 0]))


def canonical(q: ArrayLike) -> np.ndarray:
    """``q`` with ``w >= 0`` (``q`` and ``-q`` are the same rotation)."""
    q = _q(q)
    return np.where(q[..., :1] < 0, -q, q)
