"""Routines of the generated programs built once as statement trees
(:mod:`lincov.codegen.statements`) and printed by both the C and the Ada printer.

* :func:`block_diagonal` - the products and the norm of block-diagonal matrices
  that the ``stm`` integrator uses (``bd_mul``, ``bd_mul_bd``, ``bd_norm``);
* :func:`rk4_propagate` - one RK4 step of the Lyapunov equation (``rk4`` integrator);
* :func:`stm_propagate` - one step of the ``stm`` integrator (Magnus generator, scaling,
  Taylor series and doubling, E <- Phi E Phi' + Qd through the blocks);
* :func:`scalar_update` - the scalar measurement update of the configured form
  (thesis 2.3.2, 2.5.2; SEMANTICS.md) through the non-zero entries of b.
"""
from __future__ import annotations

from lincov.codegen.sparsity import inactive_runs
from lincov.codegen.statements import (
    Assign,
    Bin,
    Call,
    Copy,
    Count_For,
    Counter,
    BoolLit,
    BoolVar,
    Cmp,
    Comment,
    Cond,
    Count,
    Fn,
    For,
    Function,
    If,
    Increment,
    Int,
    IxEq,
    IxVar,
    Local,
    Lit,
    Logic,
    Lookup,
    Name,
    Param,
    Real,
    Ref,
    Return,
    SetIndex,
    Var,
    While,
    ix,
)

N = ix(Count("N"))
I, J, K, L = (IxVar(v) for v in "ijkl")
Q = L  # the loops over the entries of b and over the consider states


def _member(k) -> object:
    return ix(Lookup("comp_member", ix(k)))


def _block_range(var: IxVar, comp) -> tuple:
    """``comp_first[comp] <= var < comp_first[comp + 1]``: the positions of one component's members."""
    return var, ix(Lookup("comp_first", ix(comp))), ix(Lookup("comp_first", ix(comp) + 1))


def block_diagonal() -> tuple[Function, ...]:
    """``bd_mul`` (Y = A X for A block diagonal on the components of F's coupling
    graph, X any), ``bd_mul_bd`` (A and X block diagonal: the blocks only) and
    ``bd_norm`` (the infinity norm of a block-diagonal A)."""
    c, s, j, mx = IxVar("c"), Var("s"), IxVar("j"), Var("mx")

    def dot(col):
        return (Assign(s, Lit(0.0)),
                For(*_block_range(K, c), (Assign(s, Bin("+", s, Bin("*", Ref("A", (ix(I), _member(K))),
                                                                    Ref("Xm", (_member(K), col))))),)))

    bd_mul = Function(
        "bd_mul", (Param("A", "matrix"), Param("Xm", "matrix"), Param("Y", "matrix", "out")), None,
        (Local("s", "real"), Local("c", "index")),
        (For(I, ix(0), N, (SetIndex(c, ix(Lookup("comp_of", ix(I)))),
                           For(J, ix(0), N, (*dot(ix(J)), Assign(Ref("Y", (ix(I), ix(J))), s))))),),
        ("Y = A X for A block diagonal on the components, X any",))
    bd_mul_bd = Function(
        "bd_mul_bd", (Param("A", "matrix"), Param("Xm", "matrix"), Param("Y", "matrix", "in out")), None,
        (Local("s", "real"), Local("c", "index"), Local("j", "index")),
        (For(I, ix(0), N, (SetIndex(c, ix(Lookup("comp_of", ix(I)))),
                           For(*_block_range(L, c), (SetIndex(j, _member(L)), *dot(ix(j)),
                                                      Assign(Ref("Y", (ix(I), ix(j))), s))))),),
        ("Y = A X for A and X block diagonal: the blocks only (Y is zero elsewhere)",))
    bd_norm = Function(
        "bd_norm", (Param("A", "matrix"),), "real",
        (Local("mx", "real", Lit(0.0)), Local("s", "real")),
        (For(I, ix(0), N, (
            Assign(s, Lit(0.0)),
            For(*_block_range(L, Lookup("comp_of", ix(I))),
                (Assign(s, Bin("+", s, Fn("abs", (Ref("A", (ix(I), _member(L))),)))),)),
            If(Logic("or", Cmp(">", s, mx), Cmp("!=", s, s)), (Assign(mx, s),)),
        )), Return(mx)),
        ("the infinity norm of a block-diagonal A",))
    return bd_mul, bd_mul_bd, bd_norm


