"""The sympy derivations of thesis_lib.core.symbolic against the equations as the thesis prints
them (Eq 2.6, 2.9, 2.10, 2.21), against Rodrigues' formula (Eq 2.5) and against each other
(Eq 2.7 variants, Jacobian)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from thesis_lib.core import symbolic as S
from thesis_lib.data.synthetic import accel_from_tilt


def test_eq2_6_derivation_matches_print():
    assert S.equal(S.euler_zyx(), S.eq2_6_printed())


def test_rotations_are_orthonormal_symbolically():
    for R in (S.rot_x(S.roll), S.rot_y(S.pitch), S.rot_z(S.yaw), S.euler_zyx()):
        assert S.equal(R.T * R, sp.eye(3))
        assert sp.simplify(R.det()) == 1


def test_eq2_5_intrinsic_post_multiplies_extrinsic_pre_multiplies():
    """Eq 2.5: turning about an axis of the current frame (post-multiplying R by R_i) is the
    same as turning about that axis seen from the fixed frame (pre-multiplying by R_e),
    checked for each factor of Eq 2.6 with Rodrigues' formula as the independent rotation."""
    R1 = S.rot_z(S.yaw)
    assert S.equal(R1 * S.rot_y(S.pitch), S.eq2_5_extrinsic_equivalent(R1, 1, S.pitch) * R1)
    # Rodrigues about the fixed axes is the elementary rotation itself (Eq 2.2-2.4)
    for k, R in enumerate((S.rot_x, S.rot_y, S.rot_z)):
        assert S.equal(S.rot_axis(sp.eye(3)[:, k], S.theta), R(S.theta))
    # post-multiplying is not pre-multiplying in general
    assert not S.equal(R1 * S.rot_y(S.pitch), S.rot_y(S.pitch) * R1)
    # the last factor of Eq 2.6 (about x'') numerically, at random angles (symbolically slow)
    R2 = R1 * S.rot_y(S.pitch)
    lhs = sp.lambdify((S.yaw, S.pitch, S.roll), R2 * S.rot_x(S.roll), "numpy")
    rhs = sp.lambdify((S.yaw, S.pitch, S.roll), S.eq2_5_extrinsic_equivalent(R2, 0, S.roll) * R2,
                      "numpy")
    for v in np.random.default_rng(5).uniform(-3, 3, (20, 3)):
        np.testing.assert_allclose(lhs(*v), rhs(*v), atol=1e-12)


def test_eq2_9_print_has_alpha_where_a_belongs():
    D = (S.dh() - S.eq2_9_printed()).applyfunc(sp.simplify)
    expected = sp.zeros(4, 4)
    expected[0, 3] = (S.a - S.alpha) * sp.cos(S.theta)
    expected[1, 3] = (S.a - S.alpha) * sp.sin(S.theta)
    assert S.equal(D, expected)
    assert not S.equal(S.dh(), S.eq2_9_printed())


def test_eq2_9_with_a_equals_textbook_form():
    ct, st = sp.cos(S.theta), sp.sin(S.theta)
    ca, sa = sp.cos(S.alpha), sp.sin(S.alpha)
    textbook = sp.Matrix([[ct, -st * ca, st * sa, S.a * ct], [st, ct * ca, -ct * sa, S.a * st],
                          [0, sa, ca, S.d], [0, 0, 0, 1]])
    assert S.equal(S.dh(), textbook)


def test_eq2_10_derivation_matches_print():
    assert S.equal(S.fk_arm(), S.eq2_10_printed())


def test_appendix_b_link_matrices_equal_dh_rows():
    """Appendix B types RRR1..3 by hand; they are the DH matrices of Table 1."""
    c, s = sp.cos, sp.sin
    rrr1 = sp.Matrix([[c(S.th1), -s(S.th1) * 0, s(S.th1) * 1, 0],
                      [s(S.th1), c(S.th1) * 0, -c(S.th1) * 1, 0], [0, 1, 0, S.L1], [0, 0, 0, 1]])
    rrr2 = sp.Matrix([[c(S.th2), -s(S.th2), 0, S.L2 * c(S.th2)],
                      [s(S.th2), c(S.th2), 0, S.L2 * s(S.th2)], [0, 0, 1, 0], [0, 0, 0, 1]])
    for typed, row in ((rrr1, S.dh_table()[0]), (rrr2, S.dh_table()[1])):
        assert S.equal(typed, S.dh(*row))


def _num(expr, args, vals):
    return np.array(sp.lambdify(args, expr, "numpy")(*vals), dtype=float).ravel()


