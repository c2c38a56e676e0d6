"""An independent forward kinematics shared by the IK and study tests (DH products, Eq 2.7)."""
from __future__ import annotations

import math

import numpy as np

from thesis_lib.core.angles import wrap_angle_scalar
from thesis_lib.arm.kinematics import Arm, dh_transform
from thesis_lib.core.rotations import euler_zyx_to_matrix

ARM = Arm()


def fk_pointing(theta, base):
    """Independent FK: R_zyx(base)·A1·A2·A3 from the DH rows of Table 1, then Eq 2.7."""
    T = np.eye(4)
    roll, pitch, yaw = base
    T[:3, :3] = euler_zyx_to_matrix(roll=roll, pitch=pitch, yaw=yaw)
    for t, (d, a, al) in zip(theta, ((ARM.L1, 0.0, math.pi / 2), (0.0, ARM.L2, 0.0),
                                     (0.0, ARM.L3, 0.0))):
        T = T @ dh_transform(t, d, a, al)
    x = T[:3, 0]
    return math.atan2(x[1], x[0]), math.atan2(-x[2], math.hypot(x[0], x[1]))


def fk_error(theta, target, base):
    y, p = fk_pointing(theta, base)
    return math.hypot(wrap_angle_scalar(target[0] - y), target[1] - p)
