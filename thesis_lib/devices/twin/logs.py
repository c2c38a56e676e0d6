"""The emulated prototype's logs: servo events, the servo log, the truth log, the cycle profile.

Plain readers and records (no process): what :class:`thesis_lib.devices.twin.harness.Twin`
and the ``--servo-log`` / ``--truth-log`` files of ``python -m thesis_lib.twin`` carry.

Firmware: `firmware/twin/twin.c` (the log writers)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["ServoEvent", "TruthLog", "Profile", "read_truth_log", "read_servo_log"]


@dataclass(frozen=True)
class ServoEvent:
    """A change of a servo's pulse width seen by the harness (emulated time)."""

    t: float
    """Emulated time of the pulse's rising edge, s since the harness started."""
    channel: int
    """Servo 1, 2 or 3 (pins 9, 10, 11)."""
    width_us: float
    joint_deg: float
    wall: float
    """``time.monotonic()`` when the host received the event."""


@dataclass
class TruthLog:
    """What the emulated prototype knows and a real one does not (arrays over time, or scalars
    for :meth:`Twin.truth`): angles in radians, times in emulated seconds."""

    t: np.ndarray
    commanded: np.ndarray
    """(N, 3) joint angles the servos were last sent (from the pulse widths)."""
    actual: np.ndarray
    """(N, 3) joint angles of the HS-422 models."""
    base: np.ndarray
    """(N, 3) true base attitude (roll, pitch, yaw); NaN while raw counts are replayed."""
    pointing: np.ndarray
    """(N, 2) the arm's actual pointing (yaw_e, elevation) on the true base."""
    error: np.ndarray
    """(N,) angle between that pointing and the target (NaN without a target)."""
    targets: list = field(default_factory=list)
    """``(t, yaw_e, elevation)`` of every target set (from the log)."""


def read_truth_log(path) -> TruthLog:
    """Load a ``--truth-log`` file (degrees on disk, radians here).

    Raises
    ------
    ValueError
        Naming the file and line of a row without the 13 fields.
    """
    rows, targets = [], []
    text = Path(path).read_text()
    lines = text.split("\n")[:-1]            # a last line still being written is left out
    for lineno, line in enumerate(lines, 1):
        if line.startswith("# target "):
            f = line.split()
            targets.append((float(f[5].split("=")[1]), math.radians(float(f[2])),
                            math.radians(float(f[3]))))
            continue
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        if len(f) != 13:
            raise ValueError(f"{path}:{lineno}: expected 13 fields (t cmd1..3 act1..3 roll "
                             f"pitch yaw yaw_e elev err_deg), found {len(f)}")
        rows.append([float(x) for x in f])
    a = np.array(rows, dtype=float).reshape(-1, 13)
    r = np.radians
    return TruthLog(a[:, 0], r(a[:, 1:4]), r(a[:, 4:7]), r(a[:, 7:10]), r(a[:, 10:12]),
                 r(a[:, 12]), targets)


@dataclass
class Profile:
    """Cycles per GPIOR0 phase and per loop iteration, from the firmware's markers."""

    loops: int
    loop_mean: float
    loop_min: int
    loop_max: int
    phases: dict[str, dict[str, float]] = field(default_factory=dict)
    """``{name: {"n", "total", "mean", "min", "max"}}`` in CPU cycles (16 per µs)."""

    def per_loop(self) -> dict[str, float]:
        """Mean cycles each phase takes per loop iteration (total / loops)."""
        n = max(self.loops, 1)
        return {k: v["total"] / n for k, v in self.phases.items()}


def read_servo_log(path) -> dict[str, np.ndarray]:
    """Load a servo log: ``t`` (rise, s), ``servo`` (1–3), ``width_us``, ``joint_deg``,
    ``period_us`` arrays; reset lines are skipped (their times in ``resets``)."""
    rows, resets = [], []
    with open(path) as fh:
        for lineno, line in enumerate(fh, 1):
            if line.startswith("# reset at t="):
                resets.append(float(line.split("=")[1].split()[0]))
                continue
            if line.startswith("#") or not line.strip():
                continue
            f = line.split()
            if len(f) != 6:
                raise ValueError(f"{path}:{lineno}: expected 6 fields "
                                 "(t_rise_s servo width_us servo_deg joint_deg period_us), "
                                 f"found {len(f)}")
            rows.append([float(x) for x in f])
    a = np.array(rows).reshape(-1, 6)
    return {"t": a[:, 0], "servo": a[:, 1].astype(int), "width_us": a[:, 2],
            "joint_deg": a[:, 4], "period_us": a[:, 5], "resets": np.array(resets)}
