"""Rotations, Euler ZYX and homogeneous transforms (thesis §2.2–2.3) against independent
references: scipy's Rotation, sympy's matrix products, numpy's inverse, and hand-built
gimbal-lock matrices."""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from thesis_lib.core import symbolic as S
from thesis_lib.core.rotations import euler_zyx_to_matrix, homogeneous, inv_homogeneous, is_rotation, matrix_to_euler_zyx, matrix_to_euler_zyx_thesis, rot_x, rot_y, rot_z, transl, trot_x, trot_y, trot_z

angle = st.floats(-2 * math.pi, 2 * math.pi, allow_nan=False)
yaw_s = st.floats(-math.pi + 1e-9, math.pi - 1e-9)
roll_s = st.floats(-math.pi + 1e-9, math.pi - 1e-9)
pitch_s = st.floats(-math.pi / 2 + 1e-6, math.pi / 2 - 1e-6)


def wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


# --------------------------------------------------------------------------- elementary
@given(angle)
def test_elementary_rotations_match_scipy(a):
    for fn, ax in ((rot_x, "x"), (rot_y, "y"), (rot_z, "z")):
        np.testing.assert_allclose(fn(a), Rotation.from_euler(ax, a).as_matrix(), atol=1e-12)


_q = sp.Symbol("q")
_SYMBOLIC_ELEMENTARY = [(fn, sp.lambdify(_q, sym(_q), "numpy"))      # lambdified once
                        for fn, sym in ((rot_x, S.rot_x), (rot_y, S.rot_y), (rot_z, S.rot_z))]


@given(angle)
def test_elementary_rotations_match_sympy_eq2_2_to_2_4(a):
    for fn, ref in _SYMBOLIC_ELEMENTARY:
        np.testing.assert_allclose(fn(a), np.array(ref(a), dtype=float), atol=1e-12)


@given(angle, angle, angle)
def test_zyx_is_orthonormal_with_det_plus_one(y, p, r):
    R = euler_zyx_to_matrix(roll=r, pitch=p, yaw=y)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(R) - 1) < 1e-12
    assert is_rotation(R)


@given(angle, angle, angle)
def test_zyx_is_product_of_elementary_rotations_eq2_6(y, p, r):
    np.testing.assert_allclose(euler_zyx_to_matrix(roll=r, pitch=p, yaw=y),
                               rot_z(y) @ rot_y(p) @ rot_x(r), atol=1e-12)


@given(angle, angle, angle)
def test_intrinsic_zyx_equals_extrinsic_xyz_reversed(y, p, r):
    """§2.3: intrinsic Z-Y-X by (α, β, γ) = extrinsic X-Y-Z by (γ, β, α) (scipy, both ways)."""
    R = euler_zyx_to_matrix(roll=r, pitch=p, yaw=y)
    np.testing.assert_allclose(R, Rotation.from_euler("ZYX", [y, p, r]).as_matrix(),
                               atol=1e-12)
    np.testing.assert_allclose(R, Rotation.from_euler("xyz", [r, p, y]).as_matrix(),
                               atol=1e-12)
    # Eq 2.5: extrinsic rotations pre-multiply, in the order they are applied
    extrinsic = np.eye(3)
    for Re in (rot_x(r), rot_y(p), rot_z(y)):
        extrinsic = Re @ extrinsic
    np.testing.assert_allclose(R, extrinsic, atol=1e-12)


@given(angle, angle, angle)
def test_eq2_5_intrinsic_is_extrinsic_about_the_rotated_axis(y, p, r):
    """Eq 2.5: post-multiplying by R_i (about the current axis) = pre-multiplying by the
    rotation about that axis in the fixed frame (scipy's rotation vector as reference)."""
    R1 = rot_z(y)
    np.testing.assert_allclose(R1 @ rot_y(p),
                               Rotation.from_rotvec(p * R1[:, 1]).as_matrix() @ R1, atol=1e-12)
    R2 = R1 @ rot_y(p)
    np.testing.assert_allclose(R2 @ rot_x(r),
                               Rotation.from_rotvec(r * R2[:, 0]).as_matrix() @ R2, atol=1e-12)


def test_zyx_matches_sympy_derivation():
    f = sp.lambdify((S.yaw, S.pitch, S.roll), S.euler_zyx(), "numpy")
    rng = np.random.default_rng(0)
    for y, p, r in rng.uniform(-4, 4, (50, 3)):
        np.testing.assert_allclose(euler_zyx_to_matrix(roll=r, pitch=p, yaw=y), f(y, p, r),
                                   atol=1e-12)


