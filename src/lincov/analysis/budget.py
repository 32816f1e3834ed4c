"""Error budgets: how much of each variance each error source causes.

``budget(path_or_problem) -> Budget``.  The gains of the full run are
frozen, and each error source is propagated alone through the same
recursion (``lincov.engine.recursion``; ODTBX's "variance sandpiles",
Maybeck 1979 section 6.8).  The sources are

* ``initial:<group>``: the initial covariance of a state group (a block of
  P0); groups correlated in P0 form one source, named ``initial:a+b``;
* ``process:<group>``: the process noise Q on a state group's rows (groups
  coupled by an off-diagonal Q entry are merged the same way);
* ``measurement:<manifestation>``: the noise alpha2 of one sensor
  manifestation's measurements.

Sources with nothing to contribute (a zero P0 block, a group without Q) are
left out.  The parts add up to the run's variance (to rounding), because
every update form of docs/SEMANTICS.md equals the Joseph form with the
run's gain w_hat, and propagation is affine in E.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from lincov.engine.recursion import propagate_sources, record
from lincov.model.problem import Problem
from lincov.analysis.plots import save_figure
from lincov.results.dataset import write_netcdf


def as_problem(path_or_problem) -> Problem:
    """The Problem of a mission file, a Mission or a Problem (formulated when
    needed); the studies of this package (budget, montecarlo) all start here."""
    if isinstance(path_or_problem, Problem):
        return path_or_problem
    import lincov

    if isinstance(path_or_problem, (str, Path)):
        return lincov.formulate(lincov.load(path_or_problem))
    return lincov.formulate(path_or_problem)


def state_groups(problem: Problem) -> list[tuple[str, np.ndarray]]:
    """(path, indices) of every state group; states outside every group are a group of their own."""
    out = [(g.path, np.arange(g.start, g.stop)) for g in problem.groups]
    covered = np.zeros(problem.n, dtype=bool)
    for _, idx in out:
        covered[idx] = True
    out += [(problem.states[i].path, np.array([i])) for i in np.flatnonzero(~covered)]
    return out


def _merge(groups: list[tuple[str, np.ndarray]], M: np.ndarray) -> list[tuple[str, np.ndarray]]:
    """Groups with a non-zero entry of M between them merged (union-find), in
    first-group order; groups whose M block is zero left out."""
    n = M.shape[0]
    owner = np.full(n, -1, dtype=int)
    for gi, (_, idx) in enumerate(groups):
        owner[idx] = gi
    parent = list(range(len(groups)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in zip(*np.nonzero(M)):
        a, b = find(owner[i]), find(owner[j])
        if a != b:
            parent[max(a, b)] = min(a, b)
    merged: dict[int, list[int]] = {}
    for gi in range(len(groups)):
        merged.setdefault(find(gi), []).append(gi)
    out = []
    for members in merged.values():
        idx = np.concatenate([groups[g][1] for g in members])
        if not np.any(M[np.ix_(idx, idx)]):
            continue
        out.append(("+".join(groups[g][0] for g in members), np.sort(idx)))
    return out


def _q_pattern(problem: Problem) -> np.ndarray:
    """Where Q can be non-zero (the union of its blocks)."""
    n = problem.n
    pat = np.zeros((n, n), dtype=bool)
    for b in problem.Q:
        m, k = b.shape
        nz = np.array([[b.expr[i, j] != 0 for j in range(k)] for i in range(m)], dtype=bool)
        pat[b.row0:b.row0 + m, b.col0:b.col0 + k] |= nz
    return pat | pat.T


@dataclass(frozen=True, eq=False)
class Budget:
    """Each error source's part of the variance.

    ``sources`` (S,) names, ``time`` (T,) s, ``states`` (n,) paths, ``units``
    (n,), ``variance`` (S, T, n) in SI units squared, ``total`` (T, n) the
    full run's variance (the sum of the parts, to rounding)."""

    mission: str
    sources: list[str]
    time: np.ndarray
    states: list[str]
    units: list[str]
    variance: np.ndarray
    total: np.ndarray

    def indices(self, path: str) -> list[int]:
        """State indices of a path: ``sat1.r`` (every component), ``sat1.r[0]``, ``sat1.radio.clock_bias``."""
        if path in self.states:
            return [self.states.index(path)]
        hits = [i for i, s in enumerate(self.states) if s.startswith(path + "[") and s.endswith("]")]
        if not hits:
            raise KeyError(f"no error state {path!r}; states are: "
                           + ", ".join(sorted({s.split('[')[0] for s in self.states})))
        return hits

    def part(self, path: str) -> np.ndarray:
        """(S, T) each source's part of the summed variance of ``path`` (for a
        vector, the square of its RSS)."""
        return self.variance[:, :, self.indices(path)].sum(axis=2)

    def shares(self, path: str, at: int = -1) -> np.ndarray:
        """(S,) each source's fraction of the summed variance of ``path`` at output ``at``."""
        part = self.part(path)[:, at]
        total = float(self.total[at, self.indices(path)].sum())
        return part / total if total > 0.0 else np.zeros_like(part)

    def to_dataset(self) -> xr.Dataset:
        ds = xr.Dataset(
            {
                "variance": (("source", "time", "state"), self.variance),
                "total": (("time", "state"), self.total),
                "units": (("state",), np.asarray(self.units, dtype=object)),
            },
            coords={
                "source": np.asarray(self.sources, dtype=object),
                "time": ("time", self.time, {"units": "s"}),
                "state": np.asarray(self.states, dtype=object),
            },
            attrs={"mission": self.mission, "content": "lincov error budget (frozen-gain recursion)"},
        )
        ds["variance"].attrs["long_name"] = "each error source's part of the variance (SI units squared)"
        ds["total"].attrs["long_name"] = "the full run's variance"
        return ds

    def to_netcdf(self, path) -> Path:
        return write_netcdf(self.to_dataset(), path)

    @classmethod
    def open(cls, path) -> "Budget":
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            ds = ds.load()
        return cls(str(ds.attrs.get("mission", "")), [str(s) for s in ds["source"].values],
                   ds["time"].values, [str(s) for s in ds["state"].values],
                   [str(u) for u in ds["units"].values], ds["variance"].values, ds["total"].values)


