"""Figures 1, 2, 6, 9 and 10: the thesis's explanatory drawings, drawn from the model.

* Figure 1 — the horizontal–topocentric frame, from the pointing geometry
  (:mod:`thesis_lib.core.topocentric`, :func:`thesis_lib.arm.kinematics.pointing_vector`).
* Figure 2 — the manipulator and its construction (base, joints, links, end-effector), the
  RRR arm of Table 1 drawn by forward kinematics.
* Figure 6 — a Denavit–Hartenberg step, from an actual frame assignment
  (:func:`thesis_lib.arm.dh.assign`): the four intermediate frames are the partial products of
  Eq 2.9.
* Figure 9 — the accelerometer principle (proof mass on springs), from
  :func:`thesis_lib.sensors.mems.accelerometer_response`.
* Figure 10 — the vibratory MEMS gyroscope, from :func:`thesis_lib.sensors.mems.vibratory_gyro`.

Each function takes the computed object (defaults: the library's computation with the
documented parameters), draws, saves ``figures/figNN.png`` + ``.svg`` and returns the Figure.
"""
from __future__ import annotations

import math
from typing import Sequence

import matplotlib.pyplot as plt
from matplotlib.figure import Figure
import numpy as np

from thesis_lib.arm import dh
from thesis_lib.sensors import mems as sensing
from thesis_lib.core import topocentric
from thesis_lib.arm.kinematics import Arm, pointing_vector
from thesis_lib.core.rotations import euler_zyx_to_matrix
from thesis_lib.figures._common import save
from thesis_lib.figures.kinematics_figs import AXIS_COLORS, axes3d, draw_arm, draw_frame, equal_limits

__all__ = ["fig1", "fig2", "fig6", "fig9", "fig10"]


def _arc3(ax, center, u, v, a0, a1, r, **kw):
    s = np.linspace(a0, a1, 40)
    pts = np.array([center + r * (math.cos(t) * u + math.sin(t) * v) for t in s])
    ax.plot(*pts.T, **kw)
    return pts


# ------------------------------------------------------------------------------- Figure 1
def fig1(azimuth: float = math.radians(315.0), elevation: float = math.radians(50.0)
         ) -> Figure:
    """Figure 1 — the horizontal–topocentric coordinate system (look angles A_z, E_l).

    The station's horizon plane with north, west, south, east; the zenith; the direction to
    the satellite at ``azimuth`` (from north, clockwise towards east) and ``elevation``
    (rad). The direction is drawn as the arm's pointing vector with ZYX
    ``(yaw, pitch) = (−A_z, −E_l)`` (:func:`thesis_lib.core.topocentric.pointing_from_look`), which
    is the world frame of §4 (x north, y west, z up).
    """
    yaw, pitch = topocentric.pointing_from_look(azimuth, elevation)
    d = pointing_vector(yaw, pitch)
    fig = plt.figure(figsize=(7.5, 6.2))
    ax = axes3d(fig, world_labels=False,
                title="Fig. 1 — horizontal–topocentric frame: azimuth $A_z$, elevation $E_l$")
    th = np.linspace(0, 2 * math.pi, 120)
    ax.plot(np.cos(th), np.sin(th), 0 * th, color="0.5", lw=1)
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax.add_collection3d(Poly3DCollection([np.c_[np.cos(th), np.sin(th), 0 * th]],
                                         facecolor="tab:green", alpha=0.08))
    for vec, name in (((1, 0, 0), "N (x)"), ((0, 1, 0), "W (y)"), ((-1, 0, 0), "S"),
                      ((0, -1, 0), "E")):
        ax.plot(*zip((0, 0, 0), vec), color="0.35", lw=1, ls=":" if name in ("S", "E") else "-")
        ax.text(*(1.12 * np.array(vec, float)), name, fontsize=9, ha="center")
    ax.plot([0, 0], [0, 0], [0, 1.1], color="tab:blue", lw=1.2)
    ax.text(0, 0, 1.18, "zenith (z)", fontsize=9, ha="center", color="tab:blue")
    ax.quiver(0, 0, 0, *d, color="tab:red", lw=2, arrow_length_ratio=0.08)
    ax.text(*(1.08 * d), "satellite", color="tab:red", fontsize=9)
    h = np.array([d[0], d[1], 0.0])
    h /= np.linalg.norm(h)
    ax.plot(*zip((0, 0, 0), h), color="tab:red", lw=1, ls="--")
    ax.plot(*zip(h, d), color="tab:red", lw=0.8, ls=":")
    # azimuth: from north, clockwise seen from above = towards east (-y)
    east = np.array([0.0, -1.0, 0.0])
    _arc3(ax, np.zeros(3), np.array([1.0, 0, 0]), east, 0.0, azimuth, 0.45, color="tab:orange")
    m = 0.5 * (math.cos(azimuth / 2) * np.array([1.0, 0, 0]) + math.sin(azimuth / 2) * east)
    ax.text(*m, f"$A_z$ = {math.degrees(azimuth):.0f}°", color="tab:orange", fontsize=9)
    _arc3(ax, np.zeros(3), h, np.array([0, 0, 1.0]), 0.0, elevation, 0.7, color="tab:purple")
    m = 0.75 * (math.cos(elevation / 2) * h + math.sin(elevation / 2) * np.array([0, 0, 1.0]))
    ax.text(*m, f"$E_l$ = {math.degrees(elevation):.0f}°", color="tab:purple", fontsize=9)
    equal_limits(ax, np.array([[-1.1, -1.1, 0], [1.1, 1.1, 1.2]]), pad=0.0)
    ax.view_init(elev=22, azim=-125)
    ax.set_axis_off()
    fig.text(0.02, 0.02, f"arm target (§4 world frame x N, y W, z up): yaw_e = −A_z = "
             f"{math.degrees(yaw):.0f}°, ZYX pitch β = −E_l = {math.degrees(pitch):.0f}° "
             "(Eq 2.7: β < 0 above the horizon)", fontsize=8)
    save(fig, "fig1")
    return fig


