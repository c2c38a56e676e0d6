"""Where to point: look angles to a geostationary satellite and the arm's target (Chapter 1).

The thesis's motivation (§1, Figure 1) is a ship-borne antenna that must keep pointing at a
geostationary satellite; the direction is given by the *look angles* of the horizontal–
topocentric frame: azimuth ``A_z`` (from true north, clockwise, towards east) and elevation
``E_l`` (above the horizontal plane).

* :func:`look_angles` — WGS84 station (geodetic latitude, longitude, height) in ECEF, the
  satellite on the equator at the geostationary radius, the difference rotated into the
  station's east–north–up frame: ``A_z = atan2(e, n)``, ``E_l = atan2(u, √(e² + n²))``,
  range ``|d|``. Vectorised over stations (numpy broadcasting).
* :func:`declination` — magnetic declination at the station and date from the World Magnetic
  Model 2025 (``pygeomag`` 1.1.0 ships the coefficient file ``wmm/WMM_2025.COF``, valid
  2025.0–2030.0).
* :func:`arm_target` — the target of the arm in the convention of Table 6: the world frame of
  §4 (x north, y west, z up) with north the *magnetic* north the HMC5883L senses, so the yaw of
  the pointing is counter-clockwise from magnetic north, ``Yaw_e = D − A_z`` (D east-positive),
  and ``Pitch_e`` is the elevation (the Eq 2.7 pitch β of :meth:`Arm.pointing` is ``−E_l``).
  A satellite below the horizon raises :class:`BelowHorizonError` naming station and satellite.

Degrees at this edge (as look angles are quoted), radians in :class:`ArmTarget`.
"""
from __future__ import annotations

import datetime as _dt
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = ["WGS84_A_M", "WGS84_F", "GEO_RADIUS_KM", "look_angles", "station_ecef",
           "declination", "decimal_year", "ArmTarget", "BelowHorizonError", "arm_target",
           "WMM_FILE", "RIO_OFFSHORE", "wrap_deg"]

WGS84_A_M = 6_378_137.0
"""WGS84 semi-major axis, m (NIMA TR8350.2)."""
WGS84_F = 1.0 / 298.257223563
"""WGS84 flattening."""
GEO_RADIUS_KM = 42_164.17
"""Geostationary orbit radius from the Earth's centre, km (one sidereal day, GM = 398600.4418
km³/s²: ``(GM·(86164.0905/2π)²)^(1/3)``)."""
WMM_FILE = "wmm/WMM_2025.COF"
"""The World Magnetic Model coefficients shipped in pygeomag 1.1.0 (NOAA/BGS, valid 2025–2030)."""
RIO_OFFSHORE = (-23.10, -43.20)
"""A ship off Rio de Janeiro, about 15 km south of the Guanabara Bay entrance (lat, lon °)."""


def wrap_deg(a):
    """Wrap degrees into (−180, 180]."""
    a = np.asarray(a, dtype=float)
    out = 180.0 - np.mod(180.0 - a, 360.0)
    return out if out.ndim else float(out)


def station_ecef(lat_deg, lon_deg, height_m=0.0) -> np.ndarray:
    """ECEF position (m) of geodetic coordinates on WGS84; shape ``broadcast + (3,)``."""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    h = np.asarray(height_m, dtype=float)
    e2 = WGS84_F * (2.0 - WGS84_F)
    sl = np.sin(lat)
    n = WGS84_A_M / np.sqrt(1.0 - e2 * sl * sl)
    x = (n + h) * np.cos(lat) * np.cos(lon)
    y = (n + h) * np.cos(lat) * np.sin(lon)
    z = (n * (1.0 - e2) + h) * sl
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


def _check_coords(lat, lon, sat_lon, h) -> None:
    for name, v, lim in (("lat_deg", lat, 90.0), ("lon_deg", lon, None),
                         ("sat_lon_deg", sat_lon, None), ("height_m", h, None)):
        if not np.all(np.isfinite(v)):
            raise ValueError(f"look_angles: {name} must be finite, got {v!r}")
        if lim is not None and np.any(np.abs(v) > lim):
            raise ValueError(f"look_angles: {name} must lie in [-90, 90], got {v!r}")


