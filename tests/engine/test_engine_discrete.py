"""Phi and Qd of the ``stm`` step (engine/propagation.py ``Propagator.discrete``).

References: Van Loan's block method with SciPy's ``expm`` (C. F. Van Loan,
"Computing integrals involving the matrix exponential", IEEE TAC 1978):
``expm([[-F, Q], [0, F']] h) = [[., C12], [0, C22]]``, ``Phi = C22'``,
``Qd = Phi C12``, exact for constant F and Q; and, for a time-varying F and Q,
SciPy's DOP853 (rtol 1e-13) on ``Phi' = F Phi``, ``Qd' = F Qd + Qd F' + Q``.
"""
import numpy as np
import pytest
import scipy.linalg
import sympy as sp
from scipy.integrate import solve_ivp

import problems as P
from lincov.engine.propagation import Propagator
from lincov.engine.stepping import Stepper
from lincov.model.problem import State, StateGroup

NONE = (None, None)


def orbit_markov_clock() -> P.Problem:
    """Orbit-like F (the point-mass gravity gradient at a LEO point, frozen) with a
    Markov acceleration bias (tau 60 s) driving v, a clock (bias, drift: random walk
    plus white frequency noise), and a lone Markov state (tau 30 s) whose noise is
    correlated with the clock drift's."""
    r = np.array([6778e3, 1000e3, 500e3])
    G = np.asarray(P.gravity_gradient(sp.Matrix(r)), dtype=float)
    states = (P.vector_states("sat.r", "m") + P.vector_states("sat.v", "m/s") + P.vector_states("sat.ab", "m/s^2")
              + [State("clk.b", "s"), State("clk.d", "1"), State("mk", "m")])
    groups = [StateGroup("sat.r", 0, 3, "sat", "r"), StateGroup("sat.v", 3, 6, "sat", "v"),
              StateGroup("sat.ab", 6, 9, "sat", "ab"), StateGroup("clk.b", 9, 10, "clk", "b"),
              StateGroup("clk.d", 10, 11, "clk", "d"), StateGroup("mk", 11, 12, "mk", "mk")]
    tau_a, sig_a, tau_m, sig_m = 60.0, 1e-6, 30.0, 2.0
    qd, qm = 1e-20, 2 * sig_m**2 / tau_m
    F = [P.block(0, 3, np.eye(3)), P.block(3, 0, G), P.block(3, 6, np.eye(3)),
         P.block(6, 6, -np.eye(3) / tau_a), P.block(9, 10, [[1.0]]), P.block(11, 11, [[-1.0 / tau_m]])]
    c = 0.5 * np.sqrt(qd * qm)  # correlation 0.5 between the clock drift's and the Markov state's noise
    Q = [P.block(3, 3, 1e-10 * np.eye(3)), P.block(6, 6, 2 * sig_a**2 / tau_a * np.eye(3)),
         P.block(9, 9, [[1e-22, 0.0, 0.0], [0.0, qd, c], [0.0, c, qm]])]
    return P.problem("orbit_markov_clock", states, groups, F=F, Q=Q, P0=np.eye(12),
                     sim=P.simulation(600.0, 10.0, integrator="stm"))


def dense(problem):
    n = problem.n
    F, Q = np.zeros((n, n)), np.zeros((n, n))
    for M, blocks in ((F, problem.F), (Q, problem.Q)):
        for b in blocks:
            m, k = b.expr.shape
            M[b.row0:b.row0 + m, b.col0:b.col0 + k] += np.asarray(b.expr, dtype=float)
    return F, Q


def as_dense(prop: Propagator, phi_diag, phis):
    Phi = np.diag(phi_diag)
    for c, Pc in zip(prop.dyn.components, phis):
        Phi[np.ix_(c, c)] = Pc
    return Phi


def van_loan(F, Q, h):
    n = F.shape[0]
    C = scipy.linalg.expm(np.block([[-F, Q], [np.zeros((n, n)), F.T]]) * h)
    Phi = C[n:, n:].T
    return Phi, Phi @ C[:n, n:]


def correlation_min_eig(M):
    d = np.sqrt(np.diag(M))
    return np.linalg.eigvalsh(M / np.outer(d, d)).min()


