"""Every output form of a run (LANGUAGE.md section 10), as ``lincov run`` writes them.

``write_outputs(problem, result, out_dir)`` draws each ``plot``, writes each
``covariance`` table (``.txt``) and each ``browse`` matrix (``.csv``) into
``out_dir``.  A mission without ``outputs`` gets :func:`default_outputs`:
3-sigma position and velocity errors of every platform, in RIC for orbiters
(thesis 2.2.4: show the results the way the engineer thinks of them).

Many plots are drawn by several processes at once (:func:`plot_workers`):
drawing a figure is matplotlib's layout and rasterization, about 0.3 s each
and single-threaded, so the 40 default plots of a 20-satellite constellation
took 12 s of a 14 s ``lincov run``.  The files are the same, byte for byte.
"""
from __future__ import annotations

import os
import re
import sys
import threading
from pathlib import Path

import numpy as np

from lincov import expr as X
from lincov.analysis.expressions import OutputError, evaluate, facts_for  # noqa: F401  (evaluate: re-exported)
from lincov.analysis.plots import plot, plot_path
from lincov.analysis.views import browse, covariance_view
from lincov.results.atomic import OutsidePath, inside, write_text
from lincov.results.facts import CONTEXT_ATTR, MissionFacts
from lincov.spec.mission import BrowseView, CovarianceView, Expr, PlotDef, Span

DEFAULT_SPAN = Span("<default outputs>", 0, 0)


def _expr(text: str) -> Expr:
    return Expr(text, DEFAULT_SPAN, X.parse(text))


def default_outputs(problem) -> tuple[PlotDef, ...]:
    """3-sigma position and velocity per platform (RIC for orbiters), over minutes."""
    facts = MissionFacts.of(problem)
    paths = {g.path for g in problem.groups}
    owners = list(dict.fromkeys(g.owner for g in problem.groups if g.term in ("r", "v")))
    out = []
    for p in owners:
        kind = facts.platforms[p].type if p in facts.platforms else None
        frame = f"ric({p})" if kind == "orbiter" else None
        where = ", RIC" if frame else ", inertial"
        for q, what, unit in (("r", "position", "m"), ("v", "velocity", "m/s")):
            if f"{p}.{q}" not in paths:
                continue
            y = f"3 * sigma({p}.{q}, frame={frame})" if frame else f"3 * sigma({p}.{q})"
            out.append(PlotDef(x=_expr("t / 60"), y=_expr(y), file=f"{p}_{what}.png",
                               title=f"{p} {what} error, 3-sigma{where}", x_label="time (min)",
                               y_label=f"3-sigma ({unit})", span=DEFAULT_SPAN))
    return tuple(out)


def keep_measurement_units(result, mission) -> None:
    """Record each sensor's measurement units in the Result (axis labels of ``residual_sigma``)."""
    import json

    from lincov.analysis.units import MEASUREMENT_UNITS_ATTR, measurement_units

    result.dataset.attrs[MEASUREMENT_UNITS_ATTR] = json.dumps(measurement_units(mission), sort_keys=True)


def outputs_of(problem) -> tuple:
    return tuple(problem.outputs) if getattr(problem, "outputs", ()) else default_outputs(problem)


def covariance_tables(problem, result) -> list[str]:
    """The text of every ``covariance`` output (``lincov run`` prints them)."""
    return [covariance_view(o, result, _source(problem, result)) for o in outputs_of(problem)
            if isinstance(o, CovarianceView)]


def _source(problem, result):
    return problem if CONTEXT_ATTR not in result.dataset.attrs else None


