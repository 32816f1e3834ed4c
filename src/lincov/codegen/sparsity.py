"""How the printers walk the non-zeros of F and Q (ARCHITECTURE.md ``codegen/``).

Target-neutral plans that the C and Ada printers (:mod:`lincov.codegen.c`,
:mod:`lincov.codegen.ada`) lay out in their own syntax, so both programs
run the same loops in the same order (same arithmetic order, hence
bit-identical products):

* :func:`product_steps` - the rows of one F block in a product Y = F X
  (thesis 2.5.2): runs of diagonal-only rows become one loop;
* :func:`q_steps` - the entries of one Q block added to a matrix: runs of
  diagonal entries become one loop;
* :func:`active_runs` - the states whose rows of F or Q are not all zero, as runs
  of consecutive indices: the RK4 derivative F X + X F' + Q is zero outside their
  rows and columns, so the ``rk4`` step works on those entries only;
* :func:`panel_plan` - the row panels of the ``rk4`` step (components of F's
  coupling graph, runs of single states), the flat stage copies of F and Q, and
  :func:`copy_steps` / :func:`transpose_steps`, how the printers lay out the
  copies and the rows of X F';
* :func:`component_tables` - the lookup tables through which the ``stm``
  propagation multiplies only the diagonal blocks of Phi (the components of
  F's coupling graph, :func:`lincov.model.structure.components`).
"""
from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from lincov.codegen.model import Entry, ProductRow


@dataclass(frozen=True)
class DiagonalRun:
    """Indices ``first .. stop - 1`` (0-based) handled by one loop on the diagonal."""

    first: int
    stop: int


@dataclass(frozen=True)
class RowStep:
    """One row of Y = F X: ``Y[r] = sum F[r][c] X[c]`` (``+=`` when ``accumulate``)."""

    row: ProductRow
    accumulate: bool


def product_steps(rows, assigned: set[int]) -> Iterator[DiagonalRun | RowStep]:
    """The steps of Y = F X over ``rows`` (ProductRow, in order).

    Yields a DiagonalRun for at least 2 consecutive rows that have only
    their diagonal entry and are not yet written (``Y[i] = F[i][i] X[i]``),
    else a RowStep, accumulating when its row was written before.
    ``assigned`` (the rows written so far, shared across the blocks of one
    product) is updated."""
    rows = list(rows)
    k = 0
    while k < len(rows):
        r = rows[k]
        run = k  # a run of diagonal-only rows, all first written here: one loop
        while (run < len(rows) and rows[run].cols == (rows[run].row,) and rows[run].row not in assigned
               and rows[run].row == r.row + (run - k)):
            run += 1
        if run - k >= 2:
            a, b = r.row, rows[run - 1].row + 1
            assigned.update(range(a, b))
            yield DiagonalRun(a, b)
            k = run
            continue
        accumulate = r.row in assigned
        assigned.add(r.row)
        yield RowStep(r, accumulate)
        k += 1


def q_steps(entries) -> Iterator[DiagonalRun | Entry]:
    """The steps of ``out += Q`` over ``entries`` (Entry, upper triangle, in order).

    Yields a DiagonalRun for at least 3 consecutive diagonal entries (one
    loop), else the Entry (an off-diagonal one is added at
    both (row, col) and (col, row))."""
    ents = list(entries)
    k = 0
    while k < len(ents):
        en = ents[k]
        run = k
        while run < len(ents) and ents[run].row == ents[run].col == en.row + (run - k):
            run += 1
        if run - k >= 3:
            yield DiagonalRun(en.row, en.row + run - k)
            k = run
            continue
        yield en
        k += 1