def sources(problem: Problem) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray]:
    """The error sources of a Problem: names, initial covariances (S, n, n),
    Q masks (S, n, n), and each measurement's source index."""
    n = problem.n
    groups = state_groups(problem)
    P0 = 0.5 * (np.asarray(problem.P0, dtype=float) + np.asarray(problem.P0, dtype=float).T)
    names: list[str] = []
    E0: list[np.ndarray] = []
    masks: list[np.ndarray] = []
    zero = np.zeros((n, n))
    for name, idx in _merge(groups, P0 != 0.0):
        E = np.zeros((n, n))
        E[np.ix_(idx, idx)] = P0[np.ix_(idx, idx)]
        names.append(f"initial:{name}")
        E0.append(E)
        masks.append(zero)
    for name, idx in _merge(groups, _q_pattern(problem)):
        m = np.zeros((n, n))
        m[np.ix_(idx, idx)] = 1.0
        names.append(f"process:{name}")
        E0.append(zero)
        masks.append(m)
    meas_source = np.full(len(problem.measurements), -1, dtype=int)
    for mi, meas in enumerate(problem.measurements):
        name = f"measurement:{meas.sensor}"
        if name not in names:
            names.append(name)
            E0.append(zero)
            masks.append(zero)
        meas_source[mi] = names.index(name)
    return names, np.asarray(E0).reshape(-1, n, n), np.asarray(masks).reshape(-1, n, n), meas_source


def budget(path_or_problem, backend: str | None = None, progress=None) -> Budget:
    """The error budget of a mission file, Mission or Problem.

    The sources are computed by the numpy frozen-gain recursion whatever
    ``backend``; ``backend`` (``c``, ``ada``) only chooses who computes
    ``Budget.total`` (default: the same numpy recursion that records the gains)."""
    problem = as_problem(path_or_problem)
    rec = record(problem)
    names, E0, masks, meas_source = sources(problem)
    parts = propagate_sources(rec, E0, masks, meas_source, progress=progress)
    total = rec.variance
    if backend not in (None, "numpy"):
        import lincov

        total = lincov.run(problem, backend=backend).variance
    return Budget(problem.name, names, rec.times[rec.out_k], [s.path for s in problem.states],
                  [s.units for s in problem.states], parts, total)


