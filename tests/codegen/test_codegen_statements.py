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

from extended_reference import joseph_extended, precise_measurements
from lincov.codegen import statements as st
from lincov.codegen.routines import block_arrays, block_diagonal, block_kind, blocked_update, rk4_propagate, stm_propagate
from lincov.engine.updates import ScalarUpdate
from lincov.model.blocking import SHRINK_LIMIT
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
                lo, hi = self.index(s.lo), self.index(s.hi)
                for k in (range(hi - 1, lo - 1, -1) if s.reverse else range(lo, hi)):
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


def _blocked_env(n: int, nblock: int, beta: float, consider=()) -> dict:
    """The globals of the blocked update (routines.block_arrays), with the runtimes' kernels
    (held to the same sums bit for bit in tests/codegen/test_rank_k_runtime.py) here in NumPy:
    the rank-k product ``A[i][j] += sum_{l<p} G[l][i] M[l][j]`` (j >= i), then ``A[j][i] =
    A[i][j]``; ``Y[row] = sum_q b[q] X[idx[q]]``; ``Y[r] = sum_m C[r][m] X[m]``."""
    sizes = {"NBLOCK": nblock, "N": n}
    env = {"N": n, "NBLOCK": nblock, "blk_p": 0, "consider_index": list(consider)}
    for name, shape in block_arrays(block_kind(beta, consider)).items():
        env[name] = np.full(tuple(sizes[d] for d in shape), np.nan)  # nothing may be read before it is written

    def rank_k_symmetric(A, p, G, M, termwise):
        assert not termwise or np.array_equal(M[:p], -G[:p])
        upper = np.triu_indices(n)
        A[upper] += (G[:p].T @ M[:p])[upper]
        A.T[upper] = A[upper]

    def rows_times(Y, row, X, idx, b, nb):
        Y[row] = b[:nb] @ X[np.asarray(idx[:nb])]

    def block_rows_combine(Y, p, C, X, lower):
        Y[:p] = (np.tril(C[:p, :p]) if lower else C[:p, :p]) @ X[:p]

    env.update(rank_k_symmetric=rank_k_symmetric, rows_times=rows_times, block_rows_combine=block_rows_combine)
    return env


def _run_blocked(env, update, flush, updates):
    """``update`` on each ``(idx, bvals, alpha2)``, then ``update_flush``; the residual sigmas."""
    machine = Machine(env)
    env["update_flush"] = lambda: Machine(env).call(flush)
    out = [machine.call(update, idx=idx, b=bv, nb=len(idx), alpha2=a2) for idx, bv, a2 in updates]
    env["update_flush"]()
    return out


@pytest.mark.parametrize("form", ["optimal", "joseph", "shepperd", "reduced"])
def test_blocked_update_of_one_measurement_against_the_closed_forms(form):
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
    env = {**_blocked_env(n, 4, beta, consider), "E": E}
    update, flush = blocked_update(form, beta, consider, SHRINK_LIMIT)
    sigma, = _run_blocked(env, update, flush, [(idx, bvals, alpha2)])
    assert sigma == pytest.approx(math.sqrt(s2), rel=1e-13)
    assert env["blk_p"] == 0
    assert np.array_equal(E, E.T)  # E stays exactly symmetric: update reads E's rows
    np.testing.assert_allclose(E, ref, rtol=1e-11, atol=1e-12)


@pytest.mark.parametrize("form,beta,masked", [("optimal", 0.0, False), ("reduced", 0.3, False), ("joseph", 0.2, False),
                                              ("shepperd", 0.0, False), ("joseph", 0.2, True), ("shepperd", 0.3, True)])