def active_runs(n: int, product, q_blocks) -> tuple[tuple[int, int], ...]:
    """``((first, stop), ...)``: the runs of consecutive states (0-based, ``stop``
    excluded) that have a non-zero entry in their row of F (a row of the ProductBlocks
    ``product``) or in their row or column of Q (the MatrixBlocks ``q_blocks``).
    For the other states i and j, (F X + X F' + Q)[i][j] = 0 whatever X."""
    active = {r.row for pb in product for r in pb.rows}
    for blk in q_blocks:
        for en in blk.entries:
            active.update((en.row, en.col))
    runs: list[tuple[int, int]] = []
    for i in range(n):
        if i in active:
            if runs and runs[-1][1] == i:
                runs[-1] = (runs[-1][0], i + 1)
            else:
                runs.append((i, i + 1))
    return tuple(runs)


def inactive_runs(n: int, runs) -> tuple[tuple[int, int], ...]:
    """The runs of the states 0..n-1 that are not in ``runs`` (as :func:`active_runs`)."""
    out, at = [], 0
    for a, b in runs:
        if a > at:
            out.append((at, a))
        at = b
    if at < n:
        out.append((at, n))
    return tuple(out)


def component_tables(n: int, comps, base: int = 0) -> tuple[list[int], list[int], list[int]]:
    """``(comp_of, first, members)`` for the components ``comps`` of 0..n-1,
    indices counted from ``base`` (0 in C, 1 in Ada): ``comp_of[i]`` is the
    component of state i, the members of component c are
    ``members[first[c] - base .. first[c + 1] - base - 1]`` in order."""
    comp_of = [0] * n
    members, first = [], [base]
    for ci, comp in enumerate(comps):
        for i in comp:
            comp_of[i] = ci + base
        members.extend(i + base for i in comp)
        first.append(len(members) + base)
    return comp_of, first, members


# --------------------------------------------------------------------------
# Row panels of the rk4 step (routines.rk4_propagate)
# --------------------------------------------------------------------------
#: bytes of the panel arrays a panel of single states may fill (E's rows, X, Kacc, FX, FXT):
#: about a quarter of this machine class's 2 MB L2, so the four stages stay in cache
PANEL_BYTES = 512 * 1024


@dataclass(frozen=True)
class Segment:
    """Rows the rk4 step processes alike.  ``kind`` ``"block"``: one panel, a component of
    F's coupling graph (``rows`` its members in order; the printers unroll its rows of F X).
    ``kind`` ``"run"``: the consecutive single states ``rows`` (first .. stop - 1), each
    with F = its diagonal entry alone (``f0`` the flat index of the first one's, the others
    following) or no row of F (``f0`` None), Q = its diagonal entry alone (``q0`` likewise) or
    none; cut into panels of at most ``PlanPanels.height`` rows.  ``panels``: (first, stop)."""

    kind: str
    rows: tuple[int, ...]
    panels: tuple[int, int]
    f0: int | None = None
    q0: int | None = None


@dataclass(frozen=True)
class PanelPlan:
    """The row panels of one rk4 step (docs/CODEGEN.md "The rk4 step").

    ``f_entries`` / ``q_entries``: the possibly non-zero entries (row, col) of F and of Q's
    upper triangle, in the order of the flat stage copies (``f[k]`` = F[row][col]).
    ``recipe[i]``: row i of F X as groups of (col, k): the first group assigned, each other
    added (``+=``) as one sum, every group summed left to right (the products and the
    order of :func:`product_steps`).  ``q_terms[i]``: (j, k) for each Q entry at (i, j)
    or (j, i) (k its flat index), in the order the entries are added.  ``panels``: the
    global rows of each panel in order; ``segments`` the panels' segments."""

    n: int
    runs: tuple[tuple[int, int], ...]
    inactive_read: bool
    height: int
    f_entries: tuple[tuple[int, int], ...]
    q_entries: tuple[tuple[int, int], ...]
    recipe: dict
    q_terms: dict
    panels: tuple[tuple[int, ...], ...]
    segments: tuple[Segment, ...]

    def tables(self, base: int = 0) -> tuple[list[int], list[int], list[int]]:
        """``(pan_first, pan_row, pan_local)``: the positions of panel p's rows are
        ``pan_first[p] .. pan_first[p + 1] - 1``; at position q, ``pan_row[q]`` is the
        state and ``pan_local[q]`` its row in the panel arrays (indices from ``base``)."""
        first, rows, local = [base], [], []
        for pan in self.panels:
            rows.extend(r + base for r in pan)
            local.extend(range(base, len(pan) + base))
            first.append(len(rows) + base)
        return first, rows, local

    @property
    def max_rows(self) -> int:
        return max((len(p) for p in self.panels), default=0)

    def active(self) -> set[int]:
        return {i for a, b in self.runs for i in range(a, b)}


