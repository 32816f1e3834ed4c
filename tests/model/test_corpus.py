"""Every good mission of the repository formulates and runs on the numpy
backend; the ones formulation refuses today are refused with exactly the
listed reason (tests/missions/mission_corpus.py REFUSED).

A formulation regression on any mission of the corpus is a failure here, never
a skip of the backend tests (which run the same list: tests/codegen).
Reference values of the run: the initial covariance is the formulated P0's
diagonal, the output grid runs from the simulation's start to its end, and a
covariance has finite, non-negative variances.
"""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from lincov.engine import run as engine_run
from lincov.model.expressions import FormulationError


def _corpus():
    name = "mission_corpus"
    if name not in sys.modules:  # shared with tests/codegen (codegen_support.load_module)
        spec = importlib.util.spec_from_file_location(name, Path(__file__).parents[1] / "missions" / "mission_corpus.py")
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    return sys.modules[name]


CORPUS = _corpus()


@pytest.mark.parametrize("path", CORPUS.FORMULATING, ids=CORPUS.ident)
def test_good_mission_formulates_and_runs(path):
    # whole runs; the benchmark missions cut to their first steps (their whole runs are `make bench`)
    problem = CORPUS.short_problem(path) if path.parent == CORPUS.BENCH else CORPUS.problem(path)
    result = engine_run(problem)
    assert list(result.states) == [s.path for s in problem.states]
    sim = problem.simulation
    assert result.time[0] == sim.start and result.time[-1] == pytest.approx(sim.end, rel=1e-12)
    v = result.variance
    assert v.shape == (len(result.time), problem.n)
    assert np.isfinite(v).all() and (v >= 0).all()
    np.testing.assert_allclose(v[0], np.diag(np.asarray(problem.P0)), rtol=1e-12, atol=0)


def test_refused_missions_are_refused_for_the_listed_reason():
    # one test over the list (empty since several-body missions formulate, issue 13), so that
    # an empty list is not an empty parameter set
    import lincov

    for path in sorted(CORPUS.REFUSED):
        mission = lincov.load(path)  # a good mission: it loads
        try:
            lincov.formulate(mission)
        except FormulationError as exc:
            assert CORPUS.REFUSED[path] in str(exc), str(exc)
        else:
            pytest.fail(f"{CORPUS.ident(path)} formulates now: remove it from REFUSED in tests/missions/mission_corpus.py "
                        "(the C and Ada parity tests then cover it)")