# ------------------------------------------------------------------------------- Figure 2
def fig2(theta: Sequence[float] = (math.radians(30), math.radians(35), math.radians(-40)),
         arm: Arm | None = None) -> Figure:
    """Figure 2 — a robotic manipulator and its construction: base, joints, links, tool.

    The thesis drew a generic industrial arm (an AutoCAD block); here it is the thesis's own
    RRR arm (Table 1, Appendix B lengths) at ``theta``, by forward kinematics, with its
    parts named, beside the two joint types of §2.1 (rotational and prismatic).
    """
    arm = arm or Arm()
    fig = plt.figure(figsize=(11, 5.2))
    ax = axes3d(fig, 121, title="Fig. 2 — manipulator and its parts (the RRR arm of Table 1)")
    pts = draw_arm(ax, arm, theta, frame_len=2.2, labels=False, pointer=4.0)
    P = arm.joint_positions(theta)
    Ts = arm.frames(theta)
    names = ["joint 1 (rotation about $z_0$)", "joint 2 (about $z_1$)",
             "joint 3 (about $z_2$)", "end-effector (tool)"]
    for i, n in enumerate(names):
        ax.text(*(P[i] + np.array([0.4, 0.4, 0.6])), n, fontsize=8)
    offsets = (np.array([-6.0, 0.0, 0.0]), np.array([0, 0, -1.2]), np.array([0, 0, -1.2]))
    for i, n in enumerate(("link 1 ($L_1$)", "link 2 ($L_2$)", "link 3 ($L_3$)")):
        ax.text(*((P[i] + P[i + 1]) / 2 + offsets[i]), n, fontsize=8, color="0.3")
    ax.text(*(Ts[0][:3, 3] + np.array([3.0, -3.0, -0.8])), "base (frame {0})", fontsize=8,
            color="saddlebrown")
    equal_limits(ax, pts)
    ax.view_init(elev=20, azim=-60)
    # joint types
    ax2 = fig.add_subplot(122)
    ax2.set_aspect("equal")
    ax2.axis("off")
    ax2.set_title("joint types (§2.1)", fontsize=10)
    # rotational: a pin joint with an arc arrow
    ax2.add_patch(plt.Rectangle((0.0, 2.0), 3.0, 0.6, fc="0.85", ec="k"))
    ax2.add_patch(plt.Circle((3.0, 2.3), 0.35, fc="w", ec="k", lw=1.5))
    ang = math.radians(30)
    ax2.plot([3.0, 3.0 + 2.8 * math.cos(ang)], [2.3, 2.3 + 2.8 * math.sin(ang)], color="0.3",
             lw=8, solid_capstyle="round", alpha=0.6)
    ax2.annotate("", xy=(3.9, 3.2), xytext=(4.2, 2.3),
                 arrowprops=dict(arrowstyle="->", connectionstyle="arc3,rad=0.4", lw=1.5))
    ax2.text(1.5, 1.4, "rotational (R): the link turns by θ\nabout the joint axis "
             "(the HS-422 servos)", ha="center", fontsize=8)
    # prismatic: a slider
    ax2.add_patch(plt.Rectangle((0.0, -1.5), 5.5, 0.6, fc="0.85", ec="k"))
    ax2.add_patch(plt.Rectangle((2.0, -1.7), 1.5, 1.0, fc="0.55", ec="k", alpha=0.8))
    ax2.annotate("", xy=(4.8, -0.4), xytext=(2.7, -0.4), arrowprops=dict(arrowstyle="->", lw=1.5))
    ax2.text(2.75, -2.5, "prismatic (P): the link slides by d\nalong the joint axis",
             ha="center", fontsize=8)
    ax2.set_xlim(-0.5, 6.5)
    ax2.set_ylim(-3.0, 5.0)
    save(fig, "fig2")
    return fig


