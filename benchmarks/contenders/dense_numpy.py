"""`dense-numpy`: the thesis algorithm as an engineer hand-codes it with NumPy.

This is the "traditional" covariance program the thesis set out to replace
(thesis 1.1, 4.4): it knows nothing of the problem's structure.  At every
stage time it builds F(t) and Q(t) as full n x n arrays, propagates with
``F @ E + E @ F.T + Q`` (thesis 2.3.1 eq. 2) in classical RK4, and applies
every scalar measurement in Joseph form with full matrices,
``E <- (I - w b') E (I - w b')' + alpha2 w w'`` (thesis 2.3.2), the
``I - w b'`` product formed as a dense n x n matrix and multiplied twice.
It is written plainly and well (preallocated identity, BLAS matmuls), not
slowly on purpose.

It executes the same Problem with the same semantics (docs/SEMANTICS.md) and
so reproduces ``lincov.engine``'s variances to rounding:

* Only the covariance arithmetic is "dense".  The nominal states (orbit RK4,
  Hermite interpolation, tables; ``lincov.engine.nominal.Nominal``) and the
  measurement plan (schedules, off periods, constraints and the evaluation
  of b and alpha2; ``lincov.engine.schedule.MeasurementPlan``) are reused
  from the engine, because they are not what the benchmark compares.
* F and Q are assembled at each stage time from *every* block of the Problem
  (constant ones included) into a zeroed n x n array; each block's SymPy
  matrix is compiled once with ``sympy.lambdify``.  This gives the same
  array as lambdifying the full symbolic n x n matrix, whose generated
  source would hold n^2 entries (2.6 million at n = 1600).
* Every update form of the Problem is executed as the Joseph form with the
  underweighted, consider-masked gain ``w_hat`` (SEMANTICS "Scalar update"):
  Joseph equals Shepperd exactly, and with no consider state it equals the
  reduced form (and, with beta = 0, the optimal form) algebraically, so the
  numbers agree to rounding.  Updates with ``s2 + alpha2 <= 0`` are skipped,
  as in the engine.
* No PSD check at the output times (a hand-coded program does not make one).
"""
from __future__ import annotations

import time as _time

import numpy as np
import sympy as sp

from contenders.timing import Run
from lincov.engine.expressions import Compiler
from lincov.engine.nominal import Nominal
from lincov.engine.schedule import MeasurementPlan, output_boundaries
from lincov.model.problem import T, Block, Problem

#: steps of measurement plan evaluated at a time: the first chunks are short
#: and then double up to this, so a run stopped after a few steps (``--cap-steps``)
#: does not pay for evaluating hundreds of steps it never reaches
PLAN_CHUNK = 512
FIRST_CHUNK = 8


class FullMatrices:
    """F(t) and Q(t) of a Problem as full (n, n) arrays, rebuilt on demand."""

    def __init__(self, problem: Problem):
        self.n = problem.n
        self._row = {s.symbol: i for i, s in enumerate(problem.signals)}
        self._row_by_name = {str(s.symbol): i for i, s in enumerate(problem.signals)}
        self.F_blocks = [self._compile(b) for b in problem.F]
        self.Q_blocks = [self._compile(b) for b in problem.Q]

    def _signal_row(self, sym: sp.Symbol) -> int:
        if sym in self._row:
            return self._row[sym]
        if str(sym) in self._row_by_name:
            return self._row_by_name[str(sym)]
        if sym == T or str(sym) == str(T):
            return -1
        raise ValueError(f"{sym} is neither a nominal signal of the Problem nor t")

    def _compile(self, block: Block):
        expr = sp.Matrix(block.expr)
        syms = sorted(expr.free_symbols, key=str)
        rows = [self._signal_row(s) for s in syms]
        fn = sp.lambdify(syms, expr, modules="numpy")
        m, k = expr.shape
        return block.row0, block.col0, m, k, fn, rows

    @staticmethod
    def _assemble(blocks, S: np.ndarray, t: float, out: np.ndarray) -> np.ndarray:
        out.fill(0.0)
        for r0, c0, m, k, fn, rows in blocks:
            args = [t if r < 0 else S[r] for r in rows]
            out[r0:r0 + m, c0:c0 + k] += fn(*args)
        return out

    def F(self, S: np.ndarray, t: float, out: np.ndarray) -> np.ndarray:
        """F(t) as a full (n, n) array, ``S`` the signal values at t."""
        return self._assemble(self.F_blocks, S, t, out)

    def Q(self, S: np.ndarray, t: float, out: np.ndarray) -> np.ndarray:
        """Q(t) as a full (n, n) array."""
        return self._assemble(self.Q_blocks, S, t, out)


