"""Symbolic derivations (sympy): Eq 2.2–2.7, 2.9, 2.10, 2.21, 4.1, the Jacobian; Eq 3.5, 3.10, 3.11.

Two kinds of objects live here:

* **derivations** — products of elementary matrices computed by sympy
  (:func:`euler_zyx`, :func:`rot_axis` for Eq 2.5, :func:`dh`, :func:`fk_arm`,
  :func:`t_final`, :func:`euler_from_matrix` for Eq 2.7, :func:`pointing`,
  :func:`pointing_jacobian`; for the sensors :func:`eq3_5`, :func:`eq3_10`,
  :func:`eq3_11_check`);
* **the equations as printed** in the thesis, typed in from the text
  (:func:`eq2_6_printed`, :func:`eq2_9_printed`, :func:`eq2_10_printed`,
  :func:`eq2_21_printed`), so tests and notebooks can compare them with the derivations.

The numeric library (:mod:`thesis_lib.core.rotations`, :mod:`thesis_lib.arm.kinematics`) is tested
against these; the ``*_func`` helpers return cached ``lambdify``-ed versions. This module is
for derivation and checking only — the Appendix B MATLAB code evaluated such symbolic
expressions with ``subs`` inside the control loop, which is why it took up to a second per
step (§5.4); the numeric modules never import sympy. Lambdified functions take the base
attitude in the package's order (roll, pitch, yaw); :func:`euler_zyx` takes it by keyword.

Symbols: yaw, pitch, roll = α, β, γ (base attitude, Euler ZYX); θ1, θ2, θ3 joints;
L1, L2, L3 link lengths; θ, d, a, α_DH for a generic DH row.
"""
from __future__ import annotations

from functools import lru_cache
from typing import Callable

import sympy as sp

__all__ = [
    "yaw", "pitch", "roll", "th1", "th2", "th3", "L1", "L2", "L3", "theta", "d", "a", "alpha",
    "rot_x", "rot_y", "rot_z", "rot_axis", "eq2_5_extrinsic_equivalent", "trans", "euler_zyx",
    "dh", "dh_table", "fk_arm", "fk_frames",
    "base_homogeneous", "t_final", "euler_from_matrix", "pointing", "pointing_jacobian",
    "eq2_6_printed", "eq2_9_printed", "eq2_10_printed", "eq2_21_printed",
    "pointing_func", "pointing_jacobian_func", "t_final_func", "equal",
    "eq3_5", "eq3_10", "eq3_11_check",
]

yaw, pitch, roll = sp.symbols("alpha beta gamma", real=True)
"""Base attitude α (yaw), β (pitch), γ (roll) as in Eq 2.6."""
th1, th2, th3 = sp.symbols("theta1 theta2 theta3", real=True)
L1, L2, L3 = sp.symbols("L1 L2 L3", positive=True)
theta, d, a, alpha = sp.symbols("theta_i d_i a_i alpha_i", real=True)
"""Generic DH row (Eq 2.9)."""


# ----------------------------------------------------------------- Eq 2.2 - 2.6
def rot_x(q) -> sp.Matrix:
    """Eq 2.2."""
    return sp.Matrix([[1, 0, 0], [0, sp.cos(q), -sp.sin(q)], [0, sp.sin(q), sp.cos(q)]])


def rot_y(q) -> sp.Matrix:
    """Eq 2.3."""
    return sp.Matrix([[sp.cos(q), 0, sp.sin(q)], [0, 1, 0], [-sp.sin(q), 0, sp.cos(q)]])


def rot_z(q) -> sp.Matrix:
    """Eq 2.4."""
    return sp.Matrix([[sp.cos(q), -sp.sin(q), 0], [sp.sin(q), sp.cos(q), 0], [0, 0, 1]])


