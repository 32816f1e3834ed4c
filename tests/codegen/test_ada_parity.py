"""Parity of the generated Ada 2012 program with the numpy engine (GNAT).

Reference numbers: lincov.engine.run on the same Problem (the reference
backend); tolerance 1e-9 relative, 1e-12 absolute, the identical measurement
log (ARCHITECTURE.md Backends), on every hand-built Problem of the C parity
tests (tests/codegen/test_codegen_parity.py CASES) and on every formulating
good mission of the repository (tests/missions/mission_corpus.py, cut to
their first 300 steps as in test_codegen_missions.py), each built with the
flags of the generated Makefile (warnings are errors: -gnatwa -gnatwe).
Failure cases: the engine's NumericalError gives the expected time and block.

GNAT compiles are slow: the programs of this file are compiled two at a time
by module fixtures, through the source-hash cache of
lincov.codegen.ada_program (a second session reuses the binaries).
"""
from __future__ import annotations

import dataclasses
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import sympy as sp

from codegen_support import CORPUS, HERE, RS_RTOL, assert_parity, build_corpus, load_module, program_of
from lincov.codegen import BackendError
from lincov.codegen.ada_program import GNATFLAGS, compile_cached_ada, generate_ada, gnat_available, run_problem_ada
from lincov.codegen.build import run_and_read
from lincov.codegen.program import run_program
from lincov.engine import NumericalError
from codegen_support import engine_run
from lincov.model.problem import Block, Measurement, Schedule, State, StateGroup
from lincov.results.binary import read_binary

needs_gnat = pytest.mark.skipif(not gnat_available(), reason="GNAT (gnatmake) is not on PATH")
pytestmark = needs_gnat

P = load_module(HERE / "codegen_problems.py", "codegen_problems")
C_PARITY = load_module(HERE / "test_codegen_parity.py", "codegen_parity_cases_for_ada")
CASES = dict(C_PARITY.CASES)


def _negative_variance():
    # variance 10 - t (Q = -1, F = 0): negative from t = 11 s on
    p = P.gauss_markov()
    return dataclasses.replace(
        p,
        F=(), Q=(Block(0, 0, sp.ImmutableMatrix(np.diag([-1.0, 0.0, 0.0]).tolist()), True, "box.drift"),),
        P0=np.diag([10.0, 1.0, 1.0]), measurements=(), schedules=(),
        simulation=dataclasses.replace(p.simulation, output_every=None),
    )


def _indefinite():
    # positive variances but correlation 1.2 between two states: the eigenvalue path
    p = P.gauss_markov()
    Cm = np.array([[1.0, 1.2, 0.0], [1.2, 1.0, 0.3], [0.0, 0.3, 1.0]])
    d = np.array([4.0, 1.0, 0.25])
    return dataclasses.replace(
        p, P0=Cm * np.sqrt(np.outer(d, d)),
        states=tuple(State(f"box.s{k}", "m") for k in range(3)),
        groups=tuple(StateGroup(f"box.s{k}", k, k + 1, "box", f"s{k}") for k in range(3)),
    )


def _zero_dynamics_stm():
    # F = 0, Q = 0, no sensor, stm: the program must still compile without warnings
    p = P.gauss_markov()
    return dataclasses.replace(p, F=(), Q=(), measurements=(), schedules=(),
                               simulation=dataclasses.replace(p.simulation, integrator="stm", covariance_times=()))


def _sensitivity_free_and_idle_schedule():
    # a measurement with b = 0 (nothing to update) and a schedule without measurements
    p = P.gauss_markov()
    return dataclasses.replace(
        p, measurements=(Measurement("box.none", "box.meter", "", 0, (), sp.Float(1.0)),),
        schedules=(Schedule("box.meter", 0.2), Schedule("box.idle", 0.1)))


EDGES = {"edge-zero-dynamics-stm": _zero_dynamics_stm, "edge-no-sensitivity": _sensitivity_free_and_idle_schedule}
BUILDERS = {**CASES, **EDGES, "fail-negative": _negative_variance,
            "fail-indefinite": _indefinite}


