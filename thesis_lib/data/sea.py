"""Ship motion at sea: a seeded wave record and the roll, pitch and yaw it gives a small vessel.

**Synthetic** (a model, not a measurement): every record here is made by a seeded random-phase
synthesis, so a seed and the parameters reproduce it exactly.

Waves. The JONSWAP spectrum (Hasselmann et al. 1973, in the form used by e.g. MHKiT and DNV-RP-
C205 §3.5.5) in Hz::

    S(f) = (1 − 0.287 ln γ) · (5/16) · Hs² · fp⁴ · f⁻⁵ · exp(−1.25 (fp/f)⁴) · γ^r,
    r = exp(−(f − fp)² / (2 σ² fp²)),  σ = 0.07 (f ≤ fp), 0.09 (f > fp)

with γ = 1 the Pierson–Moskowitz spectrum. The record is ``η(t) = Σ aᵢ cos(2π fᵢ t + εᵢ)``,
``aᵢ = √(2 S(fᵢ) Δf)``, εᵢ uniform in [0, 2π), fᵢ drawn uniformly inside each of
``n_components`` equal bins of [0.5 fp, 5 fp] (a random frequency per bin: the sum does not
repeat, and its spectrum is the formula's). ``4·std(η)`` is Hs (the spectral Hs = 4√m0).

Motions. Long-crested waves come from ``heading_to_waves_deg`` off the bow (0 head seas, 90 beam
seas from starboard, 180 following). Each component meets the ship at the encounter frequency
``ω_e = ω + k U cos μ`` (deep water ``k = ω²/g``, speed U) with wave slope ``k a``. Roll and
pitch are the responses of damped second-order systems to the effective wave slope (the
Froude–Krylov "wave slope" approximation for a vessel small against the waves, e.g. Lloyd 1989
§7, Fossen 2011 §8)::

    φ̈ + 2 ζ_φ ω_φ φ̇ + ω_φ² φ = ω_φ² · k a sin μ · F(k B sin μ / 2) · sin(ω_e t + ε)
    θ̈ + 2 ζ_θ ω_θ θ̇ + ω_θ² θ = ω_θ² · k a cos μ · F(k L cos μ / 2) · sin(ω_e t + ε)

with ``F(x) = |sin x / x|`` the averaging of the slope over the beam B / length L (short waves
cancel). Each component's steady-state response is added exactly (no time stepping), so
``attitude(t)`` can be evaluated at any times, and its spectrum is ``|H|² · (slope)² · S``.

Yaw: the ship holds ``heading_deg`` with an autopilot; the residual heading error is the
response of the closed loop (a Nomoto first-order ship under a PD autopilot is a damped second-
order system, Fossen 2011 §15.2) to the wave yaw moment (taken ∝ the wave slope · sin 2μ,
``yaw_wave_gain``) and to a broadband steering disturbance whose RMS heading error is
``yaw_noise_deg``.

Vessel defaults (:class:`Vessel`): a 30 m vessel, beam 8 m, draught 3 m, GM 1.0 m. Roll natural
period from the IMO Intact Stability Code 2008 (Part A §2.3, "weather criterion")
``T = 2 C B / √GM``, ``C = 0.373 + 0.023 B/d − 0.043 L/100`` → 6.7 s; roll damping ratio 0.08
(small craft without bilge keels or stabilisers are lightly damped, ζ ≈ 0.05–0.1: Himeno 1981,
Fossen 2011 §8.2); pitch natural period 4.0 s with ζ = 0.35 (pitch is strongly damped,
ζ ≈ 0.3–0.5, and close to the heave period: Lloyd 1989 §8); autopilot closed loop 20 s,
ζ = 0.8, heading-error noise 0.5° RMS (typical heading-keeping performance, Fossen 2011 §15).
These are typical values, not a particular ship.

Sea states (:data:`SEA_STATES`): the WMO sea-state code (WMO-No. 306, code table 3700; e.g.
Tupper, *Introduction to Naval Architecture*, Table 5.4) gives Hs ranges; the Hs and peak
periods used for codes 2–6 are the means and most probable modal periods of the open-ocean
North Atlantic table of Bales, Lee & Voelker (1981, DTNSRDC/SPD-0919-01, the NATO STANAG 4194
environment), as they are commonly reproduced (quoted, not re-derived here).

Translations (six degrees of freedom, :meth:`ShipMotion.position`). The same wave components
move the ship's *motion centre* (the point the roll and pitch turn about). Each component's
response amplitude operator (RAO, displacement per metre of wave amplitude) is stated here;
they are the textbook shapes for a vessel small against the waves (e.g. Journée & Massie,
*Offshore Hydromechanics*, 2001, ch. 6: heave and surge RAOs tend to 1 in long waves and fall
off where the waves are short against the hull), not a particular hull::

    heave  z = Σ a · F_L F_B · |H_z| cos(ω_e t + ε + ∠H_z)
    surge  x = Σ a · (−cos μ) F_L · g_h · sin(ω_e t + ε)
    sway   y = Σ a · (+sin μ) F_B · g_h · sin(ω_e t + ε)

with ``F_L = F(k L cos μ / 2)``, ``F_B = F(k B sin μ / 2)`` as above, ``H_z`` a damped
second-order response (heave natural period 4.0 s, ζ = 0.3: a 30 m × 8 m × 3 m hull with
block coefficient 0.5, waterplane coefficient 0.75 and a heave added mass equal to its mass,
``T = 2π √((m + a₃₃)/(ρ g A_wp))`` ≈ 4.0 s; heave is strongly damped, ζ ≈ 0.2–0.4) and
``g_h = 1``: horizontally the hull follows the surface water particles' orbit (displacement
``a sin(ω t + ε)`` along the direction the waves travel, deep water), averaged over its length
and beam. Surge and sway are along the ship's mean heading (x forward, y to port) and
:meth:`~ShipMotion.position` returns them turned into the world frame (x north, y west, z up).
The parameters are :class:`Translation`.

What an accelerometer reads (:meth:`ShipMotion.specific_force`): at a point ``r`` (body frame,
m) from the motion centre, the rigid-body relation

    f = Rᵀ (a_c − g) + α × r + ω × (ω × r),   g = (0, 0, −9.80665) m/s²

with ``a_c`` the motion centre's acceleration (world frame), ``R`` the ZYX body → world matrix,
``ω`` the body-frame rate (:meth:`~ShipMotion.angular_rate`) and ``α`` its derivative. Every
term is evaluated analytically: each component's response is a sinusoid, so its first and
second derivatives are sums too (no differencing). At rest ``f = (0, 0, +g)``.

The datasheet test motion (:meth:`ShipMotion.envelope`, :class:`SinusoidalMotion`): roll,
pitch, yaw, heave, surge and sway as single sinusoids, the "ship motion" specification of
stabilised marine antenna datasheets.

Scenario files (:meth:`ShipMotion.write_scenario`) are what the emulated prototype plays
(``firmware/twin``, ``--scenario``): rows ``t roll pitch yaw`` in s and degrees, linear
interpolation between rows, ``#`` comments; with a lever arm (``lever_arm_m=``, CLI
``--lever-arm X,Y,Z``) six more columns ``fx fy fz`` (the specific force at the sensor, body
frame, m/s²) and ``wx wy wz`` (body rates, rad/s), which the emulated GY-87 then plays instead
of "at rest". ``python -m thesis_lib.sea --help``.

Firmware: `firmware/twin/gy87.c` (plays the scenario)
"""
from __future__ import annotations

