"""`make bench`: race lincov against the traditional programs (BENCHMARKS.md).

    .venv/bin/python benchmarks/run.py [--quick] [--only B1,B3] [--contenders dense-numpy,lincov-c]
                                       [--repeat 5] [--cap-steps N] [--budget 10] [--results DIR]

For every scenario (mission files in benchmarks/missions/): load and
formulate once (timed), run every contender (median of --repeat after one
warm-up), check they all produced the same variances, and print one table;
then B3's seconds per step against n with the fitted exponent, the peak
memory of the largest B3 run, and the targets of BENCHMARKS.md.  The table
is also written as JSON to benchmarks/results/<date>.json.  How to read it:
benchmarks/README.md.
"""
from __future__ import annotations

import argparse
import dataclasses
import datetime as _dt
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _blas_threads(argv) -> str:
    """--threads N, read before NumPy starts its BLAS thread pool."""
    for i, a in enumerate(argv):
        if a == "--threads" and i + 1 < len(argv):
            return argv[i + 1]
        if a.startswith("--threads="):
            return a.split("=", 1)[1]
    return "1"


# BLAS threads: 1 by default.  The generated C program is single-threaded, and
# on a small shared machine a multi-threaded BLAS under load spins and slows
# down by orders of magnitude (measured here: matmul at n = 100 fell from 4 to
# 0.04 GFLOP/s with 2 threads at load average 5).  Children inherit it.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = _blas_threads(sys.argv)

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from contenders import dense_numpy, filterpy_kf, floors, lincov_backends  # noqa: E402
from contenders.timing import Unsupported  # noqa: E402

import lincov  # noqa: E402

MISSIONS = HERE / "missions"
SCENARIOS = {
    "B1": MISSIONS / "b1_constellation.yaml",
    "B2": MISSIONS / "b2_imu_vehicle.yaml",
    **{f"B3-n{n}": MISSIONS / f"b3_n{n}.yaml" for n in (100, 200, 400, 800, 1600)},
}
#: display names; the command line takes either spelling
CONTENDERS = {
    "lincov-numpy": "lincov numpy",
    "lincov-c": "lincov c",
    "lincov-ada": "lincov ada",
    "dense-numpy": "dense-numpy",
    "filterpy": "filterpy",
}
DENSE_LIKE = {"dense-numpy": dense_numpy, "filterpy": filterpy_kf}
#: the same numbers: docs/SEMANTICS.md (1e-9 relative, 1e-12 absolute floor)
EXACT_RTOL, EXACT_ATOL = 1e-9, 1e-12
#: filterpy discretizes with a frozen-midpoint matrix exponential, not RK4
LOOSE_RTOL = 1e-2
QUICK_STEPS = 10
TARGETS = {
    "c_vs_dense": 100.0,  # lincov c >= 100x dense-numpy on B1 and B2
    "numpy_vs_dense": 10.0,  # lincov numpy >= 10x dense-numpy on B1
    "update_vs_dsyr": 1.5,  # lincov c per scalar update within 1.5x dsyr
    "exponent": 2.1,  # B3 seconds per step <= n^2.1
    "rss_mb": 300.0,  # B3 n = 1600 peak RSS
    # issue 12, on B1
    "b1_warm_s": 1.0,  # lincov c end to end, warm cache
    "b1_program_s": 0.5,  # the generated program alone
    "b1_cold_s": 3.0,  # generating and compiling from an empty cache
}


# ------------------------------------------------------------------ options
def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help=f"smoke test: {QUICK_STEPS} steps per scenario, 1 repeat, no warm-up")
    ap.add_argument("--only", default="", help="scenarios, comma-separated prefixes: B1,B3 or B3-n100")
    ap.add_argument("--contenders", default="", help="comma-separated: " + ", ".join(CONTENDERS))
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per contender (median; default 5)")
    ap.add_argument("--cap-steps", type=int, default=None,
                    help="dense-numpy and filterpy run only the first N steps; their time is extrapolated")
    ap.add_argument("--budget", type=float, default=10.0,
                    help="without --cap-steps: dense-numpy and filterpy stop (and extrapolate) after the "
                         "first step ending past this many seconds (default 10; 0 = run every step)")
    ap.add_argument("--allowance", type=float, default=60.0,
                    help="fewer repeats for a contender whose warm-up shows that --repeat runs would "
                         "take longer than this many seconds (default 60)")
    ap.add_argument("--results", default=str(HERE / "results"), help="directory of the JSON table")
    ap.add_argument("--threads", default="1", help="BLAS threads for every contender (default 1)")
    ap.add_argument("--no-memory", action="store_true", help="skip the peak-RSS subprocess runs")
    args = ap.parse_args(argv)
    args.scenarios = _select(args.only, list(SCENARIOS), "scenario")
    wanted = [c.strip().replace(" ", "-") for c in args.contenders.split(",") if c.strip()]
    args.names = _select(",".join(wanted), list(CONTENDERS), "contender", exact=True)
    if args.quick:
        args.repeat = 1
    if args.repeat < 1:
        ap.error("--repeat must be at least 1")
    return args