def test_blocked_update_against_the_sequential_updates(form, beta, masked):
    """31 updates in blocks of 4 against the numpy engine's sequential ScalarUpdate, one
    measurement at a time (its forms are held to the closed forms in tests/engine): the same
    s2 for every update and the same E after them.  Among them a precise measurement of a
    poorly known state (its b' E_0 b exceeds SHRINK_LIMIT s2: the block is flushed first) and
    a zero-variance measurement of a perfectly known state (k = 0: E unchanged)."""
    rng = np.random.default_rng(11)
    n = 9
    A = rng.normal(size=(n, n))
    E0 = A @ A.T + np.diag(rng.uniform(0.5, 2.0, n))
    E0[8, :] = E0[:, 8] = 0.0  # state 8 is known exactly
    E0[2, 2] += 1e6  # state 2 is poorly known
    consider = (5,) if masked else ()
    updates = []
    for j in range(31):
        m = int(rng.integers(1, 4))
        idx = sorted(rng.choice(8, size=m, replace=False).tolist())
        updates.append((idx, rng.normal(size=m), float(rng.uniform(0.1, 2.0))))
    updates[13] = ([2], np.array([1.0]), 1e-4)  # precise: the block flushes before it
    updates[21] = ([8], np.array([1.0]), 0.0)  # b'Eb = 0 and alpha2 = 0: k = 0
    ref = E0.copy()
    seq = ScalarUpdate(n, form, beta, np.isin(np.arange(n), consider))
    s2_ref = [seq(ref, np.asarray(idx), bv, a2) for idx, bv, a2 in updates]
    E = E0.copy()
    env = {**_blocked_env(n, 4, beta, consider), "E": E}
    update, flush = blocked_update(form, beta, consider, SHRINK_LIMIT)
    flushes = []
    def counting_flush():
        flushes.append(env["blk_p"])
        Machine(env).call(flush)
    machine = Machine(env)
    env["update_flush"] = counting_flush
    sigmas = [machine.call(update, idx=idx, b=bv, nb=len(idx), alpha2=a2) for idx, bv, a2 in updates]
    counting_flush()
    assert 0 < flushes.count(4) < len(flushes)  # full blocks, and early ones (the precise update, the end)
    np.testing.assert_allclose(sigmas, np.sqrt(np.maximum(s2_ref, 0.0)), rtol=1e-10, atol=1e-12)
    assert np.array_equal(E, E.T)
    np.testing.assert_allclose(E, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())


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


def _plan_of(F0, F1, Q, height=None):
    """The rk4 panel plan of F(t) = F0 + t F1 and Q (their non-zero patterns) on n states."""
    from lincov.codegen.model import Entry, ProductBlock, ProductRow
    from lincov.codegen.sparsity import panel_plan
    from lincov.model.structure import components

    n = F0.shape[0]
    nz = (F0 != 0) | (F1 != 0)
    rows = tuple(ProductRow(i, tuple(int(c) for c in np.flatnonzero(nz[i]))) for i in range(n) if nz[i].any())

    class QB:
        entries = tuple(Entry(i, j, None) for i in range(n) for j in range(i, n) if Q[i, j] != 0)

    comps = components(n, ((r.row, c) for r in rows for c in r.cols))
    return panel_plan(n, (ProductBlock("F", rows),), (QB(),), comps, height)


def _rk4_case(F0, F1, Q, E0, t0, t1, height=None, read=None):
    """One step of the rk4 tree with f(X) = F(t) X + X F(t)' + Q.  ``lyapunov(p, s)`` is
    written here from the panel's rows alone: FXP = F[rows] X (X's rows looked up among the
    panel's: a row outside it is a KeyError) + Q[rows]/2 and FXTP = X[rows] F' + Q[rows]/2.
    The reference: the classical RK4 formulas written with NumPy on whole matrices (thesis
    figure 4-23), to 1e-12; E must come out exactly symmetric."""
    n = E0.shape[0]
    plan = _plan_of(F0, F1, Q, height)
    if read is not None:
        assert plan.inactive_read == read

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
    first, rows, local = plan.tables()
    h = plan.max_rows
    E0 = (E0 + E0.T) / 2  # exactly symmetric, as the programs' E at every step
    Ein = E0.copy()
    state = {"t": t0, "stages": {}}
    env = {"N": n, "NPANEL": len(plan.panels), "E": Ein, "pan_first": first, "pan_row": rows, "pan_local": local,
           "row_on": [1 if i in plan.active() else 0 for i in range(n)],
           **{a: np.zeros((h, n)) for a in ("XP", "KP", "FXP", "FXTP")},
           "nominal_at": lambda t, stage, a, b: None,
           "dynamics_at": lambda t: state.__setitem__("t", t),
           "stage_FQ": lambda s: state["stages"].__setitem__(s, (Fat(state["t"]), Q))}

    def lyapunov(p, s):
        F, Qs = state["stages"][s]
        pan = plan.panels[p]
        at = {i: l for l, i in enumerate(pan)}
        XP = env["XP"]
        for l, i in enumerate(pan):
            acc = np.zeros(n)
            for c in np.flatnonzero(F[i]):
                acc = acc + F[i, c] * XP[at[c]]  # KeyError: F X would read a row outside the panel
            env["FXP"][l] = acc + Qs[i] / 2
            acc = np.zeros(n)  # row l of X times F', summed in the order of F X's rows
            for j in range(n):
                for c in np.flatnonzero(F[j]):
                    acc[j] = acc[j] + F[j, c] * XP[l, c]
            env["FXTP"][l] = acc + Qs[i] / 2

    env["lyapunov"] = lyapunov
    Machine(env).call(rk4_propagate(plan), t0=t0, t1=t1)
    np.testing.assert_allclose(env["E"], ref, rtol=1e-12, atol=1e-12)
    assert np.array_equal(env["E"], env["E"].T)  # every entry one sum FXP[i][j] + FXTP[i][j]: exactly symmetric
    return plan