def panel_height(n: int) -> int:
    """Rows of a panel of single states: five panel arrays of n doubles a row within
    :data:`PANEL_BYTES`, between 4 and 64 rows."""
    return max(4, min(64, PANEL_BYTES // (5 * 8 * max(n, 1))))


def panel_plan(n: int, product, q_blocks, components, height: int | None = None) -> PanelPlan:
    """The row panels of the rk4 step for F's ProductBlocks ``product``, Q's MatrixBlocks
    ``q_blocks`` (upper entries) and F's coupling components ``components``.

    The stages visit the active rows (:func:`active_runs`), or every row when F has a
    non-zero column of an inactive state, so that F X reads rows of X the derivative never
    changes (``inactive_read``; the inactive rows then at the active columns only).
    Every row of F X lies in its component's rows, every row of X F' = (F X)' is a row of
    X times F' (X is exactly symmetric): a panel of whole components carries all four
    stages."""
    runs = active_runs(n, product, q_blocks)
    active = {i for a, b in runs for i in range(a, b)}
    read = any(c not in active for pb in product for r in pb.rows for c in r.cols)
    height = height or panel_height(n)
    f_entries: list[tuple[int, int]] = []
    recipe: dict[int, list] = {}
    assigned: set[int] = set()
    for pb in product:
        for step in product_steps(pb.rows, assigned):
            rows = ([ProductRow(i, (i,)) for i in range(step.first, step.stop)] if isinstance(step, DiagonalRun)
                    else [step.row])
            for r in rows:
                group = []
                for c in r.cols:
                    group.append((c, len(f_entries)))
                    f_entries.append((r.row, c))
                recipe.setdefault(r.row, []).append(tuple(group))
    q_entries: list[tuple[int, int]] = []
    q_terms: dict[int, list] = {}
    for blk in q_blocks:
        for en in blk.entries:
            k = len(q_entries)
            q_entries.append((en.row, en.col))
            q_terms.setdefault(en.row, []).append((en.col, k))
            if en.col != en.row:
                q_terms.setdefault(en.col, []).append((en.row, k))
    visited = set(range(n)) if read else active

    def single(i):
        """(f index or None, q index or None) of a state that a run may hold, else None."""
        rec, qt = recipe.get(i, []), q_terms.get(i, [])
        if i not in active or len(rec) > 1 or len(qt) > 1:
            return None
        if rec and rec[0] != ((i, rec[0][0][1]),):
            return None
        if qt and qt[0][0] != i:
            return None
        return (rec[0][0][1] if rec else None, qt[0][1] if qt else None)

    segments: list[Segment] = []
    panels: list[tuple[int, ...]] = []
    comps = sorted((tuple(i for i in c if i in visited) for c in components), key=lambda c: c[0] if c else n)
    pending: list[int] = []  # a run being gathered

    def close_run():
        if not pending:
            return
        f0, q0 = single(pending[0])
        p0 = len(panels)
        for a in range(0, len(pending), height):
            panels.append(tuple(pending[a:a + height]))
        segments.append(Segment("run", tuple(pending), (p0, len(panels)), f0, q0))
        pending.clear()

    for comp in comps:
        if not comp:
            continue
        s = single(comp[0]) if len(comp) == 1 else None
        if s is not None:
            if pending:
                prev = pending[-1]
                step = len(pending)
                f0, q0 = single(pending[0])
                if not (comp[0] == prev + 1 and (s[0] is None) == (f0 is None) and (s[1] is None) == (q0 is None)
                        and (f0 is None or s[0] == f0 + step) and (q0 is None or s[1] == q0 + step)):
                    close_run()
            pending.append(comp[0])
            continue
        close_run()
        panels.append(comp)
        segments.append(Segment("block", comp, (len(panels) - 1, len(panels))))
    close_run()
    return PanelPlan(n, runs, read, height, tuple(f_entries), tuple(q_entries),
                     {i: tuple(g) for i, g in recipe.items()}, {i: tuple(t) for i, t in q_terms.items()},
                     tuple(panels), tuple(segments))


@dataclass(frozen=True)
class CopyRun:
    """Stage-copy entries ``k0 .. k0 + stop - first - 1`` are the diagonal entries of the
    states ``first .. stop - 1``: one loop."""

    k0: int
    first: int
    stop: int


def copy_steps(entries) -> Iterator[CopyRun | tuple[int, int, int]]:
    """How ``stage_FQ`` copies the flat ``entries`` ((row, col) in order, as
    :attr:`PanelPlan.f_entries`): a CopyRun for 3 or more consecutive diagonal entries
    of consecutive states, else ``(k, row, col)``."""
    k = 0
    while k < len(entries):
        r, c = entries[k]
        run = k
        while run < len(entries) and entries[run] == (r + run - k, r + run - k):
            run += 1
        if run - k >= 3:
            yield CopyRun(k, r, r + run - k)
            k = run
            continue
        yield (k, r, c)
        k += 1


@dataclass(frozen=True)
class TransposeStep:
    """One step of a panel row l of X F' (``FXTP[l][j]`` for F's row j), over the active
    states in order.  ``kind`` ``"diag"``: the states ``first .. stop - 1`` (3 or more)
    whose F row is their diagonal entry alone, at flat indices ``k0 + (j - first)``:
    ``FXTP[l][j] = f[k0 + j - first] * XP[l][j]``, one loop; ``"zeros"``: the states
    ``first .. stop - 1`` without a row of F (``FXTP[l][j] = 0``; a loop if 3 or more);
    ``"row"``: state ``first`` with the groups ``recipe`` (:attr:`PanelPlan.recipe`)."""

    kind: str
    first: int
    stop: int
    k0: int = 0
    recipe: tuple = ()


def panel_chain(segments, parts):
    """The branches of a printer's ``if ... else if`` over panel numbers: ``(segment, lines,
    first, stop, below)`` for each segment with lines, ``below`` True when every panel below
    ``first`` is ruled out by the branches before, so ``p < stop`` alone selects the segment.
    A branch from a panel above the ones ruled out leaves those in between open."""
    covered = 0
    for sg, lines in zip(segments, parts):
        if not lines:
            continue
        lo, hi = sg.panels
        yield sg, lines, lo, hi, lo == covered
        if lo == covered:
            covered = hi


def transpose_steps(plan: PanelPlan) -> Iterator[TransposeStep]:
    """The steps of a panel row of X F' (``lyapunov``'s FXTP) for ``plan``."""
    rows = sorted(plan.active())

    def diag_k(i):
        rec = plan.recipe.get(i)
        if rec and len(rec) == 1 and len(rec[0]) == 1 and rec[0][0][0] == i:
            return rec[0][0][1]
        return None

    a = 0
    while a < len(rows):
        i = rows[a]
        k = diag_k(i)
        b = a + 1
        if k is not None:
            while b < len(rows) and rows[b] == i + b - a and diag_k(rows[b]) == k + b - a:
                b += 1
            if b - a >= 3:
                yield TransposeStep("diag", i, i + b - a, k)
                a = b
                continue
            yield TransposeStep("row", i, i + 1, recipe=plan.recipe[i])
            a += 1
            continue
        if not plan.recipe.get(i):
            while b < len(rows) and rows[b] == i + b - a and not plan.recipe.get(rows[b]):
                b += 1
            yield TransposeStep("zeros", i, i + b - a)
            a = b
            continue
        yield TransposeStep("row", i, i + 1, recipe=plan.recipe[i])
        a += 1
