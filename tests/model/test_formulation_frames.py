"""Built-in attitude frames and body(host) in sensor equations (issue 11 section 3).

A platform's ``attitude:`` may be any frame of LANGUAGE.md section 9 (inertial,
body_fixed(b), ric(p), enu(b) or a custom frame) and ``body(host)`` is the frame
it names, in rates (the IMU's misalignment rate) and in measurements.  References
are written here in NumPy from the definitions: the RIC axes i_r = r/|r|,
i_c = (r x v)/|r x v|, i_i = i_c x i_r (columns of body -> inertial); the
body-fixed frame R(t) = rotation about z by w t (SEMANTICS.md, body rotation).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import lincov
from lincov.model.problem import T

HERE = Path(__file__).parent / "missions"
W_EARTH = 7.2921159e-5

ORBITER = """\
lincov: 1
name: attitude frames
include: [lib:sensors/imu]
bodies:
  earth:
    mu: 3.986004418e14 m^3/s^2
    radius: 6378.137 km
    rotation: "[0, 0, 7.2921159e-5] rad/s"
sensors:
  los_x:
    associated_bodies:
      other: {type: platform}
    parameters:
      sigma: {units: m}
    measurement: (dcm(inertial, body(host)) * (other.r - host.r))[0]
    variance: sigma^2
    implementations:
      basic: {parameters: {sigma: 10 m}}
platforms:
  sat1:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0.001, i: 51.6 deg, raan: 10 deg, argp: 0 deg, nu: 0 deg}
    attitude: ATTITUDE
    sensors:
      imu: {sensor: imu}
      los: {sensor: los_x}
  sat2:
    type: orbiter
    central_body: earth
    elements: {a: 7100 km, e: 0.001, i: 51.6 deg, raan: 10 deg, argp: 0 deg, nu: 5 deg}
measurements:
  - {sensor: sat1.los, other: [sat2], frequency: 0.1 Hz}
simulation: {end: 10 min, step: 10 s}
initial_covariance:
  sat1.r: 100 m
  sat1.v: 0.1 m/s
  sat2.r: 100 m
  sat2.v: 0.1 m/s
