"""Compile a Problem's SymPy expressions into vectorised NumPy functions.

Every time-varying quantity of a Problem (F and Q entries, sensitivities,
variances, constraints) is a SymPy expression over the nominal signals and
the time symbol ``t`` (``lincov.model.problem``).  The engine evaluates them
for many times at once: signals come as a ``(n_signals, K)`` array, times as
``(K,)``, and a compiled group of expressions returns ``(len(exprs), K)``.

Expressions are compiled once with ``sympy.lambdify`` (common subexpressions
shared, ``cse=True``).  Groups with the same structure up to a renaming of
their signals (the same sensor definition bound to different bodies) share
one compiled function: the cache key is the expressions with their symbols
replaced, in the order of a first visit, by positional placeholders.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from lincov.model.problem import T, Problem


def _structure(e: sp.Basic, pos: dict, memo: dict):
    """A hashable description of an expression tree, symbols by position: ``pos`` maps each
    symbol met to its number, given in the order of a first visit (SymPy's ``args`` order is
    canonical, so equal trees up to a renaming number their symbols alike)."""
    got = memo.get(e)
    if got is not None:
        return got
    if e.is_Symbol:
        k = pos.get(e)
        if k is None:
            k = pos[e] = len(pos)
        out = ("S", k)
    elif e.is_Float:
        out = ("F", e._mpf_)
    elif e.is_Rational:
        out = ("Q", e.p, e.q)
    elif not e.args:
        out = ("A", type(e).__name__, str(e))
    else:
        out = (type(e).__name__,) + tuple(_structure(a, pos, memo) for a in e.args)
    memo[e] = out
    return out


class Compiler:
    """Compiles expression groups against one Problem's signal list."""

    def __init__(self, problem: Problem):
        self.signal_row: dict[sp.Symbol, int] = {s.symbol: i for i, s in enumerate(problem.signals)}
        self.signal_by_name: dict[str, int] = {str(s.symbol): i for i, s in enumerate(problem.signals)}
        self._cache: dict[tuple, object] = {}

    def _row(self, sym: sp.Symbol) -> int | None:
        """Signal row of a symbol, ``-1`` for the time symbol."""
        if sym in self.signal_row:
            return self.signal_row[sym]
        name = str(sym)
        if name in self.signal_by_name:
            return self.signal_by_name[name]
        if sym == T or name == str(T):
            return -1
        return None

    def compile(self, exprs: Sequence[sp.Basic], what: str = "expression", dtype=float) -> "Compiled":
        exprs = [e if isinstance(e, sp.Basic) else sp.sympify(e) for e in exprs]
        # cache key: the tree with each symbol replaced by its number (a plain traversal, which
        # also finds the free symbols: printing or rebuilding the expressions is slow)
        pos: dict = {}
        memo: dict = {}
        text = tuple(_structure(e, pos, memo) for e in exprs)
        syms = list(pos)  # the arguments, in the order of their numbers
        rows = []
        for s in syms:
            r = self._row(s)
            if r is None:
                raise ValueError(
                    f"{what} uses {s}, which is neither a nominal signal of the Problem nor t; "
                    f"the formulation must list every signal it uses in Problem.signals"
                )
            rows.append(r)
        key = (text, np.dtype(dtype).str)
        fn = self._cache.get(key)
        if fn is None:
            places = sp.symbols(f"x0:{len(syms)}", real=True) if syms else ()
            mapping = dict(zip(syms, places))
            with sp.evaluate(False):  # renaming only: no re-simplification
                canon = [e.xreplace(mapping) for e in exprs]
                fn = sp.lambdify(list(places), canon, modules="numpy", cse=True)
            self._cache[key] = fn
        return Compiled(fn, np.asarray(rows, dtype=int), len(exprs), dtype)


class Compiled:
    """A compiled expression group: ``c(S, t) -> (len(exprs), K)``."""

    def __init__(self, fn, rows: np.ndarray, size: int, dtype):
        self.fn = fn
        self.rows = rows
        self.size = size
        self.dtype = dtype

    def __call__(self, S: np.ndarray, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        K = t.shape[0]
        args = [t if r < 0 else S[r] for r in self.rows]
        with np.errstate(all="ignore"):
            vals = self.fn(*args)
        out = np.empty((self.size, K), dtype=self.dtype)
        for i, v in enumerate(vals):
            out[i] = v  # broadcasts constants
        return out


def evaluate_group(group: Sequence[Compiled], S: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``np.stack([c(S, t) for c in group], axis=1)``, ``(size, len(group), K)``, in one call of
    their shared function: the groups of ``group`` share ``fn`` (:meth:`Compiler.compile` gives
    groups of one structure the same function) and take their signals as rows of (g, K) arrays.
    The function is elementwise, so every value is the one its own call gives."""
    first = group[0]
    t = np.asarray(t, dtype=float)
    K, g = t.shape[0], len(group)
    rows = np.array([c.rows for c in group], dtype=int).reshape(g, -1)
    args = [np.broadcast_to(t, (g, K)) if r < 0 else S[rows[:, p]] for p, r in enumerate(first.rows)]
    with np.errstate(all="ignore"):
        vals = first.fn(*args)
    out = np.empty((first.size, g, K), dtype=first.dtype)
    for i, v in enumerate(vals):
        out[i] = v  # broadcasts constants
    return out
