"""Forward kinematics of the RRR pointing arm on a rotating base (thesis §2.4, §2.5.3, §4).

* :func:`dh_transform` — one Denavit–Hartenberg link, ``A = Rz(θ) Tz(d) Tx(a) Rx(α)``
  (Eq 2.9, with the translation column ``a cos θ, a sin θ, d``; the thesis prints
  ``α_i cos θ_i, α_i sin θ_i`` there, a typo shown by :func:`dh_transform_as_printed`).
* :class:`Arm` — the anthropomorphic arm of Table 1 with the link lengths of Appendix B,
  its end-effector pose on a base of attitude ``(yaw, pitch, roll)``::

      T_final = [[R_zyx(yaw, pitch, roll), 0], [0, 1]] · A1(θ1) · A2(θ2) · A3(θ3)   (Eq 4.1)

  and the pointing of the end-effector x axis, ``(yaw_e, pitch_e)`` = (α, β) of Eq 2.7
  applied to ``T_final`` (the orientation state ``x_e`` of Eq 2.21 with the base included),
  with its analytic 2x3 Jacobian.

World frame (§4): z up (against gravity), x north, y west. Radians, centimetres.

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
from typing import Sequence

import numpy as np

from .rotations import euler_zyx_to_matrix, matrix_to_euler_zyx

__all__ = ["dh_transform", "dh_transform_as_printed", "Arm", "as_vec3",
           "L1_CM", "L2_CM", "L3_CM", "JOINT_LIMIT"]

L1_CM = 3.567
"""Link 1 (base to shoulder height), cm — Appendix B ``L1 = 0.3567*10``."""
L2_CM = 10.99
"""Link 2 (upper arm), cm — Appendix B ``L2 = 1.099*10``."""
L3_CM = 4.5
"""Link 3 (forearm to the pointing tip), cm — Appendix B ``L3 = 0.45*10``."""
JOINT_LIMIT = math.pi / 2
"""Joint travel ±90° (§4, HS-422 servos; the firmware clamps to [-90°, 90°])."""

_VERTICAL_TOL = 1e-12


def as_vec3(v, name: str) -> tuple[float, float, float]:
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

    For comparison only. ``a`` is accepted and ignored, as in the printed matrix; the result
    equals :func:`dh_transform` only when ``a == alpha`` (e.g. both 0, joint 1 of Table 1
    would need α = π/2 = a, which it is not).
    """
    del a
    theta, d, alpha = float(theta), float(d), float(alpha)
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, alpha * ct],
                     [st, ct * ca, -ct * sa, alpha * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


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

    def link_transforms(self, theta) -> list[np.ndarray]:
        """``[A1(θ1), A2(θ2), A3(θ3)]`` from :func:`dh_transform` and Table 1."""
        th = as_vec3(theta, "theta")
        return [dh_transform(t + off, d, a, al)
                for t, (off, d, a, al) in zip(th, self.dh_table())]

    def base_transform(self, base=(0.0, 0.0, 0.0)) -> np.ndarray:
        """``[[R_zyx(yaw, pitch, roll), 0], [0, 1]]`` — the first factor of Eq 4.1."""
        T = np.eye(4)
        T[:3, :3] = euler_zyx_to_matrix(*as_vec3(base, "base (yaw, pitch, roll)"))
        return T

    def frames(self, theta, base=(0.0, 0.0, 0.0)) -> list[np.ndarray]:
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

    def forward(self, theta, base=(0.0, 0.0, 0.0)) -> np.ndarray:
        """``T_final`` of Eq 4.1: the end-effector pose in the world, 4x4.

        Parameters
        ----------
        theta : sequence of 3 float
            Joint angles (θ1, θ2, θ3), rad.
        base : sequence of 3 float
            Base attitude (yaw, pitch, roll), rad, Euler ZYX.
        """
        t1, t2, t3 = as_vec3(theta, "theta")
        b11, b12, b13, b21, b22, b23, b31, b32, b33 = self._base_rot(base)
        c1, s1 = math.cos(t1), math.sin(t1)
        c2, s2 = math.cos(t2), math.sin(t2)
        c23, s23 = math.cos(t2 + t3), math.sin(t2 + t3)
        r = self.L3 * c23 + self.L2 * c2
        # columns of 0_3T (Eq 2.10, checked against the DH product in the tests)
        x = (c23 * c1, c23 * s1, s23)
        y = (-s23 * c1, -s23 * s1, c23)
        z = (s1, -c1, 0.0)
        p = (c1 * r, s1 * r, self.L1 + self.L3 * s23 + self.L2 * s2)
        rows = []
        for bi1, bi2, bi3 in ((b11, b12, b13), (b21, b22, b23), (b31, b32, b33)):
            rows.append([bi1 * x[0] + bi2 * x[1] + bi3 * x[2],
                         bi1 * y[0] + bi2 * y[1] + bi3 * y[2],
                         bi1 * z[0] + bi2 * z[1],
                         bi1 * p[0] + bi2 * p[1] + bi3 * p[2]])
        rows.append([0.0, 0.0, 0.0, 1.0])
        return np.array(rows)

    def forward_base(self, theta) -> np.ndarray:
        """⁰₃T of Eq 2.10 (arm frame, no base rotation), in closed form."""
        t1, t2, t3 = as_vec3(theta, "theta")
        c1, s1 = math.cos(t1), math.sin(t1)
        c2, s2 = math.cos(t2), math.sin(t2)
        c23, s23 = math.cos(t2 + t3), math.sin(t2 + t3)
        r = self.L3 * c23 + self.L2 * c2
        return np.array([[c23 * c1, -s23 * c1, s1, c1 * r],
                         [c23 * s1, -s23 * s1, -c1, s1 * r],
                         [s23, c23, 0.0, self.L1 + self.L3 * s23 + self.L2 * s2],
                         [0.0, 0.0, 0.0, 1.0]])

    def joint_positions(self, theta, base=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Origins of the four frames of :meth:`frames`, as a 4x3 array (for drawing)."""
        return np.array([T[:3, 3] for T in self.frames(theta, base)])

    # ---------------------------------------------------------------- limits
    def within_limits(self, theta) -> bool:
        """True when every joint angle lies inside :attr:`joint_limits` (inclusive)."""
        th = as_vec3(theta, "theta")
        return all(lo <= t <= hi for t, (lo, hi) in zip(th, self.joint_limits))

    def clip(self, theta) -> np.ndarray:
        """``theta`` clipped to :attr:`joint_limits`."""
        th = as_vec3(theta, "theta")
        return np.array([min(max(t, lo), hi) for t, (lo, hi) in zip(th, self.joint_limits)])

    # ---------------------------------------------------------------- pointing
    @staticmethod
    def _base_rot(base) -> tuple[float, ...]:
        a, b, g = as_vec3(base, "base (yaw, pitch, roll)")
        ca, sa = math.cos(a), math.sin(a)
        cb, sb = math.cos(b), math.sin(b)
        cg, sg = math.cos(g), math.sin(g)
        return (ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg,
                sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg,
                -sb, cb * sg, cb * cg)

    def pointing_direction(self, theta, base=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Unit vector of the end-effector x axis in the world (first column of T_final)."""
        return np.array(self._direction(theta, base))

    def _direction(self, theta, base) -> tuple[float, float, float]:
        t1, t2, t3 = as_vec3(theta, "theta")
        r11, r12, r13, r21, r22, r23, r31, r32, r33 = self._base_rot(base)
        c1, s1 = math.cos(t1), math.sin(t1)
        c23, s23 = math.cos(t2 + t3), math.sin(t2 + t3)
        ux, uy, uz = c23 * c1, c23 * s1, s23
        return (r11 * ux + r12 * uy + r13 * uz,
                r21 * ux + r22 * uy + r23 * uz,
                r31 * ux + r32 * uy + r33 * uz)

    def pointing(self, theta, base=(0.0, 0.0, 0.0)) -> tuple[float, float]:
        """``(yaw_e, pitch_e)`` of the end-effector x axis: α, β of Eq 2.7 on T_final.

        Raises
        ------
        ValueError
            If the x axis is vertical (yaw undefined).
        """
        dx, dy, dz = self._direction(theta, base)
        rho = math.hypot(dx, dy)
        if rho < _VERTICAL_TOL:
            raise ValueError(f"end-effector x axis is vertical at theta={tuple(theta)}, "
                             f"base={tuple(base)}: yaw_e is undefined")
        return math.atan2(dy, dx), math.atan2(-dz, rho)

    def pointing_jacobian(self, theta, base=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Analytic 2x3 Jacobian ``∂(yaw_e, pitch_e)/∂(θ1, θ2, θ3)`` (derivation: module doc).

        Raises
        ------
        ValueError
            If the x axis is vertical (yaw and its derivatives undefined).
        """
        t1, t2, t3 = as_vec3(theta, "theta")
        r11, r12, r13, r21, r22, r23, r31, r32, r33 = self._base_rot(base)
        c1, s1 = math.cos(t1), math.sin(t1)
        c23, s23 = math.cos(t2 + t3), math.sin(t2 + t3)
        ux, uy, uz = c23 * c1, c23 * s1, s23
        dx = r11 * ux + r12 * uy + r13 * uz
        dy = r21 * ux + r22 * uy + r23 * uz
        dz = r31 * ux + r32 * uy + r33 * uz
        rho2 = dx * dx + dy * dy
        if rho2 < _VERTICAL_TOL ** 2:
            raise ValueError(f"end-effector x axis is vertical at theta={(t1, t2, t3)}, "
                             f"base={tuple(base)}: the pointing Jacobian is undefined")
        rho = math.sqrt(rho2)
        # du/dθ1 and du/dθ2 (= du/dθ3)
        a1x, a1y = -c23 * s1, c23 * c1                    # a1z = 0
        a2x, a2y, a2z = -s23 * c1, -s23 * s1, c23
        d1x, d1y, d1z = r11 * a1x + r12 * a1y, r21 * a1x + r22 * a1y, r31 * a1x + r32 * a1y
        d2x = r11 * a2x + r12 * a2y + r13 * a2z
        d2y = r21 * a2x + r22 * a2y + r23 * a2z
        d2z = r31 * a2x + r32 * a2y + r33 * a2z
        jy1 = (dx * d1y - dy * d1x) / rho2
        jy2 = (dx * d2y - dy * d2x) / rho2
        jp1 = -d1z / rho
        jp2 = -d2z / rho
        return np.array([[jy1, jy2, jy2], [jp1, jp2, jp2]])

    def euler(self, theta, base=(0.0, 0.0, 0.0)) -> tuple[float, float, float]:
        """Full ZYX Euler angles ``(α, β, γ)`` of T_final (Eq 2.21 with the base included)."""
        return matrix_to_euler_zyx(self.forward(theta, base))
