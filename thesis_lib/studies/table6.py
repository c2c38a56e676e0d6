"""The Table 6 check of §5.4: which reading of the printed table fits the stated target.

:func:`load_table6` reads ``data/thesis_table6.csv`` (degrees, as printed);
:func:`table6_pointing` pushes each pose through the forward kinematics under a
:class:`Table6Convention`; :func:`table6_convention_search` ranks all 384 readings.
"""
from __future__ import annotations

import csv
import itertools
import math
import os
from dataclasses import dataclass

import numpy as np

from ..kinematics import Arm
from ..paths import DATA

__all__ = ["TABLE6_TARGET_DEG", "load_table6", "Table6Convention", "table6_pointing",
           "table6_convention_search"]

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
            :meth:`thesis_lib.kinematics.Arm.pointing`.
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
