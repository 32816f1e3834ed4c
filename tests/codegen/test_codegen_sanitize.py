"""The generated programs built with -fsanitize=address,undefined run clean.

No reference numbers: the check is that AddressSanitizer and
UndefinedBehaviorSanitizer report nothing (exit 0, no "runtime error") while
the program still writes a results file the reader accepts.
"""
from __future__ import annotations

import os
import subprocess
import tempfile
from pathlib import Path

import pytest

from codegen_support import HERE, load_module, needs_cc
from lincov.codegen import generate
from lincov.results.binary import read_binary

P = load_module(HERE / "codegen_problems.py", "codegen_problems")
SAN_FLAGS = ("-std=c99", "-O1", "-g", "-fno-omit-frame-pointer", "-fsanitize=address,undefined",
             "-fno-sanitize-recover=undefined", "-Wall", "-Wextra", "-Werror")


def _sanitizer_missing() -> str | None:
    with tempfile.TemporaryDirectory() as d:
        src = Path(d) / "t.c"
        src.write_text("#include <stdlib.h>\nint main(void) { char *p = malloc(4); p[0] = 0; free(p); return 0; }\n")
        proc = subprocess.run(["cc", "-fsanitize=address,undefined", "-o", str(Path(d) / "t"), str(src)],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            return f"the sanitizer runtime is not available: {proc.stderr.strip().splitlines()[-1:]}"
        run = subprocess.run([str(Path(d) / "t")], capture_output=True, text=True)
        if run.returncode != 0:
            return f"sanitized programs do not run here: {run.stderr.strip()[:200]}"
    return None


CASES = {
    "orbiter_beacon": lambda: P.orbiter_beacon("joseph", "rk4"),
    "tabulated-stm": lambda: P.tabulated("optimal", "stm"),
    "consider-shepperd": lambda: P.consider_underweight("shepperd", "rk4"),
    "double_integrator-reduced-stm": lambda: P.double_integrator("reduced", "stm"),
    "static-read": lambda: P.static_states(True),  # rk4 over split runs of active states
    "panels": lambda: P.panels(True),  # rk4 row panels of every shape (codegen/sparsity.panel_plan)
}


@pytest.fixture(scope="module")
def sanitized():
    reason = _sanitizer_missing()
    if reason:
        pytest.skip(reason)
    from lincov.codegen.program import compile_cached

    files = [generate(f()) for f in CASES.values()]
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=2) as ex:
        dirs = list(ex.map(lambda fs: compile_cached(fs, SAN_FLAGS, tag="c-sanitize"), files))
    return dict(zip(CASES, dirs))


@needs_cc
@pytest.mark.parametrize("case", list(CASES))
def test_sanitized_program_runs_clean(case, sanitized, tmp_path):
    program = sanitized[case]
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0", UBSAN_OPTIONS="print_stacktrace=1")
    proc = subprocess.run([str(program / "mission"), "-d", str(program), str(tmp_path / "r.bin")],
                          capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "runtime error" not in proc.stderr
    assert "AddressSanitizer" not in proc.stderr and "LeakSanitizer" not in proc.stderr
    result = read_binary(tmp_path / "r.bin")
    assert result.variance.shape[1] == len(result.states)