def test_eq2_21_printed_equals_eq2_7_on_eq2_10_for_cos23_positive():
    derived = S.euler_from_matrix(S.eq2_10_printed()[:3, :3], pitch_sqrt="appendix_b")
    args = (S.th1, S.th2, S.th3)
    rng = np.random.default_rng(4)
    for t1, t2, t3 in rng.uniform(-0.7, 0.7, (30, 3)):
        np.testing.assert_allclose(_num(derived, args, (t1, t2, t3)),
                                   _num(S.eq2_21_printed(), args, (t1, t2, t3)), atol=1e-12)
    # outside |θ2+θ3| < π/2 the printed β leaves (-π/2, π/2): Eq 2.7 and Eq 2.21 disagree
    vals = (0.2, 1.2, 0.8)
    b_print = _num(S.eq2_21_printed(), args, vals)[1]
    b_27 = _num(derived, args, vals)[1]
    assert abs(b_print) > math.pi / 2 > abs(b_27)


def test_eq2_7_printed_sqrt_gives_plus_minus_quarter_pi_on_the_arm():
    """√(R31²+R33²) on Eq 2.10 is |sin(θ2+θ3)|, so the printed β is ∓π/4 whatever θ."""
    beta = S.euler_from_matrix(S.eq2_10_printed()[:3, :3], pitch_sqrt="eq2.7")[1]
    f = sp.lambdify((S.th1, S.th2, S.th3), beta, "numpy")
    for t in ([0.1, 0.2, 0.3], [-1.0, -0.4, 0.1], [0.5, 0.25, 0.25]):
        assert abs(f(*t)) == pytest.approx(math.pi / 4)


def test_pitch_sqrt_variants_agree_on_rotations():
    """√(R32²+R33²) = √(R11²+R21²) = |cos β| for any rotation (not √(R31²+R33²))."""
    R = S.euler_zyx()
    assert S.equal(sp.Matrix([R[2, 1] ** 2 + R[2, 2] ** 2]),
                   sp.Matrix([R[0, 0] ** 2 + R[1, 0] ** 2]))
    assert not S.equal(sp.Matrix([R[2, 0] ** 2 + R[2, 2] ** 2]),
                       sp.Matrix([R[0, 0] ** 2 + R[1, 0] ** 2]))
    with pytest.raises(ValueError, match="pitch_sqrt"):
        S.euler_from_matrix(R, pitch_sqrt="R13")


def test_level_base_jacobian_symbolic():
    J = S.pointing_jacobian(with_base=False).applyfunc(sp.simplify)
    c23 = sp.cos(S.th2 + S.th3)
    expected = sp.Matrix([[1, 0, 0], [0, -c23 / sp.Abs(c23), -c23 / sp.Abs(c23)]])
    assert S.equal(J, expected)


def test_t_final_is_base_times_arm():
    T = S.t_final()
    assert T.shape == (4, 4)
    assert S.equal(T[:3, 3], S.euler_zyx() * S.eq2_10_printed()[:3, 3])


def test_symbolic_pointing_is_eq2_7_on_symbolic_t_final():
    """x_e of the sympy model = the numeric Eq 2.7 extraction applied to the sympy T_final;
    its Jacobian = central differences of it (both lambdified, no thesis_lib numerics)."""
    from thesis_lib.core.rotations import matrix_to_euler_zyx

    f_p, f_J, f_T = S.pointing_func(), S.pointing_jacobian_func(), S.t_final_func()
    rng = np.random.default_rng(9)
    h = 1e-6
    for v in rng.uniform(-1.2, 1.2, (20, 6)):
        _, pitch_e, yaw_e = matrix_to_euler_zyx(f_T(*v, 3.567, 10.99, 4.5))
        np.testing.assert_allclose(np.ravel(f_p(*v)), (yaw_e, pitch_e), atol=1e-12)
        fd = np.column_stack([(np.ravel(f_p(*(v + h * e))) - np.ravel(f_p(*(v - h * e)))) / (2 * h)
                              for e in np.eye(6)[:3]])
        np.testing.assert_allclose(f_J(*v), fd, atol=1e-6)


def test_sensor_derivations_eq3_5_eq3_10_eq3_11():
    expr, printed = S.eq3_5()
    assert sp.simplify(expr - printed) == sp.zeros(3, 1)
    d = S.eq3_10()
    assert d["consistent"] == sp.zeros(3, 1)
    assert sp.simplify(d["lhs_matrix"] - d["printed_lhs_matrix"]) == sp.zeros(3, 3)
    assert sp.simplify(d["rhs"] - d["printed_rhs"]) == sp.zeros(3, 1)
    assert S.eq3_11_check() == (0, 0)
    # sympy expression vs numpy, at a numeric point
    a, b, g, G = sp.symbols("alpha beta gamma g_abs", real=True)
    f = sp.lambdify((b, g, G), expr, "numpy")
    assert np.allclose(np.ravel(f(0.3, -0.7, 2.0)), accel_from_tilt(-0.7, 0.3, 2.0))
