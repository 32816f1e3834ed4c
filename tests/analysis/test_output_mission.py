"""A mission file through the whole pipeline to its output forms (issue 6):
load, check_outputs, formulate, run (numpy engine), write_outputs, and the
saved results file serving the same expressions alone.

Reference values from the geometry (closed-form reasoning, no numbers taken
from the run): the orbiter and the beacon both lie in the equatorial plane,
so no range measurement has a north component at the beacon, and the
beacon's north position error (no process noise on it) keeps its initial
1-sigma of 10 m exactly, while east and up shrink below it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import lincov
from lincov.analysis.checks import check_outputs
from lincov.analysis.expressions import evaluate
from lincov.analysis.outputs import write_outputs
from lincov.results import open_results

MISSION = Path(__file__).parent / "missions" / "outputs_run.yaml"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    mission = lincov.load(MISSION)
    problem = lincov.formulate(mission)
    result = lincov.run(problem, backend="numpy")
    files = write_outputs(problem, result, out)
    return mission, problem, result, files, out


def test_the_mission_checks_clean(run):
    mission = run[0]
    assert check_outputs(mission) == []


def test_every_output_form_is_written(run):
    _, _, _, files, out = run
    assert [f.name for f in files] == ["sat1_position.png", "altitude.svg", "clock.png", "station.png",
                                       "residual.png", "covariance_sat1.r_sat1.v_ric_sat1_los.txt", "browse.csv"]
    assert (out / "sat1_position.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "altitude.svg").read_text().lstrip().startswith("<?xml")
    table = (out / "covariance_sat1.r_sat1.v_ric_sat1_los.txt").read_text()
    assert table.count("covariance of sat1.r (ric(sat1), m) with sat1.v (los, m/s)") == 3
    assert "sat1.r[R]" in table and "sat1.v[x]" in table


def test_beacon_north_error_is_unobservable_from_the_equator(run):
    _, problem, result, _, _ = run
    s = evaluate("sigma(station.r, frame=enu(station))", result, problem)
    np.testing.assert_allclose(s[:, 1], 10.0, rtol=1e-9)
    assert s[-1, 0] < 10.0 and s[-1, 2] < 10.0


def test_the_saved_file_alone_serves_the_expressions(run, tmp_path):
    _, problem, result, _, _ = run
    back = open_results(result.to_netcdf(tmp_path / "results.nc"))
    for text in ("3 * sigma(sat1.r, frame=ric(sat1))", "c * sigma(sat1.radio.clock_bias)",
                 "sigma(sat1.v, frame=los)", "norm(sat1.r - earth.r) - earth.radius"):
        np.testing.assert_allclose(evaluate(text, back), evaluate(text, result, problem), rtol=1e-12)


def test_a_file_saved_before_the_outputs_carries_its_constants(run, tmp_path):
    # `lincov run` saves results.nc before writing the output forms: the facts the engine
    # kept come from the Problem, which carries the mission's constants (meta["constants"]),
    # so a saved file reads `c` even when its mission file is gone or has changed
    from lincov.results.frames import CONTEXT_ATTR, MissionFacts

    _, problem, result, _, _ = run
    back = open_results(result.to_netcdf(tmp_path / "early.nc"))
    back.dataset.attrs[CONTEXT_ATTR] = MissionFacts.from_problem(problem).to_json()
    expected = 299792458.0 * back.sigma("sat1.radio.clock_bias")[:, 0]
    np.testing.assert_allclose(evaluate("c * sigma(sat1.radio.clock_bias)", back), expected)
    back.dataset.attrs["spec_sha256"] = "0" * 64  # the mission file no longer matches: not needed
    np.testing.assert_allclose(evaluate("c * sigma(sat1.radio.clock_bias)", back), expected)
