"""A rover's surface constraint (issue 14, LANGUAGE.md section 6).

Independent reference (numpy here): a rover parked at a body-fixed point p of
a rotating Mars. Its errors live in the body frame (SEMANTICS.md), with
e_r' = e_v and e_v' = u_v (white, intensity q per axis), so over a step dt
Phi = [[I, dt I], [0, I]] and Qd = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]
exactly. The height h = |r| - R has dh/dr_body = p' / |p| (the rotation
cancels), so each update is a scalar Kalman update with H = [p'/|p|, 0] and
variance sigma^2.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import lincov

ROOT = Path(__file__).resolve().parents[2]

MISSION = """\
lincov: 1
bodies:
  mars: {{}}
platforms:
  rover:
    type: rover
    body: mars
    trajectory: {{file: parked.csv, columns: [t, x, y, z], frame: body_fixed}}
    process_noise: {{velocity: {q} m^2/s^3}}
    surface_constraint: {{sigma: {sigma} m, frequency: 0.5 Hz}}
simulation:
  end: 200 s
  step: 1 s
  output: {{every: 10 s, covariance: [end]}}
initial_covariance:
  rover.r: 10 m
  rover.v: 0.1 m/s
"""


def test_surface_constraint_is_a_height_measurement(tmp_path):
    q, sigma = 1e-6, 0.5
    R = 3396.19e3  # the catalog's Mars radius: the parked point is on the sphere
    lat, lon = math.radians(20.0), math.radians(-35.0)
    p = R * np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
    (tmp_path / "parked.csv").write_text("".join(f"{t},{float(p[0])!r},{float(p[1])!r},{float(p[2])!r}\n" for t in range(0, 201, 20)))
    (tmp_path / "m.yaml").write_text(MISSION.format(q=q, sigma=sigma))
    problem = lincov.formulate(lincov.load(tmp_path / "m.yaml"))
    assert [m.name for m in problem.measurements] == ["rover.surface_constraint"]
    res = lincov.run(problem)
    dt = 1.0
    Phi = np.block([[np.eye(3), dt * np.eye(3)], [np.zeros((3, 3)), np.eye(3)]])
    Qd = q * np.block([[dt**3 / 3 * np.eye(3), dt**2 / 2 * np.eye(3)], [dt**2 / 2 * np.eye(3), dt * np.eye(3)]])
    H = np.concatenate([p / np.linalg.norm(p), np.zeros(3)])
    P = np.diag([100.0] * 3 + [0.01] * 3)
    nxt = 0.0  # the schedule of SEMANTICS.md: due when next <= t, then next += 1/f
    for t in np.arange(1.0, 201.0):
        P = Phi @ P @ Phi.T + Qd
        if nxt <= t + 1e-9:
            nxt += 2.0
            U = P @ H
            P = P - np.outer(U, U) / (H @ U + sigma**2)
    got = res.covariance(200.0)
    assert np.max(np.abs(got - P)) <= 1e-9 * np.max(np.abs(P))
    # the vertical error is held near sigma, the horizontal ones are not
    up = H[:3]
    assert math.sqrt(up @ got[:3, :3] @ up) < 0.6
    assert math.sqrt(np.trace(got[:3, :3]) - up @ got[:3, :3] @ up) > 10.0


def test_good_mission_takes_the_pseudo_measurement():
    p = lincov.formulate(lincov.load(ROOT / "tests" / "missions" / "good" / "rover_surface.yaml"))
    res = lincov.run(p)
    assert np.asarray(res.measurements.taken).sum() == 600
    assert {str(s) for s in res.measurements.sensor} == {"rover_1.surface_constraint"}
    assert res.sigma("rover_1.r")[-1][0] == pytest.approx(0.2, abs=0.05)  # x is up at the equator, lon ~ 0
