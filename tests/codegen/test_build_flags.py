"""run_problem's build (program.RUN_CFLAGS: -O3 -march=native -mprefer-vector-width=512
-ffp-contract=off; ada_program.RUN_GNATFLAGS for Ada) gives the numbers of the portable
-O2 build of the generated Makefile, bit for bit: no fused multiply-add, no reassociation.  The reference is the -O2
build itself, which the parity tests check against the numpy engine
(tests/codegen/test_codegen_parity.py)."""
from __future__ import annotations

import numpy as np
import pytest

from codegen_support import HERE, load_module, needs_cc
from lincov.codegen import ada_program, program
from lincov.codegen.build import run_and_read

P = load_module(HERE / "codegen_problems.py", "codegen_problems")


def _assert_the_same_bits(portable, native) -> None:
    for name in portable.dataset.data_vars:
        a, b = portable.dataset[name].values, native.dataset[name].values
        assert a.dtype == b.dtype and a.shape == b.shape, name
        assert (a == b).all() if a.dtype == object else np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name


@needs_cc
@pytest.mark.parametrize("make", [P.orbiter_beacon, P.consider_underweight, P.gauss_markov])
def test_the_native_build_gives_the_portable_numbers_bit_for_bit(make, tmp_path, monkeypatch):
    monkeypatch.setattr(program, "cache_dir", lambda: tmp_path)
    files = program.generate(make())
    _assert_the_same_bits(run_and_read(program.compile_cached(files, program.CFLAGS)),
                          run_and_read(program.compile_cached(files, program.RUN_CFLAGS)))
    assert len(list((tmp_path / "c").iterdir())) == 2


@pytest.mark.skipif(not ada_program.gnat_available(), reason="GNAT (gnatmake) is not on PATH")
@pytest.mark.parametrize("make", [P.consider_underweight, P.orbiter_beacon])
def test_the_native_ada_build_gives_the_portable_numbers_bit_for_bit(make, tmp_path, monkeypatch):
    """The same for the Ada program (its runtime's rank-k product runs without the language's checks)."""
    monkeypatch.setattr(ada_program, "cache_dir", lambda: tmp_path)
    files = ada_program.generate_ada(make())
    _assert_the_same_bits(run_and_read(ada_program.compile_cached_ada(files, ada_program.GNATFLAGS)),
                          run_and_read(ada_program.compile_cached_ada(files, ada_program.RUN_GNATFLAGS)))
    assert "-march=native" in ada_program.RUN_GNATFLAGS and ada_program.GNATFLAGS == ada_program.RUN_GNATFLAGS[:len(ada_program.GNATFLAGS)]


@needs_cc
def test_a_compiler_that_refuses_the_native_flags_builds_with_the_portable_ones(tmp_path, monkeypatch):
    """On another CPU family -march=native or -mprefer-vector-width=512 may be refused; here an
    unknown flag stands for them (C and Ada): the build drops the native flags and runs."""
    bogus = ("-O3", "-march=native", "-mno-such-option-lincov")
    monkeypatch.setattr(program, "cache_dir", lambda: tmp_path)
    monkeypatch.setattr(program, "NATIVE_CFLAGS", bogus)
    files = program.generate(P.gauss_markov())
    where = program.compile_cached(files, (*program.CFLAGS, *bogus, "-ffp-contract=off"))
    assert run_and_read(where).complete
    if ada_program.gnat_available():
        monkeypatch.setattr(ada_program, "cache_dir", lambda: tmp_path)
        monkeypatch.setattr(ada_program, "NATIVE_CFLAGS", bogus)
        ada = ada_program.generate_ada(P.gauss_markov())
        assert run_and_read(ada_program.compile_cached_ada(ada, (*ada_program.GNATFLAGS, *bogus))).complete


@needs_cc
def test_a_program_that_fails_with_accepted_native_flags_is_an_error(tmp_path, monkeypatch):
    """The portable build stands in only for flags the compiler refuses (asked with a trivial
    unit): a generated program that does not compile with native flags the compiler takes is
    a BackendError, so a warning that only the native build raises (-Werror) cannot hide
    behind a slower portable program.  Here a define stands for the native flags and the
    program refuses to compile under it."""
    marker = ("-O3", "-march=native", "-DLINCOV_TEST_NATIVE_BUILD")
    monkeypatch.setattr(program, "cache_dir", lambda: tmp_path)
    monkeypatch.setattr(program, "NATIVE_CFLAGS", marker)
    files = program.generate(P.gauss_markov())
    files = {**files, "mission.c": "#ifdef LINCOV_TEST_NATIVE_BUILD\n#error native flags\n#endif\n" + files["mission.c"]}
    with pytest.raises(program.BackendError, match="native flags"):
        program.compile_cached(files, (*program.CFLAGS, *marker, "-ffp-contract=off"))
    assert run_and_read(program.compile_cached(files, program.CFLAGS)).complete  # the same program, portable


@needs_cc
def test_the_native_build_is_cached_per_cpu(tmp_path, monkeypatch):
    """A cache shared by machines with different CPUs never runs another CPU's -march=native build."""
    monkeypatch.setattr(program, "cache_dir", lambda: tmp_path)
    files = {"mission.c": "int main(void) { return 0; }\n"}
    dirs = set()
    for cpu in ("cpu-a", "cpu-b", "cpu-a"):
        monkeypatch.setattr(program, "native_tag", lambda cpu=cpu: cpu)
        dirs.add(program.compile_cached(files))
    assert len(dirs) == 2
    assert program.compile_cached(files, program.CFLAGS) not in dirs  # the portable build does not depend on it
    assert "-ffp-contract=off" in program.RUN_CFLAGS and program.CFLAGS == program.RUN_CFLAGS[:len(program.CFLAGS)]
