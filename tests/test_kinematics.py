"""Forward kinematics of the RRR arm (thesis §2.4, §2.5.3, Eq 4.1) against independent
references: products of elementary transforms, the sympy derivation, the printed Eq 2.10
and 2.21, geometry (link lengths), and central finite differences for the Jacobian."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from thesis_lib.core import symbolic as S
from thesis_lib.arm.kinematics import VERTICAL_TOL, Arm, dh_transform, dh_transform_as_printed, pointing_jacobian_kernel, pointing_kernel, pointing_vector
from thesis_lib.core.rotations import euler_zyx_to_matrix, matrix_to_euler_zyx, rot_z, transl, trot_x, trot_z, zyx_entries

ARM = Arm()
joint = st.floats(-math.pi / 2, math.pi / 2)
ang = st.floats(-math.pi, math.pi)
thetas = st.tuples(joint, joint, joint)
bases = st.tuples(ang, st.floats(-1.2, 1.2), ang)
length = st.floats(-20, 20)


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def vertical(theta, base) -> bool:
    return math.hypot(*ARM.pointing_direction(theta, base)[:2]) < 1e-4


# --------------------------------------------------------------------------- DH
@given(ang, length, length, ang)
def test_dh_is_rz_tz_tx_rx(th, d, a, al):
    ref = trot_z(th) @ transl(0, 0, d) @ transl(a, 0, 0) @ trot_x(al)
    np.testing.assert_allclose(dh_transform(th, d, a, al), ref, atol=1e-12)


def test_dh_matches_sympy_derivation():
    f = S.sp.lambdify((S.theta, S.d, S.a, S.alpha), S.dh(), "numpy")
    rng = np.random.default_rng(1)
    for th, d, a, al in rng.uniform(-5, 5, (50, 4)):
        np.testing.assert_allclose(dh_transform(th, d, a, al), f(th, d, a, al), atol=1e-12)


def test_printed_eq2_9_differs_where_a_is_not_alpha():
    A = dh_transform(0.3, 1.0, 10.99, 0.0)
    B = dh_transform_as_printed(0.3, 1.0, 10.99, 0.0)
    np.testing.assert_allclose(A[:, :3], B[:, :3])
    assert abs(A[0, 3] - B[0, 3]) == pytest.approx(10.99 * math.cos(0.3))
    # equal only when a happens to equal alpha
    np.testing.assert_allclose(dh_transform(0.3, 1, 0.5, 0.5),
                               dh_transform_as_printed(0.3, 1, 0.5, 0.5))


def test_printed_eq2_9_function_matches_the_typed_in_print():
    f = S.sp.lambdify((S.theta, S.d, S.alpha), S.eq2_9_printed(), "numpy")
    rng = np.random.default_rng(6)
    for th, d, a, al in rng.uniform(-5, 5, (30, 4)):
        np.testing.assert_allclose(dh_transform_as_printed(th, d, a, al), f(th, d, al),
                                   atol=1e-12)


# --------------------------------------------------------------------------- forward
def test_table1_and_appendix_b_defaults():
    assert (ARM.L1, ARM.L2, ARM.L3) == (3.567, 10.99, 4.5)
    assert ARM.dh_table() == [(0.0, 3.567, 0.0, math.pi / 2), (0.0, 0.0, 10.99, 0.0),
                              (0.0, 0.0, 4.5, 0.0)]
    assert ARM.joint_limits == ((-math.pi / 2, math.pi / 2),) * 3


def test_zero_pose_geometry_fig7():
    """θ = 0: shoulder at height L1, arm stretched along world x, x3 along x, z3 along -y."""
    T = ARM.forward([0, 0, 0])
    np.testing.assert_allclose(T[:3, 3], [ARM.L2 + ARM.L3, 0, ARM.L1], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-12)
    P = ARM.joint_positions([0, 0, 0])
    np.testing.assert_allclose(P, [[0, 0, 0], [0, 0, ARM.L1], [ARM.L2, 0, ARM.L1],
                                   [ARM.L2 + ARM.L3, 0, ARM.L1]], atol=1e-12)


@given(thetas, bases)
def test_forward_equals_dh_chain_and_eq4_1(theta, base):
    chain = ARM.base_transform(base)
    for row, t in zip(ARM.dh_table(), theta):
        chain = chain @ dh_transform(t, *row[1:])
    np.testing.assert_allclose(ARM.forward(theta, base), chain, atol=1e-12)
    np.testing.assert_allclose(ARM.frames(theta, base)[-1], chain, atol=1e-12)
    Rb = euler_zyx_to_matrix(roll=base[0], pitch=base[1], yaw=base[2])
    np.testing.assert_allclose(ARM.forward(theta, base)[:3, :3],
                               Rb @ ARM.forward_base(theta)[:3, :3], atol=1e-12)


@given(thetas)
def test_forward_base_matches_printed_eq2_10(theta):
    f = _eq2_10()
    np.testing.assert_allclose(ARM.forward_base(theta), f(*theta, ARM.L1, ARM.L2, ARM.L3),
                               atol=1e-12)
    np.testing.assert_allclose(ARM.forward(theta), ARM.forward_base(theta), atol=1e-12)


_cache = {}


def _eq2_10():
    if "f" not in _cache:
        _cache["f"] = S.sp.lambdify((S.th1, S.th2, S.th3, S.L1, S.L2, S.L3),
                                    S.eq2_10_printed(), "numpy")
    return _cache["f"]


def test_forward_matches_sympy_t_final():
    f = S.t_final_func()
    rng = np.random.default_rng(2)
    arm = Arm(2.0, 7.0, 3.0)
    for th1, th2, th3, r, p, y in rng.uniform(-1.5, 1.5, (40, 6)):
        np.testing.assert_allclose(arm.forward((th1, th2, th3), (r, p, y)),
                                   f(th1, th2, th3, r, p, y, 2.0, 7.0, 3.0), atol=1e-12)


@given(thetas, bases)
def test_link_lengths_preserved(theta, base):
    P = ARM.joint_positions(theta, base)
    np.testing.assert_allclose(np.linalg.norm(np.diff(P, axis=0), axis=1),
                               [ARM.L1, ARM.L2, ARM.L3], atol=1e-9)
    # the shoulder sits on the base z axis
    Rb = euler_zyx_to_matrix(roll=base[0], pitch=base[1], yaw=base[2])
    np.testing.assert_allclose(P[1], ARM.L1 * Rb[:, 2], atol=1e-12)


# --------------------------------------------------------------------------- pointing
@given(thetas, bases)
def test_pointing_is_eq2_7_on_t_final(theta, base):
    assume(not vertical(theta, base))
    T = ARM.forward(theta, base)
    _, pitch, yaw = matrix_to_euler_zyx(T)
    ye, pe = ARM.pointing(theta, base)
    assert abs(wrap(ye - yaw)) < 1e-9 and abs(pe - pitch) < 1e-9
    d = ARM.pointing_direction(theta, base)
    np.testing.assert_allclose(d, T[:3, 0], atol=1e-12)
    assert np.linalg.norm(d) == pytest.approx(1.0)


@given(st.floats(-1.5, 1.5), st.floats(-0.7, 0.7), st.floats(-0.7, 0.7))
def test_level_base_pointing_is_eq2_21(t1, t2, t3):
    """Eq 2.21 on a level base: α = θ1, β = -(θ2 + θ3) for |θ2 + θ3| < π/2."""
    ye, pe = ARM.pointing((t1, t2, t3))
    assert ye == pytest.approx(t1, abs=1e-12)
    assert pe == pytest.approx(-(t2 + t3), abs=1e-12)


@given(thetas, ang)
def test_base_yaw_adds_to_effector_yaw(theta, by):
    assume(not vertical(theta, (0, 0, 0)) and math.cos(theta[1] + theta[2]) > 1e-3)
    ye0, pe0 = ARM.pointing(theta)
    ye, pe = ARM.pointing(theta, (0, 0, by))
    assert abs(wrap(ye - ye0 - by)) < 1e-9 and pe == pytest.approx(pe0, abs=1e-9)


def test_pointing_independent_of_link_lengths():
    other = Arm(1.0, 2.0, 30.0)
    for th in ([0.1, 0.4, -0.2], [1.0, -0.5, 0.9]):
        assert other.pointing(th, (0.2, 0.3, 0.4)) == pytest.approx(
            ARM.pointing(th, (0.2, 0.3, 0.4)))


# --------------------------------------------------------------------------- Jacobian
def _fd_jacobian(theta, base, h=1e-6):
    J = np.zeros((2, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        yp, pp = ARM.pointing(np.add(theta, e), base)
        ym, pm = ARM.pointing(np.subtract(theta, e), base)
        J[:, j] = [wrap(yp - ym) / (2 * h), (pp - pm) / (2 * h)]
    return J


@settings(max_examples=200)
@given(thetas, bases)
def test_jacobian_matches_central_differences(theta, base):
    assume(not vertical(theta, base))
    J = ARM.pointing_jacobian(theta, base)
    rho = math.hypot(*ARM.pointing_direction(theta, base)[:2])
    np.testing.assert_allclose(J, _fd_jacobian(theta, base), atol=1e-6 / rho ** 2)
    np.testing.assert_array_equal(J[:, 1], J[:, 2])     # θ2, θ3 enter only as θ2+θ3
    assert np.linalg.matrix_rank(J.T @ J, tol=1e-9) <= 2


def test_jacobian_matches_sympy():
    f = S.pointing_jacobian_func()
    rng = np.random.default_rng(3)
    for th1, th2, th3, r, p, y in rng.uniform(-1.4, 1.4, (40, 6)):
        np.testing.assert_allclose(ARM.pointing_jacobian((th1, th2, th3), (r, p, y)),
                                   f(th1, th2, th3, r, p, y), atol=1e-10)


def test_level_base_jacobian_is_constant():
    """From Eq 2.21: ∂α/∂θ = (1, 0, 0), ∂β/∂θ = (0, -1, -1) while cos(θ2+θ3) > 0."""
    np.testing.assert_allclose(ARM.pointing_jacobian([0.3, 0.2, 0.1]),
                               [[1, 0, 0], [0, -1, -1]], atol=1e-12)


def test_kernels_flag_the_vertical_and_match_the_methods():
    R = zyx_entries(roll=0.0, pitch=0.0, yaw=0.0)
    y, p, rho = pointing_kernel(R, 0.3, math.pi / 2)
    assert rho < VERTICAL_TOL and p == pytest.approx(-math.pi / 2)
    out = pointing_jacobian_kernel(R, 0.3, math.pi / 2)
    assert out[2] == 0.0 and out[3:] == (0.0, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(pointing_vector(*ARM.pointing([0.4, 0.2, -0.5], (0.1, 0.2, 0.3))),
                               ARM.pointing_direction([0.4, 0.2, -0.5], (0.1, 0.2, 0.3)),
                               atol=1e-12)


def test_vertical_pointing_raises():
    with pytest.raises(ValueError, match="vertical"):
        ARM.pointing([0.0, math.pi / 4, math.pi / 4])
    with pytest.raises(ValueError, match="vertical"):
        ARM.pointing_jacobian([0.0, 0.0, 0.0], (0.0, math.pi / 2, 0.0))


# --------------------------------------------------------------------------- limits, input
def test_limits_and_clip():
    assert ARM.within_limits([0.0, math.pi / 2, -math.pi / 2])
    assert not ARM.within_limits([0.0, 1.6, 0.0])
    np.testing.assert_allclose(ARM.clip([2.0, -3.0, 0.5]), [math.pi / 2, -math.pi / 2, 0.5])


def test_accepts_any_sequence_of_three():
    ref = ARM.forward([0.1, 0.2, 0.3], [0.0, 0.1, 0.0])
    for th in ((0.1, 0.2, 0.3), np.array([0.1, 0.2, 0.3]), np.array([[0.1], [0.2], [0.3]])):
        np.testing.assert_allclose(ARM.forward(th, (0, 0.1, 0)), ref)


def test_bad_inputs_raise_clear_errors():
    with pytest.raises(ValueError, match="theta must be a sequence of 3"):
        ARM.forward([0.1, 0.2])
    with pytest.raises(ValueError, match="theta must be a sequence of 3"):
        ARM.pointing(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="base"):
        ARM.forward([0, 0, 0], base=(0, 0))
    with pytest.raises(ValueError, match="finite"):
        ARM.pointing_jacobian([0, float("nan"), 0])
    with pytest.raises(ValueError, match="theta"):
        ARM.frames("abc")
    with pytest.raises(ValueError, match="L2"):
        Arm(L2=-1.0)
    with pytest.raises(ValueError, match="joint_limits"):
        Arm(joint_limits=((0, 1), (1, 0), (0, 1)))
    with pytest.raises(ValueError, match="alpha"):
        dh_transform(0, 0, 0, float("inf"))


def test_rot_z_helper_consistency():
    """Yawing the base by ψ rotates the whole arm about world z (Eq 4.1 first factor)."""
    psi = 0.7
    T0, T1 = ARM.forward([0.2, 0.3, -0.1]), ARM.forward([0.2, 0.3, -0.1], (0, 0, psi))
    np.testing.assert_allclose(T1[:3, 3], rot_z(psi) @ T0[:3, 3], atol=1e-12)
