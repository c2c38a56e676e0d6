"""Figures of §2.2–2.4 and §4.1: frames, the ZYX composition and the RRR kinematic chain.

The thesis figures are drawings (no data); here they are rendered from the library's
transforms, so every frame drawn is an actual :mod:`thesis_lib.core.rotations` /
:mod:`thesis_lib.arm.kinematics` result. World frame (§4): z up, x north, y west.

Also public for other figure modules (not thesis figures, so not in ``__all__``):
:func:`draw_frame`, :func:`draw_arm`, :func:`axes3d`, :func:`equal_limits`.
"""
from __future__ import annotations

import math
from typing import Sequence

import matplotlib.pyplot as plt
from matplotlib.figure import Figure
import numpy as np

from thesis_lib.arm.kinematics import Arm
from thesis_lib.core.rotations import euler_zyx_to_matrix, homogeneous, rot_x, rot_y, rot_z
from thesis_lib.figures._common import save

__all__ = ["fig3", "fig4", "fig5", "fig7", "fig14"]

AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")
"""x, y, z axis colours (RGB convention)."""


def axes3d(fig, pos=111, *, title: str | None = None, world_labels: bool = True):
    """A 3-D axes with equal aspect and the world-frame axis labels of §4."""
    ax = fig.add_subplot(pos, projection="3d")
    if world_labels:
        ax.set_xlabel("x (north)")
        ax.set_ylabel("y (west)")
        ax.set_zlabel("z (up)")
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def equal_limits(ax, pts: np.ndarray, pad: float = 0.1) -> None:
    """Cubic axis limits around ``pts`` (N×3) with a relative ``pad``, equal aspect."""
    pts = np.asarray(pts, dtype=float).reshape(-1, 3)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c, r = (lo + hi) / 2, max((hi - lo).max() / 2, 1e-9) * (1 + pad)
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_box_aspect((1, 1, 1))


def draw_frame(ax, T, length: float = 1.0, label: str | None = None, *,
               alpha: float = 1.0, lw: float = 2.0, axis_labels: bool = True,
               subscript: str = "", primes: int = 0) -> np.ndarray:
    """Draw the x, y, z axes of the pose ``T`` (4x4) as coloured segments; return 4 points.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    T : array_like
        4x4 homogeneous transform (or 3x3 rotation, drawn at the origin).
    length : float
        Axis length in plot units.
    label : str, optional
        Text at the origin (e.g. ``"{0}"``).
    subscript : str
        Subscript of the axis labels (``x_1``...).
    primes : int
        Number of primes on the axis labels (``x''`` after two rotations, Figure 4).
    """
    T = np.asarray(T, dtype=float)
    if T.shape == (3, 3):
        T = homogeneous(T)
    o = T[:3, 3]
    pts = [o]
    for k, (col, name) in enumerate(zip(AXIS_COLORS, "xyz")):
        tip = o + length * T[:3, k]
        ax.plot(*zip(o, tip), color=col, lw=lw, alpha=alpha)
        if axis_labels:
            text = name + "'" * primes + (f"_{{{subscript}}}" if subscript else "")
            ax.text(*(o + 1.12 * length * T[:3, k]), f"${text}$", color=col, alpha=alpha,
                    fontsize=8)
        pts.append(tip)
    if label:
        ax.text(*o, label, fontsize=9)
    return np.array(pts)


def draw_arm(ax, arm: Arm, theta, base=(0.0, 0.0, 0.0), *, frame_len: float | None = None,
             frames: bool = True, plate: bool = True, color: str = "0.25",
             labels: bool = True, pointer: float = 0.0, alpha: float = 1.0) -> np.ndarray:
    """Draw the RRR arm (links, DH frames, base plate); return every point drawn (for limits).

    Parameters
    ----------
    arm : Arm
    theta, base : sequence of 3 float
        Joint angles and base attitude (roll, pitch, yaw), rad.
    frame_len : float, optional
        Length of the frame axes (default a quarter of L2).
    pointer : float
        If > 0, draw the end-effector x axis extended by this length (the pointing ray).
    """
    Ts = arm.frames(theta, base)
    P = np.array([T[:3, 3] for T in Ts])
    L = frame_len if frame_len is not None else 0.25 * max(arm.L2, 1e-9)
    pts = [P]
    if plate:
        Rb = Ts[0][:3, :3]
        s = 0.45 * (arm.L2 + arm.L3) / 2
        corners = np.array([Rb @ [x, y, 0.0] for x, y in ((-s, -s), (s, -s), (s, s),
                                                          (-s, s), (-s, -s))])
        ax.plot(*corners.T, color="tan", lw=1.5, alpha=alpha)
        ax.add_collection3d(_poly(corners[:4], alpha * 0.25))
        pts.append(corners)
    ax.plot(*P.T, color=color, lw=4, solid_capstyle="round", alpha=alpha)
    ax.scatter(*P[:3].T, color="k", s=18, alpha=alpha, depthshade=False)
    if frames:
        for i, T in enumerate(Ts):
            pts.append(draw_frame(ax, T, L, f" {{{i}}}" if labels else None, alpha=alpha,
                                  lw=1.4, axis_labels=labels, subscript=str(i)))
    if pointer > 0:
        tip = P[-1] + pointer * Ts[-1][:3, 0]
        ax.plot(*zip(P[-1], tip), ls="--", color="tab:purple", lw=1.2, alpha=alpha)
        pts.append(tip[None, :])
    return np.vstack(pts)


