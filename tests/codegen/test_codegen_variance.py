"""The generated C and Ada programs check a variance of the trajectory over the run, as the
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
from lincov.codegen.ada_program import gnat_available
from lincov.engine.schedule import NegativeVariance

MISSION = Path(__file__).resolve().parents[1] / "model" / "missions" / "orbiter_beacon.yaml"
needs_gnat = pytest.mark.skipif(not gnat_available(), reason="GNAT (gnatmake) is not on PATH")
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
    _same_failure(exc.value, ref.value, path, line)


def _same_failure(err, ref, path, line):
    assert err.exit_code == 3
    # the value is the program's own arithmetic: the same to about 9 digits, so compare the time
    # exactly and the value to 1e-6
    head = f"measurement sat1.radio->station: variance "
    assert head in err.message
    value = float(err.message.split(head, 1)[1].split(" ", 1)[0])
    assert value == pytest.approx(ref.value, rel=1e-6)
    assert f" is negative at t = {ref.time:.9g} s ({path}:{line}:15: variance '{VARIANCE}')" in err.message


@needs_gnat
def test_ada_program_stops_on_a_negative_variance_like_the_engine(tmp_path):
    problem, path, line = _problem(tmp_path)
    with pytest.raises(NegativeVariance) as ref:
        lincov.run(problem, backend="numpy")
    with pytest.raises(BackendError) as exc:
        lincov.run(problem, backend="ada")
    _same_failure(exc.value, ref.value, path, line)


def test_a_constant_variance_has_no_run_time_check():
    # a constant variance is checked at load: the generated C carries no check for it
    P = load_module(HERE / "codegen_problems.py", "codegen_problems")
    assert "negative_variance" not in generate(P.double_integrator())["mission.c"]
