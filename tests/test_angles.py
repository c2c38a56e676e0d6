"""The one angle home (thesis_lib.core.angles): the wrap range (−π, π] of every flavour, and the
vectorised ZYX matrices against scipy and the scalar Eq 2.6 of thesis_lib.core.rotations."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from thesis_lib.core.angles import wrap_angle, wrap_angle_f32, wrap_angle_scalar, zyx_matrices, zyx_products
from thesis_lib.core.rotations import euler_zyx_to_matrix


def test_wrap_range_is_half_open_everywhere():
    """π stays π and −π becomes π in the array, scalar and float32 flavours (the firmware's
    ``wrap_pi`` and the Kalman filters use the same range)."""
    assert wrap_angle(np.pi) == np.pi and wrap_angle(-np.pi) == np.pi
    assert wrap_angle_scalar(math.pi) == math.pi and wrap_angle_scalar(-math.pi) == math.pi
    assert wrap_angle_f32(np.float32(-np.pi)) == np.float32(np.pi)
    assert wrap_angle_f32(np.float32(np.pi)) == np.float32(np.pi)
    assert wrap_angle_scalar(3 * math.pi) == math.pi and wrap_angle_scalar(-3 * math.pi) == math.pi


@given(st.floats(-1e4, 1e4))
def test_wrap_flavours_agree_and_keep_the_angle(a):
    w, s = float(wrap_angle(a)), wrap_angle_scalar(a)
    assert -math.pi < w <= math.pi and -math.pi < s <= math.pi
    # the same angle: a whole number of turns away (checked with an independent cos/sin)
    assert math.cos(w) == pytest.approx(math.cos(a), abs=1e-9)
    assert math.sin(w) == pytest.approx(math.sin(a), abs=1e-9)
    assert abs(w - s) < 1e-9 or abs(abs(w - s) - 2 * math.pi) < 1e-9
    if abs(a) < 100:                  # each float32 whole-turn step rounds (ulp ~ 1e-5 here)
        f = float(wrap_angle_f32(np.float32(a)))
        assert -math.pi < f <= math.pi + 1e-6
        assert abs(math.remainder(f - a, 2 * math.pi)) < 1e-3


def test_zyx_matrices_match_scipy_and_the_scalar_eq2_6():
    rng = np.random.default_rng(4)
    roll = rng.uniform(-np.pi, np.pi, 20)
    pitch = rng.uniform(-1.4, 1.4, 20)
    yaw = rng.uniform(-np.pi, np.pi, 20)
    ref = Rotation.from_euler("ZYX", np.column_stack([yaw, pitch, roll])).as_matrix()
    got = zyx_matrices(roll=roll, pitch=pitch, yaw=yaw)
    assert got.shape == (20, 3, 3) and np.allclose(got, ref, atol=1e-14)
    for i in range(20):
        np.testing.assert_array_equal(
            got[i], euler_zyx_to_matrix(roll=roll[i], pitch=pitch[i], yaw=yaw[i]))
    assert zyx_matrices(roll=0.1, pitch=0.2, yaw=0.3).shape == (3, 3)
    assert len(zyx_products(1.0, 0.0, 1.0, 0.0, 1.0, 0.0)) == 9


def test_keyword_only_attitude():
    with pytest.raises(TypeError):
        zyx_matrices(0.1, 0.2, 0.3)          # noqa  (positional: the order could be mixed up)
    with pytest.raises(TypeError):
        euler_zyx_to_matrix(0.1, 0.2, 0.3)   # noqa