@pytest.fixture(scope="module")
def programs():
    problems = {k: f() for k, f in BUILDERS.items()}
    files = {k: generate_ada(p) for k, p in problems.items()}
    with ThreadPoolExecutor(max_workers=2) as ex:
        dirs = list(ex.map(compile_cached_ada, files.values()))
    return {k: (problems[k], d) for k, d in zip(files, dirs)}


@pytest.mark.parametrize("case", [*CASES, *EDGES])
def test_ada_matches_numpy(case, programs, tmp_path):
    problem, program_dir = programs[case]
    fractions = []
    run_program(program_dir, tmp_path / "r.bin", progress=fractions.append)
    ra = read_binary(tmp_path / "r.bin")
    assert ra.attrs["backend"] == "ada"
    rn = engine_run(problem)
    assert_parity(ra, rn)
    # the covariance pairs and mission facts the output forms read back (as the engine keeps them)
    if "pair_covariance" in rn.dataset:
        np.testing.assert_array_equal(ra.dataset["pair_i"].values, rn.dataset["pair_i"].values)
        np.testing.assert_array_equal(ra.dataset["pair_j"].values, rn.dataset["pair_j"].values)
        x, y = ra.dataset["pair_covariance"].values, rn.dataset["pair_covariance"].values
        np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-12 + 1e-9 * float(np.abs(y).max(initial=0.0)))
        assert ra.dataset.attrs.get("lincov_context") == rn.dataset.attrs.get("lincov_context")
    # progress reports: increasing fractions ending at 1
    assert fractions and fractions[-1] == 1.0
    assert all(a <= b for a, b in zip(fractions, fractions[1:]))


@pytest.mark.parametrize("case", ["fail-negative", "fail-indefinite"])
def test_numerical_failure_exits_3_naming_time_and_block(case, programs, tmp_path):
    problem, program_dir = programs[case]
    with pytest.raises(NumericalError) as ref:
        engine_run(problem)
    with pytest.raises(BackendError) as exc:
        run_program(program_dir, tmp_path / "r.bin")
    assert exc.value.exit_code == 3
    assert f"numerical failure at t={ref.value.time:.9g} in block {ref.value.block}" in exc.value.message
    # the run up to the last good output time is written (atomically), flagged incomplete,
    # and agrees with the engine's partial result
    assert (tmp_path / "r.bin").exists() and not (tmp_path / "r.bin.tmp").exists()
    ra = read_binary(tmp_path / "r.bin")
    assert not ra.complete and "not positive semi-definite" in ra.attrs["incomplete_reason"]
    assert not ref.value.result.complete
    assert np.all(ra.time < ref.value.time)
    assert_parity(ra, ref.value.result)


def test_lincov_run_with_the_ada_backend(programs):
    # through lincov.run and lincov.codegen's dispatch; the fixture's cached build is
    # reused (same sources, same hash)
    import lincov
    from lincov.codegen import generate, run_problem

    problem, _ = programs["engine-gauss_markov-every"]
    assert generate(problem, lang="ada") == generate_ada(problem)
    seen = []
    ra = lincov.run(problem, backend="ada", progress=seen.append)
    assert ra.attrs["backend"] == "ada" and seen[-1] == 1.0
    rn = engine_run(problem)
    assert_parity(ra, rn)
    assert_parity(run_problem(problem, lang="ada"), rn)
    assert_parity(run_problem_ada(problem), rn)


@pytest.fixture(scope="module")
def corpus_programs():
    return build_corpus(generate_ada, compile_cached_ada)


def test_the_build_flags_make_warnings_errors():
    # the flags of run_problem_ada's build are those of the generated Makefile
    assert {"-gnatwa", "-gnatwe"} <= set(GNATFLAGS)
    assert " ".join(GNATFLAGS) in generate_ada(P.double_integrator())["Makefile"]