def _select(spec: str, known: list[str], what: str, exact: bool = False) -> list[str]:
    if not spec:
        return known
    out = []
    for item in (s.strip() for s in spec.split(",") if s.strip()):
        hits = [k for k in known if (k == item if exact else k.lower().startswith(item.lower()))]
        if not hits:
            sys.exit(f"benchmarks/run.py: error: unknown {what} {item!r} (choose from {', '.join(known)})")
        out += [h for h in hits if h not in out]
    return [k for k in known if k in out]


# ------------------------------------------------------------------ helpers
def shortened(problem, steps: int):
    """The same Problem ending after its first ``steps`` steps (for --quick)."""
    times = problem.simulation.times()
    if len(times) - 1 <= steps:
        return problem
    sim = dataclasses.replace(problem.simulation, end=float(times[steps]))
    return dataclasses.replace(problem, simulation=sim)


def compare(t, v, ref_t, ref_v, rtol):
    """Compare variances at the latest time both have: (ok, max relative difference, time)."""
    if ref_t is None:
        return None
    t_last = float(t[-1])
    rows = np.flatnonzero(np.abs(np.asarray(ref_t) - t_last) <= 1e-9)
    if rows.size == 0:
        return {"ok": None, "rel": None, "time": t_last, "rtol": rtol, "why": "no common output time"}
    a = np.asarray(v[-1], dtype=float)
    b = np.asarray(ref_v[rows[0]], dtype=float)
    diff = np.abs(a - b)
    ok = bool(np.all(diff <= rtol * np.abs(b) + EXACT_ATOL))
    rel = float(np.max(diff / np.maximum(np.abs(b), EXACT_ATOL))) if b.size else 0.0
    return {"ok": ok, "rel": rel, "time": t_last, "rtol": rtol}


def taken_until(result, t_last: float) -> int:
    m = result.measurements
    return int(np.count_nonzero(np.asarray(m.taken) & (np.asarray(m.time) <= t_last + 1e-9)))


def fit_exponent(n, s):
    """Least-squares slope of log(s) against log(n)."""
    n, s = np.asarray(n, float), np.asarray(s, float)
    keep = np.isfinite(s) & (s > 0)
    if keep.sum() < 2:
        return None
    return float(np.polyfit(np.log(n[keep]), np.log(s[keep]), 1)[0])


