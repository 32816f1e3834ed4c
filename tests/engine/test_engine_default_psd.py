"""Ordinary missions do not stop on a non-PSD covariance with the default settings (issue 11 section 1).

The cases of the issue: an equatorial orbiter ranging one beacon (10 m, 0.1 Hz,
10 s step; missions/equatorial_beacon.yaml) and a LEO orbiter tracked by
precise range-rate only (missions/leo_range_rate_only.yaml), neither naming
an integrator.  Each runs to completion on the numpy engine and the C
program, and its full covariance at the requested and final times is PSD by
NumPy's eigenvalues of the correlation form (the reference; the run's own
check is on every output time).
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import lincov

MISSIONS = Path(__file__).parent / "missions"
CASES = ["equatorial_beacon.yaml", "leo_range_rate_only.yaml"]


def _backends():
    from lincov.codegen import compiler_available

    return ["numpy"] + (["c"] if compiler_available() else [])


@pytest.mark.parametrize("backend", _backends())
@pytest.mark.parametrize("name", CASES)
def test_default_settings_run_to_completion_and_stay_psd(name, backend):
    problem = lincov.formulate(lincov.load(MISSIONS / name))
    assert problem.simulation.integrator == "stm"
    end = problem.simulation.end
    sim = dataclasses.replace(problem.simulation, covariance_times=(0.5 * end, end))
    res = lincov.run(dataclasses.replace(problem, simulation=sim), backend=backend)
    assert res.complete and res.time[-1] == end
    assert res.measurements.taken.sum() > 20
    for k in range(res.covariance_times.size):
        E = res.dataset["covariance"].values[k]
        d = np.diag(E)
        keep = d > 0
        C = E[np.ix_(keep, keep)] / np.sqrt(np.outer(d[keep], d[keep]))
        assert np.linalg.eigvalsh(C).min() > -1e-10
