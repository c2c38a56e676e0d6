"""Issue 18: every estimator behind ``orientation.estimate`` refuses degenerate input (a
zero-norm accelerometer or magnetometer row, an absurd rate) and unknown parameters, naming
them. The references are the inputs themselves (a row of zeros has no direction) and the
parameter names the packages read (``ahrs`` 0.4.0 source; the others raise on their own).
"""
from __future__ import annotations

import numpy as np
import pytest

from thesis_lib.estimators.orientation import ESTIMATORS, RATE_RANGE_HZ, estimate

N = 60
rng = np.random.default_rng(18)                                  # synthetic still IMU, seeded
GYR = rng.normal(0.0, 1e-3, (N, 3))
ACC = np.tile([0.0, 0.0, 9.81], (N, 1)) + rng.normal(0.0, 0.05, (N, 3))
MAG = np.tile([0.0, 20.0, -40.0], (N, 1)) + rng.normal(0.0, 0.3, (N, 3))


@pytest.mark.parametrize("name", sorted(ESTIMATORS))
@pytest.mark.parametrize("which", ["acc", "mag"])
def test_a_zero_norm_row_is_refused_naming_it(name, which):
    arrays = {"acc": ACC.copy(), "mag": MAG.copy()}
    arrays[which][17] = 0.0
    with pytest.raises(ValueError, match=rf"{which} row 17 has zero norm"):
        estimate(name, GYR, arrays["acc"], arrays["mag"], 100.0)


@pytest.mark.parametrize("name", sorted(ESTIMATORS))
@pytest.mark.parametrize("rate", [1e-9, 0.0, -100.0, 1e9, float("nan")])
def test_an_absurd_rate_is_refused(name, rate):
    with pytest.raises(ValueError, match="rate_hz"):
        estimate(name, GYR, ACC, MAG, rate)


@pytest.mark.parametrize("name", sorted(ESTIMATORS))
def test_an_unknown_parameter_is_refused_naming_it(name):
    with pytest.raises(TypeError, match="gian"):
        estimate(name, GYR, ACC, MAG, 100.0, gian=0.5)


@pytest.mark.parametrize("name", sorted(ESTIMATORS))
def test_valid_input_still_gives_unit_quaternions(name):
    q = estimate(name, GYR, ACC, MAG, 100.0)
    assert q.shape == (N, 4) and np.all(np.isfinite(q))
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-9)
    assert RATE_RANGE_HZ[0] <= 100.0 <= RATE_RANGE_HZ[1]