def say(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# ------------------------------------------------------------------ one contender
def time_contender(name, problem, args, total_updates=None):
    """Warm up, then time ``args.repeat`` runs (fewer if the warm-up shows they would
    exceed ``--allowance``); returns a dict for the table and the last output."""
    rec = {"name": CONTENDERS[name]}
    if name in DENSE_LIKE:
        mod = DENSE_LIKE[name]
        cap = args.cap_steps
        budget = None if (args.budget <= 0 or cap is not None or args.quick) else args.budget

        def once(max_steps, budget):
            r = mod.run(problem, max_steps=max_steps, budget=budget)
            return r, (r.seconds if total_updates is None else r.seconds_for(total_updates)), r

        first, sec, _ = once(cap, budget)
        cap = first.steps if first.capped else cap
        runs, warm = ([sec], 0.0) if args.quick else ([], first.setup + first.loop)
    else:
        backend = name.split("-", 1)[1]

        def once(max_steps, budget):
            res, sec = lincov_backends.run(problem, backend)
            return res, sec, None

        t0 = time.perf_counter()
        first, sec, _ = once(None, None)
        warm = time.perf_counter() - t0
        runs = [sec] if args.quick else []
    repeat = args.repeat
    if not args.quick and warm > 0 and repeat * warm > args.allowance:
        repeat = max(1, int(args.allowance // warm))
        if warm > args.allowance:  # too slow to run again: the warm-up is the measurement
            runs = [sec]
            rec["warmup_only"] = True
    last = first
    while len(runs) < repeat:
        last, sec, _ = once(cap if name in DENSE_LIKE else None, None)
        runs.append(sec)
    rec["seconds"] = float(np.median(runs))
    rec["runs"] = [float(x) for x in runs]
    rec["repeats"] = len(runs)
    if name in DENSE_LIKE:
        rec.update(capped=last.capped, steps_run=last.steps, setup=last.setup, updates=last.updates,
                   update_seconds=last.update_loop)
        if last.capped:
            rec["extrapolated_by"] = "steps" if total_updates is None else f"steps and {total_updates} updates"
        return rec, (last.time, last.variance, last.updates)
    rec.update(capped=False, steps_run=len(problem.simulation.times()) - 1)
    if name == "lincov-c":
        rec["breakdown"] = lincov_backends.c_breakdown(problem)
    rec["updates"] = int(np.count_nonzero(last.measurements.taken))
    return rec, (last.time, last.variance, last)


# ------------------------------------------------------------------ one scenario
def bench_scenario(sid, path, args):
    row = {"scenario": sid, "mission": str(path.relative_to(HERE.parent)), "contenders": {}, "notes": []}
    if not path.exists():
        row["error"] = f"{path.name} not found"
        return row
    say(f"[{sid}] load and formulate {path.name}")
    t0 = time.perf_counter()
    try:
        problem = lincov.formulate(lincov.load(path))
    except Exception as exc:  # a scenario that cannot be formulated yet is a row that says so
        row["error"] = f"cannot formulate: {type(exc).__name__}: {exc}"
        return row
    row["formulate_s"] = time.perf_counter() - t0
    if args.quick:
        problem = shortened(problem, QUICK_STEPS)
        row["notes"].append(f"--quick: first {QUICK_STEPS} steps only")
    n = problem.n
    steps = len(problem.simulation.times()) - 1
    row.update(n=n, steps=steps, consider=int(problem.consider.sum()),
               underweighting=problem.simulation.underweighting, update=problem.simulation.update)
    mf = 0.02 if args.quick else 0.1
    row["dsyr_s"] = floors.dsyr_seconds(n, min_seconds=mf)
    row["matmul_gflops"] = floors.matmul_gflops(n, min_seconds=mf)
    ref, ref_name = None, None  # (time, variance, Result) of the first lincov backend, else dense-numpy
    outputs = {}
    for name in args.names:
        say(f"[{sid}] {CONTENDERS[name]}")
        try:
            total = int(np.count_nonzero(ref[2].measurements.taken)) if ref is not None and hasattr(ref[2], "measurements") else None
            rec, out = time_contender(name, problem, args, total)
        except Unsupported as exc:
            row["contenders"][name] = {"name": CONTENDERS[name], "skipped": str(exc)}
            continue
        except Exception as exc:
            row["contenders"][name] = {"name": CONTENDERS[name], "error": f"{type(exc).__name__}: {exc}"}
            continue
        row["contenders"][name] = rec
        outputs[name] = out
        if ref is None and name.startswith("lincov"):
            ref, ref_name = out, name
    if ref is None and "dense-numpy" in outputs:
        ref, ref_name = outputs["dense-numpy"], "dense-numpy"
    if ref is not None:
        row["reference"] = ref_name
    # the same numbers: every contender against the reference
    short_refs = {}
    for name, (t, v, extra) in outputs.items():
        if ref is None or name == ref_name:
            continue
        rtol = LOOSE_RTOL if name == "filterpy" else EXACT_RTOL
        rec = row["contenders"][name]
        against = ref
        if rec.get("capped") and hasattr(ref[2], "measurements") and not np.any(np.abs(ref[0] - t[-1]) <= 1e-9):
            # the capped run stopped between output times: the reference runs the
            # same first steps (a shortened Problem ends with an output)
            k = rec["steps_run"]
            if k not in short_refs:
                say(f"[{sid}] {CONTENDERS[ref_name]} on the first {k} steps, to check {CONTENDERS[name]}")
                res, _ = lincov_backends.run(shortened(problem, k), ref_name.split("-", 1)[1])
                short_refs[k] = (res.time, res.variance, res)
            against = short_refs[k]
        chk = compare(t, v, against[0], against[1], rtol)
        if chk is not None and hasattr(against[2], "measurements"):
            want = taken_until(against[2], float(t[-1]))
            have = rec["updates"]
            chk["updates_ok"] = have == want
            if have != want:
                chk["ok"] = False
                chk["why"] = f"{have} updates taken, reference {want}"
        rec["check"] = chk
    if ref is not None:
        row["updates"] = ref[2] if isinstance(ref[2], int) else int(np.count_nonzero(ref[2].measurements.taken))
    dense = row["contenders"].get("dense-numpy", {}).get("seconds")
    for rec in row["contenders"].values():
        if dense and rec.get("seconds"):
            rec["speedup_vs_dense"] = dense / rec["seconds"]
            rec["dense_seconds"] = dense
    c = row["contenders"].get("lincov-c", {})
    if c.get("seconds") and row.get("updates"):
        row["c_s_per_update"] = c["seconds"] / row["updates"]
        row["c_per_update_vs_dsyr"] = row["c_s_per_update"] / row["dsyr_s"]
        if c.get("breakdown"):  # the generated program alone, without generation and reading
            row["c_program_per_update_vs_dsyr"] = c["breakdown"]["program"] / row["updates"] / row["dsyr_s"]
    if c.get("seconds") and not args.quick and sid in ("B1", "B2"):
        say(f"[{sid}] lincov c from an empty cache (generate + compile)")
        row["c_cold"] = c_cold_build(path)
    return row


# ------------------------------------------------------------------ memory
MEMORY_SCRIPT = r"""
import dataclasses, json, resource, sys


def peak_kb():
    # VmHWM: the peak RSS of this address space, which begins at exec; ru_maxrss would also
    # count the (large) benchmark parent this process was forked from before its exec
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


import lincov
problem = lincov.formulate(lincov.load(sys.argv[1]))
steps = int(sys.argv[3])
if steps:  # --quick: the same shortened Problem as the timed runs
    times = problem.simulation.times()
    if len(times) - 1 > steps:
        problem = dataclasses.replace(problem, simulation=dataclasses.replace(problem.simulation, end=float(times[steps])))
formulated = peak_kb()
if sys.argv[2] == "c":  # build into the cache; the program is measured from a lean parent
    from lincov.codegen import program
    print(json.dumps({"program_dir": str(program.compile_cached(program.generate(problem, "c"))),
                      "formulated_kb": formulated, "self_kb": formulated}))
    sys.exit(0)
lincov.run(problem, backend=sys.argv[2])
print(json.dumps({"self_kb": peak_kb(), "formulated_kb": formulated}))
"""

#: runs a generated program from a parent that imports nothing heavy: Linux counts
#: a child's RSS before exec into ru_maxrss, so the parent must be small
PROGRAM_SCRIPT = r"""
import json, os, resource, subprocess, sys, tempfile
d = sys.argv[1]
with tempfile.TemporaryDirectory() as tmp:
    subprocess.run([os.path.join(d, "mission"), "-d", d, os.path.join(tmp, "results.bin")], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
print(json.dumps({"children_kb": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss}))
"""


def _json_tail(proc) -> dict:
    if proc.returncode != 0:
        return {"error": (proc.stderr.strip().splitlines() or ["failed"])[-1]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


COLD_SCRIPT = r"""
import json, sys, time
import lincov
from lincov.codegen import program as cg
problem = lincov.formulate(lincov.load(sys.argv[1]))
t0 = time.perf_counter()
files = cg.generate(problem, "c")
t1 = time.perf_counter()
cg.compile_cached(files)
t2 = time.perf_counter()
print(json.dumps({"generate": t1 - t0, "compile": t2 - t1, "source_kb": sum(len(t) for t in files.values()) / 1024}))
"""


def c_cold_build(path: Path) -> dict:
    """Generating and compiling a mission's C program from nothing: a fresh Python process
    with an empty cache directory (``XDG_CACHE_HOME``) loads and formulates the mission
    (not timed), then generates the source and compiles it with ``lincov run``'s flags.
    Wall seconds of each, and the source size."""
    with tempfile.TemporaryDirectory(prefix="lincov-cold-") as tmp:
        return _json_tail(subprocess.run([sys.executable, "-c", COLD_SCRIPT, str(path)], capture_output=True,
                                         text=True, env={**os.environ, "XDG_CACHE_HOME": tmp}))


def peak_rss(path: Path, backend: str, steps: int) -> dict:
    """Peak RSS (MB) in fresh processes: for ``numpy`` the Python process
    (after load + formulate, and at the end of the run); for ``c`` the
    generated program alone (run from a lean parent, whose size before the
    program's exec is the most it can be over)."""
    got = _json_tail(subprocess.run([sys.executable, "-c", MEMORY_SCRIPT, str(path), backend, str(steps)],
                                    capture_output=True, text=True))
    if "error" in got:
        return got
    if backend == "c":
        prog = _json_tail(subprocess.run([sys.executable, "-c", PROGRAM_SCRIPT, got.pop("program_dir")],
                                         capture_output=True, text=True))
        if "error" in prog:
            return prog
        got.update(prog)
    return {k.replace("_kb", "_mb"): v / 1024.0 for k, v in got.items()}


# ------------------------------------------------------------------ the tables
def fmt_s(x) -> str:
    if x is None or not math.isfinite(x):
        return "-"
    if x >= 100:
        return f"{x:.0f}"
    if x >= 1:
        return f"{x:.2f}"
    return f"{x:.3g}"


def cell(rec: dict, name: str) -> str:
    if rec is None:
        return "[dim]-[/]"
    if "skipped" in rec:
        return "[dim]skip[/]"
    if "error" in rec:
        return "[bold red]ERROR[/]"
    s = ("~" if rec.get("capped") else "") + fmt_s(rec["seconds"])
    if name != "dense-numpy" and rec.get("speedup_vs_dense"):
        s += f" ({rec['speedup_vs_dense']:.3g}x)"
    if rec.get("breakdown"):
        prog = rec["breakdown"]["program"]
        s += f"\n[dim]program {fmt_s(prog)}"
        if rec.get("dense_seconds") and prog > 0:
            s += f" ({rec['dense_seconds'] / prog:.3g}x)"
        s += "[/]"
    chk = rec.get("check")
    if chk is not None:
        if chk.get("ok") is False:
            s += f"\n[bold red]MISMATCH {chk.get('rel', float('nan')) or 0:.1e}[/]"
        elif name == "filterpy" and chk.get("rel") is not None:
            s += f"\n[dim]d={chk['rel']:.1e}[/]"
        elif chk.get("ok") is None:
            s += "\n[yellow]unchecked[/]"
    return s


def scaling(rows, names):
    out = {}
    b3 = [r for r in rows if r["scenario"].startswith("B3") and "n" in r]
    for name in names:
        ns, sps = [], []
        for r in b3:
            rec = r["contenders"].get(name, {})
            if rec.get("seconds"):
                ns.append(r["n"])
                sps.append(rec["seconds"] / r["steps"])
        if ns:
            out[name] = {"n": ns, "s_per_step": sps, "exponent": fit_exponent(ns, sps)}
    return out


#: the update forms of the blocked-vs-sequential row: (form, underweighting, consider states)
AGREE_CASES = [("optimal", 0.0, False), ("reduced", 0.0, False), ("reduced", 0.2, False), ("joseph", 0.0, False),
               ("joseph", 0.2, True), ("shepperd", 0.0, False), ("shepperd", 0.2, True)]


def blocked_agreement(ns=(100, 200, 400, 800, 1600), updates=128, seed=12) -> dict:
    """Blocked against sequential updates (SEMANTICS "Blocked updates") on random PSD E and random
    sparse b: the largest entry difference relative to sqrt(E_ii E_jj) over every form, and the
    numpy engine's seconds per update of each (median of 3) at every n."""
    from lincov.engine.updates import BlockedUpdate, ScalarUpdate

    rng = np.random.default_rng(seed)
    worst, per_update = 0.0, {"numpy sequential": [], "numpy blocked": []}
    for n in ns:
        A = rng.standard_normal((n, n))
        E0 = A @ A.T / n + np.eye(n)
        ups = []
        for _ in range(updates):
            idx = np.sort(rng.choice(n, 8, replace=False))
            ups.append((idx, rng.standard_normal(8), float(rng.uniform(0.1, 2.0))))
        d = np.sqrt(np.diagonal(E0))
        for form, beta, cons in AGREE_CASES if n <= 400 else AGREE_CASES[1:2]:
            mask = np.zeros(n, dtype=bool)
            if cons:
                mask[: n // 10] = True
            Es, Eb = E0.copy(), E0.copy()
            ScalarUpdate(n, form, beta, mask).apply(Es, ups)
            BlockedUpdate(n, form, beta, mask).apply(Eb, ups)
            worst = max(worst, float(np.max(np.abs(Eb - Es) / np.outer(d, d))))
        for name, make in (("numpy sequential", ScalarUpdate), ("numpy blocked", BlockedUpdate)):
            ts = []
            for _ in range(3):
                E = E0.copy()
                t0 = time.perf_counter()
                make(n, "reduced").apply(E, ups)
                ts.append((time.perf_counter() - t0) / updates)
            per_update[name].append(float(np.median(ts)))
    return {"n": list(ns), "updates": updates, "max_rel": worst, "s_per_update": per_update}


def plot_per_update(rows, agree, path: Path) -> Path | None:
    """Seconds per update against n: each contender's whole B3 run / its updates, and the
    update microbenchmark of the blocked-vs-sequential row."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    b3 = sorted((r for r in rows if r["scenario"].startswith("B3") and "n" in r and r.get("updates")),
                key=lambda r: r["n"])
    for name in CONTENDERS:
        pts = [(r["n"], r["contenders"][name]["seconds"] / r["updates"]) for r in b3
               if r["contenders"].get(name, {}).get("seconds")]
        if pts:
            ax.loglog(*zip(*pts), "o-", label=f"{CONTENDERS[name]} (B3 run / updates)")
    for name, ys in (agree or {}).get("s_per_update", {}).items():
        ax.loglog(agree["n"], ys, "s--", label=f"{name} (updates only)")
    if not ax.lines:
        plt.close(fig)
        return None
    ax.set_xlabel("n (states)")
    ax.set_ylabel("seconds per scalar update")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def targets(rows, scale, memory):
    by = {r["scenario"]: r for r in rows}
    lines = []

    def speed(sid, name, goal):
        rec = by.get(sid, {}).get("contenders", {}).get(name, {})
        x = rec.get("speedup_vs_dense")
        if x is None:
            return (f"{sid}: {CONTENDERS[name]} >= {goal:.0f}x dense-numpy", None, "not measured")
        return (f"{sid}: {CONTENDERS[name]} >= {goal:.0f}x dense-numpy", x >= goal, f"{x:.3g}x")

    lines.append(speed("B1", "lincov-c", TARGETS["c_vs_dense"]))
    lines.append(speed("B2", "lincov-c", TARGETS["c_vs_dense"]))
    lines.append(speed("B1", "lincov-numpy", TARGETS["numpy_vs_dense"]))
    for sid in ("B1", "B2"):
        r = by.get(sid, {})
        x = r.get("c_per_update_vs_dsyr")
        lines.append((f"{sid}: lincov c per scalar update <= {TARGETS['update_vs_dsyr']}x dsyr (end to end)",
                      None if x is None else x <= TARGETS["update_vs_dsyr"], "not measured" if x is None else f"{x:.3g}x"))
        x = r.get("c_program_per_update_vs_dsyr")
        if x is not None:
            lines.append((f"{sid}: the generated program alone, per scalar update <= {TARGETS['update_vs_dsyr']}x dsyr",
                          x <= TARGETS["update_vs_dsyr"], f"{x:.3g}x"))
    b1 = by.get("B1", {})
    c = b1.get("contenders", {}).get("lincov-c", {})
    cold = b1.get("c_cold") or {}
    for what, goal, x in (("B1: lincov c end to end, warm", TARGETS["b1_warm_s"], c.get("seconds")),
                          ("B1: the generated program alone", TARGETS["b1_program_s"], (c.get("breakdown") or {}).get("program")),
                          ("B1: lincov c generation + compilation from an empty cache", TARGETS["b1_cold_s"],
                           cold["generate"] + cold["compile"] if "generate" in cold else None)):
        lines.append((f"{what} <= {goal:g} s", None if x is None else x <= goal, "not measured" if x is None else f"{x:.3g} s"))
    for name in ("lincov-c", "lincov-numpy"):
        e = scale.get(name, {}).get("exponent")
        lines.append((f"B3: {CONTENDERS[name]} s/step exponent <= {TARGETS['exponent']}",
                      None if e is None else e <= TARGETS["exponent"], "not measured" if e is None else f"{e:.2f}"))
    for backend, m in memory.get("runs", {}).items():
        mb = m.get("self_mb") if backend == "numpy" else m.get("children_mb")
        lines.append((f"B3 n={memory.get('n')}: lincov {backend} peak RSS < {TARGETS['rss_mb']:.0f} MB",
                      None if mb is None else mb < TARGETS["rss_mb"], "error" if mb is None else f"{mb:.0f} MB"))
    return lines


def print_tables(report):
    from rich.console import Console
    from rich.table import Table

    con = Console(width=max(160, Console().width))
    rows, names = report["scenarios"], report["contenders"]
    t = Table(title="lincov benchmarks: wall seconds (speed-up vs dense-numpy)", show_lines=True)
    for col in ("scenario", "n", "steps", "updates", "formulate s"):
        t.add_column(col, justify="right" if col != "scenario" else "left")
    for name in names:
        t.add_column(CONTENDERS[name], justify="right")
    for col in ("c s/update", "dsyr s", "c/dsyr", "matmul GFLOP/s"):
        t.add_column(col, justify="right")
    for r in rows:
        if "error" in r:
            t.add_row(r["scenario"], *["-"] * 4, f"[yellow]{r['error'][:60]}[/]", *[""] * (len(names) + 3))
            continue
        t.add_row(
            r["scenario"], str(r["n"]), str(r["steps"]), str(r.get("updates", "-")), fmt_s(r["formulate_s"]),
            *[cell(r["contenders"].get(n), n) for n in names],
            fmt_s(r.get("c_s_per_update")), fmt_s(r["dsyr_s"]),
            f"{r['c_per_update_vs_dsyr']:.2f}" if r.get("c_per_update_vs_dsyr") else "-",
            f"{r['matmul_gflops']:.1f}",
        )
    con.print(t)
    notes = []
    for r in rows:
        cold = r.get("c_cold")
        if cold:
            notes.append(f"  {r['scenario']} lincov c from an empty cache: " + (
                f"[red]{cold['error']}[/]" if "error" in cold else
                f"generate {cold['generate']:.2f} s + compile {cold['compile']:.2f} s ({cold['source_kb']:.0f} kB of source)"))
    for r in rows:
        for name, rec in r.get("contenders", {}).items():
            if rec.get("capped"):
                notes.append(f"~ {r['scenario']} {rec['name']}: extrapolated from the first {rec['steps_run']} of "
                             f"{r['steps']} steps (by {rec.get('extrapolated_by', 'steps')})")
            if rec.get("warmup_only"):
                notes.append(f"  {r['scenario']} {rec['name']}: one run, the warm-up itself (slower than --allowance)")
            elif rec.get("repeats", 0) and rec["repeats"] < report["options"]["repeat"]:
                notes.append(f"  {r['scenario']} {rec['name']}: median of {rec['repeats']} run(s) (--allowance)")
            if "skipped" in rec:
                notes.append(f"  {r['scenario']} {rec['name']} skipped: {rec['skipped']}")
            if "error" in rec:
                notes.append(f"[red]  {r['scenario']} {rec['name']} failed: {rec['error'][:200]}[/]")
            chk = rec.get("check") or {}
            if chk.get("ok") is False:
                notes.append(f"[bold red]  {r['scenario']} {rec['name']} MISMATCH: max rel difference {chk.get('rel')} "
                             f"at t = {chk.get('time')} s (tolerance {chk['rtol']:g}) {chk.get('why', '')}[/]")
        for note in r.get("notes", []):
            if note not in notes:
                notes.append("  " + note)
    for note in dict.fromkeys(notes):
        con.print(note)
    scale = report["scaling"]
    if scale:
        s = Table(title="B3 scaling: seconds per step against n")
        s.add_column("n", justify="right")
        ns = sorted({n for v in scale.values() for n in v["n"]})
        for name in scale:
            s.add_column(CONTENDERS[name], justify="right")
        for n in ns:
            s.add_row(str(n), *[fmt_s(dict(zip(v["n"], v["s_per_step"])).get(n)) for v in scale.values()])
        s.add_row("exponent", *[("-" if v["exponent"] is None else f"{v['exponent']:.2f}") for v in scale.values()])
        con.print(s)
    mem = report.get("memory") or {}
    for backend, m in mem.get("runs", {}).items():
        if "error" in m:
            con.print(f"peak RSS B3 n={mem['n']} lincov {backend}: [red]{m['error']}[/]")
        else:
            if backend == "numpy":
                con.print(f"peak RSS B3 n={mem['n']} lincov numpy: {m['self_mb']:.0f} MB "
                          f"(the Python process; {m['formulated_mb']:.0f} MB after load + formulate)")
            elif "children_mb" in m:
                con.print(f"peak RSS B3 n={mem['n']} lincov {backend}: generated program {m['children_mb']:.0f} MB "
                          f"(an upper bound: run from a lean Python parent; lincov's load + formulate "
                          f"took {m['formulated_mb']:.0f} MB in its own process)")
    bl = report.get("blocked")
    if bl:
        b = Table(title="blocked against sequential updates (random PSD E, sparse b; every form)")
        for col in ("n", "max rel difference", "numpy sequential s/update", "numpy blocked s/update", "speed-up"):
            b.add_column(col, justify="right")
        seq, blk = bl["s_per_update"]["numpy sequential"], bl["s_per_update"]["numpy blocked"]
        for i, n in enumerate(bl["n"]):
            b.add_row(str(n), f"{bl['max_rel']:.1e}" if i == 0 else "", f"{seq[i]:.2e}", f"{blk[i]:.2e}",
                      f"{seq[i] / blk[i]:.1f}x")
        con.print(b)
    tt = Table(title="targets (BENCHMARKS.md; goals, not tests)")
    for col in ("target", "measured", ""):
        tt.add_column(col)
    for what, ok, val in report["targets"]:
        tt.add_row(what, val, "[dim]n/a[/]" if ok is None else ("[green]met[/]" if ok else "[red]missed[/]"))
    con.print(tt)


def main(argv=None) -> int:
    args = parse_args(argv)
    started = time.perf_counter()
    rows = [bench_scenario(sid, SCENARIOS[sid], args) for sid in args.scenarios]
    scale = scaling(rows, args.names)
    memory = {}
    b3 = [r for r in rows if r["scenario"].startswith("B3") and "n" in r]
    if b3 and not args.no_memory:
        big = max(b3, key=lambda r: r["n"])
        memory = {"n": big["n"], "mission": big["mission"], "runs": {}}
        for name in args.names:
            if name in ("lincov-numpy", "lincov-c") and row_ran(big, name):
                say(f"[memory] {CONTENDERS[name]} on {big['scenario']}")
                backend = name.split("-", 1)[1]
                memory["runs"][backend] = peak_rss(HERE.parent / big["mission"], backend, QUICK_STEPS if args.quick else 0)
    report = {
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version(),
                    "numpy": np.__version__},
        "options": {"quick": args.quick, "repeat": args.repeat, "cap_steps": args.cap_steps, "budget": args.budget,
                    "allowance": args.allowance},
        "contenders": args.names,
        "scenarios": rows,
        "scaling": scale,
        "memory": memory,
    }
    say("[blocked] blocked against sequential updates")
    report["blocked"] = blocked_agreement(ns=(100, 200) if args.quick else (100, 200, 400, 800, 1600))
    report["targets"] = targets(rows, scale, memory)
    report["wall_s"] = time.perf_counter() - started
    out = Path(args.results)
    out.mkdir(parents=True, exist_ok=True)
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H%M%SZ")
    path = out / f"{stamp}.json"
    path.write_text(json.dumps(report, indent=1, default=_json_default))  # first: a printing bug loses nothing
    plot = plot_per_update(rows, report["blocked"], out / f"{stamp}-per-update.png")
    print_tables(report)
    if plot is not None:
        say(f"wrote {plot}")
    say(f"wrote {path} ({report['wall_s']:.0f} s)")
    bad = [rec for r in rows for k, rec in r.get("contenders", {}).items()
           if k != "filterpy" and (rec.get("check") or {}).get("ok") is False]
    if report["blocked"]["max_rel"] > EXACT_RTOL:
        say(f"[bold red]blocked updates differ from sequential by {report['blocked']['max_rel']:.2e} (> {EXACT_RTOL:g})[/]")
        return 1
    return 1 if bad else 0


def row_ran(row, name) -> bool:
    return "seconds" in row.get("contenders", {}).get(name, {})


def _json_default(x):
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating,)):
        return float(x)
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(type(x).__name__)


if __name__ == "__main__":
    sys.exit(main())
