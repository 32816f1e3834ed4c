"""Under CI (CI=true, which .ci/run's machine sets) a skipped test is a failure.

The suite skips only where a tool is missing (a C compiler, GNAT, make,
chromium, the sanitizer runtime); .ci/run installs every one of them, so a
skip in CI means a test that silently did not run.  xfail outcomes are left alone.
"""
from __future__ import annotations

import os

import pytest


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if os.environ.get("CI") == "true" and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped under CI=true (.ci/run installs every tool the tests need): {reason}"
