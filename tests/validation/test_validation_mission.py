"""The Orekit cross-check of validation/ (docs/VALIDATION.md) stays runnable.

CI does not run Orekit (a JVM, about 30 s); these tests keep the mission and
the script's lincov-side helpers from rotting as the language changes. Set
LINCOV_VALIDATE=1 (with orekit-jpype and a JDK installed) to run the whole
cross-check here too.
"""
from __future__ import annotations

import importlib.util
import os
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


@pytest.mark.skipif(os.environ.get("LINCOV_VALIDATE") != "1" or importlib.util.find_spec("orekit_jpype") is None,
                    reason="the Orekit cross-check runs with `make validate` (or LINCOV_VALIDATE=1)")
def test_orekit_crosscheck_passes(tmp_path):
    assert oc.main(["--integrators", "stm", "--markdown", str(tmp_path / "v.md")]) == 0
