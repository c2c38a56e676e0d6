"""Notebook 03 (inverse kinematics): the η/ζ/target convergence widget and the exercises' checks.

Widget: learning rate η, stopping bound ζ (log slider), target (yaw_d, elevation) and a base
pitch → the thesis's gradient solve (Appendix B on floats, :func:`thesis_lib.arm.ik.solve_thesis`)
drawn as EQM per update against ζ, with the number of updates, and, on a level base, the
number the contraction ``EQM_k = (1 − η)^{2k} EQM_0`` predicts.
"""
from __future__ import annotations

import math

import numpy as np

from thesis_lib.arm import ik
from thesis_lib.arm.kinematics import Arm
from thesis_lib.classroom import core

__all__ = ["predicted_updates", "convergence", "show_convergence", "make_widget",
           "left_vs_right_pinv", "case2_runs", "study_steps", "eta_zeta_runs",
           "updates_ratio", "table6_ranking", "closed_form_vs_table6",
           "check_updates_eta085", "check_eta_for_three", "check_right_pinv_step"]

ARM = Arm()
"""The thesis's arm (Appendix B lengths, joints ±90°)."""


def predicted_updates(eta: float, zeta: float, target=ik.CASE_I_GOAL) -> int:
    """Updates the thesis loop needs from θ = 0 on a **level** base (exact, no solve).

    There the map θ → x_e is linear (Eq 2.21) and the pseudo-inverse step gives
    ``e_{k+1} = (1 − η) e_k``, so ``EQM_k = (1 − η)^{2k} EQM_0`` with ``EQM = mean(e²)``
    (Appendix B); the loop stops at the first k with ``EQM_k ≤ ζ``.
    """
    if not 0.0 < eta < 2.0:
        raise ValueError(f"eta must be in (0, 2) for the loop to converge, got {eta!r}")
    mse0 = 0.5 * (target[0] ** 2 + target[1] ** 2)
    if mse0 <= zeta:
        return 0
    if eta == 1.0:
        return 1
    return math.ceil(math.log(zeta / mse0) / math.log((1.0 - eta) ** 2) - 1e-12)


def convergence(eta: float, zeta: float, target=ik.CASE_I_GOAL, base=(0.0, 0.0, 0.0),
                arm: Arm = ARM) -> core.Readout:
    """One thesis solve from θ = 0, recorded: updates, EQM per evaluated pose, final θ.

    Parameters
    ----------
    eta, zeta : float
        Learning rate and EQM bound.
    target : (float, float)
        (yaw_d, pitch_d) in rad (ZYX pitch: negative = above the horizon).
    base : (float, float, float)
        Base attitude (roll, pitch, yaw), rad.
    """
    res = ik.solve_thesis(arm, target, base, eta=eta, zeta=zeta, record=True)
    errors = np.asarray(target) - res.pointing_history
    out = core.Readout(updates=res.iterations, converged=res.converged,
                       theta_deg=np.degrees(res.theta), error_rad=res.error,
                       eqm=np.mean(errors ** 2, axis=1))
    level = all(abs(b) < 1e-15 for b in base)
    out["predicted_updates"] = predicted_updates(eta, zeta, target) if level else None
    if not res.converged:
        out["note"] = res.reason
    return out


def show_convergence(eta: float = 0.4, log10_zeta: float = math.log10(ik.ZETA),
                     yaw_d_deg: float = 30.0, elevation_deg: float = 30.0,
                     base_pitch_deg: float = 0.0) -> core.Readout:
    """Widget view: EQM per update against ζ for one thesis solve; returns :func:`convergence`."""
    import matplotlib.pyplot as plt

    zeta = 10.0 ** log10_zeta
    target = (math.radians(yaw_d_deg), -math.radians(elevation_deg))
    out = convergence(eta, zeta, target, (0.0, math.radians(base_pitch_deg), 0.0))
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    ax.semilogy(np.arange(len(out["eqm"])), np.maximum(out["eqm"], 1e-300), "o-",
                label="EQM = mean(e²)")
    ax.axhline(zeta, color="tab:red", ls="--", label=f"ζ = {zeta:.1e}")
    ax.set(xlabel="evaluated pose (0 = start)", ylabel="EQM (rad²)",
           title=f"η = {eta:.2f}: {out['updates']} updates"
                 + (f" (level-base prediction {out['predicted_updates']})"
                    if out["predicted_updates"] is not None else ""))
    ax.legend(fontsize=8)
    core.close_figure(fig)
    return out