@pytest.mark.parametrize("path", CORPUS.FORMULATING, ids=CORPUS.ident)
def test_corpus_mission_matches_numpy(path, corpus_programs):
    # every formulating good mission (tests/missions/mission_corpus.py), cut to 300 steps:
    # built with warnings as errors (GNATFLAGS: -gnatwa -gnatwe), then parity with numpy
    program = program_of(corpus_programs, path)
    assert_parity(run_and_read(program), engine_run(CORPUS.short_problem(path)), rs_rtol=RS_RTOL.get(path.name, 1e-6))


def test_missing_trajectory_file_is_an_error(programs, tmp_path):
    _, prog = programs["tabulated-joseph-rk4"]
    proc_dir = tmp_path / "prog"
    proc_dir.mkdir()
    (proc_dir / "mission").symlink_to(prog / "mission")
    with pytest.raises(BackendError, match="cannot open trajectory file") as exc:
        run_program(proc_dir, tmp_path / "r.bin")
    assert exc.value.exit_code == 2
    assert not (tmp_path / "r.bin").exists()


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not on PATH")
def test_generated_makefile_builds_without_warnings_and_runs(tmp_path):
    problem = P.double_integrator()
    out = tmp_path / "gen"
    out.mkdir()
    for name, text in generate_ada(problem).items():
        (out / name).write_text(text)
    build = subprocess.run(["make", "-C", str(out)], capture_output=True, text=True)
    assert build.returncode == 0, build.stdout + build.stderr
    assert "warning" not in (build.stdout + build.stderr).lower()
    proc = subprocess.run([str(out / "mission"), str(tmp_path / "results.bin")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln]
    assert lines and all(ln.startswith("progress ") for ln in lines)
    assert lines[-1] == "progress 1"
    assert not (tmp_path / "results.bin.tmp").exists()
    from lincov.results import open_results

    assert_parity(open_results(tmp_path / "results.bin"), engine_run(problem))
    usage = subprocess.run([str(out / "mission")], capture_output=True, text=True)
    assert usage.returncode == 2 and "usage" in usage.stderr


def test_image_g9_is_printf_percent_9g(tmp_path):
    # reference: Python's "%.9g" (C printf semantics), which the C program and the
    # numpy engine's NumericalError message use for the failure time
    from lincov.codegen.ada_runtime import FILES

    rng = np.random.default_rng(7)
    vals = [0.0, 11.0, -3.5, 1e-5, 1e-4, 9.9999999996e-5, 0.1, 1 / 3, 63.00000001, 5400.0, 99999999.95,
            123456788.5, 123456789.0, 1234567890.0, 999999999.5, 1e300, -2.5e-300]
    vals += list(rng.uniform(-1e4, 1e4, 20)) + list(10.0 ** rng.uniform(-10, 12, 20))
    for name, text in FILES.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "vals.txt").write_text("\n".join(repr(float(v)) for v in vals) + "\n")
    (tmp_path / "g9.adb").write_text(
        "with Ada.Text_IO; with Ada.Long_Float_Text_IO; with Lincov_Runtime;\n"
        "procedure G9 is\n   F : Ada.Text_IO.File_Type;\n   X : Long_Float;\nbegin\n"
        "   Ada.Text_IO.Open (F, Ada.Text_IO.In_File, \"vals.txt\");\n"
        "   while not Ada.Text_IO.End_Of_File (F) loop\n"
        "      Ada.Long_Float_Text_IO.Get (F, X);\n"
        "      Ada.Text_IO.Put_Line (Lincov_Runtime.Image_G9 (X));\n"
        "      Ada.Text_IO.Skip_Line (F);\n   end loop;\nend G9;\n")
    build = subprocess.run(["gnatmake", "-q", "-gnat2012", "-O0", "-gnata", "g9.adb"], cwd=tmp_path,
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stdout + build.stderr
    out = subprocess.run(["./g9"], cwd=tmp_path, capture_output=True, text=True, check=True).stdout.split()
    assert out == ["%.9g" % float(v) for v in vals]
