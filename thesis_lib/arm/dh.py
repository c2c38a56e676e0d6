"""Denavit–Hartenberg frame assignment from two joint axes (§2.4.1, Figure 6).

The thesis lists the procedure that places frame {1} from frame {0} and the axis of the next
joint: ``x1`` along the common normal of ``z0`` and ``z1``, then the four parameters are read
geometrically — rotate about ``z0`` by θ until ``x0 ∥ x1``, translate along ``z0`` by d, along
``x1`` by a, rotate about ``x1`` by α until ``z0 ∥ z1`` — and their product is Eq 2.9
(:func:`thesis_lib.arm.kinematics.dh_transform`). :func:`assign` performs it on actual lines in
space and returns the parameters, the frame and the four intermediate frames.

Special cases (the thesis names the first): parallel axes — the normal may be anywhere along
them; it is taken through O0 (d = 0); intersecting axes — a = 0 and x1 = ±(z0 × z1), the sign
taken as ``z0 × z1``; coincident axes — x1 = x0 (θ = 0) and O1 is the foot of O0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from thesis_lib.arm.kinematics import dh_transform

__all__ = ["DHAssignment", "assign", "assign_chain"]

TOL = 1e-9


@dataclass(frozen=True)
class DHAssignment:
    """The result of one DH step from frame {0} to frame {1}."""

    theta: float
    d: float
    a: float
    alpha: float
    frame: np.ndarray
    """4×4 pose of {1} in the coordinates {0} is given in."""
    steps: tuple[np.ndarray, ...]
    """Frame {0} after Rz(θ), ·Tz(d), ·Tx(a), ·Rx(α) (the last equals :attr:`frame`)."""
    case: str
    """``"skew"``, ``"intersecting"``, ``"parallel"`` or ``"coincident"``."""

    @property
    def params(self) -> tuple[float, float, float, float]:
        return (self.theta, self.d, self.a, self.alpha)


def _unit(v, what: str) -> np.ndarray:
    v = np.asarray(v, dtype=float).reshape(3)
    n = float(np.linalg.norm(v))
    if not math.isfinite(n) or n < TOL:
        raise ValueError(f"dh.assign: {what} must be a finite non-zero vector, got {v}")
    return v / n


def assign(T0, point, axis) -> DHAssignment:
    """Place frame {1} on the joint axis through ``point`` along ``axis``, from frame ``T0``.

    Parameters
    ----------
    T0 : array_like
        4×4 pose of frame {0}; its z axis is the previous joint axis.
    point, axis : sequence of 3 float
        A point of the next joint axis and its direction (= z1), same coordinates as T0.

    Returns
    -------
    DHAssignment
        θ, d, a (≥ 0), α and frame {1}, with ``frame == T0 @ dh_transform(θ, d, a, α)``.
    """
    T0 = np.asarray(T0, dtype=float)
    if T0.shape != (4, 4):
        raise ValueError(f"dh.assign: T0 must be 4x4, got shape {T0.shape}")
    o0, x0, z0 = T0[:3, 3], T0[:3, 0], T0[:3, 2]
    p = np.asarray(point, dtype=float).reshape(3)
    z1 = _unit(axis, "axis")
    w = p - o0
    n = np.cross(z0, z1)
    nn = float(np.linalg.norm(n))
    if nn > 1e-9:
        # closest points of the two lines: o0 + s z0 and p + u z1
        b = float(z0 @ z1)
        dd, e = float(z0 @ w), float(z1 @ w)
        den = 1.0 - b * b
        s = (dd - b * e) / den
        u = (b * dd - e) / den
        f0, f1 = o0 + s * z0, p + u * z1
        gap = f1 - f0
        if np.linalg.norm(gap) > 1e-9:
            x1, case = gap / np.linalg.norm(gap), "skew"
        else:
            x1, case = n / nn, "intersecting"
        o1 = f1
    else:
        # parallel: the normal through O0
        f1 = p + float(z1 @ (o0 - p)) * z1
        gap = f1 - o0
        if np.linalg.norm(gap) > 1e-9:
            x1, case = gap / np.linalg.norm(gap), "parallel"
        else:
            x1, case = x0 - float(x0 @ z1) * z1, "coincident"
            x1 /= np.linalg.norm(x1)
        o1 = f1
    y1 = np.cross(z1, x1)
    T1 = np.eye(4)
    T1[:3, 0], T1[:3, 1], T1[:3, 2], T1[:3, 3] = x1, y1, z1, o1
    # parameters, in frame {0}'s own coordinates
    R0 = T0[:3, :3]
    x1_0, o1_0 = R0.T @ x1, R0.T @ (o1 - o0)
    theta = math.atan2(x1_0[1], x1_0[0])
    d = float(o1_0[2])
    a = float(np.hypot(o1_0[0], o1_0[1]))
    alpha = math.atan2(float(np.cross(z0, z1) @ x1), float(z0 @ z1))   # about x1: z0 -> z1
    steps = []
    T = T0.copy()
    for M in (dh_transform(theta, 0, 0, 0), dh_transform(0, d, 0, 0),
              dh_transform(0, 0, a, 0), dh_transform(0, 0, 0, alpha)):
        T = T @ M
        steps.append(T.copy())
    return DHAssignment(theta, d, a, alpha, T1, tuple(steps), case)


def assign_chain(T0, axes: Sequence[tuple[Sequence[float], Sequence[float]]]
                 ) -> list[DHAssignment]:
    """:func:`assign` along a chain: ``axes`` = [(point, direction) of joint 2, 3, …, tool]."""
    out, T = [], np.asarray(T0, dtype=float)
    for p, z in axes:
        r = assign(T, p, z)
        out.append(r)
        T = r.frame
    return out
