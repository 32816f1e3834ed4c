"""Order of accuracy of the covariance propagators on a time-varying F."""
import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

import problems as P
from lincov.engine import run
from lincov.engine.dynamics import Dynamics
from lincov.engine.expressions import Compiler


def _reference(problem, t_end):
    # Reference: SciPy's DOP853 (rtol 1e-13) on the vectorised Lyapunov equation
    # E' = F(t) E + E F(t)' + Q(t), with F and Q lambdified directly from the Problem's blocks.
    n = problem.n
    t = P.T

    def dense(blocks):
        M = sp.zeros(n, n)
        for b in blocks:
            m, k = b.expr.shape
            M[b.row0:b.row0 + m, b.col0:b.col0 + k] += b.expr
        return sp.lambdify(t, M, "numpy")

    Ff, Qf = dense(problem.F), dense(problem.Q)

    def rhs(tt, y):
        E = y.reshape(n, n)
        F = np.asarray(Ff(tt), dtype=float)
        return (F @ E + E @ F.T + np.asarray(Qf(tt), dtype=float)).ravel()

    sol = solve_ivp(rhs, (0.0, t_end), problem.P0.ravel(), method="DOP853", rtol=1e-13, atol=1e-15)
    return sol.y[:, -1].reshape(n, n)


def _order(integrator):
    end = 4.0
    ref = np.diag(_reference(P.oscillator(end=end), end))
    errs = []
    for dt in (0.05, 0.025, 0.0125):
        res = run(P.oscillator(dt=dt, end=end, integrator=integrator))
        errs.append(np.max(np.abs(res.variance[-1] - ref) / ref))
    return np.log2(np.array(errs[:-1]) / np.array(errs[1:])), errs


def test_rk4_converges_at_fourth_order():
    orders, errs = _order("rk4")
    assert errs[-1] < 1e-6  # and far above the reference error (rtol 1e-13)
    assert np.all((orders > 3.5) & (orders < 4.5)), (orders, errs)


def test_stm_converges_at_fourth_order():
    orders, errs = _order("stm")
    assert np.all((orders > 3.5) & (orders < 4.5)), (orders, errs)


def test_stm_and_rk4_differ_by_order_dt5_over_one_step():
    # Reference: both are fourth-order one-step methods of the same equation, so one step
    # from the same E differs by O(dt^5): halving dt divides the difference by ~32.
    diffs = []
    for dt in (0.2, 0.1, 0.05):
        a = run(P.oscillator(dt=dt, end=dt, integrator="rk4")).variance[-1]
        b = run(P.oscillator(dt=dt, end=dt, integrator="stm")).variance[-1]
        diffs.append(np.max(np.abs(a - b)))
    orders = np.log2(np.array(diffs[:-1]) / np.array(diffs[1:]))
    assert np.all((orders > 4.5) & (orders < 5.5)), (orders, diffs)


def test_block_structured_product_equals_dense_product():
    # Reference: the dense F assembled from the Problem's blocks, times a random matrix.
    prob = P.double_integrator(bias=(3.0, True))
    r0, v0 = P.circular_orbit()
    orb = P.orbiter(r0, v0, end=20.0)
    rng = np.random.default_rng(1)
    for problem in (prob, P.oscillator(), orb):
        dyn = Dynamics(problem, Compiler(problem))
        S = rng.normal(size=(len(problem.signals), 1)) * 7e6 + 1.0
        fv, qv = dyn.evaluate(S, np.array([0.7]))
        dyn.set_stage(None if fv is None else fv[0], None if qv is None else qv[0])
        n = problem.n
        F = np.zeros((n, n))
        subs = {s.symbol: S[i, 0] for i, s in enumerate(problem.signals)}
        subs[P.T] = 0.7
        for b in problem.F:
            m, k = b.expr.shape
            F[b.row0:b.row0 + m, b.col0:b.col0 + k] += np.array(b.expr.subs(subs), dtype=float)
        X = rng.normal(size=(n, n))
        np.testing.assert_allclose(dyn.times_matrix(X, np.zeros((n, n))), F @ X, rtol=1e-13, atol=1e-300)
        np.testing.assert_allclose(dyn.dense_F(), F, rtol=1e-13)


def test_components_follow_the_coupling():
    # The bias of the double integrator is uncoupled: a diagonal (here zero) entry, not in a component.
    prob = P.double_integrator(bias=(3.0, True))
    dyn = Dynamics(prob, Compiler(prob))
    assert [c.tolist() for c in dyn.components] == [[0, 1]]