# ------------------------------------------------------------------------------- Figure 6
DH_EXAMPLE = ((2.0, 1.5, 1.2), (0.3, -0.6, 0.75))
"""Figure 6's example: a point and the direction of joint 1's axis, frame {0} = identity."""


def fig6(assignment: dh.DHAssignment | None = None, T0=None) -> Figure:
    """Figure 6 — a Denavit–Hartenberg step, drawn from an actual frame assignment.

    Frame {0} (its z0 is joint 0's axis) and the axis of joint 1 (a skew line,
    :data:`DH_EXAMPLE`); :func:`thesis_lib.arm.dh.assign` places x1 on their common normal and
    reads θ, d, a, α. The panels show frame {0} after each factor of Eq 2.9 —
    Rz(θ), Tz(d), Tx(a), Rx(α) — the last one landing on frame {1}.
    """
    T0 = np.eye(4) if T0 is None else np.asarray(T0, dtype=float)
    r = assignment if assignment is not None else dh.assign(T0, *DH_EXAMPLE)
    o0, z0 = T0[:3, 3], T0[:3, 2]
    o1, z1 = r.frame[:3, 3], r.frame[:3, 2]
    titles = ["frames and joint axes", f"$R_z(\\theta={math.degrees(r.theta):.1f}°)$",
              f"$\\cdot T_z(d={r.d:.2f})$", f"$\\cdot T_x(a={r.a:.2f})$",
              f"$\\cdot R_x(\\alpha={math.degrees(r.alpha):.1f}°)$ = {{1}}"]
    frames = [T0] + list(r.steps)
    fig = plt.figure(figsize=(15, 3.9))
    lim = np.vstack([o0 - 0.5, o1 + 1.2, o0 + 2.8 * z0, o1 + 1.5 * z1, o1 - 1.5 * z1])
    for k, (title, T) in enumerate(zip(titles, frames)):
        ax = axes3d(fig, 151 + k, title=title, world_labels=False)
        ax.plot(*zip(o0 - 0.5 * z0, o0 + 2.8 * z0), color="tab:blue", lw=0.8, ls="--")
        ax.plot(*zip(o1 - 1.5 * z1, o1 + 1.5 * z1), color="tab:blue", lw=0.8, ls="--")
        foot = o0 + r.d * z0
        ax.plot(*zip(foot, o1), color="tab:purple", lw=1, ls=":")
        if k == 0:
            ax.text(*(o0 + 2.9 * z0), "joint 0 axis", fontsize=7, color="tab:blue")
            ax.text(*(o1 + 1.6 * z1), "joint 1 axis", fontsize=7, color="tab:blue")
            ax.text(*((foot + o1) / 2), " common\n normal", fontsize=7, color="tab:purple")
            draw_frame(ax, T0, 1.0, " {0}", subscript="0")
            draw_frame(ax, r.frame, 1.0, " {1}", subscript="1", alpha=0.45)
        else:
            draw_frame(ax, frames[k - 1], 1.0, None, alpha=0.2, axis_labels=False, lw=1)
            draw_frame(ax, T, 1.0, None, subscript="" if k < 4 else "1")
        equal_limits(ax, lim, pad=0.05)
        ax.view_init(elev=18, azim=-55)
    fig.suptitle(f"Fig. 6 — Denavit–Hartenberg step ({r.case} axes): θ = "
                 f"{math.degrees(r.theta):.1f}°, d = {r.d:.2f}, a = {r.a:.2f}, α = "
                 f"{math.degrees(r.alpha):.1f}°; $A_1 = R_z T_z T_x R_x$ (Eq 2.9)", fontsize=11)
    save(fig, "fig6")
    return fig


