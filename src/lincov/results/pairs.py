"""Covariance entries kept at every output time, and series read from them.

Covariance entries between different states at every output time are kept
in the results file as ``pair_covariance(time, pair)`` with the state
indices ``pair_i(pair)``, ``pair_j(pair)``: :func:`covariance_pairs` says
which pairs a Problem's outputs need (every platform's r/v block, every
vector error term's block, and what the output expressions name),
:class:`PairRecorder` keeps them during a run and :func:`attach_pairs` stores
them; :func:`entry_series` and :func:`block_series` read them back.
"""
from __future__ import annotations

import numpy as np

from lincov.model.pairs import kept_pairs
from lincov.results.facts import TIME_TOL, attach_context


def covariance_pairs(problem) -> tuple[np.ndarray, np.ndarray]:
    """State index pairs (i < j) whose covariance a run keeps at every output
    time (lincov.model.pairs): ``Problem.kept_pairs`` when the formulation
    listed them, else worked out from the Problem's groups and outputs (a
    Problem built by hand).  Returns two int arrays (P,)."""
    kept = getattr(problem, "kept_pairs", ()) or kept_pairs(problem.groups, getattr(problem, "outputs", ()) or (),
                                                            problem.indices)
    return (np.array([i for i, _ in kept], dtype=int), np.array([j for _, j in kept], dtype=int))


def attach_pairs(result, I, J, values) -> None:
    """Store covariance entries ``values (T, P)`` of state pairs ``(I, J)`` at
    every output time in the Result's dataset (``pair_covariance``)."""
    ds = result.dataset
    I = np.asarray(I, dtype=int).reshape(-1)
    J = np.asarray(J, dtype=int).reshape(-1)
    values = np.asarray(values, dtype=float).reshape(ds.sizes["time"], I.size)
    ds.update({"pair_i": (("pair",), I), "pair_j": (("pair",), J),  # one merge for the three
               "pair_covariance": (("time", "pair"), values)})
    ds["pair_covariance"].attrs["long_name"] = "covariance E[pair_i, pair_j] at every output time"


class PairRecorder:
    """What a backend keeps for the analysis stage, in three calls:

        pairs = PairRecorder(problem, n_output_times)
        pairs.keep(row, E)        # at every output time, row = 0, 1, ...
        pairs.attach(result)      # after building the Result

    ``keep`` stores ``E[I, J]`` for the :func:`covariance_pairs` of the
    Problem; ``attach`` puts them and the mission facts into the Result."""

    def __init__(self, problem, n_times: int, mission=None):
        self.problem = problem
        self.mission = mission
        self.I, self.J = covariance_pairs(problem)
        self.values = np.zeros((int(n_times), self.I.size))

    def keep(self, row: int, E) -> None:
        self.values[row] = np.asarray(E)[self.I, self.J]

    def attach(self, result) -> None:
        attach_pairs(result, self.I, self.J, self.values)
        attach_context(result, self.problem, self.mission)


def pairs_from_covariances(E_series, I, J) -> np.ndarray:
    """(T, P) entries of a (T, n, n) covariance series (tests, small runs)."""
    E_series = np.asarray(E_series, dtype=float)
    return E_series[:, np.asarray(I, dtype=int), np.asarray(J, dtype=int)]


def entry_series(result, i: int, j: int) -> np.ndarray:
    """(T,) covariance E[i, j] at every output time."""
    if i == j:
        return np.asarray(result.variance[:, i], dtype=float)
    ds = result.dataset
    if "pair_covariance" in ds:
        I = ds["pair_i"].values
        J = ds["pair_j"].values
        a, b = min(i, j), max(i, j)
        hit = np.flatnonzero((I == a) & (J == b))
        if hit.size:
            return ds["pair_covariance"].values[:, int(hit[0])]
    # every output time holds a full matrix: read it from there
    cov_t = np.asarray(result.covariance_times, dtype=float)
    t = np.asarray(result.time, dtype=float)
    if cov_t.size >= t.size and t.size:
        rows = [int(np.argmin(np.abs(cov_t - tk))) for tk in t]
        if np.all(np.abs(cov_t[rows] - t) <= TIME_TOL * np.maximum(1.0, np.abs(t))):
            return ds["covariance"].values[rows, i, j]
    states = result.states
    if "pair_covariance" not in ds:
        raise KeyError(f"the covariance of {states[i]} with {states[j]} is needed at every output time, but "
                       f"this results file keeps variances only (its backend records no covariance pairs: "
                       f"lincov.results.pairs.PairRecorder)")
    raise KeyError(f"the covariance of {states[i]} with {states[j]} was not kept at every output time; "
                   f"name both in an output expression (cov(a, b)) so the run keeps it, or read a full "
                   f"matrix at a covariance time")


def block_series(result, rows: list[int], cols: list[int]) -> np.ndarray:
    """(T, m, k) covariance block E[rows, cols] at every output time."""
    T = result.time.shape[0]
    out = np.empty((T, len(rows), len(cols)))
    for a, i in enumerate(rows):
        for b, j in enumerate(cols):
            out[:, a, b] = entry_series(result, i, j)
    return out