import argparse
import warnings
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from thesis_lib.core.hardware import STANDARD_GRAVITY

__all__ = ["G", "jonswap", "SeaState", "SEA_STATES", "Vessel", "imo_roll_period",
           "second_order", "ShipMotion", "for_sea_state", "main", "Translation",
           "SinusoidalMotion", "ENVELOPE", "rigid_body_specific_force", "SCENARIO_COLUMNS_6DOF"]

G = STANDARD_GRAVITY
"""Standard gravity, m/s² (:data:`thesis_lib.core.hardware.STANDARD_GRAVITY`)."""


def jonswap(f, hs_m: float, tp_s: float, gamma: float = 3.3):
    """JONSWAP variance spectrum S(f), m²/Hz (γ = 1: Pierson–Moskowitz). ``f`` in Hz, > 0."""
    if not (hs_m > 0 and tp_s > 0 and gamma >= 1):
        raise ValueError(f"jonswap: need hs_m > 0, tp_s > 0, gamma >= 1; got {hs_m}, {tp_s}, "
                         f"{gamma}")
    f = np.asarray(f, dtype=float)
    fp = 1.0 / tp_s
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        sigma = np.where(f <= fp, 0.07, 0.09)
        r = np.exp(-((f - fp) ** 2) / (2.0 * sigma ** 2 * fp ** 2))
        s = ((1.0 - 0.287 * math.log(gamma)) * (5.0 / 16.0) * hs_m ** 2 * fp ** 4 * f ** -5.0
             * np.exp(-1.25 * (fp / f) ** 4) * gamma ** r)
    return np.where(f > 0, s, 0.0)


@dataclass(frozen=True)
class SeaState:
    """One row of the sea-state table."""

    code: int
    """WMO sea-state code."""
    name: str
    hs_range_m: tuple[float, float]
    """WMO code 3700 range of the significant wave height."""
    hs_m: float
    """Significant wave height used (Bales et al. 1981 mean)."""
    tp_s: float
    """Peak (modal) period used (Bales et al. 1981 most probable)."""


SEA_STATES: dict[int, SeaState] = {
    2: SeaState(2, "smooth (wavelets)", (0.1, 0.5), 0.3, 7.5),
    3: SeaState(3, "slight", (0.5, 1.25), 0.88, 7.5),
    4: SeaState(4, "moderate", (1.25, 2.5), 1.88, 8.8),
    5: SeaState(5, "rough", (2.5, 4.0), 3.25, 9.7),
    6: SeaState(6, "very rough", (4.0, 6.0), 5.0, 12.4),
}
"""Sea states 2–6: WMO code Hs ranges, Hs and Tp from Bales, Lee & Voelker (1981)."""


def imo_roll_period(beam_m: float, draught_m: float, length_m: float, gm_m: float) -> float:
    """Roll natural period, s: IMO IS Code 2008 ``T = 2 C B / √GM``,
    ``C = 0.373 + 0.023 B/d − 0.043 L/100``."""
    if min(beam_m, draught_m, length_m, gm_m) <= 0:
        raise ValueError("imo_roll_period: beam, draught, length and GM must be > 0")
    c = 0.373 + 0.023 * beam_m / draught_m - 0.043 * length_m / 100.0
    return 2.0 * c * beam_m / math.sqrt(gm_m)


