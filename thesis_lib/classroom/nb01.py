"""Notebook 01 (rotations, Euler ZYX): the round-trip widget and the exercises' checks.

Widget: base roll/pitch/yaw sliders (degrees, the edge) → the frame after each factor of
``Rz(yaw) Ry(pitch) Rx(roll)`` (Eq 2.6) and the round trip through the extraction (Eq 2.7,
corrected), with the gimbal lock at pitch = ±90°, where only yaw ∓ roll survives.
"""
from __future__ import annotations

import math

import numpy as np

from thesis_lib.core.rotations import euler_zyx_to_matrix, matrix_to_euler_zyx, matrix_to_euler_zyx_thesis
from thesis_lib.classroom import core

__all__ = ["round_trip", "show_round_trip", "make_widget", "exact_gimbal_lock",
           "singular_cases", "random_rotations", "round_trip_error", "eq27_pitch_errors",
           "printed_pitch_error", "show_printed_pitch_error_map", "check_r31",
           "check_gimbal_roll", "check_pitch_function"]

GIMBAL_TOL_DEG = 1e-6
"""|pitch| within this of 90° counts as gimbal lock in the readout (degrees)."""


def round_trip(roll: float, pitch: float, yaw: float) -> core.Readout:
    """Build ``R = Rz(yaw) Ry(pitch) Rx(roll)``, extract the angles back, rebuild ``R``.

    Parameters
    ----------
    roll, pitch, yaw : float
        γ, β, α in rad.

    Returns
    -------
    Readout
        ``R`` (3×3); ``recovered_deg`` (roll, pitch, yaw) from :func:`matrix_to_euler_zyx`;
        ``same_angles`` (the recovered angles equal the input, modulo 360°);
        ``matrix_error`` max |R(recovered) − R|; ``gimbal_lock`` (|pitch| = 90°);
        ``determined`` / ``determined_deg`` in a lock, the only combination R fixes
        (roll − yaw at pitch +90°, roll + yaw at −90°, wrapped to (−180°, 180°]);
        ``thesis_matrix_error`` the same round trip with Eq 2.7 as printed.
    """
    R = euler_zyx_to_matrix(roll=roll, pitch=pitch, yaw=yaw)
    rpy = matrix_to_euler_zyx(R)
    back = euler_zyx_to_matrix(**rpy._asdict())
    back_t = euler_zyx_to_matrix(**matrix_to_euler_zyx_thesis(R)._asdict())
    lock = abs(abs(math.degrees(pitch)) - 90.0) < GIMBAL_TOL_DEG
    given = np.array([roll, pitch, yaw])
    got = np.array(rpy)
    same = bool(np.all(np.abs(np.angle(np.exp(1j * (got - given)))) < 1e-9))
    out = core.Readout(
        R=R,
        recovered_deg=np.degrees(got),
        same_angles=same,
        matrix_error=float(np.abs(back - R).max()),
        gimbal_lock=lock,
        thesis_matrix_error=float(np.abs(back_t - R).max()),
    )
    if lock:
        # pitch +90°: R fixes roll − yaw; pitch −90°: roll + yaw (notebook 01, gimbal lock)
        combo = roll - yaw if pitch > 0 else roll + yaw
        out["determined"] = "roll − yaw" if pitch > 0 else "roll + yaw"
        out["determined_deg"] = float(math.degrees(math.atan2(math.sin(combo), math.cos(combo))))
    return out


def show_round_trip(roll_deg: float = 20.0, pitch_deg: float = 30.0,
                    yaw_deg: float = 40.0) -> core.Readout:
    """Widget view: draw the frame after Rz, Rz·Ry, Rz·Ry·Rx and print the round trip."""
    import matplotlib.pyplot as plt

    from thesis_lib.figures.kinematics_figs import axes3d, draw_frame, equal_limits
    from thesis_lib.core.rotations import rot_x, rot_y, rot_z

    roll, pitch, yaw = (math.radians(v) for v in (roll_deg, pitch_deg, yaw_deg))
    out = round_trip(roll, pitch, yaw)
    steps = [(f"$R_z({yaw_deg:.0f}°)$", rot_z(yaw)),
             (f"$\\cdot R_y({pitch_deg:.0f}°)$", rot_z(yaw) @ rot_y(pitch)),
             (f"$\\cdot R_x({roll_deg:.0f}°)$", out["R"])]
    fig = plt.figure(figsize=(10, 3.4))
    prev = np.eye(3)
    for k, (title, R) in enumerate(steps):
        ax = axes3d(fig, 131 + k, title=title, world_labels=False)
        draw_frame(ax, np.eye(3), 1.0, None, alpha=0.15, axis_labels=False, lw=1)
        draw_frame(ax, prev, 1.0, None, alpha=0.35, axis_labels=False, lw=1.2)
        draw_frame(ax, R, 1.0, None, primes=k + 1)
        equal_limits(ax, np.array([[-1, -1, -1], [1, 1, 1]]), pad=0.0)
        ax.view_init(elev=22, azim=35)
        prev = R
    verdict = ("gimbal lock: only " + out["determined"] + " is fixed" if out["gimbal_lock"]
               else ("round trip returns the same angles" if out["same_angles"]
                     else "round trip returns other angles, same R"))
    fig.suptitle(f"(roll, pitch, yaw) back = {core.angles_text(out['recovered_deg'])}; "
                 f"{verdict}", fontsize=10)
    core.close_figure(fig)
    return out


