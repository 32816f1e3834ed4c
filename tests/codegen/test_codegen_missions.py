"""Parity of the generated C program with the numpy engine on every example
mission and every mission of tests/missions/good/ (formulated by lincov.formulate).

Reference numbers: lincov.engine.run on the same Problem; 1e-9 relative,
1e-12 absolute, identical measurement log (ARCHITECTURE.md Backends).  Long
missions are cut to their first 300 steps (a dataclasses.replace of the
simulation end): every formulated feature is still exercised, at test speed.
"""
from __future__ import annotations

import dataclasses

import pytest

from codegen_support import ROOT, assert_parity, needs_cc

MAX_STEPS = 300
MISSIONS = sorted(
    [p for p in (ROOT / "examples").glob("*/mission.yaml")]
    + [p for p in (ROOT / "tests" / "missions" / "good").glob("*.yaml")]
)


def _problem(path):
    import lincov

    try:
        problem = lincov.formulate(lincov.load(path))
    except Exception as exc:  # the spec/model stages own these diagnostics, not codegen
        pytest.skip(f"{path.name} does not formulate yet: {type(exc).__name__}: {str(exc).splitlines()[0][:200]}")
    times = problem.simulation.times()
    if len(times) > MAX_STEPS + 1:
        sim = dataclasses.replace(problem.simulation, end=float(times[MAX_STEPS]))
        problem = dataclasses.replace(problem, simulation=sim)
    return problem


#: residual sigma = sqrt(b' E b) is cancellation-limited on some missions.  sensitivity_explicit:
#: a crosslink between two orbiters whose absolute positions are unobservable (variances
#: 1.4e8 m^2) while the range residual sigma is 0.2 m, so b' E b cancels ~3.5e9-fold and
#: a 3e-15 relative rounding difference in E moves it by up to ~3e-6 (measured 2.5e-6 with
#: stm, 1.4e-6 with rk4 when the final covariance is kept); its variances agree to 1e-10.
RS_RTOL = {"sensitivity_explicit.yaml": 1e-5}


@needs_cc
@pytest.mark.parametrize("path", MISSIONS, ids=[str(p.relative_to(ROOT)) for p in MISSIONS])
def test_mission_c_matches_numpy(path):
    from lincov.codegen import generate, run_problem
    from lincov.engine import run as engine_run

    problem = _problem(path)
    files = generate(problem)
    for name in files:  # trajectory tables travel beside the source as text files
        assert "/" not in name
    assert_parity(run_problem(problem), engine_run(problem), rs_rtol=RS_RTOL.get(path.name, 1e-6))
