"""The rk4 step by row panels (routines.rk4_propagate, codegen/sparsity.panel_plan) gives
the numbers of the whole-matrix step bit for bit.

Reference: the rk4 step written here with NumPy on whole matrices, the way the programs
computed it before the panels (docs/CODEGEN.md "The rk4 step"): FX = F X row by row with
the products of each row of F in the order of its product (F's blocks in order, each row
of a block one sum left to right, a later block's sum added to it), + Q/2 at (i, j) and
(j, i) for each entry of Q's upper triangle, FXT = FX', k = FX + FXT, and the classical RK4
stages (thesis figure 4-23): Kacc = k1, X = E + h k1; Kacc += 2 k2, X = E + h k2; Kacc +=
2 k3, X = E + dt k3; E += dt/6 (Kacc + k4).  With constant F and Q (exact literals in the
program) and no measurements, the program's covariance at the requested times must equal
it in every bit; the reference itself is held to the plain F X + X F' + Q RK4 (1e-12)."""
from __future__ import annotations

import numpy as np
import pytest

from codegen_support import HERE, compile_all, load_module, needs_cc
from lincov.codegen import generate, sparsity
from lincov.codegen.model import build
from lincov.codegen.program import run_program
from lincov.results.binary import read_binary

P = load_module(HERE / "codegen_problems.py", "codegen_problems")


def _whole_matrix_step(model, F, Q, E, dt):
    def lyapunov(X):
        FX = np.zeros_like(X)
        assigned: set[int] = set()
        for pb in model.F_product:
            for step in sparsity.product_steps(pb.rows, assigned):
                if isinstance(step, sparsity.DiagonalRun):
                    for i in range(step.first, step.stop):
                        FX[i] = F[i, i] * X[i]
                    continue
                r = step.row
                s = F[r.row, r.cols[0]] * X[r.cols[0]]
                for c in r.cols[1:]:
                    s = s + F[r.row, c] * X[c]
                FX[r.row] = FX[r.row] + s if step.accumulate else s
        for blk in model.Q_blocks:
            for en in blk.entries:
                FX[en.row, en.col] += 0.5 * Q[en.row, en.col]
                if en.row != en.col:
                    FX[en.col, en.row] += 0.5 * Q[en.row, en.col]
        return FX + FX.T

    h = dt / 2.0
    k = lyapunov(E)
    K, X = k, E + h * k
    k = lyapunov(X)
    K, X = K + 2.0 * k, E + h * k
    k = lyapunov(X)
    K, X = K + 2.0 * k, E + dt * k
    k = lyapunov(X)
    return E + dt / 6.0 * (K + k)


def _dense_step(F, Q, E, dt):
    def f(X):
        return F @ X + X @ F.T + Q

    k1 = f(E)
    k2 = f(E + dt / 2 * k1)
    k3 = f(E + dt / 2 * k2)
    k4 = f(E + dt * k3)
    return E + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


@needs_cc
@pytest.mark.parametrize("read", [True, False])
def test_panels_give_the_whole_matrix_step_bit_for_bit(read, monkeypatch, tmp_path):
    """codegen_problems.panels: a non-contiguous component with sums added to sums, runs of
    single states cut into panels of 4 rows (PANEL_BYTES made tiny), Q between components,
    an inactive state read by F (``read``: every row visited) or mirrored."""
    monkeypatch.setattr(sparsity, "PANEL_BYTES", 1)
    problem = P.panels(read, measured=False, varying=False)
    model = build(problem)
    plan = sparsity.panel_plan(model.n, model.F_product, model.Q_blocks, model.F_components)
    assert plan.height == 4 and plan.inactive_read == read
    assert (0, 3, 5, 6) in plan.panels if read else (0, 3, 5) in plan.panels
    assert (9, 10, 11, 12) in plan.panels and (13, 14) in plan.panels
    (d,) = compile_all([generate(problem)])
    run_program(d, tmp_path / "r.bin")
    rc = read_binary(tmp_path / "r.bin")

    n = model.n
    F, Q = np.zeros((n, n)), np.zeros((n, n))
    for blocks, M in ((model.F_blocks, F), (model.Q_blocks, Q)):
        for blk in blocks:
            for en in blk.entries:
                M[en.row, en.col] = float(en.expr)
    E = model.P0.copy()
    times = problem.simulation.times()
    want = {}
    Ed = E.copy()
    for t0, t1 in zip(times, times[1:]):
        E = _whole_matrix_step(model, F, Q, E, t1 - t0)
        Ed = _dense_step(F, Q + np.triu(Q, 1).T, Ed, t1 - t0)
        want[float(t1)] = E.copy()
    np.testing.assert_allclose(E, Ed, rtol=1e-12, atol=1e-12)
    assert list(rc.covariance_times) == [12.0, 24.0]
    for t in rc.covariance_times:
        got = rc.covariance(t)
        assert np.array_equal(got, want[float(t)]), f"t = {t}: max |diff| {np.max(np.abs(got - want[float(t)]))}"
        assert np.array_equal(got, got.T)


def test_panel_chain_leaves_a_skipped_panel_open():
    """The printers' ``if (p < stop) ... else if`` over the segments (sparsity.panel_chain): a
    segment without lines is skipped, and a branch from above the panels already ruled out
    (``p >= 2 && p < 3``) does not rule out the skipped panel 1, so the next branch cannot be
    ``p < 4`` alone (which panel 1 would take: the bug this guards against)."""
    from lincov.codegen.sparsity import Segment, panel_chain

    segs = [Segment("block", (0,), (0, 1)), Segment("block", (1,), (1, 2)),
            Segment("block", (2,), (2, 3)), Segment("block", (3,), (3, 4))]
    got = [(lo, hi, below) for _, _, lo, hi, below in panel_chain(segs, [["a"], [], ["c"], ["d"]])]
    assert got == [(0, 1, True), (2, 3, False), (3, 4, False)]
    got = [(lo, hi, below) for _, _, lo, hi, below in panel_chain(segs, [["a"], ["b"], [], ["d"]])]
    assert got == [(0, 1, True), (1, 2, True), (3, 4, False)]