def test_rk4_step_against_numpy():
    """The whole matrix (no static states, one component), with a time-varying F."""
    rng = np.random.default_rng(3)
    n = 5
    F0, F1 = rng.normal(size=(n, n)), rng.normal(size=(n, n)) * 0.1
    Q = np.diag(rng.uniform(0.1, 1.0, size=n))
    G = rng.normal(size=(n, n))
    plan = _rk4_case(F0, F1, Q, G @ G.T, 0.3, 0.45)
    assert plan.panels == ((0, 1, 2, 3, 4),)


def test_rk4_step_by_panels_of_components_and_runs():
    """Components {0, 3, 5} (not contiguous) and {1, 6}, and the single Markov states 2, 4 and
    7..13 (a run of 9 cut into panels of 4 rows, and the Q entry between 8 and 9 takes them
    out of it), time-varying F: every panel carries the four stages from its own rows of E."""
    rng = np.random.default_rng(5)
    n = 14
    F0, F1 = np.zeros((n, n)), np.zeros((n, n))
    for i, j in ((0, 3), (3, 5), (5, 0), (3, 3), (1, 6), (6, 1), (6, 6)):
        F0[i, j] = rng.normal()
    F1[3, 0] = 0.2
    for i in (2, 4, *range(7, 14)):
        F0[i, i] = -rng.uniform(0.01, 0.1)
    Q = np.diag(rng.uniform(0.1, 1.0, size=n))
    Q[8, 9] = Q[9, 8] = 0.05
    G = rng.normal(size=(n, n))
    plan = _rk4_case(F0, F1, Q, G @ G.T, 0.3, 0.45, height=4)
    assert ((0, 3, 5), (1, 6)) == tuple(p for p in plan.panels if len(p) > 1 and p[1] != p[0] + 1)
    assert (10, 11, 12, 13) in plan.panels and (8,) in plan.panels and (9,) in plan.panels
    assert [s.rows for s in plan.segments if s.kind == "run"] == [(2,), (4,), (7,), (10, 11, 12, 13)]  # runs: consecutive states


def test_rk4_step_by_panels_with_noise_between_panels():
    """Components {0, 1, 2} and {3, 4} and a run of Markov states 5..13 (panels of 4 rows), Q
    between 6 and 7 (two panels of one state): each panel's rows of Q/2 and of its transpose."""
    rng = np.random.default_rng(11)
    n = 14
    F0, F1 = np.zeros((n, n)), np.zeros((n, n))
    F0[:3, :3] = rng.normal(size=(3, 3))
    F0[3:5, 3:5] = rng.normal(size=(2, 2))
    F1[0, 2] = 0.3
    for i in range(5, n):
        F0[i, i] = -rng.uniform(0.01, 0.1)
    Q = np.diag(rng.uniform(0.1, 1.0, size=n))
    Q[6, 7] = Q[7, 6] = 0.05
    G = rng.normal(size=(n, n))
    plan = _rk4_case(F0, F1, Q, G @ G.T, 0.3, 0.45, height=4)
    assert plan.panels == ((0, 1, 2), (3, 4), (5,), (6,), (7,), (8, 9, 10, 11), (12, 13))


