"""Trajectories by equation (issue 14, thesis 3.2), on
tests/missions/good/trajectory_equation.yaml.

The formulation evaluates r(t) and its symbolic derivatives at every step
boundary and midpoint and hands the backends a table whose rows interpolate to
themselves, so the nominal every backend reads equals the closed form written
here (numpy, not lincov): ship r = a0 [cos nt, sin nt, 0], v = a0 n [-sin, cos, 0],
a = -a0 n^2 [cos, sin, 0]; rover r_inertial = Rz(w t) r_body.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

import lincov

ROOT = Path(__file__).resolve().parents[2]
GOOD = ROOT / "tests" / "missions" / "good" / "trajectory_equation.yaml"
A0, N = 7000e3, 1.0780e-3  # the mission's constants
SPEED = 2.0


def _ship(t):
    c, s, z = np.cos(N * t), np.sin(N * t), np.zeros_like(t)
    return (A0 * np.stack([c, s, z], 1), A0 * N * np.stack([-s, c, z], 1), -A0 * N**2 * np.stack([c, s, z], 1))


def test_table_rows_are_the_closed_form_at_every_stage_time():
    p = lincov.formulate(lincov.load(GOOD))
    tr = p.trajectory("ship")
    grid = p.simulation.times()
    assert np.array_equal(tr.t, np.union1d(grid, (grid[:-1] + grid[1:]) / 2))
    for got, ref in zip((tr.r, tr.v, tr.a), _ship(tr.t)):
        assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_every_nominal_the_engine_reads_is_the_closed_form():
    p = lincov.formulate(lincov.load(GOOD))
    res = lincov.run(p)
    t = res.time
    for q, ref in zip("rva", _ship(t)):
        got = res.nominal(f"ship.{q}")
        assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(ref)), q
    # the rover: given in the body frame, turned with the Earth (w about z)
    R = p.body("earth").radius
    w = p.body("earth").rotation[2]
    lam = SPEED * t / R
    rb = R * np.stack([np.cos(lam), np.sin(lam), np.zeros_like(t)], 1)
    c, s = np.cos(w * t), np.sin(w * t)
    ri = np.stack([c * rb[:, 0] - s * rb[:, 1], s * rb[:, 0] + c * rb[:, 1], rb[:, 2]], 1)
    assert np.max(np.abs(res.nominal("rover_1.r") - ri)) <= 1e-9 * R
    # inertial speed: |w x r + R v_b|, v_b = speed east: at the equator (w R + speed)
    assert np.allclose(np.linalg.norm(res.nominal("rover_1.v"), axis=1), w * R + SPEED, rtol=1e-12)


def test_the_table_path_gives_the_same_run(tmp_path):
    """The same ship from a CSV of the closed form at the same rows runs to the same covariance."""
    p = lincov.formulate(lincov.load(GOOD))
    tr = p.trajectory("ship")
    rows = np.column_stack([tr.t, *(x for x in _ship(tr.t))])
    (tmp_path / "ship.csv").write_text("".join(",".join(repr(float(x)) for x in row) + "\n" for row in rows))
    text = GOOD.read_text().replace('trajectory: {r: "a0 * [cos(n*t), sin(n*t), 0]"}',
                                    "trajectory: {file: ship.csv, columns: [t, x, y, z, vx, vy, vz, ax, ay, az]}")
    (tmp_path / "m.yaml").write_text(text)
    a = lincov.run(p).variance
    b = lincov.run(lincov.formulate(lincov.load(tmp_path / "m.yaml"))).variance
    assert np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-30)) <= 1e-10