@dataclass(frozen=True)
class Vessel:
    """Motion parameters of the vessel (defaults: a 30 m small vessel; sources in the module
    docstring)."""

    length_m: float = 30.0
    beam_m: float = 8.0
    draught_m: float = 3.0
    gm_m: float = 1.0
    roll_period_s: float | None = None
    """Roll natural period; None: :func:`imo_roll_period` of the dimensions (6.7 s)."""
    roll_damping: float = 0.08
    pitch_period_s: float = 4.0
    pitch_damping: float = 0.35
    yaw_period_s: float = 20.0
    """Natural period of the heading-keeping closed loop (ship + autopilot)."""
    yaw_damping: float = 0.8
    yaw_noise_deg: float = 0.5
    """RMS heading error from the broadband steering disturbance."""
    yaw_wave_gain: float = 0.3
    """Heading response to the wave slope (rad per rad of slope · sin 2μ), quasi-static."""

    @property
    def roll_tn(self) -> float:
        return (imo_roll_period(self.beam_m, self.draught_m, self.length_m, self.gm_m)
                if self.roll_period_s is None else float(self.roll_period_s))


@dataclass(frozen=True)
class Translation:
    """Heave, surge and sway response of the motion centre (sources in the module docstring)."""

    heave_period_s: float = 4.0
    """Heave natural period (30 m × 8 m × 3 m hull, added mass = mass)."""
    heave_damping: float = 0.3
    horizontal_gain: float = 1.0
    """Surge and sway per metre of the surface particles' orbital displacement (1: follow it)."""


SCENARIO_COLUMNS_6DOF = ("t_s", "roll_deg", "pitch_deg", "yaw_deg", "fx_m_s2", "fy_m_s2",
                         "fz_m_s2", "wx_rad_s", "wy_rad_s", "wz_rad_s")
"""Columns of a six-degree-of-freedom scenario file (the first four are the old format)."""


def _zyx(att: np.ndarray) -> np.ndarray:
    """(N, 3, 3) ``Rz(yaw) Ry(pitch) Rx(roll)`` (body → world) of (N, 3) roll, pitch, yaw."""
    cr, sr = np.cos(att[:, 0]), np.sin(att[:, 0])
    cp, sp = np.cos(att[:, 1]), np.sin(att[:, 1])
    cy, sy = np.cos(att[:, 2]), np.sin(att[:, 2])
    return np.stack([
        np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], axis=-1),
        np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], axis=-1),
        np.stack([-sp, cp * sr, cp * cr], axis=-1)], axis=1)


def _body_rates(att, d, dd):
    """Body rate ω and its derivative α (N, 3) from ZYX angles and their first and second time
    derivatives: ``ω = (φ̇ − ψ̇ sθ, θ̇ cφ + ψ̇ cθ sφ, −θ̇ sφ + ψ̇ cθ cφ)``, differentiated."""
    ph, th = att[:, 0], att[:, 1]
    dph, dth, dps = d[:, 0], d[:, 1], d[:, 2]
    ddph, ddth, ddps = dd[:, 0], dd[:, 1], dd[:, 2]
    cf, sf, ct, st = np.cos(ph), np.sin(ph), np.cos(th), np.sin(th)
    w = np.column_stack([dph - dps * st, dth * cf + dps * ct * sf, -dth * sf + dps * ct * cf])
    a = np.column_stack([
        ddph - ddps * st - dps * dth * ct,
        ddth * cf - dth * dph * sf + ddps * ct * sf - dps * dth * st * sf + dps * dph * ct * cf,
        -ddth * sf - dth * dph * cf + ddps * ct * cf - dps * dth * st * cf - dps * dph * ct * sf])
    return w, a


def rigid_body_specific_force(R: np.ndarray, acc_world: np.ndarray, omega: np.ndarray,
                              alpha: np.ndarray, lever_arm_m=(0.0, 0.0, 0.0)) -> np.ndarray:
    """``f = Rᵀ (a_c − g) + α × r + ω × (ω × r)`` (N, 3) m/s², body frame, with ``g`` =
    (0, 0, −G): what an accelerometer at ``lever_arm_m`` (body frame, m, from the motion
    centre) reads; ``R`` (N, 3, 3) body → world, ``acc_world`` the motion centre's
    acceleration, ``omega``/``alpha`` the body rate and its derivative."""
    r = np.asarray(lever_arm_m, dtype=float).reshape(3)
    if not np.all(np.isfinite(r)):
        raise ValueError(f"specific_force: lever_arm_m must be 3 finite numbers, got {lever_arm_m!r}")
    ag = np.asarray(acc_world, dtype=float) - np.array([0.0, 0.0, -G])
    f = np.einsum("nji,nj->ni", R, ag)
    rr = np.broadcast_to(r, omega.shape)
    return f + np.cross(alpha, rr) + np.cross(omega, np.cross(omega, rr))