def write_outputs(problem, result, out_dir, mission=None, workers: int | None = None) -> list[Path]:
    """Write every output form of ``problem`` (its mission's ``outputs``, or the
    defaults) for ``result`` into ``out_dir``; returns the files written.
    An output that cannot be drawn does not stop the others: they are all
    written, then :class:`OutputsError` lists the failures.  ``workers``: the
    processes that draw the plots (default :func:`plot_workers`).

    Also keeps the mission facts (constants included) in the Result, so a
    results file saved afterwards serves ``lincov plot`` alone."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # the fullest facts (constants come from the mission) for this and a later save of the Result
    result.dataset.attrs[CONTEXT_ATTR] = (MissionFacts.from_mission(mission) if mission is not None
                                          else facts_for(result, problem)).to_json()
    if mission is not None:  # residual sigma axes get their sensor's units
        keep_measurement_units(result, mission)
    written: list[Path] = []
    used: set[str] = set()

    def unique(name: str) -> str:
        stem, dot, ext = name.rpartition(".")
        candidate, k = name, 2
        while candidate in used:
            candidate = f"{stem}_{k}.{ext}" if dot else f"{name}_{k}"
            k += 1
        used.add(candidate)
        return candidate

    failures: list[str] = []

    def failed(k, o, exc) -> None:
        where = f"{o.span}: " if getattr(o, "span", None) is not None and o.span.line else ""
        failures.append(f"{where}error: output {k}: {exc}")

    # the file names first, in the outputs' order (a repeated name gets _2, _3, ...)
    jobs = []
    for k, o in enumerate(outputs_of(problem), start=1):
        try:
            jobs.append((k, o, _file_name(o, unique)))
        except (OutputError, OutsidePath) as exc:
            jobs.append((k, o, exc))
    plots = [j for j in jobs if isinstance(j[1], PlotDef) and isinstance(j[2], str)]
    drawn = _draw_plots(plots, result, out_dir, problem, plot_workers(len(plots)) if workers is None else workers)
    for k, o, name in jobs:
        if not isinstance(name, str):
            failed(k, o, name)
            continue
        try:
            if isinstance(o, PlotDef):
                outcome = drawn[k]
                if isinstance(outcome, Exception):
                    raise outcome
                written.append(outcome)
            elif isinstance(o, (CovarianceView, BrowseView)):
                written.append(_write_view(o, name, result, out_dir))
        except (OutputError, OutsidePath) as exc:
            failed(k, o, exc)
    if failures:
        raise OutputsError(failures, written)
    return written


def plot_workers(plots: int) -> int:
    """How many processes draw ``plots`` plots: one per CPU this process may use, at
    most one per 2 plots and 8 in all; 1 (this process) for fewer than 4 plots, where
    processes cannot start fork-safely: not Linux; other threads running (the
    studio's server, a Dask client); a Java VM in this process (the Orekit
    validation); or this process itself a daemon (a Dask worker), which may not
    have children."""
    import multiprocessing

    if (plots < 4 or not sys.platform.startswith("linux") or threading.active_count() > 1
            or "jpype" in sys.modules or multiprocessing.current_process().daemon):
        return 1
    return max(1, min(8, len(os.sched_getaffinity(0)), plots // 2))


#: what the drawing processes read: set by _draw_plots before they start (fork), so
#: the Result and the Problem are not pickled
_TO_DRAW: dict = {}


def _drawn(job, result, out_dir: Path, problem):
    """The file a plot ``(k, output, name)`` writes, or the OutputError / OutsidePath that
    stops it; any other exception is a fault and propagates."""
    _, o, name = job
    try:
        return plot(_with_file(o, name), result, out_dir, source=problem).lincov_path
    except (OutputError, OutsidePath) as exc:
        return exc


def _draw_job(k: int):
    return k, _drawn(_TO_DRAW["jobs"][k], _TO_DRAW["result"], _TO_DRAW["out_dir"], _TO_DRAW["problem"])


def _draw_plots(plots, result, out_dir: Path, problem, workers: int) -> dict:
    """Output number -> :func:`_drawn` of each plot, drawn here or by ``workers`` forked
    processes (each writes its files atomically; a fault in one propagates here)."""
    if workers <= 1 or len(plots) < 2:
        return {job[0]: _drawn(job, result, out_dir, problem) for job in plots}
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    _TO_DRAW.update(jobs={job[0]: job for job in plots}, result=result, out_dir=out_dir, problem=problem)
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork"),
                               initializer=_leave_interrupts_to_the_command)
    try:
        drawn = dict(pool.map(_draw_job, [job[0] for job in plots]))
    except BaseException:  # Ctrl-C or a fault: no more plots; those being drawn finish (atomically)
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    finally:
        _TO_DRAW.clear()
    pool.shutdown()
    return drawn


def _leave_interrupts_to_the_command() -> None:
    """A drawing process ignores Ctrl-C: the command stops the drawing and says so once."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


