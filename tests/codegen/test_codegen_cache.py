"""The generated source is cached by a fingerprint of the Problem (issue 12):
a second run of an unchanged mission skips generation; any change to the
Problem, the target or lincov's version makes a new entry."""
from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest

import lincov
from lincov.codegen import program

MISSION = Path(__file__).parents[1] / "security" / "missions" / "base.yaml"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setattr(program, "cache_dir", lambda: tmp_path)
    return tmp_path


def test_the_fingerprint_is_the_same_in_another_process():
    """What the cache needs: each `lincov run` is a new process.  (Inside one
    long-lived process SymPy's caches may make a later pickle of an equal
    Problem differ: a cache miss, never a wrong hit, since a pickle holds the
    whole Problem.)"""
    code = ("import lincov; from lincov.codegen.program import problem_fingerprint; "
            f"print(problem_fingerprint(lincov.formulate(lincov.load({str(MISSION)!r})), 'c'))")
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                           env={**__import__("os").environ, "PYTHONHASHSEED": str(seed)}).stdout.strip()
            for seed in (1, 2)]
    assert runs[0] == runs[1] and len(runs[0]) == 64


@pytest.mark.parametrize("lang", ["c", "ada"])
def test_a_second_generation_reads_the_cache(cache, monkeypatch, lang):
    problem = lincov.formulate(lincov.load(MISSION))
    first = program.generate_cached(problem, lang)
    assert first == program.generate(problem, lang)

    def not_again(*args, **kwargs):
        raise AssertionError("generated again")

    monkeypatch.setattr(program, "generate", not_again)
    assert program.generate_cached(problem, lang) == first
    assert len(list((cache / "sources").glob("*.json"))) == 1


def test_a_changed_problem_or_target_is_a_new_entry(cache):
    problem = lincov.formulate(lincov.load(MISSION))
    keys = {program.problem_fingerprint(problem, "c"), program.problem_fingerprint(problem, "ada"),
            program.problem_fingerprint(dataclasses.replace(problem, name="other"), "c")}
    assert len(keys) == 3
    renamed = program.generate_cached(dataclasses.replace(problem, name="other"), "c")
    assert "other" in renamed["mission.c"]


def test_runtime_files_are_package_data_and_in_the_generator_digest(tmp_path):
    """The C and Ada runtimes are real files (lincov/codegen/runtime/), the printers
    paste exactly their text, and editing one changes the generator digest that
    keys the source cache (a copy of the package, one runtime file edited)."""
    import shutil
    from importlib import resources

    import lincov
    from lincov.codegen.ada_runtime import FILES
    from lincov.codegen.program import generator_digest

    runtime = resources.files("lincov.codegen").joinpath("runtime")
    c_files = sorted(p.name for p in runtime.joinpath("c").iterdir())
    assert c_files == ["block_rows.c", "gravity.c", "hermite.c", "orbit.c", "psd.c", "rank_k.c", "results_io.c", "rotation.c", "table.c"]
    for name, text in FILES.items():
        assert runtime.joinpath("ada", name).read_text(encoding="utf-8") == text
    from codegen_support import HERE, load_module
    from lincov.codegen import generate

    P = load_module(HERE / "codegen_problems.py", "codegen_problems")
    src = generate(P.orbiter_beacon())["mission.c"]
    for name in ("results_io.c", "gravity.c", "hermite.c", "rotation.c", "orbit.c", "psd.c"):
        assert runtime.joinpath("c", name).read_text(encoding="utf-8").strip("\n") in src, name
    pyproject = (Path(__file__).parents[2] / "pyproject.toml").read_text()
    assert '"codegen/runtime/c/*.c"' in pyproject and '"codegen/runtime/ada/*.adb"' in pyproject
    pkg = Path(lincov.__file__).parent
    copy = tmp_path / "lincov"
    for sub in ("codegen", "model"):
        shutil.copytree(pkg / sub, copy / sub, ignore=shutil.ignore_patterns("__pycache__"))
    assert generator_digest(copy) == generator_digest()
    psd = copy / "codegen" / "runtime" / "c" / "psd.c"
    psd.write_text(psd.read_text() + "/* edited */\n")
    assert generator_digest(copy) != generator_digest()