class _RigidBody:
    """Six-degree-of-freedom evaluation shared by :class:`ShipMotion` and
    :class:`SinusoidalMotion`; a subclass provides ``_kinematics(t)`` →
    ``(att, datt, ddatt, pos, acc)``, each (N, 3): ZYX angles (rad) and their first and second
    time derivatives, the motion centre's world position (m) and acceleration (m/s²)."""

    def _kinematics(self, t: np.ndarray):      # pragma: no cover - provided by subclasses
        raise NotImplementedError

    def position(self, t) -> np.ndarray:
        """(N, 3) m: the motion centre's surge, sway and heave turned into the world frame
        (x north, y west, z up) at times ``t`` (s)."""
        return self._kinematics(self._times(t))[3]

    def acceleration(self, t) -> np.ndarray:
        """(N, 3) m/s²: the motion centre's acceleration, world frame (analytic)."""
        return self._kinematics(self._times(t))[4]

    def angular_rate(self, t) -> np.ndarray:
        """(N, 3) rad/s: the body-frame angular velocity (from the ZYX angles and their
        analytic derivatives)."""
        att, d, dd, _, _ = self._kinematics(self._times(t))
        return _body_rates(att, d, dd)[0]

    def specific_force(self, t, lever_arm_m=(0.0, 0.0, 0.0)) -> np.ndarray:
        """(N, 3) m/s², body frame: what an accelerometer fixed at ``lever_arm_m`` (x forward,
        y to port, z up, m, from the motion centre) reads; ``(0, 0, +g)`` at rest
        (:func:`rigid_body_specific_force`, every term analytic)."""
        return self.imu(t, lever_arm_m)[0]

    def scenario(self, duration_s: float, dt_s: float = 0.01, t0_s: float = 0.0):
        """``(t, roll, pitch, yaw)`` arrays (s, rad) from ``t0_s`` over ``duration_s``; yaw
        unwrapped (the emulator interpolates linearly between rows)."""
        if not (duration_s > 0 and dt_s > 0):
            raise ValueError(f"scenario: duration_s and dt_s must be > 0, got {duration_s}, "
                             f"{dt_s}")
        t = np.arange(0.0, duration_s + dt_s / 2, dt_s)
        att = self.attitude(t + t0_s)
        return t, att[:, 0], att[:, 1], np.unwrap(att[:, 2])

    def imu(self, t, lever_arm_m=(0.0, 0.0, 0.0)):
        """``(specific_force, angular_rate)`` (N, 3) each, in one evaluation."""
        att, d, dd, _, acc = self._kinematics(self._times(t))
        w, a = _body_rates(att, d, dd)
        return rigid_body_specific_force(_zyx(att), acc, w, a, lever_arm_m), w

    def scenario6(self, duration_s: float, dt_s: float = 0.01, t0_s: float = 0.0,
                  lever_arm_m=(0.0, 0.0, 0.0)):
        """``(t, roll, pitch, yaw, f, w)``: :meth:`scenario` plus the specific force (N, 3)
        m/s² at ``lever_arm_m`` and the body rates (N, 3) rad/s."""
        t, r, p, y = self.scenario(duration_s, dt_s, t0_s)
        f, w = self.imu(t + t0_s, lever_arm_m)
        return t, r, p, y, f, w

    def _write_rows(self, path, header: str, duration_s, dt_s, t0_s, lever_arm_m) -> Path:
        path = Path(path)
        if lever_arm_m is None:
            t, r, p, y = self.scenario(duration_s, dt_s, t0_s)
            rows = np.column_stack([t, np.degrees(r), np.degrees(p), np.degrees(y)])
            np.savetxt(path, rows, fmt=["%.3f", "%.5f", "%.5f", "%.5f"], header=header)
            return path
        t, r, p, y, f, w = self.scenario6(duration_s, dt_s, t0_s, lever_arm_m)
        la = tuple(float(v) for v in np.asarray(lever_arm_m, dtype=float).reshape(3))
        header = (header.rsplit("\n", 1)[0] + f"\nlever_arm_m={la[0]:g},{la[1]:g},{la[2]:g} "
                  "(sensor from the motion centre, body frame x forward, y port, z up)\n"
                  + " ".join(SCENARIO_COLUMNS_6DOF) + " (yaw counter-clockwise from magnetic "
                  "north; f = specific force at the sensor, body frame; w = body rates)")
        rows = np.column_stack([t, np.degrees(r), np.degrees(p), np.degrees(y), f, w])
        np.savetxt(path, rows, fmt=["%.3f"] + ["%.5f"] * 3 + ["%.5f"] * 3 + ["%.6f"] * 3,
                   header=header)
        return path


def second_order(omega, period_s: float, damping: float):
    """Complex response ``ωn² / (ωn² − ω² + 2 i ζ ωn ω)`` of a damped oscillator (rad/s)."""
    wn = 2.0 * math.pi / period_s
    w = np.asarray(omega, dtype=float)
    return wn ** 2 / (wn ** 2 - w ** 2 + 2j * damping * wn * w)


def _sinc_abs(x):
    x = np.asarray(x, dtype=float)
    out = np.ones_like(x)
    nz = np.abs(x) > 1e-12
    out[nz] = np.abs(np.sin(x[nz]) / x[nz])
    return out


ROLL_LINEAR_MAX_DEG = 30.0
"""Largest significant roll amplitude (2σ) :class:`ShipMotion` accepts: its roll is a linear
(small-angle) model, sin φ ≈ φ within 5 % up to 30°."""