def look_angles(lat_deg, lon_deg, sat_lon_deg, height_m=0.0):
    """Look angles from a WGS84 station to a geostationary satellite.

    Parameters
    ----------
    lat_deg, lon_deg : float or array_like
        Geodetic latitude (north positive) and longitude (east positive) of the station, °.
    sat_lon_deg : float or array_like
        Sub-satellite longitude (east positive), ° (70° W is −70).
    height_m : float or array_like
        Station height above the ellipsoid, m.

    Returns
    -------
    azimuth_deg, elevation_deg, range_km : float or numpy.ndarray
        Azimuth from true north, clockwise, in [0, 360); elevation above the horizontal plane
        (negative: below the horizon); slant range. Arrays broadcast from the inputs.
    """
    lat = np.asarray(lat_deg, dtype=float)
    lon = np.asarray(lon_deg, dtype=float)
    slon = np.asarray(sat_lon_deg, dtype=float)
    h = np.asarray(height_m, dtype=float)
    _check_coords(lat, lon, slon, h)
    st = station_ecef(lat, lon, h)
    sl = np.radians(slon)
    r = GEO_RADIUS_KM * 1e3
    dx = r * np.cos(sl) - st[..., 0]
    dy = r * np.sin(sl) - st[..., 1]
    dz = -st[..., 2]
    la, lo = np.radians(lat), np.radians(lon)
    sla, cla, slo, clo = np.sin(la), np.cos(la), np.sin(lo), np.cos(lo)
    e = -slo * dx + clo * dy
    n = -sla * clo * dx - sla * slo * dy + cla * dz
    u = cla * clo * dx + cla * slo * dy + sla * dz
    az = np.mod(np.degrees(np.arctan2(e, n)), 360.0)
    el = np.degrees(np.arctan2(u, np.hypot(e, n)))
    rng = np.sqrt(dx * dx + dy * dy + dz * dz) / 1e3
    if az.ndim == 0:
        return float(az), float(el), float(rng)
    return az, el, rng


# --------------------------------------------------------------------------- magnetic field
def decimal_year(date) -> float:
    """``date`` (float year, :class:`datetime.date` or :class:`datetime.datetime`) as a
    decimal year (2026-07-02 → 2026.5)."""
    if isinstance(date, (int, float)) and not isinstance(date, bool):
        return float(date)
    if isinstance(date, _dt.datetime):
        d0 = _dt.datetime(date.year, 1, 1, tzinfo=date.tzinfo)
        d1 = _dt.datetime(date.year + 1, 1, 1, tzinfo=date.tzinfo)
        return date.year + (date - d0) / (d1 - d0)
    if isinstance(date, _dt.date):
        d0, d1 = _dt.date(date.year, 1, 1), _dt.date(date.year + 1, 1, 1)
        return date.year + (date - d0).days / (d1 - d0).days
    raise TypeError(f"declination: date must be a decimal year, date or datetime, got {date!r}")


@lru_cache(maxsize=1)
def _geomag():
    try:
        from pygeomag import GeoMag
    except ImportError as exc:     # pinned in environment.txt
        raise ImportError("thesis_lib.core.satellite.declination needs pygeomag (pinned in "
                          "environment.txt; `make setup`)") from exc
    return GeoMag(coefficients_file=WMM_FILE)


def declination(lat_deg, lon_deg, date=2026.0, height_m=0.0):
    """Magnetic declination (°, east positive) from the World Magnetic Model 2025.

    Parameters
    ----------
    lat_deg, lon_deg : float or array_like
        Geodetic latitude and longitude, °.
    date : float, date or datetime
        Epoch (decimal year), within the model's validity 2025.0–2030.0.
    height_m : float
        Height above the ellipsoid, m.

    Raises
    ------
    ValueError
        If the date is outside the WMM2025 validity (it would be an extrapolation).
    """
    year = decimal_year(date)
    if not 2025.0 <= year <= 2030.0:
        raise ValueError(f"declination: date {year:.3f} is outside WMM2025's validity "
                         "2025.0-2030.0 (pygeomag ships no other current model)")
    gm = _geomag()
    lat = np.asarray(lat_deg, dtype=float)
    lon = np.asarray(lon_deg, dtype=float)
    lat_b, lon_b = np.broadcast_arrays(lat, lon)
    out = np.empty(lat_b.shape)
    for idx in np.ndindex(lat_b.shape):       # pygeomag is scalar, pure Python
        out[idx] = gm.calculate(float(lat_b[idx]), float(lon_b[idx]), float(height_m) / 1e3,
                                time=year).d
    return float(out) if out.ndim == 0 else out


