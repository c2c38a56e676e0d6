"""The numbers notebook 02's prose quotes, recomputed by the library (``nbclaims``).

Independent sides: the prose (the notebook's markdown), the forward kinematics (``Arm``), and
Eq 2.21's closed form for the level-base Case I pointing; Table 6 is read from
``data/thesis_table6.csv`` (typed in from the thesis).
"""
from __future__ import annotations

import math

import numpy as np

from nbclaims import claim
from thesis_lib.classroom import nb02

NB = "02_forward_kinematics"


def test_case1_errors_against_both_goals() -> None:
    errors = nb02.case1_errors((0.5, 0.25, 0.25))
    assert round(errors["appendix_b_pi6"], 3) == claim(NB, "case1_err_pi6")
    assert round(errors["text_pi4"], 2) == claim(NB, "case1_err_pi4")
    # Eq 2.21 on a level base: x_e = (θ1, −(θ2+θ3)) = (0.5, −0.5), independent of the FK code
    assert math.isclose(errors["appendix_b_pi6"], math.hypot(0.5 - math.pi / 6, -0.5 + math.pi / 6))
    assert errors["appendix_b_pi6"] < 0.05 < errors["text_pi4"]     # "error < 0.05 rad"


def test_table6_points_at_minus_60() -> None:
    pe = nb02.table6_forward()
    assert pe.shape == (4, 2)
    assert round(float(np.abs(pe[:, 0]).max()), 1) == claim(NB, "table6_yaw_max")
    assert round(float(np.abs(pe[:, 1] + 60.0).max()), 1) == claim(NB, "table6_pitch_max")
