"""`lincov numpy`, `lincov c`, `lincov ada`: lincov's own backends, timed from outside.

Each run is one call of ``lincov.run(problem, backend=...)``: for ``c`` and
``ada`` that includes generating the source, looking the compiled program up
in the cache (the warm-up run compiles it), running it as a subprocess and
reading its results file.
"""
from __future__ import annotations

import shutil
import time

from contenders.timing import Unsupported

import lincov


def available(backend: str) -> str | None:
    """None when ``backend`` can run here, else why not."""
    if backend == "numpy":
        return None
    try:
        from lincov.codegen import run_problem  # noqa: F401
    except ImportError as exc:
        return f"lincov.codegen not available ({exc})"
    try:
        from lincov.codegen.program import LANGS
    except ImportError:
        LANGS = None
    if LANGS is not None and backend not in LANGS:
        return f"lincov.codegen has no {backend} target yet (targets: {', '.join(LANGS)})"
    if backend == "c":
        try:
            from lincov.codegen import compiler_available
        except ImportError:
            compiler_available = None
        if compiler_available is not None and not compiler_available():
            return "no C compiler found"
    if backend == "ada" and shutil.which("gnatmake") is None and shutil.which("gprbuild") is None:
        return "GNAT not found"
    return None


def run(problem, backend: str):
    """(Result, wall seconds) of one run; Unsupported when the backend cannot run it."""
    why = available(backend)
    if why:
        raise Unsupported(why)
    t0 = time.perf_counter()
    try:
        result = lincov.run(problem, backend=backend)
    except NotImplementedError as exc:
        raise Unsupported(f"{backend} backend: not implemented ({exc})") from exc
    return result, time.perf_counter() - t0


def c_breakdown(problem) -> dict | None:
    """Where one ``lincov c`` run spends its time: generating the source (as
    ``lincov.run`` does: through the generated-source cache when lincov.codegen
    has one, so a warm run's "generate" is that lookup), finding (or building)
    the cached program, running it, reading its results.  None when
    lincov.codegen does not expose those steps."""
    try:
        import tempfile
        from pathlib import Path

        from lincov.codegen import program as cg
        from lincov.results.binary import read_binary
    except ImportError:
        return None
    if not all(hasattr(cg, f) for f in ("generate", "compile_cached", "run_program")):
        return None
    generate = getattr(cg, "generate_cached", cg.generate)
    t0 = time.perf_counter()
    files = generate(problem, "c")
    t1 = time.perf_counter()
    where = cg.compile_cached(files)
    t2 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="lincov-bench-") as tmp:
        out = Path(tmp) / "results.bin"
        cg.run_program(where, out)
        t3 = time.perf_counter()
        read_binary(out)
        t4 = time.perf_counter()
    return {"generate": t1 - t0, "compile": t2 - t1, "program": t3 - t2, "read": t4 - t3}

