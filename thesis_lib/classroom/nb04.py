"""Notebook 04 (roll, pitch and tilt-compensated yaw, thesis §3.2): widget and exercises.

Widget: board tilt sliders → how gravity splits over the three body axes (Eq 3.5) and the
roll and pitch that Eq 3.6-3.7 read back, with the vertical board (|pitch| = 90°) where roll is
undefined. The exercises go from "read a number off the widget" to "write Eq 3.6-3.7".
"""
from __future__ import annotations

import math

import numpy as np

from thesis_lib.sensors import attitude as sensors
from thesis_lib.classroom import core

__all__ = ["gravity_decomposition", "show_gravity", "make_widget", "check_ax",
           "check_gyro_divisor", "check_tilt", "GYRO_LSB_PER_DPS", "table5_text",
           "error_table_text", "show_sunsided_turns", "show_broad_trial"]

GYRO_LSB_PER_DPS = 131.0
"""MPU6050 gyro sensitivity at its default ±250 °/s range (datasheet, LSB per °/s)."""


def gravity_decomposition(roll_deg: float, pitch_deg: float) -> core.Readout:
    """Gravity on a board tilted by ``roll_deg``, ``pitch_deg`` (Eq 3.5) and its read-back.

    Returns
    -------
    Readout
        ``acc`` (3,): specific force on the body axes in units of |g| (Eq 3.5); ``norm``
        |acc| (1: Eq 3.5 only redistributes |g|); ``roll_defined`` False when the board is
        vertical (A_y = A_z = 0, Eq 3.7 has no direction to measure); ``roll_deg`` (NaN
        then) and ``pitch_deg`` read back by Eq 3.7 and Eq 3.6.
    """
    acc = sensors.accel_from_tilt(math.radians(roll_deg), math.radians(pitch_deg))
    defined = bool(math.hypot(acc[1], acc[2]) > 1e-12)
    if defined:
        roll, pitch = sensors.tilt_from_accel(acc)
    else:
        roll, pitch = float("nan"), math.copysign(math.pi / 2, -acc[0])
    return core.Readout(acc=acc, norm=float(np.linalg.norm(acc)), roll_defined=defined,
                        roll_deg=math.degrees(roll), pitch_deg=math.degrees(pitch))


def show_gravity(roll_deg: float = 25.0, pitch_deg: float = -20.0) -> core.Readout:
    """Widget view: bar chart of A_x, A_y, A_z and the angles Eq 3.6-3.7 read back."""
    import matplotlib.pyplot as plt

    out = gravity_decomposition(roll_deg, pitch_deg)
    a = out["acc"]
    fig, ax = plt.subplots(figsize=(5.5, 2.8))
    ax.bar(["$A_x$", "$A_y$", "$A_z$"], a, color=("tab:red", "tab:green", "tab:blue"))
    ax.set_ylim(-1.05, 1.05)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_ylabel("specific force [|g|]")
    back = (f"Eq 3.7 roll {out['roll_deg']:+.1f}°, Eq 3.6 pitch {out['pitch_deg']:+.1f}°"
            if out["roll_defined"] else
            f"Eq 3.6 pitch {out['pitch_deg']:+.0f}°, roll undefined ($A_y = A_z = 0$)")
    ax.set_title(f"tilt: roll {roll_deg:.0f}°, pitch {pitch_deg:.0f}° → read back: {back}",
                 fontsize=9)
    core.close_figure(fig)
    return out


def make_widget():
    """``interact`` over roll and pitch sliders (degrees; pitch reaches ±90°)."""
    from ipywidgets import FloatSlider

    return core.build_interact(
        show_gravity,
        roll_deg=FloatSlider(value=25.0, min=-180.0, max=180.0, step=5.0,
                             description="roll γ (°)", continuous_update=False),
        pitch_deg=FloatSlider(value=-20.0, min=-90.0, max=90.0, step=5.0,
                              description="pitch β (°)", continuous_update=False))


