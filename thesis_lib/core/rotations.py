"""Elementary rotations, Euler ZYX angles and homogeneous transforms (thesis §2.2–2.3).

Radians throughout. Conventions follow the thesis:

* ``rot_x``, ``rot_y``, ``rot_z`` are the active (counter-clockwise positive) rotations of
  Eq 2.2–2.4; the columns of a rotation matrix are the new axes written in the old frame
  (§2.2, remark after Eq 2.1).
* Euler ZYX (Eq 2.6): ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` — intrinsic yaw, pitch, roll
  about the current axes, equal to extrinsic roll, pitch, yaw about the fixed axes (§2.3).
  In the thesis's symbols yaw = α, pitch = β, roll = γ.
* Euler extraction (Eq 2.7) has two singular cases, ``R31 = -1`` (pitch = +π/2) and
  ``R31 = +1`` (pitch = -π/2). The thesis's singular branch (α = 0, β = π/2,
  γ = atan2(R12, R22)) is only right for ``R31 = -1``; :func:`matrix_to_euler_zyx` handles
  both, keeping the thesis's convention **yaw = 0** in the singular case by default
  (``zero="roll"`` puts the free angle into yaw instead). :func:`matrix_to_euler_zyx_thesis`
  reproduces the printed formulas exactly, so the notebooks can show where they fail.

Argument order. Angles go in and come out as **(roll, pitch, yaw)** (the package's one order
for a base attitude, see :mod:`thesis_lib.core.angles`): :func:`euler_zyx_to_matrix` and
:func:`zyx_entries` take them by keyword only, and the extractions return an :class:`RPY`
named tuple, so ``matrix_to_euler_zyx(R).matrix()`` reproduces ``R``.

The functions work on plain ``math`` floats and small ``numpy`` arrays: they are on the hot
path of the inverse kinematics (a few microseconds per call).
"""
from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np

from thesis_lib.core.angles import zyx_products

__all__ = [
    "rot_x", "rot_y", "rot_z", "RPY",
    "euler_zyx_to_matrix", "zyx_entries", "matrix_to_euler_zyx", "matrix_to_euler_zyx_thesis",
    "homogeneous", "transl", "trot_x", "trot_y", "trot_z", "inv_homogeneous",
    "is_rotation", "as_rotation", "as_homogeneous", "SINGULAR_TOL",
]

SINGULAR_TOL = 1e-12
"""``cos(pitch)`` below which :func:`matrix_to_euler_zyx` treats ``R`` as gimbal-locked."""


