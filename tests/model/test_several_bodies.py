"""Several-body missions (issue 13) against independent references.

* Two-body motion about a body that itself moves (the Moon about the Earth)
  gives the covariance of the same orbit about the inertial origin (the Moon
  alone): the relative dynamics are the same, the body's motion is nominal.
* An orbiter with the Earth as a third body: its nominal and its transition
  matrix against a tight SciPy DOP853 integration of the equations of motion
  and of the variational equations, written here from Newton's law with the
  gravity gradient by central finite differences (no lincov kernel is used).
* Occultation by a second body: every line-of-sight constraint of the
  formulation against a segment-sphere intersection solved here as a
  quadratic in the segment parameter.
* The catalog's inertial axes: the angle between the Earth's orbit normal and
  its pole is the obliquity of the ecliptic (IAU 2006: 84381.406 arcsec).
"""
from __future__ import annotations

import dataclasses
import math
import textwrap

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import lincov
from lincov.engine import run as engine_run

MU_MOON = 4902.800118e9  # DE440 (catalog), m^3/s^2
MU_EARTH = 398600.435507e9


def _mission(tmp_path, text: str, name="m.yaml"):
    path = tmp_path / name
    path.write_text(text if text.startswith("lincov") else textwrap.dedent(text))
    return lincov.formulate(lincov.load(path))


ORBITER = textwrap.dedent("""
    platforms:
      lo:
        type: orbiter
        central_body: moon
        {third}
        elements: {{a: 1837.4 km, e: 0.01, i: 80 deg, raan: 20 deg, argp: 30 deg, nu: 10 deg}}
    simulation: {{end: {end}, step: {step}}}
    initial_covariance: {{lo.r: 100 m, lo.v: 0.1 m/s}}
""")


def test_orbit_about_a_moving_body_has_the_covariance_of_the_same_orbit_about_the_origin(tmp_path):
    alone = _mission(tmp_path, "lincov: 1\nname: alone\nbodies:\n  moon: {gravity: j2}\n"
                     + ORBITER.format(third="", end="2 h", step="20 s"), "a.yaml")
    moving = _mission(tmp_path, "lincov: 1\nname: moving\nbodies:\n  earth: {}\n  moon: {gravity: j2}\n"
                      + ORBITER.format(third="", end="2 h", step="20 s"), "b.yaml")
    assert any(tr.name == "moon" for tr in moving.trajectories)  # the Moon moves in the second
    ra, rb = engine_run(alone), engine_run(moving)
    ia, ib = alone.indices("lo.r") + alone.indices("lo.v"), moving.indices("lo.r") + moving.indices("lo.v")
    np.testing.assert_allclose(rb.variance[:, ib], ra.variance[:, ia], rtol=1e-9, atol=0)
    # the inertial nominal is the Moon-relative orbit plus the Moon's conic
    rel = rb.nominal("lo.r") - rb.nominal("moon.r")
    np.testing.assert_allclose(rel, ra.nominal("lo.r"), rtol=0, atol=1e-6)


def _moon_and_orbiter_reference(problem, t_end):
    """DOP853 of the Moon about the Earth (mu_e + mu_m) and of the orbiter about the
    Moon with the Earth's direct and indirect terms; Phi from variational equations
    whose gravity gradient is a central finite difference of the acceleration."""
    moon = next(tr for tr in problem.trajectories if tr.name == "moon")
    lo = next(tr for tr in problem.trajectories if tr.name == "lo")
    s0 = np.concatenate([moon.r[0], moon.v[0]])
    x0 = np.concatenate([lo.r[0] - moon.r[0], lo.v[0] - moon.v[0]])
    mu_em = MU_EARTH + MU_MOON

    def acc(rho, s):  # rho: orbiter from the Moon, s: the Earth from the Moon
        d = s - rho
        return -MU_MOON * rho / np.linalg.norm(rho) ** 3 + MU_EARTH * (d / np.linalg.norm(d) ** 3
                                                                         - s / np.linalg.norm(s) ** 3)

    def G(rho, s):
        h = 1.0  # m; the field varies over ~1e6 m, so the truncation error is ~1e-12 relative
        return np.column_stack([(acc(rho + h * e, s) - acc(rho - h * e, s)) / (2 * h) for e in np.eye(3)])

    def f(t, y):
        m, x, phi = y[:6], y[6:12], y[12:].reshape(6, 6)
        s = -m[:3]  # the Earth from the Moon
        A = np.zeros((6, 6))
        A[:3, 3:] = np.eye(3)
        A[3:, :3] = G(x[:3], s)
        dm = np.concatenate([m[3:], -mu_em * m[:3] / np.linalg.norm(m[:3]) ** 3])
        dx = np.concatenate([x[3:], acc(x[:3], s)])
        return np.concatenate([dm, dx, (A @ phi).ravel()])

    y0 = np.concatenate([s0, x0, np.eye(6).ravel()])
    sol = solve_ivp(f, (0.0, t_end), y0, method="DOP853", rtol=1e-12, atol=1e-9, dense_output=True)
    assert sol.success
    return sol


