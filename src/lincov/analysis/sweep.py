"""A sweep's summary: parameters and metrics of every case, as a dataset, a CSV table and plots (issue 15).

A *metric* is an output expression (analysis/expressions.py) over a case's
Result.  Its value is the expression at the final output time (one column
per component of a vector), unless the whole expression is one reduction
over the run: ``max(EXPR)``, ``min(EXPR)``, ``mean(EXPR)``, ``rms(EXPR)``
(over every output time and every component), or ``final(EXPR)`` (the last
time, as without it).  ``max(a, b)`` with two arguments stays the
element-wise maximum of the expression language.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from lincov.analysis.expressions import OutputError, evaluate

REDUCTIONS = ("max", "min", "mean", "rms", "final")


def _outer(text: str) -> tuple[str | None, str]:
    """(reduction, inner text) when ``text`` is one reduction call with one argument."""
    s = text.strip()
    for r in REDUCTIONS:
        if s.startswith(r) and s[len(r):].lstrip().startswith("(") and s.endswith(")"):
            inner = s[len(r):].lstrip()[1:-1]
            depth = 0
            for k, ch in enumerate(inner):
                depth += ch in "([{"
                depth -= ch in ")]}"
                if depth < 0 or (depth == 0 and ch == ","):
                    return None, s  # max(a, b), or max(a)+(b): not one reduction
            return r, inner
    return None, s


def metric(text: str, result, source=None) -> list[tuple[str, float]]:
    """``[(column name, value)]`` of a metric on one Result (one column, or
    three for a vector at the final time)."""
    reduction, inner = _outer(text)
    values = np.asarray(evaluate(inner, result, source), dtype=float)
    if values.ndim > 2:
        raise OutputError("a metric is a scalar or a 3-vector (got a matrix)", text)
    if reduction in (None, "final"):
        last = values[-1]
        if np.ndim(last) == 0:
            return [(text, float(last))]
        return [(f"{text}[{k}]", float(x)) for k, x in enumerate(last)]
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return [(text, math.nan)]
    fn = {"max": np.max, "min": np.min, "mean": np.mean,
          "rms": lambda a: math.sqrt(float(np.mean(a ** 2)))}[reduction]
    return [(text, float(fn(finite)))]


def check_syntax(metrics: list[str]) -> list[str]:
    """Metrics that do not parse (before any case runs); names are checked on the results."""
    from lincov.analysis.expressions import _text_and_tree

    out = []
    for m in metrics:
        try:
            _text_and_tree(_outer(m)[1])
        except OutputError as exc:
            out.append(f"--metric {m!r}: {exc}")
    return out


def summary(parameters, outcomes, metrics: list[str]):
    """The summary dataset: one row per case (``case`` dimension), each
    parameter as written and in SI (``PATH``, ``PATH (SI)``), the status and
    every metric column (``metric_K``, its expression in ``long_name``)."""
    import xarray as xr

    from lincov.results import open_results
    from lincov.studies.sweep import si_value

    ids = [o.case.id for o in outcomes]
    data: dict = {}
    for p in parameters:
        written = [dict(o.case.values)[p.path] for o in outcomes]
        data[p.path] = (("case",), np.asarray(written, dtype=object))
        data[f"{p.path} (SI)"] = (("case",), np.asarray([si_value(v) for v in written], dtype=float))
    data["status"] = (("case",), np.asarray([o.status for o in outcomes], dtype=object))
    columns: dict[str, list[float]] = {}
    problems: list[str] = []
    bad: set[str] = set()
    for row, o in enumerate(outcomes):
        if not o.ok:
            continue
        result = open_results(o.path)
        for m in metrics:
            if m in bad:
                continue
            try:
                pairs = metric(m, result)
            except OutputError as exc:  # reported once (from the first case), not once per case
                problems.append(f"--metric {m!r}: {exc} (case {o.case.id})")
                bad.add(m)
                continue
            for name, value in pairs:
                columns.setdefault(name, [math.nan] * len(outcomes))[row] = value
    attrs_of = {}
    for k, (name, vals) in enumerate(columns.items()):
        data[f"metric_{k}"] = (("case",), np.asarray(vals, dtype=float))
        attrs_of[f"metric_{k}"] = name
    ds = xr.Dataset(data, coords={"case": np.asarray(ids, dtype=object)})
    for var, name in attrs_of.items():
        ds[var].attrs["long_name"] = name
    for p in parameters:
        ds[p.path].attrs["long_name"] = f"{p.path} (as written)"
    ds.attrs["parameters"] = "\n".join(p.path for p in parameters)
    ds.attrs["metrics"] = "\n".join(metrics)
    return ds, problems


def metric_columns(ds) -> list[tuple[str, str]]:
    """``[(variable, expression)]`` of the metric columns of a summary."""
    return [(v, ds[v].attrs.get("long_name", v)) for v in ds.data_vars if str(v).startswith("metric_")]


def write_summary(ds, out_dir) -> list[Path]:
    """``summary.nc`` and ``summary.csv`` (headers: the paths and the metric expressions)."""
    from lincov.results.atomic import atomic_path

    out_dir = Path(out_dir)
    nc = out_dir / "summary.nc"
    with atomic_path(nc) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
    path = out_dir / "summary.csv"
    params = [p for p in ds.attrs.get("parameters", "").split("\n") if p]
    metrics = metric_columns(ds)
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(["case", *params, *(f"{p} (SI)" for p in params), "status", *(name for _, name in metrics)])
            for k, case in enumerate(ds["case"].values):
                w.writerow([case, *(ds[p].values[k] for p in params),
                            *(_num(ds[f"{p} (SI)"].values[k]) for p in params), ds["status"].values[k],
                            *(_num(ds[v].values[k]) for v, _ in metrics)])
    return [nc, path]


def _num(x) -> str:
    x = float(x)
    return "" if math.isnan(x) else repr(x)


def plots(ds, out_dir, mode: str = "grid") -> list[Path]:
    """One figure per metric: against the parameter (one curve per value of
    the others, at most 8), or a heat map for a 2-parameter grid."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from lincov.analysis.plots import plain_text, save_figure

    params = [p for p in ds.attrs.get("parameters", "").split("\n") if p]
    out = []
    for k, (var, name) in enumerate(metric_columns(ds)):
        y = ds[var].values.astype(float)
        fig = Figure(figsize=(8.0, 5.0), layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.subplots()
        if mode == "grid" and len(params) == 2:
            _heat_map(fig, ax, ds, params, y, name)
        else:
            _against(ax, ds, params, y, name, mode)
        ax.set_title(_fit(plain_text(name), 70), fontsize="medium")
        out.append(save_figure(fig, Path(out_dir) / f"metric_{k}.png", dpi=110))
    return out


def _fit(text: str, n: int) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _axis_values(ds, p):
    si = ds[f"{p} (SI)"].values.astype(float)
    written = [str(v) for v in ds[p].values]
    return si, written


def _against(ax, ds, params, y, name, mode) -> None:
    from lincov.analysis.plots import plain_text

    p = params[0]
    si, written = _axis_values(ds, p)
    numeric = bool(np.all(np.isfinite(si)))
    x = si if numeric else np.unique(written, return_inverse=True)[1].astype(float)
    groups: dict[tuple, list[int]] = {}
    for k in range(len(y)):
        key = tuple(str(ds[q].values[k]) for q in params[1:]) if mode == "grid" else ()
        groups.setdefault(key, []).append(k)
    for n, (key, rows) in enumerate(groups.items()):
        if n >= 8:
            break
        rows = sorted(rows, key=lambda r: x[r])
        label = ", ".join(f"{q}={v}" for q, v in zip(params[1:], key)) or plain_text(name)
        ax.plot(x[rows], y[rows], marker="o", linewidth=1.2, label=plain_text(_fit(label, 60)))
    if numeric and np.all(si > 0) and si.max() / si.min() > 100:
        ax.set_xscale("log")
    fy = y[np.isfinite(y)]
    if fy.size and np.all(fy > 0) and fy.max() / fy.min() > 100:
        ax.set_yscale("log")
    if not numeric:
        ax.set_xticks(np.unique(x), np.unique(written))
    unit = _unit_of(written)
    ax.set_xlabel(plain_text(p) + (f" ({unit}, as SI)" if numeric and unit else ""))
    ax.set_ylabel(plain_text(_fit(name, 50)))
    ax.grid(True, alpha=0.4)
    if len(groups) > 1:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)