def _poly(corners: np.ndarray, alpha: float):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    return Poly3DCollection([corners], facecolor="tan", alpha=alpha, edgecolor="none")


# ------------------------------------------------------------------------------- figures
def fig3(R: np.ndarray | None = None,
         p: Sequence[float] = (2.0, 1.5, 1.0)) -> Figure:
    """Figure 3 — a homogeneous transform (Eq 2.1): frame {1} is frame {0} rotated by R and
    moved by p.

    The thesis drew a generic frame moved and turned with respect to another; here the
    default is ``R = R_zyx(40°, -25°, 20°)``, ``p = (2, 1.5, 1)``. The columns of R are the
    axes of {1} in {0}, the fourth column of T is p (§2.2).
    """
    R = euler_zyx_to_matrix(roll=math.radians(20), pitch=math.radians(-25), yaw=math.radians(40)) \
        if R is None else np.asarray(R, dtype=float)
    T = homogeneous(R, p)
    fig = plt.figure(figsize=(5.5, 5.0))
    ax = axes3d(fig, title="Fig. 3 — homogeneous transform $^0_1T = [R\\;p;\\,0\\;1]$",
                world_labels=False)
    pts = [draw_frame(ax, np.eye(4), 1.0, " {0}", subscript="0"),
           draw_frame(ax, T, 1.0, " {1}", subscript="1")]
    ax.quiver(0, 0, 0, *T[:3, 3], color="k", lw=1.2, arrow_length_ratio=0.08)
    ax.text(*(0.5 * T[:3, 3]), "  $\\mathbf{p}$", fontsize=10)
    equal_limits(ax, np.vstack(pts + [np.zeros((1, 3))]))
    save(fig, "fig3")
    return fig


def fig4(*, roll: float = math.radians(35), pitch: float = math.radians(30),
         yaw: float = math.radians(40)) -> Figure:
    """Figure 4 — Euler ZYX composition (Eq 2.6): the frame after Rz(α), then Ry(β) about the
    new y, then Rx(γ) about the newest x (intrinsic rotations; §2.3.1).

    Four panels: start, after Rz, after Rz·Ry, after Rz·Ry·Rx; the previous frame is drawn
    faded, and the last panel checks the product against ``euler_zyx_to_matrix``.
    """
    steps = [("start: $I$", np.eye(3)),
             (f"$R_z(\\alpha={math.degrees(yaw):.0f}°)$", rot_z(yaw)),
             (f"$\\cdot R_y(\\beta={math.degrees(pitch):.0f}°)$", rot_z(yaw) @ rot_y(pitch)),
             (f"$\\cdot R_x(\\gamma={math.degrees(roll):.0f}°)$",
              rot_z(yaw) @ rot_y(pitch) @ rot_x(roll))]
    assert np.allclose(steps[-1][1], euler_zyx_to_matrix(roll=roll, pitch=pitch, yaw=yaw))
    fig = plt.figure(figsize=(12, 3.6))
    prev = np.eye(3)
    for k, (title, R) in enumerate(steps):
        ax = axes3d(fig, 141 + k, title=title, world_labels=False)
        draw_frame(ax, np.eye(3), 1.0, None, alpha=0.15, axis_labels=False, lw=1)
        if k:
            draw_frame(ax, prev, 1.0, None, alpha=0.35, axis_labels=False, lw=1.2)
        draw_frame(ax, R, 1.0, None, primes=k)
        equal_limits(ax, np.array([[-1, -1, -1], [1, 1, 1]]), pad=0.0)
        ax.view_init(elev=22, azim=35)
        prev = R
    fig.suptitle("Fig. 4 — Euler ZYX: $R_{zyx} = R_z(\\alpha)R_y(\\beta)R_x(\\gamma)$ "
                 "(intrinsic yaw, pitch, roll)", fontsize=11)
    save(fig, "fig4")
    return fig


