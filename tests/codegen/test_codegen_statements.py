"""The statement-level code model (lincov/codegen/statements.py) and the routines
built with it (lincov/codegen/routines.py).

The trees are run here by a small interpreter of the model (logical, 0-based
indices) and compared with NumPy: block-diagonal products with ``A @ X``, the
scalar updates with the closed forms of the thesis (2.3.2, 2.5.2) written with
dense NumPy matrices (optimal E - U U'/k, Joseph (I - w b') E (I - w b')' +
alpha2 w w', Shepperd, reduced).  The printed C and Ada of the same trees are
held to the numpy engine by the parity tests (test_codegen_parity.py,
test_ada_parity.py); here, their index arithmetic and parentheses."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lincov.codegen import statements as st
from lincov.codegen.routines import block_diagonal, rk4_propagate, scalar_update, stm_propagate
from lincov.codegen.sparsity import component_tables


class Machine:
    """Runs a :class:`statements.Function` on Python values (numpy arrays)."""

    def __init__(self, env: dict):
        self.env = env

    def index(self, i: st.Ix) -> int:
        b = i.base
        if b is None:
            base = 0
        elif isinstance(b, st.Lookup):
            base = int(self.env[b.table][self.index(b.index)])
        else:
            base = int(self.env[b.name])
        return base + i.offset

    def value(self, e):
        if isinstance(e, st.Lit):
            return float(e.value)
        if isinstance(e, st.BoolLit):
            return bool(e.value)
        if isinstance(e, (st.Var, st.BoolVar, st.Counter)):
            return self.env[e.name]
        if isinstance(e, st.Int):
            return int(e.value)
        if isinstance(e, st.Name):
            return self.env[e.name]
        if isinstance(e, st.Real):
            return float(self.env[e.counter.name] + e.offset)
        if isinstance(e, st.IxEq):
            return self.index(e.a) == self.index(e.b)
        if isinstance(e, st.Ref):
            return self.env[e.array][tuple(self.index(i) for i in e.indices)]
        if isinstance(e, st.Bin):
            a, b = self.value(e.a), self.value(e.b)
            if e.op == "+":
                return a + b
            if e.op == "-":
                return a - b
            return a * b if e.op == "*" else a / b
        if isinstance(e, st.Fn):
            args = [self.value(a) for a in e.args]
            builtin = {"sqrt": math.sqrt, "abs": abs, "pow": math.pow, "scale": math.ldexp, "isfinite": math.isfinite}
            return (builtin.get(e.name) or self.env[e.name])(*args)
        if isinstance(e, st.Cmp):
            a, b = self.value(e.a), self.value(e.b)
            return {">": a > b, ">=": a >= b, "<": a < b, "<=": a <= b, "==": a == b, "!=": a != b}[e.op]
        if isinstance(e, st.Logic):
            if e.op == "not":
                return not self.value(e.a)
            return (self.value(e.a) and self.value(e.b)) if e.op == "and" else (self.value(e.a) or self.value(e.b))
        if isinstance(e, st.Cond):
            return self.value(e.then) if self.value(e.cond) else self.value(e.orelse)
        raise TypeError(e)

    def run(self, stmts):
        for s in stmts:
            if isinstance(s, st.Assign):
                v = self.value(s.value)
                if isinstance(s.target, st.Ref):
                    self.env[s.target.array][tuple(self.index(i) for i in s.target.indices)] = v
                else:
                    self.env[s.target.name] = v
            elif isinstance(s, st.SetIndex):
                self.env[s.var.name] = self.index(s.value)
            elif isinstance(s, st.For):
                for k in range(self.index(s.lo), self.index(s.hi)):
                    self.env[s.var.name] = k
                    r = self.run(s.body)
                    if r is not None:
                        return r
            elif isinstance(s, st.If):
                r = self.run(s.then if self.value(s.cond) else s.orelse)
                if r is not None:
                    return r
            elif isinstance(s, st.Return):
                return ("return", self.value(s.value))
            elif isinstance(s, st.Call):
                self.env[s.name](*(self.env[a.name] if isinstance(a, st.Name) else
                                   a.value if isinstance(a, st.Int) else
                                   self.index(a) if isinstance(a, st.Ix) else self.value(a) for a in s.args))
            elif isinstance(s, st.Copy):
                self.env[s.dst][...] = 0.0 if s.src is None else self.env[s.src]
            elif isinstance(s, st.Increment):
                self.env[s.var.name] += 1
            elif isinstance(s, st.While):
                while self.value(s.cond):
                    self.run(s.body)
            elif isinstance(s, st.Count_For):
                lo, hi = (x if isinstance(x, int) else self.env[x.name] for x in (s.lo, s.hi))
                for k in (range(hi, lo - 1, -1) if s.reverse else range(lo, hi + 1)):
                    self.env[s.var.name] = k
                    self.run(s.body)
            elif isinstance(s, st.Comment):
                pass
            else:
                raise TypeError(s)
        return None

    def call(self, f: st.Function, **args):
        self.env.update(args)
        for lo in f.locals:  # in order: an initial value may read the parameters and earlier locals
            if lo.init is not None:
                self.env[lo.name] = self.value(lo.init)
        r = self.run(f.body)
        return None if r is None else r[1]


COMPS = ((0, 2, 5), (1,), (3, 4), (6,))
NS = 7


def _block_diag(rng):
    A = np.zeros((NS, NS))
    for c in COMPS:
        A[np.ix_(c, c)] = rng.normal(size=(len(c), len(c)))
    return A


def _env(**kw):
    comp_of, first, members = component_tables(NS, COMPS)
    return {"N": NS, "comp_of": comp_of, "comp_first": first, "comp_member": members, **kw}


def test_block_diagonal_routines_against_numpy():
    rng = np.random.default_rng(4)
    bd_mul, bd_mul_bd, bd_norm = block_diagonal()
    A, B, X = _block_diag(rng), _block_diag(rng), rng.normal(size=(NS, NS))
    Y = np.full((NS, NS), np.nan)
    Machine(_env()).call(bd_mul, A=A, Xm=X, Y=Y)
    np.testing.assert_allclose(Y, A @ X, rtol=1e-13, atol=1e-14)
    Y = np.zeros((NS, NS))
    Machine(_env()).call(bd_mul_bd, A=A, Xm=B, Y=Y)
    np.testing.assert_allclose(Y, A @ B, rtol=1e-13, atol=1e-14)
    assert Machine(_env()).call(bd_norm, A=A) == pytest.approx(np.abs(A).sum(axis=1).max(), rel=1e-14)


@pytest.mark.parametrize("form", ["optimal", "joseph", "shepperd", "reduced"])
def test_scalar_update_against_the_closed_forms(form):
    rng = np.random.default_rng(7)
    n = 6
    G = rng.normal(size=(n, n))
    E0 = G @ G.T + n * np.eye(n)
    idx = [1, 3, 4]
    bvals = rng.normal(size=3)
    b = np.zeros(n)
    b[idx] = bvals
    alpha2, beta = 0.7, (0.0 if form == "optimal" else 0.25)
    consider = (3,) if form in ("joseph", "shepperd") else ()
    # closed forms (dense numpy): s2 = b'Eb, k = s2 + alpha2, w = E b / k, w_hat = E b / ((1 + beta) s2 + alpha2)
    s2 = b @ E0 @ b
    k = s2 + alpha2
    w = E0 @ b / k
    wh = E0 @ b / ((1.0 + beta) * s2 + alpha2)
    wh[list(consider)] = 0.0
    if form == "optimal":
        ref = E0 - np.outer(E0 @ b, E0 @ b) / k
    elif form == "joseph":
        M = np.eye(n) - np.outer(wh, b)
        ref = M @ E0 @ M.T + alpha2 * np.outer(wh, wh)
    elif form == "shepperd":
        ref = E0 - k * np.outer(w, w) + k * np.outer(wh - w, wh - w)
    else:
        ref = E0 + (((k / ((1 + beta) * s2 + alpha2)) - 1) ** 2 - 1) / k * np.outer(E0 @ b, E0 @ b)
    E = E0.copy()
    env = {"N": n, "E": E, "U": np.zeros(n), "w": np.zeros(n), "wh": np.zeros(n),
           "consider_index": list(consider), "lower_stale": False}
    sigma = Machine(env).call(scalar_update(form, beta, consider), idx=idx, b=bvals, nb=len(idx), alpha2=alpha2)
    assert sigma == pytest.approx(math.sqrt(s2), rel=1e-13)
    assert env["lower_stale"] is True
    upper = np.triu_indices(n)
    np.testing.assert_allclose(E[upper], ref[upper], rtol=1e-11, atol=1e-12)


def test_printers_keep_the_tree_and_count_ada_indices_from_one():
    a, b, c = st.Var("a"), st.Var("b"), st.Var("c")
    cp, ap = st.CPrinter(), st.AdaPrinter(indent="   ")
    # floating-point sums and differences keep their order: a right operand of equal precedence is parenthesized
    assert cp.expr(st.Bin("-", a, st.Bin("-", b, c))) == "a - (b - c)"
    assert cp.expr(st.Bin("+", st.Bin("+", a, b), c)) == "a + b + c"
    assert cp.expr(st.Bin("+", a, st.Bin("+", b, c))) == "a + (b + c)"
    assert cp.expr(st.Bin("*", st.Bin("+", a, b), c)) == "(a + b) * c"
    assert ap.expr(st.Bin("/", a, st.Bin("*", b, c))) == "A / (B * C)"
    i, cv = st.IxVar("i"), st.IxVar("c")
    loop = st.For(i, st.ix(st.Lookup("comp_first", st.ix(cv))), st.ix(st.Lookup("comp_first", st.ix(cv) + 1)),
                  (st.Assign(st.Ref("y", (st.ix(i), st.ix(st.Count("N")) + -1)), st.Lit(0.0)),))
    assert cp.stmt(loop, 0) == ["for (i = comp_first[c]; i < comp_first[c + 1]; ++i)", "    y[i][N - 1] = 0.0;"]
    assert ap.stmt(loop, 0) == ["for I in Comp_First (C) .. Comp_First (C + 1) - 1 loop",
                                "   Y (I, N) := 0.0;", "end loop;"]
    assert ap.stmt(st.For(i, st.ix(2), st.ix(st.IxVar("c")) + 1, ()), 0)[0] == "for I in 3 .. C loop"
    assert cp.stmt(st.Assign(a, st.Bin("+", a, st.Bin("*", b, c))), 0) == ["a += b * c;"]
    assert cp.stmt(st.Assign(a, st.Bin("+", a, st.Bin("+", b, c))), 0) == ["a = a + (b + c);"]


def _rk4_case(F0, F1, Q, E0, t0, t1, active=None, inactive_read=False):
    """One step of the rk4 tree with f(X) = F(t) X + X F(t)' + Q, lyapunov(X) leaving
    FX = F X + Q/2 and FXT = FX' as the printed programs do; the reference: the classical
    RK4 formulas written with NumPy on whole matrices (thesis figure 4-23)."""
    n = E0.shape[0]

    def Fat(t):
        return F0 + t * F1

    def f(t, X):
        return Fat(t) @ X + X @ Fat(t).T + Q

    dt = t1 - t0
    k1 = f(t0, E0)
    k2 = f(t0 + dt / 2, E0 + dt / 2 * k1)
    k3 = f(t0 + dt / 2, E0 + dt / 2 * k2)
    k4 = f(t1, E0 + dt * k3)
    ref = E0 + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    state = {"t": t0}
    env = {"N": n, "E": E0.copy(), "FX": np.zeros((n, n)), "FXT": np.zeros((n, n)), "Kacc": np.zeros((n, n)),
           "X": np.zeros((n, n)), "nominal_at": lambda t, stage, a, b: None,
           "dynamics_at": lambda t: state.__setitem__("t", t)}

    def lyapunov(X):
        env["FX"][...] = Fat(state["t"]) @ X + Q / 2
        env["FXT"][...] = env["FX"].T

    env["lyapunov"] = lyapunov
    Machine(env).call(rk4_propagate(active, n, inactive_read), t0=t0, t1=t1)
    np.testing.assert_allclose(env["E"], ref, rtol=1e-12, atol=1e-12)
    assert np.array_equal(env["E"], env["E"].T)  # every entry one sum FX[i][j] + FX[j][i]: exactly symmetric


def test_rk4_step_against_numpy():
    """The whole matrix (no static states), with a time-varying F."""
    rng = np.random.default_rng(3)
    n = 5
    F0, F1 = rng.normal(size=(n, n)), rng.normal(size=(n, n)) * 0.1
    Q = np.diag(rng.uniform(0.1, 1.0, size=n))
    G = rng.normal(size=(n, n))
    _rk4_case(F0, F1, Q, G @ G.T, 0.3, 0.45)


def test_rk4_step_visits_only_the_active_states():
    """States 2, 5 and 6 have no row in F or Q (as B2's beacons): the step visits the rows of
    the others and, in rows 2, 5, 6, their columns; F reads the column of state 5 (a random
    constant driving state 4), so X = E is copied on the inactive block first.  The Q has an
    off-diagonal entry (split in halves at (i, j) and (j, i)).  Reference: the whole-matrix
    NumPy RK4 (the entries among 2, 5, 6 must come out unchanged)."""
    from lincov.codegen.sparsity import active_runs, inactive_runs

    rng = np.random.default_rng(8)
    n = 7
    act = [0, 1, 3, 4]
    F0, F1 = np.zeros((n, n)), np.zeros((n, n))
    F0[np.ix_(act, act)] = rng.normal(size=(4, 4))
    F1[np.ix_(act, act)] = rng.normal(size=(4, 4)) * 0.1
    F0[4, 5] = 1.0
    Q = np.zeros((n, n))
    Q[1, 1], Q[3, 3], Q[1, 3] = 0.5, 0.2, 0.1
    Q[3, 1] = Q[1, 3]
    G = rng.normal(size=(n, n))
    runs = ((0, 2), (3, 5))
    assert inactive_runs(n, runs) == ((2, 3), (5, 7))
    E0 = G @ G.T
    _rk4_case(F0, F1, Q, E0, 0.3, 0.45, runs, inactive_read=True)


def test_rk4_step_mirrors_the_inactive_rows():
    """As above without F reading an inactive column: the stages visit the active rows only
    and E's inactive rows are mirrored from its active ones after the step.  Reference: the
    whole-matrix NumPy RK4."""
    rng = np.random.default_rng(9)
    n = 7
    act = [0, 1, 3, 4]
    F0, F1 = np.zeros((n, n)), np.zeros((n, n))
    F0[np.ix_(act, act)] = rng.normal(size=(4, 4))
    F1[np.ix_(act, act)] = rng.normal(size=(4, 4)) * 0.1
    Q = np.zeros((n, n))
    Q[0, 0], Q[4, 4], Q[0, 4] = 0.5, 0.2, 0.1
    Q[4, 0] = Q[0, 4]
    G = rng.normal(size=(n, n))
    _rk4_case(F0, F1, Q, G @ G.T, 0.3, 0.45, ((0, 2), (3, 5)), inactive_read=False)


def test_active_runs_of_F_and_Q_rows():
    """active_runs: the rows of F's product and the rows and columns of Q's entries, as runs."""
    from lincov.codegen.model import Entry, ProductRow
    from lincov.codegen.sparsity import active_runs

    class PB:
        rows = (ProductRow(0, (1,)), ProductRow(1, (0, 5)))

    class QB:
        entries = (Entry(3, 4, None),)

    assert active_runs(7, (PB(),), (QB(),)) == ((0, 2), (3, 5))
    assert active_runs(3, (), ()) == ()


@pytest.mark.parametrize("dt", [0.05, 40.0])  # no scaling, and scaling with doublings
def test_stm_step_against_van_loan(dt):
    """With F and Q constant the stm step is exact: E <- Phi E Phi' + Qd with Phi and Qd
    from SciPy's expm of Van Loan's block matrix [[-F, Q], [0, F']] dt (Van Loan 1978).
    The tree's bd_* calls run the trees of block_diagonal() on two components."""
    from scipy.linalg import expm

    rng = np.random.default_rng(11)
    comps = ((0, 2, 3), (1, 4))
    n = 5
    F = np.zeros((n, n))
    for c in comps:
        F[np.ix_(c, c)] = rng.normal(size=(len(c), len(c))) * 0.05
    G = rng.normal(size=(n, n))
    Q = G @ G.T * 1e-3
    H = rng.normal(size=(n, n))
    E0 = H @ H.T
    comp_of, first, members = component_tables(n, comps)
    tables = {"N": n, "comp_of": comp_of, "comp_first": first, "comp_member": members}
    bd = {f.name: f for f in block_diagonal()}

    def routine(name):
        return lambda *args: Machine(dict(tables)).call(bd[name], **dict(zip((p.name for p in bd[name].params), args)))

    def add_Q(out):
        out += Q

    env = {**tables, "E": E0.copy(), "F": F, "add_Q": add_Q, "nominal_at": lambda *a: None,
           "dynamics_at": lambda t: None, "mirror": lambda A: A.__setitem__(np.tril_indices(n, -1), A.T[np.tril_indices(n, -1)]),
           "bd_mul": routine("bd_mul"), "bd_mul_bd": routine("bd_mul_bd"), "bd_norm": routine("bd_norm")}
    for name in ("F0s", "Fms", "Q0s", "Qms", "Q1s", "Om", "Am", "Sg", "Phi", "Qd", "T1m", "X1", "X2", "P2", "P4", "P5"):
        env[name] = np.zeros((n, n))
    Machine(env).call(stm_propagate(), t0=0.0, t1=dt)
    assert (env["sc"] > 0) == (dt > 1.0), env["sc"]  # the scaling exponent: doublings only for the long step
    C = expm(np.block([[-F, Q], [np.zeros((n, n)), F.T]]) * dt)
    Phi = C[n:, n:].T
    Qd = Phi @ C[:n, n:]
    ref = Phi @ E0 @ Phi.T + Qd
    np.testing.assert_allclose(env["E"], ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_allclose(env["Phi"], Phi, rtol=1e-10, atol=1e-13)
