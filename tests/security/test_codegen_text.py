"""Issue 10, code execution and injection: mission text reaches generated C and
Ada only through one function per target (``c_comment``/``c_string``,
``ada_comment``/``ada_string``, over ``codegen.printing.comment_text``).

The checks are made the way the compilers read the source: gcc's own
preprocessor strips the C comments (after trigraphs and line splices, the
phases the reported injection used), and the Ada lexer here ends lines where
GNAT does (LF, CR, VT, FF).  With hostile text in place of benign text the
stripped programs must be identical, and they must build warning-free."""
from __future__ import annotations

import dataclasses
import os
import re
import subprocess
from pathlib import Path
from urllib.parse import unquote

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lincov
from lincov.codegen import CodegenError, compiler_available
from lincov.codegen import write as write_program
from lincov.codegen.ada import ada_comment, ada_string
from lincov.codegen.ada_program import generate_ada
from lincov.codegen.c import c_comment, c_string
from lincov.codegen.program import generate
from lincov.results import open_results

from hostile import BASE, CORPUS, gnat_available, strip_ada, strip_c

needs_cc = pytest.mark.skipif(not compiler_available(), reason="no C compiler (cc) on PATH")
needs_gnat = pytest.mark.skipif(not gnat_available(), reason="no GNAT (gnatmake) on PATH")


@pytest.fixture(scope="module")
def problem():
    return lincov.formulate(lincov.load(BASE))


def _named(problem, name):
    return dataclasses.replace(problem, name=name)


# ---------------------------------------------------------------- the functions
@settings(max_examples=300, deadline=None)
@given(st.text())
def test_comment_text_is_printable_ascii_closes_nothing_and_reads_back(text):
    for out, closers in ((c_comment(text), ("*/", "/*", "??")), (ada_comment(text), ())):
        assert all(" " <= ch <= "~" for ch in out), out
        assert "\\" not in out
        assert not any(c in out for c in closers)
        assert unquote(out) == text  # %XX of the UTF-8 bytes: nothing is lost


def _c_literal_bytes(lit: str) -> bytes:
    """The bytes a C string literal of c_string's form denotes (C99 6.4.4.4)."""
    assert lit[0] == lit[-1] == '"'
    body, out, i = lit[1:-1], bytearray(), 0
    while i < len(body):
        if body[i] == "\\":
            if body[i + 1] in '"\\':
                out.append(ord(body[i + 1]))
                i += 2
            else:
                out.append(int(body[i + 1:i + 4], 8))
                i += 4
        else:
            out.append(ord(body[i]))
            i += 1
    return bytes(out)


_ADA_PIECE = re.compile(r'"((?:[^"]|"")*)"|Character\'Val \((\d+)\)')


def _ada_literal_bytes(expr: str) -> bytes:
    """The characters an Ada string expression of ada_string's form denotes
    (string literals with "" for a quote, and Character'Val (N), joined by &)."""
    out, pos = bytearray(), 0
    while pos < len(expr):
        m = _ADA_PIECE.match(expr, pos)
        assert m is not None, expr[pos:]
        if m.group(2) is not None:
            out.append(int(m.group(2)))
        else:
            out.extend(m.group(1).replace('""', '"').encode("ascii"))
        pos = m.end()
        if expr.startswith(" & ", pos):
            pos += 3
        else:
            assert pos == len(expr), expr[pos:]
    return bytes(out)


def test_c_string_refuses_a_nul_which_would_end_the_string():
    with pytest.raises(CodegenError, match="NUL"):
        c_string("before\x00after")


@settings(max_examples=300, deadline=None)
@given(st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00")))
def test_string_literals_denote_the_text_and_hold_printable_ascii_only(text):
    lit = c_string(text)
    assert all(" " <= ch <= "~" for ch in lit) and "??" not in lit
    assert _c_literal_bytes(lit) == text.encode("utf-8")
    expr = ada_string(text)
    assert all(" " <= ch <= "~" for ch in expr)
    assert _ada_literal_bytes(expr) == text.encode("utf-8")


# ---------------------------------------------------------------- whole programs
def _c_source(problem) -> str:
    return generate(problem, "c")["mission.c"]


def _ada_sources(problem) -> dict[str, str]:
    return {k: v for k, v in generate_ada(problem).items() if k.endswith((".adb", ".ads"))}


@needs_cc
@pytest.mark.parametrize("text", CORPUS, ids=range(len(CORPUS)))
def test_hostile_mission_name_changes_nothing_but_c_comments_and_literals(problem, text):
    benign = strip_c(_c_source(_named(problem, "benign")))
    assert strip_c(_c_source(_named(problem, text))) == benign


@pytest.mark.parametrize("text", CORPUS, ids=range(len(CORPUS)))
def test_hostile_mission_name_changes_nothing_but_ada_comments_and_literals(problem, text):
    benign = {k: strip_ada(v) for k, v in _ada_sources(_named(problem, "benign")).items()}
    hostile = {k: strip_ada(v) for k, v in _ada_sources(_named(problem, text)).items()}
    assert hostile == benign
    for name, src in _ada_sources(_named(problem, text)).items():
        assert all(ch in "\n" or " " <= ch <= "~" for ch in src), name  # GNAT sees ASCII lines only


ALL = "|".join(CORPUS)


@needs_cc
def test_c_program_with_every_hostile_string_builds_runs_and_keeps_the_name(problem, tmp_path):
    marker = Path("/tmp/lincov-pwned")
    marker.unlink(missing_ok=True)
    out = tmp_path / "c"
    write_program(_named(problem, ALL), out, lang="c")
    build = subprocess.run(["make", "-C", str(out)], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr  # -Wall -Wextra -Werror (the generated Makefile)
    run = subprocess.run([str(out / "mission"), str(tmp_path / "r.bin")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert not marker.exists()
    assert open_results(tmp_path / "r.bin").dataset.attrs["mission"] == ALL


@needs_gnat
def test_ada_program_with_every_hostile_string_builds_warning_free(problem, tmp_path):
    out = tmp_path / "ada"
    write_program(_named(problem, ALL), out, lang="ada")
    build = subprocess.run(["make", "-C", str(out)], capture_output=True, text=True)  # -gnatwa -gnatwe
    assert build.returncode == 0, build.stdout + build.stderr
    run = subprocess.run([str(out / "mission"), str(tmp_path / "r.bin")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert open_results(tmp_path / "r.bin").dataset.attrs["mission"] == ALL
