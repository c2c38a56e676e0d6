"""Inverse kinematics solvers (thesis §2.5, §5.1, Appendix B); the studies: test_studies.py.

References used here, all independent of the solver under test:
* forward kinematics of :class:`thesis_lib.arm.kinematics.Arm` and explicit DH products
  (``dh_transform``, ``euler_zyx_to_matrix``) to check every solution;
* finite differences of ``Arm.pointing`` for the Jacobian;
* the closed-form geometry of Case I on a level base (the pointing is linear there:
  yaw_e = θ1, pitch_e = -(θ2 + θ3)), which gives the gradient-descent iterates in closed form;
* the sympy model of Appendix B evaluated with ``subs``.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from fk_util import ARM, fk_error as _fk_error, fk_pointing as _fk_pointing
from thesis_lib.arm.kinematics import Arm
from thesis_lib.arm import ik
from thesis_lib.core.angles import wrap_angle_scalar
from thesis_lib.arm.ik.sympy_loop import _double
RNG_SEED = 20160


def _random_problems(n, seed=RNG_SEED):
    """Reachable targets: the pointing of random joints within limits on a random base."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        th = np.array([rng.uniform(-1.3, 1.3), *rng.uniform(-0.6, 0.6, 2)])
        base = tuple(rng.uniform(-0.5, 0.5, 3))
        target = _fk_pointing(th, base)
        out.append((target, base))
    return out


PROBLEMS = _random_problems(40)


# ------------------------------------------------------------------ convergence
@pytest.mark.parametrize("i", range(len(PROBLEMS)))
def test_solvers_reach_random_reachable_targets(i):
    target, base = PROBLEMS[i]
    rt = ik.solve_thesis(ARM, target, base)
    assert rt.converged, rt.reason
    assert rt.mse <= ik.ZETA
    assert _fk_error(rt.theta, target, base) <= math.sqrt(2 * ik.ZETA) + 1e-12

    rd = ik.solve_dls(ARM, target, base)
    assert rd.converged, rd.reason
    assert _fk_error(rd.theta, target, base) < 1e-9
    assert ARM.within_limits(rd.theta)

    rc = ik.solve_closed_form(ARM, target, base)
    assert rc.converged, rc.reason
    assert rc.iterations == 0
    assert _fk_error(rc.theta, target, base) < 1e-10
    assert ARM.within_limits(rc.theta)
    assert rc.theta[1] == pytest.approx(rc.theta[2], abs=1e-12)      # min-norm split

    # closed form and iterative agree (same branch, same min-norm split from θ = 0)
    assert np.allclose(rd.theta, rc.theta, atol=1e-8)
    assert np.allclose(rt.theta, rc.theta, atol=0.1)


def test_pointing_error_is_wrapped_and_fk_based():
    base = (0.0, 0.0, -(math.pi - 0.1))                 # arm yaw_e = -(π - 0.1) at θ = 0
    e = ik.pointing_error(ARM, (0.0, 0.0, 0.0), (math.pi - 0.1, 0.0), base)
    assert e[0] == pytest.approx(-0.2) and e[1] == pytest.approx(0.0, abs=1e-15)
    raw = ik.pointing_error(ARM, (0.0, 0.0, 0.0), (math.pi - 0.1, 0.0), base, wrap=False)
    assert raw[0] == pytest.approx(2 * math.pi - 0.2)


@settings(max_examples=300, deadline=None)
@given(st.tuples(*[st.floats(-math.pi / 2, math.pi / 2)] * 3),
       st.tuples(st.floats(-math.pi, math.pi), st.floats(-1.2, 1.2), st.floats(-math.pi, math.pi)))
def test_closed_form_inverts_forward_kinematics(theta, base):
    """Property: the pointing of any joints within the limits, on any base, is solved exactly
    (checked by the independent DH forward kinematics) with θ2 = θ3 inside the limits."""
    x = ARM.pointing_direction(theta, base)
    assume(math.hypot(x[0], x[1]) > 1e-6)                # yaw defined
    target = _fk_pointing(theta, base)
    rc = ik.solve_closed_form(ARM, target, base)
    assert rc.converged and ARM.within_limits(rc.theta), rc.reason
    assert _fk_error(rc.theta, target, base) < 1e-8
    assert rc.theta[1] == pytest.approx(rc.theta[2], abs=1e-12)


