"""A spherical body's surface: sites, elevation, line of sight.

The thesis's body model has a single radius (section 2.1.1: mu, radius,
atmosphere height, rotation rate), so the body is a sphere: geodetic and
geocentric latitude coincide and "up" is the radial direction.  Latitude is
measured from the body-fixed x-y plane, longitude east from +x about +z.

Units: m, rad.  Vectors (3,) or (N, 3).
"""
from __future__ import annotations

import numpy as np


def geodetic_to_body_fixed(lat, lon, alt, radius: float, flattening: float = 0.0) -> np.ndarray:
    """Body-fixed position (m) of a site at latitude ``lat``, east longitude
    ``lon`` (rad) and altitude ``alt`` (m) above a sphere of ``radius`` (m):
    ``(radius + alt) (cos lat cos lon, cos lat sin lon, sin lat)``.

    With ``flattening`` f > 0 the surface is the ellipsoid of revolution of
    equatorial radius ``radius`` and polar radius ``radius (1 - f)``, ``lat`` is
    the geodetic latitude and ``alt`` the height along the ellipsoid normal
    (Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed., eq. 3-7;
    Montenbruck & Gill, *Satellite Orbits*, eq. 5.83): with ``e^2 = f (2 - f)``
    and ``N = radius / sqrt(1 - e^2 sin^2 lat)``,
    ``r = ((N + alt) cos lat cos lon, (N + alt) cos lat sin lon, (N (1 - e^2) + alt) sin lat)``.
    Scalars -> (3,); arrays of shape (N,) -> (N, 3)."""
    lat = np.asarray(lat, dtype=float)
    lon = np.asarray(lon, dtype=float)
    if flattening == 0.0:
        rho = radius + np.asarray(alt, dtype=float)
        cl = np.cos(lat)
        return np.stack([rho * cl * np.cos(lon), rho * cl * np.sin(lon), rho * np.sin(lat)], axis=-1)
    alt = np.asarray(alt, dtype=float)
    e2 = flattening * (2.0 - flattening)
    sl, cl = np.sin(lat), np.cos(lat)
    N = radius / np.sqrt(1.0 - e2 * sl * sl)
    return np.stack([(N + alt) * cl * np.cos(lon), (N + alt) * cl * np.sin(lon), (N * (1.0 - e2) + alt) * sl], axis=-1)


def geodetic_normal(lat, lon) -> np.ndarray:
    """Unit outward normal ("up") of the reference ellipsoid at geodetic latitude
    ``lat`` and longitude ``lon`` (rad), body-fixed: ``(cos lat cos lon, cos lat sin lon, sin lat)``."""
    lat = np.asarray(lat, dtype=float)
    lon = np.asarray(lon, dtype=float)
    cl = np.cos(lat)
    return np.stack([cl * np.cos(lon), cl * np.sin(lon), np.sin(lat)], axis=-1)


def elevation(site_r, target_r, center_r=0.0) -> np.ndarray:
    """Elevation (rad, in [-pi/2, pi/2]) of ``target_r`` above the local
    horizontal plane of ``site_r`` on a sphere centred at ``center_r``
    (spherical up = unit(site - center)); all positions in one frame (m).

    ``el = atan2(up . d, |d - (up . d) up|)`` with ``d = target - site``
    (the atan2 form of asin(up . d / |d|), accurate near the zenith)."""
    site = np.asarray(site_r, dtype=float)
    up = site - np.asarray(center_r, dtype=float)
    up = up / np.linalg.norm(up, axis=-1, keepdims=True)
    d = np.asarray(target_r, dtype=float) - site
    vert = np.sum(d * up, axis=-1)
    horiz = np.linalg.norm(d - vert[..., None] * up, axis=-1)
    return np.arctan2(vert, horiz)


def segment_sphere_clearance(a, b, center=0.0) -> np.ndarray:
    """Minimum distance (m) from ``center`` to the segment from ``a`` to ``b``.

    The closest point is ``a + s (b - a)`` with
    ``s = clip((center - a) . (b - a) / |b - a|^2, 0, 1)`` (s = 0 when a = b)."""
    a = np.asarray(a, dtype=float)
    d = np.asarray(b, dtype=float) - a
    c = np.asarray(center, dtype=float)
    dd = np.sum(d * d, axis=-1)
    num = np.sum((c - a) * d, axis=-1)
    s = np.where(dd > 0.0, num / np.where(dd > 0.0, dd, 1.0), 0.0)
    s = np.clip(s, 0.0, 1.0)
    closest = a + s[..., None] * d
    return np.linalg.norm(c - closest, axis=-1)


def line_of_sight(a, b, center, radius: float) -> np.ndarray:
    """True when the segment a-b misses the sphere of ``radius`` (m) about
    ``center``: its clearance is strictly greater than the radius (a grazing
    segment, clearance == radius, is blocked).  Pass radius + atmosphere
    height for the thesis's line-of-sight constraint (LANGUAGE.md sec. 5)."""
    return segment_sphere_clearance(a, b, center) > radius
