"""Default settings of every backend against an exact reference (issue 11 section 1).

Mission: tests/engine/missions/leo_two_stations.yaml, a LEO orbiter with J2
tracked by two ground stations with range (5 m) and precise range-rate
(0.1 mm/s) at a 10 s step for three orbits, with no integrator named (the
default).

Reference (written here, sharing no numerics with lincov): the nominal orbit
from the Keplerian elements (perifocal formula), integrated by SciPy's DOP853
(rtol 1e-12) together with its variational equations ``Phi' = F Phi``,
``Psi' = -Psi F`` (Psi = Phi^-1) and ``G' = Psi Q Psi'``, with
``F = [[0, I], [dg/dr, 0]]`` from SymPy's Jacobian of the point-mass + J2
acceleration written below.  Over a step ``Phi_k = Phi(t_k+1) Psi(t_k)`` and
``Qd_k = Phi(t_k+1) (G(t_k+1) - G(t_k)) Phi(t_k+1)'`` (the Van Loan integral
by quadrature); ``P <- Phi_k P Phi_k' + Qd_k``; each taken measurement is a
scalar Kalman update with the closed-form partials of range and range-rate
at the exact nominal states.  Gating: the reference computes the stations'
elevations itself and must take the same updates (away from the mask edge).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import lincov

HERE = Path(__file__).parent
MISSION = HERE / "missions" / "leo_two_stations.yaml"

MU = 3.986004418e14
RE = 6378137.0
J2 = 1.08263e-3
W_EARTH = 7.2921159e-5
Q_VEL = 1e-12  # m^2/s^3 on each velocity axis
STATIONS = {"north": (40.0, 20.0, 200.0), "south": (-20.0, 100.0, 100.0)}  # lat, lon (deg), alt (m)
MASK = np.radians(10.0)
SIGMA = {"radio": 5.0, "doppler": 1e-4}


def _elements_to_rv(a, e, i, raan, argp, nu):
    p = a * (1 - e * e)
    r_pf = p / (1 + e * np.cos(nu)) * np.array([np.cos(nu), np.sin(nu), 0.0])
    v_pf = np.sqrt(MU / p) * np.array([-np.sin(nu), e + np.cos(nu), 0.0])

    def rz(x):
        return np.array([[np.cos(x), -np.sin(x), 0], [np.sin(x), np.cos(x), 0], [0, 0, 1.0]])

    def rx(x):
        return np.array([[1.0, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])

    R = rz(raan) @ rx(i) @ rz(argp)
    return R @ r_pf, R @ v_pf


def _gravity():
    x, y, z = sp.symbols("x y z", real=True)
    r = sp.sqrt(x * x + y * y + z * z)
    k = sp.Rational(3, 2) * J2 * MU * RE**2 / r**5
    g = sp.Matrix([-MU * x / r**3 + k * x * (5 * z * z / r**2 - 1),
                   -MU * y / r**3 + k * y * (5 * z * z / r**2 - 1),
                   -MU * z / r**3 + k * z * (5 * z * z / r**2 - 3)])
    X = sp.Matrix([x, y, z])
    return sp.lambdify((x, y, z), g, "numpy"), sp.lambdify((x, y, z), g.jacobian(X), "numpy")


def _reference_trajectory(times):
    g, dg = _gravity()
    r0, v0 = _elements_to_rv(6778e3, 0.001, np.radians(51.6), np.radians(30.0), np.radians(40.0), 0.0)
    Q = np.zeros((6, 6))
    Q[3:, 3:] = Q_VEL * np.eye(3)
    eye = np.eye(6).ravel()

    def rhs(t, y):
        r, v = y[:3], y[3:6]
        Phi = y[6:42].reshape(6, 6)
        Psi = y[42:78].reshape(6, 6)
        F = np.zeros((6, 6))
        F[:3, 3:] = np.eye(3)
        F[3:, :3] = np.asarray(dg(*r), dtype=float)
        return np.concatenate([v, np.asarray(g(*r), dtype=float).ravel(), (F @ Phi).ravel(),
                               (-Psi @ F).ravel(), (Psi @ Q @ Psi.T).ravel()])

    y0 = np.concatenate([r0, v0, eye, eye, np.zeros(36)])
    sol = solve_ivp(rhs, (times[0], times[-1]), y0, method="DOP853", t_eval=times, rtol=1e-12, atol=1e-12)
    assert sol.success
    Y = sol.y.T
    return Y[:, :3], Y[:, 3:6], Y[:, 6:42].reshape(-1, 6, 6), Y[:, 42:78].reshape(-1, 6, 6), Y[:, 78:].reshape(-1, 6, 6)


def _station(name, t):
    lat, lon, alt = STATIONS[name]
    lat, lon = np.radians(lat), np.radians(lon)
    rb = (RE + alt) * np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
    c, s = np.cos(W_EARTH * t), np.sin(W_EARTH * t)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    r = R @ rb
    return r, np.cross([0.0, 0.0, W_EARTH], r)


def _reference(result):
    """Sat r, v variances at the result's output times, the residual sigmas of the
    taken updates, and the elevations of every logged measurement."""
    times = np.arange(0.0, 16800.0 + 1e-9, 10.0)
    r, v, Phi, Psi, G = _reference_trajectory(times)
    P = np.diag([1e6] * 3 + [1.0] * 3)
    log = result.measurements
    by_time: dict[int, list[int]] = {}
    for j, t in enumerate(log.time):
        by_time.setdefault(int(round(t / 10.0)), []).append(j)
    out_k = {int(round(t / 10.0)) for t in result.time}
    var, rs, el = {0: np.diag(P).copy()}, np.full(len(log), np.nan), np.full(len(log), np.nan)
    for k in range(len(times) - 1):
        Pk = Phi[k + 1] @ Psi[k]
        Qd = Phi[k + 1] @ (G[k + 1] - G[k]) @ Phi[k + 1].T
        P = Pk @ P @ Pk.T + Qd
        for j in by_time.get(k + 1, []):
            ro, vo = _station(log.target[j], times[k + 1])
            d = r[k + 1] - ro
            el[j] = np.arcsin(d @ ro / (np.linalg.norm(d) * np.linalg.norm(ro)))
            if not log.taken[j]:
                continue
            rel = ro - r[k + 1]
            rho = np.linalg.norm(rel)
            u = rel / rho
            b = np.zeros(6)
            kind = log.sensor[j].split(".")[-1]
            if kind == "radio":
                b[:3] = -u  # d rho / d r_sat
            else:
                dv = vo - v[k + 1]
                b[:3] = -(dv - u * (u @ dv)) / rho  # d (u . dv) / d r_sat
                b[3:] = -u  # d (u . dv) / d v_sat
            U = P @ b
            s2 = b @ U
            rs[j] = np.sqrt(s2)
            P = P - np.outer(U, U) / (s2 + SIGMA[kind] ** 2)
            P = 0.5 * (P + P.T)
        if k + 1 in out_k:
            var[k + 1] = np.diag(P).copy()
    return np.array([var[int(round(t / 10.0))] for t in result.time]), rs, el


def _backends():
    from lincov.codegen import compiler_available
    from lincov.codegen.ada_program import gnat_available

    return ["numpy"] + (["c"] if compiler_available() else []) + (["ada"] if gnat_available() else [])


@pytest.fixture(scope="module")
def problem():
    p = lincov.formulate(lincov.load(MISSION))
    assert p.simulation.integrator == "stm"  # the mission names none: the default
    return p


@pytest.fixture(scope="module")
def reference(problem):
    res = lincov.run(problem, backend="numpy")
    return res, _reference(res)


@pytest.mark.parametrize("backend", _backends())
def test_default_settings_match_exact_reference(problem, reference, backend):
    rn, (var_ref, rs_ref, el) = reference
    res = rn if backend == "numpy" else lincov.run(problem, backend=backend)
    log = res.measurements
    # the same updates, and the reference's own gating agrees away from the mask edge
    assert np.array_equal(log.taken, rn.measurements.taken)
    clear = np.abs(el - MASK) > 1e-4
    assert np.array_equal(log.taken[clear], (el > MASK)[clear])
    assert log.taken.sum() > 50
    sat = [res.states.index(f"sat.{w}[{i}]") for w in "rv" for i in range(3)]
    got = res.variance[:, sat]
    rel = np.abs(np.sqrt(got) / np.sqrt(var_ref) - 1.0)
    assert rel.max() < 1e-6, rel.max()
    taken = log.taken
    rrel = np.abs(log.residual_sigma[taken] / rs_ref[taken] - 1.0)
    assert rrel.max() < 1e-6, rrel.max()
