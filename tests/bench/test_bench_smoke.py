"""Smoke tests of `make bench` (benchmarks/): its dense-numpy contender computes
the same numbers as lincov's engine, and the runner runs.

Reference numbers: ``lincov.engine.run``, the reference implementation of
docs/SEMANTICS.md.  dense-numpy is an independent re-implementation of the
covariance arithmetic (full matrices, Joseph form for every update form), so
agreement to 1e-9 relative checks both.
"""
from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "benchmarks"
sys.path.insert(0, str(BENCH))

from contenders import dense_numpy, filterpy_kf  # noqa: E402

from lincov.engine import run as engine_run  # noqa: E402
from lincov.model.problem import (  # noqa: E402
    Block,
    Body,
    Constraint,
    FixedTrajectory,
    Measurement,
    OrbiterTrajectory,
    Phase,
    Problem,
    Schedule,
    Signal,
    Simulation,
    State,
    StateGroup,
    T,
)

MU = 3.986004418e14  # m^3/s^2, Earth (any value works: both sides use the Problem's)


def _sig(obj, q, k):
    sym = sp.Symbol(f"{obj}.{q}[{k}]", real=True)
    return Signal(obj, q, k, sym), sym


def tiny_problem(update="joseph", integrator="rk4", beta=0.0, consider_clock=False) -> Problem:
    """One orbiter (r, v), a Markov clock bias and a time-varying drift term,
    ranging to a beacon on a rotating Earth, with a constraint and an off period."""
    sigs, r, bt = [], [], []
    for k in range(3):
        s, sym = _sig("sat", "r", k)
        sigs.append(s)
        r.append(sym)
    for k in range(3):
        s, sym = _sig("pad", "r", k)
        sigs.append(s)
        bt.append(sym)
    states = tuple(State(f"sat.r[{k}]", "m") for k in range(3)) + tuple(State(f"sat.v[{k}]", "m/s") for k in range(3)) + (
        State("sat.radio.clock_bias", "m"),
        State("sat.radio.drift", "m/s", consider=consider_clock),
    )
    groups = (
        StateGroup("sat.r", 0, 3, "sat", "r"),
        StateGroup("sat.v", 3, 6, "sat", "v"),
        StateGroup("sat.radio.clock_bias", 6, 7, "sat", "clock_bias", "radio"),
        StateGroup("sat.radio.drift", 7, 8, "sat", "drift", "radio"),
    )
    rv = sp.Matrix(r)
    rn = sp.sqrt(sum(x * x for x in r))
    # gravity gradient dg/dr = mu/|r|^3 (3 r r'/|r|^2 - I)  (thesis 2.3.1)
    G = MU / rn**3 * (3 * rv * rv.T / rn**2 - sp.eye(3))
    F = (
        Block(0, 3, sp.ImmutableMatrix(sp.eye(3)), True, "r' = v"),
        Block(3, 0, sp.ImmutableMatrix(G), False, "gravity gradient"),
        Block(6, 6, sp.ImmutableMatrix([[-1 / 600.0]]), True, "clock Markov"),
        Block(6, 7, sp.ImmutableMatrix([[1.0]]), True, "bias' = drift"),
        Block(7, 7, sp.ImmutableMatrix([[-1e-4 * (1 + sp.sin(T / 500))]]), False, "drift (time-varying)"),
    )
    Q = (
        Block(3, 3, sp.ImmutableMatrix(1e-8 * sp.eye(3)), True, "v noise"),
        Block(6, 6, sp.ImmutableMatrix([[2 * 4.0 / 600.0]]), True, "clock noise"),
        Block(7, 7, sp.ImmutableMatrix([[1e-9 * (1 + r[0] ** 2 / rn**2)]]), False, "drift noise"),
    )
    d = rv - sp.Matrix(bt)
    rho = sp.sqrt(d.dot(d))
    sens = tuple((k, d[k] / rho) for k in range(3)) + ((6, sp.Integer(1)),)
    meas = (
        Measurement("sat.radio->pad", "sat.radio", "pad", 0, sens, 25.0 + 1e-12 * rho**2,
                    (Constraint("expr", rho < 9.0e6, "range < 9000 km"),)),
        Measurement("sat.radio:x", "sat.radio", "", 1, ((0, sp.Integer(1)), (7, sp.Integer(100))), sp.Float(100.0)),
    )
    earth = Body("earth", MU, 6378137.0, 100e3, (0.0, 0.0, 7.292115e-5), 0.0, "point_mass")
    trajs = (
        OrbiterTrajectory("sat", "earth", (7.0e6, 0.0, 0.0), (0.0, 4.7e3, 6.0e3)),
        FixedTrajectory("pad", "earth", (6378137.0, 0.0, 0.0)),
    )
    P0 = np.diag([100.0, 100.0, 100.0, 1e-2, 1e-2, 1e-2, 4.0, 1e-4])
    P0[0, 3] = P0[3, 0] = 0.5
    sim = Simulation(0.0, 3000.0, (Phase(1000.0, 20.0), Phase(3000.0, 30.0)), underweighting=beta,
                     integrator=integrator, update=update)
    return Problem(
        name="tiny", states=states, groups=groups, bodies=(earth,), trajectories=trajs, signals=tuple(sigs),
        F=F, Q=Q, schedules=(Schedule("sat.radio", 1 / 40.0, off=((600.0, 900.0),)), Schedule("sat.radio", 1 / 90.0)),
        measurements=meas, simulation=sim, P0=P0,
    )


