"""Notebook 02 (forward kinematics): the arm-and-pointing widget and the exercises' checks.

Widget: joint sliders θ1, θ2, θ3 and base roll/pitch/yaw sliders (degrees, the edge) → the arm
drawn on its base (Eq 4.1, the DH chain of Table 1) with its pointing ray, and the pointing
``x_e = (yaw_e, pitch_e)`` of the end-effector x axis (Eq 2.7 on T_final).
"""
from __future__ import annotations

import math
import timeit

import numpy as np

from thesis_lib.arm.kinematics import Arm
from thesis_lib.classroom import core

__all__ = ["arm_pointing", "show_arm", "make_widget", "case1_errors", "table6_forward",
           "jacobian_checks", "symbolic_vs_analytic_seconds", "check_tip_at_zero",
           "check_level_pointing", "check_pointing_function"]

ARM = Arm()
"""The thesis's arm: L1 = 3.567, L2 = 10.99, L3 = 4.5 cm (Appendix B), joints ±90°."""


def arm_pointing(theta, base=(0.0, 0.0, 0.0), arm: Arm = ARM) -> core.Readout:
    """Tool-tip position and pointing of the arm at joints ``theta`` on base ``base``.

    Parameters
    ----------
    theta : sequence of 3 float
        θ1, θ2, θ3 in rad.
    base : sequence of 3 float
        Base attitude (roll, pitch, yaw) in rad.

    Returns
    -------
    Readout
        ``tip_cm`` (x north, y west, z up), ``direction`` (unit x axis of the tool),
        ``yaw_e_deg``, ``pitch_e_deg`` (ZYX: positive = below the horizon),
        ``elevation_deg`` (= −pitch_e, above the horizon), ``within_limits``. At a vertical
        pointing yaw_e is undefined: ``yaw_e_deg`` is NaN and ``note`` says so.
    """
    T = arm.forward(theta, base)
    d = arm.pointing_direction(theta, base)
    out = core.Readout(tip_cm=T[:3, 3], direction=d)
    try:
        yaw_e, pitch_e = arm.pointing(theta, base)
    except ValueError:
        yaw_e, pitch_e = math.nan, math.copysign(math.pi / 2, -d[2])
        out["note"] = "the tool points straight up or down: yaw_e is undefined"
    out["yaw_e_deg"] = math.degrees(yaw_e)
    out["pitch_e_deg"] = math.degrees(pitch_e)
    out["elevation_deg"] = -math.degrees(pitch_e)
    out["within_limits"] = arm.within_limits(theta)
    return out


def show_arm(theta1_deg: float = 30.0, theta2_deg: float = 20.0, theta3_deg: float = 20.0,
             roll_deg: float = 0.0, pitch_deg: float = 0.0, yaw_deg: float = 0.0) -> core.Readout:
    """Widget view: draw the arm on its base with the pointing ray; return :func:`arm_pointing`."""
    import matplotlib.pyplot as plt

    from thesis_lib.figures.kinematics_figs import axes3d, draw_arm, equal_limits

    theta = tuple(math.radians(v) for v in (theta1_deg, theta2_deg, theta3_deg))
    base = tuple(math.radians(v) for v in (roll_deg, pitch_deg, yaw_deg))
    out = arm_pointing(theta, base)
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = axes3d(fig)
    pts = draw_arm(ax, ARM, theta, base, frames=True, labels=False, pointer=0.8 * ARM.L2)
    equal_limits(ax, pts)
    ax.view_init(elev=20, azim=-60)
    ax.set_title(f"yaw_e = {out['yaw_e_deg']:.1f}°, pitch_e = {out['pitch_e_deg']:.1f}° "
                 f"(elevation {out['elevation_deg']:.1f}°)", fontsize=10)
    core.close_figure(fig)
    return out


def make_widget():
    """``interact`` over θ1..θ3 (±90°, the joint travel) and base roll, pitch, yaw (±45°)."""
    slider = core.degree_slider
    return core.build_interact(
        show_arm, theta1_deg=slider("θ1", 30.0, 90.0), theta2_deg=slider("θ2", 20.0, 90.0),
        theta3_deg=slider("θ3", 20.0, 90.0), roll_deg=slider("base roll", 0.0, 45.0),
        pitch_deg=slider("base pitch", 0.0, 45.0), yaw_deg=slider("base yaw", 0.0, 45.0))


