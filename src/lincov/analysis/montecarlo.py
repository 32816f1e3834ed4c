"""Monte Carlo validation of a covariance run (issue 7).

``montecarlo(path_or_problem, runs=N, seed=S) -> MonteCarlo``.

Linear mode: the truth and the filter the covariance describes, sampled.
Each run draws its initial error from P0, its process noise from the
discrete Qd of every step and its measurement noise from alpha2; the true
error state propagates with the step's discrete transition Phi (both from
the same stage evaluations as the run: ``lincov.engine.recursion``), and the
filter estimate with the same Phi and, at every taken update, the gain the
covariance run used (w_hat: underweighting applied, zero on consider states,
which are therefore never estimated):

    x  <- Phi x + w,              w ~ N(0, Qd)          (thesis 2.3.1)
    xh <- Phi xh
    z   = b' x + v,               v ~ N(0, alpha2)      (thesis 2.1.3)
    xh <- xh + w_hat (z - b' xh)                        (thesis 2.3.2)

and the statistics of the estimation error e = x - xh at the output times
are compared with the covariance.  (With the ``rk4`` integrator the
covariance is the RK4 Lyapunov step rather than ``Phi E Phi' + Qd``; the
two agree to the integrator's order, far below sampling error.)

Nonlinear mode (orbiters): :mod:`lincov.analysis.nonlinear`.

Reproducibility: run ``i`` draws every random number from
``numpy.random.default_rng([seed, i])`` (its initial error, then each step's
process noise, then each update's measurement noise), and runs are grouped
into chunks whose size depends only on the problem, so the sums are the
same whatever the number of workers.

Consistency verdict: with zero-mean errors, ``R s^2 / sigma^2`` is
chi-square with R degrees of freedom (R runs), so each (state, output time)
cell has 99 % two-sided bounds ``sigma^2 chi2(0.005, R)/R <= s^2 <= sigma^2
chi2(0.995, R)/R``.  The cells of one state are strongly correlated in
time (a constant bias is one draw for the whole run), so the fraction of
cells inside is judged against the binomial lower bound (one-sided, 0.1 %)
for as many independent draws as there are states: the most conservative
reading of that correlation.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr
from scipy import special

from lincov.analysis.budget import as_problem
from lincov.results.dataset import write_netcdf
from lincov.analysis.plots import plain_text, save_figure
from lincov.engine.recursion import Recording, record, transitions
from lincov.engine.truth import draws, sqrt_psd  # noqa: F401 (the random numbers of every mode; re-exported)
from lincov.model.problem import Problem

#: two-sided coverage of the per-cell chi-square bounds
COVERAGE = 0.99
#: one-sided significance of the fraction-inside test
ALPHA = 1e-3
#: random numbers held at once per chunk (memory bound, independent of workers)
CHUNK_NUMBERS = 2_000_000
MAX_CHUNK = 64


# --------------------------------------------------------------------- plan
@dataclass(frozen=True, eq=False)
class LinearPlan:
    """Everything a worker needs for linear runs (plain arrays: cheap to send).

    ``Phi``/``Lq`` (N, n, n): per step transition and a square root of Qd;
    updates (U,) in processing order: boundary ``step``, dense ``b`` (U, n),
    ``alpha2``, gain ``w`` (U, n); ``out_k`` output boundaries."""

    L0: np.ndarray
    Phi: np.ndarray
    Lq: np.ndarray
    step: np.ndarray
    b: np.ndarray
    alpha2: np.ndarray
    w: np.ndarray
    out_k: np.ndarray

    @property
    def n(self) -> int:
        return self.L0.shape[0]

    @property
    def numbers(self) -> int:
        """Random numbers per run: initial error, process noise, measurement noise."""
        return self.n + self.Phi.shape[0] * self.n + self.step.size


def linear_plan(rec: Recording) -> LinearPlan:
    n = rec.n
    Phis, Lqs = [], []
    for Phi, Qd in transitions(rec):
        Phis.append(Phi)
        Lqs.append(sqrt_psd(Qd))
    steps, bs, a2s, ws = [], [], [], []
    for k in sorted(rec.gains):
        for g in rec.gains[k]:
            bd = np.zeros(n)
            bd[g.idx] = g.b
            steps.append(k)
            bs.append(bd)
            a2s.append(g.alpha2)
            ws.append(g.w_hat)
    P0 = np.asarray(rec.problem.P0, dtype=float)
    return LinearPlan(sqrt_psd(P0), np.asarray(Phis).reshape(-1, n, n), np.asarray(Lqs).reshape(-1, n, n),
                      np.asarray(steps, dtype=int), np.asarray(bs).reshape(-1, n), np.asarray(a2s, dtype=float),
                      np.asarray(ws).reshape(-1, n), np.asarray(rec.out_k, dtype=int))


def linear_chunk(plan: LinearPlan, seed: int, first: int, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Runs ``first .. first+count-1``: sums over the runs of e and e*e at the
    output boundaries, each (T, n)."""
    n, N, U = plan.n, plan.Phi.shape[0], plan.step.size
    Z = draws(seed, first, count, plan.numbers)
    z0 = Z[:, :n].T
    Zw = Z[:, n:n + N * n].reshape(count, N, n)
    Zv = Z[:, n + N * n:]
    x = plan.L0 @ z0  # true error x(0) ~ N(0, P0)
    xh = np.zeros_like(x)  # the filter starts from the nominal (zero error estimate)
    T = plan.out_k.size
    row = {int(k): i for i, k in enumerate(plan.out_k)}
    s1 = np.zeros((T, n))
    s2 = np.zeros((T, n))

    def keep(r):
        e = x - xh
        s1[r] = e.sum(axis=1)
        s2[r] = (e * e).sum(axis=1)

    keep(0)
    u = 0
    sd = np.sqrt(np.maximum(plan.alpha2, 0.0))
    for k in range(N):
        x = plan.Phi[k] @ x + plan.Lq[k] @ Zw[:, k, :].T  # x <- Phi x + w, w ~ N(0, Qd)
        xh = plan.Phi[k] @ xh
        while u < U and plan.step[u] == k + 1:
            b = plan.b[u]
            z = b @ x + sd[u] * Zv[:, u]  # z = b' x + v
            xh += plan.w[u][:, None] * (z - b @ xh)[None, :]  # xh <- xh + w_hat (z - b' xh)
            u += 1
        r = row.get(k + 1)
        if r is not None:
            keep(r)
    return s1, s2