# --------------------------------------------------------------------------- extraction
@given(yaw_s, pitch_s, roll_s)
def test_round_trip_angles_regular(y, p, r):
    out = matrix_to_euler_zyx(euler_zyx_to_matrix(roll=r, pitch=p, yaw=y))
    assert all(abs(wrap(o - i)) < 1e-7 for o, i in zip(out, (r, p, y))), (out, (r, p, y))


@settings(max_examples=200)
@given(st.integers(0, 2**32 - 1))
def test_round_trip_matrix_for_random_rotations(seed):
    R = Rotation.random(random_state=seed).as_matrix()
    out = matrix_to_euler_zyx(R)
    np.testing.assert_allclose(out.matrix(), R, atol=1e-10)
    assert -math.pi / 2 <= out[1] <= math.pi / 2
    # scipy's own ZYX extraction agrees away from gimbal lock
    ref = Rotation.from_matrix(R).as_euler("ZYX")[::-1]          # scipy: yaw, pitch, roll
    if abs(math.cos(out[1])) > 1e-6:
        assert all(abs(wrap(o - q)) < 1e-8 for o, q in zip(out, ref))


def _gimbal_lock(sign: int, psi: float) -> np.ndarray:
    """Exact rotation with R31 = sign (R11 = R21 = R32 = R33 = 0), built by hand.

    sign = -1: pitch +π/2, columns x=(0,0,-1), y=(sin ψ, cos ψ, 0) with ψ = roll - yaw.
    sign = +1: pitch -π/2, columns x=(0,0,1),  y=(-sin ψ, cos ψ, 0) with ψ = roll + yaw.
    """
    s, c = math.sin(psi), math.cos(psi)
    x = np.array([0.0, 0.0, float(sign)])
    y = np.array([s if sign < 0 else -s, c, 0.0])
    R = np.column_stack([x, y, np.cross(x, y)])
    assert is_rotation(R)
    return R


@pytest.mark.parametrize("sign", [-1, +1])
@pytest.mark.parametrize("zero", ["yaw", "roll"])
@given(psi=roll_s)
def test_both_singular_cases_reproduce_R(sign, zero, psi):
    R = _gimbal_lock(sign, psi)
    roll, pitch, yaw = matrix_to_euler_zyx(R, zero=zero)
    assert pitch == pytest.approx(-sign * math.pi / 2)
    assert (yaw if zero == "yaw" else roll) == 0.0
    np.testing.assert_allclose(euler_zyx_to_matrix(roll=roll, pitch=pitch, yaw=yaw), R, atol=1e-12)


@pytest.mark.parametrize("sign", [-1, +1])
def test_singular_from_floating_point_euler_angles(sign):
    """Ry(±π/2) in floating point leaves R11, R21 ~ 1e-17: still treated as singular."""
    R = euler_zyx_to_matrix(roll=-1.1, pitch=-sign * math.pi / 2, yaw=0.4)
    out = matrix_to_euler_zyx(R)
    assert out.yaw == 0.0
    np.testing.assert_allclose(out.matrix(), R, atol=1e-12)


def test_near_singular_is_still_accurate():
    for p in (math.pi / 2 - 1e-7, -math.pi / 2 + 1e-7):
        R = euler_zyx_to_matrix(roll=-0.2, pitch=p, yaw=0.3)
        np.testing.assert_allclose(matrix_to_euler_zyx(R).matrix(), R,
                                   atol=1e-9)


def test_thesis_singular_branch_only_right_for_R31_minus_one():
    """Eq 2.7's singular branch (α=0, β=π/2, γ=atan2(R12,R22)) assumes R31 = -1."""
    for psi in (0.3, -1.2, 2.5):
        R_minus = _gimbal_lock(-1, psi)
        out = matrix_to_euler_zyx_thesis(R_minus)
        np.testing.assert_allclose(out.matrix(), R_minus, atol=1e-12)
        R_plus = _gimbal_lock(+1, psi)
        out = matrix_to_euler_zyx_thesis(R_plus)
        assert out[1] == pytest.approx(math.pi / 2)          # wrong sign of pitch
        assert np.abs(out.matrix() - R_plus).max() > 1.0