# ----------------------------------------------------------------------------- studies
def case1_errors(theta=(0.5, 0.25, 0.25), arm: Arm = ARM) -> dict[str, float]:
    """Pointing error (rad, Euclidean in (α, β)) of the reported Case I θ against both goals.

    §5.1.1 reports θ ≈ (0.5, 0.25, 0.25) rad; its text gives the goal (π/4, −π/4), its
    Appendix B (π/6, −π/6).
    """
    yaw_e, pitch_e = arm.pointing(theta)
    return {"appendix_b_pi6": math.hypot(yaw_e - math.pi / 6, pitch_e + math.pi / 6),
            "text_pi4": math.hypot(yaw_e - math.pi / 4, pitch_e + math.pi / 4)}


def table6_forward(arm: Arm = ARM) -> np.ndarray:
    """(Yaw_e, Pitch_e) in degrees of Table 6's four poses, columns as labelled, ZYX β itself.

    Rows: pose 1–4. Joints and base angles are read as printed (degrees → rad here) and pushed
    through Eq 4.1 + Eq 2.7; nothing is fitted.
    """
    from thesis_lib.studies import table6

    tab = table6.load_table6()
    return table6.table6_pointing(tab, table6.Table6Convention(), arm)


def jacobian_checks(n: int = 300, seed: int = 2016, h: float = 1e-6,
                    arm: Arm = ARM) -> dict[str, float]:
    """Max |J − J_finite differences| and max |J − J_sympy| over ``n`` random poses and bases."""
    from thesis_lib.core.angles import wrap_angle
    from thesis_lib.core.symbolic import pointing_jacobian_func

    f_sym = pointing_jacobian_func()
    rng = np.random.default_rng(seed)
    worst_fd = worst_sym = 0.0
    for th1, th2, th3, roll, pitch, yaw in rng.uniform(-1.3, 1.3, (n, 6)):
        theta, base = np.array([th1, th2, th3]), (roll, pitch, yaw)
        J = arm.pointing_jacobian(theta, base)
        J_fd = np.column_stack([
            wrap_angle(np.subtract(arm.pointing(theta + e, base), arm.pointing(theta - e, base)))
            / (2 * h) for e in h * np.eye(3)])
        worst_fd = max(worst_fd, float(np.abs(J - J_fd).max()))
        worst_sym = max(worst_sym, float(np.abs(J - f_sym(th1, th2, th3, roll, pitch, yaw)).max()))
    return {"finite_differences": worst_fd, "sympy": worst_sym}


def symbolic_vs_analytic_seconds(repeats: int = 3) -> dict[str, float]:
    """Seconds per evaluation of the pointing Jacobian: sympy ``evalf(subs=…)`` vs analytic."""
    from thesis_lib.core import symbolic

    values = (0.1, 0.2, 0.3, 0.05, -0.2, 0.1)         # θ1, θ2, θ3, roll, pitch, yaw
    subs = dict(zip((symbolic.th1, symbolic.th2, symbolic.th3, symbolic.roll, symbolic.pitch,
                     symbolic.yaw), values))
    J_sym = symbolic.pointing_jacobian()
    t_subs = timeit.timeit(lambda: J_sym.evalf(subs=subs), number=repeats) / repeats
    t_num = timeit.timeit(lambda: ARM.pointing_jacobian(values[:3], values[3:]),
                          number=2000) / 2000
    return {"sympy_subs": t_subs, "analytic": t_num}


# ----------------------------------------------------------------------------- exercises
@core.check("At θ = 0 every link lies along x or z; Table 1 says which, and how long.",
            "Link 1 is the waist: it rises from the base. At θ = 0 the shoulder and elbow links "
            "stretch out horizontally along x0.",
            "x is the sum of the horizontal links, z the height of the vertical one, y is 0.")