def test_closed_form_reaches_every_direction_within_90_degree_limits():
    rng = np.random.default_rng(11)
    for _ in range(300):
        target = (rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5))
        base = tuple(rng.uniform(-0.8, 0.8, 3))
        rc = ik.solve_closed_form(ARM, target, base)
        assert rc.converged, (target, base, rc.reason)
        assert ARM.within_limits(rc.theta)
        assert _fk_error(rc.theta, target, base) < 1e-8


# ------------------------------------------------------------------ bounds and limits
def test_iteration_bound_is_respected_and_reported():
    r = ik.solve_thesis(ARM, ik.CASE_I_GOAL, max_iter=3)
    assert r.iterations == 3 and not r.converged and "max_iter" in r.reason
    r = ik.solve_thesis_sympy(ARM, ik.CASE_I_GOAL, max_iter=2, positions=False)
    assert r.iterations == 2 and not r.converged and "max_iter" in r.reason
    r = ik.solve_dls(ARM, ik.CASE_I_GOAL, max_iter=1, tol=1e-15)
    assert r.iterations <= 1 and not r.converged and "max_iter" in r.reason
    # a target the unwrapped thesis error can never satisfy from here: it hits the bound
    r = ik.solve_thesis(ARM, (3.0, 0.0), (0.0, 0.0, -2.0), max_iter=50)
    assert not r.converged and r.reason


def test_joint_limits_honoured_or_reported():
    target, base = (2.0, -0.3), (0.0, 0.0, 0.0)          # behind the arm: needs θ1 = 2.0 or a flip
    rt = ik.solve_thesis(ARM, target, base)
    assert not ARM.within_limits(rt.theta)
    assert not rt.converged and "joint limits" in rt.reason and not rt.within_limits
    rd0 = ik.solve_dls(ARM, target, base, branch_switch=False)
    assert ARM.within_limits(rd0.theta) and abs(rd0.theta[0]) == pytest.approx(math.pi / 2)
    assert not rd0.converged and "stalled at the limit of joint(s) [1]" in rd0.reason
    rd = ik.solve_dls(ARM, target, base)           # jumps over the top once, then converges
    assert rd.converged and ARM.within_limits(rd.theta)
    assert _fk_error(rd.theta, target, base) < 1e-9
    rc = ik.solve_closed_form(ARM, target, base)      # over the top: θ1 = 2 - π, θ2 = θ3 ≈ 81°
    assert rc.converged and ARM.within_limits(rc.theta)
    assert _fk_error(rc.theta, target, base) < 1e-10
    assert rc.theta[0] == pytest.approx(2.0 - math.pi)
    # DLS started near the over-the-top solution finds it
    rd2 = ik.solve_dls(ARM, target, base, theta0=rc.theta + 0.05)
    assert rd2.converged and _fk_error(rd2.theta, target, base) < 1e-9
    # a start outside the limits is clipped
    rd3 = ik.solve_dls(ARM, (0.2, -0.1), base, theta0=(3.0, -3.0, 3.0))
    assert ARM.within_limits(rd3.theta) and rd3.converged


def test_dls_never_reports_a_wrong_answer_as_converged():
    """Any direction, any start: DLS either converges (checked by FK) or says why not."""
    rng = np.random.default_rng(12)
    ok = 0
    for _ in range(400):
        target = (rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5))
        base = tuple(rng.uniform(-0.8, 0.8, 3))
        th0 = rng.uniform(-1.5, 1.5, 3) if ok % 2 else np.zeros(3)
        r = ik.solve_dls(ARM, target, base, th0)
        assert ARM.within_limits(r.theta)
        if r.converged:
            ok += 1
            assert _fk_error(r.theta, target, base) < 1e-9
        else:
            assert r.reason and r.error == pytest.approx(_fk_error(r.theta, target, base))
    assert ok > 300          # a local method: most, not all, targets from these starts


