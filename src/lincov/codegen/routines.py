"""Routines of the generated programs built once as statement trees
(:mod:`lincov.codegen.statements`) and printed by both the C and the Ada printer.

* :func:`block_diagonal` - the products and the norm of block-diagonal matrices
  that the ``stm`` integrator uses (``bd_mul``, ``bd_mul_bd``, ``bd_norm``);
* :func:`rk4_propagate` - one RK4 step of the Lyapunov equation (``rk4`` integrator);
* :func:`stm_propagate` - one step of the ``stm`` integrator (Magnus generator, scaling,
  Taylor series and doubling, E <- Phi E Phi' + Qd through the blocks);
* :func:`blocked_update` - the scalar measurement updates of the configured form
  (thesis 2.3.2, 2.5.2; SEMANTICS.md), deferred and applied in blocks (``update``,
  ``update_flush``; the rank-k product itself is the runtimes' ``rank_k_symmetric``).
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


def rk4_propagate(plan) -> Function:
    """``propagate(t0, t1)`` for ``rk4``: k1 = f(t, E), k2 = f(t+dt/2, E + dt/2 k1),
    k3 = f(t+dt/2, E + dt/2 k2), k4 = f(t+dt, E + dt k3), E <- E + dt/6 (k1 + 2 k2 + 2 k3 + k4)
    (thesis figure 4-23), f(X) = F X + X F' + Q = FX + FXT with FX = F X + Q/2 and FXT = FX';
    F and Q at t0 are current on entry, the nominal states, F and Q at t1 on exit.

    By row panels (``plan``, :func:`lincov.codegen.sparsity.panel_plan`): F and Q at t0, tm
    and t1 are first copied (``stage_FQ``: their possibly non-zero entries), then each panel
    of rows (whole components of F's coupling graph, or runs of single states) goes through
    all four stages at once, E's rows read once and written once (whole rows: the visited
    rows are symmetric again; E is exactly symmetric on entry, as the blocked updates leave
    it).  ``lyapunov(p, s)`` leaves
    FXP = the panel's rows of F X + Q/2 (rows of X in the panel) and FXTP = its rows of
    (F X + Q/2)' = X F' + Q/2 (X is exactly symmetric, so row i of X F' is row i of X times
    F'), with F and Q of stage copy s, from XP = the panel's rows of X; KP accumulates the
    k's.  Each derivative entry is one sum FXP + FXTP, the same two numbers for (i, j) and
    (j, i): E stays exactly symmetric, and every number is the one of a whole-matrix step
    with the same products in the same order.

    The stages visit the active states' rows (``plan.runs``: rows of F or Q not all zero)
    at every column; f is zero where neither state is active, where X stays E.  When F reads
    an inactive state (``plan.inactive_read``) the panels hold every row, the inactive ones
    visited at the active columns only (``row_on``); else E's inactive rows take their
    columns from the transposed entries once, at the end (E is symmetric)."""
    t0, t1, dt, h, tm, k = Var("t0"), Var("t1"), Var("dt"), Var("h"), Var("tm"), Var("k")
    p, q, l, r = IxVar("p"), IxVar("q"), IxVar("l"), IxVar("r")
    runs, n = plan.runs, plan.n
    rest = inactive_runs(n, runs)

    def pm(a):  # an entry of a panel array: local row l
        return Ref(a, (ix(l), ix(J)))

    def em():  # the entry of E: state row r
        return Ref("E", (ix(r), ix(J)))

    def rows(*body, every: bool = False) -> For:
        """``body`` at the panel's rows (l local, r the state) and at their columns: every
        column for an active row (or with ``every``), the active ones for an inactive row."""
        cols = For(J, ix(0), N, body)
        if plan.inactive_read and not every:
            cols = If(IxEq(ix(Lookup("row_on", ix(r))), ix(1)), (cols,),
                      tuple(For(J, ix(a), ix(b), body) for a, b in runs))
        return For(q, ix(Lookup("pan_first", ix(p))), ix(Lookup("pan_first", ix(p) + 1)), (
            SetIndex(l, ix(Lookup("pan_local", ix(q)))), SetIndex(r, ix(Lookup("pan_row", ix(q)))), cols))

    def stage(s: int, note: str, *stmts) -> tuple:
        return (Call("lyapunov", (ix(p), Int(s)), note),
                rows(Assign(k, Bin("+", pm("FXP"), pm("FXTP"))), *stmts))

    nominal = (Call("nominal_at", (tm, Int(1), t0, t1)), Call("dynamics_at", (tm,)))
    final = (Call("nominal_at", (t1, Int(2), t0, t1)), Call("dynamics_at", (t1,)))
    comment = ("rk4: k1 = f(t, E), k2 = f(t+dt/2, E + dt/2 k1), k3 = f(t+dt/2, E + dt/2 k2), k4 = f(t+dt, E + dt k3),",
               "E <- E + dt/6 (k1 + 2 k2 + 2 k3 + k4) (thesis figure 4-23); F, Q at t are current on entry;",
               "f = FX + FXT (lyapunov), by row panels that carry all four stages (E read and written once)")
    if not plan.panels:  # F = 0 and Q = 0: E never changes (and dt, h, k would be unused)
        return Function("propagate", (Param("t0", "real"), Param("t1", "real")), None,
                        (Local("tm", "real", Bin("*", Lit(0.5), Bin("+", t0, t1)), constant=True),),
                        (*nominal, *final), comment)
    mirror = ()
    if not plan.inactive_read and rest:
        mirror = (Comment("E[i][j] = E[j][i] in the rows of the inactive states (f is symmetric: the same numbers)"),
                  *(For(I, ix(a), ix(b), tuple(For(J, ix(c), ix(d), (Assign(Ref("E", (ix(I), ix(J))), Ref("E", (ix(J), ix(I)))),))
                                               for c, d in runs)) for a, b in rest))
    load = (Comment("XP = the panel's rows of E (at every column: where f = 0, X stays E)"),
            rows(Assign(pm("XP"), em()), every=True))
    panel = (
        *load,
        *stage(0, "k1", Assign(pm("KP"), k), Assign(pm("XP"), Bin("+", em(), Bin("*", h, k)))),
        *stage(1, "k2", Assign(pm("KP"), Bin("+", pm("KP"), Bin("*", Lit(2.0), k))),
               Assign(pm("XP"), Bin("+", em(), Bin("*", h, k)))),
        *stage(1, "k3", Assign(pm("KP"), Bin("+", pm("KP"), Bin("*", Lit(2.0), k))),
               Assign(pm("XP"), Bin("+", em(), Bin("*", dt, k)))),
        *stage(2, "k4", Assign(em(), Bin("+", em(), Bin("*", Bin("/", dt, Lit(6.0)), Bin("+", pm("KP"), k))))),
    )
    locals_ = (Local("dt", "real", Bin("-", t1, t0), constant=True), Local("h", "real", Bin("/", dt, Lit(2.0)), constant=True),
               Local("tm", "real", Bin("*", Lit(0.5), Bin("+", t0, t1)), constant=True), Local("k", "real"),
               Local("l", "index"), Local("r", "index"))
    return Function(
        "propagate", (Param("t0", "real"), Param("t1", "real")), None, locals_,
        (Comment("the possibly non-zero entries of F and Q at t0, tm and t1 (stage copies 0, 1, 2)"),
         Call("stage_FQ", (Int(0),)), *nominal, Call("stage_FQ", (Int(1),)), *final, Call("stage_FQ", (Int(2),)),
         For(p, ix(0), ix(Count("NPANEL")), panel),
         *mirror),
        comment)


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


def block_kind(beta: float, consider) -> str:
    """Which arrangement :func:`blocked_update` prints: ``consider`` (masked gains, rank 2k),
    ``kalman`` (no consider states, no underweighting: every form's gain is Kalman's) or
    ``span`` (no consider states, underweighting)."""
    if consider:
        return "consider"
    return "kalman" if beta == 0.0 else "span"


def block_arrays(kind: str) -> dict[str, tuple[str, ...]]:
    """The global work arrays of :func:`blocked_update` of ``kind`` (:func:`block_kind`): name ->
    shape, in the block size ``NBLOCK`` and the states ``N`` (``blk_p``, the number of deferred
    updates, is an index the printers declare too)."""
    sq = ("NBLOCK", "NBLOCK")
    out = {"blk_g": ("NBLOCK", "N"), "blk_s": sq, "blk_sh": sq}
    if kind != "kalman":
        out["blk_a"] = ("NBLOCK",)
    if kind == "consider":
        out.update({"blk_l": sq, "blk_w": ("NBLOCK", "N"), "blk_x": ("NBLOCK", "N"), "blk_u": ("N",)})
    elif kind == "kalman":
        out.update({"blk_m": ("NBLOCK", "N"), "blk_cf": sq, "blk_ci": sq})
    else:
        out.update({"blk_l": sq, "blk_m": ("NBLOCK", "N"), "blk_r": sq, "blk_cv": sq, "blk_t": sq,
                    "blk_c": ("NBLOCK",), "blk_kh": ("NBLOCK",)})
    return out


def blocked_update(form: str, beta: float, consider: tuple[int, ...], shrink_limit: float) -> tuple[Function, Function]:
    """``update(idx, b, nb, alpha2)`` -> residual sigma and ``update_flush()``: the scalar
    updates of one time deferred and applied in blocks of up to ``NBLOCK`` (docs/SEMANTICS.md
    "Blocked updates"; the numpy engine's :class:`lincov.engine.updates.BlockedUpdate`, the
    same algorithm).  ``update`` returns s2 = b' E_{j-1} b of the sequential form at once and
    leaves E untouched; ``update_flush`` applies the deferred block to E (upper triangle, mirrored)
    and must run before E is read (the main loop calls it after the measurements of a time).

    With E_0 the block's start and g_j = E_0 b_j (from E's rows: E stays exactly symmetric):

    * without consider states and underweighting (``kalman``) each update adds its row to the
      Cholesky factor C of ``S + diag(alpha2)`` and to C^-1, ``s2_j = C_jj (C^-1[j] . S[:, j])``,
      and the block is ``E -= H' H`` with ``H = C^-1 G`` (one rank-k product);
    * with underweighting and no consider states (``span``) every U_j lies in the span of the g_i:
      U_j = sum_i R[j][i] g_i with R from the k x k matrix S[l][j] = g_l' b_j,
      ``R[j] = e_j + sum_{i<j} c_i (R[i] . S[:, j]) R[i]``, ``s2_j = R[j] . S[:, j]`` and
      c_j the form's rank-one coefficient (``E_new = E + c U U'``); the block is Joseph's
      product of its steps, ``E += G' (Nm + Nm') G`` with the k x k
      ``Nm = Cv' (Sh Cv) - Cv'``, ``Cv = (I + L)^-T (R / kh)``, ``L[i][j] = (R S)[j][i] / kh_j``
      (i > j), ``Sh = (S + diag(alpha2)) / 2``: the n-sized work is ``M = (Nm + Nm') G`` and
      one rank-k product ``E += G' M``;
    * with consider states the gains are masked, so U_j = g_j + sum_{i<j} (x_i . b_j) w_i +
      (w_i . b_j) x_i with w_i = w_hat_i and x_i = (k_i / 2) w_i - U_i, and the block is
      ``E += V' H + H' V``, ``V = (I + L)^-T W``, ``L[i][j] = b_i . w_j``, ``H = Sh V - G``
      (rank 2k).

    An update j > 0 whose b' E_0 b exceeds ``shrink_limit`` times its s2 first flushes the block
    (E has shrunk that far in b's direction within it) and starts the next one; an update with
    k = s2 + alpha2 <= 0 leaves E unchanged and is not deferred."""
    i, j, l, m, q, r = (IxVar(v) for v in ("i", "j", "l", "m", "q", "r"))
    P = IxVar("blk_p")
    s2, kd, kh, x, y = Var("s2"), Var("kd"), Var("kh"), Var("x"), Var("y")
    again = BoolVar("again")
    kind = block_kind(beta, consider)
    masked = kind == "consider"

    def e(a, *idx):
        return Ref(a, tuple(ix(v) for v in idx))

    def add(a, b):
        return Bin("+", a, b)

    def mul(a, b):
        return Bin("*", a, b)

    def coefficients_times(dst: str, coef: str, src: str, lower: bool = False) -> Call:
        """dst[l] = sum_m coef[l][m] src[m] for the block's rows l (src, dst: rows of N; the
        terms in the order m = 0, 1, ... from 0; ``lower``: coef is lower triangular, with zeros
        above the diagonal, and the sums stop at m = l), by the runtimes' tiles."""
        return Call("block_rows_combine", (Name(dst), ix(P), Name(coef), Name(src), BoolLit(lower)))

    def half_m(into: str) -> For:
        """into = (S + diag(alpha2)) / 2 over the block."""
        return For(q, ix(0), ix(P), (For(r, ix(0), ix(P), (Assign(e(into, q, r), mul(Lit(0.5), e("blk_s", q, r))),)),
                                     Assign(e(into, q, q), add(e(into, q, q), mul(Lit(0.5), e("blk_a", q))))))

    def b_dot(row) -> tuple:
        """x = sum_q row[idx[q]] b[q]."""
        return (Assign(x, Lit(0.0)),
                For(q, ix(0), ix(Count("nb")),
                    (Assign(x, add(x, mul(Ref(row[0], (ix(row[1]), ix(Lookup("idx", ix(q))))), e("b", q)))),)))

    sigma = Cond(Cmp(">", s2, Lit(0.0)), Fn("sqrt", (s2,)), Lit(0.0))
    row = [
        Assign(again, BoolLit(False)),
        Call("rows_times", (Name("blk_g"), ix(P), Name("E"), Name("idx"), Name("b"), ix(Count("nb"))),
             "g = E_0 b = sum_q b[q] E[idx[q]] (E at the block's start, exactly symmetric: its rows)"),
        Comment("S[l][p] = S[p][l] = g_l' b (= b_l' E_0 b) for the block's updates l <= p"),
        For(l, ix(0), ix(P) + 1, (*b_dot(("blk_g", l)), Assign(e("blk_s", l, P), x), Assign(e("blk_s", P, l), x))),
        Assign(s2, Lit(0.0)),
    ]
    if kind == "kalman":
        row += [
            Comment("row p of M = S + diag(alpha2) = C C' (Cholesky, C lower) and of C^-1; the pivot is"),
            Comment("k_p = s2_p + alpha2_p, and s2_p = C[p][p] (C^-1[p] . S[:, p]) (Gaussian elimination)"),
            For(l, ix(0), ix(P), (
                Assign(x, e("blk_s", P, l)),
                For(m, ix(0), ix(l), (Assign(x, Bin("-", x, mul(e("blk_cf", P, m), e("blk_cf", l, m)))),)),
                Assign(e("blk_cf", P, l), Bin("/", x, e("blk_cf", l, l))),
            )),
            Assign(kd, add(e("blk_s", P, P), Var("alpha2"))),
            For(m, ix(0), ix(P), (Assign(kd, Bin("-", kd, mul(e("blk_cf", P, m), e("blk_cf", P, m)))),)),
            If(Cmp(">", kd, Lit(0.0)), (
                Assign(y, Fn("sqrt", (kd,))),
                Assign(e("blk_cf", P, P), y),
                Assign(e("blk_ci", P, P), Bin("/", Lit(1.0), y)),
                For(l, ix(0), ix(P), (
                    Assign(x, Lit(0.0)),
                    For(m, ix(l), ix(P), (Assign(x, add(x, mul(e("blk_cf", P, m), e("blk_ci", m, l)))),)),
                    Assign(e("blk_ci", P, l), Bin("/", Bin("-", Lit(0.0), x), y)),
                )),
                For(l, ix(0), ix(P) + 1, (Assign(s2, add(s2, mul(e("blk_ci", P, l), e("blk_s", l, P)))),)),
                Assign(s2, mul(s2, y)),
            ), (Assign(s2, Bin("-", kd, Var("alpha2"))),)),
        ]
    elif not masked:
        row += [
            Comment("U = sum_l R[p][l] g_l: R[p] = e_p + sum_{i<p} c_i (R[i] . S[:, p]) R[i]"),
            For(l, ix(0), ix(P), (Assign(e("blk_r", P, l), Lit(0.0)),)),
            Assign(e("blk_r", P, P), Lit(1.0)),
            For(i, ix(0), ix(P), (
                Assign(x, Lit(0.0)),
                For(l, ix(0), ix(i) + 1, (Assign(x, add(x, mul(e("blk_r", i, l), e("blk_s", P, l)))),)),
                Assign(x, mul(x, e("blk_c", i))),
                For(l, ix(0), ix(i) + 1, (Assign(e("blk_r", P, l), add(e("blk_r", P, l), mul(x, e("blk_r", i, l)))),)),
            )),
            Comment("s2 = b' U = R[p] . S[:, p]"),
            For(l, ix(0), ix(P) + 1, (Assign(s2, add(s2, mul(e("blk_r", P, l), e("blk_s", P, l)))),)),
        ]
    else:
        row += [
            Comment("U = g + sum_{l<p} (x_l . b) w_l + (w_l . b) x_l; L[p][l] = b' w_l"),
            For(i, ix(0), N, (Assign(e("blk_u", i), e("blk_g", P, i)),)),
            For(l, ix(0), ix(P), (
                *b_dot(("blk_w", l)), Assign(e("blk_l", P, l), x), Assign(y, x),
                *b_dot(("blk_x", l)),
                For(i, ix(0), N, (Assign(e("blk_u", i), add(add(e("blk_u", i), mul(x, e("blk_w", l, i))),
                                                            mul(y, e("blk_x", l, i)))),)),
            )),
            For(q, ix(0), ix(Count("nb")), (Assign(s2, add(s2, mul(e("b", q), Ref("blk_u", (ix(Lookup("idx", ix(q))),))))),)),
        ]
    row.append(If(Logic("and", Logic("not", IxEq(ix(P), ix(0))), Cmp(">", e("blk_s", P, P), mul(Lit(shrink_limit), s2))),
                  (Comment("E shrank too far in b's direction within the block: apply the block first"),
                   Call("update_flush"), Assign(again, BoolLit(True)))))
    body = [
        Assign(again, BoolLit(True)),
        While(again, tuple(row)),
        Assign(kd, add(s2, Var("alpha2"))),
        If(Logic("not", Cmp(">", kd, Lit(0.0))), (Comment("U = 0: every form leaves E unchanged"), Return(sigma))),
    ]
    if kind != "kalman":
        body.append(Assign(e("blk_a", P), Var("alpha2")))
        body.append(Assign(kh, add(mul(add(Lit(1.0), Lit(beta)), s2), Var("alpha2"))))
    if kind == "span":
        body.append(Comment({
            "optimal": "optimal: c = -1/k (E - w U')",
            "reduced": "reduced: c = [(k / kh - 1)^2 - 1] / k (thesis 2.5.2)",
            "joseph": "Joseph: c = (k / kh - 2) / kh (-w_hat U' - U w_hat' + k w_hat w_hat')",
            "shepperd": "Shepperd: c = -1/k + k (1/kh - 1/k)^2 (-k w w' + k (w_hat - w)(w_hat - w)')"}[form]))
        if form == "optimal":
            coef = Bin("/", Lit(-1.0), kd)
        elif form == "reduced":
            ratio = Bin("-", Bin("/", kd, kh), Lit(1.0))
            coef = Bin("/", Bin("-", mul(ratio, ratio), Lit(1.0)), kd)
        elif form == "joseph":
            coef = Bin("/", Bin("-", Bin("/", kd, kh), Lit(2.0)), kh)
        else:
            d = Bin("-", Bin("/", Lit(1.0), kh), Bin("/", Lit(1.0), kd))
            coef = add(Bin("/", Lit(-1.0), kd), mul(mul(kd, d), d))
        body += [Assign(e("blk_c", P), coef), Assign(e("blk_kh", P), kh)]
    elif masked:
        body += [
            Comment("w_hat = U / kh, zero on the consider states; x = (k/2) w_hat - U"),
            For(i, ix(0), N, (Assign(e("blk_w", P, i), Bin("/", e("blk_u", i), kh)),)),
            For(q, ix(0), ix(len(consider)), (Assign(Ref("blk_w", (ix(P), ix(Lookup("consider_index", ix(q))))), Lit(0.0)),)),
            For(i, ix(0), N, (Assign(e("blk_x", P, i), Bin("-", mul(e("blk_w", P, i), mul(Lit(0.5), kd)), e("blk_u", i))),)),
        ]
    body += [
        SetIndex(P, ix(P) + 1),
        If(IxEq(ix(P), ix(Count("NBLOCK"))), (Call("update_flush"),)),
        Return(sigma),
    ]
    locals_ = [Local("s2", "real"), Local("kd", "real"), Local("x", "real"), Local("again", "bool")]
    if kind != "kalman":
        locals_.append(Local("kh", "real"))
    if kind != "span":
        locals_.append(Local("y", "real"))
    update = Function(
        "update", (Param("idx", "indices"), Param("b", "reals"), Param("nb", "count"), Param("alpha2", "real")),
        "real", tuple(locals_), tuple(body),
        ("scalar measurement update (thesis 2.3.2, 2.5.2; SEMANTICS.md), deferred: s2 = b' E_{j-1} b now,",
         "E in blocks by update_flush; residual_sigma = sqrt(s2) (a rounding-negative s2 reads as 0)"))

    # ---- the block
    if kind == "kalman":
        flush = [
            Comment("Sh = C^-1 (lower triangular, zeros above): the change is -G' M^-1 G = -H' H with H = C^-1 G"),
            For(q, ix(0), ix(P), (
                For(m, ix(0), ix(q) + 1, (Assign(e("blk_sh", q, m), e("blk_ci", q, m)),)),
                For(m, ix(q) + 1, ix(P), (Assign(e("blk_sh", q, m), Lit(0.0)),)),
            )),
            Comment("M = H = Sh G; G <- -H; E += H' (-H) (one rank-k product on the upper triangle, mirrored)"),
            coefficients_times("blk_m", "blk_sh", "blk_g", lower=True),
            For(l, ix(0), ix(P), (For(j, ix(0), N, (Assign(e("blk_g", l, j), Bin("-", Lit(0.0), e("blk_m", l, j))),)),)),
            Call("rank_k_symmetric", (Name("E"), ix(P), Name("blk_m"), Name("blk_g"), BoolLit(True))),
        ]
    elif not masked:
        flush = [
            Comment("L[i][j] = (R S)[j][i] / kh_j for i > j (b_i' w_hat_j), R S in T"),
            For(j, ix(0), ix(P), (
                For(i, ix(0), ix(P), (Assign(e("blk_t", j, i), Lit(0.0)),)),
                For(l, ix(0), ix(j) + 1, (
                    Assign(x, e("blk_r", j, l)),
                    For(i, ix(0), ix(P), (Assign(e("blk_t", j, i), add(e("blk_t", j, i), mul(x, e("blk_s", l, i)))),)),
                )),
                For(i, ix(j) + 1, ix(P), (Assign(e("blk_l", i, j), Bin("/", e("blk_t", j, i), e("blk_kh", j))),)),
            )),
            Comment("Cv = (I + L)^-T (R / kh) by back substitution"),
            For(j, ix(0), ix(P), (
                For(m, ix(0), ix(P), (Assign(e("blk_cv", j, m), Lit(0.0)),)),
                For(m, ix(0), ix(j) + 1, (Assign(e("blk_cv", j, m), Bin("/", e("blk_r", j, m), e("blk_kh", j))),)),
                For(i, ix(j) + 1, ix(P), (
                    Assign(x, e("blk_l", i, j)),
                    For(m, ix(0), ix(P), (Assign(e("blk_cv", j, m), Bin("-", e("blk_cv", j, m), mul(x, e("blk_cv", i, m)))),)),
                )),
            ), reverse=True),
            Comment("Sh = (S + diag(alpha2)) / 2; T = Sh Cv; Nm = Cv' T - Cv'; Sh <- Nm + Nm'"),
            half_m("blk_sh"),
            For(q, ix(0), ix(P), (
                For(m, ix(0), ix(P), (Assign(e("blk_t", q, m), Lit(0.0)),)),
                For(r, ix(0), ix(P), (
                    Assign(x, e("blk_sh", q, r)),
                    For(m, ix(0), ix(P), (Assign(e("blk_t", q, m), add(e("blk_t", q, m), mul(x, e("blk_cv", r, m)))),)),
                )),
            )),
            For(q, ix(0), ix(P), (
                For(m, ix(0), ix(P), (Assign(e("blk_l", q, m), Lit(0.0)),)),
                For(r, ix(0), ix(P), (
                    Assign(x, e("blk_cv", r, q)),
                    For(m, ix(0), ix(P), (Assign(e("blk_l", q, m), add(e("blk_l", q, m), mul(x, e("blk_t", r, m)))),)),
                )),
                For(m, ix(0), ix(P), (Assign(e("blk_l", q, m), Bin("-", e("blk_l", q, m), e("blk_cv", m, q))),)),
            )),
            For(q, ix(0), ix(P), (For(m, ix(0), ix(P), (
                Assign(e("blk_sh", q, m), add(e("blk_l", q, m), e("blk_l", m, q))),)),)),
            Comment("M = (Nm + Nm') G"),
            coefficients_times("blk_m", "blk_sh", "blk_g"),
            Comment("E += G' M (one rank-k product on the upper triangle, mirrored into the lower one)"),
            Call("rank_k_symmetric", (Name("E"), ix(P), Name("blk_g"), Name("blk_m"), BoolLit(False))),
        ]
    else:
        flush = [
            Comment("V = (I + L)^-T W by back substitution, in place of W"),
            For(j, ix(0), ix(P), (For(i, ix(j) + 1, ix(P), (
                Assign(x, e("blk_l", i, j)),
                For(m, ix(0), N, (Assign(e("blk_w", j, m), Bin("-", e("blk_w", j, m), mul(x, e("blk_w", i, m)))),)),
            )),), reverse=True),
            Comment("H = Sh V - G in place of X, Sh = (S + diag(alpha2)) / 2"),
            half_m("blk_sh"),
            coefficients_times("blk_x", "blk_sh", "blk_w"),
            For(l, ix(0), ix(P), (For(j, ix(0), N, (Assign(e("blk_x", l, j), Bin("-", e("blk_x", l, j), e("blk_g", l, j))),)),)),
            Comment("E += V' H + H' V (a rank-2k product as two rank-k ones on the upper triangle, each mirrored)"),
            Call("rank_k_symmetric", (Name("E"), ix(P), Name("blk_w"), Name("blk_x"), BoolLit(False))),
            Call("rank_k_symmetric", (Name("E"), ix(P), Name("blk_x"), Name("blk_w"), BoolLit(False))),
        ]
    flush.append(SetIndex(P, ix(0)))
    flush_locals = [] if kind == "kalman" else [Local("x", "real")]
    update_flush = Function(
        "update_flush", (), None, tuple(flush_locals),
        (If(Logic("not", IxEq(ix(P), ix(0))), tuple(flush)),),
        ("the deferred updates applied to E as one block (SEMANTICS.md \"Blocked updates\")",))
    return update, update_flush