"""


def _problem(tmp_path, attitude):
    path = tmp_path / "m.yaml"
    path.write_text(ORBITER.replace("ATTITUDE", attitude))
    return lincov.formulate(lincov.load(path))


def _numeric(problem, expr, values, t):
    sub = {T: t}
    for s in problem.signals:
        key = f"{s.obj}.{s.quantity}"
        if key in values:
            sub[s.symbol] = values[key][s.component]
    return np.array(sp.sympify(expr).xreplace(sub).evalf(), dtype=float)


def _dense_F(problem, values, t):
    F = np.zeros((problem.n, problem.n))
    for b in problem.F:
        m, k = b.shape
        F[b.row0:b.row0 + m, b.col0:b.col0 + k] += _numeric(problem, b.expr, values, t).reshape(m, k)
    return F


def _group(problem, path):
    idx = [i for i, s in enumerate(problem.states) if s.path.startswith(path + "[")]
    return slice(idx[0], idx[-1] + 1)


R1 = np.array([5.1e6, 4.2e6, 2.3e6])
V1 = np.array([-4.1e3, 3.2e3, 5.5e3])
R2 = np.array([5.0e6, 4.5e6, 2.6e6])
S1 = np.array([0.1, -0.2, 0.05])  # specific force (the velocity_error blocks need one)


def _ric_to_inertial(r, v):
    i_r = r / np.linalg.norm(r)
    i_c = np.cross(r, v) / np.linalg.norm(np.cross(r, v))
    i_i = np.cross(i_c, i_r)
    return np.column_stack([i_r, i_i, i_c])


def _body_fixed_to_inertial(t):
    c, s = np.cos(W_EARTH * t), np.sin(W_EARTH * t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("attitude, reference", [
    ("ric(sat1)", lambda t: _ric_to_inertial(R1, V1)),
    ("body_fixed(earth)", _body_fixed_to_inertial),
    ("inertial", lambda t: np.eye(3)),
])
def test_imu_misalignment_rate_turns_with_the_attitude_frame(tmp_path, attitude, reference):
    # misalignment' = dcm(body(host), inertial) * gyro_drift (lib:sensors/imu, thesis 3.1):
    # the F block misalignment <- gyro_drift is the body -> inertial DCM
    problem = _problem(tmp_path, attitude)
    t = 432.0
    F = _dense_F(problem, {"sat1.r": R1, "sat1.v": V1, "sat1.S": S1, "sat1.a": S1, "sat2.r": R2, "sat2.v": V1}, t)
    block = F[_group(problem, "sat1.imu.misalignment"), _group(problem, "sat1.imu.gyro_drift")]
    np.testing.assert_allclose(block, reference(t), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("attitude, reference", [
    ("ric(sat1)", lambda t: _ric_to_inertial(R1, V1)),
    ("body_fixed(earth)", _body_fixed_to_inertial),
])
def test_dcm_to_body_of_host_in_a_measurement(tmp_path, attitude, reference):
    # h = (C' (r2 - r1))[0] with C body -> inertial: b for sat1.r is -C'[0], for sat2.r +C'[0]
    # (the attitude follows the nominal trajectory: the sensitivity is not differentiated through it)
    problem = _problem(tmp_path, attitude)
    (meas,) = problem.measurements
    t = 432.0
    b = np.zeros(problem.n)
    for i, e in meas.sensitivity:
        b[i] = _numeric(problem, e, {"sat1.r": R1, "sat1.v": V1, "sat2.r": R2}, t)
    row = reference(t).T[0]
    np.testing.assert_allclose(b[_group(problem, "sat1.r")], -row, rtol=1e-12)
    np.testing.assert_allclose(b[_group(problem, "sat2.r")], row, rtol=1e-12)
    np.testing.assert_allclose(b[_group(problem, "sat1.v")], 0.0, atol=1e-15)


def test_an_attitude_loop_is_a_diagnostic(tmp_path):
    # attitude: body(sat1) on sat1 names itself: a diagnostic, not a RecursionError
    with pytest.raises(lincov.SpecError, match="refers to body frames in a loop"):
        _problem(tmp_path, "body(sat1)")


ROVER = """\
lincov: 1
name: rover with an accelerometer bias
bodies:
  earth:
    mu: 3.986004418e14 m^3/s^2
    radius: 6378.137 km
    rotation: "[0, 0, 7.2921159e-5] rad/s"
sensors:
  accel:
    error_terms:
      accel_bias: {units: m/s^2, shape: 3, constant: true}
    velocity_error: accel_bias
    implementations:
      basic: {initial: {accel_bias: 1e-4 m/s^2}}
platforms:
  rover_1:
    type: rover
    body: earth
    trajectory: {file: TRAJECTORY, columns: [t, x, y, z], frame: body_fixed}
    sensors:
      accel: {sensor: accel}
simulation: {end: 5 min, step: 10 s}
initial_covariance:
  rover_1.r: 10 m
  rover_1.v: 0.1 m/s
"""


def test_a_rover_velocity_error_is_rotated_into_its_body_frame(tmp_path):
    # docs/FORMULATION.md: a rover's errors are in the rotating body frame, so
    # e_v' = u_v + R(t)' velocity_error, with R(t) body-fixed -> inertial
    path = tmp_path / "rover.yaml"
    csv = Path(__file__).resolve().parents[1] / "missions" / "good" / "rover.csv"
    (tmp_path / "rover.csv").write_text(csv.read_text())
    path.write_text(ROVER.replace("TRAJECTORY", "rover.csv"))
    problem = lincov.formulate(lincov.load(path))
    t = 123.0
    F = _dense_F(problem, {}, t)
    block = F[_group(problem, "rover_1.v"), _group(problem, "rover_1.accel.accel_bias")]
    np.testing.assert_allclose(block, _body_fixed_to_inertial(t).T, rtol=1e-12, atol=1e-15)