def test_unreachable_targets_are_flagged_or_raise():
    narrow = Arm(joint_limits=((-0.3, 0.3),) * 3)
    rc = ik.solve_closed_form(narrow, (1.0, -0.2))
    assert not rc.converged and "unreachable" in rc.reason
    assert narrow.within_limits(rc.theta) and rc.within_limits
    assert rc.error == pytest.approx(_fk_error(rc.theta, (1.0, -0.2), (0, 0, 0)))
    # level base: yaw_e = θ1, pitch_e = -(θ2+θ3); the closest pointing inside ±0.3 is
    # θ1 = 0.3, θ2 = θ3 = 0.1, missing the yaw by 0.7 rad
    assert np.allclose(rc.theta, (0.3, 0.1, 0.1), atol=1e-12)
    assert rc.error == pytest.approx(0.7, abs=1e-12)
    with pytest.raises(ValueError, match="on_unreachable"):
        ik.solve_closed_form(ARM, (0.1, 0.1), on_unreachable="ignore")
    with pytest.raises(ik.UnreachableTargetError, match="unreachable"):
        ik.solve_closed_form(narrow, (1.0, -0.2), on_unreachable="raise")
    rd = ik.solve_dls(narrow, (1.0, -0.2))
    assert not rd.converged and rd.reason and narrow.within_limits(rd.theta)
    rt = ik.solve_thesis(narrow, (1.0, -0.2))
    assert not rt.converged and "joint limits" in rt.reason
    for bad in [(0.0, 2.0), (0.0, -math.pi / 2), (float("nan"), 0.0), (1.0,), "ab"]:
        for solver in (ik.solve_thesis, ik.solve_dls, ik.solve_closed_form):
            with pytest.raises(ValueError, match="target"):
                solver(ARM, bad)
    with pytest.raises(ValueError, match="base"):
        ik.solve_dls(ARM, (0.1, 0.1), base=(0.0, 0.0))
    with pytest.raises(ValueError, match="eta"):
        ik.solve_thesis(ARM, (0.1, 0.1), eta=-1)


def test_closed_form_prefers_the_solution_nearest_theta0():
    """Two branches point the same way (facing, and over the top); theta0 picks one. With
    ±90° on every joint only one is ever inside the limits, so θ1 gets ±180° here."""
    wide = Arm(joint_limits=((-math.pi, math.pi), (-math.pi / 2, math.pi / 2),
                             (-math.pi / 2, math.pi / 2)))
    target, base = (0.3, -0.4), (-0.1, 0.05, 0.1)
    facing = ik.solve_closed_form(wide, target, base)
    t1, t23 = facing.theta[0], facing.theta[1] + facing.theta[2]
    over = np.array([t1 - math.copysign(math.pi, t1),
                     *(2 * [(math.copysign(math.pi, t23) - t23) / 2])])
    assert wide.within_limits(over) and _fk_error(over, target, base) < 1e-10
    assert _fk_error(facing.theta, target, base) < 1e-10
    for start, expect in ((facing.theta + 0.1, facing.theta), (over - 0.1, over)):
        r = ik.solve_closed_form(wide, target, base, theta0=start)
        assert r.converged and np.allclose(r.theta, expect, atol=1e-9)


def test_vertical_target_in_arm_frame_closed_form():
    # base pitched by +30°: the target pitch -60° is the arm's own z0 axis (θ2 + θ3 = 90°)
    base = (0.0, math.radians(30.0), 0.0)
    rc = ik.solve_closed_form(ARM, (0.0, -math.radians(60.0)), base)
    assert rc.converged and rc.theta[1] + rc.theta[2] == pytest.approx(math.pi / 2, abs=1e-7)


