"""F and Q of a Problem as numeric, structure-aware buffers (thesis 2.5.2, 4.4.1).

The Problem gives F and Q as lists of non-zero blocks.  Here they become:

* F by *coupled components*: the states linked by an off-diagonal F entry
  (union-find over the entries) form one component, and F is block-diagonal
  over the components after a permutation (thesis figure 2-2).  A component
  of one state (a first-order Gauss-Markov error term, thesis 2.5.2) is kept
  in a diagonal vector; every larger component holds a small dense matrix
  (neighbouring small components are merged into one dense block when that
  is cheaper than separate products: :func:`merge_neighbours`).
  ``F @ E`` is then ``diag * E`` plus one small product per component, with
  no dense n^3 work when F is block-diagonal.  When every component fits in
  one of n/m equal diagonal tiles (:func:`tile_size`; a constellation's
  satellites, one tile each) and that costs fewer multiply-adds, F is also
  kept as a stack of m x m tiles and ``F @ E`` is one batched product.
* Q as a dense (n, n) array (it is only ever added, O(n^2)).

Constant entries are written once; time-varying entries (those depending on
a signal or on t) are compiled with ``sympy.lambdify`` once and evaluated
for many stage times at a time (:meth:`Dynamics.evaluate`), then written
into the buffers stage by stage (:meth:`Dynamics.set_stage`).
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from lincov.engine.expressions import Compiler
from lincov.model import structure
from lincov.model.problem import Block, Problem


def _entries(blocks: tuple[Block, ...], n: int, what: str) -> dict[tuple[int, int], sp.Basic]:
    """Non-zero entries of a block list; overlapping blocks add."""
    out: dict[tuple[int, int], sp.Basic] = {}
    for b in blocks:
        m, k = b.expr.shape
        if b.row0 < 0 or b.col0 < 0 or b.row0 + m > n or b.col0 + k > n:
            raise ValueError(f"{what} block {b.label or ''} at ({b.row0}, {b.col0}) of shape {m}x{k} leaves the {n}x{n} matrix")
        for i in range(m):
            for j in range(k):
                e = sp.sympify(b.expr[i, j])
                if e == 0:
                    continue
                key = (b.row0 + i, b.col0 + j)
                out[key] = out[key] + e if key in out else e
    return {k: v for k, v in out.items() if v != 0}


def _index(idx: np.ndarray):
    """A slice when the indices are consecutive (a view), else the index array."""
    if idx.size and np.all(np.diff(idx) == 1):
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


def components(n: int, pairs) -> list[np.ndarray]:
    """Connected components (sorted index arrays, sorted by first index) of
    the graph on 0..n-1 with an edge for every (i, j) pair, i != j
    (lincov.model.structure.components, as index arrays)."""
    return [np.asarray(g, dtype=int) for g in structure.components(n, pairs)]


#: merge neighbouring components while the extra multiply-adds of the merged
#: dense block stay below this (about the cost of one more small NumPy call)
MERGE_FLOPS = 20000


def merge_neighbours(units: list[np.ndarray], n: int) -> list[np.ndarray]:
    """Merge adjacent contiguous components into one dense block when the
    zeros it adds cost less than a separate product would (``MERGE_FLOPS``);
    the products are unchanged (added terms are exact zeros)."""
    out: list[np.ndarray] = []
    cur, cost = None, 0
    for u in sorted(units, key=lambda c: int(c[0])):
        contiguous = bool(np.all(np.diff(u) == 1))
        if (cur is not None and contiguous and bool(np.all(np.diff(cur) == 1)) and int(u[0]) == int(cur[-1]) + 1):
            m = cur.size + u.size
            if (m * m - cost - u.size * u.size) * n <= MERGE_FLOPS:
                cur = np.concatenate([cur, u])
                cost += u.size * u.size
                continue
        if cur is not None:
            out.append(cur)
        cur, cost = u, u.size * u.size
    if cur is not None:
        out.append(cur)
    return out


#: the largest tile of :func:`tile_size`
MAX_TILE = 32


def tile_size(units: list[np.ndarray], n: int) -> int | None:
    """The least m (2 <= m <= MAX_TILE, m dividing n, fewer than n) such that every unit (a
    component or a singleton with dynamics) lies inside one of the tiles ``[k m, (k + 1) m)``;
    None when there is none.  F is then block-diagonal over n/m equal m x m tiles, and ``F @ X``
    is one batched product (:meth:`Dynamics.times_matrix`)."""
    if not units:
        return None
    for m in range(2, min(MAX_TILE, n - 1) + 1):
        if n % m == 0 and all(int(u[0]) // m == int(u[-1]) // m for u in units):
            return m
    return None


def rows_with_diag(fent: dict, where: dict) -> bool:
    """Whether some singleton state has a diagonal F entry (kept in the diagonal vector)."""
    return any(i == j and i not in where for (i, j) in fent)


class Dynamics:
    """Numeric F and Q of a Problem, filled stage by stage."""

    def __init__(self, problem: Problem, compiler: Compiler):
        n = problem.n
        self.n = n
        fent = _entries(problem.F, n, "F")
        qent = _entries(problem.Q, n, "Q")
        #: Q's entries (i, j) and (j, i) are the same expression, so the same number at every
        #: stage: E + Q and every RK4 stage stay exactly symmetric (Propagator.rk4)
        self.q_exactly_symmetric = True
        for (i, j), e in qent.items():
            other = qent.get((j, i))
            if other is None or (not e.free_symbols and not other.free_symbols
                                 and abs(float(e) - float(other)) > 1e-12 * max(abs(float(e)), abs(float(other)))):
                raise ValueError(f"Q must be symmetric: entry ({i}, {j}) = {e} but ({j}, {i}) = {other or 0}")
            self.q_exactly_symmetric = self.q_exactly_symmetric and other == e
        has_diag = {i for (i, j) in fent if i == j}
        units = [c for c in components(n, fent.keys()) if c.size > 1 or int(c[0]) in has_diag]
        comps = merge_neighbours(units, n)
        # layout of the flat F buffer: diagonal vector first, then each
        # multi-state component's dense matrix (row-major)
        where = {}  # state -> (component number, local index)
        self.comps: list[tuple[object, np.ndarray]] = []
        offsets = []
        off = n
        multi = [c for c in comps if c.size > 1]
        for ci, c in enumerate(multi):
            for li, s in enumerate(c):
                where[int(s)] = (ci, li)
            offsets.append(off)
            off += c.size * c.size
        self.fbuf = np.zeros(off)
        self.diag = self.fbuf[:n]
        for ci, c in enumerate(multi):
            m = c.size
            view = self.fbuf[offsets[ci]:offsets[ci] + m * m].reshape(m, m)
            self.comps.append((_index(c), view))
        self.components = multi

        def fpos(i, j):
            if i == j and i not in where:
                return i
            ci, li = where[i]
            _, lj = where[j]
            return offsets[ci] + li * multi[ci].size + lj

        f_tv_pos, f_tv_expr = [], []
        for (i, j), e in sorted(fent.items()):
            p = fpos(i, j)
            if e.free_symbols:
                f_tv_pos.append(p)
                f_tv_expr.append(e)
            else:
                self.fbuf[p] = float(e)
        self.f_tv_pos = np.asarray(f_tv_pos, dtype=int)
        self.F_tv = compiler.compile(f_tv_expr, "F") if f_tv_expr else None

        # F as n/m equal diagonal tiles, when the units fit in them and the one batched product
        # costs fewer multiply-adds than the components' products plus a call each (MERGE_FLOPS)
        m = tile_size([np.sort(u) for u in units], n)
        comp_flops = sum(c.size * c.size for c in multi) * n + (n * n if rows_with_diag(fent, where) else 0)
        self.tile = None
        if m is not None and m * n * n <= comp_flops + MERGE_FLOPS * len(comps):
            self.tile = m
            self.tiles = np.zeros((n // m, m, m))
            flat = self.tiles.reshape(-1)

            def tpos(i, j):
                return (i // m) * m * m + (i % m) * m + (j % m)

            tv = []
            for (i, j), e in sorted(fent.items()):
                if e.free_symbols:
                    tv.append(tpos(i, j))
                else:
                    flat[tpos(i, j)] = float(e)
            self.tile_tv_pos = np.asarray(tv, dtype=int)  # the order of f_tv_pos

        # Q as its non-zero entries (flat positions i * n + j and values), dense only on demand
        # (:attr:`Q`): an n x n Q is mostly zeros and would be one more n^2 array per run
        q_pos, q_val, q_tv_sub, q_tv_expr = [], [], [], []
        for (i, j), e in sorted(qent.items()):
            if e.free_symbols:
                q_tv_sub.append(len(q_pos))
                q_tv_expr.append(e)
                q_val.append(0.0)
            else:
                q_val.append(float(e))
            q_pos.append(i * n + j)
        self.q_pos = np.asarray(q_pos, dtype=np.intp)
        self.q_val = np.asarray(q_val, dtype=float)
        q_tv_pos = q_tv_sub  # positions in q_val of the time-varying entries
        self.q_tv_pos = np.asarray(q_tv_pos, dtype=int)
        self.Q_tv = compiler.compile(q_tv_expr, "Q") if q_tv_expr else None
        self.constant = self.F_tv is None and self.Q_tv is None
        # singleton states with a diagonal F entry; rows without any F entry stay zero
        rows = sorted(i for (i, j) in fent if i == j and i not in where)
        self.diag_rows = _index(np.asarray(rows, dtype=int)) if rows else None

    # ------------------------------------------------------------- evaluation
    def evaluate(self, S: np.ndarray, t: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Time-varying F and Q entries at K stage times: ``(K, n_tv)`` each
        (row-major per stage, ready for :meth:`set_stage`), or None."""
        f = self.F_tv(S, t).T.copy() if self.F_tv is not None else None
        q = self.Q_tv(S, t).T.copy() if self.Q_tv is not None else None
        return f, q

    def set_stage(self, fvals: np.ndarray | None, qvals: np.ndarray | None) -> None:
        """Write one stage's time-varying values into F and Q."""
        if fvals is not None:
            self.fbuf[self.f_tv_pos] = fvals
            if self.tile is not None:
                self.tiles.reshape(-1)[self.tile_tv_pos] = fvals
        if qvals is not None:
            self.q_val[self.q_tv_pos] = qvals

    @property
    def Q(self) -> np.ndarray:
        """Q as a dense (n, n) array at the current stage (a new array)."""
        Q = np.zeros((self.n, self.n))
        Q.reshape(-1)[self.q_pos] = self.q_val
        return Q

    def add_Q(self, X: np.ndarray) -> None:
        """``X += Q`` at the current stage, entry by entry (X C-contiguous, (n, n))."""
        X.reshape(-1)[self.q_pos] += self.q_val

    # --------------------------------------------------------------- products
    def times_matrix(self, X: np.ndarray, out: np.ndarray) -> np.ndarray:
        """``out = F @ X`` using the block structure (thesis 2.5.2: diagonal
        blocks cost n^2, each coupled component m^2 n).  ``out`` must be a
        buffer used only for this product (zero-initialised): rows of states
        without dynamics are never written and stay zero.  With equal tiles (:func:`tile_size`)
        it is one batched product over them (the same sums, with the tiles' exact zeros)."""
        if self.tile is not None and out.flags.c_contiguous:
            n, m = self.n, self.tile
            np.matmul(self.tiles, X.reshape(n // m, m, n), out=out.reshape(n // m, m, n))
            return out
        r = self.diag_rows
        if isinstance(r, slice):
            np.multiply(self.diag[r][:, None], X[r], out=out[r])  # no n x n temporary
        elif r is not None:
            out[r] = self.diag[r][:, None] * X[r]
        for idx, Fc in self.comps:
            if isinstance(idx, slice):
                np.matmul(Fc, X[idx], out=out[idx])  # a row slice: a contiguous view
            else:
                out[idx] = Fc @ X[idx]
        return out

    def dense_F(self) -> np.ndarray:
        """F as a dense (n, n) array at the current stage (diagnostics, tests)."""
        F = np.diag(self.diag.copy())
        for c, (_, Fc) in zip(self.components, self.comps):
            F[np.ix_(c, c)] = Fc
        return F