def test_rk4_step_visits_only_the_active_states():
    """States 2, 5 and 6 have no row in F or Q (as B2's beacons): the step visits the rows of
    the others and, in rows 2, 5, 6, their columns; F reads the column of state 5 (a random
    constant driving state 4), so every row is in a panel and the inactive ones are visited
    at the active columns only (X = E elsewhere).  The Q has an off-diagonal entry (split in
    halves at (i, j) and (j, i)).  Reference: the whole-matrix NumPy RK4 (the entries among
    2, 5, 6 must come out unchanged)."""
    from lincov.codegen.sparsity import inactive_runs

    F0, F1, Q, E0 = _active_states_case(8, (1, 3))
    F0[4, 5] = 1.0
    plan = _rk4_case(F0, F1, Q, E0, 0.3, 0.45, read=True)
    assert plan.runs == ((0, 2), (3, 5))
    assert inactive_runs(7, plan.runs) == ((2, 3), (5, 7))
    assert sorted(i for p in plan.panels for i in p) == list(range(7))


def test_rk4_step_mirrors_the_inactive_rows():
    """As above without F reading an inactive column: the panels hold the active rows only
    and E's inactive rows are mirrored from its active ones after the step.  Reference: the
    whole-matrix NumPy RK4."""
    F0, F1, Q, E0 = _active_states_case(9, (0, 4))
    plan = _rk4_case(F0, F1, Q, E0, 0.3, 0.45, read=False)
    assert sorted(i for p in plan.panels for i in p) == [0, 1, 3, 4]


def _active_states_case(seed: int, q: tuple[int, int]):
    """F(t) = F0 + t F1 on states 0, 1, 3, 4 of 7 (2, 5 and 6 have no row), Q with 0.5 and 0.2 on
    the diagonal at ``q`` and 0.1 between them, a random PSD E0."""
    rng = np.random.default_rng(seed)
    n = 7
    act = [0, 1, 3, 4]
    F0, F1 = np.zeros((n, n)), np.zeros((n, n))
    F0[np.ix_(act, act)] = rng.normal(size=(4, 4))
    F1[np.ix_(act, act)] = rng.normal(size=(4, 4)) * 0.1
    Q = np.zeros((n, n))
    a, b = q
    Q[a, a], Q[b, b], Q[a, b] = 0.5, 0.2, 0.1
    Q[b, a] = Q[a, b]
    G = rng.normal(size=(n, n))
    return F0, F1, Q, G @ G.T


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


@pytest.mark.parametrize("seed", range(4))
def test_blocked_update_with_precise_measurements_against_extended_precision(seed):
    """The programs' block without underweighting (block_kind "kalman": Cholesky of
    S + diag(alpha2), the change as -H'H) where rounding is amplified: a prior 1e4 times the
    unit-scaled sensitivities meets variances of 1e-6 .. 1e-3, 120 updates at one time in blocks
    of 16.  Reference: the sequential Joseph form in extended precision (tests/extended_reference.py).  Measured:
    6.1e-11 .. 5.4e-10 on seeds 0..7 (a Joseph-style correction of C^-1, since dropped, gave
    1.7e-10 .. 9.0e-10; the recursion of the "span" arrangement was 2e-9 .. 1.1e-8), so 2e-9
    bounds every entry relative to sqrt(E_ii E_jj), and every s2."""
    E0, updates = precise_measurements(seed)
    n = E0.shape[0]
    updates = [(idx.tolist(), b, a) for idx, b, a in updates]
    ref, ref_s2 = joseph_extended(E0, updates)
    E = E0.copy()
    env = {**_blocked_env(n, 16, 0.0), "E": E}
    update, flush = blocked_update("reduced", 0.0, (), SHRINK_LIMIT)
    s2 = np.square(_run_blocked(env, update, flush, updates))
    upper = np.triu_indices(n)
    scale = np.sqrt(np.outer(np.diagonal(ref), np.diagonal(ref)))[upper]
    assert np.max(np.abs(E[upper] - ref[upper]) / scale) < 2e-9
    assert np.max(np.abs(s2 - ref_s2) / np.abs(ref_s2)) < 2e-9