def fig5(theta: Sequence[float] = (math.radians(35), math.radians(40), math.radians(-50)),
         arm: Arm | None = None) -> Figure:
    """Figure 5 — the open kinematic chain of Eq 2.8, ``⁰ₙT = ⁰₁T ¹₂T … ⁿ⁻¹ₙT``.

    The thesis drew a generic chain of frames; here it is the RRR arm of Table 1 at
    ``theta`` (default 35°, 40°, -50°): each link transform ``A_i`` maps frame {i-1} to {i}
    (solid arrows) and their product ⁰₃T maps {0} straight to {3} (dashed).
    """
    arm = arm or Arm()
    Ts = arm.frames(theta)
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = axes3d(fig, title="Fig. 5 — chain of transforms (Eq 2.8)")
    pts = draw_arm(ax, arm, theta, plate=False, color="0.7")
    for i in range(1, 4):
        a, b = Ts[i - 1][:3, 3], Ts[i][:3, 3]
        mid = (a + b) / 2
        ax.text(*mid, f"  $A_{i}={{}}^{{{i-1}}}_{{{i}}}T$", fontsize=9, color="tab:brown")
    o, e = Ts[0][:3, 3], Ts[-1][:3, 3]
    ax.plot(*zip(o, e), ls="--", color="tab:purple", lw=1.2)
    ax.text(*((o + e) / 2), "$^0_3T = A_1A_2A_3$", color="tab:purple", fontsize=9)
    equal_limits(ax, pts)
    ax.view_init(elev=20, azim=-60)
    save(fig, "fig5")
    return fig


def fig7(arm: Arm | None = None, base: Sequence[float] = (math.radians(15),
                                                         math.radians(-20),
                                                         math.radians(30))) -> Figure:
    """Figure 7 — DH frames of the anthropomorphic RRR arm at θ = 0 (Table 1).

    Left: on a level base (the thesis's drawing): z0 up, frame {1} at height L1 turned by
    α1 = π/2 about x, {2} and {3} at L2 and L3 along x. Right: the same θ = 0 on a base
    rotated by ``base`` (roll, pitch, yaw) — the first factor of Eq 4.1.
    """
    arm = arm or Arm()
    fig = plt.figure(figsize=(11, 5))
    for k, (b, title) in enumerate((((0, 0, 0), "level base"),
                                    (base, "base yaw/pitch/roll = "
                                     + ", ".join(f"{math.degrees(v):.0f}°" for v in base[::-1])))):
        ax = axes3d(fig, 121 + k, title=f"Fig. 7 — RRR frames at θ = 0, {title}")
        pts = draw_arm(ax, arm, (0, 0, 0), b, frame_len=3.0)
        draw_frame(ax, np.eye(4), 5.0, None, alpha=0.25, axis_labels=False, lw=1)
        equal_limits(ax, pts)
        ax.view_init(elev=18, azim=-65)
    save(fig, "fig7")
    return fig


def fig14(theta: Sequence[float] = (math.radians(20), math.radians(35), math.radians(25)),
          base: Sequence[float] = (math.radians(10), math.radians(-15), math.radians(25)),
          arm: Arm | None = None) -> Figure:
    """Figure 14 — the kinematic chain of the proposed manipulator (§4.1, Eq 4.1).

    The thesis showed a virtual rendering of how ``T_final = [R_zyx 0; 0 1]·A1·A2·A3`` is
    composed. Here: the world frame {W} (z up, x north, y west), the base frame {0} turned by
    R_zyx of ``base`` (roll, pitch, yaw), the DH frames {1}–{3} with the Appendix B link lengths
    (L1 = 3.567, L2 = 10.99, L3 = 4.5 cm), and the pointing ray along x3.
    """
    arm = arm or Arm()
    fig = plt.figure(figsize=(7, 6))
    ax = axes3d(fig, title="Fig. 14 — $T_{final} = [R_{zyx}\\;0;0\\;1]\\,A_1A_2A_3$ (Eq 4.1)")
    pts = draw_arm(ax, arm, theta, base, frame_len=3.0, pointer=6.0)
    pts = np.vstack([pts, draw_frame(ax, np.eye(4), 4.0, " {W}", alpha=0.35, subscript="W")])
    P = arm.joint_positions(theta, base)
    for i, nm in ((0, "$L_1$"), (1, "$L_2$"), (2, "$L_3$")):
        ax.text(*((P[i] + P[i + 1]) / 2), "  " + nm, fontsize=9)
    ye, pe = arm.pointing(theta, base)
    fig.text(0.02, 0.02, f"θ = {', '.join(f'{math.degrees(v):.0f}°' for v in theta)}; "
             f"base yaw/pitch/roll = {', '.join(f'{math.degrees(v):.0f}°' for v in base[::-1])}\n"
             f"pointing yaw_e = {math.degrees(ye):.1f}°, pitch_e = {math.degrees(pe):.1f}° "
             "(ZYX pitch < 0 = above the horizon)", fontsize=8)
    equal_limits(ax, pts)
    ax.view_init(elev=20, azim=-60)
    save(fig, "fig14")
    return fig
