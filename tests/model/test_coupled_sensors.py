"""Sensors coupled through their error terms (issue 14, LANGUAGE.md section 5
"Coupled sensors"), on tests/missions/good/coupled_sensors.yaml.

Independent reference (numpy/SciPy here, no lincov numerics): the attitude
states [st.mount (3), align.residual, imu.misalignment (3), imu.gyro_drift (3)]
have dynamics of their own (no position or velocity error enters them) and the
two sensors measure only them, so their marginal covariance is a Kalman filter
of its own: F and Q written from the mission text (misalignment' = drift,
thesis 3.1 with an inertial attitude; drift' = -drift/tau; residual' =
-residual/600 + drift_z; constant mount), discretized exactly by Van Loan's
matrix exponential, and one batch update per measurement time.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

import lincov

ROOT = Path(__file__).resolve().parents[2]
GOOD = ROOT / "tests" / "missions" / "good" / "coupled_sensors.yaml"
ARCSEC = math.pi / 180 / 3600

# lib:sensors/imu, implementation litton_a190 (the default)
Q_ARW, TAU_D, SIG_D = 7.6e-13, 3600.0, 0.01 * math.pi / 180 / 3600
SIG_ST, SIG_AL = 5 * ARCSEC, 20 * ARCSEC


def test_layout_keeps_coupled_sensors_together():
    p = lincov.formulate(lincov.load(GOOD))
    # written order st, align, imu: all three are one cluster (st and align use the imu's
    # terms, the imu feeds the velocity error), so they follow r and v, in written order
    assert [g.path for g in p.groups] == ["sat1.r", "sat1.v", "sat1.st.mount", "sat1.align.residual",
                                          "sat1.imu.misalignment", "sat1.imu.gyro_drift", "sat1.imu.accel_bias",
                                          "sat1.imu.accel_sf"]


def test_sensitivity_and_rate_reach_the_other_sensors_states():
    p = lincov.formulate(lincov.load(GOOD))
    mis, drift = p.indices("sat1.imu.misalignment"), p.indices("sat1.imu.gyro_drift")
    mount, res = p.indices("sat1.st.mount"), p.indices("sat1.align.residual")[0]
    st = [m for m in p.measurements if m.sensor.startswith("sat1.st")]
    for k, m in enumerate(st):  # d(misalignment + mount)_k
        assert dict(m.sensitivity) == {mis[k]: 1, mount[k]: 1}
    F = np.zeros((p.n, p.n))
    for b in p.F:
        if b.constant:
            F[b.row0:b.row0 + b.shape[0], b.col0:b.col0 + b.shape[1]] += np.array(b.expr, dtype=float)
    assert F[res, drift[2]] == 1.0 and F[res, res] == pytest.approx(-1 / 600, rel=1e-15)
    assert F[res, drift[0]] == 0.0 and F[res, drift[1]] == 0.0


def _reference(times, meas_times_st, meas_times_al):
    n = 10  # mount 0:3, residual 3, misalignment 4:7, drift 7:10
    F = np.zeros((n, n))
    F[4:7, 7:10] = np.eye(3)
    F[7:10, 7:10] = -np.eye(3) / TAU_D
    F[3, 3] = -1 / 600
    F[3, 9] = 1.0
    Q = np.zeros((n, n))
    Q[4:7, 4:7] = Q_ARW * np.eye(3)
    Q[7:10, 7:10] = 2 * SIG_D**2 / TAU_D * np.eye(3)
    Q[3, 3] = 1e-14
    P = np.diag([(10 * ARCSEC) ** 2] * 3 + [ARCSEC**2] + [(20 * ARCSEC) ** 2] * 3 + [SIG_D**2] * 3)
    H_st = np.hstack([np.eye(3), np.zeros((3, 1)), np.eye(3), np.zeros((3, 3))])
    H_al = np.zeros((1, n))
    H_al[0, 3] = 1.0
    for t0, t1 in zip(times[:-1], times[1:]):
        dt = t1 - t0
        M = scipy.linalg.expm(np.block([[-F, Q], [np.zeros((n, n)), F.T]]) * dt)  # Van Loan
        Phi = M[n:, n:].T
        Qd = Phi @ M[:n, n:]
        P = Phi @ P @ Phi.T + Qd
        rows, noise = [], []
        if any(abs(t1 - tm) < 1e-9 for tm in meas_times_st):
            rows.append(H_st)
            noise += [SIG_ST**2] * 3
        if any(abs(t1 - tm) < 1e-9 for tm in meas_times_al):
            rows.append(H_al)
            noise += [SIG_AL**2]
        if rows:
            H, R = np.vstack(rows), np.diag(noise)
            P = P - P @ H.T @ np.linalg.solve(H @ P @ H.T + R, H @ P)
    return P


def test_attitude_covariance_equals_its_own_kalman_filter():
    p = lincov.formulate(lincov.load(GOOD))
    res = lincov.run(p)
    log = res.measurements
    taken = np.asarray(log.taken, dtype=bool)
    st_t = sorted({float(t) for t, s, k in zip(log.time, log.sensor, taken) if k and str(s).startswith("sat1.st")})
    al_t = sorted({float(t) for t, s, k in zip(log.time, log.sensor, taken) if k and str(s) == "sat1.align"})
    # the schedule (SEMANTICS.md "Scheduling"): `next` starts at start; at each step end t
    # a schedule is due when next <= t, and then next += 1/f
    def due(period):
        out, nxt = [], 0.0
        for t in p.simulation.times()[1:]:
            if nxt <= t + 1e-9:
                out.append(float(t))
                nxt += period
        return out

    assert st_t == due(10.0) and al_t == due(20.0)
    assert al_t[:3] == [10.0, 20.0, 40.0]
    ref = _reference(p.simulation.times(), st_t, al_t)
    order = [*p.indices("sat1.st.mount"), *p.indices("sat1.align.residual"), *p.indices("sat1.imu.misalignment"),
             *p.indices("sat1.imu.gyro_drift")]
    got = res.covariance(p.simulation.end)[np.ix_(order, order)]
    assert np.max(np.abs(got - ref)) <= 1e-9 * np.max(np.abs(ref))