def make_widget():
    """``interact`` over η, log10 ζ, target yaw and elevation, and base pitch (degrees)."""
    from ipywidgets import FloatSlider

    return core.build_interact(
        show_convergence,
        eta=FloatSlider(value=0.4, min=0.05, max=1.9, step=0.05, description="η",
                        continuous_update=False),
        log10_zeta=FloatSlider(value=math.log10(ik.ZETA), min=-8.0, max=-1.0, step=0.1,
                               description="log10 ζ", continuous_update=False),
        yaw_d_deg=FloatSlider(value=30.0, min=-80.0, max=80.0, step=1.0,
                              description="yaw_d (°)", continuous_update=False),
        elevation_deg=FloatSlider(value=30.0, min=-60.0, max=80.0, step=1.0,
                                  description="elevation (°)", continuous_update=False),
        base_pitch_deg=FloatSlider(value=0.0, min=-30.0, max=30.0, step=1.0,
                                   description="base pitch (°)", continuous_update=False))


# ----------------------------------------------------------------------------- studies
def left_vs_right_pinv(theta=(0.3, 0.2, 0.1), base=(0.05, -0.2, 0.1),
                       arm: Arm = ARM) -> dict[str, float]:
    """Appendix B's guarded left inverse vs the damped right pseudo-inverse vs ``pinv``.

    Returns max-abs differences ``left_vs_right`` ((JᵀJ + δI)⁻¹Jᵀ vs Jᵀ(JJᵀ + δI)⁻¹, equal by
    the push-through identity) and ``left_vs_pinv`` (vs the Moore–Penrose ``pinv(J)``), and
    ``smallest_eig`` of JᵀJ.
    """
    J = arm.pointing_jacobian(theta, base)
    delta = ik.THESIS_DELTA
    left = np.linalg.inv(J.T @ J + delta * np.eye(3)) @ J.T
    right = J.T @ np.linalg.inv(J @ J.T + delta * np.eye(2))
    return {"left_vs_right": float(np.abs(left - right).max()),
            "left_vs_pinv": float(np.abs(left - np.linalg.pinv(J)).max()),
            "smallest_eig": float(np.linalg.eigvalsh(J.T @ J)[0])}


def case2_runs(arm: Arm = ARM) -> dict:
    """Case II (Appendix B's base oscillation) for the thesis solver, DLS and the closed form."""
    from thesis_lib.studies import case2

    return {"thesis": case2.run_case2(arm, ik.solve_thesis),
            "DLS": case2.run_case2(arm, ik.solve_dls),
            "closed form": case2.run_case2(arm, ik.solve_closed_form)}


def study_steps(full_run: bool) -> int:
    """Steps of the η/ζ study: the thesis's 60 in a full run, 10 by default (the sympy run
    costs ~0.3 s per step; the point — the symbolic evaluation's cost ratio — shows in 10)."""
    from thesis_lib.studies import case2

    return case2.ETA_ZETA_STEPS if full_run else 10


def eta_zeta_runs(n_steps: int, arm: Arm = ARM) -> dict[float, dict]:
    """The §5.1.3 study for (η, ζ) = (0.4, 5e-4) and (0.85, 8e-4) over ``n_steps`` steps."""
    from thesis_lib.studies import case2

    return {eta: case2.eta_zeta_study(arm, eta, zeta, n_steps=n_steps)
            for eta, zeta in ((ik.ETA, ik.ZETA), (ik.ETA_TUNED, ik.ZETA_TUNED))}


def updates_ratio(n_steps: int = 60, arm: Arm = ARM) -> tuple[int, int]:
    """θ updates of the float thesis solver over ``n_steps`` Case II steps: (η 0.4, η 0.85)."""
    from thesis_lib.studies import case2

    counts = []
    for eta, zeta in ((ik.ETA, ik.ZETA), (ik.ETA_TUNED, ik.ZETA_TUNED)):
        run = case2.run_case2(arm, ik.solve_thesis, n_steps=n_steps, eta=eta, zeta=zeta)
        counts.append(int(run.iterations.sum()))
    return counts[0], counts[1]


def table6_ranking() -> tuple[list, object, np.ndarray]:
    """Table 6's 384 readings ranked, the plain reading (as labelled, Pitch_e = −β), and its
    (Yaw_e, Pitch_e) per pose in degrees."""
    from thesis_lib.studies import table6

    tab = table6.load_table6()
    ranked = table6.table6_convention_search(tab)
    natural = table6.Table6Convention(pitch_sign=-1)
    return ranked, natural, table6.table6_pointing(tab, natural, ARM)


def closed_form_vs_table6(arm: Arm = ARM) -> list[dict]:
    """For each Table 6 pose: the closed-form IK (nearest to the recorded joints) for the goal
    elevation 60°, the recorded joints, and how much θ1 moves the pointing (|∂x_e/∂θ1|)."""
    from thesis_lib.studies import table6

    tab = table6.load_table6()
    natural = table6.Table6Convention(pitch_sign=-1)
    rows = []
    for i in range(len(tab["pose"])):
        recorded, base = natural.pose(tab, i)
        cf = ik.solve_closed_form(arm, (0.0, -math.radians(60.0)), base, theta0=recorded)
        rows.append({"pose": int(tab["pose"][i]), "closed_form_deg": np.degrees(cf.theta),
                     "table_deg": np.degrees(recorded), "converged": cf.converged,
                     "d_pointing_d_theta1": float(np.linalg.norm(
                         arm.pointing_jacobian(recorded, base)[:, 0]))})
    return rows