# ------------------------------------------------------------------------------- Figure 9
def fig9(roll: float = math.radians(0.0), pitch: float = math.radians(30.0),
         sweep: np.ndarray | None = None) -> Figure:
    """Figure 9 — the accelerometer principle: a proof mass on a spring per axis.

    (a) side view of a housing pitched by ``pitch`` at rest: the mass sags along each sensing
    axis by ``−m f/k`` (exaggerated), where ``f = Rᵀ[0, 0, g]`` is the specific force
    (:func:`thesis_lib.sensors.mems.accelerometer_response`); (b) the three axis readings (in g) as
    the pitch sweeps −90…90°, the decomposition of gravity on the axes that §3.2 inverts.
    """
    R = euler_zyx_to_matrix(roll=roll, pitch=pitch, yaw=0.0)
    resp = sensing.accelerometer_response(R)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.6))
    ax1.set_aspect("equal")
    ax1.axis("off")
    # body x and z axes in the world x-z plane (rotation about y by pitch)
    bx, bz = R[[0, 2], 0], R[[0, 2], 2]
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]], float) * 1.2
    C = np.array([c[0] * bx + c[1] * bz for c in corners])
    ax1.plot(*C.T, color="k", lw=1.5)
    gu = resp["g_units"]
    scale = 0.45
    disp = -(gu[0] * bx + gu[2] * bz) * scale      # the sag, drawn scaled (not to scale)
    m = disp
    for axis, comp, col, name in ((bx, gu[0], AXIS_COLORS[0], "x"), (bz, gu[2],
                                                                       AXIS_COLORS[2], "z")):
        for sgn in (1, -1):
            a = sgn * 1.2 * axis
            seg = np.linspace(0, 1, 13)
            zig = np.array([a + (m - a) * s + (0.06 * (-1) ** i if 0 < i < 12 else 0)
                            * np.array([-axis[1], axis[0]]) for i, s in enumerate(seg)])
            ax1.plot(*zig.T, color=col, lw=1)
        ax1.annotate("", xy=1.55 * axis, xytext=1.2 * axis,
                     arrowprops=dict(arrowstyle="->", color=col, lw=1.5))
        ax1.text(*(1.65 * axis), f"{name}: {comp:+.2f} g", color=col, fontsize=9,
                 ha="center")
    ax1.add_patch(plt.Circle(m, 0.22, fc="0.6", ec="k", zorder=3))
    ax1.text(*(m + np.array([0.28, 0.2])), "m", fontsize=10)
    ax1.annotate("", xy=(1.9, -0.9), xytext=(1.9, 0.1), arrowprops=dict(arrowstyle="->", lw=2))
    ax1.text(2.0, -0.4, "g", fontsize=11)
    ax1.set_xlim(-2.3, 2.6)
    ax1.set_ylim(-2.2, 2.2)
    ax1.set_title(f"(a) proof mass at rest, pitch = {math.degrees(pitch):.0f}° "
                  "(springs = sensing axes; sag exaggerated)", fontsize=9)
    sweep = np.radians(np.linspace(-90, 90, 181)) if sweep is None else np.asarray(sweep)
    g = np.array([sensing.accelerometer_response(euler_zyx_to_matrix(roll=roll, pitch=p, yaw=0.0))["g_units"]
                  for p in sweep])
    for i, (col, n) in enumerate(zip(AXIS_COLORS, "xyz")):
        ax2.plot(np.degrees(sweep), g[:, i], color=col, label=f"$A_{n}$")
        ax2.plot(math.degrees(pitch), gu[i], "o", color=col)
    ax2.set_xlabel("pitch β (deg)")
    ax2.set_ylabel("reading (g)")
    ax2.legend(fontsize=8)
    ax2.set_title(f"(b) readings $f = R^T[0,0,g]$ vs pitch (roll {math.degrees(roll):.0f}°); "
                  "$|f| = g$", fontsize=9)
    fig.suptitle("Fig. 9 — accelerometer principle: the spring (crystal) force "
                 "balances gravity on each axis", fontsize=11)
    fig.tight_layout()
    save(fig, "fig9")
    return fig


# ------------------------------------------------------------------------------ Figure 10
def default_gyro_run() -> sensing.GyroRun:
    """Figure 10's run: Ω steps 0 → 1 rad/s at 15 ms; a 5 m/s² sense-axis shock at 35–45 ms."""
    return sensing.vibratory_gyro(lambda t: np.where(t >= 0.015, 1.0, 0.0),
                                  lambda t: np.where((t >= 0.035) & (t < 0.045), 5.0, 0.0))


