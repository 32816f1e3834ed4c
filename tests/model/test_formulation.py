"""The formulation, Mission -> Problem (issue 3, model/).

Reference values come from independent sources named in each test: the
analytic gravity gradient of lincov.astro.gravity (itself checked against
finite differences in tests/astro), central finite differences of measurement
models written here in NumPy, and closed forms for the Gauss-Markov terms.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import lincov
from lincov.model.problem import T

HERE = Path(__file__).parent / "missions"
MU = 3.986004418e14
W_EARTH = 7.2921159e-5


@pytest.fixture(scope="module")
def beacon_problem():
    return lincov.formulate(lincov.load(HERE / "orbiter_beacon.yaml"))


@pytest.fixture(scope="module")
def imu_problem():
    return lincov.formulate(lincov.load(HERE / "imu_vehicle.yaml"))


def numeric(problem, expr, values: dict, t: float = 0.0):
    """Evaluate a Problem expression with signal values given as {obj.q: (3,)}."""
    sub = {T: t}
    for s in problem.signals:
        key = f"{s.obj}.{s.quantity}"
        if key in values:
            sub[s.symbol] = values[key][s.component]
    e = sp.sympify(expr).xreplace(sub)
    if isinstance(e, sp.MatrixBase):
        return np.array(e.evalf(), dtype=float)
    return float(e.evalf())


def dense(problem, blocks, values, t=0.0):
    n = problem.n
    M = np.zeros((n, n))
    for b in blocks:
        m, k = b.shape
        M[b.row0:b.row0 + m, b.col0:b.col0 + k] += numeric(problem, b.expr, values, t)
    return M


def test_layout_follows_figure_2_1(beacon_problem, imu_problem):
    # thesis figure 2-1: per platform r, v, then coupled sensors, then the rest;
    # beacons carry position errors only; terms left out of `model` get no state
    assert [s.path for s in beacon_problem.states] == [
        "sat1.r[0]", "sat1.r[1]", "sat1.r[2]", "sat1.v[0]", "sat1.v[1]", "sat1.v[2]",
        "sat1.radio.clock_bias", "sat1.radio.clock_drift", "sat1.radio.delay_bias",
        "station.r[0]", "station.r[1]", "station.r[2]",
        "station.radio.clock_bias", "station.radio.clock_drift"]
    assert [s.path for s in beacon_problem.states if s.consider] == ["sat1.radio.clock_drift"]
    # the IMU feeds the velocity error, so it comes before the position fix although written after it
    groups = [g.path for g in imu_problem.groups]
    assert groups == ["rocket.r", "rocket.v", "rocket.imu.misalignment", "rocket.imu.gyro_drift",
                      "rocket.imu.accel_bias", "rocket.imu.accel_sf", "rocket.fix.bias"]
    units = {s.path: s.units for s in imu_problem.states}
    assert units["rocket.imu.gyro_drift[0]"] == "rad/s" and units["rocket.v[2]"] == "m/s"


def test_gravity_gradient_block_matches_astro(beacon_problem):
    # reference: lincov.astro.gravity.gradient (analytic; checked against finite differences in tests/astro)
    from lincov.astro.gravity import gradient

    r = np.array([6.9e6, 1.2e6, -0.4e6])
    F = dense(beacon_problem, beacon_problem.F, {"sat1.r": r})
    np.testing.assert_allclose(F[3:6, 0:3], gradient(r, MU), rtol=1e-12)
    np.testing.assert_array_equal(F[0:3, 3:6], np.eye(3))
    # the beacon's body-fixed position error does not move
    assert not F[9:12].any() and not F[:, 9:12].any()


def test_sensor_terms_dynamics_and_noise(beacon_problem):
    # closed forms: clock_bias' = clock_drift (+ noise 1e-22); clock_drift' = -x/tau,
    # Gauss-Markov intensity q = 2 sigma^2 / tau with sigma = 1e-9, tau = 1 h
    F = dense(beacon_problem, beacon_problem.F, {"sat1.r": np.array([7e6, 0, 0])})
    Q = dense(beacon_problem, beacon_problem.Q, {})
    assert F[6, 7] == 1.0 and F[7, 7] == pytest.approx(-1 / 3600)
    assert Q[6, 6] == pytest.approx(1e-22) and Q[7, 7] == pytest.approx(2 * 1e-18 / 3600)
    assert Q[3, 3] == pytest.approx(1e-10) and Q[8, 8] == 0.0
    const = {(b.row0, b.col0): b.constant for b in beacon_problem.F}
    assert const[(6, 7)] and not const[(3, 0)]  # G_R varies along the orbit


def test_range_sensitivity_matches_finite_differences(beacon_problem):
    # reference: central differences of rho(r_sat, R(t) (r_station + e_body)) written here in NumPy
    (meas,) = beacon_problem.measurements
    t = 1234.0
    r_sat = np.array([6.8e6, 1.5e6, 2e5])
    th = W_EARTH * t
    R = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    rb = np.array([6.2e6, 1.1e6, 0.0])
    r_st = R @ rb

    def rho(dsat, dbody):
        return np.linalg.norm(R @ (rb + dbody) - (r_sat + dsat))

    b = np.zeros(beacon_problem.n)
    for i, e in meas.sensitivity:
        b[i] = numeric(beacon_problem, e, {"sat1.r": r_sat, "station.r": r_st}, t)
    h = 1.0
    for k in range(3):
        d = np.zeros(3)
        d[k] = h
        np.testing.assert_allclose(b[k], (rho(d, 0 * d) - rho(-d, 0 * d)) / (2 * h), rtol=1e-7)
        np.testing.assert_allclose(b[9 + k], (rho(0 * d, d) - rho(0 * d, -d)) / (2 * h), rtol=1e-7, atol=1e-12)
    c = 299792458.0
    assert b[6] == pytest.approx(c) and b[8] == pytest.approx(c)  # own clock and delay bias
    # the model uses the host's terms only: the far end's clock states do not enter
    assert b[7] == 0 and not b[12:14].any() and not b[3:6].any()
    assert numeric(beacon_problem, meas.variance, {}) == pytest.approx(9.0)


def test_constraints_line_of_sight_and_elevation(beacon_problem):
    # geometry by hand: the station at longitude 10 deg; a satellite straight above it is
    # visible, one on the far side of the Earth is not (elevation below the 5 deg mask)
    (meas,) = beacon_problem.measurements
    kinds = sorted(c.kind for c in meas.constraints)
    assert kinds == ["elevation"]  # a beacon end: its mask replaces the occultation test
    lon = np.radians(10)
    up = np.array([np.cos(lon), np.sin(lon), 0])
    site = up * (6378137.0 + 500.0)
    for sat, expected in ((up * 7e6, True), (-up * 7e6, False)):
        value = sp.sympify(meas.constraints[0].expr).xreplace(
            {**{s.symbol: sat[s.component] for s in beacon_problem.signals if s.obj == "sat1" and s.quantity == "r"},
             **{s.symbol: site[s.component] for s in beacon_problem.signals
                if s.obj == "station" and s.quantity == "r"}})
        assert bool(value) is expected


def test_imu_velocity_error_block(imu_problem):
    # thesis 3.1: e_v' gets M_x(S) e_psi + e_bias + M_diag(S) e_sf; S given here by hand
    S = np.array([0.3, -2.0, 9.0])
    F = dense(imu_problem, imu_problem.F, {"rocket.S": S, "rocket.r": np.array([6.7e6, 0, 1e5])})
    Mx = np.array([[0, -S[2], S[1]], [S[2], 0, -S[0]], [-S[1], S[0], 0]])
    np.testing.assert_allclose(F[3:6, 6:9], Mx)
    np.testing.assert_allclose(F[3:6, 12:15], np.eye(3))
    np.testing.assert_allclose(F[3:6, 15:18], np.diag(S))
    np.testing.assert_allclose(F[6:9, 9:12], np.eye(3))  # misalignment' = dcm(body(host), inertial) gyro_drift
    np.testing.assert_allclose(np.diag(F)[9:15], [-1 / 3600] * 3 + [-1 / 1800] * 3)


def test_initial_covariance_defaults_and_correlations(imu_problem):
    P = imu_problem.P0
    d = np.sqrt(np.diag(P))
    np.testing.assert_allclose(d[0:6], [10, 10, 10, 0.1, 0.1, 0.2])
    assert P[0, 3] == pytest.approx(0.5 * 10 * 0.1)
    np.testing.assert_allclose(d[6:9], 1e-4)  # implementation `initial`
    np.testing.assert_allclose(d[9:12], 1e-7)  # Markov steady-state sigma
    np.testing.assert_allclose(d[15:18], 1e-5)
    assert d[18] == pytest.approx(1.0)


def test_update_form_and_phases(beacon_problem, imu_problem):
    assert beacon_problem.simulation.update == "shepperd"  # consider states present
    assert imu_problem.simulation.update == "reduced"  # none: the cheapest valid form
    times = imu_problem.simulation.times()
    assert times[0] == 0 and times[-1] == 60 and np.isclose(np.diff(times)[:40], 0.5).all()
    assert len(times) == 41 + 40


def _variant(tmp_path, name, edit, csv=None):
    """A copy of a test mission with one edit, in tmp_path (with its trajectory file)."""
    text = edit((HERE / name).read_text())
    (tmp_path / "rocket.csv").write_text(csv if csv is not None else (HERE / "rocket.csv").read_text())
    path = tmp_path / name
    path.write_text(text)
    return path


def test_bad_trajectory_row_is_a_diagnostic(tmp_path):
    rows = (HERE / "rocket.csv").read_text().splitlines()
    rows[10], rows[11] = rows[11], rows[10]  # times out of order at line 12 of the file
    path = _variant(tmp_path, "imu_vehicle.yaml", lambda s: s, "\n".join(rows) + "\n")
    with pytest.raises(lincov.SpecError) as err:
        lincov.formulate(lincov.load(path))
    (d,) = err.value.diagnostics
    assert d.span.file.endswith("rocket.csv") and d.span.line == 12
    assert "trajectory of rocket" in d.message and "imu_vehicle.yaml" in d.hint


def test_trajectory_must_cover_the_run(tmp_path):
    path = _variant(tmp_path, "imu_vehicle.yaml", lambda s: s.replace("end: 60 s", "end: 600 s"))
    with pytest.raises(lincov.SpecError, match="covers 0 s to 70 s"):
        lincov.formulate(lincov.load(path))


def test_a_second_body_formulates_and_moves(tmp_path):
    # issue 13: adding the Moon (catalog conic about the Earth) to an Earth mission gives the
    # Moon signals of its own and leaves the Earth at the origin
    path = _variant(tmp_path, "orbiter_beacon.yaml",
                    lambda s: s.replace("sensors:\n  radio:", "  moon: {}\nsensors:\n  radio:", 1))
    problem = lincov.formulate(lincov.load(path))
    assert {s.obj for s in problem.signals} >= {"moon"}
    assert any(tr.name == "moon" for tr in problem.trajectories)


def test_given_sensitivity_must_agree_with_the_model(tmp_path):
    # `sensitivity:` beside `measurement:` is checked; here the sign of host.dr is wrong
    def edit(s):
        return s.replace("    variance: sigma^2\n    constraints:",
                         "    sensitivity:\n      host.dr: unit(other.r - host.r)\n      clock_bias: c\n"
                         "      delay_bias: c\n      other.dr: unit(other.r - host.r)\n"
                         "    variance: sigma^2\n    constraints:", 1)
    path = _variant(tmp_path, "orbiter_beacon.yaml", edit)
    with pytest.raises(lincov.SpecError, match="(does not agree|disagrees) with the derivative"):
        lincov.formulate(lincov.load(path))
    good = _variant(tmp_path, "orbiter_beacon.yaml",
                    lambda s: edit(s).replace("host.dr: unit(other.r - host.r)", "host.dr: -unit(other.r - host.r)"))
    problem = lincov.formulate(lincov.load(good))
    assert len(problem.measurements[0].sensitivity) == 3 + 2 + 3


def test_update_form_validity(tmp_path):
    path = _variant(tmp_path, "orbiter_beacon.yaml", lambda s: s.replace("update: auto", "update: reduced"))
    with pytest.raises(lincov.SpecError, match="reduced cannot be used with consider states"):
        lincov.formulate(lincov.load(path))


def test_range_rate_to_a_beacon_folds_velocity_into_the_body_frame_error(tmp_path):
    # reference: central differences of the range rate with the beacon's inertial state
    # r_i = R(t) (r_b + e), v_i = w x r_i (a body-fixed position error moves with the Earth)
    # (a range rate: m/s, so the clock term is c * drift and the variance (m/s)^2, its number in 1/s)
    path = _variant(tmp_path, "orbiter_beacon.yaml", lambda s: s.replace(
        "measurement: rho + c*(clock_bias + delay_bias)",
        "measurement: dot(other.r - host.r, other.v - host.v) / rho + c*clock_drift").replace(
        "variance: sigma^2", "variance: (1e-3 * sigma)^2"))
    problem = lincov.formulate(lincov.load(path))
    (meas,) = problem.measurements
    t = 777.0
    th = W_EARTH * t
    R = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    w = np.array([0, 0, W_EARTH])
    rb = np.array([6.2e6, 1.1e6, 0.0])
    r_sat, v_sat = np.array([6.8e6, 1.5e6, 2e5]), np.array([-1500.0, 7400.0, 300.0])

    def rdot(dr=np.zeros(3), dv=np.zeros(3), db=np.zeros(3)):
        ri = R @ (rb + db)
        vi = np.cross(w, ri)
        rs, vs = r_sat + dr, v_sat + dv
        return np.dot(ri - rs, vi - vs) / np.linalg.norm(ri - rs)

    r_st = R @ rb
    values = {"sat1.r": r_sat, "sat1.v": v_sat, "station.r": r_st, "station.v": np.cross(w, r_st)}
    b = np.zeros(problem.n)
    for i, e in meas.sensitivity:
        b[i] = numeric(problem, e, values, t)
    for k in range(3):
        d = np.zeros(3)
        d[k] = 1.0
        np.testing.assert_allclose(b[k], (rdot(dr=d) - rdot(dr=-d)) / 2, rtol=1e-6, atol=1e-12)
        np.testing.assert_allclose(b[3 + k], (rdot(dv=1e-3 * d) - rdot(dv=-1e-3 * d)) / 2e-3, rtol=1e-6)
        np.testing.assert_allclose(b[9 + k], (rdot(db=d) - rdot(db=-d)) / 2, rtol=1e-6, atol=1e-12)


def test_a_mission_without_platforms_is_a_diagnostic_not_a_crash(tmp_path):
    """Found by the studio: an empty workspace has no error state to analyse."""
    import lincov
    from lincov.spec.diagnostics import SpecError

    path = tmp_path / "empty.yaml"
    path.write_text("lincov: 1\nname: empty\nbodies: {earth: {}}\nsimulation: {end: 10 s, step: 1 s}\n")
    with pytest.raises(SpecError) as exc:
        lincov.formulate(lincov.load(path))
    assert [str(d) for d in exc.value.diagnostics] == [
        f"{path}:1:1: error: the mission has no error states: it has no platform to analyse; "
        "add a platform (docs/LANGUAGE.md section 6)"]
