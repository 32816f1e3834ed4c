"""A variance that depends on the trajectory is checked over the run (issue 11 section 2).

``variance: sigma^2 * (norm(host.r) - 7000 km) / 100 km`` is negative wherever the
orbiter is below 7000 km.  The orbit (a = 7000 km, e = 0.001, starting at periapsis)
is there from the first measurement on; the reference radius comes from Kepler's
equation solved here (r = a (1 - e cos E), M = E - e sin E = n t), independently of
lincov's propagator.
"""
from __future__ import annotations

import math
from pathlib import Path

import pytest

import lincov
from lincov.engine.schedule import NegativeVariance

MISSION = Path(__file__).resolve().parents[1] / "model" / "missions" / "orbiter_beacon.yaml"
MU, A, E = 3.986004418e14, 7000e3, 0.001


def _kepler_radius(t: float) -> float:
    n = math.sqrt(MU / A**3)
    M = n * t
    En = M
    for _ in range(50):
        En -= (En - E * math.sin(En) - M) / (1 - E * math.cos(En))
    return A * (1 - E * math.cos(En))


def test_a_negative_variance_over_the_run_names_measurement_time_and_line(tmp_path):
    text = MISSION.read_text()
    assert text.count("variance: sigma^2") == 1
    text = text.replace("variance: sigma^2", "variance: sigma^2 * (norm(host.r) - 7.0e6) / 1e5")
    text = text.replace("end: 2 h", "end: 10 min")
    path = tmp_path / "negative_variance.yaml"
    path.write_text(text)
    line = text.splitlines().index("    variance: sigma^2 * (norm(host.r) - 7.0e6) / 1e5") + 1
    problem = lincov.formulate(lincov.load(path))  # its sign is not known at load
    with pytest.raises(NegativeVariance) as info:
        lincov.run(problem, backend="numpy")
    err = info.value
    assert err.name == "sat1.radio->station" and err.block == "sat1.radio"
    assert f"{path}:{line}:15: variance 'sigma^2 * (norm(host.r) - 7.0e6) / 1e5'" in str(err)
    assert err.value < 0
    assert not err.causes  # the mistake is named: no guessed causes (integrator, step...)
    # the results up to the last good output time come with it, marked incomplete (issue 11 section 1)
    assert err.result is not None and not err.result.complete and err.result.time[-1] <= err.time
    # a measurement time (0.1 Hz) at which the orbiter is below 7000 km, and the value there
    assert err.time % 10.0 == pytest.approx(0.0, abs=1e-9) and 0 < err.time <= 600
    r = _kepler_radius(err.time)
    assert r < 7.0e6
    assert err.value == pytest.approx(3.0**2 * (r - 7.0e6) / 1e5, rel=1e-4)