@pytest.mark.parametrize("h", [1.0, 10.0, 60.0, 300.0, 600.0])
def test_phi_and_qd_match_van_loan_at_every_step_size(h):
    problem = orbit_markov_clock()
    prop = Stepper(problem).prop
    phi_diag, phis, Qd = prop.discrete(h, NONE, NONE, NONE)
    Phi = as_dense(prop, phi_diag, phis)
    Phi_ref, Qd_ref = van_loan(*dense(problem), h)
    # Phi entrywise, relative to the size of its row (units differ by row)
    scale = np.abs(Phi_ref).max(axis=1, keepdims=True)
    assert np.max(np.abs(Phi - Phi_ref) / scale) < 1e-12
    # Qd entrywise relative to sqrt(Qd_ii Qd_jj) (the correlation scale); at 600 s the
    # reference's own block expm(-F h) grows like exp(h / tau) = e^20 and limits its accuracy
    d = np.sqrt(np.diag(Qd_ref))
    assert np.max(np.abs(Qd - Qd_ref) / np.outer(d, d)) < 1e-10
    assert np.array_equal(Qd, Qd.T)
    assert correlation_min_eig(Qd) > -1e-12  # PSD (the exact Qd is positive definite here)


def test_rk4_started_from_zero_is_not_a_covariance_at_coarse_steps():
    # Why Qd is not the rk4 step from E = 0 (the former stm): for the tau = 30 s Markov state
    # at h = 600 s that step gives q h (1 + x/2 + x^2/6 + x^3/24), x = -2 h / tau = -40: negative.
    problem = orbit_markov_clock()
    prop = Stepper(problem).prop
    Qd = np.zeros((problem.n, problem.n))
    prop.rk4(Qd, 600.0, NONE, NONE, NONE)
    x = -2 * 600.0 / 30.0
    assert Qd[11, 11] == pytest.approx(2 * 4.0 / 30.0 * 600.0 * (1 + x / 2 + x * x / 6 + x**3 / 24), rel=1e-12)
    assert Qd[11, 11] < 0


def _one_step_reference(problem, h):
    n = problem.n
    t = P.T

    def lamb(blocks):
        M = sp.zeros(n, n)
        for b in blocks:
            m, k = b.expr.shape
            M[b.row0:b.row0 + m, b.col0:b.col0 + k] += b.expr
        return sp.lambdify(t, M, "numpy")

    Ff, Qf = lamb(problem.F), lamb(problem.Q)

    def rhs(tt, y):
        Phi, Qd = y[:n * n].reshape(n, n), y[n * n:].reshape(n, n)
        F = np.asarray(Ff(tt), dtype=float)
        return np.concatenate([(F @ Phi).ravel(), (F @ Qd + Qd @ F.T + np.asarray(Qf(tt), dtype=float)).ravel()])

    y0 = np.concatenate([np.eye(n).ravel(), np.zeros(n * n)])
    sol = solve_ivp(rhs, (0.0, h), y0, method="DOP853", rtol=1e-13, atol=1e-16)
    return sol.y[:n * n, -1].reshape(n, n), sol.y[n * n:, -1].reshape(n, n)


def test_time_varying_step_is_fourth_order():
    # The oscillator's F(t) and Q(t) vary within the step: the Magnus step's local error in
    # Phi and in Qd is O(h^5), so halving h divides it by ~32.
    errs_phi, errs_qd = [], []
    for h in (0.2, 0.1, 0.05):
        problem = P.oscillator(dt=h, end=h, integrator="stm")
        st = Stepper(problem)
        (_, stages, _), = list(st.steps())
        phi_diag, phis, Qd = st.prop.discrete(h, *stages)
        Phi = as_dense(st.prop, phi_diag, phis)
        Phi_ref, Qd_ref = _one_step_reference(problem, h)
        errs_phi.append(np.max(np.abs(Phi - Phi_ref)))
        errs_qd.append(np.max(np.abs(Qd - Qd_ref)))
    for errs in (errs_phi, errs_qd):
        orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
        assert np.all((orders > 4.5) & (orders < 5.5)), (orders, errs)
