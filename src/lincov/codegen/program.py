"""Generate, write, build and run a program for a Problem (ARCHITECTURE.md ``codegen/``).

``run_problem`` compiles with the system compiler into a cache directory
keyed by the sha256 of the generated files (``platformdirs.user_cache_dir
("lincov")``), runs the program as a subprocess, turns its ``progress
<fraction>`` stderr lines into ``progress(fraction)`` calls, and reads the
results file.  A crash or a non-zero exit becomes :class:`BackendError`.
The cache, the runner and the results reading are shared with the Ada
backend (:mod:`lincov.codegen.build`); this module holds the C compiler
command and the dispatch on the target language.
"""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from lincov.codegen import c as c_printer
from lincov.codegen.build import (  # noqa: F401 - BackendError, cache_dir and run_program are this module's API
    BackendError,
    build_cached,
    cache_dir,
    compile_command,
    prune,
    run_and_read,
    run_program,
    sources_hash,
    touch,
    version,
)
from lincov.codegen.model import CodegenError, build as build_model
from lincov.model.problem import Problem

#: compiler flags of the generated Makefile (portable: the program may be built elsewhere)
CFLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Werror")
#: run_problem's own build, for this machine only (its cache key holds the machine's CPU,
#: native_tag): -O3 vectorizes the covariance loops, -march=native uses the CPU's widest
#: vectors (-mprefer-vector-width=512: all of them, where the CPU has 512-bit ones, for the
#: blocked update's rank-k product); -ffp-contract=off keeps every product and sum rounded as
#: written (no fused multiply-add), so the numbers are the -O2 build's, bit for bit
#: (tests/codegen/test_build_flags.py)
NATIVE_CFLAGS = ("-O3", "-march=native", "-mprefer-vector-width=512")
RUN_CFLAGS = (*CFLAGS, *NATIVE_CFLAGS, "-ffp-contract=off")
LANGS = ("c", "ada")


def generate(problem: Problem, lang: str = "c") -> dict[str, str]:
    """Source files for ``problem``: file name -> text (``mission.c``,
    ``Makefile``, ``README.md`` and the trajectory tables)."""
    if lang not in LANGS:
        raise CodegenError(f"unknown target language {lang!r}; available: {', '.join(LANGS)}")
    if lang == "ada":  # the Ada printer, from the same code model (codegen/ada_program.py)
        from lincov.codegen.ada_program import generate_ada

        return generate_ada(problem)
    model = build_model(problem)
    files = {
        "mission.c": c_printer.print_program(model, version()),
        "Makefile": c_printer.MAKEFILE,
        "README.md": c_printer.readme(model),
    }
    files.update(model.tables)
    return files


def write(problem: Problem, out_dir, lang: str = "c") -> dict[str, Path]:
    """Write the generated files into ``out_dir`` (created); returns name -> path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    for name, text in generate(problem, lang).items():
        p = out / name
        p.write_text(text)
        paths[name] = p
    return paths


def compiler_available() -> bool:
    """True when a C compiler ``cc`` is on PATH."""
    return shutil.which("cc") is not None


def build(out_dir) -> Path:
    """``make -C out_dir``; returns the program path.  BackendError when the build fails."""
    out = Path(out_dir)
    proc = subprocess.run(["make", "-C", str(out)], capture_output=True, text=True)
    if proc.returncode != 0:
        raise BackendError(f"building {out} failed:\n{proc.stdout}{proc.stderr}", proc.returncode)
    return out / "mission"


def native_tag() -> str:
    """What ``-march=native`` depends on: this machine's CPU (model and feature
    flags from /proc/cpuinfo where there is one, else the platform's names)."""
    if "t" not in _NATIVE:
        import hashlib
        import platform

        text = f"{platform.machine()}|{platform.processor()}"
        try:
            with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
                lines = fh.read().split("\n\n")[0].splitlines()
            text += "|" + "|".join(line for line in lines if line.split(":")[0].strip() in
                                   ("vendor_id", "model name", "flags", "Features", "CPU part", "cpu family", "model"))
        except OSError:
            pass
        _NATIVE["t"] = hashlib.sha256(text.encode()).hexdigest()[:16]
    return _NATIVE["t"]


_NATIVE: dict[str, str] = {}


_ACCEPTED: dict[tuple, bool] = {}

#: the smallest unit each compiler builds, to ask it whether it takes the native flags
_PROBES = {"cc": ("probe.c", "int lincov_probe;\n"),
           "gnatmake": ("probe.adb", "procedure Probe is\nbegin\n   null;\nend Probe;\n")}


