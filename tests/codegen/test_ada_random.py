"""Parity of the generated Ada program with the numpy engine on random block
structures (hypothesis, derandomized so that the GNAT builds are reused from
the build cache between runs).

The Problems are those of the C target's random test
(tests/codegen/test_codegen_random.py ``problems``): overlapping F blocks
mixing constant and time-varying entries, random sparse sensitivities, every
valid update form and integrator.  Reference numbers: lincov.engine.run on the
same Problem; 1e-9 relative, 1e-12 absolute, identical measurement log.
"""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

from codegen_support import HERE, assert_parity, load_module
from lincov.codegen.ada_program import gnat_available, run_problem_ada
from codegen_support import engine_run

RANDOM = load_module(HERE / "test_codegen_random.py", "codegen_random_problems_for_ada")


@pytest.mark.skipif(not gnat_available(), reason="GNAT (gnatmake) is not on PATH")
@settings(max_examples=3, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(RANDOM.problems())
def test_random_structures_match_numpy(problem):
    assert_parity(run_problem_ada(problem), engine_run(problem))
