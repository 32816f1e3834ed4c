"""The frozen-gain recursion: error budgets and the linear Monte Carlo (docs/SEMANTICS.md).

A covariance run is linear in its inputs once the gains are fixed.  With the
gains of the full run frozen, the covariance is a sum of parts, one per error
source (ODTBX "variance sandpiles"; Maybeck 1979, section 6.8 sensitivity
analysis):

* propagation (``rk4``): with F and Q evaluated at the stage times, one RK4
  step of ``E' = F E + E F' + Q`` is affine in E, ``E <- M(E) + R(Q)``, so a
  source's part propagates by the same linear map M plus its own share of Q
  (the same RK4 with Q restricted to the source's rows and columns);
  ``stm``: ``E <- Phi E Phi' + Qd``, Qd linear in Q and split the same way;
* update (thesis 2.3.2, Joseph form with the frozen gain w_hat of the full
  run): ``E_s <- (I - w_hat b') E_s (I - w_hat b')' + [alpha2 w_hat w_hat']``,
  the last term only for the source that is that measurement's noise.

Summed over the sources these are exactly the run's recursion (every update
form of SEMANTICS equals Joseph's with w_hat), so the parts add up to the
run's variance to rounding.

:func:`record` runs the full recursion once, exactly as ``lincov.engine.run``
does (same Dynamics, Propagator and ScalarUpdate), keeping every step's
stage values and every taken update's b, alpha2 and w_hat.
:func:`propagate_sources` replays a Recording for a stack of sources;
:func:`transitions` gives each step's discrete transition Phi and process
noise Qd (the linear Monte Carlo draws its noise from them).
"""
from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from lincov.engine.dynamics import Dynamics
from lincov.engine.propagation import Propagator
from lincov.engine.stepping import Stepper
from lincov.model.problem import Problem


@dataclass(frozen=True, eq=False)
class Gain:
    """One taken scalar update of the full run: measurement index, the
    sensitivity b on ``idx``, alpha2 and the gain w_hat actually applied
    (SEMANTICS: ``w_hat = U / ((1 + beta) s2 + alpha2)``, zero on consider states)."""

    meas: int
    idx: object
    b: np.ndarray
    alpha2: float
    w_hat: np.ndarray


@dataclass(eq=False)
class Recording:
    """The full run, recorded: step boundaries, output boundaries, stage values
    per step, frozen gains per boundary, and the run's variance at the outputs."""

    problem: Problem
    times: np.ndarray
    out_k: np.ndarray
    stages: list = field(repr=False)  # per step: (s0, sm, s1), each (fvals, qvals)
    gains: dict = field(repr=False)  # boundary k -> list[Gain]
    variance: np.ndarray = field(repr=False)  # (T_out, n)
    dynamics: Dynamics = field(repr=False)
    propagator: Propagator = field(repr=False)

    @property
    def n(self) -> int:
        return self.problem.n

    @property
    def updates(self) -> int:
        return sum(len(g) for g in self.gains.values())


def _gain(E: np.ndarray, idx, b: np.ndarray, alpha2: float, beta: float, mask) -> np.ndarray | None:
    """w_hat of SEMANTICS "Scalar update", or None when k = s2 + alpha2 <= 0 (update skipped)."""
    U = b @ E[idx]  # U = E b (E symmetric, b sparse on idx)
    s2 = float(b @ U[idx])  # s2 = b' E b
    if not s2 + alpha2 > 0.0:
        return None
    w_hat = U * (1.0 / ((1.0 + beta) * s2 + alpha2))  # thesis 2.3.2, underweighted gain
    if mask is not None:
        w_hat *= mask  # consider states are never estimated: w_hat[C] = 0
    return w_hat


def record(problem: Problem, progress: Callable[[float], None] | None = None) -> Recording:
    """Run ``problem``'s covariance recursion once (as ``lincov.engine.run``),
    recording what a frozen-gain replay needs."""
    sim = problem.simulation
    n = problem.n
    st = Stepper(problem)
    times, out_k, is_out, update = st.times, st.out_k, st.is_out, st.update
    mask = None if not problem.consider.any() else (~problem.consider).astype(float)

    E = st.initial_covariance()
    variance = np.empty((out_k.size, n))
    variance[0] = np.diagonal(E)
    vrow = 1
    stages: list = []
    gains: dict[int, list[Gain]] = {}
    for k, s, evs in st.steps(progress):
        stages.append(s)
        st.step(E, times[k + 1] - times[k], *s)
        for ev in evs:
            if not ev.taken:
                continue
            w_hat = _gain(E, ev.idx, ev.b, ev.alpha2, sim.underweighting, mask)
            update(E, ev.idx, ev.b, ev.alpha2)
            if w_hat is not None:
                gains.setdefault(k + 1, []).append(Gain(ev.meas, ev.idx, ev.b, ev.alpha2, w_hat))
        if is_out[k + 1]:
            variance[vrow] = np.diagonal(E)
            vrow += 1
    dyn, prop = st.dyn, st.prop
    return Recording(problem, times, out_k, stages, gains, variance, dyn, prop)