# ------------------------------------------------------------ presentation
def default_paths(problem_or_budget) -> list[str]:
    """Each platform's position (``<platform>.r``; its RSS is what the tables show)."""
    if isinstance(problem_or_budget, Problem):
        return [g.path for g in problem_or_budget.groups if g.term == "r"]
    return list(dict.fromkeys(s.split("[")[0] for s in problem_or_budget.states
                              if s.split("[")[0].endswith(".r")))


def share_table(b: Budget, paths: list[str], at: int = -1, top: int | None = None) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the final-variance shares: one row per source (largest
    first, by the first path), one column per path (percent of the summed
    variance, i.e. of the squared RSS), then the RSS 1-sigma of each path."""
    shares = np.array([b.shares(p, at) for p in paths])  # (P, S)
    order = np.argsort(-shares[0]) if len(paths) else np.arange(len(b.sources))
    if top is not None:
        order = order[:top]
    header = ["source"] + [f"{p} (% of variance)" for p in paths]
    rows = [[b.sources[s]] + [f"{100 * shares[j, s]:.2f}" for j in range(len(paths))] for s in order]
    rss = []
    for p in paths:
        idx = b.indices(p)
        u = b.units[idx[0]]
        rss.append(f"{np.sqrt(max(float(b.total[at, idx].sum()), 0.0)):.4g} {u}")
    rows.append(["total 1-sigma (RSS)"] + rss)
    return header, rows


def rank_sources(part: np.ndarray) -> np.ndarray:
    """Source indices, largest first, by their peak share of the total over
    the whole run (``part``: (S, T) variance parts): a source that dominates
    early and fades by the end ranks by its peak, not by its final share."""
    part = np.maximum(np.asarray(part, dtype=float), 0.0)
    total = part.sum(axis=0)
    share = np.divide(part, total, out=np.zeros_like(part), where=total > 0)
    peak = share.max(axis=1) if share.size else np.zeros(part.shape[0])
    return np.lexsort((-part[:, -1] if part.size else peak, -peak))  # ties: the final part


def stacked_plot(b: Budget, paths: list[str], path=None, top: int = 7):
    """Stacked areas of each source's part of the summed variance of each path
    over time (the ``top`` largest over the whole run, :func:`rank_sources`;
    the rest as "other"), with the
    full run's variance on top as a line.  Returns the Figure (written when
    ``path`` is given)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    paths = list(paths) or default_paths(b)
    fig = Figure(figsize=(8.0, 2.8 * len(paths) + 1.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(paths), 1, sharex=True, squeeze=False)[:, 0]
    minutes = b.time[-1] > 600
    t = b.time / 60.0 if minutes else b.time
    for ax, p in zip(axes, paths):
        part = np.maximum(b.part(p), 0.0)  # (S, T); parts are PSD, rounding aside
        order = rank_sources(part)
        keep, rest = order[:top], order[top:]
        layers = [part[s] for s in keep]
        labels = [b.sources[s] for s in keep]
        if rest.size:
            layers.append(part[rest].sum(axis=0))
            labels.append(f"other ({rest.size} sources)")
        ax.stackplot(t, *layers, labels=labels, alpha=0.85)
        idx = b.indices(p)
        ax.plot(t, b.total[:, idx].sum(axis=1), color="k", linewidth=0.8, label="full run")
        ax.set_ylabel(f"variance ({b.units[idx[0]]}^2)")
        ax.set_title(f"{p}: error budget (summed variance)", fontsize="small")
        ax.grid(True, alpha=0.4)
        ax.legend(loc="upper left", fontsize="x-small", ncol=2)
    axes[-1].set_xlabel("time (min)" if minutes else "time (s)")
    if path is not None:
        save_figure(fig, path, dpi=110)
    return fig
