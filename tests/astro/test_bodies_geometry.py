"""Geometry of several-body missions against independent references.

* Geodetic sites on a flattened body: the surface point lies on the ellipsoid
  x^2/a^2 + y^2/a^2 + z^2/b^2 = 1 (b = a (1 - f)), its normal is the gradient
  of that quadric, and the altitude is measured along the normal; f = 0 gives
  the sphere's numbers bit for bit.
* Body axes at t = 0: orthonormal, right-handed, z along the rotation vector,
  x in the inertial equator; the identity for a pole along +z.
* Conics: the closed-form relative motion against SciPy DOP853 of Newton's
  two-body equation; a chain of conics sums relative states.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lincov.astro import motion
from lincov.astro.rotation import body_axes_at_start
from lincov.astro.surface import geodetic_normal, geodetic_to_body_fixed

A_WGS84 = 6378137.0
F_WGS84 = 1.0 / 298.257223563  # NIMA TR8350.2


@pytest.mark.parametrize("lat_deg", [-89.0, -35.4, 0.0, 12.0, 45.0, 78.9])
def test_geodetic_site_is_on_the_ellipsoid_and_altitude_is_along_its_normal(lat_deg):
    lat, lon = math.radians(lat_deg), math.radians(-116.89)
    b = A_WGS84 * (1.0 - F_WGS84)
    p0 = geodetic_to_body_fixed(lat, lon, 0.0, A_WGS84, F_WGS84)
    assert (p0[0] ** 2 + p0[1] ** 2) / A_WGS84**2 + p0[2] ** 2 / b**2 == pytest.approx(1.0, abs=1e-14)
    grad = np.array([2 * p0[0] / A_WGS84**2, 2 * p0[1] / A_WGS84**2, 2 * p0[2] / b**2])
    n = geodetic_normal(lat, lon)
    np.testing.assert_allclose(n, grad / np.linalg.norm(grad), atol=1e-14)
    # geodetic latitude is the normal's elevation over the equator (not the geocentric one)
    assert math.degrees(math.asin(n[2])) == pytest.approx(lat_deg, abs=1e-12)
    p1 = geodetic_to_body_fixed(lat, lon, 1234.5, A_WGS84, F_WGS84)
    np.testing.assert_allclose(p1 - p0, 1234.5 * n, atol=1e-8)


def test_zero_flattening_is_the_sphere_bit_for_bit():
    lat, lon, alt = 0.7286, -2.1837, 1342.0
    R = 6378.0e3
    s = geodetic_to_body_fixed(lat, lon, alt, R, 0.0)
    expected = np.array([(R + alt) * math.cos(lat) * math.cos(lon), (R + alt) * math.cos(lat) * math.sin(lon),
                         (R + alt) * math.sin(lat)])
    assert np.array_equal(s, expected)


@pytest.mark.parametrize("w", [(0, 0, 7.29e-5), (0, 0, -3e-7), (3.0e-5, -2.8e-5, 5.8e-5), (1e-6, 0, 0)])
def test_body_axes_at_start(w):
    B0 = body_axes_at_start(w)
    np.testing.assert_allclose(B0.T @ B0, np.eye(3), atol=1e-15)
    assert np.linalg.det(B0) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(B0[:, 2], np.asarray(w) / np.linalg.norm(w), atol=1e-15)
    assert abs(B0[2, 0]) < 1e-15  # x_b lies in the inertial equator
    if w[2] > 0 and w[0] == w[1] == 0:
        assert np.array_equal(B0, np.eye(3))


def _two_body(mu, r0, v0, t):
    sol = solve_ivp(lambda _t, y: np.concatenate([y[3:], -mu * y[:3] / np.linalg.norm(y[:3]) ** 3]),
                    (0.0, t[-1]), np.concatenate([r0, v0]), method="DOP853", rtol=1e-13, atol=1e-6,
                    t_eval=t)
    return sol.y[:3].T, sol.y[3:].T


def test_conic_against_dop853_and_chain_sums():
    mu_e, mu_m, mu_s = 398600.435507e9, 4902.800118e9, 132712440041.279419e9
    moon = motion.conic_from_elements("earth", mu_e, mu_m, 384400e3, 0.0549, math.radians(5.145),
                                      math.radians(125.0), math.radians(318.3), math.radians(139.2), 0.0,
                                      "ecliptic")
    earth = motion.conic_from_elements("sun", mu_s, mu_e, 1.00000261 * 149597870700.0, 0.01671123, 0.0, 0.0,
                                       math.radians(102.93768), math.radians(357.4425), 0.0, "ecliptic")
    t = np.linspace(0.0, 10 * 86400.0, 41)
    r_ref, v_ref = _two_body(mu_e + mu_m, np.array(moon.r0), np.array(moon.v0), t)
    r, v, a = motion.conic_state(moon, t)
    np.testing.assert_allclose(r, r_ref, rtol=0, atol=2e-3)  # m over 10 days at 384 000 km
    np.testing.assert_allclose(v, v_ref, rtol=0, atol=1e-8)
    np.testing.assert_allclose(a, -(mu_e + mu_m) * r / np.linalg.norm(r, axis=1)[:, None] ** 3, rtol=1e-15)
    conics = {"moon": moon, "earth": earth}
    rm, vm, am = motion.body_states(conics, "moon", t)
    re_, ve, ae = motion.body_states(conics, "earth", t)
    np.testing.assert_allclose(rm, re_ + r, rtol=1e-15)
    rs = motion.body_states(conics, "sun", t)[0]
    assert not rs.any()
    # the ecliptic elements are turned by the obliquity: the Moon's orbit is inclined to the
    # equator by between eps - 5.145 and eps + 5.145 deg
    h = np.cross(moon.r0, moon.v0)
    inc = math.degrees(math.acos(h[2] / np.linalg.norm(h)))
    eps = 84381.406 / 3600.0
    assert eps - 5.145 - 1e-9 <= inc <= eps + 5.145 + 1e-9
