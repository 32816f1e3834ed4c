"""Runs started from the studio: a thread per run, its progress, cancel, and
what the page asks of its Result (series of output expressions, the
measurement timeline, covariance views, the workspace picture, downloads).

A run is the mission file as saved, loaded and formulated exactly as ``lincov
run`` does, then run with ``lincov.run`` on the chosen backend; cancel makes
the progress callback raise, which stops the numpy engine and kills a
generated program (codegen.build.run_program).
"""
from __future__ import annotations

import csv
import io
import itertools
import math
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lincov.spec.diagnostics import SpecError


KEEP = 4  # runs whose results stay in memory


class Cancelled(Exception):
    """The user cancelled the run."""


@dataclass
class Run:
    id: str
    backend: str
    state: str = "starting"  # starting, running, done, failed, cancelled
    fraction: float = 0.0
    message: str = ""
    result: object = None
    problem: object = None
    mission: object = None
    started: float = field(default_factory=time.time)
    cancel: threading.Event = field(default_factory=threading.Event)
    files: dict = field(default_factory=dict)
    budget: "BudgetJob | None" = None

    def summary(self) -> dict:
        out = {"id": self.id, "backend": self.backend, "state": self.state, "fraction": self.fraction,
               "message": self.message}
        if self.result is not None:
            r = self.result
            out.update(states=list(r.states), t0=float(r.time[0]) if r.time.size else 0.0,
                       t1=float(r.time[-1]) if r.time.size else 0.0,
                       covariance_times=[float(t) for t in getattr(r, "covariance_times", [])],
                       platforms=self.platforms(), outputs=self.outputs())
        return out

    def platforms(self) -> list[dict]:
        if self.mission is None:
            return []
        return [{"name": n, "kind": p.type} for n, p in self.mission.platforms.items()]

    def outputs(self) -> list[dict]:
        """The mission's plot outputs, offered as ready-made curves."""
        out = []
        for o in getattr(self.mission, "outputs", ()):
            if type(o).__name__ == "PlotDef" or hasattr(o, "y") and hasattr(o, "x"):
                ys = o.y if isinstance(o.y, (list, tuple)) else [o.y]
                out.append({"title": getattr(o, "title", "") or "", "x": getattr(o.x, "text", "t") if o.x else "t",
                            "y": [getattr(y, "text", str(y)) for y in ys],
                            "x_label": getattr(o, "x_label", "") or "", "y_label": getattr(o, "y_label", "") or ""})
        return out


@dataclass
class BudgetJob:
    """The error budget of a run's Problem (analysis.budget), computed on request."""

    state: str = "running"  # running, done, failed
    fraction: float = 0.0
    message: str = ""
    header: list = field(default_factory=list)
    rows: list = field(default_factory=list)

    def summary(self) -> dict:
        return {"state": self.state, "fraction": self.fraction, "message": self.message,
                "header": self.header, "rows": self.rows}


