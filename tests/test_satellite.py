"""thesis_lib.core.satellite against independent references: skyfield 1.55 (offline, built-in
timescale; its own WGS84 and frames), the textbook spherical-Earth formulas, the Kiel values
of /work/shared/ECOSYSTEM_FACTS.md, and pygeomag's WMM2025 at the same point."""
from __future__ import annotations

import math

import numpy as np
import pytest

from thesis_lib.core import satellite
from thesis_lib.arm.kinematics import Arm

KIEL = (54.32, 10.14)


def skyfield_look(lat, lon, sat_lon, height_m=0.0):
    from skyfield.api import load, wgs84

    ts = load.timescale(builtin=True)
    t = ts.utc(2026, 1, 1)
    sat = wgs84.latlon(0.0, sat_lon, elevation_m=satellite.GEO_RADIUS_KM * 1e3
                       - satellite.WGS84_A_M)
    alt, az, dist = (sat - wgs84.latlon(lat, lon, elevation_m=height_m)).at(t).altaz()
    return az.degrees, alt.degrees, dist.km


def spherical(lat, lon, sat_lon, re_km=6378.137):
    """Textbook look angles on a spherical Earth (e.g. Pratt & Bostian, Satellite
    Communications, §2): cos γ = cos φ cos Δλ, El = atan((cos γ − Re/r)/sin γ)."""
    phi, dl = math.radians(lat), math.radians(sat_lon - lon)
    cg = math.cos(phi) * math.cos(dl)
    g = math.acos(cg)
    el = math.degrees(math.atan((cg - re_km / satellite.GEO_RADIUS_KM) / math.sin(g)))
    az = math.degrees(math.atan2(math.sin(dl), -math.sin(phi) * math.cos(dl)))
    return az % 360.0, el


def test_kiel_values():
    az, el, rng = satellite.look_angles(*KIEL, 19.2)
    assert az == pytest.approx(168.887, abs=1e-3)
    assert el == pytest.approx(27.486, abs=1e-3)
    assert rng == pytest.approx(38831, abs=1)
    assert spherical(*KIEL, 19.2)[1] == pytest.approx(27.454, abs=2e-3)


@pytest.mark.parametrize("lat,lon,slon,h", [
    (54.32, 10.14, 19.2, 0.0), (-23.1, -43.2, -70.0, 20.0), (-23.1, -43.2, -15.0, 0.0),
    (0.5, 100.0, 105.5, 0.0), (-60.0, 170.0, -175.0, 1500.0), (70.0, -20.0, -5.0, 0.0),
    (10.0, 30.0, 30.0, 0.0)])
def test_against_skyfield(lat, lon, slon, h):
    az, el, rng = satellite.look_angles(lat, lon, slon, h)
    saz, sel, srng = skyfield_look(lat, lon, slon, h)
    assert el == pytest.approx(sel, abs=0.01)
    if el < 89.0:                       # azimuth undefined at the zenith
        assert satellite.wrap_deg(az - saz) == pytest.approx(0.0, abs=0.01)
    assert rng == pytest.approx(srng, rel=1e-5)


def test_spherical_formula_bounds_the_ellipsoid():
    rng = np.random.default_rng(3)
    lat = rng.uniform(-70, 70, 200)
    lon = rng.uniform(-180, 180, 200)
    slon = lon + rng.uniform(-60, 60, 200)
    az, el, _ = satellite.look_angles(lat, lon, slon)
    for i in range(200):
        saz, sel = spherical(lat[i], lon[i], slon[i])
        assert sel == pytest.approx(el[i], abs=0.25)    # flattening: < 0.2° at most
        if el[i] < 85:
            assert abs(satellite.wrap_deg(saz - az[i])) < 0.25


def test_vectorised_matches_scalar():
    rng = np.random.default_rng(7)
    lat, lon = rng.uniform(-80, 80, 50), rng.uniform(-180, 180, 50)
    h = rng.uniform(0, 3000, 50)
    az, el, r = satellite.look_angles(lat, lon, -70.0, h)
    for i in range(50):
        s = satellite.look_angles(float(lat[i]), float(lon[i]), -70.0, float(h[i]))
        assert s == pytest.approx((az[i], el[i], r[i]), abs=1e-9)
    grid = satellite.look_angles(lat[:, None], lon[None, :5], -70.0)
    assert grid[0].shape == (50, 5)


def test_bad_input_named():
    with pytest.raises(ValueError, match="lat_deg"):
        satellite.look_angles(95.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="sat_lon_deg"):
        satellite.look_angles(0.0, 0.0, float("nan"))


def test_declination_wmm2025():
    from pygeomag import GeoMag

    d = satellite.declination(*KIEL, 2026.0)
    assert d == pytest.approx(4.28, abs=0.01)           # ECOSYSTEM_FACTS
    ref = GeoMag(coefficients_file="wmm/WMM_2025.COF").calculate(-23.1, -43.2, 0.0, 2026.5).d
    assert satellite.declination(-23.1, -43.2, 2026.5) == pytest.approx(ref, abs=1e-9)
    assert -25 < ref < -20                              # Rio: about 23° W
    with pytest.raises(ValueError, match="2030"):
        satellite.declination(0, 0, 2031.0)


def test_arm_target_convention_and_pointing():
    """Yaw counter-clockwise from magnetic north, elevation up: the direction the arm's
    forward kinematics reaches on a level base aligned with magnetic north."""
    tgt = satellite.arm_target(*KIEL, 19.2, declination_deg=4.28)
    assert math.degrees(tgt.yaw_e) == pytest.approx(4.28 - 168.887, abs=1e-3)
    assert math.degrees(tgt.elevation) == pytest.approx(27.486, abs=1e-3)
    d = tgt.direction()
    # 168.9° true = 164.6° magnetic (SSE): x (north) < 0, y (west) < 0, z (up) > 0
    assert d[0] < 0 and d[1] < 0 and d[2] > 0
    assert np.linalg.norm(d) == pytest.approx(1.0)
    rio = satellite.arm_target(*satellite.RIO_OFFSHORE, -70.0, date=2026.5)
    el = rio.elevation
    ye, pe = Arm().pointing((rio.yaw_e, el / 2, el / 2), (0.0, 0.0, 0.0))
    assert (ye, pe) == pytest.approx(rio.pointing, abs=1e-12)


def test_below_horizon_error_names_station_and_satellite():
    with pytest.raises(satellite.BelowHorizonError, match=r"120\.00° W.*54\.32° N, 10\.14° E"):
        satellite.arm_target(*KIEL, -120.0)


def test_arm_target_agrees_with_topocentric_without_declination():
    """thesis_lib.core.topocentric (Figure 1, true north) is the D = 0 case of arm_target."""
    from thesis_lib.core import topocentric

    for lat, lon, slon in ((-23.1, -43.2, -70.0), (54.32, 10.14, 19.2), (10.0, 30.0, 60.0)):
        tgt = satellite.arm_target(lat, lon, slon, declination_deg=0.0)
        want = topocentric.pointing_from_look(math.radians(tgt.azimuth_deg), tgt.elevation)
        assert tgt.pointing == pytest.approx(want, abs=1e-12)
        assert tgt.direction() == pytest.approx(
            topocentric.look_vector(math.radians(tgt.azimuth_deg), tgt.elevation), abs=1e-12)