def fig10(run: sensing.GyroRun | None = None) -> Figure:
    """Figure 10 — the linear-vibration MEMS gyroscope (Coriolis effect, Eq 3.1).

    (a) the two proof masses, driven in anti-phase along x; a rate Ω about z deflects them in
    opposite directions along y (Coriolis ``−2Ω×v``), read as a differential capacitance;
    (b) the simulated sense displacements of both masses: a linear shock moves both the
    same way; (c) their difference, demodulated with the drive, recovers Ω and is blind to the
    shock (:func:`thesis_lib.sensors.mems.vibratory_gyro`).
    """
    run = default_gyro_run() if run is None else run
    fig = plt.figure(figsize=(13, 4.6))
    ax = fig.add_axes([0.01, 0.08, 0.30, 0.80])
    ax.set_aspect("equal")
    ax.axis("off")
    for x0, sgn, name in ((-1.3, 1, "1"), (1.3, -1, "2")):
        ax.add_patch(plt.Rectangle((x0 - 0.6, -0.5), 1.2, 1.0, fc="0.75", ec="k"))
        ax.text(x0, 0, f"m{name}", ha="center", va="center")
        ax.annotate("", xy=(x0 + 0.8 * sgn, 0.75), xytext=(x0 - 0.2 * sgn, 0.75),
                    arrowprops=dict(arrowstyle="->", color="tab:blue", lw=1.5))
        ax.text(x0, 0.95, f"v{name}", color="tab:blue", ha="center", fontsize=9)
        xa = x0 + 0.75 * sgn                        # Coriolis: -2 Ω z × v x = -2Ωv y
        ax.annotate("", xy=(xa, -0.7 * sgn), xytext=(xa, 0.0),
                    arrowprops=dict(arrowstyle="->", color="tab:red", lw=1.5))
        ax.plot([x0 - 0.5, x0 + 0.5], [-1.5, -1.5], color="k", lw=3)
        ax.text(x0, -1.85, f"C{name}", ha="center", fontsize=9)
    ax.text(0, -0.9, "Coriolis\n$-2\\Omega\\times v$", color="tab:red", ha="center", fontsize=8)
    ax.add_patch(plt.Circle((0, 1.7), 0.18, fc="w", ec="k"))
    ax.plot(0, 1.7, "k.", ms=5)
    ax.text(0.3, 1.65, "Ω (z, out of page)", fontsize=9)
    ax.annotate("", xy=(2.6, 0.5), xytext=(2.6, -0.3), arrowprops=dict(arrowstyle="->", lw=1.2))
    ax.text(2.7, 0.1, "y\n(sense)", fontsize=8)
    ax.annotate("", xy=(2.3, 1.25), xytext=(1.5, 1.25), arrowprops=dict(arrowstyle="->", lw=1.2))
    ax.text(1.5, 1.38, "x (drive)", fontsize=8)
    ax.set_xlim(-2.2, 3.3)
    ax.set_ylim(-2.2, 2.1)
    ax.set_title("(a) two masses in anti-phase", fontsize=10)
    t = run.t * 1e3
    ax2 = fig.add_axes([0.37, 0.14, 0.28, 0.72])
    ax2.plot(t, run.y1 * 1e9, lw=0.6, label="mass 1")
    ax2.plot(t, run.y2 * 1e9, lw=0.6, label="mass 2", alpha=0.8)
    shock = run.accel != 0
    if shock.any():
        ax2.axvspan(t[shock][0], t[shock][-1], color="tab:orange", alpha=0.15,
                    label="linear shock")
    ax2.set_xlabel("time (ms)")
    ax2.set_ylabel("sense displacement (nm)")
    ax2.legend(fontsize=7, loc="upper left")
    ax2.set_title("(b) each mass: Coriolis (opposite) + shock (common)", fontsize=10)
    ax3 = fig.add_axes([0.71, 0.14, 0.28, 0.72])
    ax3.plot(t, run.rate, color="k", lw=2, label="applied Ω")
    ax3.plot(t, run.rate_estimate, color="tab:red", lw=1, label="from $y_1 - y_2$ (demodulated)")
    if shock.any():
        ax3.axvspan(t[shock][0], t[shock][-1], color="tab:orange", alpha=0.15)
    ax3.set_xlabel("time (ms)")
    ax3.set_ylabel("rate (rad/s)")
    ax3.legend(fontsize=7, loc="lower right")
    p = run.params
    ax3.set_title(f"(c) rate output (drive {p.drive_hz:g} Hz, sense {p.sense_hz:g} Hz, "
                  f"Q {p.sense_q:g})", fontsize=10)
    fig.suptitle("Fig. 10 — MEMS vibratory gyroscope: the differential output is "
                 "proportional to Ω and rejects linear acceleration", fontsize=11)
    save(fig, "fig10")
    return fig