def make_widget():
    """``interact`` over roll, pitch, yaw sliders (degrees; pitch reaches ±90°: gimbal lock)."""
    slider = core.degree_slider
    return core.build_interact(show_round_trip, roll_deg=slider("roll γ", 20.0, 180.0),
                               pitch_deg=slider("pitch β", 30.0, 90.0),
                               yaw_deg=slider("yaw α", 40.0, 180.0))


# ----------------------------------------------------------------------------- studies
def exact_gimbal_lock(sign: int, psi: float) -> np.ndarray:
    """A rotation exactly at gimbal lock: first column ``(0, 0, sign)`` (R11 = R21 = 0 exactly).

    ``sign = -1`` is pitch +90° (``R12 = sin ψ``, ψ = roll − yaw); ``sign = +1`` is pitch −90°
    (``R12 = −sin ψ``, ψ = roll + yaw). Built from its columns, not from sines of ±π/2, so the
    zeros are exact.
    """
    if sign not in (-1, 1):
        raise ValueError(f"sign must be -1 (pitch +90°) or +1 (pitch -90°), got {sign!r}")
    x = np.array([0.0, 0.0, float(sign)])
    y = np.array([math.sin(psi) if sign < 0 else -math.sin(psi), math.cos(psi), 0.0])
    return np.column_stack([x, y, np.cross(x, y)])


def singular_cases(psi: float = 0.7) -> list[dict]:
    """Both gimbal-lock cases through the thesis's Eq 2.7 and the library (two conventions).

    Returns
    -------
    list of dict
        ``R31``, ``method``, ``angles_deg`` (roll, pitch, yaw) and ``matrix_error``
        max |R(angles) − R| for each case and method.
    """
    rows = []
    for sign in (-1, 1):
        R = exact_gimbal_lock(sign, psi)
        for name, rpy in (("thesis Eq 2.7", matrix_to_euler_zyx_thesis(R)),
                          ("library, yaw = 0", matrix_to_euler_zyx(R)),
                          ("library, roll = 0", matrix_to_euler_zyx(R, zero="roll"))):
            back = euler_zyx_to_matrix(**rpy._asdict())
            rows.append({"R31": sign, "method": name, "angles_deg": np.degrees(rpy),
                         "matrix_error": float(np.abs(back - R).max())})
    return rows


def random_rotations(n: int = 2000, seed: int = 2016) -> np.ndarray:
    """``n`` rotation matrices drawn uniformly (SciPy's ``Rotation.random``), shape (n, 3, 3)."""
    from scipy.spatial.transform import Rotation

    return Rotation.random(n, random_state=seed).as_matrix()


def round_trip_error(Rs: np.ndarray) -> tuple[float, float]:
    """Max |R(euler(R)) − R| and max |angles − SciPy's ZYX angles| (rad) over the matrices."""
    from scipy.spatial.transform import Rotation

    scipy_yaw_pitch_roll = Rotation.from_matrix(Rs).as_euler("ZYX")
    err_R = err_angles = 0.0
    for R, ref in zip(Rs, scipy_yaw_pitch_roll):
        rpy = matrix_to_euler_zyx(R)
        back = euler_zyx_to_matrix(**rpy._asdict())
        err_R = max(err_R, float(np.abs(back - R).max()))
        err_angles = max(err_angles, float(np.abs(np.subtract(rpy[::-1], ref)).max()))
    return err_R, err_angles


def eq27_pitch_errors(Rs: np.ndarray, variant: str = "eq2.7") -> np.ndarray:
    """|β(thesis extraction) − β| in rad for each matrix (``variant`` "eq2.7" or "appendix_b")."""
    return np.array([abs(matrix_to_euler_zyx_thesis(R, variant).pitch - matrix_to_euler_zyx(R).pitch)
                     for R in Rs])


def printed_pitch_error(pitch: float, roll: float, yaw: float = 0.0) -> float:
    """|β(Eq 2.7 as printed) − β| (rad) for the rotation with these angles (rad)."""
    R = euler_zyx_to_matrix(roll=roll, pitch=pitch, yaw=yaw)
    return abs(matrix_to_euler_zyx_thesis(R, "eq2.7").pitch - pitch)


def show_printed_pitch_error_map(n_pitch: int = 179, n_roll: int = 181):
    """Map of the printed Eq 2.7's pitch error over pitch ∈ (−89°, 89°), roll ∈ [−180°, 180°].

    Returns the figure and the grid maximum (degrees).
    """
    import matplotlib.pyplot as plt

    pitch_deg, roll_deg = np.meshgrid(np.linspace(-89, 89, n_pitch), np.linspace(-180, 180, n_roll))
    err = np.degrees(np.vectorize(printed_pitch_error)(np.radians(pitch_deg), np.radians(roll_deg)))
    fig, ax = plt.subplots(figsize=(7, 4))
    mesh = ax.pcolormesh(pitch_deg, roll_deg, err, shading="auto", cmap="magma")
    fig.colorbar(mesh, label="|β(Eq 2.7 printed) − β| (deg)")
    ax.set(xlabel="true pitch β (deg)", ylabel="roll γ (deg)",
           title="Eq 2.7 as printed: pitch error (zero only where |tan β| = |sin γ|)")
    return fig, float(err.max())


