"""The C99 printer refuses what it cannot print, and prints numbers exactly;
the runner turns failures of the generated program into BackendError.

Reference values: exact round trips of IEEE doubles (repr), the numpy
engine's NumericalError (time and block) for the same non-PSD Problem.
"""
from __future__ import annotations

import dataclasses
import math
import stat

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings, strategies as st

from codegen_support import HERE, load_module, needs_cc
from lincov.codegen import BackendError, CodegenError, compiler_available, generate, run_problem
from lincov.codegen.c import MissionCPrinter
from lincov.codegen.program import run_program
from lincov.engine import NumericalError
from codegen_support import engine_run
from lincov.model.problem import Block, T
from lincov.results.binary import BinaryFormatError, read_binary

P = load_module(HERE / "codegen_problems.py", "codegen_problems")
x = sp.Symbol("x", real=True)


@settings(max_examples=200, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False))
def test_float_literals_round_trip(v):
    # C's strtod and Python's float() both round correctly, so equal text means equal double
    text = MissionCPrinter({}).doprint(sp.Float(v))
    assert float(text) == v
    assert "." in text or "e" in text  # never an int literal


def test_numbers_print_exactly():
    pr = MissionCPrinter({x: "x"})
    assert pr.doprint(sp.Rational(1, 3) * x) == "(1.0/3.0)*x"
    assert pr.doprint(sp.pi * x) == f"{math.pi!r}*x"
    assert "floor" in pr.doprint(sp.Mod(x, 3))  # Python-sign modulo, not C's fmod
    with pytest.raises(CodegenError, match="no exact double"):
        pr.doprint(sp.Integer(2**60 + 1) * x)
    with pytest.raises(CodegenError, match="infinity"):
        pr.doprint(sp.oo * x)


def test_unknown_symbol_is_refused_with_its_name():
    p = P.gauss_markov()
    tau = sp.Symbol("tau_gyro", real=True)
    bad = dataclasses.replace(p, F=(Block(0, 0, sp.ImmutableMatrix([[-1 / tau]]), False, "box.drift markov"),))
    with pytest.raises(CodegenError, match="tau_gyro") as exc:
        generate(bad)
    assert "box.drift markov" in str(exc.value)


def test_unsupported_function_is_refused():
    p = P.gauss_markov()
    bad = dataclasses.replace(p, Q=(Block(0, 0, sp.ImmutableMatrix([[sp.besselj(0, T)]]), False, "box.q"),))
    with pytest.raises(CodegenError, match="besselj"):
        generate(bad)


def test_compiler_available_is_a_bool():
    assert isinstance(compiler_available(), bool)


@needs_cc
def test_numerical_failure_exits_3_naming_time_and_block():
    # variance 10 - t (Q = -1, F = 0): negative from t = 11 s on; the engine is the reference
    p = P.gauss_markov()
    bad = dataclasses.replace(
        p,
        F=(), Q=(Block(0, 0, sp.ImmutableMatrix(np.diag([-1.0, 0.0, 0.0]).tolist()), True, "box.drift"),),
        P0=np.diag([10.0, 1.0, 1.0]), measurements=(), schedules=(),
        simulation=dataclasses.replace(p.simulation, output_every=None),
    )
    with pytest.raises(NumericalError) as ref:
        engine_run(bad)
    with pytest.raises(BackendError) as exc:
        run_problem(bad)
    assert exc.value.exit_code == 3
    assert f"numerical failure at t={ref.value.time:.9g} in block {ref.value.block}" in exc.value.message


def test_crash_becomes_backend_error(tmp_path):
    fake = tmp_path / "mission"
    fake.write_text("#!/bin/sh\necho 'progress 0.5' >&2\nkill -SEGV $$\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    seen = []
    with pytest.raises(BackendError) as exc:
        run_program(tmp_path, tmp_path / "r.bin", progress=seen.append)
    assert exc.value.exit_code == 3
    assert "SIGSEGV" in exc.value.message
    assert seen == [0.5]


@needs_cc
def test_missing_trajectory_file_is_an_error(tmp_path):
    from lincov.codegen.program import compile_cached

    files = generate(P.tabulated())
    prog = compile_cached(files)
    empty = tmp_path / "data"
    empty.mkdir()
    proc_dir = tmp_path / "prog"
    proc_dir.mkdir()
    (proc_dir / "mission").symlink_to(prog / "mission")
    with pytest.raises(BackendError, match="cannot open trajectory file") as exc:
        run_program(proc_dir, tmp_path / "r.bin")
    assert exc.value.exit_code == 2
    assert not (tmp_path / "r.bin").exists()


def test_reader_rejects_foreign_and_truncated_files(tmp_path):
    f = tmp_path / "x.bin"
    f.write_bytes(b"NOTLINCOV")
    with pytest.raises(BinaryFormatError, match="magic"):
        read_binary(f)
    f.write_bytes(b"LINCOVR1\x01\x00\x00\x00")
    with pytest.raises(BinaryFormatError, match="truncated"):
        read_binary(f)


def test_platform_name_that_is_not_an_identifier_is_refused():
    from lincov.model.problem import FixedTrajectory

    p = P.orbiter_beacon()
    trs = tuple(FixedTrajectory("site-1", t.body, t.r_body) if t.name == "site" else t for t in p.trajectories)
    sigs = tuple(dataclasses.replace(s, obj="site-1") if s.obj == "site" else s for s in p.signals)
    with pytest.raises(CodegenError, match="site-1"):
        generate(dataclasses.replace(p, trajectories=trs, signals=sigs))


@needs_cc
def test_indefinite_covariance_is_found_by_the_eigenvalue_check():
    # positive variances but correlation 1.2 between two states: the correlation
    # matrix has a negative eigenvalue; reference block and time: the numpy engine
    from lincov.model.problem import State, StateGroup

    p = P.gauss_markov()
    Cm = np.array([[1.0, 1.2, 0.0], [1.2, 1.0, 0.3], [0.0, 0.3, 1.0]])
    d = np.array([4.0, 1.0, 0.25])
    bad = dataclasses.replace(
        p, P0=Cm * np.sqrt(np.outer(d, d)),
        states=tuple(State(f"box.s{k}", "m") for k in range(3)),
        groups=tuple(StateGroup(f"box.s{k}", k, k + 1, "box", f"s{k}") for k in range(3)),
    )
    with pytest.raises(NumericalError) as ref:
        engine_run(bad)
    with pytest.raises(BackendError) as exc:
        run_problem(bad)
    assert exc.value.exit_code == 3
    assert f"numerical failure at t={ref.value.time:.9g} in block {ref.value.block}" in exc.value.message


@needs_cc
def test_body_signals_are_the_origin_at_rest():
    # a gravity gradient written relative to the body (sat.r - earth.r): the body sits at
    # the inertial origin (SEMANTICS.md); reference numbers: the numpy engine
    from codegen_support import assert_parity

    p = P.orbiter_beacon(j2=False)
    rel = P.vec("sat", "r") - P.vec("earth", "r")
    rn = sp.sqrt(rel.dot(rel))
    G = sp.ImmutableMatrix((3 * rel * rel.T / rn**2 - sp.eye(3)) * p.bodies[0].mu / rn**3)
    F = tuple(Block(b.row0, b.col0, G, False, b.label) if b.row0 == 3 and b.col0 == 0 else b for b in p.F)
    q = dataclasses.replace(p, F=F, signals=p.signals + P.signals("earth"))
    assert_parity(run_problem(q), engine_run(q))