# ------------------------------------------------------------ source replay
class _Stack:
    """RK4 of ``E_s' = F E_s + E_s F' + Q_s`` for a stack of S symmetric matrices at once.

    ``F X_s`` for every s is one batched product with the stage's dense F
    (``Dynamics.dense_F``: with S sources the O(S n^3) products dominate, and
    one BLAS call beats the per-component products here); ``E_s F' = (F E_s)'``."""

    def __init__(self, dyn: Dynamics, qmask: np.ndarray):
        self.dyn = dyn
        self.qmask = qmask
        self.F = None

    def stage(self, s) -> None:
        self.dyn.set_stage(*s)
        self.F = self.dyn.dense_F()
        self.Q = self.dyn.Q[None] * self.qmask

    def lyap(self, X: np.ndarray) -> np.ndarray:
        # f_s(E) = F E_s + E_s F' + Q_s   (thesis eq. 2, Q restricted to the source)
        A = np.matmul(self.F, X)
        A += A.transpose(0, 2, 1)
        A += self.Q
        return A

    def rk4(self, X: np.ndarray, h: float, s0, sm, s1) -> np.ndarray:
        """SEMANTICS ``rk4`` for every source, then symmetrized."""
        self.stage(s0)
        k1 = self.lyap(X)
        self.stage(sm)
        k2 = self.lyap(X + (0.5 * h) * k1)
        k3 = self.lyap(X + (0.5 * h) * k2)
        self.stage(s1)
        k4 = self.lyap(X + h * k3)
        k2 += k3
        k2 *= 2.0
        k2 += k1
        k2 += k4
        k2 *= h / 6.0
        X = X + k2
        X += X.transpose(0, 2, 1).copy()
        X *= 0.5
        return X


def dense_transition(prop: Propagator, h: float, s0, sm, s1) -> np.ndarray:
    """Phi over one step (``Propagator.discrete``, SEMANTICS ``stm``) as a dense (n, n) matrix."""
    phi_diag, phis = prop.transition(h, s0, sm, s1)
    Phi = np.diag(phi_diag)
    for c, P in zip(prop.dyn.components, phis):
        Phi[np.ix_(c, c)] = P
    return Phi


def _joseph_frozen(X: np.ndarray, g: Gain) -> np.ndarray:
    """``X_s <- (I - w b') X_s (I - w b')'`` for every s, as two rank-one products
    (thesis 2.3.2, Joseph form with the frozen gain), then symmetrized."""
    w, b, idx = g.w_hat, g.b, g.idx
    U = np.einsum("i,sij->sj", b, X[:, idx, :])  # X_s b (X_s symmetric)
    X = X - w[None, :, None] * U[:, None, :]  # X1 = (I - w b') X_s
    c = X[:, :, idx] @ b  # X1_s b
    X -= c[:, :, None] * w[None, None, :]  # X1_s (I - w b')'
    X += X.transpose(0, 2, 1).copy()
    X *= 0.5
    return X


def propagate_sources(rec: Recording, E0: np.ndarray, qmask: np.ndarray, meas_source: np.ndarray,
                      progress: Callable[[float], None] | None = None) -> np.ndarray:
    """Replay ``rec`` with frozen gains for S sources at once.

    ``E0`` (S, n, n): each source's initial covariance; ``qmask`` (S, n, n):
    the 0/1 share of Q each source owns; ``meas_source`` (n_measurements,):
    the source index of each measurement's noise (or -1).  Returns the
    variances (S, T_out, n) at the output boundaries."""
    problem = rec.problem
    times = rec.times
    N = len(times) - 1
    X = 0.5 * (np.asarray(E0, dtype=float) + np.asarray(E0, dtype=float).transpose(0, 2, 1))
    S = X.shape[0]
    stack = _Stack(rec.dynamics, np.asarray(qmask, dtype=float))
    is_out = np.zeros(N + 1, dtype=bool)
    is_out[rec.out_k] = True
    out = np.empty((S, rec.out_k.size, problem.n))
    out[:, 0] = np.diagonal(X, axis1=1, axis2=2)
    row = 1
    stm = problem.simulation.integrator == "stm"
    report_every = max(1, N // 200)
    for k in range(N):
        h = times[k + 1] - times[k]
        s0, sm, s1 = rec.stages[k]
        if stm:
            # SEMANTICS stm: E_s <- Phi E_s Phi' + Qd_s, Qd_s that of the source's share of Q
            # (Qd is linear in Q, so the parts add up to the run's Qd)
            Phi = dense_transition(rec.propagator, h, s0, sm, s1)
            Qd = rec.propagator.discrete(h, s0, sm, s1, qmask=stack.qmask)[2]
            X = Phi[None] @ X @ Phi.T[None] + Qd
            X = 0.5 * (X + X.transpose(0, 2, 1))
        else:
            X = stack.rk4(X, h, s0, sm, s1)
        for g in rec.gains.get(k + 1, ()):
            X = _joseph_frozen(X, g)
            src = int(meas_source[g.meas])
            if src >= 0:
                X[src] += g.alpha2 * np.multiply.outer(g.w_hat, g.w_hat)  # + alpha2 w_hat w_hat'
        if is_out[k + 1]:
            out[:, row] = np.diagonal(X, axis1=1, axis2=2)
            row += 1
        if progress is not None and (k + 1) % report_every == 0:
            progress((k + 1) / N)
    return out


def transitions(rec: Recording) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Per step: the dense discrete transition Phi and the process-noise
    covariance Qd of SEMANTICS ``stm`` (``Propagator.discrete``: matrix
    exponential of the step's Magnus generator, Qd by Van Loan's integral, PSD
    when Q is), from the same stage evaluations as the run."""
    prop = rec.propagator
    times = rec.times
    cache = None
    for k in range(len(times) - 1):
        h = times[k + 1] - times[k]
        s0, sm, s1 = rec.stages[k]
        if rec.dynamics.constant and cache is not None and cache[0] == h:
            yield cache[1], cache[2]
            continue
        Phi = dense_transition(prop, h, s0, sm, s1)
        Qd = prop.discrete(h, s0, sm, s1)[2].copy()
        if rec.dynamics.constant:
            cache = (h, Phi, Qd)
        yield Phi, Qd