def test_eq2_7_printed_pitch_is_wrong_and_appendix_b_right():
    # yaw 0, pitch 0.3, roll π/2: R31 = -sin 0.3, R33 = 0, so √(R31²+R33²) = sin 0.3
    R = euler_zyx_to_matrix(roll=math.pi / 2, pitch=0.3, yaw=0.0)
    assert matrix_to_euler_zyx_thesis(R, "eq2.7")[1] == pytest.approx(math.pi / 4)
    assert matrix_to_euler_zyx_thesis(R, "appendix_b")[1] == pytest.approx(0.3)


@given(yaw_s, pitch_s, roll_s)
def test_appendix_b_variant_agrees_with_corrected_in_regular_case(y, p, r):
    R = euler_zyx_to_matrix(roll=r, pitch=p, yaw=y)
    np.testing.assert_allclose(matrix_to_euler_zyx_thesis(R, "appendix_b"),
                               matrix_to_euler_zyx(R), atol=1e-7)


def test_extraction_accepts_homogeneous_matrix():
    R = euler_zyx_to_matrix(roll=0.3, pitch=0.2, yaw=0.1)
    T = homogeneous(R, [1, 2, 3])
    assert matrix_to_euler_zyx(T) == pytest.approx((0.3, 0.2, 0.1))


# --------------------------------------------------------------------------- homogeneous
@given(angle, angle, angle, st.lists(st.floats(-100, 100), min_size=3, max_size=3))
def test_inverse_homogeneous_matches_numpy(y, p, r, v):
    T = homogeneous(euler_zyx_to_matrix(roll=r, pitch=p, yaw=y), v)
    np.testing.assert_allclose(inv_homogeneous(T), np.linalg.inv(T), atol=1e-9)
    np.testing.assert_allclose(inv_homogeneous(T) @ T, np.eye(4), atol=1e-9)


def test_homogeneous_moves_points_like_eq2_1():
    """A point given in frame 1 is R p1 + p in frame 0; the columns are x1, y1, z1, origin."""
    R, p = rot_z(math.pi / 2), np.array([1.0, 2.0, 3.0])
    T = homogeneous(R, p)
    np.testing.assert_allclose(T @ [1, 0, 0, 1], [1, 3, 3, 1], atol=1e-12)
    np.testing.assert_allclose(T[:3, 0], [0, 1, 0], atol=1e-12)    # x1 along y0
    np.testing.assert_allclose(transl(1, 2, 3) @ trot_z(math.pi / 2), T, atol=1e-12)
    for h, r in ((trot_x, rot_x), (trot_y, rot_y), (trot_z, rot_z)):
        np.testing.assert_array_equal(h(0.7)[:3, :3], r(0.7))
        np.testing.assert_array_equal(h(0.7)[3], [0, 0, 0, 1])


# --------------------------------------------------------------------------- bad input
def test_bad_inputs_raise_clear_errors():
    with pytest.raises(TypeError, match="rot_x"):
        rot_x("ninety")
    with pytest.raises(ValueError, match="finite"):
        rot_y(float("nan"))
    with pytest.raises(ValueError, match="pitch"):
        euler_zyx_to_matrix(roll=0, pitch=float("inf"), yaw=0)
    with pytest.raises(ValueError, match="3x3"):
        matrix_to_euler_zyx(np.eye(2))
    with pytest.raises(ValueError, match="non-finite"):
        matrix_to_euler_zyx(np.full((3, 3), np.nan))
    with pytest.raises(ValueError, match="zero"):
        matrix_to_euler_zyx(np.eye(3), zero="pitch")
    with pytest.raises(ValueError, match="variant"):
        matrix_to_euler_zyx_thesis(np.eye(3), "eq2.8")
    with pytest.raises(ValueError, match="p must be 3"):
        homogeneous(np.eye(3), [1, 2])
    with pytest.raises(ValueError, match="last row"):
        inv_homogeneous(np.ones((4, 4)))
    with pytest.raises(ValueError, match="4x4"):
        inv_homogeneous(np.eye(3))
    with pytest.raises(ValueError, match="not a rotation"):
        matrix_to_euler_zyx(np.diag([1.0, 1.0, -1.0]), check=True)
    assert matrix_to_euler_zyx(rot_x(0.3), check=True) == pytest.approx((0.3, 0.0, 0.0))
    assert not is_rotation(np.diag([1.0, 1.0, -1.0]))
    assert not is_rotation(2 * np.eye(3))