def update_arrays(form: str) -> tuple[str, ...]:
    """The length-N work vectors :func:`scalar_update` uses besides U."""
    return {"optimal": ("w",), "reduced": (), "joseph": ("wh",), "shepperd": ("w", "wh")}[form]


def scalar_update(form: str, beta: float, consider: tuple[int, ...]) -> Function:
    """``update(idx, b, nb, alpha2)`` -> residual sigma: U = E b from the upper
    triangle of E; s2 = b' U; kd = s2 + alpha2; then the update ``form`` of the
    upper triangle of E (the lower one is mirrored once per step); ``consider``:
    the consider states' indices, whose underweighted gain is zeroed."""
    E, U, w, wh = "E", "U", "w", "wh"
    s2, kd, kh, cr, a2 = Var("s2"), Var("kd"), Var("kh"), Var("cr"), Var("alpha2")
    c = IxVar("c")

    def e(a, i, j):
        return Ref(a, (ix(i), ix(j)))

    def v(a, i):
        return Ref(a, (ix(i),))

    sigma = Cond(Cmp(">", s2, Lit(0.0)), Fn("sqrt", (s2,)), Lit(0.0))
    body = [
        Comment("U = E b from the upper triangle of E (the lower one is mirrored once per step)"),
        For(I, ix(0), N, (Assign(v(U, I), Lit(0.0)),)),
        For(Q, ix(0), ix(Count("nb")), (
            SetIndex(c, ix(Lookup("idx", ix(Q)))),
            For(I, ix(0), ix(c) + 1, (Assign(v(U, I), Bin("+", v(U, I), Bin("*", e(E, I, c), v("b", Q)))),)),
            For(I, ix(c) + 1, N, (Assign(v(U, I), Bin("+", v(U, I), Bin("*", e(E, c, I), v("b", Q)))),)),
        )),
        For(Q, ix(0), ix(Count("nb")),
            (Assign(s2, Bin("+", s2, Bin("*", v("b", Q), Ref(U, (ix(Lookup("idx", ix(Q))),))))),)),
        Assign(kd, Bin("+", s2, a2)),
        If(Logic("not", Cmp(">", kd, Lit(0.0))), (Comment("U = 0: every form leaves E unchanged"), Return(sigma))),
        Assign(BoolVar("lower_stale"), BoolLit(True)),
    ]
    locals_ = [Local("s2", "real", Lit(0.0)), Local("kd", "real"), Local("c", "index")]

    def upper(value) -> For:
        return For(I, ix(0), N, (For(J, ix(I), N, (Assign(e(E, I, J), value),)),))

    if form == "optimal":
        body += [Comment("optimal: E <- E - w U', w = U / k"),
                 For(I, ix(0), N, (Assign(v(w, I), Bin("/", v(U, I), kd)),)),
                 upper(Bin("-", e(E, I, J), Bin("*", v(w, I), v(U, J))))]
    else:
        locals_.append(Local("kh", "real"))
        body += [Comment("underweighted gain: w_hat = U / ((1 + beta) s2 + alpha2), w_hat[consider] = 0"),
                 Assign(kh, Bin("+", Bin("*", Bin("+", Lit(1.0), Lit(beta)), s2), a2))]
        if form == "reduced":
            locals_.append(Local("cr", "real"))
            ratio = Bin("-", Bin("/", kd, kh), Lit(1.0))
            body += [Comment("reduced: E <- E + [((k / kh) - 1)^2 - 1] / k U U' (no consider states)"),
                     Assign(cr, Bin("/", Bin("-", Bin("*", ratio, ratio), Lit(1.0)), kd)),
                     upper(Bin("+", e(E, I, J), Bin("*", Bin("*", cr, v(U, I)), v(U, J))))]
        else:
            gains = [Assign(v(w, I), Bin("/", v(U, I), kd))] if form == "shepperd" else []
            body.append(For(I, ix(0), N, (*gains, Assign(v(wh, I), Bin("/", v(U, I), kh)))))
            if consider:
                body.append(For(Q, ix(0), ix(len(consider)),
                                (Assign(Ref(wh, (ix(Lookup("consider_index", ix(Q))),)), Lit(0.0)),)))
            if form == "shepperd":
                body += [Comment("Shepperd: E <- E - k w w' + k (w_hat - w)(w_hat - w)' (thesis 2.5.2)"),
                         upper(Bin("+", Bin("-", e(E, I, J), Bin("*", Bin("*", kd, v(w, I)), v(w, J))),
                                   Bin("*", Bin("*", kd, Bin("-", v(wh, I), v(w, I))), Bin("-", v(wh, J), v(w, J)))))]
            else:
                body += [Comment("Joseph: E <- (I - w_hat b') E (I - w_hat b')' + alpha2 w_hat w_hat'"),
                         Comment("      = E - w_hat U' - U w_hat' + (s2 + alpha2) w_hat w_hat'  (E b = U, b' E b = s2)"),
                         upper(Bin("+", Bin("-", Bin("-", e(E, I, J), Bin("*", v(wh, I), v(U, J))),
                                            Bin("*", v(U, I), v(wh, J))),
                                   Bin("*", Bin("*", kd, v(wh, I)), v(wh, J))))]
    body.append(Return(sigma))
    return Function(
        "update", (Param("idx", "indices"), Param("b", "reals"), Param("nb", "count"), Param("alpha2", "real")),
        "real", tuple(locals_), tuple(body),
        ("scalar measurement update (thesis 2.3.2, 2.5.2; SEMANTICS.md) through the non-zero entries of b:",
         "U = E b; s2 = b' U; k = s2 + alpha2; residual_sigma = sqrt(s2) (a rounding-negative s2 reads as 0)"))