def test_merged_components_give_the_dense_product():
    # Reference: the dense F.  Layout: [0, 1] coupled, 2 Gauss-Markov, 3 without dynamics,
    # [4, 5] coupled (time-varying), 6 Gauss-Markov: merged or not, F X must not change.
    from lincov.engine.dynamics import merge_neighbours
    from lincov.model.problem import State

    states = [State(f"x[{k}]", "1") for k in range(7)]
    F = [P.block(0, 1, [[1.0]]), P.block(1, 0, [[-2.0, -0.1]]), P.block(2, 2, [[-0.5]]),
         P.block(4, 4, [[0.0, 1.0], [-1.0 - P.T, -0.2]]), P.block(6, 6, [[-0.01 * P.T]])]
    prob = P.problem("merge", states, [], F=F, Q=[], P0=np.eye(7), sim=P.simulation(1.0, 0.5))
    dyn = Dynamics(prob, Compiler(prob))
    fv, _ = dyn.evaluate(np.zeros((0, 1)), np.array([0.3]))
    dyn.set_stage(fv[0], None)
    Fd = np.zeros((7, 7))
    Fd[0, 1], Fd[1, 0], Fd[1, 1], Fd[2, 2] = 1.0, -2.0, -0.1, -0.5
    Fd[4, 5], Fd[5, 4], Fd[5, 5], Fd[6, 6] = 1.0, -1.3, -0.2, -0.003
    X = np.random.default_rng(2).normal(size=(7, 7))
    np.testing.assert_allclose(dyn.times_matrix(X, np.zeros((7, 7))), Fd @ X, rtol=1e-15)
    # merging: small neighbours merge, a large n keeps them apart
    units = [np.array([0, 1]), np.array([2]), np.array([4, 5]), np.array([6])]
    assert [u.tolist() for u in merge_neighbours(units, 7)] == [[0, 1, 2], [4, 5, 6]]
    assert [u.tolist() for u in merge_neighbours(units, 10**6)] == [[0, 1], [2], [4, 5], [6]]


def test_tiled_product_is_the_dense_product():
    # Reference: the dense F.  Units [0, 1], 2 (Gauss-Markov), [4, 5, 6] (time-varying), [8, 9]
    # and 11 (Gauss-Markov) all fit in tiles of 4 (12 = 3 x 4), so F X is one batched product over
    # three 4 x 4 tiles; it must equal the dense product and the per-component one.
    from lincov.engine.dynamics import tile_size
    from lincov.model.problem import State

    states = [State(f"x[{k}]", "1") for k in range(12)]
    F = [P.block(0, 1, [[1.0]]), P.block(1, 0, [[-2.0, -0.1]]), P.block(2, 2, [[-0.5]]),
         P.block(4, 5, [[1.0, 0.0], [0.0, 1.0]]), P.block(6, 4, [[-1.0 - P.T, -0.2, -0.3]]),
         P.block(8, 9, [[1.0]]), P.block(9, 8, [[-4.0]]), P.block(11, 11, [[-0.01 * P.T]])]
    prob = P.problem("tiles", states, [], F=F, Q=[], P0=np.eye(12), sim=P.simulation(1.0, 0.5))
    dyn = Dynamics(prob, Compiler(prob))
    assert dyn.tile == 4
    fv, _ = dyn.evaluate(np.zeros((0, 1)), np.array([0.3]))
    dyn.set_stage(fv[0], None)
    Fd = np.zeros((12, 12))
    Fd[0, 1], Fd[1, 0], Fd[1, 1], Fd[2, 2] = 1.0, -2.0, -0.1, -0.5
    Fd[4, 5], Fd[5, 6], Fd[6, 4], Fd[6, 5], Fd[6, 6] = 1.0, 1.0, -1.3, -0.2, -0.3
    Fd[8, 9], Fd[9, 8], Fd[11, 11] = 1.0, -4.0, -0.003
    X = np.random.default_rng(3).normal(size=(12, 12))
    tiled = dyn.times_matrix(X, np.full((12, 12), np.nan))  # every row written
    np.testing.assert_allclose(tiled, Fd @ X, rtol=1e-15, atol=1e-300)
    np.testing.assert_allclose(dyn.dense_F(), Fd, rtol=1e-15)
    dyn.tile = None  # the per-component product
    np.testing.assert_allclose(dyn.times_matrix(X, np.zeros((12, 12))), tiled, rtol=1e-15, atol=1e-300)
    # the tile rule: every unit inside one tile, m dividing n
    assert tile_size([np.array([0, 1]), np.array([3, 4, 5])], 6) == 3
    assert tile_size([np.array([0, 1]), np.array([2, 3, 4])], 6) is None  # 2..4 straddles two tiles of 3
    assert tile_size([np.array([0, 1]), np.array([1, 2])], 6) == 3
    assert tile_size([np.array([2, 3])], 7) is None
    assert tile_size([np.array([0, 1, 2])], 8) == 4
