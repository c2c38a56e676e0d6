"""How the GY-87's inertial sensors sense (§3.1, Figures 9 and 10): physics models.

* :func:`accelerometer_response` — a proof mass on a spring per axis (the thesis: a mass on a
  piezoelectric crystal, whose force is proportional to the acceleration). A body at rest
  measures the *specific force* ``f = Rᵀ [0, 0, g]`` (up, in body axes: the crystal pushes the
  mass up against gravity); the mass sags by ``x = −m f / k`` and the crystal carries
  ``F = m f``. The three components are the decomposition of Figure 11 (Eq 3.5–3.7).
* :func:`vibratory_gyro` — the linear-vibration MEMS gyroscope: two proof masses driven in
  anti-phase along the drive axis; a rate Ω about the normal axis gives each a Coriolis
  acceleration ``−2 Ω × v`` (Eq 3.1, magnitude ``2Ωv``) along the sense axis, opposite for
  the two masses, so the *difference* of their sense displacements (the differential
  capacitance) is proportional to Ω, while an external linear acceleration moves both the
  same way and cancels. The sense dynamics (mass–spring–damper) are integrated exactly
  (:func:`scipy.signal.lsim`) and the difference is demodulated with the drive velocity.

Units SI; the MEMS parameters are round illustrative values (kHz drive, µm amplitude), not
the MPU6050's undisclosed design.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from thesis_lib.core.hardware import STANDARD_GRAVITY

__all__ = ["G", "accelerometer_response", "GyroParams", "GyroRun", "vibratory_gyro"]

G = STANDARD_GRAVITY
"""Standard gravity, m/s² (:data:`thesis_lib.core.hardware.STANDARD_GRAVITY`)."""


def accelerometer_response(R, *, mass: float = 1e-9, stiffness: float = 1.0,
                           g: float = G) -> dict[str, np.ndarray]:
    """Static response of a three-axis proof-mass accelerometer at rest with attitude ``R``.

    Parameters
    ----------
    R : array_like
        3×3 rotation body → world (world z up), e.g.
        :func:`thesis_lib.core.rotations.euler_zyx_to_matrix`.
    mass, stiffness : float
        Proof mass (kg) and spring stiffness (N/m) of each axis.

    Returns
    -------
    dict
        ``specific_force`` (m/s², body axes; ``|f| = g``), ``g_units`` (f / g, what Eq 3.6/3.7
        take), ``deflection`` (m, the mass's displacement relative to the housing, ``−m f/k``)
        and ``force`` (N, what each crystal carries, ``m f``).
    """
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3):
        raise ValueError(f"accelerometer_response: R must be 3x3, got {R.shape}")
    if not (mass > 0 and stiffness > 0):
        raise ValueError(f"accelerometer_response: mass and stiffness must be > 0, got "
                         f"{mass!r}, {stiffness!r}")
    f = R.T @ np.array([0.0, 0.0, g])
    return {"specific_force": f, "g_units": f / g, "deflection": -mass * f / stiffness,
            "force": mass * f}


@dataclass(frozen=True)
class GyroParams:
    """A linear-vibration MEMS gyroscope (two masses, drive along x, sense along y, Ω about z)."""

    drive_hz: float = 1000.0
    drive_amplitude: float = 5e-6
    """Drive displacement amplitude X0, m."""
    sense_hz: float = 1100.0
    """Natural frequency of the sense mode."""
    sense_q: float = 20.0
    gap: float = 2e-6
    """Rest gap of each sense capacitor, m."""
    c0: float = 1e-13
    """Rest capacitance of each sense capacitor, F."""


@dataclass
class GyroRun:
    t: np.ndarray
    rate: np.ndarray
    """Applied Ω(t), rad/s."""
    accel: np.ndarray
    """Applied linear acceleration along the sense axis, m/s²."""
    drive_velocity: np.ndarray
    """Velocity of mass 1 along x (mass 2 has the opposite), m/s."""
    y1: np.ndarray
    y2: np.ndarray
    """Sense-axis displacements of the two masses, m."""
    delta_c: np.ndarray
    """Differential capacitance ``C(y1) − C(y2)`` (parallel plates, gap − y), F."""
    rate_estimate: np.ndarray
    """Ω recovered from ``y1 − y2`` by synchronous demodulation (average over the last drive
    period)."""
    params: GyroParams


def _sense_response(params: GyroParams, t: np.ndarray, forcing: np.ndarray) -> np.ndarray:
    from scipy import signal

    ws = 2 * math.pi * params.sense_hz
    sys = signal.lti([1.0], [1.0, ws / params.sense_q, ws * ws])
    _, y, _ = signal.lsim(sys, forcing, t)
    return y


def vibratory_gyro(rate: Callable[[np.ndarray], np.ndarray], accel: Callable[[np.ndarray],
                   np.ndarray] | None = None, *, duration: float = 0.06,
                   params: GyroParams = GyroParams(), samples_per_cycle: int = 40) -> GyroRun:
    """Simulate the two-mass vibratory gyroscope under a rate Ω(t) and a sense-axis
    acceleration a(t).

    Each mass obeys ``ÿ + (ω_s/Q) ẏ + ω_s² y = a_c + a``, with the Coriolis acceleration of
    mass 1 ``a_c = −2 Ω v`` (the y component of ``−2 Ω ẑ × v x̂``) and of mass 2 ``+2 Ω v``
    (it moves the other way). Ω is recovered from ``y1 − y2``: multiplied by the drive
    velocity's phase-shifted reference (the sense mode's phase at the drive frequency),
    averaged over one drive period, divided by the known gain ``4 X0 ω_d |H(ω_d)|``.

    Parameters
    ----------
    rate, accel : callable
        ``t → Ω(t)`` (rad/s) and ``t → a(t)`` (m/s², default 0).
    """
    p = params
    wd = 2 * math.pi * p.drive_hz
    n = int(round(duration * p.drive_hz * samples_per_cycle))
    t = np.arange(n) / (p.drive_hz * samples_per_cycle)
    om = np.asarray(rate(t), dtype=float) * np.ones_like(t)
    acc = (np.asarray(accel(t), dtype=float) * np.ones_like(t)) if accel else np.zeros_like(t)
    v = p.drive_amplitude * wd * np.cos(wd * t)          # x1 = X0 sin(ωd t)
    y1 = _sense_response(p, t, -2 * om * v + acc)
    y2 = _sense_response(p, t, +2 * om * v + acc)
    cap = lambda y: p.c0 * p.gap / (p.gap - y)          # noqa: E731
    dc = cap(y1) - cap(y2)
    # synchronous demodulation of y1 - y2 = -4 Ω X0 ωd |H| cos(ωd t + φ)
    ws = 2 * math.pi * p.sense_hz
    H = 1.0 / complex(ws * ws - wd * wd, wd * ws / p.sense_q)
    ref = np.cos(wd * t + np.angle(H))
    k = samples_per_cycle
    prod = (y1 - y2) * ref
    avg = np.convolve(prod, np.ones(k) / k)[:len(t)]     # trailing one-period average
    est = -2.0 * avg / (4 * p.drive_amplitude * wd * abs(H))
    return GyroRun(t, om, acc, v, y1, y2, dc, est, p)
