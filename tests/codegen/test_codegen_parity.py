"""Parity of the generated C program with the numpy engine on hand-built Problems.

Reference numbers: lincov.engine.run on the same Problem (the reference
backend); tolerance 1e-9 relative, 1e-12 absolute (ARCHITECTURE.md Backends),
and the identical measurement log.
"""
from __future__ import annotations

import pytest

from codegen_support import HERE, ROOT, assert_parity, compile_all, load_module, needs_cc
from lincov.codegen import generate
from lincov.codegen.program import run_program
from codegen_support import engine_run
from lincov.results.binary import read_binary

P = load_module(HERE / "codegen_problems.py", "codegen_problems")
EP = load_module(ROOT / "tests" / "engine" / "problems.py", "engine_problems_for_codegen")

CASES = {
    # every update form, both integrators, consider + underweighting, off periods, phases
    "gauss_markov-reduced-rk4": lambda: P.gauss_markov("reduced", "rk4"),
    "gauss_markov-optimal-stm": lambda: P.gauss_markov("optimal", "stm"),
    "double_integrator-joseph-rk4": lambda: P.double_integrator("joseph", "rk4"),
    "double_integrator-shepperd-stm": lambda: P.double_integrator("shepperd", "stm"),
    "consider-shepperd-rk4": lambda: P.consider_underweight("shepperd", "rk4"),
    "consider-joseph-stm": lambda: P.consider_underweight("joseph", "stm"),
    # orbiter + beacon: line of sight and elevation constraints, J2, gravity gradient
    "orbiter_beacon-joseph-rk4": lambda: P.orbiter_beacon("joseph", "rk4"),
    "orbiter_beacon-reduced-stm-pointmass": lambda: P.orbiter_beacon("reduced", "stm", j2=False),
    # inertial and body-fixed tables, time-varying Q
    "tabulated-joseph-rk4": lambda: P.tabulated("joseph", "rk4"),
    "tabulated-optimal-stm": lambda: P.tabulated("optimal", "stm"),
    # states with no row in F or Q between active ones (rk4 visits the active rows only):
    # a random-constant bias that F reads, and a measurement bias that only the update touches
    "static-read-joseph-rk4": lambda: P.static_states(True, "joseph", "rk4"),
    "static-mirrored-shepperd-rk4": lambda: P.static_states(False, "shepperd", "rk4"),
    # the rk4 row panels: a non-contiguous component, runs of single states, Q between components
    "panels-read-joseph-rk4": lambda: P.panels(True, "joseph"),
    "panels-mirrored-shepperd-rk4": lambda: P.panels(False, "shepperd"),
    "zero-dynamics-rk4": lambda: P.zero_dynamics("rk4"),  # no panels: E never changes
    # the engine's own test Problems
    "engine-oscillator-rk4": lambda: EP.oscillator(),
    "engine-oscillator-stm": lambda: EP.oscillator(integrator="stm"),
    "engine-double_integrator-bias": lambda: EP.double_integrator(bias=(3.0, True), beta=0.2, update="shepperd",
                                                                   off=((50.0, 80.0),), covariance_times=(10.0, 99.5)),
    "engine-gauss_markov-every": lambda: EP.gauss_markov(every=7.0),
}


@pytest.fixture(scope="module")
def programs():
    problems = {k: f() for k, f in CASES.items()}
    files = {k: generate(p) for k, p in problems.items()}
    dirs = compile_all(list(files.values()))
    return {k: (problems[k], d) for k, d in zip(files, dirs)}


@needs_cc
@pytest.mark.parametrize("case", list(CASES))
def test_c_matches_numpy(case, programs, tmp_path):
    problem, program_dir = programs[case]
    fractions = []
    run_program(program_dir, tmp_path / "r.bin", progress=fractions.append)
    rc = read_binary(tmp_path / "r.bin")
    rn = engine_run(problem)
    assert rc.attrs["backend"] == "c"
    assert_parity(rc, rn)
    # progress reports: increasing fractions ending at 1
    assert fractions and fractions[-1] == 1.0
    assert all(a <= b for a, b in zip(fractions, fractions[1:]))


@needs_cc
def test_numerical_failure_keeps_the_good_part_flagged_incomplete(tmp_path):
    # Q = -1 on a state that starts at zero variance: the variance is -1 at t = 1 s (exact,
    # F = 0), so the run stops there; the engine's partial result is the reference.
    base = EP.gauss_markov(tau=1e9, sigma=1.0, P0=0.0, dt=1.0, end=5.0)
    problem = EP.problem("neg", base.states, base.groups, F=[], Q=[EP.block(0, 0, [[-1.0]])], P0=[[0.0]],
                         sim=base.simulation)
    from lincov.codegen import BackendError
    from lincov.engine import NumericalError

    with pytest.raises(NumericalError) as ref:
        engine_run(problem)
    (d,) = compile_all([generate(problem)])
    with pytest.raises(BackendError) as exc:
        run_program(d, tmp_path / "r.bin")
    assert exc.value.exit_code == 3
    assert (tmp_path / "r.bin").exists() and not (tmp_path / "r.bin.tmp").exists()
    rc = read_binary(tmp_path / "r.bin")
    assert not rc.complete and "t = 1 s" in rc.attrs["incomplete_reason"]
    assert list(rc.time) == [0.0] == list(ref.value.result.time)
    assert_parity(rc, ref.value.result)
