"""The corpus of good missions every backend and the formulation are tested on
(tests/model/test_corpus.py: formulates and runs on numpy;
tests/codegen/test_codegen_missions.py: C parity; tests/codegen/test_ada_parity.py:
Ada parity; the generated sources build with warnings as errors).

``REFUSED`` lists the good missions (they load) that formulation refuses today,
each with the exact reason: such a mission is asserted to be refused with that
reason, so the day it formulates the test says to move it out of the list
(and the backends' tests then cover it).  Import with
``load_module(ROOT / "tests/missions/mission_corpus.py", "mission_corpus")``.
"""
from __future__ import annotations

import dataclasses
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GOOD = ROOT / "tests" / "missions" / "good"
BENCH = ROOT / "benchmarks" / "missions"

#: the benchmark missions in the corpus.  Left out: b3_n200 ... b3_n1600 (b3_n100 at
#: larger n, same script) and b1_constellation (20 orbiters ranging to each other, the
#: features of language_5_sensors.yaml at n = 160): they add no feature, only time
#: (b1: 10 s to generate each program and 6 s (C) / 11 s (Ada) to compile it)
BENCH_MISSIONS = ("b2_imu_vehicle.yaml", "b3_n100.yaml")

MISSIONS = sorted(
    [*ROOT.glob("examples/*/mission.yaml"), *GOOD.glob("*.yaml"), *(ROOT / "tests" / "model" / "missions").glob("*.yaml"),
     *(ROOT / "tests" / "analysis" / "missions").glob("*.yaml"), *(BENCH / n for n in BENCH_MISSIONS)]
)

#: good missions formulation refuses today -> the reason (a substring of the FormulationError);
#: none since several-body missions formulate (issue 13)
REFUSED: dict = {}
FORMULATING = [p for p in MISSIONS if p not in REFUSED]

#: the backend parity tests cut a mission to its first MAX_STEPS steps (every formulated
#: feature is still exercised)
MAX_STEPS = 300


def ident(path: Path) -> str:
    return str(path.relative_to(ROOT))


@lru_cache(maxsize=None)
def problem(path: Path):
    """The formulated Problem of ``path`` (whole run)."""
    import lincov

    return lincov.formulate(lincov.load(path))


def short_problem(path: Path):
    """The Problem of ``path`` cut to its first ``MAX_STEPS`` steps."""
    p = problem(path)
    times = p.simulation.times()
    if len(times) > MAX_STEPS + 1:
        p = dataclasses.replace(p, simulation=dataclasses.replace(p.simulation, end=float(times[MAX_STEPS])))
    return p
