"""Figures of §2.5.3 and §5.1 (inverse kinematics) and §5.4 (Table 6 poses).

* :func:`fig8` — orientation kinematics: current pointing x_a driven to the goal x_d.
* :func:`fig22`, :func:`fig23` — Case I: the arm before/after and the pointing per iteration.
* :func:`fig24` — Case II: the 3×3 grid of Appendix B (base yaw/pitch/roll, joints 1–3,
  effector yaw/pitch) against the step k.
* :func:`fig25`, :func:`fig26` — wall-clock time and error per step of the η/ζ study.
* :func:`fig38` — the four static poses of Table 6 rendered from the model, with the
  effector yaw/pitch computed by forward kinematics (Figure 37 is a photo; this is the model).

Each function takes precomputed results (so a notebook does not recompute) or computes
them through :mod:`thesis_lib.arm.ik` when given none, saves ``figures/figNN.png/.svg`` and
returns the Figure.
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import matplotlib.pyplot as plt
from matplotlib.figure import Figure
import numpy as np

from thesis_lib.arm import ik
from thesis_lib.studies import case2, table6
from thesis_lib.arm.kinematics import Arm, pointing_vector
from thesis_lib.figures._common import save
from thesis_lib.figures.kinematics_figs import axes3d, draw_arm, equal_limits

__all__ = ["fig8", "fig22", "fig23", "fig24", "fig25", "fig26", "fig38"]


def fig8(result: ik.IKResult | None = None, arm: Arm | None = None,
         target: ik.Target = ik.CASE_I_GOAL, base: Sequence[float] = (0.0, 0.0, 0.0),
         theta_a: Sequence[float] = (0.0, 0.0, 0.0), eta: float = ik.ETA,
         zeta: float = ik.ZETA) -> Figure:
    """Figure 8 — orientation kinematics of the RRR arm: x_a is driven to x_d (Eq 2.22).

    Left: the arm at ``theta_a`` with its pointing x_a, the goal direction x_d and the path of
    the x axis over the gradient-descent iterations (unit sphere of directions at the tip).
    Right: the same iterations in the (α, β) plane, with the error vector e of Eq 2.22.

    Parameters
    ----------
    result : IKResult, optional
        A recorded solve (``record=True``) from ``theta_a``; computed with
        :func:`thesis_lib.arm.ik.solve_thesis` (``eta``, ``zeta``) when omitted.
    eta, zeta : float
        The solve's learning rate and EQM threshold (title and the ζ circle).
    """
    arm = Arm() if arm is None else arm
    if result is None or result.pointing_history is None:
        result = ik.solve_thesis(arm, target, base, theta_a, eta, zeta, record=True)
    ph = result.pointing_history
    fig = plt.figure(figsize=(10, 4.6))
    ax = axes3d(fig, 121, title="x_a → x_d on the sphere of directions")
    pts = draw_arm(ax, arm, theta_a, base, frames=False, labels=False, alpha=0.6)
    tip = arm.frames(theta_a, base)[-1][:3, 3]
    R = 0.6 * (arm.L2 + arm.L3)
    u = np.linspace(0, 2 * np.pi, 37)
    for el in np.radians([-60, -30, 0, 30, 60]):
        ax.plot(tip[0] + R * np.cos(u) * np.cos(el), tip[1] + R * np.sin(u) * np.cos(el),
                tip[2] + R * np.sin(el) * np.ones_like(u), color="0.85", lw=0.6)
    for az in np.radians(np.arange(0, 360, 45)):
        v = np.linspace(-np.pi / 2, np.pi / 2, 19)
        ax.plot(tip[0] + R * np.cos(az) * np.cos(v), tip[1] + R * np.sin(az) * np.cos(v),
                tip[2] + R * np.sin(v), color="0.85", lw=0.6)
    path = np.array([tip + R * pointing_vector(y, p) for y, p in ph])
    xa, xd = pointing_vector(*ph[0]), pointing_vector(*target)
    ax.quiver(*tip, *(R * xa), color="tab:blue", lw=2, arrow_length_ratio=0.08)
    ax.quiver(*tip, *(R * xd), color="tab:red", lw=2, arrow_length_ratio=0.08)
    ax.plot(*path.T, "o-", color="tab:purple", ms=3, lw=1)
    ax.text(*(tip + 1.08 * R * xa), "$x_a$", color="tab:blue")
    ax.text(*(tip + 1.08 * R * xd), "$x_d$", color="tab:red")
    equal_limits(ax, np.vstack([pts, tip + R * np.eye(3), tip - R * np.eye(3)]))
    ax.view_init(elev=22, azim=-60)

    ax2 = fig.add_subplot(122)
    ax2.plot(ph[:, 0], ph[:, 1], "o-", color="tab:purple", ms=4, label="iterates $x_e$")
    ax2.plot(*ph[0], "s", color="tab:blue", ms=8, label="$x_a$ (start)")
    ax2.plot(*target, "*", color="tab:red", ms=14, label="$x_d$ (goal)")
    ax2.annotate("", xy=target, xytext=ph[0],
                 arrowprops=dict(arrowstyle="->", color="0.4", lw=1.2, ls="--"))
    mid = (np.asarray(target) + ph[0]) / 2
    ax2.text(mid[0], mid[1], "  e = [α_d − α_a, β_d − β_a]  (Eq 2.22)", fontsize=8, color="0.3")
    circ = plt.Circle(target, math.sqrt(2 * zeta), fill=False, color="tab:red", ls=":",
                      label=r"$\frac{1}{2}e^Te = \zeta$")
    ax2.add_patch(circ)
    ax2.set_xlabel("α = yaw$_e$ (rad)")
    ax2.set_ylabel("β = pitch$_e$ (rad)")
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.legend(loc="best", fontsize=8)
    ax2.set_title(f"{result.iterations} updates, η = {eta:g}, ζ = {zeta:g}", fontsize=10)
    fig.subplots_adjust(wspace=0.35)
    fig.suptitle("Figure 8 — orientation kinematics of the RRR arm (§2.5.3)")
    save(fig, "fig8")
    return fig


def fig22(result: ik.IKResult | None = None, arm: Arm | None = None) -> Figure:
    """Figure 22 — Case I simulation (§5.1.1): the arm from θ = 0 to the solution.

    Left: the arm at the start (faded) and at the end, pointing ray and goal direction.
    Right: θ1, θ2, θ3 against the iteration, with the values the thesis reports.

    Parameters
    ----------
    result : IKResult, optional
        ``solve_thesis(..., record=True)`` of Case I; computed when omitted.
    """
    arm = Arm() if arm is None else arm
    if result is None or result.history is None:
        result = ik.solve_thesis(arm, ik.CASE_I_GOAL, record=True)
    H = result.history
    fig = plt.figure(figsize=(10, 4.4))
    ax = axes3d(fig, 121, title="start (faded) and final pose")
    p0 = draw_arm(ax, arm, H[0], frames=False, labels=False, alpha=0.3)
    p1 = draw_arm(ax, arm, H[-1], frames=True, labels=False, pointer=0.6 * arm.L2)
    tip = arm.frames(H[-1])[-1][:3, 3]
    d = 0.6 * arm.L2 * pointing_vector(*ik.CASE_I_GOAL)
    ax.plot(*zip(tip, tip + d), color="tab:red", lw=1.2, ls=":")
    equal_limits(ax, np.vstack([p0, p1, (tip + d)[None]]))
    ax.view_init(elev=20, azim=-50)
    ax2 = fig.add_subplot(122)
    k = np.arange(len(H))
    for j, c in enumerate(("tab:blue", "tab:orange", "tab:green")):
        ax2.plot(k, H[:, j], "o-", color=c, ms=4, label=f"θ{j + 1}")
    for v, lab in ((0.5, "thesis θ1 ≈ 0.5"), (0.25, "thesis θ2 = θ3 ≈ 0.25")):
        ax2.axhline(v, color="0.5", ls=":", lw=1)
        ax2.text(k[-1], v, lab, fontsize=8, va="bottom", ha="right", color="0.4")
    ax2.set_xlabel("iteration (θ updates)")
    ax2.set_ylabel("rad")
    ax2.legend(fontsize=8)
    ax2.set_title(f"θ = ({H[-1, 0]:.3f}, {H[-1, 1]:.3f}, {H[-1, 2]:.3f}) rad after "
                  f"{result.iterations} updates", fontsize=10)
    fig.subplots_adjust(wspace=0.35)
    fig.suptitle("Figure 22 — Case I: level base, θ0 = 0, goal (π/6, −π/6)")
    save(fig, "fig22")
    return fig


def fig23(result: ik.IKResult | None = None, arm: Arm | None = None) -> Figure:
    """Figure 23 — evolution of the end-effector pointing in Case I (§5.1.1).

    Left: yaw_e and pitch_e at each evaluated pose (start included: 8 points for 7 updates).
    Right: the EQM = ½eᵀe against the stopping threshold ζ (log scale).
    """
    arm = Arm() if arm is None else arm
    if result is None or result.pointing_history is None:
        result = ik.solve_thesis(arm, ik.CASE_I_GOAL, record=True)
    P = result.pointing_history
    k = np.arange(len(P))
    goal = np.asarray(ik.CASE_I_GOAL)
    E = goal - P
    mse = 0.5 * (E ** 2).sum(axis=1)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    a1.plot(k, P[:, 0], "o-", label="yaw$_e$ (α)")
    a1.plot(k, P[:, 1], "s-", label="pitch$_e$ (β)")
    a1.axhline(goal[0], color="tab:blue", ls=":", lw=1)
    a1.axhline(goal[1], color="tab:orange", ls=":", lw=1)
    a1.set_xlabel("evaluated pose (0 = start)")
    a1.set_ylabel("rad")
    a1.legend(fontsize=8)
    a1.set_title(f"{len(P)} poses = {result.iterations} updates + start", fontsize=10)
    a2.semilogy(k, mse, "o-", color="tab:purple", label=r"EQM = $\frac{1}{2}e^Te$")
    a2.axhline(ik.ZETA, color="tab:red", ls="--", label=f"ζ = {ik.ZETA:g}")
    a2.set_xlabel("evaluated pose")
    a2.set_ylabel("rad²")
    a2.legend(fontsize=8)
    fig.suptitle("Figure 23 — end-effector pointing during Case I")
    save(fig, "fig23")
    return fig


def fig24(run: case2.Case2Run | None = None, others: Mapping[str, case2.Case2Run] | None = None,
          arm: Arm | None = None) -> Figure:
    """Figure 24 — Case II (§5.1.2): base oscillation and the IK response, x = step k, y = rad.

    Panels in Appendix B's ``subplot(3,3,·)`` positions: 1 yaw base, 2 pitch base, 3 roll
    base, 4–6 joints 1–3, 7 effector yaw, 9 effector pitch. Position 8 (empty in the MATLAB)
    shows the θ updates per step. ``others`` are overlaid dashed (e.g. DLS).
    """
    arm = Arm() if arm is None else arm
    if run is None:
        run = case2.run_case2(arm, ik.solve_thesis)
    others = dict(others or {})
    fig, axs = plt.subplots(3, 3, figsize=(11, 8), sharex=True)
    k = run.k
    panels = [(axs[0, 0], run.base[:, 2], "yaw base"), (axs[0, 1], run.base[:, 1], "pitch base"),
              (axs[0, 2], run.base[:, 0], "roll base"), (axs[1, 0], run.theta[:, 0], "joint 1"),
              (axs[1, 1], run.theta[:, 1], "joint 2"), (axs[1, 2], run.theta[:, 2], "joint 3"),
              (axs[2, 0], run.pointing[:, 0], "yaw effector"),
              (axs[2, 2], run.pointing[:, 1], "pitch effector")]
    for ax, y, title in panels:
        ax.plot(k, y, color="tab:blue", lw=1.3, label="thesis (Appendix B)")
        ax.set_title(title, fontsize=10)
    for lab, other, style in zip(others, others.values(), ("--", ":", "-.")):
        ys = [other.base[:, 2], other.base[:, 1], other.base[:, 0], other.theta[:, 0],
              other.theta[:, 1], other.theta[:, 2], other.pointing[:, 0], other.pointing[:, 1]]
        for (ax, _, _), y in zip(panels, ys):
            ax.plot(other.k, y, style, color="tab:orange", lw=1.1, label=lab)
    axs[2, 0].axhline(ik.CASE_I_GOAL[0], color="tab:red", lw=0.8, ls=":")
    axs[2, 2].axhline(ik.CASE_I_GOAL[1], color="tab:red", lw=0.8, ls=":")
    axs[2, 1].bar(k, run.iterations, color="0.6", width=0.8)
    axs[2, 1].set_title("θ updates per step (added)", fontsize=10)
    for ax in axs[2]:
        ax.set_xlabel("step k")
    axs[1, 0].set_ylabel("rad")
    axs[0, 0].legend(fontsize=7, loc="lower left")
    fig.suptitle("Figure 24 — Case II: base oscillation (Appendix B), "
                 f"max pointing error {run.error.max():.4f} rad")
    fig.tight_layout()
    save(fig, "fig24")
    return fig


def _time_error(name: str, runs: Mapping[str, case2.Case2Run], eta: float,
                zeta: float) -> Figure:
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    markers = ("o", "s", "^", "d", "v")
    for (lab, run), m in zip(runs.items(), markers):
        a1.semilogy(run.k, run.seconds, marker=m, ms=3, lw=1,
                    label=f"{lab}: median {np.median(run.seconds) * 1e3:.3g} ms, "
                          f"max {run.seconds.max() * 1e3:.3g} ms")
        a2.semilogy(run.k, np.maximum(run.error, 1e-17), marker=m, ms=3, lw=1, label=lab)
    a1.axhline(1.0, color="tab:red", ls="--", lw=1)
    a1.text(0, 1.0, " 1 s (thesis: 'passes one second at times')", fontsize=8, va="bottom",
            color="tab:red")
    a1.set_ylabel("wall-clock time per step (s)")
    a1.legend(fontsize=7, loc="center right")
    a2.axhline(math.sqrt(2 * zeta), color="tab:red", ls="--", lw=1,
               label=r"$\|e\| = \sqrt{2\zeta}$")
    a2.set_ylabel("pointing error ‖e‖ after the step (rad)")
    a2.set_xlabel("step k (Case II trajectory)")
    a2.legend(fontsize=7, loc="center right")
    fig.suptitle(f"{name.replace('fig', 'Figure ')} — time and error per step, "
                 f"η = {eta:g}, ζ = {zeta:g}, {len(next(iter(runs.values())).k)} steps")
    fig.tight_layout()
    save(fig, name)
    return fig


def fig25(runs: Mapping[str, case2.Case2Run] | None = None) -> Figure:
    """Figure 25 — time and error per step for η = 0.4, ζ = 5e-4 (§5.1.3), 60 steps.

    ``runs`` maps a label to a :class:`thesis_lib.studies.case2.Case2Run` (wall-clock ``seconds``), as
    :func:`thesis_lib.studies.case2.eta_zeta_study` returns; computed when omitted (the sympy run takes
    ~10 s).
    """
    runs = case2.eta_zeta_study(eta=ik.ETA, zeta=ik.ZETA) if runs is None else runs
    return _time_error("fig25", runs, ik.ETA, ik.ZETA)


def fig26(runs: Mapping[str, case2.Case2Run] | None = None) -> Figure:
    """Figure 26 — time and error per step for η = 0.85, ζ = 8e-4 (§5.1.3), 60 steps."""
    runs = case2.eta_zeta_study(eta=ik.ETA_TUNED, zeta=ik.ZETA_TUNED) if runs is None else runs
    return _time_error("fig26", runs, ik.ETA_TUNED, ik.ZETA_TUNED)


def fig38(table: dict[str, np.ndarray] | None = None,
          convention: table6.Table6Convention | None = None, arm: Arm | None = None) -> Figure:
    """Figure 38 — the four static poses of Table 6, rendered from the model (§5.4).

    Each panel draws the base plate at the measured attitude, the arm at the commanded joints
    and the pointing ray, annotated with Yaw_e and Pitch_e from forward kinematics under
    ``convention`` (default: columns as labelled, Pitch_e = −β, i.e. elevation). The thesis's
    Figure 37 is a photo of the prototype; this is the model instead.
    """
    arm = Arm() if arm is None else arm
    tab = table6.load_table6() if table is None else table
    conv = table6.Table6Convention(pitch_sign=-1) if convention is None else convention
    pe = table6.table6_pointing(tab, conv, arm)
    fig = plt.figure(figsize=(10, 9))
    for i in range(len(tab["pose"])):
        ax = axes3d(fig, 221 + i)
        th, base = conv.pose(tab, i)
        pts = draw_arm(ax, arm, th, base, frames=False, labels=False, pointer=0.8 * arm.L2)
        tip = arm.frames(th, base)[-1][:3, 3]
        goal = tip + 0.8 * arm.L2 * pointing_vector(0.0, -math.radians(60.0))
        ax.plot(*zip(tip, goal), color="tab:red", ls=":", lw=1.2)
        equal_limits(ax, np.vstack([pts, goal[None]]))
        ax.view_init(elev=18, azim=-70)
        ax.set_title(f"pose {tab['pose'][i]}: roll {tab['roll_b'][i]}°, pitch {tab['pitch_b'][i]}°, "
                     f"yaw {tab['yaw_b'][i]}°\nθ = ({tab['theta1'][i]:g}, {tab['theta2'][i]:g}, "
                     f"{tab['theta3'][i]:g})°  →  Yaw$_e$ = {pe[i, 0]:.2f}°, "
                     f"Pitch$_e$ = {pe[i, 1]:.2f}°", fontsize=9)
    fig.suptitle("Figure 38 — Table 6 poses from the model (goal Pitch$_e$ = 60°, Yaw$_e$ = 0°; "
                 "purple dashed: pointing, red dotted: goal)")
    save(fig, "fig38")
    return fig