class Stages:
    """Signal values at every stage time of the grid (from the engine's nominal states)."""

    def __init__(self, problem: Problem, times: np.ndarray):
        self.times = times
        self.nominal = Nominal(problem, times)
        N = len(times) - 1
        self.boundary = self.nominal.signals("boundary", 0, N + 1)
        self.midpoint = self.nominal.signals("midpoint", 0, N)

    def step(self, k: int):
        """((S, t) at t_k, at the midpoint, at t_{k+1}) of step k."""
        t0, t1 = self.times[k], self.times[k + 1]
        return ((self.boundary[:, k], t0), (self.midpoint[:, k], 0.5 * (t0 + t1)), (self.boundary[:, k + 1], t1))


class Measurements:
    """Due measurements per boundary, from the engine's plan, chunk by chunk."""

    def __init__(self, problem: Problem, times: np.ndarray, stages: Stages):
        self.plan = MeasurementPlan(problem, times, Compiler(problem))
        self.stages = stages
        self.N = len(times) - 1
        self._k1 = 0
        self._chunk = FIRST_CHUNK
        self._events: dict = {}

    def at(self, k: int):
        """Events (``lincov.engine.schedule.Event``) due at boundary k (1..N)."""
        if k > self._k1:
            k0 = self._k1
            self._k1 = min(self.N, k0 + self._chunk)
            self._chunk = min(PLAN_CHUNK, 2 * self._chunk)
            self._events = self.plan.chunk(k0, self._k1, lambda a, b: self.stages.boundary[:, a:b])
        return self._events.get(k, ())


def prepare(problem: Problem):
    """What a hand-coded contender sets up before its loop: the step grid, the full
    F/Q evaluators, the stage values, the measurement plan and the output steps."""
    times = problem.simulation.times()
    stages = Stages(problem, times)
    outputs = set(output_boundaries(times, problem.simulation.output_every).tolist())
    return times, len(times) - 1, FullMatrices(problem), stages, Measurements(problem, times, stages), outputs


