"""Generate, build (cached) and run the Ada program of a Problem (ARCHITECTURE.md ``codegen/``).

The Ada counterpart of :mod:`lincov.codegen.program`: the same cache layout
(``platformdirs.user_cache_dir("lincov")/ada/<sha256 of the sources and
flags>``), the same runner (:func:`lincov.codegen.build.run_program`: progress
lines, exit codes, crashes) and the same results reader, all from
:mod:`lincov.codegen.build`.  GNAT's ``gnatmake``
compiles with the flags of the generated Makefile (warnings are errors).
"""
from __future__ import annotations

import shutil
from pathlib import Path

from lincov.codegen import ada as ada_printer
from lincov.codegen.build import (
    BackendError,
    build_cached,
    cache_dir,
    compile_command,
    run_and_read,
    sources_hash,
    version,
)
from lincov.codegen.model import build as build_model
from lincov.codegen.program import NATIVE_CFLAGS, native_tag, portable_flags
from lincov.model.problem import Problem

GNATFLAGS = ada_printer.GNATFLAGS
#: run_problem_ada's own build, for this machine only (as program.RUN_CFLAGS for C: the cache
#: key holds the CPU): vectorized for this CPU, every product and sum rounded as written
RUN_GNATFLAGS = (*GNATFLAGS, *NATIVE_CFLAGS, "-ffp-contract=off")
MISSING = (
    "GNAT (gnatmake) was not found on PATH; the ada backend needs it "
    "(Debian/Ubuntu: apt-get install gnat); use the numpy or c backend"
)


def gnat_available() -> bool:
    """True when GNAT's ``gnatmake`` is on PATH."""
    return shutil.which("gnatmake") is not None


def generate_ada(problem: Problem) -> dict[str, str]:
    """Source files of the Ada program for ``problem``: file name -> text
    (``mission.adb``, ``mission_simulation.ad[sb]``, ``lincov_runtime.ad[sb]``,
    ``Makefile``, ``README.md`` and the trajectory tables)."""
    model = build_model(problem)
    files = ada_printer.print_files(model, version())
    files.update(model.tables)
    return files


def _runtime_cached(runtime: dict[str, str], flags: tuple[str, ...], root: Path, cpu: tuple[str, ...] = ()) -> Path:
    """The fixed package ``lincov_runtime`` compiled once per sha256 of its
    sources, the flags and ``cpu`` (the CPU of a -march=native build), shared by
    every program's build (gnatmake finds its up-to-date objects through -aI/-aO
    and does not recompile them)."""
    target = root / ("runtime-" + sources_hash(runtime, ("gnatmake", *flags, *cpu))[:32])
    cmd = ["gnatmake", "-q", "-c", *flags, "lincov_runtime.adb"]
    return build_cached(target, "lincov_runtime.ali", "runtime-", runtime,
                        lambda work: compile_command(cmd, work, "lincov_runtime", output="both"))


def compile_cached_ada(files: dict[str, str], flags: tuple[str, ...] = GNATFLAGS) -> Path:
    """Compile ``files`` with gnatmake into the cache, once per sha256 of the
    sources and flags; returns the directory holding ``mission`` and the
    trajectory files.  BackendError when GNAT is missing or the build fails.
    A GNAT that refuses the native flags (``NATIVE_CFLAGS``: another CPU family;
    :func:`lincov.codegen.program.native_flags_accepted`) builds with the others,
    as the C build does; any other failure is a BackendError."""
    if not gnat_available():
        raise BackendError(MISSING, 2)
    return _compile_cached_ada(files, portable_flags(flags, "gnatmake"))


def _compile_cached_ada(files: dict[str, str], flags: tuple[str, ...]) -> Path:
    cpu = (native_tag(),) if "-march=native" in flags else ()
    key = sources_hash(files, ("gnatmake", *flags, *cpu))
    root = cache_dir() / "ada"
    target = root / key
    if (target / "mission").exists():
        return target
    root.mkdir(parents=True, exist_ok=True)
    runtime = {k: v for k, v in files.items() if k.startswith("lincov_runtime.")}
    rt_dir = _runtime_cached(runtime, flags, root, cpu) if runtime else None
    own = {k: v for k, v in files.items() if rt_dir is None or k not in runtime}
    search = [f"-aI{rt_dir}", f"-aO{rt_dir}"] if rt_dir is not None else []
    cmd = ["gnatmake", "-q", *flags, *search, "-o", "mission", "mission.adb"]

    def compile_in(work: Path) -> None:
        compile_command(cmd, work, "the generated Ada program", output="both")
        for p in work.iterdir():  # objects are not needed to run
            if p.suffix in (".o", ".ali"):
                p.unlink()

    return build_cached(target, "mission", "build-", own, compile_in)


def run_problem_ada(problem: Problem, progress=None):
    """Generate, compile (cached), run and read: the Result of ``problem`` on the ada backend."""
    if not gnat_available():
        raise BackendError(MISSING, 2)
    from lincov.codegen.program import generate_cached

    return run_and_read(compile_cached_ada(generate_cached(problem, "ada"), RUN_GNATFLAGS), progress=progress)
