"""CPU seconds (user + system) of `import numpy`, `lincov check` of the README's
example and `lincov --help`, interleaved runs, min and median, and the ratios the
start-up targets are stated in (docs/STARTUP.md, BENCHMARKS.md "Start-up").

    .venv/bin/python scripts/startup_times.py [--runs 8]

Runs with this interpreter and the lincov it imports (set PYTHONPATH=src for a
checkout).  Best on an idle machine: other jobs inflate the Python-bound
commands more than `import numpy`.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "shuttle" / "mission.yaml"  # what `make demo` runs
COMMANDS = {
    "import numpy": [sys.executable, "-c", "import numpy"],
    "lincov check": [sys.executable, "-m", "lincov", "check", str(EXAMPLE)],
    "lincov --help": [sys.executable, "-m", "lincov", "--help"],
}


def cpu_seconds(argv: list[str]) -> float:
    """user + system CPU of one run of ``argv`` (its output discarded)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, cwd=ROOT,
                   env=os.environ.copy())
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=8, help="runs of each command, interleaved (default 8)")
    args = ap.parse_args()
    times: dict[str, list[float]] = {k: [] for k in COMMANDS}
    for _ in range(args.runs):
        for name, argv in COMMANDS.items():
            times[name].append(cpu_seconds(argv))
    for name, t in times.items():
        print(f"{name:14s} min {min(t):.3f} s  median {statistics.median(t):.3f} s")
    base_min, base_med = min(times["import numpy"]), statistics.median(times["import numpy"])
    for name, target in (("lincov check", 8), ("lincov --help", 3)):
        t = times[name]
        print(f"{name:14s} {min(t) / base_min:.1f}x (min/min), {statistics.median(t) / base_med:.1f}x "
              f"(median/median) the time of import numpy; target under {target}x")


if __name__ == "__main__":
    main()
