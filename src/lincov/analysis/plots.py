"""The ``plot`` output form (thesis 2.2.4, 4.1.3; LANGUAGE.md section 10).

x and y are output expressions evaluated at the output times.  Thesis
4.1.3: a vector against a scalar gives one graph per component, two vectors
pair their components (x[k] against y[k]).  Every figure has a title, axis
labels with units (from :mod:`lincov.analysis.units` unless given) and a
legend; it is drawn with matplotlib's Agg canvas (no display) and written as
PNG, or SVG when the file name ends in ``.svg``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from lincov import expr as X
from lincov.analysis.expressions import OutputError, _text_and_tree, evaluate, facts_for
from lincov.analysis.units import label, units_of
from lincov.results.atomic import atomic_path, inside
from lincov.results.frames import FrameError, parse_frame

#: axis names of a vector in each kind of frame
COMPONENTS = {
    "ric": ("radial", "in-track", "cross-track"),
    "enu": ("east", "north", "up"),
}
XYZ = ("x", "y", "z")
FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}


@dataclass(frozen=True)
class PlotRequest:
    """An ad-hoc plot (``lincov plot``): the fields of a mission's ``plot``."""

    y: str
    x: str = "t"
    file: str = "plot.png"
    title: str | None = None
    x_label: str | None = None
    y_label: str | None = None


def component_names(tree, default_frame=None) -> tuple[str, str, str]:
    """Axis names of a vector expression: those of the first frame named by a
    ``sigma``/``var`` call in it (radial/in-track/cross-track for RIC,
    east/north/up for ENU, x/y/z otherwise)."""
    frame = None
    for node in tree.walk():
        if isinstance(node, X.Call) and node.func in ("sigma", "var"):
            kw = dict(node.kwargs)
            frame = kw.get("frame", default_frame)
            if frame is not None:
                break
    if frame is None:
        return XYZ
    try:
        kind, _ = parse_frame(frame)
    except FrameError:
        return XYZ
    return COMPONENTS.get(kind, XYZ)


def _axis_label(given: str | None, text: str, tree, result, facts) -> str:
    if given:
        return given
    u = label(units_of(tree, result, facts.constant_units))
    return f"{text} ({u})" if u else text


def plot(plotdef, result, out_dir=None, source=None, default_frame=None) -> Figure:
    """Draw one plot of a Result (and write it under ``out_dir`` when given).

    ``plotdef`` is a mission :class:`~lincov.spec.mission.PlotDef` or a
    :class:`PlotRequest`; ``source`` a Problem, Mission or MissionFacts (default:
    the facts kept in the Result).  Returns the matplotlib Figure; its
    ``lincov_path`` attribute is the file written (or None)."""
    facts = facts_for(result, source)
    x_expr = getattr(plotdef, "x", None) or "t"
    x_text, x_tree = _text_and_tree(x_expr)
    y_text, y_tree = _text_and_tree(plotdef.y)
    src = source if hasattr(source, "P0") else facts  # a Problem also gives F and Q
    xs = evaluate(x_expr, result, src, default_frame)
    ys = evaluate(plotdef.y, result, src, default_frame)
    for name, values, text in (("x", xs, x_text), ("y", ys, y_text)):
        if values.ndim > 2:
            raise OutputError(f"a plot's {name} is a scalar or a 3-vector (got a "
                              f"{'x'.join(map(str, values.shape[1:]))} matrix)", text)
    y_vec, x_vec = ys.ndim == 2, xs.ndim == 2
    panels = 3 if (x_vec or y_vec) else 1
    y_names = component_names(y_tree, default_frame)
    x_names = component_names(x_tree, default_frame)
    x_label = _axis_label(getattr(plotdef, "x_label", None), x_text, x_tree, result, facts)
    y_given = getattr(plotdef, "y_label", None)
    y_label = _axis_label(y_given, y_text, y_tree, result, facts)
    y_units = label(units_of(y_tree, result, facts.constant_units))
    over_time = {n for n, _ in X.names_in(x_tree)} <= {"t"}
    title = getattr(plotdef, "title", None) or (y_text if over_time else f"{y_text} against {x_text}")
    if default_frame is not None and not getattr(plotdef, "title", None):
        title += f", in {default_frame}"

    fig = Figure(figsize=(8.0, 2.4 * panels + 1.0 if panels > 1 else 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(panels, 1, sharex=not x_vec, squeeze=False)[:, 0]
    for k, ax in enumerate(axes):
        xk = xs[:, k] if x_vec else xs
        yk = ys[:, k] if y_vec else ys
        if y_vec and x_vec:
            legend = f"{y_text} [{y_names[k]}] against {x_text} [{x_names[k]}]"
        elif y_vec:
            legend = f"{y_text} [{y_names[k]}]"
        else:
            legend = y_text
        style = {"marker": ".", "markersize": 3} if np.any(np.isnan(yk)) else {}
        ax.plot(xk, yk, label=legend, linewidth=1.2, **style)
        if y_vec:
            # a component per panel: its axis name, and the units (the expression is in the legend)
            ax.set_ylabel(f"{y_names[k]}: {y_given}" if y_given else
                          (f"{y_names[k]} ({y_units})" if y_units else y_names[k]))
        else:
            ax.set_ylabel(y_label if y_given or len(y_text) <= 40 else (f"({y_units})" if y_units else ""))
        ax.grid(True, alpha=0.4)
        ax.legend(loc="best", fontsize="small")
        if x_vec:
            x_given = getattr(plotdef, "x_label", None)
            x_units = label(units_of(x_tree, result, facts.constant_units))
            ax.set_xlabel(f"{x_names[k]}: {x_given}" if x_given else
                          f"{x_text} {x_names[k]}" + (f" ({x_units})" if x_units else ""))
    if not x_vec:
        axes[-1].set_xlabel(x_label)
    axes[0].set_title(title)
    fig.lincov_path = None
    if out_dir is not None:
        path = plot_path(plotdef, out_dir)
        fig.lincov_path = save_figure(fig, path, dpi=110)
    return fig


def save_figure(fig, path, **options) -> Path:
    """``fig.savefig(path)`` atomically (a killed run leaves no truncated image)."""
    path = Path(path)
    options.setdefault("format", FORMATS.get(path.suffix.lower(), "png"))
    with atomic_path(path) as tmp:
        fig.savefig(tmp, **options)
    return path


def plain_text(text: str) -> str:
    """User text (a mission name) shown literally in a figure: ``$`` would
    start matplotlib's mathtext, and an unbalanced one fails the drawing."""
    return str(text).replace("$", r"\$")


def plot_path(plotdef, out_dir, default: str = "plot.png") -> Path:
    """Where a plot goes: its ``file`` under ``out_dir`` (PNG when the name has
    no known image suffix)."""
    name = getattr(plotdef, "file", None) or default
    path = inside(out_dir, name)
    if path.suffix.lower() not in FORMATS:
        path = path.with_name(path.name + ".png")
    return path