class OutputsError(OutputError):
    """Some output forms could not be written (the others were): ``.failures``
    (one message each, ``FILE:LINE:COL: error: ...``) and ``.written``."""

    def __init__(self, failures: list[str], written: list[Path]):
        self.failures = list(failures)
        self.written = list(written)
        ValueError.__init__(self, "\n".join(self.failures))
        self.message, self.text, self.offset, self.hint = str(self), "", None, ""

    def __str__(self) -> str:
        return "\n".join(self.failures)


def slug(text: str, limit: int = 60) -> str:
    """A file name part from an expression or path: letters, digits, dots and
    dashes kept, every other run of characters one ``_`` (``3 * sigma(sat.r,
    frame=ric(sat))`` -> ``3_sigma_sat.r_frame_ric_sat``)."""
    out = re.sub(r"[^A-Za-z0-9.\-]+", "_", str(text)).strip("_.")
    return (out[:limit].rstrip("_.") or "output")


def default_name(o) -> str:
    """The file of an output that names none: after what it shows, not its position."""
    if isinstance(o, PlotDef):
        return f"{slug(o.y.text)}.png"
    if isinstance(o, CovarianceView):
        parts = [o.rows] + ([o.cols] if o.cols and o.cols != o.rows else [])
        parts += [f for f in (o.frame, o.cols_frame) if f]
        return "covariance_" + "_".join(slug(p, 40) for p in parts) + ".txt"
    return "browse.csv"


def _file_name(o, unique) -> str:
    if isinstance(o, PlotDef):
        return unique(plot_path(o, ".", default_name(o)).name)
    return unique(o.file or default_name(o))


def _write_view(o, name: str, result, out_dir: Path) -> Path:
    if isinstance(o, CovarianceView):
        return write_text(inside(out_dir, name), covariance_view(o, result))
    return browse(o, result, inside(out_dir, name))


def plot_series(o, result, problem=None) -> tuple[list[str], np.ndarray]:
    """(header, rows) of a plot output's time series: t, its x (unless x is t)
    and every component of y, each header the expression (and its component)
    with its units."""
    from lincov.analysis.plots import component_names
    from lincov.analysis.units import label, units_of

    facts = facts_for(result, problem)
    src = problem if problem is not None and hasattr(problem, "P0") else facts
    cols, header = [np.asarray(result.time, dtype=float)], ["t (s)"]
    for which, e in (("x", o.x), ("y", o.y)):
        text = e.text if hasattr(e, "text") else str(e)
        if which == "x" and text.strip() == "t":
            continue
        tree = e.tree if hasattr(e, "tree") else X.parse(text)
        values = np.asarray(evaluate(e, result, src), dtype=float)
        u = label(units_of(tree, result, facts.constant_units))
        unit = f" ({u})" if u else ""
        if values.ndim == 1:
            cols.append(values)
            header.append(f"{text}{unit}")
        else:
            names = component_names(tree)
            for c in range(values.shape[1]):
                cols.append(values[:, c])
                header.append(f"{text} [{names[c]}]{unit}")
    return header, np.column_stack(cols)


def write_csv(problem, result, out_dir) -> list[Path]:
    """``lincov run --csv``: one CSV per plot output, named after it (its
    plot file's name with ``.csv``): the time series of its x and y."""
    import csv
    import io

    out_dir = Path(out_dir)
    written, used = [], set()
    for o in outputs_of(problem):
        if not isinstance(o, PlotDef):
            continue
        name = Path(o.file or default_name(o)).with_suffix(".csv").name
        stem, k = name[:-4], 2
        while name in used:
            name = f"{stem}_{k}.csv"
            k += 1
        used.add(name)
        header, rows = plot_series(o, result, problem)
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(header)
        for row in rows:
            w.writerow(["" if np.isnan(v) else repr(float(v)) for v in row])
        written.append(write_text(inside(out_dir, name), buf.getvalue()))
    return written


def _with_file(o: PlotDef, name: str) -> PlotDef:
    if o.file == name:
        return o
    return PlotDef(x=o.x, y=o.y, file=name, title=o.title, x_label=o.x_label, y_label=o.y_label, span=o.span, log=o.log)
