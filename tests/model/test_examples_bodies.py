"""The several-body examples run end to end through the numpy engine (issue 13):
examples/lunar (a low lunar orbiter tracked from three Earth stations and a
surface beacon, the Moon occulting it) and examples/mars (a rover ranged by a
relay orbiter).  The C and Ada programs of both are checked against the engine
by the corpus parity tests (tests/codegen).  What is checked here follows from
the geometry, not from stored numbers: tracking shrinks the orbiter's
uncertainty below its initial sigma, and the occultation and horizon
constraints leave some passes out."""
from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

import lincov
from lincov.engine import run as engine_run

ROOT = Path(__file__).resolve().parents[2]


def _run(name):
    problem = lincov.formulate(lincov.load(ROOT / "examples" / name / "mission.yaml"))
    return problem, engine_run(problem)


def _taken(res):
    log = res.measurements
    taken, total = Counter(), Counter()
    for s, t, k in zip(log.sensor, log.target, log.taken):
        total[(s, t)] += 1
        taken[(s, t)] += bool(k)
    return taken, total


def test_lunar_example():
    problem, res = _run("lunar")
    assert {tr.name for tr in problem.trajectories} >= {"lro", "moon", "goldstone", "tranquility"}
    taken, total = _taken(res)
    # Goldstone and Canberra see the Moon in these 8 h, part of the time (the Moon occults
    # the orbiter for part of every 2 h orbit); the surface beacon sees it on overflights
    for station in ("goldstone", "canberra", "tranquility"):
        assert 0 < taken[("lro.radio", station)] < total[("lro.radio", station)]
    sig = np.sqrt(res.variance[-1, problem.indices("lro.r")])
    assert np.all(sig < 100.0)  # from 1 km
    assert np.all(np.isfinite(res.variance))


def test_mars_example():
    problem, res = _run("mars")
    taken, total = _taken(res)
    assert 0 < taken[("relay.radio", "rover")] < total[("relay.radio", "rover")]
    # Mars moves about the Sun (24 km/s): the rover's inertial speed is Mars's
    v = np.linalg.norm(res.nominal("rover.v"), axis=1)
    assert np.all((v > 20e3) & (v < 30e3))
    rel = np.linalg.norm(res.nominal("rover.r") - res.nominal("mars.r"), axis=1)
    np.testing.assert_allclose(rel, 3396.19e3, rtol=1e-9)  # on the catalog sphere
    assert np.all(np.isfinite(res.variance))
