"""When measurements happen and what is kept (thesis 4.4.2; docs/SEMANTICS.md).

Scheduling: each schedule keeps ``next`` (initially the start time).  At the
end of step k (``t = t_{k+1}``) it is *due* when ``next <= t + 1e-9``, and
then ``next += 1/frequency``, once, whatever the step: a sensor measures at
most once per step, and never at the start time.  A due measurement is
*taken* when the sensor is on (t outside every closed ``off`` interval, with
1e-9 s tolerance) and every constraint holds at t.

None of this depends on the covariance, so the whole measurement plan
(which measurement at which step, with its b, alpha2 and taken flag) is
computed ahead, vectorised over the due times, chunk by chunk.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lincov.engine.dynamics import _index
from lincov.engine.expressions import Compiler, evaluate_group
from lincov.engine.psd import NumericalError
from lincov.engine.updates import Rows
from lincov.model.problem import TIME_TOL, Problem, Schedule  # noqa: F401 - TIME_TOL: the one time tolerance


class NegativeVariance(NumericalError):
    """A measurement's variance alpha^2, an expression of the trajectory, came
    out negative over the run (a variance known at load is checked there)."""

    def __init__(self, time: float, block: str, name: str = "", value: float = 0.0, source: str = ""):
        where = f" ({source})" if source else ""
        message = (f"measurement {name}: variance {value:.9g} is negative at t = {time:.9g} s{where}; "
                   "a variance is alpha^2 of the measurement noise: write it so that it stays >= 0")
        super().__init__(time, block, message)
        self.name, self.value, self.source = name, value, source

    def __reduce__(self):
        return (type(self), (self.time, self.block, self.name, self.value, self.source))


def due_boundaries(times: np.ndarray, schedule: Schedule) -> np.ndarray:
    """Boundary indices k (1..N) at which ``schedule`` is due (SEMANTICS)."""
    if not schedule.frequency > 0.0:
        raise ValueError(f"schedule of {schedule.sensor}: frequency must be > 0 Hz (got {schedule.frequency})")
    period = 1.0 / schedule.frequency
    nxt = float(times[0])
    out = []
    for k in range(1, len(times)):
        if nxt <= times[k] + TIME_TOL:
            out.append(k)
            nxt += period
    return np.asarray(out, dtype=int)


def sensor_on(t: np.ndarray, off: tuple[tuple[float, float], ...]) -> np.ndarray:
    """True where t is outside every closed off interval [a, b] (bounds included, 1e-9 s)."""
    t = np.asarray(t, dtype=float)
    on = np.ones(t.shape, dtype=bool)
    for a, b in off:
        on &= ~((t >= a - TIME_TOL) & (t <= b + TIME_TOL))
    return on


def output_boundaries(times: np.ndarray, every: float | None) -> np.ndarray:
    """Output boundary indices: start, then every boundary with
    ``t >= last_output + every - 1e-9``, and always the end (SEMANTICS)."""
    N = len(times) - 1
    if every is None:
        return np.arange(N + 1)
    out = [0]
    last = times[0]
    for k in range(1, N + 1):
        if times[k] >= last + every - TIME_TOL:
            out.append(k)
            last = times[k]
    if out[-1] != N:
        out.append(N)
    return np.asarray(out, dtype=int)


def covariance_boundaries(times: np.ndarray, requested) -> np.ndarray:
    """Sorted unique boundary indices nearest each requested time (ties: the
    earlier boundary; times outside the run go to its ends)."""
    out = set()
    for t in requested:
        d = np.abs(times - float(t))
        out.add(int(np.argmin(d)))  # argmin returns the first (earliest) minimum
    return np.asarray(sorted(out), dtype=int)


class Event(NamedTuple):
    """One due measurement at a boundary: b on ``idx``, alpha2, taken or not."""

    meas: int
    idx: object  # slice or index array
    b: np.ndarray
    alpha2: float
    taken: bool


class Due(NamedTuple):
    """The measurements due at one boundary, in processing order, as arrays: ``meas`` and
    ``taken`` of every one, and ``rows`` (:class:`lincov.engine.updates.Rows`) the taken ones'
    sensitivities and variances (the same numbers as the boundary's :class:`Event` list)."""

    meas: np.ndarray
    taken: np.ndarray
    rows: Rows


class MeasurementPlan:
    """Due measurements of every step, evaluated ahead chunk by chunk."""

    def __init__(self, problem: Problem, times: np.ndarray, compiler: Compiler):
        self.problem = problem
        self.times = times
        N = len(times) - 1
        # due[k] for boundary k, per schedule
        self.due = [due_boundaries(times, s) for s in problem.schedules]
        # processing order: schedules in Problem order, measurements within
        # a schedule in Problem order (SEMANTICS)
        order = []
        for si in range(len(problem.schedules)):
            order += [mi for mi, m in enumerate(problem.measurements) if m.schedule == si]
        for mi, m in enumerate(problem.measurements):
            if not 0 <= m.schedule < len(problem.schedules):
                raise ValueError(f"measurement {m.name} refers to schedule {m.schedule}, not in the Problem")
        self.order = order
        self.compiled = {}
        self.columns: dict[int, np.ndarray] = {}
        for mi in order:
            m = problem.measurements[mi]
            idx = np.asarray([i for i, _ in m.sensitivity], dtype=int)
            if idx.size and (idx.min() < 0 or idx.max() >= problem.n):
                raise ValueError(f"measurement {m.name}: sensitivity index outside the state vector")
            if len(set(idx.tolist())) != idx.size:
                raise ValueError(f"measurement {m.name}: repeated state index in its sensitivity")
            b = compiler.compile([e for _, e in m.sensitivity] + [m.variance], f"measurement {m.name}")
            c = compiler.compile([c.expr for c in m.constraints], f"constraints of {m.name}", dtype=bool) if m.constraints else None
            self.compiled[mi] = (_index(idx), b, c)
            self.columns[mi] = idx
        self.N = N
        # per schedule: its measurements in processing order, and those groups of them whose
        # sensitivity (and constraint) expressions share one compiled function, evaluated in one call
        self.members: list[list[int]] = [[mi for mi in order if problem.measurements[mi].schedule == si]
                                         for si in range(len(problem.schedules))]
        self.groups: list[list[list[int]]] = []
        for mis in self.members:
            by_fn: dict = {}
            for mi in mis:
                _, b, c = self.compiled[mi]
                by_fn.setdefault((id(b.fn), None if c is None else id(c.fn)), []).append(mi)
            self.groups.append(list(by_fn.values()))
        #: the widest sensitivity (the padded width of :meth:`chunk_due`'s rows)
        self.width = max((c.size for c in self.columns.values()), default=0)

    def _evaluate(self, k0: int, k1: int, signals):
        """Per due (schedule, measurement), in processing order: ``(mi, ks, bvals, a2, taken)``
        for the boundaries ks in k0+1 .. k1, bvals (len(ks), nnz)."""
        S = signals(k0 + 1, k1 + 1)
        tb = self.times[k0 + 1:k1 + 1]
        for si, sched in enumerate(self.problem.schedules):
            due = self.due[si]
            ks = due[(due > k0) & (due <= k1)]
            if ks.size == 0:
                continue
            cols = ks - (k0 + 1)
            t = tb[cols]
            Ss = S[:, cols]
            on = sensor_on(t, sched.off)
            got = {}  # mi -> (its values (nnz + 1, K), its constraints' conjunction or None)
            for group in self.groups[si]:
                bv = evaluate_group([self.compiled[mi][1] for mi in group], Ss, t)
                cfs = [self.compiled[mi][2] for mi in group]
                cv = None if cfs[0] is None else np.all(evaluate_group(cfs, Ss, t), axis=0)
                for g, mi in enumerate(group):
                    got[mi] = (bv[:, g], None if cv is None else cv[g])
            for mi in self.members[si]:
                m = self.problem.measurements[mi]
                vals, ok = got[mi]
                taken = on.copy()
                if ok is not None:
                    taken &= ok
                bvals = np.ascontiguousarray(vals[:-1].T)
                a2 = np.asarray(vals[-1], dtype=float)
                negative = taken & (a2 < 0)
                if negative.any():
                    j = int(np.flatnonzero(negative)[0])
                    raise NegativeVariance(float(t[j]), m.sensor, m.name, float(a2[j]), m.variance_source)
                yield mi, ks, bvals, a2, taken

    def chunk(self, k0: int, k1: int, signals) -> dict[int, list[Event]]:
        """Events at boundaries k0+1 .. k1 (the ends of steps k0 .. k1-1).

        ``signals(ka, kb)`` returns the boundary signals ``(n_sig, kb - ka)``."""
        per_step: dict[int, list[Event]] = {}
        for mi, ks, bvals, a2, taken in self._evaluate(k0, k1, signals):
            idx = self.compiled[mi][0]
            for j, k in enumerate(ks):
                per_step.setdefault(int(k), []).append(Event(mi, idx, bvals[j], float(a2[j]), bool(taken[j])))
        return per_step

    def chunk_due(self, k0: int, k1: int, signals) -> dict[int, Due]:
        """:meth:`chunk` as arrays: boundary -> :class:`Due` (the same measurements in the same
        order, built without a Python object per measurement)."""
        parts = list(self._evaluate(k0, k1, signals))
        if not parts:
            return {}
        ks = np.concatenate([p[1] for p in parts])
        M, w = ks.size, self.width
        # processing order within a boundary is the order of ``parts``: a stable sort by boundary keeps
        # it; every part's rows are written straight to their sorted places (``dest``), so each
        # boundary's rows are one contiguous range
        order = np.argsort(ks, kind="stable")
        dest = np.empty(M, dtype=np.intp)
        dest[order] = np.arange(M)
        meas = np.empty(M, dtype=np.intp)
        cols = np.zeros((M, w), dtype=np.intp)
        vals = np.zeros((M, w))
        nnz = np.empty(M, dtype=np.intp)
        a2 = np.concatenate([p[3] for p in parts])[order]
        taken = np.concatenate([p[4] for p in parts])[order]
        ks = ks[order]
        r = 0
        for mi, kk, bvals, _, _ in parts:
            q, c = kk.size, self.columns[mi]
            d = dest[r:r + q]
            meas[d] = mi
            cols[d, :c.size] = c
            vals[d, :c.size] = bvals
            nnz[d] = c.size
            r += q
        bounds = np.flatnonzero(np.diff(ks)) + 1
        out: dict[int, Due] = {}
        for s0, s1 in zip(np.concatenate(([0], bounds)), np.concatenate((bounds, [M]))):
            t = taken[s0:s1]
            sel = np.flatnonzero(t) + s0
            out[int(ks[s0])] = Due(meas[s0:s1], t, Rows(cols[sel], vals[sel], nnz[sel], a2[sel]))
        return out
