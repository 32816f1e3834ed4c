"""Parity of the generated C program with the numpy engine on every good
mission of the repository (tests/missions/mission_corpus.py: the examples,
tests/missions/good, tests/model/missions, tests/analysis/missions and one
benchmark mission of each kind), formulated by lincov.formulate.

The program is compiled with the flags of the generated Makefile
(``-std=c99 -O2 -Wall -Wextra -Werror``): a warning is a failed build, so
every mission's C builds warning-free.  Reference numbers: lincov.engine.run
on the same Problem; 1e-9 relative, 1e-12 absolute, identical measurement log
(ARCHITECTURE.md Backends).  Long missions are cut to their first 300 steps:
every formulated feature is still exercised, at test speed.  The
missions formulation refuses (CORPUS.REFUSED) are tested in tests/model/test_corpus.py.
"""
from __future__ import annotations

import pytest

from codegen_support import CORPUS, RS_RTOL, assert_parity, build_corpus, needs_cc, program_of
from lincov.codegen import generate
from lincov.codegen.c import MAKEFILE
from lincov.codegen.program import CFLAGS, compile_cached, run_and_read
from codegen_support import engine_run

pytestmark = needs_cc


@pytest.fixture(scope="module")
def programs():
    return build_corpus(generate, compile_cached)




def test_the_build_flags_make_warnings_errors():
    # the flags of run_problem's build are those of the generated Makefile
    assert {"-Wall", "-Wextra", "-Werror"} <= set(CFLAGS)
    assert " ".join(CFLAGS) in MAKEFILE


@pytest.mark.parametrize("path", CORPUS.FORMULATING, ids=CORPUS.ident)
def test_mission_c_matches_numpy(path, programs):
    program = program_of(programs, path)
    files = generate(CORPUS.short_problem(path))
    for name in files:  # trajectory tables travel beside the source as text files
        assert "/" not in name
    assert_parity(run_and_read(program), engine_run(CORPUS.short_problem(path)), rs_rtol=RS_RTOL.get(path.name, 1e-6))
