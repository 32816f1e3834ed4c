"""The load-time cross-check of an explicit sensitivity against the derivative
of the measurement (LANGUAGE.md 5, b = dh/dx) always runs, and a failure of the
check itself is an error, never a silently skipped validation (issue 11 section 4).
Its diagnostics are in the bad corpus: tests/missions/bad/sensitivity_*.yaml."""
from pathlib import Path

import pytest

import lincov
from lincov.spec import sensors

GOOD = Path(__file__).resolve().parents[1] / "missions" / "good"


def test_the_check_runs_on_a_mission_with_both(monkeypatch):
    calls = []
    real = sensors._check_sensitivity
    monkeypatch.setattr(sensors, "_check_sensitivity", lambda *a: calls.append(a) or real(*a))
    lincov.load(GOOD / "sensitivity_explicit.yaml")
    assert len(calls) == 1


def test_a_failing_check_is_not_swallowed(monkeypatch):
    def broken(*_):
        raise RuntimeError("bug in the cross-check")

    monkeypatch.setattr(sensors, "_check_sensitivity", broken)
    with pytest.raises(RuntimeError, match="bug in the cross-check"):
        lincov.load(GOOD / "sensitivity_explicit.yaml")
