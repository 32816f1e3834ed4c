"""Vector measurements (issue 14, LANGUAGE.md section 5 "Vector measurements").

Independent references, written here with numpy/SciPy and sharing no code with
lincov:

* one *batch* Kalman update with the whole vector, P+ = P - P H' (H P H' + R)^-1 H P
  (scipy.linalg.solve), must equal the sequential scalar updates with the
  decorrelated measurements the formulation makes (thesis 2.3.2), to 1e-12;
* a whole run of a free-space vehicle with a three-axis fix (Phi = [[I, dt I],
  [0, I]] exactly, the Markov bias e^(-dt/tau), Qd = sigma_b^2 (1 - e^(-2 dt/tau))),
  with a batch update every 10 s, must equal the engine's run.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.linalg
import pytest
import sympy as sp

import lincov
from lincov.engine.updates import ScalarUpdate

ROOT = Path(__file__).resolve().parents[2]
GOOD = ROOT / "tests" / "missions" / "good" / "vector_measurement.yaml"

SIGMA, RHO = 10.0, 0.4  # the implementation of fix3 in vector_measurement.yaml
R_FIX = SIGMA**2 * np.array([[1, RHO, 0], [RHO, 1, RHO], [0, RHO, 1]])


def _numbers(problem, m):
    """A measurement's sensitivity row and variance as numbers (constant here)."""
    b = np.zeros(problem.n)
    for i, e in m.sensitivity:
        b[i] = float(sp.sympify(e))
    return b, float(sp.sympify(m.variance))


def _batch(P, H, R):
    S = H @ P @ H.T + R
    return P - P @ H.T @ scipy.linalg.solve(S, H @ P, assume_a="pos")


def _sequential(P, rows):
    P = P.copy()
    for b, r in rows:
        U = P @ b
        P = P - np.outer(U, U) / (b @ U + r)
    return P


def test_decorrelated_sequential_updates_equal_one_batch_update():
    p = lincov.formulate(lincov.load(GOOD))
    fix = [m for m in p.measurements if m.sensor.startswith("sat1.fix")]
    assert [m.name for m in fix] == ["sat1.fix[0]", "sat1.fix[1]", "sat1.fix[2]"]
    rows = [_numbers(p, m) for m in fix]
    # H written here from the model host.r + bias: identity on sat1.r and on the bias
    H = np.zeros((3, p.n))
    for k in range(3):
        H[k, p.indices("sat1.r")[k]] = 1.0
        H[k, p.indices("sat1.fix.bias")[k]] = 1.0
    rng = np.random.default_rng(14)
    A = rng.standard_normal((p.n, p.n))
    P = A @ A.T + p.n * np.eye(p.n)
    ref = _batch(P, H, R_FIX)
    seq = _sequential(P, rows)
    assert np.max(np.abs(seq - ref)) <= 1e-12 * np.max(np.abs(ref))
    # and the engine's own scalar update kernels, every form
    for form in ("optimal", "joseph", "shepperd", "reduced"):
        E = P.copy()
        up = ScalarUpdate(p.n, form)
        for b, r in rows:
            idx = np.flatnonzero(b)
            up(E, idx, b[idx], r)
        assert np.max(np.abs(E - ref)) <= 1e-11 * np.max(np.abs(ref)), form
    # the decorrelated variances are the pivots of R = L D L' (R[0,0], then the Schur complements)
    d1 = R_FIX[1, 1] - R_FIX[0, 1] ** 2 / R_FIX[0, 0]
    d2 = np.linalg.det(R_FIX) / (R_FIX[0, 0] * d1)
    assert np.allclose([r for _, r in rows], [R_FIX[0, 0], d1, d2], rtol=1e-14)


def test_independent_components_take_their_own_variances():
    p = lincov.formulate(lincov.load(GOOD))
    rel = [m for m in p.measurements if m.sensor.startswith("sat1.rel")]
    assert [m.name for m in rel] == ["sat1.rel[0]->sat2", "sat1.rel[1]->sat2", "sat1.rel[2]->sat2"]
    for k, m in enumerate(rel):
        # d(other.r - host.r)_k: -1 on sat1.r[k], +1 on sat2.r[k]
        assert dict(m.sensitivity) == {p.indices("sat1.r")[k]: -1, p.indices("sat2.r")[k]: 1}
        # the variance is sigma^2 (4 sigma^2 for z) + 1e-8 |range|^2, sigma = 2 m: at zero range 4 (16)
        const = float(m.variance.subs({s.symbol: 0 for s in p.signals}))
        assert const == (16.0 if k == 2 else 4.0)


