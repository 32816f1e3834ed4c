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


def inactive_read(model, runs) -> bool:
    """True when F has a non-zero column of a state outside ``runs`` (as
    :func:`active_runs`): F X then reads rows of X that the derivative never changes."""
    active = {i for a, b in runs for i in range(a, b)}
    return any(c not in active for pb in model.F_product for r in pb.rows for c in r.cols)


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