def rot_axis(u, q) -> sp.Matrix:
    """Rotation by ``q`` about the unit axis ``u`` (Rodrigues' formula).

    ``cos q·I + sin q·[u]× + (1 − cos q)·uuᵀ``.

    Used for Eq 2.5: a rotation about an axis of the *current* frame (intrinsic,
    post-multiplied) is the rotation about that axis as seen in the fixed frame (extrinsic,
    pre-multiplied): ``R·R_y(β) = rot_axis(R·ŷ, β)·R``.
    """
    u = sp.Matrix(u)
    K = sp.Matrix([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return sp.cos(q) * sp.eye(3) + sp.sin(q) * K + (1 - sp.cos(q)) * (u * u.T)


def eq2_5_extrinsic_equivalent(R: sp.Matrix, axis: int, q) -> sp.Matrix:
    """The extrinsic rotation equal to post-multiplying ``R`` by ``R_axis(q)`` (Eq 2.5).

    ``R · R_i = R_e · R`` with ``R_i`` the elementary rotation about axis ``axis``
    (0 = x, 1 = y, 2 = z) of the current frame and ``R_e = rot_axis(R[:, axis], q)`` the
    rotation about the same physical axis expressed in the fixed frame.
    """
    return rot_axis(R[:, axis], q)


def _hom(R: sp.Matrix | None = None, p=(0, 0, 0)) -> sp.Matrix:
    T = sp.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = sp.Matrix(p)
    return T


def trans(x=0, y=0, z=0) -> sp.Matrix:
    """Pure translation, 4x4."""
    return _hom(None, (x, y, z))


def euler_zyx(*, roll=roll, pitch=pitch, yaw=yaw) -> sp.Matrix:
    """Eq 2.6 derived: ``Rz(α) Ry(β) Rx(γ)`` (angles by keyword, default the symbols)."""
    return rot_z(yaw) * rot_y(pitch) * rot_x(roll)


def eq2_6_printed(*, roll=roll, pitch=pitch, yaw=yaw) -> sp.Matrix:
    """Eq 2.6 as printed in §2.3.1."""
    ca, sa, cb, sb, cg, sg = (sp.cos(yaw), sp.sin(yaw), sp.cos(pitch), sp.sin(pitch),
                              sp.cos(roll), sp.sin(roll))
    return sp.Matrix([
        [ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
        [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
        [-sb, cb * sg, cb * cg]])


# ----------------------------------------------------------------- Eq 2.9, Table 1, Eq 2.10
def dh(theta_=theta, d_=d, a_=a, alpha_=alpha) -> sp.Matrix:
    """Eq 2.9 derived: ``Rz(θ) Tz(d) Tx(a) Rx(α)``."""
    return _hom(rot_z(theta_)) * trans(z=d_) * trans(x=a_) * _hom(rot_x(alpha_))


def eq2_9_printed(theta_=theta, d_=d, alpha_=alpha) -> sp.Matrix:
    """Eq 2.9 as printed: ``α_i cos θ_i`` and ``α_i sin θ_i`` where ``a_i`` belongs."""
    ct, st, ca, sa = sp.cos(theta_), sp.sin(theta_), sp.cos(alpha_), sp.sin(alpha_)
    return sp.Matrix([[ct, -st * ca, st * sa, alpha_ * ct],
                      [st, ct * ca, -ct * sa, alpha_ * st],
                      [0, sa, ca, d_],
                      [0, 0, 0, 1]])


def dh_table() -> list[tuple]:
    """Table 1 rows ``(θ_i, d_i, a_i, α_i)``."""
    return [(th1, L1, 0, sp.pi / 2), (th2, 0, L2, 0), (th3, 0, L3, 0)]


def fk_frames() -> list[sp.Matrix]:
    """``[A1, A1 A2, A1 A2 A3]`` (arm frame, no base rotation), simplified."""
    out, T = [], sp.eye(4)
    for row in dh_table():
        T = sp.simplify(T * dh(*row))
        out.append(T)
    return out


@lru_cache(maxsize=None)
def fk_arm() -> sp.Matrix:
    """Eq 2.10 derived: ⁰₃T = A1 A2 A3, trig-simplified."""
    T = dh(*dh_table()[0]) * dh(*dh_table()[1]) * dh(*dh_table()[2])
    return sp.Matrix(4, 4, [sp.trigsimp(sp.expand_trig(e)) if e != 0 else e for e in T]
                     ).applyfunc(sp.simplify)


def eq2_10_printed() -> sp.Matrix:
    """Eq 2.10 as printed in §2.4.1.1."""
    C, S = sp.cos, sp.sin
    s23 = th2 + th3
    return sp.Matrix([
        [C(s23) * C(th1), -S(s23) * C(th1), S(th1), C(th1) * (L3 * C(s23) + L2 * C(th2))],
        [C(s23) * S(th1), -S(s23) * S(th1), -C(th1), S(th1) * (L3 * C(s23) + L2 * C(th2))],
        [S(s23), C(s23), 0, L1 + L3 * S(s23) + L2 * S(th2)],
        [0, 0, 0, 1]])


def base_homogeneous() -> sp.Matrix:
    """``[[R_zyx(α, β, γ), 0], [0, 1]]`` — first factor of Eq 4.1."""
    return _hom(euler_zyx())


@lru_cache(maxsize=None)
def t_final() -> sp.Matrix:
    """Eq 4.1: ``[[R_zyx, 0], [0, 1]] · A1 A2 A3`` (derived ⁰₃T) with the base symbols."""
    return base_homogeneous() * fk_arm()


# ----------------------------------------------------------------- Eq 2.7, 2.21
def euler_from_matrix(R: sp.Matrix, *, pitch_sqrt: str = "appendix_b") -> sp.Matrix:
    """Regular branch of Eq 2.7 applied symbolically: ``[α, β, γ]``.

    ``pitch_sqrt`` selects the square root under β: ``"appendix_b"`` √(R32²+R33²) (the MATLAB
    code), ``"eq2.7"`` √(R31²+R33²) (as printed), ``"col1"`` √(R11²+R21²).
    """
    terms = {"appendix_b": (R[2, 1], R[2, 2]), "eq2.7": (R[2, 0], R[2, 2]),
             "col1": (R[0, 0], R[1, 0])}
    if pitch_sqrt not in terms:
        raise ValueError(f"pitch_sqrt must be one of {sorted(terms)}, got {pitch_sqrt!r}")
    u, v = terms[pitch_sqrt]
    return sp.Matrix([sp.atan2(R[1, 0], R[0, 0]),
                      sp.atan2(-R[2, 0], sp.sqrt(u ** 2 + v ** 2)),
                      sp.atan2(R[2, 1], R[2, 2])])


def eq2_21_printed() -> sp.Matrix:
    """Eq 2.21 as printed (arm frame, valid for -π/2 < θ2+θ3 < π/2)."""
    C, S = sp.cos, sp.sin
    s23 = th2 + th3
    return sp.Matrix([sp.atan2(C(s23) * S(th1), C(s23) * C(th1)),
                      sp.atan2(-S(s23), C(s23)),
                      sp.pi / 2])


@lru_cache(maxsize=None)
def pointing(with_base: bool = True) -> sp.Matrix:
    """``x_e = [α_e, β_e]`` of the end-effector (first two rows of Eq 2.7 on T_final).

    Uses √(R11² + R21²) under β (equal to Appendix B's √(R32² + R33²) for any rotation, but
    depending on the x axis only, which keeps the Jacobian short).
    """
    T = t_final() if with_base else eq2_10_printed()
    return euler_from_matrix(T[:3, :3], pitch_sqrt="col1")[:2, :]


@lru_cache(maxsize=None)
def pointing_jacobian(with_base: bool = True) -> sp.Matrix:
    """2x3 Jacobian ``∂[α_e, β_e]/∂[θ1, θ2, θ3]`` by sympy differentiation (Appendix B ``Jf``)."""
    return pointing(with_base).jacobian([th1, th2, th3])


# ----------------------------------------------------------------- numeric versions
_ARGS = (th1, th2, th3, roll, pitch, yaw)


@lru_cache(maxsize=None)
def pointing_func() -> Callable:
    """``f(θ1, θ2, θ3, roll, pitch, yaw) -> [[α_e], [β_e]]`` (numpy, lambdified)."""
    return sp.lambdify(_ARGS, pointing(True), "numpy")


@lru_cache(maxsize=None)
def pointing_jacobian_func() -> Callable:
    """``f(θ1, θ2, θ3, roll, pitch, yaw) -> 2x3 array`` (numpy, lambdified)."""
    return sp.lambdify(_ARGS, pointing_jacobian(True), "numpy")


@lru_cache(maxsize=None)
def t_final_func() -> Callable:
    """``f(θ1, θ2, θ3, roll, pitch, yaw, L1, L2, L3) -> 4x4 array`` (lambdified Eq 4.1)."""
    return sp.lambdify(_ARGS + (L1, L2, L3), t_final(), "numpy")


def equal(A, B) -> bool:
    """True when two sympy matrices/expressions are identically equal (simplify(A - B) == 0)."""
    D = sp.Matrix(A) - sp.Matrix(B)
    return all(sp.simplify(sp.expand_trig(e)) == 0 for e in D)


# ----------------------------------------------------------------- Eq 3.5, 3.10, 3.11 (§3.2)

def eq3_5() -> tuple[sp.Matrix, sp.Matrix]:
    """Derive Eq 3.5 in sympy: ``B_g = Rx(g)^T Ry(b)^T Rz(a)^T [0, 0, |g|]^T`` (Eq 3.4).

    Returns
    -------
    (expr, printed) : tuple of sympy Matrix
        The simplified product and the thesis's printed right-hand side of Eq 3.5; their
        difference simplifies to zero (yaw ``a`` drops out).
    """
    a, b, g, G = sp.symbols("alpha beta gamma g_abs", real=True)
    expr = sp.simplify(rot_x(g).T * rot_y(b).T * rot_z(a).T * sp.Matrix([0, 0, G]))
    printed = G * sp.Matrix([-sp.sin(b), sp.sin(g) * sp.cos(b), sp.cos(g) * sp.cos(b)])
    return expr, printed


def eq3_10() -> dict:
    """Derive Eq 3.10 in sympy: ``Ry(b) Rx(g) B_B = Rz(a)^T O_B`` with ``O_B`` of Eq 3.8.

    Returns
    -------
    dict
        ``lhs_matrix`` (the printed 3x3 ``Ry(b) Rx(g)``), ``lhs`` (applied to ``[Mx, My, Mz]``),
        ``rhs`` (``Rz(a)^T |B| [cos d, 0, sin d]``), ``printed_lhs``/``printed_rhs`` (the
        thesis's printed Eq 3.10) and ``consistent`` -- ``lhs`` evaluated at the body field
        ``B_B = R^T O_B`` minus ``rhs``, simplified (zero if Eq 3.10 holds).
    """
    a, b, g, d, B = sp.symbols("alpha beta gamma delta B_abs", real=True)
    mx, my, mz = sp.symbols("M_x M_y M_z", real=True)
    m = sp.Matrix([mx, my, mz])
    ob = B * sp.Matrix([sp.cos(d), 0, sp.sin(d)])
    lhs_matrix = sp.simplify(rot_y(b) * rot_x(g))
    lhs = sp.expand(lhs_matrix * m)
    rhs = sp.simplify(rot_z(a).T * ob)
    printed_matrix = sp.Matrix([[sp.cos(b), sp.sin(b) * sp.sin(g), sp.sin(b) * sp.cos(g)],
                                [0, sp.cos(g), -sp.sin(g)],
                                [-sp.sin(b), sp.cos(b) * sp.sin(g), sp.cos(b) * sp.cos(g)]])
    printed_rhs = B * sp.Matrix([sp.cos(a) * sp.cos(d), -sp.sin(a) * sp.cos(d), sp.sin(d)])
    body = (rot_z(a) * rot_y(b) * rot_x(g)).T * ob
    consistent = sp.simplify(lhs_matrix * body - rhs)
    return {"lhs_matrix": lhs_matrix, "lhs": lhs, "rhs": rhs,
            "printed_lhs_matrix": printed_matrix, "printed_rhs": printed_rhs,
            "consistent": consistent}


def eq3_11_check() -> tuple[sp.Expr, sp.Expr]:
    """Eq 3.11 from Eq 3.10: ``tan(a) = -(row 2)/(row 1)``; returns the residual (zero).

    Substitutes the body field of a ZYX attitude into the numerator and denominator of
    Eq 3.11 and returns ``simplify(num - |B| cos(d) sin(a), den - |B| cos(d) cos(a))``.
    """
    a, b, g, d, B = sp.symbols("alpha beta gamma delta B_abs", real=True)
    ob = B * sp.Matrix([sp.cos(d), 0, sp.sin(d)])
    mxx, myy, mzz = (rot_z(a) * rot_y(b) * rot_x(g)).T * ob
    num = mzz * sp.sin(g) - myy * sp.cos(g)
    den = mxx * sp.cos(b) + myy * sp.sin(b) * sp.sin(g) + mzz * sp.sin(b) * sp.cos(g)
    return (sp.simplify(num - B * sp.cos(d) * sp.sin(a)),
            sp.simplify(den - B * sp.cos(d) * sp.cos(a)))
