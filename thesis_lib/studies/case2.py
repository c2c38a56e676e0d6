"""Case II of Appendix B and the η–ζ study of §5.1.3: solvers run over a moving base.

:func:`case2_base_trajectory` is the base oscillation of Appendix B, :func:`run_case2` runs any
IK solver over it (restarting from the previous θ, timing each solve), and
:func:`eta_zeta_study` runs every method over its first 60 steps (Figures 25, 26).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from thesis_lib.core.angles import wrap_angle_scalar
from thesis_lib.arm.ik import CASE_I_GOAL, ETA, ZETA, IKResult, Target, clear_sympy_cache, solve_closed_form, solve_dls, solve_thesis, solve_thesis_sympy
from thesis_lib.arm.kinematics import Arm, Vec3, as_vec3

__all__ = ["case2_base_trajectory", "Case2Run", "run_case2", "ETA_ZETA_STEPS", "eta_zeta_study"]

def case2_base_trajectory(k_max: int = 70, amplitude: float = 0.5
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The base oscillation of Appendix B, Case II.

    For ``k = 0 … k_max``: ``yaw = A·sin(kπ/10)`` for 0 ≤ k ≤ 20, ``pitch = A·sin(kπ/10)``
    for 20 ≤ k ≤ 40, ``roll = A·sin(kπ/10)`` for 40 ≤ k ≤ 60, zero otherwise (the ranges
    overlap at k = 20, 40, 60, where sin(kπ/10) ≈ 1e-16, exactly as the MATLAB ``if``s do).

    Returns
    -------
    k, roll, pitch, yaw : numpy.ndarray
        Step index and base angles (rad, the package's order), each of length ``k_max + 1``.
    """
    if int(k_max) != k_max or k_max < 0:
        raise ValueError(f"k_max must be a non-negative integer, got {k_max!r}")
    k = np.arange(int(k_max) + 1)
    s = amplitude * np.sin(k * np.pi / 10)
    yaw = np.where(k <= 20, s, 0.0)
    pitch = np.where((k >= 20) & (k <= 40), s, 0.0)
    roll = np.where((k >= 40) & (k <= 60), s, 0.0)
    return k, roll, pitch, yaw


@dataclass
class Case2Run:
    """One pass of a solver over the Case II trajectory (arrays indexed by step k).

    Attributes
    ----------
    k : numpy.ndarray
        Step index.
    base : numpy.ndarray
        (N, 3) base attitude (roll, pitch, yaw), rad.
    theta : numpy.ndarray
        (N, 3) joint angles after the solve at each step.
    pointing : numpy.ndarray
        (N, 2) end-effector (yaw_e, pitch_e) by forward kinematics (``Arm.pointing``).
    error : numpy.ndarray
        (N,) ``‖x_d - x_e‖`` (yaw wrapped) by forward kinematics.
    mse : numpy.ndarray
        (N,) ``½eᵀe`` as the solver reported it.
    iterations : numpy.ndarray
        (N,) θ updates per step.
    seconds : numpy.ndarray
        (N,) wall-clock time of each solve (``time.perf_counter``).
    converged : numpy.ndarray
        (N,) bool.
    reasons : list of str or None
    method : str
    guard_skipped : numpy.ndarray
        (N,) updates per step where Appendix B's ``det == 0`` guard did not fire.
    """

    k: np.ndarray
    base: np.ndarray
    theta: np.ndarray
    pointing: np.ndarray
    error: np.ndarray
    mse: np.ndarray
    iterations: np.ndarray
    seconds: np.ndarray
    converged: np.ndarray
    reasons: list = field(default_factory=list)
    method: str = ""
    guard_skipped: np.ndarray | None = None