# --------------------------------------------------------------------------- the arm's target
class BelowHorizonError(ValueError):
    """The satellite is not visible from the station (elevation below the minimum)."""


def _fmt_lat(v: float) -> str:
    return f"{abs(v):.2f}° {'N' if v >= 0 else 'S'}"


def _fmt_lon(v: float) -> str:
    v = wrap_deg(v)
    return f"{abs(v):.2f}° {'E' if v >= 0 else 'W'}"


@dataclass(frozen=True)
class ArmTarget:
    """Where the end-effector x axis must point, in the Table 6 convention."""

    yaw_e: float
    """Yaw of the pointing, rad, counter-clockwise about z up from *magnetic* north (the
    reference the HMC5883L and the firmware's yaw use), wrapped to (−π, π]."""
    elevation: float
    """Elevation above the horizontal, rad (Table 6's ``Pitch_e``)."""
    azimuth_deg: float
    """Azimuth from true north, clockwise, °."""
    elevation_deg: float
    range_km: float
    declination_deg: float
    """Magnetic declination used, ° east."""

    @property
    def pitch_e(self) -> float:
        """The Eq 2.7 pitch β of :meth:`thesis_lib.arm.kinematics.Arm.pointing` (``−elevation``,
        positive below the horizon)."""
        return -self.elevation

    @property
    def pointing(self) -> tuple[float, float]:
        """``(yaw_e, pitch_e)``: the target argument of :mod:`thesis_lib.arm.ik` solvers."""
        return (self.yaw_e, -self.elevation)

    def direction(self) -> np.ndarray:
        """Unit vector of the target in the world frame (x magnetic north, y west, z up)."""
        ce = math.cos(self.elevation)
        return np.array([math.cos(self.yaw_e) * ce, math.sin(self.yaw_e) * ce,
                         math.sin(self.elevation)])


def arm_target(lat_deg: float, lon_deg: float, sat_lon_deg: float, height_m: float = 0.0, *,
               date=2026.0, declination_deg: float | None = None,
               min_elevation_deg: float = 0.0) -> ArmTarget:
    """The arm's target for a station and a geostationary satellite (Table 6 convention).

    ``Yaw_e = D − A_z`` (counter-clockwise from magnetic north: the world frame of §4 has y
    west, so a satellite east of magnetic north has a negative yaw), ``Pitch_e = E_l``.

    Parameters
    ----------
    declination_deg : float, optional
        Magnetic declination, ° east; default from the WMM2025 at ``date``
        (:func:`declination`).
    min_elevation_deg : float
        Lowest usable elevation (0: the geometric horizon).

    Raises
    ------
    BelowHorizonError
        If the satellite's elevation is below ``min_elevation_deg``; the message names the
        station, the satellite and the elevation.
    """
    az, el, rng = look_angles(lat_deg, lon_deg, sat_lon_deg, height_m)
    if not isinstance(az, float):
        raise ValueError("arm_target: one station and one satellite (use look_angles for arrays)")
    if el < min_elevation_deg:
        raise BelowHorizonError(
            f"the satellite at {_fmt_lon(sat_lon_deg)} is below the horizon of the station at "
            f"{_fmt_lat(lat_deg)}, {_fmt_lon(lon_deg)}: elevation {el:.2f}° < "
            f"{min_elevation_deg:g}°; no pointing exists")
    d = declination(lat_deg, lon_deg, date, height_m) if declination_deg is None \
        else float(declination_deg)
    yaw = math.radians(wrap_deg(d - az))
    return ArmTarget(yaw, math.radians(el), az, el, rng, d)