def test_third_body_nominal_and_transition_matrix_against_dop853(tmp_path):
    problem = _mission(tmp_path, "lincov: 1\nname: third\nbodies:\n  earth: {}\n  moon: {}\n"
                       + ORBITER.format(third="third_bodies: [earth]", end="2 h", step="10 s"))
    # keep the whole covariance at the end
    problem = dataclasses.replace(problem, simulation=dataclasses.replace(problem.simulation, covariance_times=(7200.0,)))
    res = engine_run(problem)
    t = res.time
    ref = _moon_and_orbiter_reference(problem, float(t[-1]))
    y = ref.sol(t)
    # nominal: the Moon's conic (closed form) and the orbiter's RK4 at 10 s against DOP853 at
    # 1e-12; the RK4 error is 1.7 mm after 2 h at 10 s and 29 mm at 20 s (fourth order, as it must)
    np.testing.assert_allclose(res.nominal("moon.r"), y[0:3].T, rtol=0, atol=1e-3)
    np.testing.assert_allclose(res.nominal("lo.r") - res.nominal("moon.r"), y[6:9].T, rtol=0, atol=3e-3)
    # the Earth's pull matters here: without it the orbit drifts by far more than that
    two_body = solve_ivp(lambda _t, x: np.concatenate([x[3:], -MU_MOON * x[:3] / np.linalg.norm(x[:3]) ** 3]),
                         (0.0, t[-1]), y[6:12, 0], method="DOP853", rtol=1e-12, atol=1e-9)
    assert np.linalg.norm(two_body.y[:3, -1] - y[6:9, -1]) > 10.0
    # covariance: P(t) = Phi P0 Phi' with no noise and no measurement
    phi = y[12:, -1].reshape(6, 6)
    P0 = np.diag([100.0**2] * 3 + [0.1**2] * 3)
    P_ref = phi @ P0 @ phi.T
    idx = problem.indices("lo.r") + problem.indices("lo.v")
    np.testing.assert_allclose(res.variance[-1, idx], np.diag(P_ref), rtol=1e-7)
    rv = res.covariance_block("lo.r", "lo.v", at=float(t[-1]))
    np.testing.assert_allclose(rv, P_ref[:3, 3:], rtol=1e-5, atol=1e-6 * np.sqrt(np.outer(np.diag(P_ref)[:3],
                                                                                           np.diag(P_ref)[3:])).max())


def _blocked_by_quadratic(a, b, c, radius):
    """True when |a + s (b - a) - c| <= radius for some s in [0, 1]: the roots of
    |d|^2 s^2 + 2 (a - c).d s + |a - c|^2 - R^2 = 0 meet [0, 1] (a grazing line blocks)."""
    d = b - a
    m = a - c
    A, B, C = d @ d, 2 * (m @ d), m @ m - radius**2
    if C <= 0 or (b - c) @ (b - c) <= radius**2:
        return True  # an end inside the sphere
    disc = B * B - 4 * A * C
    if disc < 0:
        return False
    s1, s2 = (-B - math.sqrt(disc)) / (2 * A), (-B + math.sqrt(disc)) / (2 * A)
    return (0 <= s1 <= 1) or (0 <= s2 <= 1)