class Runs:
    """The runs of one studio session (kept in memory; their files in a temporary directory)."""

    def __init__(self, workspace):
        self.workspace = workspace
        self.runs: dict[str, Run] = {}
        self._ids = itertools.count(1)
        self._lock = threading.Lock()
        self._tmp = tempfile.TemporaryDirectory(prefix="lincov-studio-")
        self.files = Path(self._tmp.name)

    def start(self, backend: str) -> Run:
        with self._lock:
            run = Run(id=str(next(self._ids)), backend=backend)
            self.runs[run.id] = run
            for old in list(self.runs)[:-KEEP]:  # a long session keeps the last few runs' results only
                del self.runs[old]
        threading.Thread(target=self._work, args=(run,), daemon=True, name=f"lincov-run-{run.id}").start()
        return run

    def get(self, ident: str) -> Run | None:
        return self.runs.get(ident)

    def _work(self, run: Run) -> None:
        import lincov
        from lincov.analysis.checks import check_outputs

        ws = self.workspace
        try:
            mission = lincov.load(ws.path, allow_roots=ws.allow_roots)
            problems = check_outputs(mission)
            if problems:
                raise SpecError(problems)
            problem = lincov.formulate(mission)
            run.mission, run.problem = mission, problem
            run.state = "running"

            def progress(f: float) -> None:
                run.fraction = max(run.fraction, min(1.0, float(f)))
                if run.cancel.is_set():
                    raise Cancelled()

            run.result = lincov.run(problem, backend=run.backend, progress=progress)
            run.fraction = 1.0
            run.state = "done"
        except Cancelled:
            run.state, run.message = "cancelled", "cancelled"
        except SpecError as exc:
            run.state = "failed"
            run.message = "\n".join(str(d) for d in exc.diagnostics)
        except Exception as exc:  # a numerical failure, a backend that cannot build: shown, never a crash
            run.state = "failed"
            run.message = f"{type(exc).__name__}: {' '.join(str(exc).split())[:400]}"
            result = getattr(exc, "result", None)
            if result is not None:
                run.result = result

    def start_budget(self, run: Run) -> BudgetJob:
        with self._lock:
            if run.budget is None or run.budget.state == "failed":
                run.budget = BudgetJob()
                threading.Thread(target=self._budget, args=(run, run.budget), daemon=True,
                                 name=f"lincov-budget-{run.id}").start()
            return run.budget

    def _budget(self, run: Run, job: BudgetJob) -> None:
        from lincov.analysis.budget import budget, default_paths, share_table

        def progress(f: float) -> None:
            job.fraction = max(job.fraction, min(1.0, float(f)))

        try:
            b = budget(run.problem, progress=progress)
            job.header, job.rows = share_table(b, default_paths(b), top=12)
            job.fraction, job.state = 1.0, "done"
        except Exception as exc:  # shown in the page, never a crash of the server
            job.state = "failed"
            job.message = f"{type(exc).__name__}: {' '.join(str(exc).split())[:400]}"

    # ------------------------------------------------------------ results
    def series(self, run: Run, ys: list[str], x: str = "t", frame: str | None = None) -> dict:
        from lincov.analysis.expressions import evaluate
        from lincov.analysis.plots import component_names
        from lincov.analysis.expressions import build

        r = run.result
        source = run.problem
        xs = np.asarray(evaluate(x or "t", r, source, frame), dtype=float)
        if xs.ndim != 1:
            raise ValueError(f"x must be a scalar expression (got shape {xs.shape[1:]})")
        curves = []
        for y in ys:
            v = np.asarray(evaluate(y, r, source, frame), dtype=float)
            if v.ndim == 1:
                curves.append({"label": y, "y": _finite(v)})
            elif v.ndim == 2:
                _text, tree, _value, _scope = build(y, r, source, frame)
                names = component_names(tree, frame)
                for i in range(v.shape[1]):
                    label = f"{names[i] if i < len(names) else i}: {y}"
                    curves.append({"label": label, "y": _finite(v[:, i])})
            else:
                raise ValueError(f"'{y}' is a matrix; plot one of its entries")
        return {"x": _finite(xs), "x_label": x or "t", "curves": curves}

    def timeline(self, run: Run) -> dict:
        m = run.result.measurements
        pairs = sorted({(str(s), str(t)) for s, t in zip(m.sensor, m.target)})
        rows = []
        for s, t in pairs:
            sel = (m.sensor == s) & (m.target == t) if t else (m.sensor == s)
            times = np.asarray(m.time[sel], dtype=float)
            taken = np.asarray(m.taken[sel], dtype=bool)
            rows.append({"sensor": s, "target": t, "spans": _spans(times, taken)})
        return {"t0": float(run.result.time[0]), "t1": float(run.result.time[-1]), "rows": rows}

    def scene(self, run: Run, at: float) -> dict:
        """Nominal trajectories (inertial x, y) of bodies and platforms, and
        the measurement links at the measurement time nearest ``at``."""
        r = run.result
        names = list(r.objects)
        step = max(1, r.time.size // 400)
        paths = {}
        for n in names:
            try:
                xyz = np.asarray(r.nominal(f"{n}.r"), dtype=float)
            except (KeyError, ValueError):
                continue
            paths[n] = {"xy": _finite(xyz[::step, :2]), "at": _finite(_at(r.time, xyz, at)[:2])}
        m = r.measurements
        links = []
        if m.time.size:
            k = int(np.argmin(np.abs(np.asarray(m.time, dtype=float) - at)))
            tk = float(m.time[k])
            sel = np.flatnonzero(np.asarray(m.time, dtype=float) == tk)
            for i in sel:
                links.append({"sensor": str(m.sensor[i]), "host": str(m.sensor[i]).split(".")[0],
                              "target": str(m.target[i]) if m.target[i] else "", "taken": bool(m.taken[i])})
            tlink = tk
        else:
            tlink = at
        mission = run.mission
        kinds = {n: "body" for n in getattr(mission, "bodies", {})}
        kinds.update({n: p.type for n, p in getattr(mission, "platforms", {}).items()})
        return {"t": at, "link_time": tlink, "paths": paths, "links": links, "kinds": kinds,
                "bodies": {b.name: {"radius": b.radius} for b in getattr(run.mission, "bodies", {}).values()}}

    def covariance(self, run: Run, at: float, rows: str | None = None, frame: str | None = None) -> dict:
        r = run.result
        if rows and frame:  # a block in a frame (ric(atlantis), enu(beacon_1), a mission frame)
            C = np.asarray(r.covariance_block(rows, rows, at, frame, frame), dtype=float)
            states = [f"{rows}[{i}] in {frame}" for i in range(C.shape[0])]
            sd = np.sqrt(np.clip(np.diag(C), 0, None))
            with np.errstate(invalid="ignore", divide="ignore"):
                corr = C / np.outer(sd, sd)
            return {"at": at, "states": states, "sigma": _finite(sd), "correlation": _finite(corr)}
        C = np.asarray(r.covariance(at=at), dtype=float)
        states = list(r.states)
        if rows:
            idx = [i for i, s in enumerate(states) if s == rows or s.startswith(rows + "[") or s.startswith(rows + ".")]
        else:
            idx = list(range(len(states)))
        C = C[np.ix_(idx, idx)]
        sd = np.sqrt(np.clip(np.diag(C), 0, None))
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = C / np.outer(sd, sd)
        return {"at": at, "states": [states[i] for i in idx], "sigma": _finite(sd), "correlation": _finite(corr)}

    def download(self, run: Run, kind: str) -> Path:
        out = self.files / run.id
        out.mkdir(parents=True, exist_ok=True)
        r = run.result
        if kind == "nc":
            return Path(r.to_netcdf(out / "results.nc"))
        if kind == "csv":
            buf = io.StringIO()
            w = csv.writer(buf)
            w.writerow(["t"] + [f"sigma({s})" for s in r.states])
            for k, t in enumerate(r.time):
                w.writerow([repr(float(t))] + [repr(math.sqrt(max(float(v), 0.0))) for v in r.variance[k]])
            path = out / "sigma.csv"
            path.write_text(buf.getvalue(), encoding="utf-8")
            return path
        if kind == "report":
            from lincov.analysis.report import report

            return Path(report(run.problem, out / "report.html", mission=run.mission, result=r))
        raise KeyError(kind)


def _finite(a) -> list:
    """A numpy array as JSON lists, NaN and infinities as None."""
    arr = np.asarray(a, dtype=float)
    return np.where(np.isfinite(arr), arr, np.nan).tolist() if arr.ndim == 0 else \
        [(_finite(x) if np.ndim(x) else (float(x) if math.isfinite(float(x)) else None)) for x in arr]


def _at(times, values, at: float):
    k = int(np.clip(np.searchsorted(times, at), 0, len(times) - 1))
    return values[k]


def _spans(times: np.ndarray, taken: np.ndarray) -> list:
    """[[from, to, taken], ...]: runs of equal ``taken`` in a sensor's measurement times."""
    if times.size == 0:
        return []
    out = []
    start = 0
    for i in range(1, times.size + 1):
        if i == times.size or taken[i] != taken[start]:
            out.append([float(times[start]), float(times[i - 1]), bool(taken[start])])
            start = i
    return out
