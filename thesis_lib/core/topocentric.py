"""The horizontal–topocentric frame of Figure 1: look angles ↔ world vector ↔ arm pointing.

The satellite's direction from the station is given by its azimuth ``A_z`` (from north,
clockwise, towards east) and elevation ``E_l`` (above the horizon) [thesis ref. 28]. The
world frame of §4 is x north, y west, z up, so the direction is

    d = [cos E_l cos A_z, −cos E_l sin A_z, sin E_l]

and the ZYX yaw/pitch of the end-effector x axis that points along it (Eq 2.7,
:func:`thesis_lib.arm.kinematics.pointing_vector`) are ``yaw = −A_z`` (wrapped) and
``pitch = −E_l`` (pitch positive below the horizon). Radians.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["look_vector", "look_angles_of", "pointing_from_look"]


def look_vector(azimuth: float, elevation: float) -> np.ndarray:
    """Unit vector (x north, y west, z up) of azimuth/elevation, rad."""
    ce = math.cos(elevation)
    return np.array([ce * math.cos(azimuth), -ce * math.sin(azimuth), math.sin(elevation)])


def look_angles_of(d) -> tuple[float, float]:
    """Azimuth in [0, 2π) and elevation in [−π/2, π/2] of a world vector.

    Raises
    ------
    ValueError
        For a zero or vertical vector (azimuth undefined).
    """
    d = np.asarray(d, dtype=float).reshape(3)
    h = math.hypot(d[0], d[1])
    if h < 1e-12:
        raise ValueError(f"look_angles_of: vector {d} is vertical or zero, azimuth undefined")
    return math.atan2(-d[1], d[0]) % (2 * math.pi), math.atan2(d[2], h)


def pointing_from_look(azimuth: float, elevation: float) -> tuple[float, float]:
    """ZYX ``(yaw, pitch)`` of the end-effector for a look direction: ``(−A_z, −E_l)``,
    yaw wrapped to (−π, π]."""
    y = -azimuth
    y = math.atan2(math.sin(y), math.cos(y))
    if y == -math.pi:
        y = math.pi
    return y, -elevation
