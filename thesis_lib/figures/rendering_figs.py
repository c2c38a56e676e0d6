"""Figures 15, 16, 18, 20 and 37: the thesis's photos, replaced by renderings of what they showed.

The photos of the real hardware cannot be regenerated. Each figure here is a *rendering*
drawn from the package's own models and says so in its title:

* Figure 15 — the Arduino UNO and the pins the firmware uses (:mod:`thesis_lib.core.hardware`);
* Figure 16 — the HS-422 servo and its pulse-to-angle law (the firmware's ``U`` mapping);
* Figure 18 — the GY-87 and its axes, with the readings the sensor model gives at a tilt;
* Figure 20 — the prototype rendered from the kinematic model (Table 1, Appendix B lengths);
* Figure 37 — the experiment of §5.4 (the four Table 6 base poses) reproduced on the emulated
  prototype: the arm rendered at the joint angles decoded from the firmware's servo pulses
  (rows of :func:`thesis_lib.studies.table6.table6_experiment`).
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import matplotlib.pyplot as plt
from matplotlib.figure import Figure
import numpy as np

from thesis_lib.core import hardware as hw
from thesis_lib.sensors import mems as sensing
from thesis_lib.arm.kinematics import Arm
from thesis_lib.core.rotations import euler_zyx_to_matrix
from thesis_lib.figures._common import save
from thesis_lib.figures.kinematics_figs import AXIS_COLORS, axes3d, draw_frame, equal_limits

__all__ = ["fig15", "fig16", "fig18", "fig20", "fig37"]

RENDER_NOTE = "rendering from the model, not the thesis's photo"


# ------------------------------------------------------------------------------ Figure 15
def fig15(pin_use: Mapping[str, str] | None = None) -> Figure:
    """Figure 15 — the Arduino UNO (a rendering of the board and the pins the firmware uses).

    The board outline (68.6 × 53.4 mm), its digital, power and analog headers, the
    ATmega328P, USB and power jack; the pins of :data:`thesis_lib.core.hardware.UNO_PIN_USE`
    highlighted and named; Table 2 beside it.
    """
    use = dict(hw.UNO_PIN_USE if pin_use is None else pin_use)
    W, H = hw.UNO_SIZE_MM
    fig = plt.figure(figsize=(12, 5.6))
    ax = fig.add_axes([0.01, 0.04, 0.62, 0.86])
    ax.set_aspect("equal")
    ax.axis("off")
    ax.add_patch(plt.Rectangle((0, 0), W, H, fc="#1f6f9f", ec="k", lw=1.5))
    ax.add_patch(plt.Rectangle((-6.0, 32.0), 16.0, 12.0, fc="0.75", ec="k"))   # USB-B
    ax.text(2.0, 38.0, "USB\n(serial to\nthe host)", ha="center", va="center", fontsize=6)
    ax.add_patch(plt.Rectangle((-2.0, 3.0), 13.5, 9.0, fc="0.15", ec="k"))     # barrel jack
    ax.text(4.7, 7.5, "7–12 V", color="w", ha="center", va="center", fontsize=6)
    ax.add_patch(plt.Rectangle((28.0, 14.0), 34.0, 9.0, fc="0.1", ec="k"))     # DIP-28
    ax.text(45.0, 18.5, "ATmega328P\n16 MHz, 32 KB flash, 2 KB SRAM", color="w",
            ha="center", va="center", fontsize=7)
    pins: dict[str, tuple[float, float]] = {}     # first pin of each name (callouts)
    header: list[tuple[str, float, float]] = []
    # digital header along the top edge, D13 (left) ... D0 (right), as on the board
    for k, name in enumerate(reversed(hw.UNO_DIGITAL)):
        header.append((name, 27.0 + k * 2.54, H - 2.5))
    for k, name in enumerate(hw.UNO_POWER):
        header.append((name, 27.0 + k * 2.54, 2.5))
    for k, name in enumerate(hw.UNO_ANALOG):
        header.append((name, 47.5 + k * 2.54, 2.5))
    for name, x, y in header:
        pins.setdefault(name, (x, y))
        used = name in use
        ax.add_patch(plt.Rectangle((x - 1.0, y - 1.0), 2.0, 2.0,
                                   fc="gold" if used else "0.2", ec="k", lw=0.5))
        pwm = name.startswith("D") and int(name[1:]) in hw.UNO_PWM
        ax.text(x, y + (-2.4 if y > H / 2 else 2.4), ("~" if pwm else "") + name, color="w",
                rotation=90, ha="center", va="top" if y > H / 2 else "bottom", fontsize=5.5)
    # callouts
    top = [(n, d) for n, d in use.items() if n in pins and pins[n][1] > H / 2]
    bot = [(n, d) for n, d in use.items() if n in pins and pins[n][1] < H / 2]
    for group, y_txt, va in ((top, H + 6.0, "bottom"), (bot, -6.0, "top")):
        for k, (n, d) in enumerate(sorted(group, key=lambda nd: pins[nd[0]][0])):
            x, y = pins[n]
            xt = 8.0 + k * (W + 10.0) / max(len(group), 1)
            yt = y_txt + (k % 2) * (5.0 if va == "bottom" else -5.0)
            ax.annotate(f"{n}: {d}", xy=(x, y), xytext=(xt, yt), fontsize=6.5, va=va,
                        arrowprops=dict(arrowstyle="-", lw=0.6, color="0.3"))
    ax.set_xlim(-8, W + 14)
    ax.set_ylim(-22, H + 22)
    ax.set_title(f"Fig. 15 — Arduino UNO and the pins the firmware uses ({RENDER_NOTE})",
                 fontsize=10)
    ax2 = fig.add_axes([0.66, 0.10, 0.33, 0.75])
    ax2.axis("off")
    rows = [[k, v] for k, v in hw.UNO_TABLE2.items()]
    tab = ax2.table(cellText=rows, colLabels=["Table 2", "Arduino UNO"], loc="center",
                    cellLoc="left")
    tab.auto_set_font_size(False)
    tab.set_fontsize(8)
    tab.scale(1.0, 1.4)
    save(fig, "fig15")
    return fig


# ------------------------------------------------------------------------------ Figure 16
def fig16(pulses_us: Sequence[float] = (544, 1008, 1472, 1936, 2400)) -> Figure:
    """Figure 16 — the HS-422 servo: a rendering of the servo with its horn at the positions
    of ``pulses_us``, and its pulse-to-angle law.

    Right: the law the firmware implements (:func:`thesis_lib.core.hardware.servo_pulse_us`):
    joint θ → pulse ``544 + (90 − int θ)·1856/180`` µs → horn at ``90 − int θ`` (1° steps).
    """
    fig = plt.figure(figsize=(12, 4.8))
    ax = fig.add_axes([0.01, 0.06, 0.40, 0.82])
    ax.set_aspect("equal")
    ax.axis("off")
    # body 40.6 x 19.8 mm (HS-422 case), mounting ears, output shaft near one end
    ax.add_patch(plt.Rectangle((-10.0, -9.9), 40.6, 19.8, fc="0.15", ec="k"))
    ax.add_patch(plt.Rectangle((-17.0, -9.9), 54.6, 3.0, fc="0.25", ec="k"))
    ax.text(10.3, -4.0, "HS-422", color="w", ha="center", fontsize=9)
    ax.add_patch(plt.Circle((0, 0), 3.0, fc="w", ec="k"))
    cmap = plt.get_cmap("viridis")
    for k, w in enumerate(pulses_us):
        pos = float(hw.servo_position_deg(w))
        a = math.radians(pos)                  # horn angle: 0° at the right, 180° at the left
        c = cmap(k / max(len(pulses_us) - 1, 1))
        ax.plot([0, 17 * math.cos(a)], [0, 17 * math.sin(a)], color=c, lw=5, alpha=0.8,
                solid_capstyle="round")
        ax.text(20 * math.cos(a), 20 * math.sin(a) + 1, f"{w:.0f} µs\n{pos:.0f}°", color=c,
                ha="center", fontsize=7)
    ax.set_xlim(-25, 40)
    ax.set_ylim(-14, 26)
    ax.set_title(f"Fig. 16 — HS-422 and its horn positions ({RENDER_NOTE})", fontsize=10)
    ax2 = fig.add_axes([0.50, 0.13, 0.22, 0.72])
    theta = np.linspace(-90, 90, 721)
    ax2.plot(theta, hw.servo_pulse_us(theta), color="k")
    ax2.set_xlabel("joint command θ (deg)")
    ax2.set_ylabel("pulse width (µs)")
    ax2.set_title("pulse = 544 + (90 − int θ)·1856/180", fontsize=9)
    ax3 = fig.add_axes([0.78, 0.13, 0.21, 0.72])
    fine = np.linspace(10, 14, 401)
    ax3.step(fine, hw.servo_position_deg(hw.servo_pulse_us(fine)), where="post", color="k")
    ax3.set_xlabel("joint command θ (deg)")
    ax3.set_ylabel("horn position (deg)")
    ax3.set_title("1° resolution (int θ)", fontsize=9)
    save(fig, "fig16")
    return fig


# ------------------------------------------------------------------------------ Figure 18
def fig18(roll: float = math.radians(20.0), pitch: float = math.radians(-15.0),
          yaw: float = math.radians(30.0),
          inclination: float = math.radians(hw.GY87["field_inclination_deg"])
          ) -> Figure:
    """Figure 18 — the GY-87 IMU module: a rendering of the board, its chips and axes.

    Left: the board (MPU6050 at 0x68, HMC5883L at 0x1E, their register axis order) with the
    body axes x, y (in the board plane) and z (normal) the firmware's equations use. Right:
    the board at ``(roll, pitch, yaw)`` in the world (x north, y west, z up) with what its
    axes measure there: the specific force ``Rᵀ[0, 0, g]``
    (:func:`thesis_lib.sensors.mems.accelerometer_response`) and the field ``Rᵀ m`` of a field
    with ``inclination`` (the emulated GY-87's, −36°: Juiz de Fora, pointing up and north).
    """
    W, H = hw.GY87_SIZE_MM
    fig = plt.figure(figsize=(12, 5.2))
    ax = fig.add_axes([0.01, 0.06, 0.42, 0.82])
    ax.set_aspect("equal")
    ax.axis("off")
    ax.add_patch(plt.Rectangle((0, 0), W, H, fc="#2b5fa8", ec="k", lw=1.2))
    for k, lab in enumerate(("VCC", "GND", "SCL", "SDA", "XDA", "XCL", "FSYNC", "INTA")):
        x = 1.5 + k * 2.54
        ax.add_patch(plt.Circle((x, 1.3), 0.6, fc="gold", ec="k", lw=0.4))
        ax.text(x, 2.3, lab, color="w", fontsize=5, ha="center", rotation=90, va="bottom")
    for name, c in hw.GY87_CHIPS.items():
        (x, y), (w, h) = c["pos_mm"], c["size_mm"]
        ax.add_patch(plt.Rectangle((x - w / 2, y - h / 2 + 2), w, h, fc="0.1", ec="k"))
        ax.text(x, y + h / 2 + 2.5, f"{name}\n0x{c['address']:02X}", color="w", ha="center",
                fontsize=7)
        ax.text(x, y - h / 2 + 1.2, "regs " + ",".join(c["order"]).upper(), color="w",
                ha="center", fontsize=5.5)
    o = np.array([W - 3.0, H - 3.0])
    ax.annotate("", xy=o + (4.5, 0), xytext=o, arrowprops=dict(arrowstyle="->",
                                                                   color=AXIS_COLORS[0], lw=2))
    ax.annotate("", xy=o + (0, 4.5), xytext=o, arrowprops=dict(arrowstyle="->",
                                                                   color=AXIS_COLORS[1], lw=2))
    ax.add_patch(plt.Circle(o, 0.7, fc="w", ec=AXIS_COLORS[2], lw=1.5))
    ax.plot(*o, ".", color=AXIS_COLORS[2])
    ax.text(*(o + (4.8, -0.4)), "x", color=AXIS_COLORS[0])
    ax.text(*(o + (-0.4, 4.9)), "y", color=AXIS_COLORS[1])
    ax.text(*(o + (-2.6, -1.8)), "z (out)", color=AXIS_COLORS[2], fontsize=8)
    ax.set_xlim(-1, W + 6)
    ax.set_ylim(-1, H + 6)
    ax.set_title(f"Fig. 18 — GY-87 module, chips and axes ({RENDER_NOTE})", fontsize=10)
    # 3-D: the board tilted, with its readings
    R = euler_zyx_to_matrix(roll=roll, pitch=pitch, yaw=yaw)
    f = sensing.accelerometer_response(R)["g_units"]
    m_world = np.array([math.cos(inclination), 0.0, -math.sin(inclination)])
    m_body = R.T @ m_world
    ax3 = axes3d(fig, 122, title=f"board at roll {math.degrees(roll):.0f}°, pitch "
                 f"{math.degrees(pitch):.0f}°, yaw {math.degrees(yaw):.0f}°: what each axis "
                 "reads", world_labels=True)
    s = 0.6
    corners = np.array([[-s, -0.75 * s, 0], [s, -0.75 * s, 0], [s, 0.75 * s, 0],
                        [-s, 0.75 * s, 0]])
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax3.add_collection3d(Poly3DCollection([corners @ R.T], facecolor="#2b5fa8", alpha=0.5))
    draw_frame(ax3, R, 1.0, None, subscript="b")
    draw_frame(ax3, np.eye(3), 1.3, None, alpha=0.2, axis_labels=False, lw=1)
    ax3.quiver(0, 0, 0, *(R @ f), color="k", lw=1.5, arrow_length_ratio=0.1)
    ax3.text(*(1.1 * (R @ f)), "f (1 g up)", fontsize=8)
    ax3.quiver(0, 0, 0, *(R @ m_body), color="tab:purple", lw=1.5, arrow_length_ratio=0.1)
    ax3.text(*(1.1 * (R @ m_body)), "m (field)", fontsize=8, color="tab:purple")
    equal_limits(ax3, np.array([[-1.3, -1.3, -1.0], [1.3, 1.3, 1.3]]), pad=0.0)
    ax3.view_init(elev=20, azim=-60)
    fig.text(0.55, 0.02, "body-axis readings: accelerometer (g) "
             + ", ".join(f"{n} {v:+.2f}" for n, v in zip("xyz", f))
             + ";  magnetometer (field units) "
             + ", ".join(f"{n} {v:+.2f}" for n, v in zip("xyz", m_body)), fontsize=8)
    save(fig, "fig18")
    return fig


# ------------------------------------------------------------------------------ Figure 20
def _box(ax, center, R, size, color, alpha=0.9):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    h = np.asarray(size, dtype=float) / 2
    c = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    P = c @ np.asarray(R).T + np.asarray(center)
    faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    ax.add_collection3d(Poly3DCollection([P[f] for f in faces], facecolor=color, alpha=alpha,
                                         edgecolor="k", linewidths=0.3))
    return P


def render_prototype(ax, arm: Arm, theta, base=(0.0, 0.0, 0.0), *, cube: float = 12.0,
                     pointer: float = 0.0) -> np.ndarray:
    """Draw the prototype (sand-filled wooden cube, GY-87 on top, three servos, PVC links)
    at ``theta`` on ``base``; return the points drawn (for the limits)."""
    Ts = arm.frames(theta, base)
    P = np.array([T[:3, 3] for T in Ts])
    Rb = Ts[0][:3, :3]
    pts = [P]
    pts.append(_box(ax, Rb @ [0, 0, -cube / 2], Rb, (cube, cube, cube), "burlywood", 0.35))
    _box(ax, Rb @ [3.5, 3.5, 0.1], Rb, (2.1, 1.6, 0.2), "#2b5fa8")            # GY-87
    ax.plot(*P.T, color="0.85", lw=7, solid_capstyle="round")                 # PVC links
    ax.plot(*P.T, color="0.45", lw=1.0)
    for i in range(3):                                                        # servo bodies
        R = Ts[i][:3, :3]
        _box(ax, P[i] - 1.0 * R[:, 2], R, (4.06, 1.98, 3.6) if i == 0 else (1.98, 4.06, 3.6),
             "0.15")
    if pointer > 0:
        tip = P[-1] + pointer * Ts[-1][:3, 0]
        ax.plot(*zip(P[-1], tip), ls="--", color="tab:purple", lw=1.2)
        pts.append(tip[None, :])
    return np.vstack(pts)


def fig20(theta: Sequence[float] = (0.0, math.radians(30), math.radians(30)),
          arm: Arm | None = None) -> Figure:
    """Figure 20 — the RRR prototype: a rendering from the kinematic model in place of the
    thesis's photo.

    Left: the prototype (wooden cube base with the GY-87 at the centre of its top, three
    HS-422 servos, PVC link extensions) at ``theta`` (default Table 6's pose 1 joints, 0°,
    30°, 30°) by forward kinematics; right: the profile with the distances between joints
    L1, L2, L3 (Appendix B) — the thesis's photo showed the same two views.
    """
    arm = arm or Arm()
    fig = plt.figure(figsize=(12, 5.4))
    ax = axes3d(fig, 121, title=f"Fig. 20 — RRR prototype ({RENDER_NOTE})")
    pts = render_prototype(ax, arm, theta, pointer=5.0)
    equal_limits(ax, pts)
    ax.view_init(elev=18, azim=-70)
    ax2 = fig.add_subplot(122)
    P = arm.joint_positions(theta)
    # profile: the plane of the arm (horizontal distance along joint 1's direction, height)
    u = np.array([math.cos(theta[0]), math.sin(theta[0]), 0.0])
    xs, zs = P @ u, P[:, 2]
    ax2.add_patch(plt.Rectangle((-6, -12), 12, 12, fc="burlywood", ec="k", alpha=0.5))
    ax2.plot(xs, zs, "-o", color="0.3", lw=3)
    for i, nm in enumerate(("L1", "L2", "L3")):
        L = (arm.L1, arm.L2, arm.L3)[i]
        ax2.annotate(f"{nm} = {L:g} cm", ((xs[i] + xs[i + 1]) / 2, (zs[i] + zs[i + 1]) / 2),
                     xytext=(8, -12 if i else 0), textcoords="offset points", fontsize=9)
    for i in range(1, 3):
        ax2.annotate(f"θ{i + 1} = {math.degrees(theta[i]):.0f}°", (xs[i], zs[i]),
                     xytext=(-40, 8), textcoords="offset points", fontsize=8, color="tab:blue")
    ax2.set_aspect("equal")
    ax2.set_xlabel("horizontal distance in the arm's plane (cm)")
    ax2.set_ylabel("height above the base top (cm)")
    ax2.set_title("profile and distances between joints (Appendix B)", fontsize=10)
    save(fig, "fig20")
    return fig


# ------------------------------------------------------------------------------ Figure 37
def fig37(rows: Sequence[Mapping], arm: Arm | None = None,
          target_deg: tuple[float, float] = (0.0, 60.0)) -> Figure:
    """Figure 37 — the experimental result (§5.4) reproduced on the emulated prototype: a
    rendering in place of the thesis's photos of the real prototype.

    One panel per Table 6 base pose: the prototype rendered on the true base at the joint
    angles decoded from the firmware's servo pulses, its pointing ray (x3, dashed) and the
    target direction (Pitch_e = 60°, Yaw_e = 0°, dotted). ``rows`` are the output of
    :func:`thesis_lib.studies.table6.table6_experiment` (degrees).
    """
    if not rows:
        raise ValueError("fig37: rows is empty; pass table6_experiment(...) output")
    arm = arm or Arm()
    n = len(rows)
    fig = plt.figure(figsize=(4.2 * n, 4.8))
    from thesis_lib.arm.kinematics import pointing_vector

    yaw_d, elev_d = (math.radians(v) for v in target_deg)
    d = pointing_vector(yaw_d, -elev_d)
    for k, r in enumerate(rows):
        th = np.radians([r["theta1"], r["theta2"], r["theta3"]])
        base = (math.radians(r["roll_b"]), math.radians(r["pitch_b"]), math.radians(r["yaw_b"]))
        ax = fig.add_subplot(1, n, k + 1, projection="3d")
        ax.set_title(f"pose {r['pose']}: base r/p/y = {r['roll_b']:.1f}/{r['pitch_b']:.1f}/"
                     f"{r['yaw_b']:.1f}°\nθ = {r['theta1']:.0f}, {r['theta2']:.0f}, "
                     f"{r['theta3']:.0f}° (decoded); pointing yaw {r['yaw_e']:.1f}°, elev "
                     f"{r['pitch_e']:.1f}°; error {r['error_deg']:.1f}°", fontsize=8)
        pts = render_prototype(ax, arm, th, base, pointer=8.0)
        tip = arm.joint_positions(th, base)[-1]
        ax.plot(*zip(tip, tip + 8.0 * d), ls=":", color="tab:green", lw=1.5)
        equal_limits(ax, np.vstack([pts, tip + 8.0 * d]))
        ax.view_init(elev=15, azim=-75)
    fig.suptitle("Fig. 37 — experimental result, reproduced on the emulated prototype "
                 f"(target yaw {target_deg[0]:g}°, elevation {target_deg[1]:g}°; dashed: "
                 f"pointing, dotted: target; {RENDER_NOTE})", fontsize=10)
    save(fig, "fig37")
    return fig
