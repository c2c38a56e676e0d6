"""The studies of thesis_lib.studies: Case II and η–ζ (§5.1.2–5.1.3), the guard-rounding study,
the Table 6 check (§5.4). Checked by an independent DH-product forward kinematics (fk_util),
Appendix B's printed trajectory, and the float/sympy solvers against each other.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from fk_util import ARM, fk_error as _fk_error, fk_pointing as _fk_pointing
from thesis_lib.arm import ik
from thesis_lib.studies import case2, guard_rounding, table6


def test_guard_rounding_study_summary():
    # the study's summary: a fired guard gives the damped pseudo-inverse (off by ~δ·|J†|³, so
    # small except near the vertical where J† is large), a silent one a step matrix off by
    # O(1) with |inv(JᵀJ)| of the order of 1/eps
    st = guard_rounding.guard_rounding_study(ARM, n=300, seed=5)
    assert len(st["step_err_fired"]) + len(st["step_err_not_fired"]) == 300
    assert len(st["step_err_fired"]) > 0
    assert np.median(st["step_err_fired"]) < 1e-3
    assert np.all(st["step_err_not_fired"] > 1e-3)
    assert np.all(st["inv_max_not_fired"] > 1e10)
    assert np.all(np.abs(st["dets"]) < 1e-12)


# ------------------------------------------------------------------ Case II (§5.1.2)
def test_case2_base_trajectory_follows_appendix_b():
    k, roll, pitch, yaw = case2.case2_base_trajectory()
    assert len(k) == 71 and k[0] == 0 and k[-1] == 70
    for kk in range(71):
        s = 0.5 * math.sin(kk * math.pi / 10)
        assert yaw[kk] == pytest.approx(s if kk <= 20 else 0.0, abs=1e-15)
        assert pitch[kk] == pytest.approx(s if 20 <= kk <= 40 else 0.0, abs=1e-15)
        assert roll[kk] == pytest.approx(s if 40 <= kk <= 60 else 0.0, abs=1e-15)
    assert yaw[5] == pytest.approx(0.5) and pitch[25] == pytest.approx(0.5)
    assert roll[45] == pytest.approx(0.5) and np.all(np.c_[yaw, pitch, roll][61:] == 0)


def test_run_case2_with_every_solver():
    runs = {s.__name__: case2.run_case2(ARM, s) for s in
            (ik.solve_thesis, ik.solve_dls, ik.solve_closed_form)}
    for name, run in runs.items():
        assert run.converged.all(), (name, run.reasons)
        for i in range(len(run.k)):
            err = _fk_error(run.theta[i], ik.CASE_I_GOAL, tuple(run.base[i]))
            assert err == pytest.approx(run.error[i], abs=1e-12)
    assert runs["solve_thesis"].error.max() <= math.sqrt(2 * ik.ZETA)
    assert runs["solve_thesis"].error.max() < 0.05             # "accuracy better than 0.05 rad"
    assert runs["solve_dls"].error.max() < 1e-9
    assert np.allclose(runs["solve_dls"].theta, runs["solve_closed_form"].theta, atol=1e-8)
    # k = 0 is Case I (level base, θ0 = 0): the same solve as test_case_I_reproduces_thesis_numbers
    case1 = ik.solve_thesis(ARM, ik.CASE_I_GOAL)
    assert runs["solve_thesis"].iterations[0] == case1.iterations
    assert np.array_equal(runs["solve_thesis"].theta[0], case1.theta)
    part = case2.run_case2(ARM, ik.solve_thesis, n_steps=60, eta=ik.ETA_TUNED, zeta=ik.ZETA_TUNED)
    assert len(part.k) == 60 and part.error.max() <= math.sqrt(2 * ik.ZETA_TUNED)


def test_exact_guard_misfire_moves_only_the_null_space():
    """Where det(JᵀJ) != 0 by rounding, Appendix B's step picks up an O(0.1) component along
    the null direction (0, 1, -1): θ2 ≠ θ3 afterwards, but the pointing is still right."""
    run = case2.run_case2(ARM, ik.solve_thesis)
    always = case2.run_case2(ARM, ik.solve_thesis, guard="always")
    assert always.guard_skipped.sum() == 0
    assert np.allclose(always.theta[:, 1], always.theta[:, 2], atol=1e-9)
    split = np.abs(run.theta[:, 1] - run.theta[:, 2])
    first = int(np.argmax(run.guard_skipped > 0)) if run.guard_skipped.any() else len(split)
    assert np.all(split[:first] < 1e-9)                  # equal split until the first misfire
    if first < len(split):
        assert split[first] > 1e-4
    assert run.error.max() <= math.sqrt(2 * ik.ZETA)       # pointing unaffected either way


def test_eta_zeta_study_runs_every_method_with_its_parameters():
    st_ = case2.eta_zeta_study(ARM, ik.ETA_TUNED, ik.ZETA_TUNED, n_steps=12, sympy=False)
    assert list(st_) == ["thesis, floats", "DLS", "closed form"]
    ref = case2.run_case2(ARM, ik.solve_thesis, n_steps=12, eta=ik.ETA_TUNED, zeta=ik.ZETA_TUNED)
    assert np.array_equal(st_["thesis, floats"].theta, ref.theta)
    for run in st_.values():
        assert len(run.k) == 12 and np.all(run.seconds > 0) and run.converged.all()
    assert st_["thesis, floats"].error.max() <= math.sqrt(2 * ik.ZETA_TUNED)


@pytest.mark.slow
def test_run_case2_sympy_equals_numeric():
    rn = case2.run_case2(ARM, ik.solve_thesis, n_steps=30, guard="always")
    rs = case2.run_case2(ARM, ik.solve_thesis_sympy, n_steps=30, guard="always")
    assert np.array_equal(rn.iterations, rs.iterations)
    assert np.allclose(rn.theta, rs.theta, atol=1e-10)


# ------------------------------------------------------------------ Table 6 (§5.4)
def test_table6_loads_as_printed():
    t = table6.load_table6()
    assert list(t["pose"]) == [1, 2, 3, 4]
    assert t["yaw_b"][1] == 40.7 and t["theta1"][3] == 70 and t["theta3"][2] == 45


def test_table6_bad_file_names_line_and_column(tmp_path):
    p = tmp_path / "t6.csv"
    p.write_text("# c\npose,roll_b,pitch_b,yaw_b,theta1,theta2,theta3\n1,0,0,0,1,2,3\n"
                 "2,0,x,0,1,2,3\n")
    with pytest.raises(ValueError, match=r"t6.csv:4: column 'pitch_b'"):
        table6.load_table6(p)
    p.write_text("pose,roll_b\n1,0\n")
    with pytest.raises(ValueError, match="header"):
        table6.load_table6(p)


def test_table6_consistent_under_natural_convention():
    ranked = table6.table6_convention_search()
    best_rms = ranked[0][0]
    assert best_rms < 1.0                                  # degrees
    natural = table6.Table6Convention(pitch_sign=-1)           # columns as labelled, Pitch_e = -β
    ties = [c for rms, c, _ in ranked if rms < best_rms + 1e-9]
    assert natural in ties
    assert ranked[len(ties)][0] > 5 * best_rms             # clearly separated from the rest
    # independent FK of pose 4 (roll 11.5, pitch 27.1, yaw 20.4; θ = 70, 44, 44 degrees)
    y, p = _fk_pointing(np.radians([70, 44, 44]), np.radians([11.5, 27.1, 20.4]))
    got = table6.table6_pointing(convention=natural)[3]
    assert got == pytest.approx((math.degrees(y), -math.degrees(p)), abs=1e-9)
    assert abs(got[0]) < 1.0 and abs(got[1] - 60.0) < 1.0