# ------------------------------------------------------------------ Case I (§5.1.1)
def test_case_I_reproduces_thesis_numbers():
    r = ik.solve_thesis(ARM, ik.CASE_I_GOAL, record=True)
    assert r.converged and r.reason is None
    # Level base: yaw_e = θ1, pitch_e = -(θ2+θ3) (Eq 2.21), the guarded step is the damped
    # pseudo-inverse of J = [[1, 0, 0], [0, -1, -1]], so e_k = (1-η)^k e_0 and
    # θ_k = θ* (1 - (1-η)^k) with θ* = (π/6, π/12, π/12); the loop stops at the first k with
    # EQM_0 (1-η)^{2k} <= ζ. Those numbers come from the geometry, not from the solver.
    mse0 = 0.5 * (ik.CASE_I_GOAL[0] ** 2 + ik.CASE_I_GOAL[1] ** 2)
    k_stop = math.ceil(math.log(ik.ZETA / mse0) / math.log((1 - ik.ETA) ** 2))
    assert r.iterations == k_stop and len(r.pointing_history) == k_stop + 1
    # the thesis's "8 iterations" = the evaluated poses of Figure 23 (start + k_stop updates)
    assert k_stop + 1 == 8
    star = np.array([math.pi / 6, math.pi / 12, math.pi / 12])
    for k, th in enumerate(r.history):
        assert np.allclose(th, star * (1 - (1 - ik.ETA) ** k), atol=1e-4)
    assert r.mse == pytest.approx(mse0 * (1 - ik.ETA) ** (2 * k_stop), rel=1e-3)
    # the thesis's reported numbers: θ ≈ (0.5, 0.25, 0.25) rad, error < 0.05 rad
    assert np.allclose(r.theta, (0.5, 0.25, 0.25), atol=0.01)
    assert r.error < 0.05
    # the goal stated in §5.1.1, (π/4, -π/4), does not give the reported joints
    r4 = ik.solve_thesis(ARM, ik.CASE_I_GOAL_TEXT)
    star4 = np.array([math.pi / 4, math.pi / 8, math.pi / 8])
    assert np.allclose(r4.theta, star4 * (1 - (1 - ik.ETA) ** r4.iterations), atol=1e-4)
    assert not np.allclose(r4.theta, (0.5, 0.25, 0.25), atol=0.05)


def test_thesis_solver_variants_and_failure_paths():
    target, base = (0.4, -0.3), (0.15, -0.1, 0.2)
    # a finite-difference Jacobian of the independent FK in place of the analytic one
    def fd_jac(theta, b, h=1e-6):
        J = np.empty((2, 3))
        for j in range(3):
            dp = np.zeros(3)
            dp[j] = h
            yp, pp = _fk_pointing(np.asarray(theta) + dp, b)
            ym, pm = _fk_pointing(np.asarray(theta) - dp, b)
            J[:, j] = (wrap_angle_scalar(yp - ym) / (2 * h), (pp - pm) / (2 * h))
        return J
    for kw in ({"jacobian": fd_jac, "guard": "always"}, {"guard": "pinv"}, {"guard": "always"}):
        r = ik.solve_thesis(ARM, target, base, **kw)
        assert r.converged and r.reason is None, (kw, r.reason)
        assert _fk_error(r.theta, target, base) <= math.sqrt(2 * ik.ZETA)
        assert r.theta[1] == pytest.approx(r.theta[2], abs=1e-6)      # min-norm split kept
    with pytest.raises(ValueError, match="guard"):
        ik.solve_thesis(ARM, target, base, guard="sometimes")
    with pytest.raises(ValueError, match="zeta"):
        ik.solve_thesis(ARM, target, base, zeta=0.0)
    with pytest.raises(ValueError, match="max_iter"):
        ik.solve_thesis(ARM, target, base, max_iter=2.5)
    # a pointing that evaluates to NaN (as sympy's atan2(0, 0) does) is reported, never
    # taken for EQM <= ζ
    r = ik.appendix_b_loop(lambda th: (float("nan"), 0.0), lambda th: np.ones((2, 3)), target)
    assert not r.converged and "not finite" in r.reason and r.iterations == 0
    # starting with the x axis vertical (θ2 + θ3 = 90° on a level base): yaw is undefined
    for solver in (ik.solve_thesis, ik.solve_dls):
        r = solver(ARM, target, theta0=(0.0, math.pi / 4, math.pi / 4))
        assert not r.converged and "vertical" in r.reason


def test_sympy_method_equals_numeric_thesis_method():
    cases = [(ik.CASE_I_GOAL, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), "exact"),
             (ik.CASE_I_GOAL, (0.1, -0.2, 0.3), (0.4, 0.2, 0.2), "exact"),
             ((-0.4, -0.8), (-0.3, 0.25, 0.1), (0.0, 0.0, 0.0), "always"),
             ((0.7, -0.3), (0.4, 0.1, -0.2), (0.1, -0.1, 0.0), "always")]
    for target, base, th0, guard in cases:
        rn = ik.solve_thesis(ARM, target, base, th0, guard=guard, record=True)
        rs = ik.solve_thesis_sympy(ARM, target, base, th0, guard=guard, record=True)
        assert rs.converged == rn.converged
        if rn.guard_skipped == rs.guard_skipped == 0:      # same arithmetic path: equal
            assert rs.iterations == rn.iterations
            assert np.allclose(rs.history, rn.history, atol=1e-10)
            assert np.allclose(rs.pointing_history, rn.pointing_history, atol=1e-10)
        else:                                               # guard silent in one of them
            assert abs(rs.iterations - rn.iterations) <= 1
            assert np.allclose(rs.theta[0], rn.theta[0], atol=1e-3)
            assert abs(rs.error - rn.error) < 1e-3


