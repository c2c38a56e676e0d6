"""The numbers notebook 03's prose quotes, recomputed by the library (``nbclaims``).

Independent sides: the prose (the notebook's markdown); the solvers and studies; the
level-base contraction rule ``EQM_k = (1 − η)^{2k} EQM_0`` worked out here by hand; Table 6 as
typed in from the thesis (``data/thesis_table6.csv``).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from nbclaims import claim
from thesis_lib.arm import ik
from thesis_lib.classroom import nb03

NB = "03_inverse_kinematics"


def test_case1_updates_and_poses() -> None:
    res = ik.solve_thesis(nb03.ARM, ik.CASE_I_GOAL, record=True)
    assert res.iterations == claim(NB, "case1_updates") and len(res.history) == claim(NB, "case1_poses")
    # by hand: EQM0 = (π/6)² = 0.274; 0.36^k · 0.274 ≤ 5e-4 first at k = 7 (0.36^6 · 0.274 = 6e-4)
    mse0 = (math.pi / 6) ** 2
    assert 0.36 ** 6 * mse0 > ik.ZETA >= 0.36 ** 7 * mse0
    text_goal = ik.solve_thesis(nb03.ARM, ik.CASE_I_GOAL_TEXT)
    assert text_goal.iterations == claim(NB, "case1_updates")          # "for either goal"


def test_zeta_as_an_error_norm() -> None:
    assert round(math.sqrt(2 * ik.ZETA), 3) == claim(NB, "zeta_norm")


def test_case2_max_error() -> None:
    runs = nb03.case2_runs()
    worst = float(runs["thesis"].error.max())
    assert round(worst, 3) == claim(NB, "case2_max_err")
    assert worst <= math.sqrt(2 * ik.ZETA) < 0.05                        # "better than 0.05 rad"
    assert runs["DLS"].error.max() < 1e-9 and runs["closed form"].error.max() < 1e-12


def test_tuned_parameters_need_a_third_of_the_updates() -> None:
    n04, n085 = nb03.updates_ratio(60)
    assert round(n085 / n04, 2) == claim(NB, "updates_ratio")


def test_table6_consistency() -> None:
    ranked, natural, pointing = nb03.table6_ranking()
    res = pointing - np.array([0.0, 60.0])
    assert round(float(np.sqrt(np.mean(res ** 2))), 1) == claim(NB, "table6_rms")
    assert float(np.hypot(res[:, 0], res[:, 1]).max()) <= claim(NB, "table6_within")
    assert len(ranked) == 384 and any(c == natural for _, c, _ in ranked[:4])
    assert ranked[0][0] == pytest.approx(ranked[3][0]) and ranked[4][0] > ranked[0][0] + 0.1


def test_closed_form_vs_table6_as_the_text_says() -> None:
    rows = nb03.closed_form_vs_table6()
    d = np.array([r["closed_form_deg"] - r["table_deg"] for r in rows])
    assert np.all(np.abs(d[:, 1:]) < 0.5)                       # θ2 = θ3 agree
    assert np.all(np.abs(d[2:, 0]) > 20) and np.all(np.abs(d[:2, 0]) < 3)
    sens = [r["d_pointing_d_theta1"] for r in rows]
    assert max(sens[2:]) < 0.05 < 0.9 < min(sens[:2])