@dataclass
class ShipMotion(_RigidBody):
    """Seeded wave elevation and ship attitude (roll, pitch, yaw) at sea.

    Parameters
    ----------
    hs_m, tp_s : float
        Significant wave height (m) and peak period (s).
    seed : int
        Seed of the phases and frequencies (the record is a function of the parameters and
        the seed only).
    heading_to_waves_deg : float
        Where the waves come from, ° off the bow, clockwise (0 head, 90 beam from starboard).
    heading_deg : float
        Mean heading, ° clockwise from *magnetic* north (a compass heading); the attitude's yaw
        is the thesis's ZYX yaw, counter-clockwise about z up (y west): ``yaw = −heading``.
    speed_m_s : float
        Ship speed (encounter frequency); 0: drifting with steerage kept.
    gamma : float
        JONSWAP peak enhancement (1: Pierson–Moskowitz).
    vessel : Vessel
        Natural periods and damping.
    n_components : int
        Wave components of the synthesis.
    translation : Translation
        Heave, surge and sway response of the motion centre (:meth:`position`).
    """

    hs_m: float
    tp_s: float
    seed: int = 0
    heading_to_waves_deg: float = 60.0
    heading_deg: float = 0.0
    speed_m_s: float = 0.0
    gamma: float = 3.3
    vessel: Vessel = field(default_factory=Vessel)
    n_components: int = 400
    translation: Translation = field(default_factory=Translation)
    """Heave, surge and sway response (six degrees of freedom: :meth:`position`)."""

    def __post_init__(self):
        for name in ("hs_m", "tp_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"ShipMotion: {name} must be a finite number > 0, got {v!r}")
        for name in ("heading_to_waves_deg", "heading_deg", "speed_m_s", "gamma"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(v)):
                raise ValueError(f"ShipMotion: {name} must be a finite number, got {v!r}")
        if self.speed_m_s < 0 or self.gamma < 1:
            raise ValueError(f"ShipMotion: need speed_m_s >= 0 and gamma >= 1 (JONSWAP), got "
                             f"{self.speed_m_s!r}, {self.gamma!r}")
        hs_max = max(s.hs_range_m[1] for s in SEA_STATES.values())
        if self.hs_m > hs_max:
            warnings.warn(f"ShipMotion: hs_m={self.hs_m:g} m is beyond the sea-state table "
                          f"(WMO codes {min(SEA_STATES)}-{max(SEA_STATES)}, Hs <= {hs_max:g} m): "
                          "the vessel defaults and periods were not chosen for such a sea",
                          UserWarning, stacklevel=3)
        if self.n_components < 10:
            raise ValueError(f"ShipMotion: n_components must be >= 10, got {self.n_components}")
        rng = np.random.default_rng(self.seed)
        fp = 1.0 / self.tp_s
        edges = np.linspace(0.5 * fp, 5.0 * fp, self.n_components + 1)
        df = np.diff(edges)
        f = edges[:-1] + rng.uniform(0.0, 1.0, self.n_components) * df
        self.f = f
        """Component frequencies, Hz (absolute, earth-fixed)."""
        self.amp = np.sqrt(2.0 * jonswap(f, self.hs_m, self.tp_s, self.gamma) * df)
        self.phase = rng.uniform(0.0, 2.0 * math.pi, self.n_components)
        w = 2.0 * math.pi * f
        k = w ** 2 / G
        mu = math.radians(self.heading_to_waves_deg)
        self.k = k
        self.omega_e = w + k * self.speed_m_s * math.cos(mu)
        """Encounter frequencies, rad/s (may be negative in following seas)."""
        v = self.vessel
        we = np.abs(self.omega_e)
        slope = k * self.amp
        self.roll_exc = slope * math.sin(mu) * _sinc_abs(k * v.beam_m * math.sin(mu) / 2.0)
        self.pitch_exc = slope * math.cos(mu) * _sinc_abs(k * v.length_m * math.cos(mu) / 2.0)
        self.h_roll = second_order(we, v.roll_tn, v.roll_damping)
        self.h_pitch = second_order(we, v.pitch_period_s, v.pitch_damping)
        self.h_yaw = second_order(we, v.yaw_period_s, v.yaw_damping)
        self.yaw_exc = v.yaw_wave_gain * slope * math.sin(2.0 * mu)
        # broadband steering disturbance: flat between 0.002 and 0.3 Hz through the closed loop,
        # scaled to yaw_noise_deg RMS
        nn = 200
        fe = np.linspace(0.002, 0.3, nn + 1)
        self.f_noise = fe[:-1] + rng.uniform(0.0, 1.0, nn) * np.diff(fe)
        self.phase_noise = rng.uniform(0.0, 2.0 * math.pi, nn)
        hn = second_order(2.0 * math.pi * self.f_noise, v.yaw_period_s, v.yaw_damping)
        a = np.abs(hn)
        self.amp_noise = a * math.radians(v.yaw_noise_deg) / math.sqrt(np.sum(a ** 2) / 2.0)
        self.phase_noise = self.phase_noise + np.angle(hn)
        # the roll model is linear (righting moment GM sin(phi) ~ GM phi, within 5 % up to
        # ROLL_LINEAR_MAX_DEG): refuse a sea whose significant roll amplitude (2 sigma) exceeds it
        roll_sig = math.degrees(2.0 * math.sqrt(np.sum((self.roll_exc * np.abs(self.h_roll)) ** 2) / 2.0))
        if not roll_sig <= ROLL_LINEAR_MAX_DEG:
            raise ValueError(f"ShipMotion: hs_m={self.hs_m:g} m, tp_s={self.tp_s:g} s, waves from "
                             f"{self.heading_to_waves_deg:g} deg give a significant roll amplitude "
                             f"of {roll_sig:.0f} deg, beyond the linear roll model's range "
                             f"({ROLL_LINEAR_MAX_DEG:g} deg: sin(phi) ~ phi within 5 %)")

    # ------------------------------------------------------------------ evaluation
    @staticmethod
    def _sum(t: np.ndarray, omega: np.ndarray, amp: np.ndarray, phase: np.ndarray,
             fn=np.cos) -> np.ndarray:
        out = np.empty(t.shape)
        for i in range(0, t.size, 2048):
            tt = t[i:i + 2048]
            out[i:i + 2048] = fn(np.outer(tt, omega) + phase) @ amp
        return out

    @staticmethod
    def _times(t) -> np.ndarray:
        t = np.asarray(t, dtype=float).reshape(-1)
        if not np.all(np.isfinite(t)):
            raise ValueError("ShipMotion: times must be finite")
        return t

    def elevation(self, t) -> np.ndarray:
        """Wave elevation at the ship, m, at times ``t`` (s)."""
        t = self._times(t)
        return self._sum(t, self.omega_e, self.amp, self.phase)

    def wave_slope(self, t) -> np.ndarray:
        """Wave slope along the wave direction at the ship, rad (``Σ k a sin(ω_e t + ε)``)."""
        t = self._times(t)
        return self._sum(t, self.omega_e, self.k * self.amp, self.phase, np.sin)

    def _response(self, t, exc, h) -> np.ndarray:
        return self._sum(t, self.omega_e, exc * np.abs(h), self.phase + np.angle(h), np.sin)

    def attitude(self, t) -> np.ndarray:
        """(N, 3) roll, pitch, yaw in rad at times ``t`` (s); yaw counter-clockwise from
        magnetic north (``−heading`` plus the autopilot's residual)."""
        t = self._times(t)
        roll = self._response(t, self.roll_exc, self.h_roll)
        pitch = self._response(t, self.pitch_exc, self.h_pitch)
        yaw = (self._response(t, self.yaw_exc, self.h_yaw)
               + self._sum(t, 2.0 * math.pi * self.f_noise, self.amp_noise, self.phase_noise))
        yaw = -math.radians(self.heading_deg) + yaw
        yaw = np.mod(yaw + math.pi, 2.0 * math.pi) - math.pi
        return np.column_stack([roll, pitch, yaw])

    # ------------------------------------------------------------------ six degrees of freedom
    def _columns(self):
        """Per-component coefficients ``(A cos p, A sin p)`` (n, K) of the K sinusoids
        ``Σ A sin(ω_e t + ε + p)`` that make roll, pitch, wave yaw, surge, sway, heave."""
        v, tr = self.vessel, self.translation
        mu = math.radians(self.heading_to_waves_deg)
        k = self.k
        f_l = _sinc_abs(k * v.length_m * math.cos(mu) / 2.0)
        f_b = _sinc_abs(k * v.beam_m * math.sin(mu) / 2.0)
        h_z = second_order(np.abs(self.omega_e), tr.heave_period_s, tr.heave_damping)
        amps = [self.roll_exc * np.abs(self.h_roll), self.pitch_exc * np.abs(self.h_pitch),
                self.yaw_exc * np.abs(self.h_yaw),
                self.amp * (-math.cos(mu)) * f_l * tr.horizontal_gain,
                self.amp * math.sin(mu) * f_b * tr.horizontal_gain,
                self.amp * f_l * f_b * np.abs(h_z)]
        shifts = [np.angle(self.h_roll), np.angle(self.h_pitch), np.angle(self.h_yaw),
                  np.zeros_like(k), np.zeros_like(k), np.angle(h_z) + math.pi / 2.0]
        A = np.column_stack(amps)
        P = np.column_stack(shifts)
        return A, P

    def _kinematics(self, t: np.ndarray):
        """ZYX angles, their two derivatives, the motion centre's world position and
        acceleration at ``t``: all analytic sums of the same components."""
        A, P = self._columns()
        w = self.omega_e[:, None]
        # q = Σ A sin(θ+p); q' = Σ A w cos(θ+p); q'' = -Σ A w² sin(θ+p), θ = ω_e t + ε
        wc = np.hstack([A * np.cos(P), A * w * -np.sin(P), -A * w ** 2 * np.cos(P)])
        ws = np.hstack([A * np.sin(P), A * w * np.cos(P), -A * w ** 2 * np.sin(P)])
        out = np.empty((t.size, wc.shape[1]))
        for i in range(0, t.size, 2048):
            th = np.outer(t[i:i + 2048], self.omega_e) + self.phase
            out[i:i + 2048] = np.sin(th) @ wc + np.cos(th) @ ws
        q, dq, ddq = out[:, 0:6], out[:, 6:12], out[:, 12:18]
        # the autopilot's broadband residual (its own frequencies)
        wn = 2.0 * math.pi * self.f_noise
        yn = self._sum(t, wn, self.amp_noise, self.phase_noise, np.cos)
        dyn = -self._sum(t, wn, self.amp_noise * wn, self.phase_noise, np.sin)
        ddyn = -self._sum(t, wn, self.amp_noise * wn ** 2, self.phase_noise, np.cos)
        psi0 = -math.radians(self.heading_deg)
        yaw = np.mod(psi0 + q[:, 2] + yn + math.pi, 2.0 * math.pi) - math.pi
        att = np.column_stack([q[:, 0], q[:, 1], yaw])
        datt = np.column_stack([dq[:, 0], dq[:, 1], dq[:, 2] + dyn])
        ddatt = np.column_stack([ddq[:, 0], ddq[:, 1], ddq[:, 2] + ddyn])
        c, s = math.cos(psi0), math.sin(psi0)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        pos = q[:, 3:6] @ rot.T
        acc = ddq[:, 3:6] @ rot.T
        return att, datt, ddatt, pos, acc

    @classmethod
    def envelope(cls, **kwargs) -> "SinusoidalMotion":
        """The sinusoidal test motion of stabilised marine antenna datasheets
        (:class:`SinusoidalMotion`; keyword arguments override its defaults): roll 25°/8 s,
        pitch 15°/6 s, yaw 8°/15 s, heave 0.5 g, surge 0.2 g, sway 0.2 g — figures of the kind
        typical stabilised marine VSAT/TVRO antenna datasheets give as their "ship motion"
        specification; illustrative, not one product's."""
        return SinusoidalMotion(**kwargs)

    # ------------------------------------------------------------------ formulas (checks)
    def spectrum(self, f) -> np.ndarray:
        """The JONSWAP spectrum of this sea, m²/Hz."""
        return jonswap(f, self.hs_m, self.tp_s, self.gamma)

    def response_spectrum(self, f, which: str = "roll") -> np.ndarray:
        """Formula spectrum (rad²/Hz) of ``"roll"`` or ``"pitch"`` at zero speed:
        ``|H(ω)|² · (k · direction · F)² · S(f)``."""
        if self.speed_m_s != 0:
            raise ValueError("response_spectrum: the formula is for speed_m_s = 0")
        f = np.asarray(f, dtype=float)
        w = 2.0 * math.pi * f
        k = w ** 2 / G
        mu = math.radians(self.heading_to_waves_deg)
        v = self.vessel
        if which == "roll":
            d = math.sin(mu) * _sinc_abs(k * v.beam_m * math.sin(mu) / 2.0)
            h = second_order(w, v.roll_tn, v.roll_damping)
        elif which == "pitch":
            d = math.cos(mu) * _sinc_abs(k * v.length_m * math.cos(mu) / 2.0)
            h = second_order(w, v.pitch_period_s, v.pitch_damping)
        else:
            raise ValueError(f"response_spectrum: which must be 'roll' or 'pitch', got {which!r}")
        return np.abs(h) ** 2 * (k * d) ** 2 * self.spectrum(f)

    # ------------------------------------------------------------------ scenario files
    def describe(self) -> str:
        v = self.vessel
        return (f"hs_m={self.hs_m:g} tp_s={self.tp_s:g} gamma={self.gamma:g} seed={self.seed} "
                f"heading_deg={self.heading_deg:g} heading_to_waves_deg="
                f"{self.heading_to_waves_deg:g} speed_m_s={self.speed_m_s:g} "
                f"roll_period_s={v.roll_tn:.2f} roll_damping={v.roll_damping:g} "
                f"pitch_period_s={v.pitch_period_s:g} pitch_damping={v.pitch_damping:g} "
                f"yaw_noise_deg={v.yaw_noise_deg:g} n_components={self.n_components}")

    def write_scenario(self, path, duration_s: float, dt_s: float = 0.01,
                       t0_s: float = 0.0, lever_arm_m=None) -> Path:
        """Write a scenario file for the emulated prototype (``t roll pitch yaw``, s, °); with
        ``lever_arm_m`` (sensor from the motion centre, body frame, m) also the specific force
        there and the body rates (:data:`SCENARIO_COLUMNS_6DOF`)."""
        header = ("synthetic: yes (thesis_lib.data.sea, seeded random-phase JONSWAP synthesis)\n"
                  f"{self.describe()} t0_s={t0_s:g}\n"
                  "t_s roll_deg pitch_deg yaw_deg (yaw counter-clockwise from magnetic north)")
        return self._write_rows(path, header, duration_s, dt_s, t0_s, lever_arm_m)


@dataclass
class SinusoidalMotion(_RigidBody):
    """The sinusoidal "ship motion" test of a stabilised marine antenna datasheet.

    Each degree of freedom is one sinusoid ``A sin(2π t / T)`` (all in phase at t = 0, the
    worst case of their sum): roll ±25° at 8 s, pitch ±15° at 6 s, yaw ±8° at 15 s, and
    heave, surge and sway with peak accelerations 0.5 g, 0.2 g and 0.2 g. Figures of this kind
    are what typical stabilised marine VSAT/TVRO antenna datasheets give as their "ship motion"
    specification (roll, pitch and yaw amplitude and period, linear accelerations in g); the
    defaults here are **illustrative**, not one product's. Datasheets rarely give periods for
    the linear accelerations: the heave (6 s) and surge/sway (8 s) periods are assumptions
    (displacement amplitude ``a / (2π/T)²``: 4.5 m of heave, 3.2 m of surge and sway).
    Surge and sway are along the mean heading (x forward, y port) as in :class:`ShipMotion`.
    """

    roll_deg: float = 25.0
    roll_period_s: float = 8.0
    pitch_deg: float = 15.0
    pitch_period_s: float = 6.0
    yaw_deg: float = 8.0
    yaw_period_s: float = 15.0
    heave_g: float = 0.5
    heave_period_s: float = 6.0
    surge_g: float = 0.2
    surge_period_s: float = 8.0
    sway_g: float = 0.2
    sway_period_s: float = 8.0
    heading_deg: float = 0.0
    """Mean compass heading, ° clockwise from magnetic north (yaw = −heading + the sinusoid)."""

    hs_m = float("nan")
    tp_s = float("nan")

    def __post_init__(self):
        for name, v in vars(self).items():
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ValueError(f"SinusoidalMotion: {name} must be a finite number, got {v!r}")
            if name.endswith("_period_s") and v <= 0:
                raise ValueError(f"SinusoidalMotion: {name} must be > 0, got {v!r}")

    _times = staticmethod(ShipMotion._times)

    def _terms(self):
        """(amplitude, ω) of roll, pitch, yaw (rad) and surge, sway, heave (m)."""
        out = []
        for a, T in ((math.radians(self.roll_deg), self.roll_period_s),
                     (math.radians(self.pitch_deg), self.pitch_period_s),
                     (math.radians(self.yaw_deg), self.yaw_period_s)):
            out.append((a, 2.0 * math.pi / T))
        for g, T in ((self.surge_g, self.surge_period_s), (self.sway_g, self.sway_period_s),
                     (self.heave_g, self.heave_period_s)):
            w = 2.0 * math.pi / T
            out.append((g * G / w ** 2, w))
        return out

    def amplitudes(self) -> dict:
        """Roll, pitch, yaw amplitudes (rad) and the peak linear accelerations (m/s²)."""
        t = self._terms()
        return {"roll": t[0][0], "pitch": t[1][0], "yaw": t[2][0],
                "surge": t[3][0] * t[3][1] ** 2, "sway": t[4][0] * t[4][1] ** 2,
                "heave": t[5][0] * t[5][1] ** 2}

    def _kinematics(self, t: np.ndarray):
        q = np.empty((t.size, 6))
        dq, ddq = np.empty_like(q), np.empty_like(q)
        for j, (a, w) in enumerate(self._terms()):
            q[:, j] = a * np.sin(w * t)
            dq[:, j] = a * w * np.cos(w * t)
            ddq[:, j] = -a * w ** 2 * np.sin(w * t)
        psi0 = -math.radians(self.heading_deg)
        att = q[:, :3].copy()
        att[:, 2] = np.mod(att[:, 2] + psi0 + math.pi, 2.0 * math.pi) - math.pi
        c, s = math.cos(psi0), math.sin(psi0)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return att, dq[:, :3], ddq[:, :3], q[:, 3:] @ rot.T, ddq[:, 3:] @ rot.T

    def attitude(self, t) -> np.ndarray:
        """(N, 3) roll, pitch, yaw, rad (yaw counter-clockwise from magnetic north)."""
        return self._kinematics(self._times(t))[0]

    def describe(self) -> str:
        return (f"envelope roll={self.roll_deg:g}deg/{self.roll_period_s:g}s "
                f"pitch={self.pitch_deg:g}deg/{self.pitch_period_s:g}s "
                f"yaw={self.yaw_deg:g}deg/{self.yaw_period_s:g}s "
                f"heave={self.heave_g:g}g/{self.heave_period_s:g}s "
                f"surge={self.surge_g:g}g/{self.surge_period_s:g}s "
                f"sway={self.sway_g:g}g/{self.sway_period_s:g}s heading_deg={self.heading_deg:g}")

    def write_scenario(self, path, duration_s: float, dt_s: float = 0.01, t0_s: float = 0.0,
                       lever_arm_m=None) -> Path:
        """Write a scenario file (as :meth:`ShipMotion.write_scenario`)."""
        header = ("synthetic: yes (thesis_lib.data.sea.SinusoidalMotion, the datasheet test "
                  f"motion)\n{self.describe()} t0_s={t0_s:g}\n"
                  "t_s roll_deg pitch_deg yaw_deg (yaw counter-clockwise from magnetic north)")
        return self._write_rows(path, header, duration_s, dt_s, t0_s, lever_arm_m)


ENVELOPE = SinusoidalMotion()
"""The datasheet-style test motion with its defaults (illustrative)."""


def for_sea_state(code: int, **kwargs) -> ShipMotion:
    """:class:`ShipMotion` of a WMO sea state of :data:`SEA_STATES` (2–6)."""
    if code not in SEA_STATES:
        raise ValueError(f"sea state {code!r} not in the table (codes {sorted(SEA_STATES)})")
    s = SEA_STATES[code]
    return ShipMotion(hs_m=s.hs_m, tp_s=s.tp_s, **kwargs)


# ---------------------------------------------------------------------------- CLI
def main(argv: list[str] | None = None) -> int:
    """``python -m thesis_lib.sea``: write a sea scenario for the emulated prototype."""
    ap = argparse.ArgumentParser(
        prog="python -m thesis_lib.sea",
        description="Write a synthetic (seeded) ship-motion scenario 't roll pitch yaw' "
                    "(s, degrees) for the emulated prototype (python -m thesis_lib.twin "
                    "--scenario FILE).")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--sea-state", type=int, choices=sorted(SEA_STATES),
                   help="WMO sea-state code (sets Hs and Tp from the table)")
    g.add_argument("--hs", type=float, help="significant wave height, m (with --tp)")
    ap.add_argument("--tp", type=float, help="peak period, s (with --hs)")
    ap.add_argument("--gamma", type=float, default=3.3, help="JONSWAP gamma (1: Pierson-Moskowitz)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--heading", type=float, default=0.0,
                    help="mean compass heading, deg clockwise from magnetic north")
    ap.add_argument("--waves-from", type=float, default=60.0,
                    help="wave direction, deg off the bow (0 head, 90 beam)")
    ap.add_argument("--speed", type=float, default=0.0, help="ship speed, m/s")
    ap.add_argument("--duration", type=float, default=600.0, help="seconds (default 600)")
    ap.add_argument("--dt", type=float, default=0.01, help="row spacing, s (default 0.01)")
    ap.add_argument("--lever-arm", metavar="X,Y,Z",
                    help="sensor position from the motion centre, m, body frame (x forward, "
                         "y port, z up): write six degrees of freedom (t roll pitch yaw fx fy "
                         "fz wx wy wz)")
    ap.add_argument("-o", "--output", required=True, help="scenario file to write")
    a = ap.parse_args(argv)
    lever = None
    if a.lever_arm is not None:
        try:
            lever = tuple(float(v) for v in a.lever_arm.split(","))
        except ValueError:
            lever = ()
        if len(lever) != 3:
            ap.error(f"--lever-arm wants X,Y,Z in metres, got {a.lever_arm!r}")
    if a.hs is not None and a.tp is None:
        ap.error("--hs needs --tp")
    if a.hs is None and a.tp is not None:
        ap.error("--tp needs --hs")
    if a.hs is None:
        s = SEA_STATES[a.sea_state if a.sea_state is not None else 4]
        hs, tp = s.hs_m, s.tp_s
    else:
        hs, tp = a.hs, a.tp
    try:
        m = ShipMotion(hs_m=hs, tp_s=tp, seed=a.seed, heading_to_waves_deg=a.waves_from,
                       heading_deg=a.heading, speed_m_s=a.speed, gamma=a.gamma)
        path = m.write_scenario(a.output, a.duration, a.dt, lever_arm_m=lever)
    except (ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    t, r, p, y = m.scenario(a.duration, a.dt)
    print(f"wrote {path}: {len(t)} rows over {a.duration:g} s; roll RMS "
          f"{np.degrees(np.std(r)):.2f} deg, pitch RMS {np.degrees(np.std(p)):.2f} deg, "
          f"yaw RMS about the heading {np.degrees(np.std(y)):.2f} deg")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