def run_case2(arm: Arm, solver: Callable[..., IKResult], target: Target = CASE_I_GOAL,
              theta0: Vec3 = (0.0, 0.0, 0.0), *, k_max: int = 70, n_steps: int | None = None,
              **solver_kwargs) -> Case2Run:
    """Run ``solver`` over the Case II base trajectory, restarting from the previous θ.

    Parameters
    ----------
    arm : Arm
    solver : callable
        ``solver(arm, target, base, theta0=..., **solver_kwargs) -> IKResult`` — any of
        :func:`solve_thesis`, :func:`solve_dls`, :func:`solve_closed_form`,
        :func:`solve_thesis_sympy`.
    target : (float, float)
        Goal (Appendix B: (π/6, -π/6)).
    theta0 : sequence of 3 float
        Joints at k = 0 (Appendix B: zeros).
    k_max : int
        Last step of the trajectory (Appendix B: 70).
    n_steps : int, optional
        Run only the first ``n_steps`` steps (the η/ζ study of §5.1.3 uses 60).
    **solver_kwargs
        Passed on (``eta=``, ``zeta=``, ``max_iter=`` …).

    Returns
    -------
    Case2Run
    """
    k, roll, pitch, yaw = case2_base_trajectory(k_max)
    if n_steps is not None:
        if int(n_steps) != n_steps or not 0 < n_steps <= len(k):
            raise ValueError(f"n_steps must be an integer in 1..{len(k)}, got {n_steps!r}")
        k, roll, pitch, yaw = k[:n_steps], roll[:n_steps], pitch[:n_steps], yaw[:n_steps]
    n = len(k)
    base = np.column_stack([roll, pitch, yaw])
    theta = np.empty((n, 3))
    pointing = np.empty((n, 2))
    error = np.empty(n)
    mse = np.empty(n)
    iters = np.empty(n, dtype=int)
    secs = np.empty(n)
    conv = np.empty(n, dtype=bool)
    skipped = np.zeros(n, dtype=int)
    reasons = []
    th = np.asarray(as_vec3(theta0, "theta0"), dtype=float)
    method = getattr(solver, "__name__", str(solver))
    for i in range(n):
        b = (float(base[i, 0]), float(base[i, 1]), float(base[i, 2]))
        t0 = time.perf_counter()
        res = solver(arm, target, b, theta0=th, **solver_kwargs)
        secs[i] = time.perf_counter() - t0
        th = res.theta
        theta[i] = th
        pointing[i] = arm.pointing(th, b)
        ey = wrap_angle_scalar(target[0] - pointing[i, 0])
        error[i] = math.hypot(ey, target[1] - pointing[i, 1])
        mse[i] = res.mse
        iters[i] = res.iterations
        conv[i] = res.converged
        skipped[i] = res.guard_skipped
        reasons.append(res.reason)
        method = res.method or method
    return Case2Run(k=k, base=base, theta=theta, pointing=pointing, error=error, mse=mse,
                    iterations=iters, seconds=secs, converged=conv, reasons=reasons,
                    method=method, guard_skipped=skipped)


ETA_ZETA_STEPS = 60
"""Steps of the Case II trajectory in the η/ζ study of §5.1.3 (Figures 25, 26: "60 iterações")."""


def eta_zeta_study(arm: Arm | None = None, eta: float = ETA, zeta: float = ZETA, *,
                   n_steps: int = ETA_ZETA_STEPS, sympy: bool = True) -> dict[str, Case2Run]:
    """The time/error study of §5.1.3: every method over the first ``n_steps`` of Case II.

    Each step of each run is timed with the wall clock (``Case2Run.seconds``). The thesis
    method runs twice, the way the thesis ran it (sympy ``subs`` of the pointing, the Jacobian
    and the four plot expressions at every iteration, :func:`solve_thesis_sympy`) and on
    floats (:func:`solve_thesis`), both with ``eta``/``zeta``; DLS and the closed form do not
    depend on η, ζ.

    Parameters
    ----------
    arm : Arm, optional
        Default ``Arm()``.
    eta, zeta : float
        Learning rate and EQM threshold (0.4 / 5e-4 for Figure 25, 0.85 / 8e-4 for Figure 26).
    n_steps : int
        Steps of the Case II trajectory (60 in the thesis).
    sympy : bool
        Include the sympy run (about 0.1–0.2 s per step here).

    Returns
    -------
    dict of str to Case2Run
        Keys ``"thesis, sympy subs (as ran)"`` (if ``sympy``), ``"thesis, floats"``,
        ``"DLS"``, ``"closed form"``.
    """
    arm = Arm() if arm is None else arm
    runs: dict[str, Case2Run] = {}
    if sympy:
        clear_sympy_cache()        # no head start from an earlier run over the same trajectory
        runs["thesis, sympy subs (as ran)"] = run_case2(arm, solve_thesis_sympy, n_steps=n_steps,
                                                        eta=eta, zeta=zeta)
    runs["thesis, floats"] = run_case2(arm, solve_thesis, n_steps=n_steps, eta=eta, zeta=zeta)
    runs["DLS"] = run_case2(arm, solve_dls, n_steps=n_steps)
    runs["closed form"] = run_case2(arm, solve_closed_form, n_steps=n_steps)
    return runs

