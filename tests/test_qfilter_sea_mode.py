"""The onboard filter's sea mode (issue 19, ``QF_SEA`` in ``qfilter.h``; the firmware's ``H1``):
the C (host build, ``qf_run_hdt``) against the numpy mirror on a sea vector, and what the mode
is for, checked against the synthetic IMU's own seeded truth (``studies.qfilter_sea``)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from thesis_lib.estimators.orientation import qfilter, quat
from thesis_lib.studies import qfilter_sea, sea_pointing


def _imu(sea_state: int, height_m: float, seconds: float, seed: int = 6) -> dict:
    motion = sea_pointing.motion_for(sea_state, 2016)
    return qfilter_sea.sea_imu(motion, seconds, lever_arm_m=(0.0, 0.0, height_m),
                               heading="hdt", seed=seed)


def test_sea_mode_c_matches_the_mirror_on_a_sea_vector() -> None:
    """Sea state 6, 15 m mast (compensated), 10 Hz HDT sentences between the 50 Hz steps."""
    imu = _imu(6, 15.0, 36.0)                 # past QF_SEA_T_SETTLE: both halves of the mode
    qc, bc, fc = qfilter.run_hdt(imu["gyr"], imu["acc"], 0.02, imu["hdt"], return_all=True)
    qp, bp, fp = qfilter.reference(imu["gyr"], imu["acc"], None, 0.02, hdt=imu["hdt"],
                                   sea=True, return_all=True)
    diff = np.degrees(quat.angle(quat.multiply(qc, quat.conjugate(qp))))
    assert diff.max() < 0.01, diff.max()                    # float32 vs float64
    assert np.abs(bc - bp).max() < 1e-5                     # rad/s
    assert np.array_equal(fc, fp)
    assert np.degrees(np.abs(bc[-1] - bc[0])).max() > 0.1   # the bias did move (not vacuous)


def test_a_calm_sea_fools_the_rest_detector_but_not_the_sea_mode() -> None:
    """Sea state 2 at the motion centre: the default mode finds "rests" in the wave motion and
    learns the ship's rate as gyro bias; the sea mode has no rest and learns the true bias."""
    imu = _imu(2, 0.0, 40.0)
    _, b_def, f_def = qfilter.run_hdt(imu["gyr"], imu["acc"], 0.02, imu["hdt"], sea=False,
                                      return_all=True)
    _, b_sea, f_sea = qfilter.run_hdt(imu["gyr"], imu["acc"], 0.02, imu["hdt"], sea=True,
                                      return_all=True)
    assert np.count_nonzero(f_def & qfilter.FLAG_REST) > 50          # false rests (a ship)
    assert not np.any(f_sea & qfilter.FLAG_REST)
    late = imu["t"] >= 25.0
    err_def = np.degrees(np.sqrt(np.mean((b_def[late] - imu["bias"][late]) ** 2)))
    err_sea = np.degrees(np.sqrt(np.mean((b_sea[late] - imu["bias"][late]) ** 2)))
    assert err_sea < 0.15 and err_sea < 0.5 * err_def, (err_sea, err_def)


def test_the_heading_integral_learns_the_vertical_gyro_bias() -> None:
    """Without the magnetometer only the gyrocompass observes the bias about the vertical: the
    integral term of qf_heading learns it (0.8 deg/s seeded, the ship near level)."""
    imu = _imu(4, 15.0, 60.0)
    _, b, _ = qfilter.run_hdt(imu["gyr"], imu["acc"], 0.02, imu["hdt"], return_all=True)
    late = imu["t"] >= 45.0
    z_err = np.degrees(np.abs(b[late, 2] - imu["bias"][late, 2]))
    assert np.degrees(abs(imu["bias"][0, 2])) > 0.5 and z_err.max() < 0.15, z_err.max()


def test_hdt_inputs_are_checked() -> None:
    imu = _imu(2, 0.0, 1.0)
    yaw, dt = imu["hdt"]
    with pytest.raises(ValueError, match="hdt"):
        qfilter.run_hdt(imu["gyr"], imu["acc"], 0.02, (yaw[:-1], dt[:-1]))
    bad = dt.copy()
    bad[np.isfinite(yaw)] = 0.0
    with pytest.raises(ValueError, match="dt > 0"):
        qfilter.run_hdt(imu["gyr"], imu["acc"], 0.02, (yaw, bad))
    with pytest.raises(ValueError, match="no magnetometer"):
        qfilter.reference(imu["gyr"], imu["acc"], imu["gyr"], 0.02, hdt=imu["hdt"], sea=True)
    assert math.isclose(qfilter_sea.HDT_HZ, sea_pointing.GYROCOMPASS_HZ)
