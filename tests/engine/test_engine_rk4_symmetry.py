"""The RK4 step's symmetrization (engine/propagation.py ``Propagator.rk4``): for an exactly
symmetric E and a Q whose (i, j) and (j, i) entries are one expression
(``Dynamics.q_exactly_symmetric``), every stage is exactly symmetric, so ``E <- (E + E')/2``
changes no bit and the step skips it.  The reference is the step with the symmetrization: the
runs of every rk4 mission of the repository (the corpus, the example, the benchmarks,
shortened) give the same numbers bit for bit either way, updates of every kind in between."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import lincov
from lincov.engine import propagation
from lincov.engine.dynamics import Dynamics

ROOT = Path(__file__).resolve().parents[2]
RK4 = [ROOT / "tests/missions/good/language_8_simulation.yaml", ROOT / "examples/shuttle/mission.yaml",
       ROOT / "benchmarks/missions/b1_constellation.yaml", ROOT / "benchmarks/missions/b2_imu_vehicle.yaml",
       ROOT / "benchmarks/missions/b3_n200.yaml"]


def _short(path: Path, steps: int = 60):
    problem = lincov.formulate(lincov.load(path))
    assert problem.simulation.integrator == "rk4"
    times = problem.simulation.times()
    end = float(times[min(steps, len(times) - 1)])
    return dataclasses.replace(problem, simulation=dataclasses.replace(problem.simulation, end=end))


@pytest.mark.parametrize("path", RK4, ids=lambda p: p.stem)
def test_the_skipped_symmetrization_changes_no_bit(path, monkeypatch):
    problem = _short(path)
    calls = []
    real = propagation.symmetrize

    def counted(E, work):
        calls.append(1)
        real(E, work)
    monkeypatch.setattr(propagation, "symmetrize", counted)
    skipped = lincov.run(problem, backend="numpy")
    assert not calls  # these missions' Q is symmetric entry by entry: no symmetrization ran
    init = Dynamics.__init__

    def asymmetric(self, *args, **kw):
        init(self, *args, **kw)
        self.q_exactly_symmetric = False
    monkeypatch.setattr(Dynamics, "__init__", asymmetric)
    done = lincov.run(problem, backend="numpy")
    assert calls  # the step as before: symmetrized every step
    for name in ("variance", "covariance"):
        a, b = skipped.dataset[name].values, done.dataset[name].values
        assert np.array_equal(a, b), name
    assert np.array_equal(skipped.measurements.residual_sigma, done.measurements.residual_sigma, equal_nan=True)


def test_a_q_written_two_ways_keeps_the_symmetrization():
    """Entries (i, j) and (j, i) that are different expressions (equal to 1e-12, which Dynamics
    accepts) may round differently: the step then symmetrizes as before."""
    import sympy as sp
    from lincov.engine.expressions import Compiler
    from lincov.model.problem import Block

    problem = _short(RK4[0], steps=2)
    Q = sp.Matrix([[1.0, sp.Float(0.1) * 3], [sp.Float(0.3), 1.0]])  # 0.30000000000000004 and 0.3
    two_ways = dataclasses.replace(problem, Q=(*problem.Q, Block(0, 0, sp.ImmutableMatrix(Q), "two ways")))
    assert not Dynamics(two_ways, Compiler(two_ways)).q_exactly_symmetric
    assert Dynamics(problem, Compiler(problem)).q_exactly_symmetric