CASES = [
    dict(update="reduced"),
    dict(update="optimal", integrator="stm"),
    dict(update="joseph", beta=0.2),
    dict(update="shepperd", beta=0.2, consider_clock=True),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(f"{k}={v}" for k, v in c.items()))
def test_dense_numpy_reproduces_engine(case):
    problem = tiny_problem(**case)
    ref = engine_run(problem)  # reference: lincov.engine (docs/SEMANTICS.md)
    got = dense_numpy.run(problem)
    assert not got.capped
    np.testing.assert_allclose(got.time, ref.time, rtol=0, atol=1e-9)
    np.testing.assert_allclose(got.variance, ref.variance, rtol=1e-9, atol=1e-12)
    taken = int(np.count_nonzero(ref.measurements.taken))
    assert got.updates == taken
    assert 0 < taken < len(ref.measurements)  # the constraint and the off period both bite


def test_dense_numpy_cap_runs_first_steps():
    problem = tiny_problem()
    full = dense_numpy.run(problem)
    part = dense_numpy.run(problem, max_steps=7)
    assert part.steps == 7 and part.capped
    # the state after 7 steps is the full run's 7th output (output every step)
    np.testing.assert_allclose(part.variance[-1], full.variance[7], rtol=1e-12)


def test_filterpy_close_to_engine_and_refuses_consider():
    problem = tiny_problem(update="reduced")
    ref = engine_run(problem)  # reference: lincov.engine; filterpy discretizes differently (Van Loan)
    got = filterpy_kf.run(problem)
    rel = np.max(np.abs(got.variance[-1] - ref.variance[-1]) / ref.variance[-1])
    assert rel < 1e-2
    with pytest.raises(filterpy_kf.Unsupported):
        filterpy_kf.run(tiny_problem(update="shepperd", beta=0.2, consider_clock=True))


def test_van_loan_matches_closed_form():
    # scalar Markov x' = -x/tau + w, q: Phi = exp(-dt/tau), Qd = q tau/2 (1 - exp(-2 dt/tau))
    tau, q, dt = 300.0, 0.7, 40.0
    Phi, Qd = filterpy_kf.van_loan(np.array([[-1 / tau]]), np.array([[q]]), dt)
    assert Phi[0, 0] == pytest.approx(np.exp(-dt / tau), rel=1e-12)
    assert Qd[0, 0] == pytest.approx(q * tau / 2 * (1 - np.exp(-2 * dt / tau)), rel=1e-10)


def test_runner_quick_b3(tmp_path):
    # benchmarks/missions/b3_n100.yaml loads and formulates: tests/model/test_corpus.py
    out = subprocess.run(
        [sys.executable, str(BENCH / "run.py"), "--quick", "--only", "B3-n100",
         "--contenders", "dense-numpy,lincov-numpy", "--no-memory", "--results", str(tmp_path)],
        capture_output=True, text=True, timeout=300,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    files = list(tmp_path.glob("*.json"))
    assert len(files) == 1
    data = json.loads(files[0].read_text())
    rows = data["scenarios"]
    assert [r["scenario"] for r in rows] == ["B3-n100"]
    runs = rows[0]["contenders"]
    assert runs["dense-numpy"]["check"]["ok"] is True
    assert runs["lincov-numpy"]["seconds"] > 0