def _unit_of(written: list[str]) -> str:
    from lincov.studies.sweep import _number_unit

    units = {(_number_unit(w) or (0, ""))[1] for w in written}
    if len(units) != 1:
        return ""
    u = units.pop()
    if not u:
        return ""
    try:
        from lincov.spec.quantities import UREG

        return f"{UREG.Quantity(1, u.replace('^', '**')).to_base_units().units:~}".replace(" ", "")
    except Exception:  # a unit pint does not name: no unit on the axis
        return ""


def _heat_map(fig, ax, ds, params, y, name) -> None:
    from lincov.analysis.plots import plain_text

    p, q = params
    pv = list(dict.fromkeys(str(v) for v in ds[p].values))
    qv = list(dict.fromkeys(str(v) for v in ds[q].values))
    grid = np.full((len(pv), len(qv)), np.nan)
    for k in range(len(y)):
        grid[pv.index(str(ds[p].values[k])), qv.index(str(ds[q].values[k]))] = y[k]
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
    ax.set_yticks(range(len(pv)), pv)
    ax.set_xticks(range(len(qv)), qv, rotation=30 if len(qv) > 6 else 0)
    ax.set_ylabel(plain_text(p))
    ax.set_xlabel(plain_text(q))
    bar = fig.colorbar(im, ax=ax)
    bar.set_label(plain_text(_fit(name, 50)))
    if grid.size <= 64:
        finite = grid[np.isfinite(grid)]
        mid = (finite.min() + finite.max()) / 2 if finite.size else 0
        for i in range(len(pv)):
            for j in range(len(qv)):
                if np.isfinite(grid[i, j]):
                    ax.text(j, i, f"{grid[i, j]:.3g}", ha="center", va="center", fontsize="x-small",
                            color="black" if grid[i, j] > mid else "white")
