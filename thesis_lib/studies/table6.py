"""Table 6 of §5.4, the one study of it: the printed table, the experiment, the pointing.

:func:`load_table6` reads ``data/thesis_table6.csv`` (degrees, as printed);
:func:`table6_pointing` pushes each pose through the forward kinematics under a
:class:`Table6Convention`; :func:`table6_convention_search` ranks all 384 readings.
:func:`table6_experiment` runs the experiment on the (emulated) prototype: each pose set, the
firmware's filters settled, the host's IK sent, the servo pulses decoded. From its rows,
:func:`pointing_by_solver` re-solves the IK three ways (Appendix B + the sketch's ``int()``,
the same with rounding, converged DLS + rounding) and scores each on the true base;
:func:`theta1_insensitivity` shows why pose 4's θ1 = 70° and the emulation's point alike.
"""
from __future__ import annotations

import csv
import itertools
import math
import os
from dataclasses import dataclass

import numpy as np

from thesis_lib.arm import ik
from thesis_lib.arm.kinematics import Arm
from thesis_lib.core.angles import wrap_angle_scalar
from thesis_lib.devices.prototype import Prototype, PrototypeError, settle, wait_device
from thesis_lib.paths import DATA

__all__ = ["TABLE6_TARGET_DEG", "load_table6", "Table6Convention", "table6_pointing",
           "table6_convention_search", "table6_experiment", "lib_base", "pointing_error",
           "pointing_by_solver", "theta1_insensitivity"]

TABLE6_TARGET_DEG = (0.0, 60.0)
"""Table 6 goal as §5.4 states it: Yaw_e = 0°, Pitch_e = 60°."""


def load_table6(path: str | os.PathLike | None = None) -> dict[str, np.ndarray]:
    """Read ``data/thesis_table6.csv`` (degrees, as printed): pose, base angles, joints.

    Returns
    -------
    dict
        ``pose`` (int), ``roll_b``, ``pitch_b``, ``yaw_b``, ``theta1``, ``theta2``,
        ``theta3`` — numpy arrays in **degrees**, as the table prints them.

    Raises
    ------
    ValueError
        Naming the file, line and column of a missing or non-numeric field.
    """
    path = DATA / "thesis_table6.csv" if path is None else path
    cols = ("pose", "roll_b", "pitch_b", "yaw_b", "theta1", "theta2", "theta3")
    out: dict[str, list] = {c: [] for c in cols}
    with open(path, newline="", encoding="utf-8") as fh:
        lines = [(i + 1, ln) for i, ln in enumerate(fh) if ln.strip() and not ln.startswith("#")]
    reader = csv.reader(ln for _, ln in lines)
    header = next(reader, None)
    if header is None or tuple(h.strip() for h in header) != cols:
        raise ValueError(f"{path}: header must be {','.join(cols)}, got {header}")
    for (lineno, _), row in zip(lines[1:], reader):
        if len(row) != len(cols):
            raise ValueError(f"{path}:{lineno}: expected {len(cols)} fields, got {len(row)}")
        for c, v in zip(cols, row):
            try:
                out[c].append(int(v) if c == "pose" else float(v))
            except ValueError:
                raise ValueError(f"{path}:{lineno}: column {c!r} is not a number: {v!r}") from None
    return {c: np.array(v) for c, v in out.items()}


