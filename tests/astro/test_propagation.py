"""Nominal-state kernels of docs/SEMANTICS.md against independent references."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from lincov.astro import gravity
from lincov.astro.orbits import elements_to_state, kepler_propagate
from lincov.astro.propagation import (
    fixed_point_state,
    hermite,
    orbit_state,
    rk4_orbit,
    rk4_orbits,
    rotating_to_inertial,
    tabulated_state,
)
from lincov.astro.rotation import body_to_inertial

MU = 3.986004418e14  # m^3/s^2 (Earth GM), a scale only


def _point_mass(r):
    return gravity.acceleration(r, MU)


def test_rk4_orbit_is_fourth_order_against_kepler():
    # reference: Kepler's equation (kepler_propagate); the end-of-orbit error must shrink
    # by 2^4 when the step is halved (observed order in [3.5, 4.5])
    a = 7.0e6
    r0, v0 = elements_to_state(a, 0.05, 0.7, 0.2, 0.4, 0.1, MU)
    T = 2 * math.pi * math.sqrt(a**3 / MU)
    errors = []
    for n in (100, 200, 400):
        t = np.linspace(0.0, T, n + 1)
        R, V, A = rk4_orbit(r0, v0, t, _point_mass)
        rk, vk = kepler_propagate(r0, v0, MU, t)
        errors.append(np.max(np.linalg.norm(R - rk, axis=1)))
        assert np.allclose(A, gravity.acceleration(R, MU), rtol=1e-15, atol=0)
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.5) & (orders < 4.5)), orders
    assert errors[-1] < 0.1  # m after one orbit at T/400 ~ 15 s


def test_rk4_orbit_one_step_is_classical_rk4():
    # reference: the classical RK4 tableau written out here for y = (r, v)
    r0, v0 = elements_to_state(7.2e6, 0.1, 0.3, 0.0, 0.0, 0.5, MU)
    h = 30.0

    def f(y):
        return np.concatenate([y[3:], _point_mass(y[:3])])

    y = np.concatenate([r0, v0])
    k1 = f(y)
    k2 = f(y + h / 2 * k1)
    k3 = f(y + h / 2 * k2)
    k4 = f(y + h * k3)
    y1 = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    R, V, _ = rk4_orbit(r0, v0, [5.0, 5.0 + h], _point_mass)
    assert np.allclose(R[1], y1[:3], rtol=1e-15, atol=0)
    assert np.allclose(V[1], y1[3:], rtol=1e-15, atol=0)


@pytest.mark.parametrize("model", ["point_mass", "j2", "zonal"])
def test_rk4_orbits_rows_are_each_orbits_own_rk4(model):
    # reference: rk4_orbit of each orbit alone (itself checked against Kepler above); the
    # batched integration of several orbits under one field (the engine's Nominal integrates
    # every orbiter of a body at once) must give each one bit for bit the same values
    pole = (0.1, -0.2, 1.0)

    def g(r):
        return gravity.body_acceleration(r, MU, 6.378e6, model, 1.0826e-3, (-2.5e-6, -1.6e-6), pole)

    states = [elements_to_state(a, e, i, 0.3 * j, 0.2, 0.7 * j, MU)
              for j, (a, e, i) in enumerate([(7.0e6, 0.01, 0.9), (2.656e7, 0.0, 0.96), (4.2e7, 0.2, 0.1), (9.0e6, 0.1, 2.0)])]
    t = np.concatenate([np.linspace(0.0, 3000.0, 41), [3010.0, 3055.5]])
    R, V, A = rk4_orbits(np.array([s[0] for s in states]), np.array([s[1] for s in states]), t, g)
    assert R.shape == V.shape == A.shape == (t.size, 4, 3)
    for p, (r0, v0) in enumerate(states):
        Rp, Vp, Ap = rk4_orbit(r0, v0, t, g)
        np.testing.assert_array_equal(R[:, p], Rp)
        np.testing.assert_array_equal(V[:, p], Vp)
        np.testing.assert_array_equal(A[:, p], Ap)


coef = st.floats(-10.0, 10.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(c=st.tuples(coef, coef, coef, coef), t0=st.floats(-100, 100), h=st.floats(0.01, 50), s=st.floats(-0.5, 1.5))
def test_hermite_is_exact_on_cubics(c, t0, h, s):
    # reference: the cubic p(t) = c0 + c1 t + c2 t^2 + c3 t^3 and its derivative, in closed form
    p = np.polynomial.Polynomial(c)
    dp = p.deriv()
    t1 = t0 + h
    t = t0 + s * h
    y, dy = hermite(t0, t1, p(t0), dp(t0), p(t1), dp(t1), t)
    scale = 1.0 + max(abs(p(x)) for x in (t0, t1, t)) + h * max(abs(dp(x)) for x in (t0, t1, t))
    assert y == pytest.approx(p(t), abs=1e-9 * scale)
    assert dy == pytest.approx(dp(t), abs=1e-9 * scale / h)


def _cubic_table(n=6):
    # a cubic trajectory r(t) = c0 + c1 t + c2 t^2 + c3 t^3 per axis, sampled on an uneven grid
    rng = np.random.default_rng(7)
    C = rng.normal(size=(4, 3)) * np.array([1e6, 1e3, 10.0, 0.1])[:, None]
    t = np.cumsum(rng.uniform(5.0, 20.0, size=n))

    def exact(x):
        x = np.asarray(x, dtype=float)[..., None]
        r = C[0] + C[1] * x + C[2] * x**2 + C[3] * x**3
        v = C[1] + 2 * C[2] * x + 3 * C[3] * x**2
        a = 2 * C[2] + 6 * C[3] * x
        return r, v, a

    return (t, *exact(t)), exact


def test_tabulated_state_exact_for_a_cubic_trajectory_and_clamped():
    # reference: a cubic r(t) has Hermite-exact r (from r, v), v (from v, a) and linear a
    (t, R, V, A), exact = _cubic_table()
    tq = np.linspace(t[0], t[-1], 37)
    r, v, a = tabulated_state(t, R, V, A, tq)
    re, ve, ae = exact(tq)
    assert np.allclose(r, re, rtol=1e-12, atol=1e-6)
    assert np.allclose(v, ve, rtol=1e-12, atol=1e-9)
    assert np.allclose(a, ae, rtol=1e-12, atol=1e-12)
    # table rows are returned exactly, and times outside clamp to the ends (SEMANTICS.md)
    r, v, a = tabulated_state(t, R, V, A, t)
    assert np.array_equal(r, R) and np.array_equal(v, V) and np.array_equal(a, A)
    for tout, row in ((t[0] - 100.0, 0), (t[-1] + 1e6, -1)):
        r, v, a = tabulated_state(t, R, V, A, tout)
        assert r.shape == (3,)
        assert np.array_equal(r, R[row]) and np.array_equal(v, V[row]) and np.array_equal(a, A[row])


def test_orbit_state_midpoints_against_kepler():
    # reference: Kepler's equation from each step's start state; midpoint r from Hermite
    # (r, v), v from Hermite (v, a), a = g(r_mid) (SEMANTICS.md); at grid times the RK4
    # values themselves.  Hermite midpoint error ~ h^4/384 |r''''| ~ 3e-4 m here
    a = 7.0e6
    r0, v0 = elements_to_state(a, 0.01, 0.5, 0.0, 0.0, 0.0, MU)
    t = np.arange(0.0, 3000.0 + 1e-9, 10.0)
    R, V, A = rk4_orbit(r0, v0, t, _point_mass)
    r, v, acc = orbit_state(t, R, V, A, t, _point_mass)
    assert np.array_equal(r, R) and np.array_equal(v, V) and np.array_equal(acc, A)
    tm = t[:-1] + 5.0
    r, v, acc = orbit_state(t, R, V, A, tm, _point_mass)
    ref = [kepler_propagate(R[k], V[k], MU, 5.0) for k in range(len(tm))]
    rk = np.array([x[0] for x in ref])
    vk = np.array([x[1] for x in ref])
    assert np.max(np.linalg.norm(r - rk, axis=1)) < 1e-3  # m
    assert np.max(np.linalg.norm(v - vk, axis=1)) < 1e-6  # m/s
    assert np.allclose(acc, gravity.acceleration(r, MU), rtol=1e-15, atol=0)


def _rb(t):
    # a smooth body-frame path (m) and its exact first two derivatives
    t = np.asarray(t, dtype=float)[..., None]
    base = np.array([3.4e6, 1.0e5, -2.0e5])
    k = np.array([2.0, -1.0, 0.5])
    r = base + 50.0 * k * np.sin(0.01 * t) + 0.3 * k * t
    v = 0.5 * k * np.cos(0.01 * t) + 0.3 * k
    a = -0.005 * k * np.sin(0.01 * t)
    return r, v, a


@pytest.mark.parametrize("w", [(0.0, 0.0, 7.292115e-5), (1e-5, -3e-5, 7e-5), (0.0, 0.0, 0.0)])
def test_rotating_to_inertial_against_finite_differences(w):
    # reference: central differences in time of r_i(t) = R(t) r_b(t), R = expm (Rodrigues)
    h = 0.05  # s: truncation ~h^2 |r'''|/6 ~ 1e-9 m/s, roundoff ~|r| eps/h ~ 1e-8 m/s
    ts = np.array([0.0, 123.0, 5000.0])

    def r_inertial(t):
        r_b, _, _ = _rb(t)
        return np.einsum("...ij,...j->...i", body_to_inertial(w, t), r_b)

    r, v, a = rotating_to_inertial(w, ts, *_rb(ts))
    v_fd = (r_inertial(ts + h) - r_inertial(ts - h)) / (2 * h)
    a_fd = (r_inertial(ts + h) - 2 * r_inertial(ts) + r_inertial(ts - h)) / h**2
    assert np.allclose(r, r_inertial(ts), rtol=1e-15, atol=0)
    assert np.allclose(v, v_fd, rtol=0, atol=1e-6)  # m/s
    assert np.allclose(a, a_fd, rtol=0, atol=2e-6)  # m/s^2 (roundoff ~|r| eps/h^2 ~ 3e-7)
    # scalar time path agrees with the array path
    r1, v1, a1 = rotating_to_inertial(w, ts[1], *(x[1] for x in _rb(ts)))
    assert np.allclose(r1, r[1], rtol=1e-15, atol=0) and np.allclose(a1, a[1], rtol=1e-13, atol=0)


def test_fixed_point_state_is_a_rover_at_rest():
    # reference: rotating_to_inertial with zero body-frame velocity and acceleration, and the
    # closed form of uniform circular motion about z (|v| = w rho, |a| = w^2 rho)
    w = np.array([0.0, 0.0, 7.292115e-5])
    r_b = np.array([4.0e6, 3.0e6, 2.0e6])
    ts = np.linspace(0, 86400.0, 5)
    r, v, a = fixed_point_state(w, ts, r_b)
    r2, v2, a2 = rotating_to_inertial(w, ts, np.tile(r_b, (5, 1)), np.zeros((5, 3)), np.zeros((5, 3)))
    assert np.allclose(r, r2, rtol=1e-15, atol=0)
    assert np.allclose(v, v2, rtol=1e-12, atol=0) and np.allclose(a, a2, rtol=1e-12, atol=1e-20)
    rho = 5.0e6
    assert np.allclose(np.linalg.norm(v, axis=1), w[2] * rho, rtol=1e-14)
    assert np.allclose(np.linalg.norm(a, axis=1), w[2] ** 2 * rho, rtol=1e-14)
    assert np.allclose(r[-1], body_to_inertial(w, 86400.0) @ r_b, rtol=1e-15, atol=0)