def _scalar(a, name: str) -> float:
    try:
        v = float(a)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real number (radians), got {a!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    return v


def rot_x(a: float) -> np.ndarray:
    """Rotation by ``a`` rad about x (roll), Eq 2.2.

    Parameters
    ----------
    a : float
        Angle in radians, counter-clockwise positive.

    Returns
    -------
    numpy.ndarray
        3x3 rotation matrix ``[[1, 0, 0], [0, c, -s], [0, s, c]]``.
    """
    a = _scalar(a, "rot_x angle")
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Rotation by ``a`` rad about y (pitch), Eq 2.3: ``[[c, 0, s], [0, 1, 0], [-s, 0, c]]``."""
    a = _scalar(a, "rot_y angle")
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Rotation by ``a`` rad about z (yaw), Eq 2.4: ``[[c, -s, 0], [s, c, 0], [0, 0, 1]]``."""
    a = _scalar(a, "rot_z angle")
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class RPY(NamedTuple):
    """Euler ZYX angles in the package's order, radians: roll γ, pitch β, yaw α."""

    roll: float
    pitch: float
    yaw: float

    def matrix(self) -> np.ndarray:
        """``Rz(yaw) Ry(pitch) Rx(roll)`` of these angles (:func:`euler_zyx_to_matrix`)."""
        return euler_zyx_to_matrix(roll=self.roll, pitch=self.pitch, yaw=self.yaw)


def euler_zyx_to_matrix(*, roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Euler ZYX rotation ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``, written out as in Eq 2.6.

    Parameters
    ----------
    roll, pitch, yaw : float
        γ, β, α of the thesis, radians (keyword-only: the order cannot be mixed up).

    Returns
    -------
    numpy.ndarray
        3x3 rotation matrix.
    """
    e = zyx_entries(roll=_scalar(roll, "roll"), pitch=_scalar(pitch, "pitch"),
                    yaw=_scalar(yaw, "yaw"))
    return np.array([e[0:3], e[3:6], e[6:9]])


def zyx_entries(*, roll: float, pitch: float, yaw: float) -> tuple[float, ...]:
    """The nine entries of Eq 2.6, row-major, as plain floats (no validation).

    :func:`euler_zyx_to_matrix`, the forward kinematics and the inverse-kinematics kernels all
    use it (the kernels work on these floats directly, a few µs per solve); the entries are
    written out once, in :func:`thesis_lib.core.angles.zyx_products`.

    Parameters
    ----------
    roll, pitch, yaw : float
        γ, β, α in radians (finite; not checked here), keyword-only.

    Returns
    -------
    tuple of float
        ``(R11, R12, R13, R21, R22, R23, R31, R32, R33)``.
    """
    return zyx_products(math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                        math.cos(yaw), math.sin(yaw))


def as_rotation(R, name: str = "R") -> np.ndarray:
    """Return ``R`` as a float 3x3 array (or the 3x3 block of a 4x4), or raise ``ValueError``."""
    M = np.asarray(R, dtype=float)
    if M.shape == (4, 4):
        M = M[:3, :3]
    if M.shape != (3, 3):
        raise ValueError(f"{name} must be a 3x3 rotation (or 4x4 homogeneous) matrix, "
                         f"got shape {M.shape}")
    if not all(map(math.isfinite, M.ravel().tolist())):   # cheaper than np.isfinite here
        raise ValueError(f"{name} has non-finite entries: {M.tolist()}")
    return M


def as_homogeneous(T, name: str = "T") -> np.ndarray:
    """Return ``T`` as a float 4x4 array, or raise ``ValueError`` naming the problem."""
    M = np.asarray(T, dtype=float)
    if M.shape != (4, 4):
        raise ValueError(f"{name} must be a 4x4 homogeneous transform, got shape {M.shape}")
    if not np.all(np.isfinite(M)):
        raise ValueError(f"{name} has non-finite entries")
    if not np.allclose(M[3], [0.0, 0.0, 0.0, 1.0], atol=1e-9):
        raise ValueError(f"{name} last row must be [0, 0, 0, 1], got {M[3].tolist()}")
    return M


def is_rotation(R, tol: float = 1e-9) -> bool:
    """True when ``R`` is 3x3, orthonormal (``RᵀR = I`` within ``tol``) with ``det R = +1``."""
    M = np.asarray(R, dtype=float)
    if M.shape != (3, 3) or not np.all(np.isfinite(M)):
        return False
    return bool(np.allclose(M.T @ M, np.eye(3), atol=tol)
                and abs(np.linalg.det(M) - 1.0) < tol * 10)


def matrix_to_euler_zyx(R, *, zero: Literal["yaw", "roll"] = "yaw",
                        tol: float = SINGULAR_TOL, check: bool = False) -> RPY:
    """Euler ZYX angles ``RPY(roll, pitch, yaw)`` of a rotation matrix (Eq 2.7, corrected).

    Regular case (``cos(pitch) > tol``)::

        yaw   = atan2(R21, R11)
        pitch = atan2(-R31, sqrt(R11² + R21²))      # = sqrt(R32² + R33²) for a rotation
        roll  = atan2(R32, R33)

    with pitch in (-π/2, π/2) and yaw, roll in (-π, π].

    Singular cases (gimbal lock, ``R11 = R21 = 0``): only yaw ∓ roll is determined.

    * ``R31 = -1`` (pitch = +π/2): ``R12 = sin(roll - yaw)``, ``R22 = cos(roll - yaw)``.
    * ``R31 = +1`` (pitch = -π/2): ``R12 = -sin(roll + yaw)``, ``R22 = cos(roll + yaw)``.

    With ``zero="yaw"`` (default, the thesis's convention α = 0) roll takes the free angle:
    ``roll = atan2(R12, R22)`` for R31 = -1 (the thesis's formula) and
    ``roll = atan2(-R12, R22)`` for R31 = +1 (missing from the thesis). With ``zero="roll"``
    yaw takes it: ``yaw = atan2(-R12, R22)`` in both cases. Either way
    ``result.matrix()`` reproduces ``R``.

    Parameters
    ----------
    R : array_like
        3x3 rotation matrix, or a 4x4 homogeneous transform (its rotation block is used).
    zero : {"yaw", "roll"}
        Which angle is set to 0 in the singular case.
    tol : float
        Threshold on ``cos(pitch) = hypot(R11, R21)`` below which ``R`` is singular.
    check : bool
        If True, raise ``ValueError`` unless ``R`` is orthonormal with det +1 (off by default:
        this function is on the IK hot path and its inputs come from products of rotations).

    Returns
    -------
    RPY
        ``(roll, pitch, yaw)`` in radians.
    """
    if zero not in ("yaw", "roll"):
        raise ValueError(f"zero must be 'yaw' or 'roll', got {zero!r}")
    M = as_rotation(R)
    if check and not is_rotation(M, 1e-6):
        raise ValueError("R is not a rotation matrix (RᵀR != I or det R != +1 within 1e-6): "
                         f"{M.tolist()}")
    (r11, r12, _), (r21, r22, _), (r31, r32, r33) = M.tolist()
    cb = math.hypot(r11, r21)
    if cb > tol:
        return RPY(math.atan2(r32, r33), math.atan2(-r31, cb), math.atan2(r21, r11))
    if r31 < 0.0:       # pitch = +pi/2: R12 = sin(roll - yaw), R22 = cos(roll - yaw)
        diff = math.atan2(r12, r22)          # roll - yaw
        return RPY(diff, math.pi / 2, 0.0) if zero == "yaw" else RPY(0.0, math.pi / 2, -diff)
    # pitch = -pi/2: R12 = -sin(roll + yaw), R22 = cos(roll + yaw)
    tot = math.atan2(-r12, r22)              # roll + yaw
    return RPY(tot, -math.pi / 2, 0.0) if zero == "yaw" else RPY(0.0, -math.pi / 2, tot)


def matrix_to_euler_zyx_thesis(R, variant: Literal["eq2.7", "appendix_b"] = "eq2.7") -> RPY:
    """The thesis's Euler extraction exactly as printed, for comparison only.

    ``variant="eq2.7"`` (§2.3.1)::

        if R11 == R21 == 0:  α = 0, β = π/2, γ = atan2(R12, R22)
        else:                α = atan2(R21, R11),
                             β = atan2(-R31, sqrt(R31² + R33²)),   # printed
                             γ = atan2(R32, R33)

    ``variant="appendix_b"`` (MATLAB listing): no singular branch,
    ``β = atan2(-R31, sqrt(R32² + R33²))`` (γ is not computed there; Eq 2.7's γ is returned).

    The printed β is wrong whenever ``R31² + R33² != cos²β`` (i.e. almost always); the
    singular branch is wrong for ``R31 = +1``. Use :func:`matrix_to_euler_zyx` for real work.

    Returns
    -------
    RPY
        ``(γ, β, α)`` = (roll, pitch, yaw) as the thesis would compute them.
    """
    M = as_rotation(R)
    r11, r12, r21, r22 = M[0, 0], M[0, 1], M[1, 0], M[1, 1]
    r31, r32, r33 = M[2, 0], M[2, 1], M[2, 2]
    if variant == "eq2.7":
        if r11 == 0.0 and r21 == 0.0:
            return RPY(math.atan2(r12, r22), math.pi / 2, 0.0)
        return RPY(math.atan2(r32, r33), math.atan2(-r31, math.sqrt(r31 ** 2 + r33 ** 2)),
                   math.atan2(r21, r11))
    if variant == "appendix_b":
        return RPY(math.atan2(r32, r33), math.atan2(-r31, math.sqrt(r32 ** 2 + r33 ** 2)),
                   math.atan2(r21, r11))
    raise ValueError(f"variant must be 'eq2.7' or 'appendix_b', got {variant!r}")


# --------------------------------------------------------------------------- homogeneous
def homogeneous(R=None, p=None) -> np.ndarray:
    """4x4 homogeneous transform ``[[R, p], [0, 1]]`` (Eq 2.1).

    Parameters
    ----------
    R : array_like, optional
        3x3 rotation (identity when omitted).
    p : array_like, optional
        Translation, 3 numbers (zero when omitted).
    """
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = as_rotation(R)
    if p is not None:
        v = np.asarray(p, dtype=float).reshape(-1)
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError(f"p must be 3 finite numbers, got {p!r}")
        T[:3, 3] = v
    return T


def transl(x: float, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    """Pure translation ``T(x, y, z)`` as a 4x4 matrix (``Tx``, ``Tz`` of Eq 2.9)."""
    T = np.eye(4)
    T[0, 3], T[1, 3], T[2, 3] = _scalar(x, "x"), _scalar(y, "y"), _scalar(z, "z")
    return T


def trot_x(a: float) -> np.ndarray:
    """4x4 homogeneous rotation about x (``Rx`` of Eq 2.9)."""
    return homogeneous(rot_x(a))


def trot_y(a: float) -> np.ndarray:
    """4x4 homogeneous rotation about y."""
    return homogeneous(rot_y(a))


def trot_z(a: float) -> np.ndarray:
    """4x4 homogeneous rotation about z (``Rz`` of Eq 2.9)."""
    return homogeneous(rot_z(a))


def inv_homogeneous(T) -> np.ndarray:
    """Inverse of a rigid transform: ``[[Rᵀ, -Rᵀp], [0, 1]]`` (no general matrix inverse)."""
    M = as_homogeneous(T)
    R, p = M[:3, :3], M[:3, 3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ p
    return out