def native_flags_accepted(compiler: str) -> bool:
    """Whether ``compiler`` (``cc`` or ``gnatmake``) compiles a trivial unit with
    :data:`NATIVE_CFLAGS` (another CPU family or an older compiler may refuse
    ``-march=native`` or ``-mprefer-vector-width``); asked once a process.  Only
    a refusal makes the run builds portable: a generated program that fails to
    compile with flags its compiler takes is an error, never hidden."""
    import tempfile

    key = (compiler, NATIVE_CFLAGS)
    if key not in _ACCEPTED:
        name, text = _PROBES[compiler]
        with tempfile.TemporaryDirectory(prefix="lincov-probe-") as tmp:
            (Path(tmp) / name).write_text(text, encoding="utf-8")
            cmd = ([compiler, "-c", *NATIVE_CFLAGS, "-Werror", name] if compiler == "cc"
                   else [compiler, "-q", "-c", *NATIVE_CFLAGS, name])
            try:
                ok = subprocess.run(cmd, cwd=tmp, capture_output=True, timeout=120).returncode == 0
            except (OSError, subprocess.SubprocessError):
                ok = False
        _ACCEPTED[key] = ok
    return _ACCEPTED[key]


def portable_flags(flags, compiler: str) -> tuple[str, ...]:
    """``flags`` without :data:`NATIVE_CFLAGS` when ``compiler`` refuses them."""
    flags = tuple(flags)
    if "-march=native" in flags and not native_flags_accepted(compiler):
        return tuple(f for f in flags if f not in NATIVE_CFLAGS)
    return flags


def compile_cached(files: dict[str, str], cflags: tuple[str, ...] = RUN_CFLAGS, tag: str = "c") -> Path:
    """Compile ``files`` (with ``mission.c``) into the cache, once per sha256 of
    the sources and flags (and of the CPU, for ``-march=native``); returns the
    directory holding ``mission`` and the trajectory files.  A compiler that
    refuses the native flags (:func:`native_flags_accepted`) gets the portable
    CFLAGS; any other failure is a BackendError."""
    native = "-march=native" in cflags
    key = sources_hash(files, (*cflags, native_tag()) if native else cflags)

    def compile_in(work: Path) -> None:
        flags = portable_flags(cflags, "cc")
        compile_command(["cc", *flags, "-o", "mission", "mission.c", "-lm"], work, "the generated program")

    return build_cached(cache_dir() / tag / key, "mission", "build-", files, compile_in)


def run_problem(problem: Problem, lang: str = "c", progress=None):
    """Generate, compile (cached), run and read: the Result of ``problem``."""
    if lang == "ada":
        from lincov.codegen.ada_program import run_problem_ada

        return run_problem_ada(problem, progress=progress)
    if lang != "c":
        raise CodegenError(f"unknown target language {lang!r}; available: {', '.join(LANGS)}")
    if not compiler_available():
        raise BackendError("no C compiler (cc) found on PATH; use the numpy backend", 2)
    return run_and_read(compile_cached(generate_cached(problem, "c")), progress=progress)


def problem_fingerprint(problem: Problem, lang: str) -> str | None:
    """sha256 of the Problem's pickle, the target and lincov's version: two runs
    of an unchanged mission give the same fingerprint (pickles of the same
    Problem are byte-identical across processes: tests/codegen/test_codegen_cache.py);
    ``None`` when the Problem cannot be pickled."""
    import hashlib
    import pickle

    try:
        data = pickle.dumps(problem, protocol=5)
    except (pickle.PicklingError, TypeError, AttributeError, RecursionError):
        return None
    return hashlib.sha256(data + f"|{lang}|{version()}|{generator_digest()}".encode()).hexdigest()


def generator_digest(root: Path | None = None) -> str:
    """sha256 of the code generator's own sources (lincov.codegen and lincov.model, with the
    runtime files of lincov/codegen/runtime/): a development checkout edited since a source was
    cached (several checkouts share the user cache) regenerates.  ``root``: another copy of the
    ``lincov`` package directory (tests); by default this one's, computed once."""
    if root is not None or "d" not in _DIGEST:
        import hashlib

        h = hashlib.sha256()
        base = Path(__file__).resolve().parent.parent if root is None else Path(root)
        for sub in ("codegen", "model"):
            for f in sorted((base / sub).glob("*.py")):
                h.update(f.name.encode() + b"\0" + f.read_bytes())
        for f in sorted((base / "codegen" / "runtime").rglob("*")):
            if f.is_file():
                h.update(f.relative_to(base).as_posix().encode() + b"\0" + f.read_bytes())
        if root is not None:
            return h.hexdigest()
        _DIGEST["d"] = h.hexdigest()
    return _DIGEST["d"]


_DIGEST: dict[str, str] = {}


def generate_cached(problem: Problem, lang: str = "c") -> dict[str, str]:
    """``generate(problem, lang)``, kept in the cache by the Problem's
    fingerprint: an unchanged mission skips SymPy's CSE and printing."""
    import json

    from lincov.results.atomic import write_text

    key = problem_fingerprint(problem, lang)
    path = cache_dir() / "sources" / f"{key}.json" if key else None
    if path is not None:
        try:
            files = json.loads(path.read_text(encoding="utf-8"))
            if isinstance(files, dict) and all(isinstance(v, str) for v in files.values()):
                touch(path)
                return files
        except (OSError, ValueError):
            pass
    files = generate(problem, lang)
    if path is not None:
        try:
            write_text(path, json.dumps(files))
            prune(path.parent)
        except OSError:  # a read-only cache: generate every time
            pass
    return files