# ------------------------------------------------------------------------------- tables, plots
def table5_text() -> str:
    """Table 5 as printed, the V_os/gain its own V_max/V_min imply, and the sketch's, one line
    per axis (``sensors.table5_rows``)."""
    def f(v):
        return "     -" if v is None else f"{v:>6.0f}"

    lines = [f"{'axis':5} {'Vmax':>6} {'Vmin':>6} | printed {'Vos':>6} {'gain':>6} | from range "
             f"{'Vos':>6} {'gain':>6} | sketch {'Vos':>6} {'gain':>6}"]
    for r in sensors.table5_rows():
        lines.append(f"{r['axis']:5} {f(r['Vmax'])} {f(r['Vmin'])} |         "
                     f"{f(r['Vos_printed'])} {f(r['gain_printed'])} |            "
                     f"{f(r['Vos_from_range'])} {f(r['gain_from_range'])} |        "
                     f"{f(r['Vos_sketch'])} {f(r['gain_sketch'])}")
    return "\n".join(lines)


def error_table_text(rows: list[dict]) -> str:
    """Rows of :func:`thesis_lib.studies.acc_mag.broad_errors` as an aligned text table."""
    lines = [f"{'trial':46} {'phase':7} {'rows':>6} {'roll':>7} {'pitch':>7} {'yaw':>7}"
             "   RMS error [deg]"]
    for r in rows:
        lines.append(f"{r['trial']:46} {r['phase']:7} {r['n']:6d} {r['roll_rms_deg']:7.2f} "
                     f"{r['pitch_rms_deg']:7.2f} {r['yaw_rms_deg']:7.2f}")
    return "\n".join(lines)


def show_sunsided_turns() -> core.Readout:
    """The three sunsided turns: accelerometer/magnetometer angle vs the integrated gyro.

    Returns the swept angles at the end (degrees) of each file, sensor and gyro.
    """
    import matplotlib.pyplot as plt

    from thesis_lib.data import datasets

    cond = datasets.sunsided_conditioning()
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    out = core.Readout()
    for ax, name in zip(axes, ("rotate_x", "rotate_y", "rotate_z")):
        r = sensors.sunsided_turn_check(name, cond)
        end = np.degrees([r["sensor_angle"][-1], r["gyro_angle"][-1]])
        out[name] = end
        ax.plot(r["t"], np.degrees(r["sensor_angle"]), label=r["sensor"])
        ax.plot(r["t"], np.degrees(r["gyro_angle"]), "--", label=f"integrated gyro {r['axis']}")
        ax.set_title(f"{name}: end {end[0]:.0f}° (sensor) vs {end[1]:.0f}° (gyro)", fontsize=9)
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("swept angle [deg]")
    fig.tight_layout()
    core.close_figure(fig)
    return out


def show_broad_trial(name: str = "02_undisturbed_slow_rotation_B") -> None:
    """Roll, pitch, yaw of a BROAD trial from acc/mag (Eq 3.6, 3.7, 3.11) against its truth."""
    import matplotlib.pyplot as plt

    from thesis_lib.data import datasets

    tr = datasets.load_broad(name)
    est = sensors.broad_acc_mag_attitude(tr)
    fig, axes = plt.subplots(3, 1, figsize=(9, 6), sharex=True)
    for k, label in enumerate(("roll", "pitch", "yaw (ENU)")):
        axes[k].plot(tr.t, np.degrees(est[:, k]), lw=0.6, label="acc/mag (Eq 3.6, 3.7, 3.11)")
        axes[k].plot(tr.t, np.degrees(tr.rpy[:, k]), lw=0.8, label="optical truth")
        axes[k].set_ylabel(f"{label} [deg]")
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"BROAD {name}: attitude from accelerometer + magnetometer vs truth",
                 fontsize=10)
    fig.tight_layout()
    core.close_figure(fig)


# ------------------------------------------------------------------------------- exercises
@core.check("Set the widget to roll 0°, pitch 60° and read A_x, or use the first row "
            "of Eq 3.5.",
            "The first row of Eq 3.5 depends on the pitch only; is it a sine or a cosine?",
            "A positive pitch tips x_B below the horizon, away from the up-pointing specific "
            "force: mind the sign.")
