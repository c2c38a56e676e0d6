"""How precisely can the thesis's host point the arm? (§5.4, Table 6): notebook 07's study.

From the rows of :func:`thesis_lib.studies.hil.table6_experiment` (the emulated prototype's
filtered base estimate per pose), the host's IK is re-run three ways — Appendix B's solver with
the sketch's ``int()`` truncation (what the prototype does), the same with rounding, and a
converged damped-least-squares solver with rounding — and each joint set is scored by forward
kinematics on the *true* base. :func:`theta1_insensitivity` shows why Table 6's pose 4 θ1 = 70°
and the emulation's θ1 point alike.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["lib_base", "pointing_error", "pointing_by_solver", "theta1_insensitivity",
           "TARGET_DEG"]

TARGET_DEG = (0.0, 60.0)
"""§5.4's target (yaw_e, elevation), degrees; elevation 60° is β = −60° of Eq 2.7."""


def lib_base(roll: float, pitch: float, yaw: float) -> tuple[float, float, float]:
    """A base attitude (rad) as the ``base=`` argument of ``ik`` and ``Arm.pointing``."""
    return (roll, pitch, yaw)


def pointing_error(arm, theta: np.ndarray, base: tuple, target_deg=TARGET_DEG) -> float:
    """Pointing error (deg) of joints ``theta`` (rad) on ``base`` against the target."""
    from ..angles import wrap_angle_scalar

    yaw_t, elev_t = (math.radians(v) for v in target_deg)
    ye, pe = arm.pointing(np.asarray(theta, float), base)
    return math.degrees(math.hypot(wrap_angle_scalar(ye - yaw_t), -pe - elev_t))


def pointing_by_solver(rows: list[dict], arm=None, target_deg=TARGET_DEG) -> list[dict]:
    """Per pose: pointing error (deg) of ``thesis_int`` (Appendix B + ``int()``),
    ``thesis_round`` and ``dls_round`` (converged solver + rounding), each solved from the
    firmware's estimate and scored on the true base."""
    from .. import ik
    from ..kinematics import Arm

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
    from ..kinematics import Arm

    arm = arm or Arm()
    base = lib_base(*np.radians([row["roll_b"], row["pitch_b"], row["yaw_b"]]))
    out = {}
    for key, t1 in (("thesis", thesis_theta1), ("emulated", row["theta1"])):
        ye, pe = arm.pointing(np.radians([t1, 44.0, 44.0]), base)
        out[key] = (math.degrees(ye), -math.degrees(pe))
    return out