def rk4_propagate(active=None, n: int | None = None, inactive_read: bool = False) -> Function:
    """``propagate(t0, t1)`` for ``rk4``: k1 = f(t, E), k2 = f(t+dt/2, E + dt/2 k1),
    k3 = f(t+dt/2, E + dt/2 k2), k4 = f(t+dt, E + dt k3), E <- E + dt/6 (k1 + 2 k2 + 2 k3 + k4)
    (thesis figure 4-23), f(X) = F X + X F' + Q = FX + FXT, where ``lyapunov(X)`` leaves
    FX = F X + Q/2 (half of each entry of Q at (i, j) and at (j, i)) and FXT = FX'; F and Q at
    t0 are current on entry, the nominal states, F and Q at t1 on exit.  Each derivative entry
    is one sum FX[i][j] + FX[j][i], the same for (i, j) and (j, i): E stays exactly symmetric.

    ``active``: the runs ``(first, stop)`` of the states whose rows of F or Q are not all zero
    (:func:`lincov.codegen.sparsity.active_runs`; ``n`` the number of states).  f is zero on
    the entries (i, j) with neither i nor j active, where X stays E and E does not change, so
    the step visits only the rows of the active states, and E's other rows take their columns
    from the transposed entries once, at the end (E is symmetric).  ``inactive_read``: F has a
    non-zero column of an inactive state, so F X reads those rows of X: then the stages also
    visit the inactive rows (at the active columns), and X = E is first copied where neither
    state is active.  None: every state (the whole matrix)."""
    t0, t1, dt, h, tm, k = Var("t0"), Var("t1"), Var("dt"), Var("h"), Var("tm"), Var("k")

    def m(a):
        return Ref(a, (ix(I), ix(J)))

    if active is None:
        loops = [((ix(0), N), ((ix(0), N),))]
    else:
        runs = tuple(active)
        rest = inactive_runs(n, runs)
        if inactive_read:  # the inactive rows of X are read: every row where f may be non-zero
            rows = sorted([(r, True) for r in runs] + [(r, False) for r in rest])
        else:  # the rows of the active states only; E's inactive rows mirror them once, after the step
            rows = [(r, True) for r in runs]
        loops = [((ix(a), ix(b)), ((ix(0), N),) if on else tuple((ix(c), ix(d)) for c, d in runs))
                 for (a, b), on in rows if on or runs]

    copy, mirror = (), ()
    if active is not None and inactive_read:
        copy = tuple(For(I, ix(a), ix(b), tuple(For(J, ix(c), ix(d), (Assign(m("X"), m("E")),)) for c, d in rest))
                     for a, b in rest)
    elif active is not None and runs:
        mirror = tuple(For(I, ix(a), ix(b), tuple(For(J, ix(c), ix(d), (Assign(m("E"), Ref("E", (ix(J), ix(I)))),))
                                                  for c, d in runs)) for a, b in rest)

    def each(*stmts) -> tuple:
        """``k = FX + FXT`` then ``stmts`` at every entry where f may be non-zero."""
        body = (Assign(k, Bin("+", m("FX"), m("FXT"))), *stmts)
        return tuple(For(I, lo, hi, tuple(For(J, c, d, body) for c, d in cols)) for (lo, hi), cols in loops)

    locals_ = (Local("dt", "real", Bin("-", t1, t0), constant=True), Local("h", "real", Bin("/", dt, Lit(2.0)), constant=True),
               Local("tm", "real", Bin("*", Lit(0.5), Bin("+", t0, t1)), constant=True), Local("k", "real"))
    if not loops:  # F = 0 and Q = 0: E never changes (and dt, h, k would be unused; F = 0 reads no X)
        locals_ = (locals_[2],)
    return Function(
        "propagate", (Param("t0", "real"), Param("t1", "real")), None, locals_,
        (*copy,
         Call("lyapunov", (Name("E"),), "k1"),
         *each(Assign(m("Kacc"), k), Assign(m("X"), Bin("+", m("E"), Bin("*", h, k)))),
         Call("nominal_at", (tm, Int(1), t0, t1)),
         Call("dynamics_at", (tm,)),
         Call("lyapunov", (Name("X"),), "k2"),
         *each(Assign(m("Kacc"), Bin("+", m("Kacc"), Bin("*", Lit(2.0), k))),
               Assign(m("X"), Bin("+", m("E"), Bin("*", h, k)))),
         Call("lyapunov", (Name("X"),), "k3"),
         *each(Assign(m("Kacc"), Bin("+", m("Kacc"), Bin("*", Lit(2.0), k))),
               Assign(m("X"), Bin("+", m("E"), Bin("*", dt, k)))),
         Call("nominal_at", (t1, Int(2), t0, t1)),
         Call("dynamics_at", (t1,)),
         Call("lyapunov", (Name("X"),), "k4"),
         *each(Assign(m("E"), Bin("+", m("E"), Bin("*", Bin("/", dt, Lit(6.0)), Bin("+", m("Kacc"), k))))),
         *((Comment("E[i][j] = E[j][i] in the rows of the inactive states (f is symmetric: the same numbers)"),
            *mirror) if mirror else ())),
        ("rk4: k1 = f(t, E), k2 = f(t+dt/2, E + dt/2 k1), k3 = f(t+dt/2, E + dt/2 k2), k4 = f(t+dt, E + dt k3),",
         "E <- E + dt/6 (k1 + 2 k2 + 2 k3 + k4) (thesis figure 4-23); F, Q at t are current on entry;",
         "f = FX + FXT (lyapunov), visited only where it may be non-zero"))