def check_ax(answer) -> core.CheckResult:
    """Exercise 1: A_x (in |g|) of a board pitched by +60° with no roll."""
    beta = math.radians(60.0)
    want = float(sensors.accel_from_tilt(0.0, beta)[0])
    return core.check_number(answer, want, 5e-3, "A_x at β = 60°",
                             "A_x = −|g| sin β (Eq 3.5), whatever the roll and the yaw",
                             unit=" |g|",
                             mistakes=[(-want, "the size is right but the sign is not: "
                                               "Eq 3.5's first row has a minus"),
                                       (math.cos(beta), "that is a cosine (and the sign is "
                                                        "wrong); the first row has a sine"),
                                       (-math.cos(beta), "that is a cosine; the first row "
                                                         "has a sine"),
                                       (-9.81 * math.sin(beta), "that is in m/s²; the answer "
                                                                "is in units of |g|"),
                                       (9.81 * math.sin(beta), "that is in m/s², and the sign "
                                                               "is wrong")])


@core.check("131 counts are one degree per second; how many counts are one radian "
            "per second?",
            "One radian is more than one degree, so one rad/s is more counts than one °/s.",
            "1 rad = 180/π degrees.")
def check_gyro_divisor(answer) -> core.CheckResult:
    """Exercise 3: the divisor that turns MPU6050 counts into rad/s at ±250 °/s.

    Right within ±1 count/(rad/s), so ``131 * 57.3`` is right as well as ``131 * 180 / π``."""
    want = GYRO_LSB_PER_DPS * 180.0 / math.pi
    return core.check_number(answer, want, 1.0, "counts per rad/s",
                             "131 counts/(°/s) × 180/π °/rad; the sketch's 2500 makes every "
                             f"rate {want / 2500:.2f}× too large", slips=(),
                             mistakes=[(GYRO_LSB_PER_DPS, "131 gives degrees per second, while "
                                        "the filters integrate the rate into radians"),
                                       (2500.0, "that is the sketch's divisor, the one this "
                                                "section shows is wrong"),
                                       (GYRO_LSB_PER_DPS * math.pi / 180.0, "the conversion "
                                        "goes the other way: one rad/s is more counts than "
                                        "one °/s"),
                                       (1.0 / want, "that is rad/s per count; the sketch "
                                                    "divides by counts per rad/s")])


@core.check("Roll from the two axes that gravity shares when the board rolls (Eq 3.7); pitch "
            "from Eq 3.6.",
            "Use math.atan2 (right in every quadrant) for both angles.",
            "The pitch's denominator is the length of the reading in the y–z plane; its "
            "numerator has a sign (Eq 3.6).")
def check_tilt(answer, n: int = 200, seed: int | None = None) -> core.CheckResult:
    """Exercise 2: a function ``acc -> (roll, pitch)`` (rad) implementing Eq 3.6-3.7.

    Checked on ``n`` fresh random attitudes (|pitch| < 85°), the accelerometer reading made
    with ``scipy.spatial.transform.Rotation`` (independent of the library), one row at a time;
    angles compared modulo 2π."""
    from scipy.spatial.transform import Rotation

    refused = core.student_function(answer, "your tilt function")
    if refused is not None:
        return refused
    rng = np.random.default_rng(seed)
    roll = rng.uniform(-math.pi, math.pi, n)
    pitch = rng.uniform(-1.48, 1.48, n)
    yaw = rng.uniform(-math.pi, math.pi, n)
    acc = Rotation.from_euler("ZYX", np.column_stack([yaw, pitch, roll])).inv().apply(
        [0.0, 0.0, 9.81]) * rng.uniform(0.5, 2.0, (n, 1))
    for k in range(n):
        verdict, got = core.call_written(answer, "your tilt function", check_tilt.hint,
                                         acc[k].copy())
        if verdict is not None:
            return verdict
        try:
            r, p = (float(v) for v in got)
        except (TypeError, ValueError):
            return core.not_yet("your tilt function", f"it returned {got!r}, not (roll, pitch)")
        err = np.abs(core.angle_diff([r, p], [roll[k], pitch[k]]))
        if err.max() > 1e-6:
            sign = abs(p + pitch[k]) < 1e-6 and abs(pitch[k]) > 1e-3
            return core.not_yet(
                "your tilt function",
                f"for acc = {np.round(acc[k], 3)} it returned ({r:.3f}, {p:.3f}) rad: "
                + core.diagnose_vector([r, p], [roll[k], pitch[k]], 1e-6, ("roll", "pitch"),
                                       angles=True),
                hint="Eq 3.6 has −A_x in the numerator" if sign else None)
    return core.right(f"{n} random attitudes recovered; the yaw and the size of the reading "
                      "never mattered, as Eq 3.5 says")
