"""Shared pieces of the code generator's tests: parity comparison with the numpy
engine (the reference backend, ARCHITECTURE.md) and parallel cached compiles."""
from __future__ import annotations

import importlib.util
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from lincov.codegen import compiler_available

HERE = Path(__file__).parent
ROOT = HERE.parent.parent

needs_cc = pytest.mark.skipif(not compiler_available(), reason="no C compiler (cc) on PATH")


def load_module(path: Path, name: str):
    """Import a test helper by file path under a unique module name (tests/engine
    and tests/codegen both have helper modules; basenames must not collide)."""
    if name in sys.modules:  # one instance per name (shared caches, e.g. the mission corpus)
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    try:
        spec.loader.exec_module(mod)
    except BaseException:
        del sys.modules[name]
        raise
    return mod


#: the good missions of the repository (tests/missions/mission_corpus.py)
CORPUS = load_module(ROOT / "tests" / "missions" / "mission_corpus.py", "mission_corpus")


def build_corpus(generate, compile_files) -> dict[Path, object]:
    """Generate (here, one at a time) and compile (two at a time, through the
    cache) the program of every formulating mission of the corpus, cut to its
    test length: mission path -> program directory, or the exception that
    mission's generation or build raised (its own test re-raises it, so one
    broken mission fails one test and never hides the others)."""
    files: dict[Path, object] = {}
    for path in CORPUS.FORMULATING:
        try:
            files[path] = generate(CORPUS.short_problem(path))
        except Exception as exc:  # noqa: BLE001 - re-raised by that mission's test
            files[path] = exc

    def build(path):
        if isinstance(files[path], BaseException):
            return files[path]
        try:
            return compile_files(files[path])
        except Exception as exc:  # noqa: BLE001 - re-raised by that mission's test
            return exc

    with ThreadPoolExecutor(max_workers=2) as ex:
        return dict(zip(CORPUS.FORMULATING, ex.map(build, CORPUS.FORMULATING)))


def program_of(built: dict[Path, object], path: Path) -> Path:
    """The program directory of ``path`` from :func:`build_corpus`, or its failure raised."""
    got = built[path]
    if isinstance(got, BaseException):
        raise got
    return got


def compile_all(file_sets: list[dict[str, str]]) -> list[Path]:
    """Compile several generated programs at once (2 cores), through the cache."""
    from lincov.codegen.program import compile_cached

    with ThreadPoolExecutor(max_workers=2) as ex:
        return list(ex.map(compile_cached, file_sets))


def assert_parity(rc, rn) -> None:
    """ARCHITECTURE.md: every backend gives the numpy backend's variances to 1e-9
    relative (1e-12 absolute floor) and the same measurements at the same times.
    The reference numbers are the numpy engine's (lincov.engine.run)."""
    np.testing.assert_array_equal(rc.time, rn.time)
    assert rc.states == rn.states
    np.testing.assert_array_equal(rc.consider, rn.consider)
    v1, v2 = rc.variance, rn.variance
    tol = np.maximum(1e-9 * np.abs(v2), 1e-12)
    bad = np.abs(v1 - v2) > tol
    if bad.any():
        k, i = np.argwhere(bad)[0]
        raise AssertionError(
            f"variance of {rn.states[i]} at t={rn.time[k]}: c {v1[k, i]!r} vs numpy {v2[k, i]!r}"
        )
    mc, mn = rc.measurements, rn.measurements
    assert len(mc) == len(mn)
    np.testing.assert_array_equal(mc.time, mn.time)
    np.testing.assert_array_equal(mc.taken, mn.taken)
    assert list(mc.sensor) == list(mn.sensor)
    assert list(mc.target) == list(mn.target)
    np.testing.assert_array_equal(np.isnan(mc.residual_sigma), np.isnan(mn.residual_sigma))
    ok = ~np.isnan(mn.residual_sigma)
    # residual_sigma = sqrt(b' E b) cancels large terms (b holds c = 3e8 beside unit entries
    # for clock states), so summation order alone moves it by ~1e-7 relative while the
    # variances agree to 1e-13: compared to 1e-6 relative
    np.testing.assert_allclose(mc.residual_sigma[ok], mn.residual_sigma[ok], rtol=1e-6, atol=1e-12)
    np.testing.assert_array_equal(rc.covariance_times, rn.covariance_times)
    ds1, ds2 = rc.dataset, rn.dataset
    np.testing.assert_allclose(ds1["covariance"].values, ds2["covariance"].values, rtol=1e-9,
                               atol=1e-12 + 1e-9 * float(np.abs(ds2["covariance"].values).max(initial=0.0)))
    assert list(ds1["object"].values) == list(ds2["object"].values)
    for q in "rva":
        x, y = ds1[f"nominal_{q}"].values, ds2[f"nominal_{q}"].values
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-9)
    # covariance pairs kept at output times and the mission facts of the analysis stage
    assert ("pair_covariance" in ds1) == ("pair_covariance" in ds2)
    if "pair_covariance" in ds2:
        np.testing.assert_array_equal(ds1["pair_i"].values, ds2["pair_i"].values)
        np.testing.assert_array_equal(ds1["pair_j"].values, ds2["pair_j"].values)
        I, J = ds2["pair_i"].values, ds2["pair_j"].values
        scale = np.sqrt(np.abs(v2[:, I] * v2[:, J]))  # |E_ij| <= sqrt(E_ii E_jj)
        np.testing.assert_array_less(np.abs(ds1["pair_covariance"].values - ds2["pair_covariance"].values),
                                     1e-9 * scale + 1e-12 + 1e-300)
    assert ds1.attrs.get("lincov_context") == ds2.attrs.get("lincov_context")
