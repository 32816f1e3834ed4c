"""lincov: linear covariance analysis from a mission specification.

    import lincov
    mission = lincov.load("mission.yaml")         # raises lincov.SpecError with .diagnostics
    problem = lincov.formulate(mission)            # the IR (lincov.model.problem.Problem)
    result = lincov.run(problem, backend="numpy")  # or lincov.run("mission.yaml")
    result.to_netcdf("results.nc"); lincov.open_results("results.nc")

The pipeline (ARCHITECTURE.md): spec -> model -> engine | codegen -> results -> analysis.
"""
from __future__ import annotations

from os import PathLike

from lincov.version import __version__  # noqa: E402,F401

from lincov.spec.diagnostics import SpecError  # noqa: E402


def load(path, allow_roots=()):
    """Load and validate a mission file; returns a frozen Mission (SI values, spans kept).

    Its includes and trajectory files must lie inside its own directory tree or
    the built-in library, or inside one of ``allow_roots`` (docs/SECURITY.md)."""
    from lincov.spec.load import load as _load

    return _load(path, allow_roots=allow_roots)

BACKENDS = ("numpy", "c", "ada")


def formulate(mission):
    """Formulate a validated Mission into a Problem (raises SpecError on a mission
    that validates but cannot be formulated)."""
    from lincov.model.formulate import formulate as _formulate

    return _formulate(mission)


def default_backend() -> str:
    """``c`` when a C compiler is found, else ``numpy`` (ARCHITECTURE.md, Backends)."""
    try:
        from lincov.codegen import compiler_available
    except ImportError:
        return "numpy"
    return "c" if compiler_available() else "numpy"


def _problem(path_or_problem):
    from lincov.model.problem import Problem

    if isinstance(path_or_problem, Problem):
        return path_or_problem
    if isinstance(path_or_problem, (str, PathLike)):
        return formulate(load(path_or_problem))
    # a Mission
    return formulate(path_or_problem)


def run(path_or_problem, backend: str | None = None, progress=None):
    """Run a mission file, a Mission or a Problem on a backend; returns a Result.

    ``progress`` is an optional callable(fraction) called during the run.
    """
    problem = _problem(path_or_problem)
    backend = backend or default_backend()
    if backend == "numpy":
        from lincov.engine import run as engine_run

        return engine_run(problem, progress=progress)
    if backend in ("c", "ada"):
        from lincov.codegen import run_problem

        return run_problem(problem, lang=backend, progress=progress)
    raise ValueError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")


def budget(path_or_problem, backend=None):
    """Error budget: each error source's part of the variance (lincov.analysis.budget)."""
    from lincov.analysis.budget import budget as _budget

    return _budget(path_or_problem, backend=backend)


def montecarlo(path_or_problem, runs: int = 100, seed: int = 0, **options):
    """Monte Carlo validation of the covariance (lincov.analysis.montecarlo)."""
    from lincov.analysis.montecarlo import montecarlo as _montecarlo

    return _montecarlo(path_or_problem, runs=runs, seed=seed, **options)


def open_results(path):
    """Open a results file written by any backend (NetCDF, or a generated program's binary file)."""
    from lincov.results import open_results as _open

    return _open(path)


__all__ = ["load", "formulate", "run", "open_results", "budget", "montecarlo", "SpecError", "default_backend", "BACKENDS", "__version__"]