def test_line_of_sight_blocked_by_every_body_against_a_segment_sphere_intersection(tmp_path):
    import sympy as sp

    from lincov.engine.nominal import Nominal

    text = """
    lincov: 1
    name: occultation
    include: [lib:sensors/two_way_range]
    bodies:
      earth: {}
      moon: {}
    platforms:
      lo:
        type: orbiter
        central_body: moon
        third_bodies: [earth]
        elements: {a: 1900 km, e: 0, i: 60 deg, raan: 40 deg, argp: 0 deg, nu: 0 deg}
        sensors: {radio: {sensor: two_way_range}}
      leo:
        type: orbiter
        central_body: earth
        elements: {a: 7000 km, e: 0, i: 28 deg, raan: 0 deg, argp: 0 deg, nu: 0 deg}
        sensors: {radio: {sensor: two_way_range}}
    measurements:
      - {sensor: lo.radio, other: [leo], frequency: 1/60 Hz}
    simulation: {end: 8 h, step: 60 s}
    initial_covariance: {lo.r: 100 m, lo.v: 0.1 m/s, leo.r: 10 m, leo.v: 0.01 m/s}
    """
    problem = _mission(tmp_path, text)
    m = next(x for x in problem.measurements if x.target == "leo")
    los = [c for c in m.constraints if c.kind == "line_of_sight"]
    assert {c.label.split(" past ")[1].split()[0] for c in los} == {"earth", "moon"}
    times = problem.simulation.times()
    nominal = Nominal(problem, times)
    values = nominal.signals("boundary", 0, len(times))
    symbols = [s.symbol for s in problem.signals]
    checks = {c.label: sp.lambdify(symbols, c.expr, "math") for c in los}
    R = {"earth": 6378.1366e3 + 100e3, "moon": 1737.4e3}
    r = {name: nominal.boundary_states(name, np.arange(len(times)))[0] for name in ("lo", "leo", "moon")}
    r["earth"] = np.zeros_like(r["moon"])
    seen = {True: 0, False: 0}
    for k in range(len(times)):
        for label, fn in checks.items():
            body = label.split(" past ")[1].split()[0]
            clear = bool(fn(*values[:, k]))
            expected = not _blocked_by_quadratic(r["lo"][k], r["leo"][k], r[body][k], R[body])
            assert clear == expected, (times[k], label)
            seen[clear] += 1
    assert seen[True] and seen[False]  # both cases occur (the Moon and the Earth both occult)


def test_the_earths_orbit_normal_is_the_obliquity_away_from_its_pole(tmp_path):
    from lincov.model.bodies import BodySystem

    path = tmp_path / "sun.yaml"
    path.write_text(textwrap.dedent("""
        lincov: 1
        name: sun and earth
        bodies: {sun: {}, earth: {}}
        platforms:
          leo:
            type: orbiter
            central_body: earth
            elements: {a: 7000 km, e: 0, i: 28 deg, raan: 0 deg, argp: 0 deg, nu: 0 deg}
        simulation: {end: 1 h, step: 60 s}
        initial_covariance: {leo.r: 10 m, leo.v: 0.01 m/s}
    """))
    mission = lincov.load(path)
    system = BodySystem(mission)
    c = system.conics["earth"]
    h = np.cross(c.r0, c.v0)
    pole = np.asarray(mission.bodies["earth"].rotation)
    angle = math.degrees(math.acos(h @ pole / np.linalg.norm(h) / np.linalg.norm(pole)))
    # Standish's Earth inclination (-1.531e-5 deg) is rounded to 0 in the catalog
    assert angle == pytest.approx(84381.406 / 3600.0, abs=1e-9)
    # the Earth moves about the Sun at ~29.8 km/s, 1 au away (Standish a = 1.00000261 au)
    assert np.linalg.norm(c.r0) == pytest.approx(1.496e11, rel=0.02)
    assert np.linalg.norm(c.v0) == pytest.approx(29.8e3, rel=0.02)