def chunks(runs: int, numbers: int) -> list[tuple[int, int]]:
    """(first, count) of each chunk; depends only on the run count and the problem size."""
    size = max(1, min(MAX_CHUNK, CHUNK_NUMBERS // max(1, numbers)))
    return [(a, min(size, runs - a)) for a in range(0, runs, size)]


# ------------------------------------------------------------------ verdict
@dataclass(frozen=True, eq=False)
class Verdict:
    """Consistency of sample and predicted variances (module docstring).

    ``inside`` the fraction of judged cells within their bounds, ``threshold``
    the smallest fraction consistent with ``coverage`` (binomial, ``draws``
    independent draws), ``lower``/``upper`` (T, n) the variance bounds,
    ``judged`` (T, n) the cells with a positive prediction."""

    passed: bool
    inside: float
    threshold: float
    coverage: float
    cells: int
    draws: int
    dof: int
    lower: np.ndarray
    upper: np.ndarray
    judged: np.ndarray
    worst: str = ""
    worst_inside: float = 1.0

    def __str__(self) -> str:
        word = "PASS" if self.passed else "FAIL"
        return (f"{word}: {100 * self.inside:.1f}% of {self.cells} (state, time) cells inside the "
                f"{100 * self.coverage:g}% chi-square bounds ({self.dof} runs); consistent at >= "
                f"{100 * self.threshold:.1f}%; least consistent state {self.worst} ({100 * self.worst_inside:.1f}% inside)")


def chi2_quantile(q: float, dof: int) -> float:
    """The q-quantile of chi-square with ``dof`` degrees of freedom: 2 P^-1(dof/2, q),
    P the regularized lower incomplete gamma function (Abramowitz & Stegun 26.4.19)."""
    return float(2.0 * special.gammaincinv(0.5 * dof, q))


def binomial_quantile(q: float, n: int, p: float) -> float:
    """The smallest k with P(X <= k) >= q for X ~ Binomial(n, p)."""
    for k in range(n + 1):
        if special.bdtr(k, n, p) >= q:
            return float(k)
    return float(n)


def verdict(sample: np.ndarray, predicted: np.ndarray, runs: int, states: list[str],
            coverage: float = COVERAGE, alpha: float = ALPHA) -> Verdict:
    """Judge sample variances (zero-mean second moments of ``runs`` runs) against predictions."""
    tail = 0.5 * (1.0 - coverage)
    lo = chi2_quantile(tail, runs) / runs
    hi = chi2_quantile(1.0 - tail, runs) / runs
    pred = np.asarray(predicted, dtype=float)
    scale = np.max(np.abs(pred), axis=0, keepdims=True)
    judged = pred > 1e-12 * np.where(scale > 0, scale, 1.0)
    lower, upper = pred * lo, pred * hi
    ok = (sample >= lower) & (sample <= upper)
    cells = int(judged.sum())
    inside = float(ok[judged].mean()) if cells else 1.0
    ndraw = int(judged.any(axis=0).sum())
    threshold = binomial_quantile(alpha, ndraw, coverage) / ndraw if ndraw else 0.0
    per = np.where(judged.sum(0) > 0, (ok & judged).sum(0) / np.maximum(judged.sum(0), 1), 1.0)
    w = int(np.argmin(per)) if per.size else 0
    return Verdict(bool(inside >= threshold), inside, threshold, coverage, cells, ndraw, runs, lower, upper,
                   judged, states[w] if states else "", float(per[w]) if per.size else 1.0)


# ------------------------------------------------------------------- result
@dataclass(frozen=True, eq=False)
class MonteCarlo:
    """Sample statistics of ``runs`` runs and the covariance's prediction.

    ``time`` (T,) s; ``states`` (n,); ``sample_variance`` (T, n) the mean of
    e^2 over the runs; ``sample_mean`` (T, n); ``variance`` (T, n) the linear
    prediction; ``verdict`` the consistency verdict."""

    mission: str
    mode: str
    seed: int
    runs: int
    time: np.ndarray
    states: list[str]
    units: list[str]
    sample_variance: np.ndarray
    sample_mean: np.ndarray
    variance: np.ndarray
    verdict: Verdict

    def indices(self, path: str) -> list[int]:
        if path in self.states:
            return [self.states.index(path)]
        hits = [i for i, s in enumerate(self.states) if s.startswith(path + "[") and s.endswith("]")]
        if not hits:
            raise KeyError(f"no error state {path!r}")
        return hits

    def to_dataset(self) -> xr.Dataset:
        v = self.verdict
        return xr.Dataset(
            {
                "sample_variance": (("time", "state"), self.sample_variance),
                "sample_mean": (("time", "state"), self.sample_mean),
                "variance": (("time", "state"), self.variance),
                "lower": (("time", "state"), v.lower),
                "upper": (("time", "state"), v.upper),
                "units": (("state",), np.asarray(self.units, dtype=object)),
            },
            coords={"time": ("time", self.time, {"units": "s"}), "state": np.asarray(self.states, dtype=object)},
            attrs={"mission": self.mission, "mode": self.mode, "seed": self.seed, "runs": self.runs,
                   "verdict": str(v), "passed": int(v.passed), "inside": v.inside, "threshold": v.threshold},
        )

    def to_netcdf(self, path) -> Path:
        return write_netcdf(self.to_dataset(), path)


def _studies():
    import lincov.studies

    return lincov.studies


def montecarlo(path_or_problem, runs: int = 100, seed: int = 0, mode: str = "linear",
               scheduler: str | None = None, executor=None) -> MonteCarlo:
    """Monte Carlo validation of a mission file, Mission or Problem.

    ``mode``: ``linear`` (the error-state model) or ``nonlinear`` (orbiters:
    truth under the full gravity model, an EKF).  Runs are spread over
    ``executor`` (an open ``concurrent.futures`` executor or Dask Client) or
    else ``lincov.studies.executor(scheduler)``: local processes by default,
    the Dask cluster at ``scheduler`` when given."""
    if runs < 2:
        raise ValueError(f"a Monte Carlo needs at least 2 runs (got {runs})")
    if seed < 0:
        raise ValueError(f"the seed must be >= 0 (got {seed})")
    problem = as_problem(path_or_problem)
    rec = record(problem)
    if mode == "linear":
        plan = linear_plan(rec)
        parts = chunks(runs, plan.numbers)
        results = _studies().spread(linear_chunk, [(seed, a, c) for a, c in parts], scheduler, executor,
                                    shared=plan)
    elif mode == "nonlinear":
        from lincov.analysis import nonlinear

        plan = nonlinear.plan(rec)
        parts = chunks(runs, plan.numbers)
        results = _studies().spread(nonlinear.chunk, [(seed, a, c) for a, c in parts], scheduler, executor,
                                    shared=plan)
    else:
        raise ValueError(f"unknown Monte Carlo mode {mode!r}; expected linear or nonlinear")
    s1 = np.zeros_like(rec.variance)
    s2 = np.zeros_like(rec.variance)
    for a, b in results:  # in chunk order: the same sums whatever the worker count
        s1 += a
        s2 += b
    states = [s.path for s in problem.states]
    sample = s2 / runs
    return MonteCarlo(problem.name, mode, int(seed), int(runs), rec.times[rec.out_k], states,
                      [s.units for s in problem.states], sample, s1 / runs, rec.variance,
                      verdict(sample, rec.variance, runs, states))


# --------------------------------------------------------------------- plot
def plot_sigmas(mc: MonteCarlo, path=None, groups: list[str] | None = None, max_panels: int = 6):
    """Sample against predicted 1-sigma over time, one panel per state group
    (default: the first ``max_panels`` groups), with the 99 % chi-square band.
    Returns the Figure (written to ``path`` when given)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if groups is None:
        groups = list(dict.fromkeys(s.split("[")[0] for s in mc.states))[:max_panels]
    fig = Figure(figsize=(8.0, 2.2 * len(groups) + 1.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(groups), 1, sharex=True, squeeze=False)[:, 0]
    t = mc.time / 60.0 if mc.time[-1] > 600 else mc.time
    for ax, g in zip(axes, groups):
        for j, i in enumerate(mc.indices(g)):
            color = f"C{j}"
            name = mc.states[i]
            ax.plot(t, np.sqrt(mc.variance[:, i]), color=color, linewidth=1.2, label=f"{name} predicted")
            ax.plot(t, np.sqrt(mc.sample_variance[:, i]), color=color, linestyle="--", linewidth=1.0,
                    label=f"{name} sample")
            ax.fill_between(t, np.sqrt(mc.verdict.lower[:, i]), np.sqrt(mc.verdict.upper[:, i]), color=color,
                            alpha=0.15, linewidth=0)
        ax.set_ylabel(f"1-sigma ({mc.units[mc.indices(g)[0]]})")
        ax.set_title(g, fontsize="small")
        ax.grid(True, alpha=0.4)
        ax.legend(loc="best", fontsize="x-small", ncol=2)
    axes[-1].set_xlabel("time (min)" if mc.time[-1] > 600 else "time (s)")
    fig.suptitle(f"{plain_text(mc.mission)}: Monte Carlo ({mc.runs} runs, {mc.mode}) against the covariance")
    if path is not None:
        save_figure(fig, path, dpi=110)
    return fig