# ----------------------------------------------------------------------------- exercises
@core.check("On a level base EQM shrinks by (1 − η)² per update; EQM0 = mean((π/6)², (π/6)²).",
            "After k updates EQM_k = (1 − η)^(2k) · EQM0; the loop stops at the first k with "
            "EQM_k ≤ ζ.",
            "Solve (1 − η)^(2k) · EQM0 ≤ ζ for k with logarithms, and round up: updates come "
            "in whole numbers.")
def check_updates_eta085(answer) -> core.CheckResult:
    """Exercise 1: updates Case I needs with η = 0.85 (ζ = 5e-4), predicted before running."""
    want = ik.solve_thesis(ARM, ik.CASE_I_GOAL, eta=0.85, zeta=ik.ZETA).iterations
    try:
        if float(answer) != int(float(answer)):
            return core.not_yet(f"{answer!r}", "updates are whole: round up to the first k "
                                "that meets the rule")
    except (TypeError, ValueError, OverflowError):
        pass
    return core.check_number(answer, want, 0.0, "updates with η = 0.85",
                             f"EQM_k = 0.15^(2k)·{0.5 * 2 * (math.pi / 6) ** 2:.3f} falls "
                             f"under 5e-4 at k = {want}")


@core.check("Move the η slider (targets and ζ as in Case I) until the title says 3 updates.",
            "Below η = 1, a larger η means fewer updates.",
            "3 updates needs (1 − η)^6 · EQM0 ≤ ζ < (1 − η)^4 · EQM0.")
def check_eta_for_three(answer) -> core.CheckResult:
    """Exercise 2: an η for which Case I (ζ = 5e-4) converges in exactly 3 updates (any η of
    the interval is right: the solver is the judge)."""
    try:
        eta = float(answer)
    except (TypeError, ValueError):
        return core.not_yet(f"{answer!r}", "η must be a number")
    if not math.isfinite(eta):
        return core.not_yet(f"{answer!r}", "η must be a finite number")
    if not 0.0 < eta < 2.0:
        return core.not_yet(f"η = {eta:g}", "the loop only converges for 0 < η < 2")
    res = ik.solve_thesis(ARM, ik.CASE_I_GOAL, eta=eta, zeta=ik.ZETA)
    if res.converged and res.iterations == 3:
        return core.right(f"η = {eta:g} takes 3 updates (the level-base rule: "
                          f"{predicted_updates(eta, ik.ZETA)})")
    return core.not_yet(f"η = {eta:g}", f"it takes {res.iterations} updates")


@core.check("The right pseudo-inverse of a wide J is Jᵀ(JJᵀ)⁻¹; use np.linalg.solve or inv.",
            "J is 2×3, so JJᵀ is 2×2 and invertible; (JᵀJ) is 3×3 and singular.",
            "Δθ has three entries: η times Jᵀ times the 2-vector that solves (JJᵀ) y = e.")
def check_right_pinv_step(answer, n: int = 100, seed: int | None = None) -> core.CheckResult:
    """Exercise 3: ``step(J, e, eta)`` returning Δθ = η·J⁺e with the right pseudo-inverse.

    Checked on ``n`` fresh random Jacobians against numpy's SVD pseudo-inverse."""
    refused = core.student_function(answer, "your step")
    if refused is not None:
        return refused
    rng = np.random.default_rng(seed)
    for _ in range(n):
        J, e, eta = rng.normal(size=(2, 3)), rng.normal(size=2), float(rng.uniform(0.1, 1.0))
        verdict, got = core.call_written(answer, "your step", check_right_pinv_step.hint,
                                         J.copy(), e.copy(), eta)
        if verdict is not None:
            return verdict
        want = eta * np.linalg.pinv(J) @ e
        try:
            g = np.asarray(got, dtype=float).reshape(3)
        except (TypeError, ValueError):
            return core.not_yet("your step", f"it returned {got!r}, not three numbers")
        if not np.abs(g - want).max() < 1e-9:
            if np.allclose(g, want / eta, atol=1e-9):
                why = "η is missing"
            elif np.allclose(g, eta * J.T @ e, atol=1e-9) or np.allclose(g, J.T @ e, atol=1e-9):
                why = "that is Jᵀe: the (JJᵀ)⁻¹ is missing"
            elif np.allclose(g, -want, atol=1e-9):
                why = "the sign is wrong"
            else:
                why = "it is not η·J⁺e for a random 2×3 J"
            return core.not_yet("your step", why, hint="(JᵀJ)⁻¹Jᵀ does not exist for a 2×3 J")
    return core.right(f"your step equals η·pinv(J)·e on {n} random 2×3 Jacobians")