def check_tip_at_zero(answer) -> core.CheckResult:
    """Exercise 1: tool-tip position (x, y, z) in cm at θ = (0, 0, 0) on a level base."""
    want = ARM.forward((0.0, 0.0, 0.0))[:3, 3]
    L1, L2, L3 = ARM.L1, ARM.L2, ARM.L3
    try:
        got = np.asarray(answer, dtype=float).reshape(3)
    except (TypeError, ValueError):
        return core.not_yet(f"{answer!r}", "the answer must be three numbers (x, y, z) in cm")
    if np.allclose(got, (L1 + L2 + L3, 0.0, 0.0), atol=0.01):
        return core.not_yet(f"({', '.join(f'{v:g}' for v in got)}) cm", "not every link lies "
                            "along x: one of them is vertical at θ = 0")
    if np.allclose(got / 100.0, want, atol=0.01) or np.allclose(got * 100.0, want, atol=0.01):
        return core.not_yet(f"({', '.join(f'{v:g}' for v in got)})", "the shape is right but "
                            "the unit is not: the answer is in cm")
    return core.check_numbers(answer, want, 0.01, "tip", ("x", "y", "z"),
                              explain="(L2 + L3, 0, L1)", unit=" cm")


@core.check("Eq 2.21 on a level base: α_e comes from one joint, β_e from the other two.",
            "On a level base the waist θ1 turns the arm about the vertical; shoulder and elbow "
            "both raise it: their angles add.",
            "ZYX pitch is positive when the x axis points *down*: a raised arm has a negative "
            "pitch.")
def check_level_pointing(answer) -> core.CheckResult:
    """Exercise 2: (yaw_e, pitch_e) in degrees of θ = (20°, 10°, 15°) on a level base."""
    want = [math.degrees(v) for v in ARM.pointing(np.radians([20.0, 10.0, 15.0]))]
    try:
        got = np.asarray(answer, dtype=float).reshape(2)
        if np.allclose(got, (want[0], -want[1]), atol=0.05):
            return core.not_yet(f"({got[0]:g}°, {got[1]:g}°)", "the pitch's sign: ZYX pitch "
                                "is positive when the x axis points *down*")
    except (TypeError, ValueError):
        pass
    return core.check_numbers(answer, want, 0.05, "(yaw_e, pitch_e)", ("yaw_e", "pitch_e"),
                              explain="the arm is raised 25°, so ZYX pitch is −25°", unit="°",
                              period=360.0)


@core.check("yaw is the direction of d seen from above; pitch is how far d dips below the "
            "horizontal (positive down).",
            "Use math.atan2 twice: it is right in every quadrant. For the pitch, atan2 of the "
            "downward component over the horizontal length.",
            "The horizontal length of d is the length of (d_x, d_y).")
def check_pointing_function(answer, n: int = 200, seed: int | None = None) -> core.CheckResult:
    """Exercise 3: a function ``direction -> (yaw, pitch)`` (rad), as Eq 2.7 on the x axis.

    Checked on ``n`` fresh random directions made here from a random yaw and pitch (the
    reference); yaw compared modulo 2π."""
    refused = core.student_function(answer, "your function")
    if refused is not None:
        return refused
    rng = np.random.default_rng(seed)
    for yaw, pitch in zip(rng.uniform(-math.pi, math.pi, n), rng.uniform(-1.5, 1.5, n)):
        d = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw),
                      -math.sin(pitch)])
        verdict, got = core.call_written(answer, "your function", check_pointing_function.hint,
                                         d.copy())
        if verdict is not None:
            return verdict
        try:
            g = np.array([float(v) for v in got])
            if g.shape != (2,):
                raise ValueError
        except (TypeError, ValueError):
            return core.not_yet("your function", f"it returned {got!r}, not two numbers")
        if not np.all(np.abs(core.angle_diff(g, (yaw, pitch))) < 1e-9):
            return core.not_yet("your function",
                                f"for d = {np.round(d, 3)} it returns ({g[0]:.3f}, {g[1]:.3f}) "
                                "rad: " + core.diagnose_vector(g, (yaw, pitch), 1e-9,
                                                               ("yaw", "pitch"), angles=True),
                                hint="pitch is positive when d points down (d_z < 0)")
    return core.right(f"your function recovers (yaw, pitch) of {n} random directions")
