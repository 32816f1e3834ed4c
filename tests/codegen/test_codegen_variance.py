"""The generated C program checks a variance of the trajectory over the run, as the
numpy engine does (issue 11 section 2): same measurement, same time, exit 3.

Reference: the numpy engine's NegativeVariance on the same Problem (itself checked
against Kepler's equation in tests/engine/test_engine_variance.py).
"""
from __future__ import annotations

from pathlib import Path

import pytest

import lincov
from codegen_support import HERE, load_module, needs_cc
from lincov.codegen import BackendError, generate
from lincov.engine.schedule import NegativeVariance

MISSION = Path(__file__).resolve().parents[1] / "model" / "missions" / "orbiter_beacon.yaml"
VARIANCE = "sigma^2 * (norm(host.r) - 7.0e6) / 1e5"


def _problem(tmp_path):
    text = MISSION.read_text().replace("variance: sigma^2", f"variance: {VARIANCE}").replace("end: 2 h", "end: 10 min")
    path = tmp_path / "negative_variance.yaml"
    path.write_text(text)
    return lincov.formulate(lincov.load(path)), path, text.splitlines().index(f"    variance: {VARIANCE}") + 1


@needs_cc
def test_c_program_stops_on_a_negative_variance_like_the_engine(tmp_path):
    problem, path, line = _problem(tmp_path)
    with pytest.raises(NegativeVariance) as ref:
        lincov.run(problem, backend="numpy")
    with pytest.raises(BackendError) as exc:
        lincov.run(problem, backend="c")
    assert exc.value.exit_code == 3
    message = exc.value.message
    assert f"measurement sat1.radio->station: variance {ref.value.value:.6g} is negative at t = {ref.value.time:.9g} s" in message
    assert f"({path}:{line}:15: variance '{VARIANCE}')" in message


def test_a_constant_variance_has_no_run_time_check():
    # a constant variance is checked at load: the generated C carries no check for it
    P = load_module(HERE / "codegen_problems.py", "codegen_problems")
    assert "negative_variance" not in generate(P.double_integrator())["mission.c"]
