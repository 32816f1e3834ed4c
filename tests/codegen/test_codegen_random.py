"""Parity with the numpy engine on random block structures (hypothesis, derandomized
so that the compiled programs are reused from the build cache between runs).

Random F made of overlapping blocks (the engine adds overlapping blocks entry
by entry; the code model must too), blocks mixing constant and time-varying
entries, random sparse sensitivities and every valid update form and
integrator.  Reference numbers: lincov.engine.run on the same Problem.
"""
from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings, strategies as st

from codegen_support import assert_parity, needs_cc
from lincov.codegen import BackendError, run_problem
from lincov.engine import NumericalError
from codegen_support import engine_run
from lincov.model.problem import (
    Block, Measurement, Phase, Problem, Schedule, Simulation, State, StateGroup, T,
)


@st.composite
def problems(draw):
    n = draw(st.integers(2, 6))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    F = []
    for b in range(draw(st.integers(1, 4))):
        r0, c0 = int(rng.integers(0, n)), int(rng.integers(0, n))
        m, k = int(rng.integers(1, n - r0 + 1)), int(rng.integers(1, n - c0 + 1))
        vals = rng.normal(scale=0.05, size=(m, k)) * (rng.random((m, k)) < 0.7)
        varying = rng.random() < 0.5
        rows = [[sp.Float(vals[i, j]) * (1 + sp.sin(T / 17) / 2 if varying and (i + j) % 2 == 0 else 1)
                 for j in range(k)] for i in range(m)]
        F.append(Block(r0, c0, sp.ImmutableMatrix(rows), not varying, f"F block {b}"))
    q = rng.random(n) * 1e-3
    Q = [Block(0, 0, sp.ImmutableMatrix(sp.diag(*[sp.Float(q[i]) * (1 + sp.cos(T / 9) / 2) for i in range(n)])), False, "Q")]
    A = rng.normal(size=(n, n))
    P0 = A @ A.T + n * np.eye(n)
    consider = tuple(bool(c) for c in (rng.random(n) < 0.25))
    form = draw(st.sampled_from(["joseph", "shepperd"] + ([] if any(consider) else ["optimal", "reduced"])))
    beta = 0.0 if form == "optimal" else float(draw(st.sampled_from([0.0, 0.25])))
    meas = []
    for j in range(draw(st.integers(1, 3))):
        idx = sorted(set(int(i) for i in rng.integers(0, n, size=int(rng.integers(1, n + 1)))))
        sens = tuple((i, sp.Float(rng.normal()) + (sp.sin(T / 5) if i == idx[0] else 0)) for i in idx)
        meas.append(Measurement(f"m{j}", f"p.s{j % 2}", "", j % 2, sens, sp.Float(0.1 + rng.random())))
    schedules = (Schedule("p.s0", float(draw(st.sampled_from([1.0, 0.3])))),
                 Schedule("p.s1", 0.5, off=((10.0, 20.0),)))
    sim = Simulation(0.0, 40.0, (Phase(15.0, 1.0), Phase(40.0, 2.5)), underweighting=beta,
                     integrator=draw(st.sampled_from(["rk4", "stm"])), update=form, covariance_times=(12.0,))
    states = tuple(State(f"p.x[{i}]", "1", consider[i]) for i in range(n))
    return Problem("random", states, (StateGroup("p.x", 0, n, "p", "x"),), (), (), (), tuple(F), tuple(Q),
                   schedules, tuple(meas), sim, P0)


@needs_cc
@settings(max_examples=4, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_random_structures_match_numpy(problem):
    try:
        reference = engine_run(problem)
    except NumericalError as ref:  # random F can drive E indefinite: both must stop alike
        with pytest.raises(BackendError) as exc:
            run_problem(problem)
        assert exc.value.exit_code == 3
        assert f"numerical failure at t={ref.time:.9g} in block {ref.block}" in exc.value.message
        return
    assert_parity(run_problem(problem), reference)