@dataclass(frozen=True)
class Table6Convention:
    """How Table 6's printed numbers map onto the model's inputs and outputs.

    Attributes
    ----------
    base_order : tuple of str
        Which printed column feeds (roll, pitch, yaw) of ``R_zyx``, e.g.
        ``("roll_b", "pitch_b", "yaw_b")``.
    base_sign : tuple of int
        Sign applied to each of those.
    joint_sign : tuple of int
        Sign applied to (θ1, θ2, θ3).
    pitch_sign : int
        ``Pitch_e`` printed = ``pitch_sign × β`` of Eq 2.7 (−1: the table reports elevation).
    """

    base_order: tuple[str, str, str] = ("roll_b", "pitch_b", "yaw_b")
    base_sign: tuple[int, int, int] = (1, 1, 1)
    joint_sign: tuple[int, int, int] = (1, 1, 1)
    pitch_sign: int = 1

    def pose(self, table: dict[str, np.ndarray], i: int
             ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Row ``i`` of the table read under this convention, degrees → rad at this edge.

        Returns
        -------
        theta, base : tuple of float
            Joints (θ1, θ2, θ3) and base attitude (roll, pitch, yaw) in radians, ready for
            :meth:`thesis_lib.arm.kinematics.Arm.pointing`.
        """
        base = tuple(math.radians(s * table[c][i]) for c, s in zip(self.base_order, self.base_sign))
        theta = tuple(math.radians(s * table[f"theta{j + 1}"][i])
                      for j, s in enumerate(self.joint_sign))
        return theta, base

    def describe(self) -> str:
        """One-line human description."""
        b = ", ".join(f"{'-' if s < 0 else ''}{c}" for c, s in zip(self.base_order, self.base_sign))
        j = ", ".join(f"{'-' if s < 0 else ''}θ{i + 1}" for i, s in enumerate(self.joint_sign))
        return (f"(roll, pitch, yaw) = ({b}); joints = ({j}); "
                f"Pitch_e = {'-' if self.pitch_sign < 0 else ''}β")


def table6_pointing(table: dict[str, np.ndarray] | None = None,
                    convention: Table6Convention = Table6Convention(),
                    arm: Arm | None = None) -> np.ndarray:
    """End-effector (Yaw_e, Pitch_e) in degrees of each Table 6 pose by forward kinematics.

    Base angles and joints are read under ``convention`` (degrees → rad at this edge),
    pushed through ``Arm.pointing`` (Eq 4.1 + Eq 2.7), and Pitch_e is reported as
    ``pitch_sign × β``.

    Returns
    -------
    numpy.ndarray
        (n_poses, 2): Yaw_e, Pitch_e in degrees.
    """
    tab = load_table6() if table is None else table
    arm = Arm() if arm is None else arm
    out = []
    for i in range(len(tab["pose"])):
        th, base = convention.pose(tab, i)
        y, p = arm.pointing(th, base)
        out.append((math.degrees(y), convention.pitch_sign * math.degrees(p)))
    return np.array(out)


def table6_convention_search(table: dict[str, np.ndarray] | None = None,
                             target_deg: tuple[float, float] = TABLE6_TARGET_DEG
                             ) -> list[tuple[float, Table6Convention, np.ndarray]]:
    """Try every plausible reading of Table 6 and rank them by RMS residual to the target.

    The readings: the three base columns assigned to (roll, pitch, yaw) in any order (6),
    each with either sign (8), θ1 and the pair (θ2, θ3) with either sign (4), and Pitch_e
    reported as +β or −β (2): 384 conventions.

    Returns
    -------
    list of (rms_deg, Table6Convention, residuals)
        Sorted by RMS; residuals are (n_poses, 2) computed − target, (Yaw_e, Pitch_e), in
        degrees, yaw wrapped to ±180°.
    """
    tab = load_table6() if table is None else table
    tgt = np.array(target_deg, dtype=float)
    arm = Arm()
    ranked = []
    # enumerated as (yaw, pitch, roll) slots, reversed into the (roll, pitch, yaw) fields: the
    # order of the candidates (and so of ties in the ranking) is the one this search always had
    for order in itertools.permutations(("yaw_b", "pitch_b", "roll_b")):
        for bsign in itertools.product((1, -1), repeat=3):
            for j1, j23 in itertools.product((1, -1), repeat=2):
                for psign in (1, -1):
                    conv = Table6Convention(order[::-1], bsign[::-1], (j1, j23, j23), psign)
                    res = table6_pointing(tab, conv, arm) - tgt
                    res[:, 0] = (res[:, 0] + 180.0) % 360.0 - 180.0
                    ranked.append((float(np.sqrt(np.mean(res ** 2))), conv, res))
    ranked.sort(key=lambda r: r[0])
    return ranked


def table6_experiment(proto: Prototype, table: dict | None = None,
                      target_deg: tuple[float, float] = TABLE6_TARGET_DEG, solver: str = "thesis",
                      min_settle_s: float = 6.0, **solver_kwargs) -> list[dict]:
    """The experiment of §5.4 on the emulated prototype: each Table 6 base pose is set, the
    firmware's filters settle, the host solves the IK and sends the angles, the servo pulses
    are decoded, and the end-effector pointing is computed by forward kinematics.

    Parameters
    ----------
    proto : Prototype
        An emulated prototype (the base pose is set through ``proto.twin``).
    table : dict, optional
        :func:`thesis_lib.arm.ik.load_table6` output (degrees); default the thesis's table.
    target_deg : (yaw_e, pitch_e)
        §5.4's target, degrees, pitch as an *elevation* (Table 6: Pitch_e = 60°, i.e.
        β = −60° of Eq 2.7, the reading that fits Table 6 best in
        :func:`thesis_lib.arm.ik.table6_convention_search`).
    min_settle_s : float
        Device seconds to wait at least after each pose change before judging the filters
        settled (their step response overshoots and settles in ~6 s).

    Returns
    -------
    list of dict
        One row per pose, degrees: the set base, the firmware's estimate, the joints decoded
        from the servo pulses and Table 6's joints, the pointing (yaw_e, elevation) of both by
        forward kinematics on the true base, and the pointing error of the emulated run.
    """
    if proto.twin is None:
        raise PrototypeError("table6_experiment sets the base pose through the emulated "
                             "prototype; on a real board tilt the base by hand and call point()")
    tab = load_table6() if table is None else table
    yaw_d, elev_d = (math.radians(v) for v in target_deg)
    rows = []
    for i in range(len(tab["pose"])):
        base_deg = (float(tab["roll_b"][i]), float(tab["pitch_b"][i]), float(tab["yaw_b"][i]))
        rpy = [math.radians(v) for v in base_deg]
        proto.twin.set_attitude(*rpy)
        wait_device(proto, min_settle_s)
        att, took = settle(proto)
        res = proto.point(yaw_d, -elev_d, solver=solver, **solver_kwargs)
        wait_device(proto, 0.15)                       # > 5 servo frames
        joints = proto.twin.joints_deg()
        true_base = (rpy[0], rpy[1], rpy[2])
        ye, pe = proto.arm.pointing(np.radians(joints), true_base)
        th_t = [float(tab[f"theta{j}"][i]) for j in (1, 2, 3)]
        yt, pt = proto.arm.pointing(np.radians(th_t), true_base)
        err = math.degrees(math.hypot(wrap_angle_scalar(ye - yaw_d), -pe - elev_d))
        rows.append({
            "pose": int(tab["pose"][i]),
            "roll_b": base_deg[0], "pitch_b": base_deg[1], "yaw_b": base_deg[2],
            "roll_est": math.degrees(att.roll), "pitch_est": math.degrees(att.pitch),
            "yaw_est": math.degrees(att.yaw), "settle_s": took + min_settle_s,
            "ik_converged": bool(res.ik.converged), "ik_iterations": int(res.ik.iterations),
            "theta1": joints[0], "theta2": joints[1], "theta3": joints[2],
            "thesis_theta1": th_t[0], "thesis_theta2": th_t[1], "thesis_theta3": th_t[2],
            "yaw_e": math.degrees(ye), "pitch_e": -math.degrees(pe),
            "thesis_yaw_e": math.degrees(yt), "thesis_pitch_e": -math.degrees(pt),
            "error_deg": err,
        })
    return rows


def lib_base(roll: float, pitch: float, yaw: float) -> tuple[float, float, float]:
    """A base attitude (rad) as the ``base=`` argument of ``ik`` and ``Arm.pointing``."""
    return (roll, pitch, yaw)


def pointing_error(arm, theta: np.ndarray, base: tuple, target_deg=TABLE6_TARGET_DEG) -> float:
    """Pointing error (deg) of joints ``theta`` (rad) on ``base`` against the target."""
    yaw_t, elev_t = (math.radians(v) for v in target_deg)
    ye, pe = arm.pointing(np.asarray(theta, float), base)
    return math.degrees(math.hypot(wrap_angle_scalar(ye - yaw_t), -pe - elev_t))


def pointing_by_solver(rows: list[dict], arm=None, target_deg=TABLE6_TARGET_DEG) -> list[dict]:
    """Per pose: pointing error (deg) of ``thesis_int`` (Appendix B + ``int()``),
    ``thesis_round`` and ``dls_round`` (converged solver + rounding), each solved from the
    firmware's estimate and scored on the true base."""
    arm = arm or Arm()
    goal = (math.radians(target_deg[0]), -math.radians(target_deg[1]))
    out = []
    for r in rows:
        true = lib_base(*np.radians([r["roll_b"], r["pitch_b"], r["yaw_b"]]))
        seen = lib_base(*np.radians([r["roll_est"], r["pitch_est"], r["yaw_est"]]))
        row = {"pose": r["pose"]}
        for key, solver, q in (("thesis_int", ik.solve_thesis, np.trunc),
                               ("thesis_round", ik.solve_thesis, np.round),
                               ("dls_round", ik.solve_dls, np.round)):
            th = solver(arm, goal, seen).theta
            row[key] = pointing_error(arm, np.radians(q(np.degrees(th))), true, target_deg)
        out.append(row)
    return out


def theta1_insensitivity(row: dict, thesis_theta1: float = 70.0, arm=None) -> dict:
    """Pointing (yaw_e, elevation; deg) of a pose with θ2 = θ3 = 44° and θ1 either the
    thesis's or the emulation's (``row["theta1"]``): with θ2 + θ3 ≈ 90° the arm's x axis is
    nearly along the base normal, so θ1 barely changes where it points."""
    arm = arm or Arm()
    base = lib_base(*np.radians([row["roll_b"], row["pitch_b"], row["yaw_b"]]))
    out = {}
    for key, t1 in (("thesis", thesis_theta1), ("emulated", row["theta1"])):
        ye, pe = arm.pointing(np.radians([t1, 44.0, 44.0]), base)
        out[key] = (math.degrees(ye), -math.degrees(pe))
    return out