MISSION = """\
lincov: 1
name: free-space fix
sensors:
  fix3:
    parameters: {{sigma: {{units: m}}, rho: {{units: "1"}}, tau: {{units: s}}, sb: {{units: m}}}}
    error_terms:
      bias: {{units: m, shape: 3, markov: {{tau: tau, sigma: sb}}}}
    measurement: host.r + bias
    variance: "sigma^2 * [[1, rho, 0], [rho, 1, rho], [0, rho, 1]]"
    implementations:
      one: {{parameters: {{sigma: {sigma} m, rho: {rho}, tau: {tau} s, sb: {sb} m}}}}
platforms:
  car:
    type: vehicle
    trajectory: {{file: line.csv, columns: [t, x, y, z, vx, vy, vz]}}
    sensors: {{fix: {{sensor: fix3}}}}
measurements:
  - {{sensor: car.fix, frequency: 0.1 Hz}}
simulation:
  end: 300 s
  step: 10 s
  update: optimal
  output: {{every: 10 s, covariance: [end]}}
initial_covariance:
  car.r: 100 m
  car.v: 1 m/s
"""


def test_whole_run_equals_batch_kalman_filter(tmp_path):
    tau, sb = 120.0, 3.0
    (tmp_path / "line.csv").write_text("".join(f"{t},{7 * t},{-2 * t},1.0,7,-2,0\n" for t in range(0, 301, 10)))
    (tmp_path / "m.yaml").write_text(MISSION.format(sigma=SIGMA, rho=RHO, tau=tau, sb=sb))
    p = lincov.formulate(lincov.load(tmp_path / "m.yaml"))
    res = lincov.run(p)
    # reference: states r(3) v(3) bias(3), in lincov's layout order (checked)
    assert [s.path for s in p.states] == [*(f"car.r[{k}]" for k in range(3)), *(f"car.v[{k}]" for k in range(3)),
                                          *(f"car.fix.bias[{k}]" for k in range(3))]
    dt = 10.0
    Phi = np.eye(9)
    Phi[0:3, 3:6] = dt * np.eye(3)
    Phi[6:9, 6:9] *= np.exp(-dt / tau)
    Qd = np.zeros((9, 9))
    Qd[6:9, 6:9] = sb**2 * (1 - np.exp(-2 * dt / tau)) * np.eye(3)
    P = np.diag([100.0**2] * 3 + [1.0] * 3 + [sb**2] * 3)
    H = np.hstack([np.eye(3), np.zeros((3, 3)), np.eye(3)])
    for _ in range(30):
        P = Phi @ P @ Phi.T + Qd
        P = _batch(P, H, R_FIX)  # a measurement at every 10 s step boundary
    got = res.covariance(300.0)
    assert np.max(np.abs(got - P)) <= 1e-9 * np.max(np.abs(P))
    # the log holds one entry per component, in order
    log = res.measurements
    assert [str(s) for s in log.sensor[:3]] == ["car.fix[0]", "car.fix[1]", "car.fix[2]"]


def test_residual_sigma_per_component():
    from lincov.analysis.expressions import residual_sigma_series

    res = lincov.run(GOOD)
    log = res.measurements
    for k in range(3):
        sel = np.array([str(s) == f"sat1.fix[{k}]" for s in log.sensor]) & np.asarray(log.taken, dtype=bool)
        series = residual_sigma_series(res, f"sat1.fix[{k}]")
        # output every step (10 s), one fix every 10 s: the series is the log, component by component
        assert np.allclose(series[1:], np.asarray(log.residual_sigma)[sel], rtol=0, atol=0)
    # the manifestation alone takes any component: the last one taken by each output time
    assert np.array_equal(residual_sigma_series(res, "sat1.fix")[1:], residual_sigma_series(res, "sat1.fix[2]")[1:])


def test_a_variance_matrix_that_loses_definiteness_stops_the_run(tmp_path):
    """R depending on the trajectory: the correlation 1.5 |r| / a grows past 1 on
    the run (|r| from 7000 km), so pivot 1 of R = L D L', 1 - c^2, goes negative."""
    from lincov.engine.schedule import NegativeVariance

    text = GOOD.read_text().replace(
        'variance: "sigma^2 * [[1, rho, 0], [rho, 1, rho], [0, rho, 1]]"',
        'variance: "sigma^2 * [[1, c, 0], [c, 1, 0], [0, 0, 1]]"\n    support: {c: 1.5 * norm(host.r) / 7e6}')
    (tmp_path / "m.yaml").write_text(text)
    p = lincov.formulate(lincov.load(tmp_path / "m.yaml"))
    try:
        lincov.run(p, backend="numpy")
    except NegativeVariance as err:
        assert err.name == "sat1.fix[1]"
        assert "(pivot 1 of R = L D L')" in str(err)
        # 1 - c^2 at the first fix, |r| about a (1 - e) = 6993 km: sigma^2 (1 - 2.25 (|r|/7e6)^2) < 0
        assert err.value == pytest.approx(100 * (1 - 2.25 * (6993e3 / 7e6) ** 2), rel=2e-3)
    else:
        raise AssertionError("the run did not stop")
    from lincov.codegen.build import BackendError

    with pytest.raises(BackendError, match=r"measurement sat1\.fix\[1\]: variance -124\.55.* \(pivot 1 of R = L D L'\)"):
        lincov.run(p, backend="c")
