"""Forward kinematics of the RRR pointing arm on a rotating base (thesis §2.4, §2.5.3, §4).

* :func:`dh_transform` — one Denavit–Hartenberg link, ``A = Rz(θ) Tz(d) Tx(a) Rx(α)``
  (Eq 2.9, with the translation column ``a cos θ, a sin θ, d``; the thesis prints
  ``α_i cos θ_i, α_i sin θ_i`` there, a typo shown by :func:`dh_transform_as_printed`).
* :class:`Arm` — the anthropomorphic arm of Table 1 with the link lengths of Appendix B,
  its end-effector pose on a base of attitude ``base = (roll, pitch, yaw)``::

      T_final = [[Rz(yaw) Ry(pitch) Rx(roll), 0], [0, 1]] · A1(θ1) · A2(θ2) · A3(θ3)   (Eq 4.1)

  and the pointing of the end-effector x axis, ``(yaw_e, pitch_e)`` = (α, β) of Eq 2.7
  applied to ``T_final`` (the orientation state ``x_e`` of Eq 2.21 with the base included),
  with its analytic 2x3 Jacobian.

World frame (§4): z up (against gravity), x north, y west. Radians, centimetres. Every
``base`` argument is the base attitude **(roll, pitch, yaw)**, the package's one order
(:mod:`thesis_lib.core.angles`).

Pointing in closed form. The end-effector x axis in the arm's base frame is the first
column of ⁰₃T (Eq 2.10), ``u(θ) = [C23·C1, C23·S1, S23]`` with ``C23 = cos(θ2+θ3)``. In the
world it is ``d = R_b u`` with ``R_b = R_zyx(base)``, and::

    yaw_e   = atan2(d_y, d_x)
    pitch_e = atan2(-d_z, hypot(d_x, d_y)) = -asin(d_z)

Only θ1 and θ2+θ3 matter; the pointing never depends on the link lengths. Note the sign:
ZYX pitch is positive when x tilts *down* (towards -z), so an arm raised by θ2+θ3 > 0
has pitch_e = -(θ2+θ3) on a level base (Eq 2.21).

Jacobian (derivation). With ``ρ = hypot(d_x, d_y)`` and ``|d| = 1``::

    ∂yaw_e/∂θj   = (d_x ∂d_y/∂θj - d_y ∂d_x/∂θj) / ρ²
    ∂pitch_e/∂θj = -(∂d_z/∂θj) / ρ

    ∂u/∂θ1 = [-C23·S1, C23·C1, 0],   ∂u/∂θ2 = ∂u/∂θ3 = [-S23·C1, -S23·S1, C23]

and ``∂d/∂θj = R_b ∂u/∂θj``. Columns 2 and 3 are always equal (θ2 and θ3 enter only as
their sum), so ``JᵀJ`` is singular and J has rank ≤ 2. At ``ρ = 0`` (x axis vertical) yaw
and its derivative are undefined; the pointing functions raise ``ValueError`` there.

Everything on the hot path is plain ``math`` on floats (a few µs per call); no sympy.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Sequence, Union

import numpy as np

from thesis_lib.core.rotations import RPY, euler_zyx_to_matrix, matrix_to_euler_zyx, zyx_entries

__all__ = ["dh_transform", "dh_transform_as_printed", "Arm", "as_vec3", "base_rotation",
           "pointing_vector",
           "pointing_kernel", "pointing_jacobian_kernel", "Vec3",
           "L1_CM", "L2_CM", "L3_CM", "JOINT_LIMIT", "VERTICAL_TOL"]

Vec3 = Union[Sequence[float], np.ndarray]
"""Three angles in radians: a sequence of 3 numbers or an array of 3 elements."""

L1_CM = 3.567
"""Link 1 (base to shoulder height), cm — Appendix B ``L1 = 0.3567*10``."""
L2_CM = 10.99
"""Link 2 (upper arm), cm — Appendix B ``L2 = 1.099*10``."""
L3_CM = 4.5
"""Link 3 (forearm to the pointing tip), cm — Appendix B ``L3 = 0.45*10``."""
JOINT_LIMIT = math.pi / 2
"""Joint travel ±90° (§4, HS-422 servos; the firmware clamps to [-90°, 90°])."""

VERTICAL_TOL = 1e-12
"""``hypot(d_x, d_y)`` of the pointing below which the x axis counts as vertical (yaw undefined)."""


def as_vec3(v: Vec3, name: str) -> tuple[float, float, float]:
    """Return ``v`` (any sequence of 3 real numbers, or a 3-element array) as 3 floats.

    Raises
    ------
    ValueError
        If ``v`` does not hold exactly three finite numbers; the message names ``name``.
    """
    if isinstance(v, np.ndarray) and v.ndim != 1 and v.size == 3:
        v = v.reshape(3)                      # column or row vectors, (3, 1) / (1, 3)
    try:
        a, b, c = v
        out = (float(a), float(b), float(c))
    except (TypeError, ValueError):
        shape = getattr(v, "shape", None)
        desc = f"shape {shape}" if shape is not None else repr(v)
        raise ValueError(f"{name} must be a sequence of 3 real numbers (radians), got {desc}"
                         ) from None
    if not (math.isfinite(out[0]) and math.isfinite(out[1]) and math.isfinite(out[2])):
        raise ValueError(f"{name} must be finite, got {out}")
    return out


def base_rotation(base: Vec3) -> tuple[float, ...]:
    """Row-major ``R_zyx`` of a base attitude ``(roll, pitch, yaw)`` (rad), as 9 floats.

    The validated entry to the float kernels below (:func:`pointing_kernel`,
    :func:`pointing_jacobian_kernel`); raises ``ValueError`` on anything but 3 finite numbers.
    """
    roll, pitch, yaw = as_vec3(base, "base (roll, pitch, yaw)")
    return zyx_entries(roll=roll, pitch=pitch, yaw=yaw)


# --------------------------------------------------------------------------- float kernels
def pointing_vector(yaw: float, pitch: float) -> np.ndarray:
    """Unit vector with ZYX yaw/pitch ``(yaw, pitch)``: ``[Cψ·Cβ, Sψ·Cβ, -Sβ]``.

    The first column of ``R_zyx(yaw, pitch, ·)`` (Eq 2.6): the direction that
    :meth:`Arm.pointing` maps back to ``(yaw, pitch)``.
    """
    cp = math.cos(pitch)
    return np.array([math.cos(yaw) * cp, math.sin(yaw) * cp, -math.sin(pitch)])


def pointing_kernel(R: Sequence[float], t1: float, t23: float
                    ) -> tuple[float, float, float]:
    """``(yaw_e, pitch_e, ρ)`` of the x axis ``d = R_b·[C23·C1, C23·S1, S23]``.

    The hot path of the forward pointing (no validation, plain floats).

    Parameters
    ----------
    R : sequence of 9 float
        Row-major ``R_zyx(base)`` (:func:`base_rotation`).
    t1, t23 : float
        θ1 and θ2 + θ3, rad (the pointing depends on nothing else).

    Returns
    -------
    tuple of float
        Yaw and pitch (Eq 2.7 on the first column of T_final) and ``ρ = hypot(d_x, d_y)``;
        yaw is meaningless when ``ρ < VERTICAL_TOL``.
    """
    c1, s1 = math.cos(t1), math.sin(t1)
    c23, s23 = math.cos(t23), math.sin(t23)
    ux, uy = c23 * c1, c23 * s1
    dx = R[0] * ux + R[1] * uy + R[2] * s23
    dy = R[3] * ux + R[4] * uy + R[5] * s23
    dz = R[6] * ux + R[7] * uy + R[8] * s23
    rho = math.hypot(dx, dy)
    return math.atan2(dy, dx), math.atan2(-dz, rho), rho


def pointing_jacobian_kernel(R: Sequence[float], t1: float, t23: float
                             ) -> tuple[float, float, float, float, float, float, float]:
    """Pointing and its Jacobian w.r.t. (θ1, θ2+θ3): ``(yaw, pitch, ρ, j11, j12, j21, j22)``.

    The 2x3 Jacobian of :meth:`Arm.pointing_jacobian` is ``[[j11, j12, j12], [j21, j22, j22]]``
    (derivation in the module docstring). Returns ``ρ = 0`` and zero derivatives when the x
    axis is vertical (``ρ < VERTICAL_TOL``), where yaw is undefined.

    Parameters
    ----------
    R : sequence of 9 float
        Row-major ``R_zyx(base)``.
    t1, t23 : float
        θ1 and θ2 + θ3, rad.
    """
    c1, s1 = math.cos(t1), math.sin(t1)
    c23, s23 = math.cos(t23), math.sin(t23)
    ux, uy = c23 * c1, c23 * s1
    r0, r1, r2, r3, r4, r5, r6, r7, r8 = R
    dx = r0 * ux + r1 * uy + r2 * s23
    dy = r3 * ux + r4 * uy + r5 * s23
    dz = r6 * ux + r7 * uy + r8 * s23
    rho2 = dx * dx + dy * dy
    if rho2 < VERTICAL_TOL * VERTICAL_TOL:
        return math.atan2(dy, dx), math.atan2(-dz, 0.0), 0.0, 0.0, 0.0, 0.0, 0.0
    rho = math.sqrt(rho2)
    # ∂u/∂θ1 = [-u_y, u_x, 0];  ∂u/∂θ23 = [-S23·C1, -S23·S1, C23];  ∂d/∂θ = R_b ∂u/∂θ
    ax, ay, az = -s23 * c1, -s23 * s1, c23
    d1x, d1y, d1z = -r0 * uy + r1 * ux, -r3 * uy + r4 * ux, -r6 * uy + r7 * ux
    d2x = r0 * ax + r1 * ay + r2 * az
    d2y = r3 * ax + r4 * ay + r5 * az
    d2z = r6 * ax + r7 * ay + r8 * az
    return (math.atan2(dy, dx), math.atan2(-dz, rho), rho,
            (dx * d1y - dy * d1x) / rho2, (dx * d2y - dy * d2x) / rho2,
            -d1z / rho, -d2z / rho)


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Denavit–Hartenberg link transform ``Rz(θ) Tz(d) Tx(a) Rx(α)`` (Eq 2.9, corrected).

    Parameters
    ----------
    theta : float
        Joint angle θ_i, rad (rotation about z_{i-1}).
    d : float
        Offset along z_{i-1}.
    a : float
        Link length along x_i.
    alpha : float
        Link twist α_i, rad (rotation about x_i).

    Returns
    -------
    numpy.ndarray
        4x4 matrix::

            [[cθ, -sθ cα,  sθ sα, a cθ],
             [sθ,  cθ cα, -cθ sα, a sθ],
             [0,      sα,     cα,    d],
             [0,       0,      0,    1]]
    """
    theta, d, a, alpha = (float(theta), float(d), float(a), float(alpha))
    for nm, v in (("theta", theta), ("d", d), ("a", a), ("alpha", alpha)):
        if not math.isfinite(v):
            raise ValueError(f"dh_transform: {nm} must be finite, got {v}")
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def dh_transform_as_printed(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Eq 2.9 exactly as the thesis prints it: ``α_i cos θ_i``, ``α_i sin θ_i`` in column 4.

    For comparison only. ``a`` is accepted and ignored, as in the printed matrix, which is
    therefore :func:`dh_transform` with the twist α in place of the length ``a``; it equals
    the correct matrix only when ``a == alpha`` (joint 1 of Table 1 would need
    a1 = α1 = π/2, which it is not).
    """
    del a
    return dh_transform(theta, d, alpha, alpha)


@dataclass(frozen=True)
class Arm:
    """The anthropomorphic RRR arm of the thesis (Table 1 DH parameters, Appendix B lengths).

    ======  =====  ====  ====  =====
    joint   θ_i    d_i   a_i   α_i
    ======  =====  ====  ====  =====
    1       θ1     L1    0     π/2
    2       θ2     0     L2    0
    3       θ3     0     L3    0
    ======  =====  ====  ====  =====

    Parameters
    ----------
    L1, L2, L3 : float
        Link lengths in cm (Appendix B: 3.567, 10.99, 4.5).
    joint_limits : tuple of (low, high)
        Travel of each joint in rad (±π/2, §4). Not enforced by :meth:`forward`;
        see :meth:`within_limits` and :meth:`clip`.
    """

    L1: float = L1_CM
    L2: float = L2_CM
    L3: float = L3_CM
    joint_limits: tuple[tuple[float, float], ...] = field(
        default=((-JOINT_LIMIT, JOINT_LIMIT),) * 3)

    def __post_init__(self) -> None:
        for nm in ("L1", "L2", "L3"):
            v = getattr(self, nm)
            if not (isinstance(v, numbers.Real) and math.isfinite(v) and v >= 0):
                raise ValueError(f"Arm.{nm} must be a finite length >= 0 (cm), got {v!r}")
        lims = tuple(tuple(map(float, lim)) for lim in self.joint_limits)
        if len(lims) != 3 or any(len(lim) != 2 or not lim[0] < lim[1] for lim in lims):
            raise ValueError("Arm.joint_limits must be three (low, high) pairs with low < high, "
                             f"got {self.joint_limits!r}")
        object.__setattr__(self, "joint_limits", lims)

    # ---------------------------------------------------------------- DH model
    def dh_table(self) -> list[tuple[float, float, float, float]]:
        """Rows ``(θ offset, d, a, α)`` of Table 1 (θ offsets are zero)."""
        return [(0.0, self.L1, 0.0, math.pi / 2),
                (0.0, 0.0, self.L2, 0.0),
                (0.0, 0.0, self.L3, 0.0)]

    def link_transforms(self, theta: Vec3) -> list[np.ndarray]:
        """``[A1(θ1), A2(θ2), A3(θ3)]`` from :func:`dh_transform` and Table 1."""
        th = as_vec3(theta, "theta")
        return [dh_transform(t + off, d, a, al)
                for t, (off, d, a, al) in zip(th, self.dh_table())]

    def base_transform(self, base: Vec3 = (0.0, 0.0, 0.0)) -> np.ndarray:
        """``[[Rz(yaw) Ry(pitch) Rx(roll), 0], [0, 1]]`` — the first factor of Eq 4.1.

        ``base`` is (roll, pitch, yaw), rad."""
        roll, pitch, yaw = as_vec3(base, "base (roll, pitch, yaw)")
        T = np.eye(4)
        T[:3, :3] = euler_zyx_to_matrix(roll=roll, pitch=pitch, yaw=yaw)
        return T

    def frames(self, theta: Vec3, base: Vec3 = (0.0, 0.0, 0.0)) -> list[np.ndarray]:
        """World poses of the base frame and of the frames after joints 1, 2 and 3.

        Returns
        -------
        list of numpy.ndarray
            ``[T_b, T_b A1, T_b A1 A2, T_b A1 A2 A3]``; the last one is ``T_final``.
        """
        T = self.base_transform(base)
        out = [T]
        for A in self.link_transforms(theta):
            T = T @ A
            out.append(T)
        return out

    def forward(self, theta: Vec3, base: Vec3 = (0.0, 0.0, 0.0)) -> np.ndarray:
        """``T_final`` of Eq 4.1: the end-effector pose in the world, 4x4.

        ``[[R_zyx(base), 0], [0, 1]] · ⁰₃T(θ)`` with ⁰₃T in closed form (Eq 2.10,
        :meth:`forward_base`); equal to the DH product of :meth:`frames` (tested).

        Parameters
        ----------
        theta : sequence of 3 float
            Joint angles (θ1, θ2, θ3), rad.
        base : sequence of 3 float
            Base attitude (roll, pitch, yaw), rad, Euler ZYX.

        Returns
        -------
        numpy.ndarray
            4x4 homogeneous transform; columns x3, y3, z3 and the tip position (cm).
        """
        T = self.forward_base(theta)
        T[:3] = np.reshape(self._base_rot(base), (3, 3)) @ T[:3]
        return T

    def forward_base(self, theta: Vec3) -> np.ndarray:
        """⁰₃T of Eq 2.10 (arm frame, no base rotation), in closed form.

        Parameters
        ----------
        theta : sequence of 3 float
            Joint angles (θ1, θ2, θ3), rad.
        """
        t1, t2, t3 = as_vec3(theta, "theta")
        c1, s1 = math.cos(t1), math.sin(t1)
        c2, s2 = math.cos(t2), math.sin(t2)
        c23, s23 = math.cos(t2 + t3), math.sin(t2 + t3)
        r = self.L3 * c23 + self.L2 * c2
        return np.array([[c23 * c1, -s23 * c1, s1, c1 * r],
                         [c23 * s1, -s23 * s1, -c1, s1 * r],
                         [s23, c23, 0.0, self.L1 + self.L3 * s23 + self.L2 * s2],
                         [0.0, 0.0, 0.0, 1.0]])

    def joint_positions(self, theta: Vec3, base: Vec3 = (0.0, 0.0, 0.0)) -> np.ndarray:
        """Origins of the four frames of :meth:`frames`, as a 4x3 array (for drawing)."""
        return np.array([T[:3, 3] for T in self.frames(theta, base)])

    # ---------------------------------------------------------------- limits
    def within_limits(self, theta: Vec3) -> bool:
        """True when every joint angle lies inside :attr:`joint_limits` (inclusive)."""
        th = as_vec3(theta, "theta")
        return all(lo <= t <= hi for t, (lo, hi) in zip(th, self.joint_limits))

    def clip(self, theta: Vec3) -> np.ndarray:
        """``theta`` clipped to :attr:`joint_limits`."""
        th = as_vec3(theta, "theta")
        return np.array([min(max(t, lo), hi) for t, (lo, hi) in zip(th, self.joint_limits)])

    # ---------------------------------------------------------------- pointing
    @staticmethod
    def _base_rot(base: Vec3) -> tuple[float, ...]:
        return base_rotation(base)

    def pointing_direction(self, theta: Vec3, base: Vec3 = (0.0, 0.0, 0.0)) -> np.ndarray:
        """Unit vector of the end-effector x axis in the world (first column of T_final).

        Parameters
        ----------
        theta : sequence of 3 float
            Joint angles (θ1, θ2, θ3), rad.
        base : sequence of 3 float
            Base attitude (roll, pitch, yaw), rad.
        """
        t1, t2, t3 = as_vec3(theta, "theta")
        R = self._base_rot(base)
        c1, s1 = math.cos(t1), math.sin(t1)
        c23, s23 = math.cos(t2 + t3), math.sin(t2 + t3)
        u = (c23 * c1, c23 * s1, s23)
        return np.array([R[0] * u[0] + R[1] * u[1] + R[2] * u[2],
                         R[3] * u[0] + R[4] * u[1] + R[5] * u[2],
                         R[6] * u[0] + R[7] * u[1] + R[8] * u[2]])

    def pointing(self, theta: Vec3, base: Vec3 = (0.0, 0.0, 0.0)) -> tuple[float, float]:
        """``(yaw_e, pitch_e)`` of the end-effector x axis: α, β of Eq 2.7 on T_final.

        Parameters
        ----------
        theta : sequence of 3 float
            Joint angles (θ1, θ2, θ3), rad.
        base : sequence of 3 float
            Base attitude (roll, pitch, yaw), rad.

        Returns
        -------
        tuple of float
            Yaw in (-π, π], pitch in [-π/2, π/2] (positive = x axis below the horizon), rad.

        Raises
        ------
        ValueError
            If the x axis is vertical (yaw undefined), or on malformed input.
        """
        t1, t2, t3 = as_vec3(theta, "theta")
        y, p, rho = pointing_kernel(self._base_rot(base), t1, t2 + t3)
        if rho < VERTICAL_TOL:
            raise ValueError(f"end-effector x axis is vertical at theta={(t1, t2, t3)}, "
                             f"base={tuple(base)}: yaw_e is undefined")
        return y, p

    def pointing_jacobian(self, theta: Vec3, base: Vec3 = (0.0, 0.0, 0.0)) -> np.ndarray:
        """Analytic 2x3 Jacobian ``∂(yaw_e, pitch_e)/∂(θ1, θ2, θ3)`` (derivation: module doc).

        Parameters
        ----------
        theta : sequence of 3 float
            Joint angles (θ1, θ2, θ3), rad.
        base : sequence of 3 float
            Base attitude (roll, pitch, yaw), rad.

        Returns
        -------
        numpy.ndarray
            Shape (2, 3); columns 2 and 3 are bitwise equal.

        Raises
        ------
        ValueError
            If the x axis is vertical (yaw and its derivatives undefined).
        """
        t1, t2, t3 = as_vec3(theta, "theta")
        _, _, rho, j11, j12, j21, j22 = pointing_jacobian_kernel(self._base_rot(base), t1,
                                                                 t2 + t3)
        if rho == 0.0:
            raise ValueError(f"end-effector x axis is vertical at theta={(t1, t2, t3)}, "
                             f"base={tuple(base)}: the pointing Jacobian is undefined")
        return np.array([[j11, j12, j12], [j21, j22, j22]])

    def euler(self, theta: Vec3, base: Vec3 = (0.0, 0.0, 0.0)) -> RPY:
        """Full ZYX Euler angles ``RPY(γ, β, α)`` of T_final (Eq 2.21 with the base included)."""
        return matrix_to_euler_zyx(self.forward(theta, base))