def stm_propagate() -> Function:
    """``propagate(t0, t1)`` for ``stm`` (SEMANTICS.md): the step's fourth-order Magnus
    generator of [[F, Q], [0, -F']] from F and Q at t0, tm and t1, Omega = dt/6 (F0 + 4 Fm +
    F1) + dt^2/12 [dF, Fm] and S = dt/6 (Q0 + 4 Qm + Q1) - dt^2/12 (W + W'), W = Fm dQ - dF Qm;
    Phi = expm(Omega) and Qd = int_0^1 expm(Omega s) S expm(Omega s)' ds (Van Loan) by scaling,
    Taylor series of degree 12 and doubling; E <- Phi E Phi' + Qd through the blocks of the
    components of F's coupling graph (upper triangle, then mirrored)."""
    t0, t1, dt, tm, w, cc = (Var(v) for v in ("t0", "t1", "dt", "tm", "w", "cc"))
    s, alpha, fs = Var("s"), Var("alpha"), Var("fs")
    c, jj = IxVar("c"), IxVar("jj")
    sc, p, r = Counter("sc"), Counter("p"), Counter("r")

    def m(a, i=I, j=J):
        return Ref(a, (ix(i), ix(j)))

    def each(*stmts) -> For:
        return For(I, ix(0), N, (For(J, ix(0), N, stmts),))

    def blocks(*stmts) -> For:  # (i, jj) over the blocks: jj a member of i's component
        return For(I, ix(0), N, (For(*_block_range(L, Lookup("comp_of", ix(I))),
                                     (SetIndex(jj, _member(L)), *stmts)),))

    def add(a, b):
        return Bin("+", a, b)

    def mul(a, b):
        return Bin("*", a, b)

    def sub(a, b):
        return Bin("-", a, b)

    def row_dot(left, right, j_var, lo_comp) -> tuple:
        """s = sum over the members k of component ``lo_comp`` of left[i][k] * right[j][k]."""
        return (Assign(s, Lit(0.0)),
                For(*_block_range(K, c), (Assign(s, add(s, mul(Ref(left, (ix(I), _member(K))),
                                                                Ref(right, (ix(j_var), _member(K)))))),)))

    ident = Cond(IxEq(ix(I), ix(jj)), Lit(1.0), Lit(0.0))
    body = (
        Copy("F0s", "F"), Copy("Q0s"), Call("add_Q", (Name("Q0s"),)),
        Call("nominal_at", (tm, Int(1), t0, t1)), Call("dynamics_at", (tm,)),
        Copy("Fms", "F"), Copy("Qms"), Call("add_Q", (Name("Qms"),)),
        Call("nominal_at", (t1, Int(2), t0, t1)), Call("dynamics_at", (t1,)),
        Copy("Q1s"), Call("add_Q", (Name("Q1s"),)),
        Comment("T1m = dF; Omega = dt/6 (F0 + 4 Fm + F1) + dt^2/12 (dF Fm - Fm dF), block by block"),
        blocks(Assign(m("T1m", I, jj), sub(m("F", I, jj), m("F0s", I, jj)))),
        For(I, ix(0), N, (
            SetIndex(c, ix(Lookup("comp_of", ix(I)))),
            For(*_block_range(L, c), (
                SetIndex(jj, _member(L)),
                Assign(s, Lit(0.0)),
                For(*_block_range(K, c), (Assign(s, add(s, sub(
                    mul(Ref("T1m", (ix(I), _member(K))), Ref("Fms", (_member(K), ix(jj)))),
                    mul(Ref("Fms", (ix(I), _member(K))), Ref("T1m", (_member(K), ix(jj))))))),)),
                Assign(m("Om", I, jj), add(mul(w, add(add(m("F0s", I, jj), mul(Lit(4.0), m("Fms", I, jj))), m("F", I, jj))),
                                           mul(cc, s))),
            )),
        )),
        Comment("S = dt/6 (Q0 + 4 Qm + Q1) - dt^2/12 (W + W'), W = Fm dQ - dF Qm (X1 - X2)"),
        each(Assign(m("X2"), sub(m("Q1s"), m("Q0s")))),
        Call("bd_mul", (Name("Fms"), Name("X2"), Name("X1"))),
        Call("bd_mul", (Name("T1m"), Name("Qms"), Name("X2"))),
        each(Assign(m("X1"), sub(m("X1"), m("X2")))),
        each(Assign(m("Sg"), sub(mul(w, add(add(m("Q0s"), mul(Lit(4.0), m("Qms"))), m("Q1s"))),
                                 mul(cc, add(m("X1"), m("X1", J, I)))))),
        Comment("scaling: the least sc >= 0 with alpha / 2^sc <= 1/8, alpha = max(||Om^4||^(1/4), ||Om^5||^(1/5))"),
        Call("bd_mul_bd", (Name("Om"), Name("Om"), Name("P2"))),
        Call("bd_mul_bd", (Name("P2"), Name("P2"), Name("P4"))),
        Call("bd_mul_bd", (Name("P4"), Name("Om"), Name("P5"))),
        Assign(alpha, Fn("pow", (Fn("bd_norm", (Name("P4"),)), Lit(0.25)))),
        Assign(fs, Fn("pow", (Fn("bd_norm", (Name("P5"),)), Lit(0.2)))),
        If(Cmp(">", fs, alpha), (Assign(alpha, fs),)),
        If(Fn("isfinite", (alpha,)), (While(Cmp(">", alpha, mul(Lit(0.125), Fn("scale", (Lit(1.0), sc)))),
                                            (Increment(sc),)),)),
        Assign(fs, Fn("scale", (Lit(1.0), Bin("-", Int(0), sc)))),
        Comment("Phi_0 = sum_k A^k / k! by Horner (A = fs Omega): Phi <- I + A Phi / k, k = 12 .. 1"),
        blocks(Assign(m("Am", I, jj), mul(fs, m("Om", I, jj))), Assign(m("Phi", I, jj), ident)),
        Count_For(p, 1, 12, (
            Call("bd_mul_bd", (Name("Am"), Name("Phi"), Name("P2"))),
            blocks(Assign(m("Phi", I, jj), add(ident, Bin("/", m("P2", I, jj), Real(p))))),
        ), reverse=True),
        Comment("Qd_0 = sum_k L^k(B) / (k+1)!, L(X) = A X + X A', B = fs S, by Horner: Qd <- B + L(Qd) / (k+1)"),
        each(Assign(m("Sg"), mul(m("Sg"), fs)), Assign(m("Qd"), m("Sg"))),
        Count_For(p, 1, 12, (
            Call("bd_mul", (Name("Am"), Name("Qd"), Name("X1"))),
            each(Assign(m("Qd"), add(m("Sg"), Bin("/", add(m("X1"), m("X1", J, I)), Real(p, 1))))),
        ), reverse=True),
        Comment("sc doublings: Qd <- Phi Qd Phi' + Qd (symmetrized), Phi <- Phi Phi"),
        Count_For(r, 1, sc, (
            Call("bd_mul", (Name("Phi"), Name("Qd"), Name("X1"))),
            For(I, ix(0), N, (For(J, ix(0), N, (
                SetIndex(c, ix(Lookup("comp_of", ix(J)))),
                *row_dot("X1", "Phi", J, c),
                Assign(m("X2"), add(s, m("Qd"))))),)),
            each(Assign(m("Qd"), mul(Lit(0.5), add(m("X2"), m("X2", J, I))))),
            Call("bd_mul_bd", (Name("Phi"), Name("Phi"), Name("P2"))),
            blocks(Assign(m("Phi", I, jj), m("P2", I, jj))),
        )),
        Comment("Phi is block diagonal on the components of F's coupling graph: T1m = Phi E and"),
        Comment("E <- T1m Phi' + Qd through those blocks only (upper triangle, then mirrored)"),
        Call("bd_mul", (Name("Phi"), Name("E"), Name("T1m"))),
        For(I, ix(0), N, (For(J, ix(I), N, (
            SetIndex(c, ix(Lookup("comp_of", ix(J)))),
            *row_dot("T1m", "Phi", J, c),
            Assign(m("E"), add(s, m("Qd"))))),)),
        Call("mirror", (Name("E"),)),
    )
    return Function(
        "propagate", (Param("t0", "real"), Param("t1", "real")), None,
        (Local("dt", "real", sub(t1, t0), constant=True), Local("tm", "real", mul(Lit(0.5), add(t0, t1)), constant=True),
         Local("w", "real", Bin("/", dt, Lit(6.0)), constant=True),
         Local("cc", "real", Bin("/", mul(dt, dt), Lit(12.0)), constant=True),
         Local("s", "real"), Local("alpha", "real"), Local("fs", "real"),
         Local("c", "index"), Local("jj", "index"), Local("sc", "count", Int(0))),
        body)
