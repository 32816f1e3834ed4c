"""The Orekit cross-check of validation/ (docs/VALIDATION.md) stays runnable.

The whole cross-check (about 30 s on a JVM) runs in the test suite too:
orekit-jpype is a test dependency and .ci/run installs a Java runtime where
the machine has none; only a machine without `java` skips it, and says so.
"""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

import lincov

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "validation"))

import orekit_crosscheck as oc  # noqa: E402  (numpy only at import)


def test_mission_formulates_with_the_layout_the_script_assumes():
    mission = lincov.load(oc.MISSION)
    problem = lincov.formulate(mission)
    assert problem.n == 12  # sat r, v; two perfectly known stations' r
    assert mission.simulation.integrator == "stm"
    assert np.allclose(oc.initial_variances(mission), [1e6] * 3 + [1.0] * 3)
    (end, step), = mission.simulation.phases
    t = oc.simulation_times(mission.simulation.start, end, step)
    assert t[0] == 0.0 and t[-1] == 17030.0 and len(t) == 1704


@pytest.mark.skipif(shutil.which("java") is None, reason="no Java runtime on PATH (.ci/run installs one)")
def test_orekit_crosscheck_passes(tmp_path):
    assert oc.main(["--integrators", "stm", "--markdown", str(tmp_path / "v.md")]) == 0