def test_sympy_jacobian_matches_numeric_and_has_equal_columns():
    m = ik.thesis_symbolic_model()
    l1, l2, l3, th1, th2, th3, g, b, a = m.symbols
    rng = np.random.default_rng(3)
    for _ in range(5):
        th = rng.uniform(-1.2, 1.2, 3)
        base = rng.uniform(-0.5, 0.5, 3)
        vals = {l1: ARM.L1, l2: ARM.L2, l3: ARM.L3, th1: th[0], th2: th[1], th3: th[2],
                g: base[0], b: base[1], a: base[2]}
        J = _double(m.Jf, vals)
        assert np.array_equal(J[:, 1], J[:, 2])          # bitwise: the guard fires
        assert np.allclose(J, ARM.pointing_jacobian(th, tuple(base)), atol=1e-12)
        assert np.allclose(_double(m.f_J[3], vals)[:, 0],
                           ARM.forward(th, tuple(base))[:3, 3], atol=1e-12)


def test_substitution_routes_give_the_analytic_numbers():
    th, base = (0.5, -0.2, 0.4), (0.1, 0.2, -0.3)
    c = ik.substitution_costs(ARM, th, base, repeats=1)
    ref = _fk_pointing(th, base)
    for route in ("subs", "xreplace", "float"):
        assert np.allclose(c[route]["x_e"], ref, atol=1e-12)
        assert np.allclose(c[route]["J"], ARM.pointing_jacobian(th, base), atol=1e-12)
        assert c[route]["seconds"] > 0


def test_det_guard_decides_by_rounding():
    """JᵀJ is singular; whether LAPACK's det of it is exactly 0 is a matter of rounding.
    When it is, the guard fires and the step is the damped pseudo-inverse; when it is not,
    inv(JᵀJ) amplifies rounding noise and the step is wrong. Checked both ways, on any
    platform (which configurations fall on which side depends on the BLAS kernels)."""
    # level base, θ = 0: J = [[1, 0, 0], [0, -1, -1]] exactly, JᵀJ integer: det is exactly 0
    J0 = ARM.pointing_jacobian((0.0, 0.0, 0.0))
    assert np.array_equal(J0, [[1, 0, 0], [0, -1, -1]]) and np.linalg.det(J0.T @ J0) == 0.0
    P0 = np.linalg.pinv(J0)
    assert np.abs(ik.thesis_step_matrix(J0, "exact", ik.THESIS_DELTA) - P0).max() < 1e-4
    # JᵀJ has rank ≤ 2 for ANY 2×3 J, so det(JᵀJ) = 0 exactly in exact arithmetic; the
    # computed det of generic 2×3 matrices is rounding noise, ~1e-16 or exactly 0
    rng = np.random.default_rng(8)
    dets = [np.linalg.det(G.T @ G) for G in rng.normal(size=(200, 2, 3))]
    assert max(abs(d) for d in dets) < 1e-12
    # bitwise-equal columns at random configurations: each side behaves as described
    rng = np.random.default_rng(7)
    for _ in range(300):
        th = rng.uniform(-1.2, 1.2, 3)
        base = tuple(rng.uniform(-0.5, 0.5, 3))
        J = ARM.pointing_jacobian(th, base)
        assert np.array_equal(J[:, 1], J[:, 2])
        P = J.T @ np.linalg.inv(J @ J.T)                  # right pseudo-inverse (exact answer)
        scale = np.abs(P).max()
        M = ik.thesis_step_matrix(J, "exact", ik.THESIS_DELTA)
        if np.linalg.det(J.T @ J) == 0.0:
            assert np.abs(M - P).max() < 1e-3 * scale ** 3
        else:
            assert np.abs(M - P).max() > 1e-3
        for guard in ("always", "pinv"):
            assert np.abs(ik.thesis_step_matrix(J, guard, ik.THESIS_DELTA) - P).max() \
                < 1e-3 * scale ** 3