# ----------------------------------------------------------------------------- exercises
@core.check("Eq 2.6: the bottom-left entry of Rz(α)Ry(β)Rx(γ) depends on β only.",
            "Multiply out only the last row of Rz(α)Ry(β)Rx(γ): Rz leaves the third row alone.",
            "The third row of Ry(β) is (−sin β, 0, cos β); what does Rx(γ) do to its first "
            "entry?")
def check_r31(answer) -> core.CheckResult:
    """Exercise 1: the entry R31 of Eq 2.6 for pitch β = 30° (any yaw, roll)."""
    beta = math.radians(30.0)
    return core.check_number(answer, -math.sin(beta), 1e-3, "R31 at β = 30°",
                             "R31 = −sin β (Eq 2.6), the same for every yaw and roll",
                             mistakes=[(math.cos(beta), "that is a cosine; R31 is a sine "
                                                        "of β (mind its sign)"),
                                       (-math.cos(beta), "that is a cosine; R31 is a sine "
                                                         "of β")])


@core.check("Set pitch to +90° in the widget and move yaw and roll together.",
            "At β = +90° the matrix keeps only one combination of roll and yaw; the library "
            "sets yaw = 0, so roll must carry that combination alone.",
            "Is that combination a sum or a difference? Move roll and yaw by the same amount "
            "and watch whether R changes.")
def check_gimbal_roll(answer) -> core.CheckResult:
    """Exercise 2: R for roll 50°, pitch +90°, yaw 30°; the library sets yaw = 0 — which roll?

    Any angle equal modulo 360° is right."""
    R = euler_zyx_to_matrix(roll=math.radians(50.0), pitch=math.pi / 2, yaw=math.radians(30.0))
    expected = math.degrees(matrix_to_euler_zyx(R).roll)
    return core.check_number(answer, expected, 0.05, "roll returned at pitch +90°",
                             "at β = +90° R fixes only roll − yaw = 50° − 30°; with yaw set "
                             "to 0 the roll carries all of it", unit="°", period=360.0,
                             mistakes=[(50.0, "that is the roll you started from; with yaw "
                                              "forced to 0 the roll changes"),
                                       (80.0, "at β = +90° the matrix does not keep roll + "
                                              "yaw"), (30.0, "that is the yaw")])


@core.check("atan2(−R31, c) with c = cos β ≥ 0: which entries of R give cos β whatever the "
            "roll and the yaw?",
            "Row 3 of Eq 2.6 is (−sin β, cos β sin γ, cos β cos γ): its last two entries give "
            "cos β by Pythagoras.",
            "Eq 2.7 as printed puts R31 and R33 under the root, which is right only at roll 0 "
            "(the erratum); Appendix B's code uses the other pair.")
def check_pitch_function(answer, n: int = 200, seed: int | None = None) -> core.CheckResult:
    """Exercise 3: a function ``R -> pitch`` (rad), right for every rotation (not Eq 2.7's).

    Checked on ``n`` fresh random rotations (``seed`` for tests), the matrix made from its
    angles here with numpy; the pitch it was made from is the reference."""
    refused = core.student_function(answer, "your pitch function")
    if refused is not None:
        return refused
    rng = np.random.default_rng(seed)
    worst_roll = None
    for roll, pitch, yaw in zip(rng.uniform(-math.pi, math.pi, n),
                                rng.uniform(-1.5, 1.5, n), rng.uniform(-math.pi, math.pi, n)):
        cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                                  math.sin(pitch), math.cos(yaw), math.sin(yaw))
        R = np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                      [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                      [-sp, cp * sr, cp * cr]])
        verdict, got = core.call_written(answer, "your pitch function", check_pitch_function.hint,
                                         R.copy())
        if verdict is not None:
            return verdict
        try:
            err = abs(float(got) - pitch)
        except (TypeError, ValueError):
            return core.not_yet("your pitch function", f"it returned {got!r}, not a number")
        if not err < 1e-9:
            if abs(-float(got) - pitch) < 1e-9:
                return core.not_yet("your pitch function", "the sign of the pitch is wrong")
            if abs(math.radians(float(got)) - pitch) < 1e-9:
                return core.not_yet("your pitch function", "it returns degrees; the pitch "
                                    "must be in radians")
            if worst_roll is None or abs(roll) > abs(worst_roll):
                worst_roll = roll
    if worst_roll is None:
        return core.right(f"pitch recovered for {n} random rotations")
    return core.not_yet("your pitch function",
                        f"it is wrong for some rotations, e.g. at roll {math.degrees(worst_roll):.0f}°:"
                        " what you put under the square root depends on the roll, cos β does "
                        "not")