def run(problem: Problem, max_steps: int | None = None, budget: float | None = None) -> Run:
    """Run the Problem the dense way.  ``max_steps`` stops after that many
    steps, ``budget`` (s) after the first step that ends past it; the Run then says how far it got."""
    c0 = _time.perf_counter()
    n = problem.n
    sim = problem.simulation
    times, N, mats, stages, meas, outputs = prepare(problem)
    consider = problem.consider
    beta = float(sim.underweighting)
    I = np.eye(n)
    F = np.empty((n, n))
    Q = np.empty((n, n))
    E = np.array(problem.P0, dtype=float, copy=True)
    out_t, out_v = [times[0]], [np.diag(E).copy()]
    updates = 0
    limit = N if max_steps is None else max(1, min(N, int(max_steps)))

    def f(E, stage):
        # E' = F E + E F' + Q   (thesis 2.3.1 eq. 2), F and Q at the stage time
        S, t = stage
        mats.F(S, t, F)
        mats.Q(S, t, Q)
        return F @ E + E @ F.T + Q

    def rk4(E, h, s0, sm, s1):
        # classical RK4 of the Lyapunov equation (SEMANTICS "rk4")
        k1 = f(E, s0)
        k2 = f(E + 0.5 * h * k1, sm)
        k3 = f(E + 0.5 * h * k2, sm)
        k4 = f(E + h * k3, s1)
        return E + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def discrete(h, s0, sm, s1):
        # SEMANTICS "stm": Phi = expm(Omega), Qd = int_0^1 expm(Omega s) S expm(Omega s)' ds for the
        # step's fourth-order Magnus generator, by scaling, degree-12 Taylor series and doubling
        F0, Fm, F1 = (mats.F(*st, np.empty((n, n))) for st in (s0, sm, s1))
        Q0, Qm, Q1 = (mats.Q(*st, np.empty((n, n))) for st in (s0, sm, s1))
        dF = F1 - F0
        Om = h / 6.0 * (F0 + 4.0 * Fm + F1) + h * h / 12.0 * (dF @ Fm - Fm @ dF)
        W = Fm @ (Q1 - Q0) - dF @ Qm
        S = h / 6.0 * (Q0 + 4.0 * Qm + Q1) - h * h / 12.0 * (W + W.T)
        O2 = Om @ Om
        O4 = O2 @ O2
        alpha = max(np.abs(O4).sum(axis=1).max() ** 0.25, np.abs(O4 @ Om).sum(axis=1).max() ** 0.2)
        sc = 0
        while np.isfinite(alpha) and alpha > 0.125 * 2.0 ** sc:
            sc += 1
        A, B = Om * 2.0 ** -sc, S * 2.0 ** -sc
        Phi, Qd = I.copy(), B.copy()
        for k in range(12, 0, -1):
            Phi = I + (A @ Phi) / k
            Y = A @ Qd
            Qd = B + (Y + Y.T) / (k + 1)
        for _ in range(sc):
            Qd = Phi @ Qd @ Phi.T + Qd
            Qd = 0.5 * (Qd + Qd.T)
            Phi = Phi @ Phi
        return Phi, Qd

    setup = _time.perf_counter() - c0
    l0 = _time.perf_counter()
    steps = 0
    in_updates = 0.0
    clock = _time.perf_counter
    for k in range(limit):
        h = times[k + 1] - times[k]
        s0, sm, s1 = stages.step(k)
        if sim.integrator == "stm":
            Phi, Qd = discrete(h, s0, sm, s1)
            # E <- Phi E Phi' + Qd
            E = Phi @ E @ Phi.T + Qd
        else:
            E = rk4(E, h, s0, sm, s1)
        E = 0.5 * (E + E.T)
        events = meas.at(k + 1)
        u0 = clock()
        for ev in events:
            if not ev.taken:
                continue
            b = np.zeros(n)
            b[ev.idx] = ev.b
            a2 = ev.alpha2
            U = E @ b
            s2 = float(b @ U)
            if s2 + a2 <= 0.0:
                continue
            # w_hat = E b / ((1 + beta) b'E b + alpha2), zero on consider states (thesis 2.3.2)
            w = U / ((1.0 + beta) * s2 + a2)
            w[consider] = 0.0
            # E <- (I - w b') E (I - w b')' + alpha2 w w'   (thesis 2.3.2, Joseph form)
            A = I - np.outer(w, b)
            E = A @ E @ A.T + a2 * np.outer(w, w)
            E = 0.5 * (E + E.T)
            updates += 1
        in_updates += clock() - u0
        steps = k + 1
        if k + 1 in outputs:
            out_t.append(times[k + 1])
            out_v.append(np.diag(E).copy())
        if budget is not None and _time.perf_counter() - l0 > budget:
            break
    loop = _time.perf_counter() - l0
    if steps < N and (not out_t or out_t[-1] != times[steps]):
        out_t.append(times[steps])
        out_v.append(np.diag(E).copy())
    return Run(np.asarray(out_t), np.asarray(out_v), steps, N, setup, loop, updates, in_updates)
