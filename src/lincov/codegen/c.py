"""The C99 printer: a code model (:mod:`lincov.codegen.model`) -> ``mission.c``.

The generated program follows the thesis's structure (4.4): initialization
(4.4.1: covariance, consider flags, bodies, orbiters, constant F and Q
entries) and the main simulation loop (4.4.2: propagate the nominal states
and the covariance, then schedule, gate and process the measurements).  It
runs exactly docs/SEMANTICS.md.  Plain C99 and libm, double precision.

Expressions are printed by :class:`MissionCPrinter`, a subclass of SymPy's
C99 printer with common-subexpression elimination per block; it refuses what
it cannot print (:class:`~lincov.codegen.model.CodegenError` naming the
expression) instead of renaming or casting silently.
"""
from __future__ import annotations

import re

from sympy.printing.c import C99CodePrinter

from lincov.astro.rotation import pole as body_pole
from lincov.codegen.model import TIME_TOL, CodegenError, CodeModel, MatrixBlock, schedule_runs
from lincov.codegen.printing import EXACT_INT, CseBlocks, ExactPrinting, comment_text, finite_repr, plus
from lincov.codegen.routines import block_arrays, block_diagonal, block_kind, blocked_update, rk4_propagate, stm_propagate
from lincov.model.blocking import SHRINK_LIMIT, program_block_size
from lincov.codegen.runtime_files import runtime_source
from lincov.codegen.statements import CPrinter
from lincov.codegen.sparsity import (CopyRun, DiagonalRun, component_tables, copy_steps, panel_chain, panel_plan, q_steps,
                                     transpose_steps)

INDENT = "    "
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


# --------------------------------------------------------------------------
# Expression printer
# --------------------------------------------------------------------------
class MissionCPrinter(ExactPrinting, C99CodePrinter):
    """C99 expressions over the program's variables.

    ``symbols`` maps every SymPy symbol an expression may contain (signals,
    time, CSE temporaries) to its C spelling; any other symbol is an error
    (the names, number and refusal rules are :class:`ExactPrinting`'s).
    """

    printmethod = "_lincov_c"
    target = "C99"
    target_real = "a C99 double"
    floor_call = "floor"

    def __init__(self, symbols: dict):
        super().__init__({"strict": True})
        self.symbol_map = dict(symbols)
        self.math_macros = {}  # M_PI & co. are not C99: print literals instead

    def literal(self, v: float) -> str:
        return _num(v)

    # ---- numbers: exact round trip or refusal
    def _print_Float(self, flt):
        return c_float(float(flt), shown=flt)

    def _print_Integer(self, expr):
        v = int(expr)
        if abs(v) <= 2**31 - 1:
            return str(v)
        if abs(v) <= EXACT_INT:
            return repr(float(v))
        raise CodegenError(f"the integer {v} has no exact double representation")

    def _print_BooleanTrue(self, expr):
        return "1"

    def _print_BooleanFalse(self, expr):
        return "0"

    def _print_Piecewise(self, expr):
        out = self._print(self._piecewise_otherwise(expr))
        for e, c in reversed(expr.args[:-1]):
            out = f"(({self._print(c)}) ? ({self._print(e)}) : ({out}))"
        return out


def c_string(s: str) -> str:
    """A C string literal for ``s`` (UTF-8 bytes, non-printables in octal;
    ``"``, ``\\`` and ``?`` escaped, so no trigraph forms).  A NUL is refused: C
    strings end there (the loader refuses control characters before this)."""
    if "\0" in s:
        raise CodegenError(f"the text {s!r} holds a NUL character, which a C string cannot hold")
    out = []
    for byte in s.encode("utf-8"):
        ch = chr(byte)
        if ch in '"\\':
            out.append("\\" + ch)
        elif 32 <= byte < 127 and ch != "?":
            out.append(ch)
        else:
            out.append(f"\\{byte:03o}")
    return '"' + "".join(out) + '"'


def c_comment(s: str) -> str:
    """Mission text inside a C block comment (:func:`comment_text`): ``*`` and
    ``?`` are escaped too, so no ``*/`` closes the comment, no ``/*`` opens one
    and no trigraph (``??/`` is a backslash in C99) forms."""
    return comment_text(s, "*?")


def c_float(v: float, shown=None) -> str:
    """A C99 double literal denoting exactly ``v`` (the shortest round-trip decimal)."""
    s = finite_repr(v, "C99", shown)
    if "e" not in s and "." not in s:
        s += ".0"
    return s


_num = c_float

#: the printer of the statement trees the C and Ada printers share (lincov/codegen/routines.py)
_STATEMENTS = CPrinter(indent=INDENT, literal=c_float)


# --------------------------------------------------------------------------
# Blocks of straight-line code with CSE
# --------------------------------------------------------------------------
class _Emitter(CseBlocks):
    printer = MissionCPrinter
    temp_prefix = "c"

    def __init__(self, model: CodeModel):
        base_symbols = {model.time_symbol: "t"}
        for sym, ref in model.signals.items():
            base_symbols[sym] = f"{model.platforms[ref.platform].name}_{ref.quantity}[{ref.component}]"
        super().__init__(model, base_symbols)

    def cse_block(self, targets: list[str], exprs: list, indent: str, what: str, int_targets=()) -> list[str]:
        """``target = expr;`` lines with common subexpressions hoisted into
        ``const double c<k>`` locals (sympy.cse), in their own ``{ }`` scope."""
        temps, reduced, pr = self.reduce(exprs, what)
        lines = []
        for name, boolean, text in temps:
            lines.append(f"{indent}{INDENT}const {'int' if boolean else 'double'} {name} = {text};")
        for tgt, e in zip(targets, reduced):
            lines.append(f"{indent}{INDENT}{tgt} = {self.text(pr, e, what)};")
        if temps:
            return [f"{indent}{{"] + lines + [f"{indent}}}"]
        return [ln[len(INDENT):] for ln in lines]


def _range_label(blk: MatrixBlock, which: str) -> str:
    m, k = blk.shape
    return f"{which}[{blk.row0}:{blk.row0 + m}, {blk.col0}:{blk.col0 + k}]: {c_comment(blk.label)}"


# --------------------------------------------------------------------------
# Fixed parts of the program (kernels, lincov/codegen/runtime/c/); only the needed ones are emitted
# --------------------------------------------------------------------------
_IO = runtime_source("c", "results_io.c")

_GRAVITY = runtime_source("c", "gravity.c")

_HERMITE = runtime_source("c", "hermite.c")

_ROTATION = runtime_source("c", "rotation.c")

_ORBIT = runtime_source("c", "orbit.c")

_TABLE = runtime_source("c", "table.c")

_PSD = runtime_source("c", "psd.c")
_RANK_K = runtime_source("c", "rank_k.c")
_BLOCK_ROWS = runtime_source("c", "block_rows.c")


# --------------------------------------------------------------------------
# The program
# --------------------------------------------------------------------------
def print_program(model: CodeModel, version: str = "") -> str:
    """The text of ``mission.c`` for ``model``."""
    m = model
    for what, names in (("platform", [p.name for p in m.platforms]), ("body", [b.name for b in m.bodies])):
        for nm in names:
            if not _IDENT.fullmatch(nm):
                raise CodegenError(
                    f"{what} name {nm!r} is not a C identifier ([A-Za-z_][A-Za-z0-9_]*); "
                    "the generator does not rename silently: rename it in the mission"
                )
    em = _Emitter(m)
    n = m.n
    L: list[str] = []
    add = L.append
    kinds = {p.kind for p in m.platforms}
    need_rotation = "fixed" in kinds or any(p.kind == "tabulated" and p.frame == "body_fixed" for p in m.platforms)
    s_used = _specific_force_used(m)  # S = a - g(r) is computed for these platforms only
    # the bodies some code reads: orbits, rotations and the gravity of a used S
    body_read = sorted({p.body for k, p in enumerate(m.platforms) if p.body >= 0 and (
        p.kind in ("orbiter", "fixed") or (p.kind == "tabulated" and p.frame == "body_fixed") or k in s_used)})
    need_gravity = any(p.body >= 0 and (p.kind == "orbiter" or k in s_used) for k, p in enumerate(m.platforms))
    need_table = "tabulated" in kinds
    need_orbit = "orbiter" in kinds
    need_hermite = need_table or need_orbit

    # ---- heading
    add(f"/* mission.c: linear covariance analysis of {c_comment(m.name)!s}")
    add(f" * generated by lincov {version} from its Problem (spec sha256 {m.spec_sha256 or 'n/a'}).")
    add(" * Do not edit: regenerate with `lincov codegen`.  Semantics: lincov docs/SEMANTICS.md;")
    add(" * structure: thesis 4.4 (4.4.1 initialization, 4.4.2 main simulation loop).")
    add(f" * Usage: mission [-d DATA_DIR] RESULTS   (trajectory files are read from DATA_DIR,")
    add(" * by default the directory of the program). */")
    add("#include <math.h>")
    add("#include <stdint.h>")
    add("#include <stdio.h>")
    add("#include <stdlib.h>")
    add("#include <string.h>")
    add("")
    add(f"#define N {n} /* error states */")
    add(f"#define NGROUP {len(m.groups)}")
    add(f"#define NPLAT {len(m.platforms)}")
    add(f"#define NMEAS {len(m.measurements)}")
    add(f"#define TIME_TOL {_num(TIME_TOL)} /* s: the time tolerance of every comparison of the run semantics */")
    add("")

    # ---- state layout
    add("/* ---- error state vector (thesis figure 2-1) ---- */")
    add("static const char *const state_name[N] = {")
    for i in range(n):
        add(f"{INDENT}{c_string(m.state_names[i])}, /* {i} */")
    add("};")
    add("static const char *const state_units[N] = {" + ", ".join(c_string(u) for u in m.state_units) + "};")
    add("static const int state_consider[N] = {" + ", ".join("1" if c else "0" for c in m.consider) + "};")
    add("static const char *const group_name[NGROUP] = {" + ", ".join(c_string(g[0]) for g in m.groups) + "};")
    add("static const int group_start[NGROUP] = {" + ", ".join(str(g[1]) for g in m.groups) + "};")
    add("static const int group_stop[NGROUP] = {" + ", ".join(str(g[2]) for g in m.groups) + "};")
    add("static const int state_group[N] = {" + ", ".join(str(g) for g in m.group_of_state) + "};")
    add("")
    add("/* covariance E, dynamics F and noise intensity Q (thesis 2.3.1) */")
    if m.integrator == "rk4" and not any(blk.entries for blk in (*m.F_blocks, *m.Q_blocks)):
        add("static double E[N][N]; /* F = 0 and Q = 0: the rk4 step leaves E unchanged */")
    else:
        add("static double E[N][N], F[N][N], Q[N][N];")
    add("")
    if m.measurements:
        add("static const char *const meas_name[NMEAS] = {" + ", ".join(c_string(x.name) for x in m.measurements) + "};")
        add("static const char *const meas_sensor[NMEAS] = {" + ", ".join(c_string(x.sensor) for x in m.measurements) + "};")
        add("static const char *const meas_target[NMEAS] = {" + ", ".join(c_string(x.target) for x in m.measurements) + "};")
        add("")
    add(_IO.strip("\n"))
    add("")

    # ---- bodies and platforms
    add("/* ---- celestial bodies (thesis 2.1.1: single body at the inertial origin) ---- */")
    add("typedef struct { double mu, radius, w[3], j2; int j2_on; double pole[3]; } body_t;")
    for b in (m.bodies[k] for k in body_read):  # only referenced ones
        pole = [float(c) for c in body_pole(b.rotation)]
        j2_on = 1 if (b.gravity == "j2" and b.j2 != 0.0) else 0
        add(
            f"static const body_t body_{b.name} = {{{_num(b.mu)}, {_num(b.radius)}, "
            f"{{{', '.join(_num(c) for c in b.rotation)}}}, {_num(b.j2)}, {j2_on}, "
            f"{{{', '.join(_num(c) for c in pole)}}}}}; /* {c_comment(b.name)}: mu m^3/s^2, radius m, w rad/s, J2 ({b.gravity}) */"
        )
    if need_gravity:
        add(_GRAVITY.strip("\n"))
    if need_hermite:
        add(_HERMITE.strip("\n"))
    if need_rotation:
        add(_ROTATION.strip("\n"))
    if need_orbit:
        add(_ORBIT.strip("\n"))
    if need_table:
        add(_TABLE.strip("\n"))
    add("")
    add("/* ---- nominal signals: inertial r, v, a and specific force S = a - g(r) of every platform ---- */")
    for k, p in enumerate(m.platforms):
        s_decl = f", {p.name}_S[3]" if k in s_used or p.kind == "orbiter" else ""
        add(f"static double {p.name}_r[3], {p.name}_v[3], {p.name}_a[3]{s_decl}; /* {c_comment(p.kind)} */")
    for p in m.platforms:
        if p.kind == "orbiter":
            add(f"static orbit_t orbit_{p.name};")
        elif p.kind == "tabulated":
            add(f"static table_t table_{p.name} = {{{c_string(p.table_file)}, 0, 0, NULL, NULL, NULL, NULL}};")
        elif p.kind == "fixed":
            add(f"static const double {p.name}_rb[3] = {{{', '.join(_num(c) for c in p.r_body)}}}; /* body-fixed position, m */")
    add("")

    def body_ref(p):
        return f"&body_{m.bodies[p.body].name}" if p.body >= 0 else "NULL"

    # initialization of nominal states
    add("static void nominal_init(void)")
    add("{")
    init_lines = []
    for p in m.platforms:
        if p.kind == "orbiter":
            if p.body < 0:
                raise CodegenError(f"orbiter {p.name} has no central body")
            o = f"orbit_{p.name}"
            init_lines.append(f"{INDENT}/* {c_comment(p.name)}: orbiter about {c_comment(m.bodies[p.body].name)}, initial inertial state (thesis 4.4.1, eq. 3-4) */")
            init_lines.append(f"{INDENT}{o}.body = {body_ref(p)};")
            for i in range(3):
                init_lines.append(f"{INDENT}{o}.r0[{i}] = {_num(p.r0[i])}; {o}.v0[{i}] = {_num(p.v0[i])};")
            init_lines.append(f"{INDENT}gravity({o}.body, {o}.r0, {o}.a0);")
        elif p.kind == "tabulated":
            init_lines.append(f"{INDENT}/* {c_comment(p.name)}: trajectory table {c_comment(p.table_file)} ({c_comment(p.frame)}) */")
            init_lines.append(f"{INDENT}table_read(&table_{p.name}, {p.table_rows}L);")
            if p.table_rows < 2:
                raise CodegenError(f"trajectory {p.name} has {p.table_rows} rows; at least 2 are needed")
    L.extend(init_lines or [f"{INDENT}/* no orbiter or table */"])
    add("}")
    add("")

    add("/* nominal states of every platform at time t, stage 0/1/2 of the step [t0, t1] (thesis 4.4.2) */")
    add("static void nominal_at(double t, int stage, double t0, double t1)")
    add("{")
    used = set()
    body_lines = []
    rotated = sorted({p.body for p in m.platforms if p.kind == "fixed"})  # one R(t) per body, shared
    for bi in rotated:
        add(f"{INDENT}double R_{m.bodies[bi].name}[3][3]; /* body-fixed -> inertial of {c_comment(m.bodies[bi].name)} at t */")
    for bi in rotated:
        body_lines.append(f"{INDENT}body_to_inertial(&body_{m.bodies[bi].name}, t, R_{m.bodies[bi].name});")
    for k, p in enumerate(m.platforms):
        nm = p.name
        if p.kind == "orbiter":
            body_lines.append(f"{INDENT}orbit_at(&orbit_{nm}, stage, t0, t1, t, {nm}_r, {nm}_v, {nm}_a, {nm}_S);")
            used |= {"t", "stage", "t0", "t1"}
        elif p.kind == "tabulated":
            used.add("t")
            body_lines.append(f"{INDENT}/* {c_comment(nm)}: tabulated ({c_comment(p.frame)}) */")
            if p.frame == "body_fixed":
                body_lines.append(f"{INDENT}{{")
                body_lines.append(f"{INDENT}{INDENT}double R[3][3], rb[3], vb[3], ab[3], x[3], y[3], z[3];")
                body_lines.append(f"{INDENT}{INDENT}int i;")
                body_lines.append(f"{INDENT}{INDENT}const body_t *b = {body_ref(p)};")
                body_lines.append(f"{INDENT}{INDENT}table_at(&table_{nm}, t, rb, vb, ab);")
                body_lines.append(f"{INDENT}{INDENT}body_to_inertial(b, t, R);")
                body_lines.append(f"{INDENT}{INDENT}/* r = R r_b, v = R (v_b + w x r_b), a = R (a_b + 2 w x v_b + w x (w x r_b)) */")
                body_lines.append(f"{INDENT}{INDENT}rotate(R, rb, {nm}_r);")
                body_lines.append(f"{INDENT}{INDENT}cross(b->w, rb, x);")
                body_lines.append(f"{INDENT}{INDENT}for (i = 0; i < 3; ++i) y[i] = vb[i] + x[i];")
                body_lines.append(f"{INDENT}{INDENT}rotate(R, y, {nm}_v);")
                body_lines.append(f"{INDENT}{INDENT}cross(b->w, vb, y);")
                body_lines.append(f"{INDENT}{INDENT}cross(b->w, x, z);")
                body_lines.append(f"{INDENT}{INDENT}for (i = 0; i < 3; ++i) y[i] = ab[i] + 2.0 * y[i] + z[i];")
                body_lines.append(f"{INDENT}{INDENT}rotate(R, y, {nm}_a);")
                body_lines.append(f"{INDENT}}}")
            else:
                body_lines.append(f"{INDENT}table_at(&table_{nm}, t, {nm}_r, {nm}_v, {nm}_a);")
        elif p.kind == "fixed":
            used.add("t")
            body_lines.append(f"{INDENT}/* {c_comment(nm)}: fixed on {c_comment(m.bodies[p.body].name)}: r = R(t) r_b, v = w x r, a = w x v */")
            body_lines.append(f"{INDENT}rotate(R_{m.bodies[p.body].name}, {nm}_rb, {nm}_r);")
            body_lines.append(f"{INDENT}cross(body_{m.bodies[p.body].name}.w, {nm}_r, {nm}_v);")
            body_lines.append(f"{INDENT}cross(body_{m.bodies[p.body].name}.w, {nm}_v, {nm}_a);")
        if p.kind != "orbiter" and k not in s_used:
            body_lines.append(f"{INDENT}/* {c_comment(nm)}: its specific force S is not used */")
        elif p.kind != "orbiter":
            # S = a - g(r)
            if p.body >= 0:
                body_lines.append(f"{INDENT}{{")
                body_lines.append(f"{INDENT}{INDENT}double g[3];")
                body_lines.append(f"{INDENT}{INDENT}int i;")
                body_lines.append(f"{INDENT}{INDENT}gravity({body_ref(p)}, {nm}_r, g);")
                body_lines.append(f"{INDENT}{INDENT}for (i = 0; i < 3; ++i) {nm}_S[i] = {nm}_a[i] - g[i];")
                body_lines.append(f"{INDENT}}}")
            else:
                body_lines.append(f"{INDENT}memcpy({nm}_S, {nm}_a, sizeof {nm}_S); /* free space: g = 0 */")
    for v in ("t", "stage", "t0", "t1"):
        if v not in used:
            add(f"{INDENT}(void){v};")
    L.extend(body_lines)
    add("}")
    add("")

    # ---- F and Q
    def matrix_fn(name: str, comment: str, blocks, const: bool) -> None:
        add(f"/* {comment} */")
        add(f"static void {name}({'void' if const else 'double t'})")
        add("{")
        em.uses_t = False
        lines = []
        for which, blist in blocks:
            for blk in blist:
                if blk.constant != const:
                    continue
                lines.append(f"{INDENT}/* {_range_label(blk, which)} */")
                targets, exprs = [], []
                for en in blk.entries:
                    targets.append(f"{which}[{en.row}][{en.col}]")
                    exprs.append(en.expr)
                lines.extend(em.cse_block(targets, exprs, INDENT, f"{which} block {blk.label!r}"))
        if not const and not em.uses_t:
            add(f"{INDENT}(void)t;")
        L.extend(lines or [f"{INDENT}/* none */"])
        add("}")
        add("")

    matrix_fn("dynamics_init", "constant entries of F and Q, set once (thesis 4.4.1)",
              [("F", m.F_blocks), ("Q", m.Q_blocks)], True)
    matrix_fn("dynamics_at", "time-varying entries of F and Q at a stage time (thesis 4.4.2)",
              [("F", m.F_blocks), ("Q", m.Q_blocks)], False)

    # ---- Q added through its non-zero entries only (stm: the step's Q0, Qm, Q1)
    q_start = len(L)
    add("/* out += Q through the non-zero entries of Q only (symmetric: upper entries added twice) */")
    add("static void add_Q(double (*out)[N])")
    add("{")
    q_lines = []
    q_uses_i = False
    for blk in m.Q_blocks:
        q_lines.append(f"{INDENT}/* {_range_label(blk, 'Q')} */")
        for en in q_steps(blk.entries):
            if isinstance(en, DiagonalRun):
                q_lines.append(f"{INDENT}for (i = {en.first}; i < {en.stop}; ++i) out[i][i] += Q[i][i];")
                q_uses_i = True
            elif en.row == en.col:
                q_lines.append(f"{INDENT}out[{en.row}][{en.row}] += Q[{en.row}][{en.row}];")
            else:
                q_lines.append(f"{INDENT}out[{en.row}][{en.col}] += Q[{en.row}][{en.col}]; out[{en.col}][{en.row}] += Q[{en.row}][{en.col}];")
    add(f"{INDENT}int i;")
    if not q_uses_i:
        add(f"{INDENT}(void)i;")
    if not m.Q_blocks:
        add(f"{INDENT}(void)out; (void)Q; /* Q = 0 */")
    L.extend(q_lines)
    add("}")
    add("")
    if m.integrator == "rk4":
        del L[q_start:]
    add("#define TILE 32")
    if m.integrator == "stm":
        add("/* A[j][i] = A[i][j] for j > i, by tiles: the lower triangle mirrors the upper one */")
        add("static void mirror(double (*A)[N])")
        add("{")
        add(f"{INDENT}int ib, jb, i, j;")
        add(f"{INDENT}for (ib = 0; ib < N; ib += TILE)")
        add(f"{INDENT}{INDENT}for (jb = ib; jb < N; jb += TILE) {{")
        add(f"{INDENT}{INDENT}{INDENT}const int ie = ib + TILE < N ? ib + TILE : N, je = jb + TILE < N ? jb + TILE : N;")
        add(f"{INDENT}{INDENT}{INDENT}for (i = ib; i < ie; ++i)")
        add(f"{INDENT}{INDENT}{INDENT}{INDENT}for (j = (jb > i + 1 ? jb : i + 1); j < je; ++j) A[j][i] = A[i][j];")
        add(f"{INDENT}{INDENT}}}")
        add("}")
    add("")
    if m.integrator == "rk4":
        plan = panel_plan(n, m.F_product, m.Q_blocks, m.F_components)
        if plan.panels:  # (F = 0 and Q = 0: E never changes)
            L.extend(_panel_lines(m, plan))
            add("")

    # ---- propagation
    add("/* ---- covariance propagation over one step (SEMANTICS.md); every step below is")
    add(" * elementwise on symmetric matrices, so E stays exactly symmetric ---- */")
    if m.integrator == "rk4":
        L.extend(_STATEMENTS.function(rk4_propagate(plan)))
    else:
        comps = m.F_components
        comp_of, first, members = component_tables(n, comps)
        add("/* stm (SEMANTICS.md): the step's fourth-order Magnus generator of [[F, Q], [0, -F']] from F and Q")
        add(" * at t0, tm and t1: Omega = dt/6 (F0 + 4 Fm + F1) + dt^2/12 [dF, Fm] and")
        add(" * S = dt/6 (Q0 + 4 Qm + Q1) - dt^2/12 (W + W'), W = Fm dQ - dF Qm (dF = F1 - F0, dQ = Q1 - Q0);")
        add(" * Phi = expm(Omega) and Qd = int_0^1 expm(Omega s) S expm(Omega s)' ds (Van Loan) by scaling,")
        add(" * Taylor series of degree 12 and doubling; E <- Phi E Phi' + Qd. Exact when F and Q are constant. */")
        add("static double F0s[N][N], Fms[N][N], Q0s[N][N], Qms[N][N], Q1s[N][N], Om[N][N], Am[N][N], Sg[N][N];")
        add("static double Phi[N][N], Qd[N][N], T1m[N][N], X1[N][N], X2[N][N], P2[N][N], P4[N][N], P5[N][N];")
        add(f"/* components of F's coupling graph ({len(comps)}): " + "; ".join(
            (f"{c_comment(m.state_names[c[0]])}..{c_comment(m.state_names[c[-1]])}")
            for c in comps if len(c) > 1) + " coupled; the others alone */")
        add("static const int comp_of[N] = {" + ", ".join(map(str, comp_of)) + "};")
        add(f"static const int comp_first[{len(first)}] = {{" + ", ".join(map(str, first)) + "};")
        add("static const int comp_member[N] = {" + ", ".join(map(str, members)) + "};")
        for fn in block_diagonal():
            L.extend(_STATEMENTS.function(fn))
        L.extend(_STATEMENTS.function(stm_propagate()))
    add("")

    # ---- scalar update
    add(_RANK_K.strip("\n"))
    add("")
    beta = m.underweighting
    cons_idx = [i for i, c in enumerate(m.consider) if c]
    if m.measurements:
        consider = tuple(cons_idx) if m.update in ("joseph", "shepperd") else ()
        add("/* ---- scalar measurement updates, deferred and applied in blocks (SEMANTICS.md \"Blocked updates\") ---- */")
        add(_BLOCK_ROWS.strip("\n"))
        add(f"#define NBLOCK {program_block_size(n)} /* updates a block (lincov.model.blocking) */")
        for name, shape in block_arrays(block_kind(beta, consider)).items():
            add(f"static double {name}" + "".join(f"[{d}]" for d in shape) + ";")
        add("static int blk_p; /* deferred updates */")
        if consider:
            add("static const int consider_index[] = {" + ", ".join(map(str, consider)) + "};")
        add("static void update_flush(void);")
        add("/* A += G' M on the upper triangle, mirrored into the lower one (rank_k.c; termwise: M = -G) */")
        add("static void rank_k_symmetric(double (*A)[N], int p, double (*G)[N], double (*M)[N], int termwise)")
        add("{ rank_k_rows(A, p, G, M, 0, N, termwise ? 1 : 2); }")
        add("/* Y[r] = sum_{m<p} C[r][m] X[m] for r < p (block_rows.c; lower: C lower triangular) */")
        add("static void block_rows_combine(double (*Y)[N], int p, double (*C)[NBLOCK], double (*X)[N], int lower)")
        add("{ rows_combine(Y, p, p, &C[0][0], NBLOCK, X, lower); }")
        update, flush = blocked_update(m.update, beta, consider, SHRINK_LIMIT)
        L.extend(_STATEMENTS.function(update))
        L.extend(_STATEMENTS.function(flush))
        add("")
        add("static uint64_t n_meas_records;")
        add("/* measurement records wait in a buffer of their own and go to the file in blocks, between")
        add(" * the other records (the reader gathers the records of each tag: long runs read fastest) */")
        add("static unsigned char meas_buf[22 * 32768];")
        add("static size_t meas_len;")
        add("static void flush_measurements(void)")
        add("{")
        add(f"{INDENT}if (meas_len) put_bytes(meas_buf, meas_len);")
        add(f"{INDENT}meas_len = 0;")
        add("}")
        add("static void log_measurement(double t, int meas, int taken, double residual_sigma)")
        add("{")
        add(f"{INDENT}unsigned char *r; /* 'M', f64 t, u32 measurement, u8 taken, f64 residual sigma */")
        add(f"{INDENT}if (meas_len + 22 > sizeof meas_buf) flush_measurements();")
        add(f"{INDENT}r = meas_buf + meas_len;")
        add(f"{INDENT}r[0] = 'M'; le_f64(r + 1, t); le_u32(r + 9, (uint32_t)meas); r[13] = (unsigned char)taken; le_f64(r + 14, residual_sigma);")
        add(f"{INDENT}meas_len += 22;")
        add(f"{INDENT}++n_meas_records;")
        add("}")
        add("")

    # ---- measurements: one kernel per form, a row of tables per measurement
    # a variance of the trajectory is checked over the run (a constant one was checked at load)
    varying = any(f.varying_variance for f in m.forms)
    if varying:
        add("static void negative_variance(double t, const char *name, const char *source, double alpha2);")
        add("static const char *const meas_source[NMEAS] = {" + ", ".join(c_string(x.variance_source) for x in m.measurements) + "};")
        add("")
    L.extend(_form_tables_and_kernels(em, m))

    # ---- schedules
    add("/* ---- measurement schedules (thesis 4.4.2): due when next <= t + TIME_TOL, then next += 1/f;")
    add(" * the sensor is off inside any closed off period (widened by TIME_TOL) ---- */")
    if m.schedules:
        add(f"static double sched_next[{len(m.schedules)}];")
    add("static void measurements_at(double t)")
    add("{")
    if not m.schedules:
        add(f"{INDENT}(void)t;")
    runs = [schedule_runs(m, s) for s in m.schedules]
    if any(b - a > 1 for r in runs for _, a, b in r):
        add(f"{INDENT}int i;")
    for si, s in enumerate(m.schedules):
        add(f"{INDENT}/* schedule {si}: {c_comment(s.sensor)} at {_num(s.frequency)} Hz */")
        add(f"{INDENT}if (sched_next[{si}] <= t + TIME_TOL) {{")
        add(f"{INDENT}{INDENT}int on = 1;")
        add(f"{INDENT}{INDENT}sched_next[{si}] += 1.0 / {_num(s.frequency)};")
        for a, b in s.off:
            add(f"{INDENT}{INDENT}if (t >= {_num(a)} - TIME_TOL && t <= {_num(b)} + TIME_TOL) on = 0; /* off [{_num(a)}, {_num(b)}] s */")
        for f, a, b in runs[si]:
            if b - a == 1:
                add(f"{INDENT}{INDENT}measure_form{f}(t, on, {a}); /* {c_comment(m.measurements[m.forms[f].instances[a].measurement].name)} */")
            else:
                add(f"{INDENT}{INDENT}for (i = {a}; i < {b}; ++i) measure_form{f}(t, on, i);")
        if not s.measurements:
            add(f"{INDENT}{INDENT}(void)on;")
        add(f"{INDENT}}}")
    add("}")
    add("")

    # ---- output
    add(_PSD.strip("\n"))
    add("")
    add("static uint64_t n_output_records, n_cov_records;")
    add("static const char *results_path;")
    add("static char tmp_path[8192];")
    add("static void numerical_failure(double t, int state)")
    add("{")
    add(f"{INDENT}fprintf(stderr, \"numerical failure at t=%.9g in block %s (state %s): covariance not positive semi-definite\\n\",")
    add(f"{INDENT}        t, group_name[state_group[state]], state_name[state]);")
    add(f"{INDENT}/* the records so far are the run up to the last good output time: keep them, flagged */")
    add(f"{INDENT}if (results_file) {{")
    if m.measurements:
        add(f"{INDENT}{INDENT}flush_measurements();")
    add(f"{INDENT}{INDENT}put_u8('F');")
    add(f"{INDENT}{INDENT}put_f64(t);")
    add(f"{INDENT}{INDENT}put_u32((uint32_t)state);")
    add(f"{INDENT}{INDENT}put_u8('E');")
    add(f"{INDENT}{INDENT}put_u64(n_output_records);")
    add(f"{INDENT}{INDENT}put_u64({'n_meas_records' if m.measurements else '0'});")
    add(f"{INDENT}{INDENT}put_u64(n_cov_records);")
    add(f"{INDENT}{INDENT}if (fclose(results_file) != 0 || rename(tmp_path, results_path) != 0) remove(tmp_path);")
    add(f"{INDENT}{INDENT}results_file = NULL;")
    add(f"{INDENT}}}")
    add(f"{INDENT}exit(3);")
    add("}")
    add("")
    if varying:
        add("/* a variance of the trajectory that comes out negative over the run (exit 3, as the numpy engine) */")
        add("static void negative_variance(double t, const char *name, const char *source, double alpha2)")
        add("{")
        add(f"{INDENT}fprintf(stderr, \"measurement %s: variance %.9g is negative at t = %.9g s%s%s%s\\n\", name, alpha2, t,")
        add(f"{INDENT}        source[0] ? \" (\" : \"\", source, source[0] ? \")\" : \"\");")
        add(f"{INDENT}if (results_file) fclose(results_file);")
        add(f"{INDENT}remove(tmp_path);")
        add(f"{INDENT}exit(3);")
        add("}")
        add("")
    npair = len(m.kept_pairs)
    add(f"#define NPAIR {npair}")
    if npair:
        add("/* covariance pairs kept at every output time: r-v blocks, vector terms, output expressions */")
        add("static const int pair_i[NPAIR] = {" + ", ".join(str(i) for i, _ in m.kept_pairs) + "};")
        add("static const int pair_j[NPAIR] = {" + ", ".join(str(j) for _, j in m.kept_pairs) + "};")
    add("/* mission facts (JSON) that lincov's analysis stage reads back from the results */")
    text = m.context_json
    chunks = [text[k:k + 100] for k in range(0, len(text), 100)] or [""]
    add(f"#define CONTEXT_BYTES {len(text.encode('utf-8'))}")
    add(f"static const char *const context_json[{len(chunks)}] = {{ /* short literals: no C99 length limit */")
    for ch in chunks:
        add(f"{INDENT}{c_string(ch)},")
    add("};")
    add("/* an output record: time, variances, nominal r, v, a of every platform */")
    add("static void output_at(double t)")
    add("{")
    add(f"{INDENT}int i;")
    add(f"{INDENT}check_psd(t);")
    add(f"{INDENT}put_u8('O');")
    add(f"{INDENT}put_f64(t);")
    add(f"{INDENT}for (i = 0; i < N; ++i) put_f64(E[i][i]);")
    for p in m.platforms:
        add(f"{INDENT}for (i = 0; i < 3; ++i) put_f64({p.name}_r[i]);")
        add(f"{INDENT}for (i = 0; i < 3; ++i) put_f64({p.name}_v[i]);")
        add(f"{INDENT}for (i = 0; i < 3; ++i) put_f64({p.name}_a[i]);")
    if npair:
        add(f"{INDENT}for (i = 0; i < NPAIR; ++i) put_f64(E[pair_i[i]][pair_j[i]]);")
    add(f"{INDENT}++n_output_records;")
    add("}")
    add("static void covariance_at(double t, long step)")
    add("{")
    add(f"{INDENT}int i, j;")
    add(f"{INDENT}put_u8('C'); put_f64(t); put_u64((uint64_t)step);")
    add(f"{INDENT}for (i = 0; i < N; ++i) for (j = 0; j < N; ++j) put_f64(E[i][j]);")
    add(f"{INDENT}++n_cov_records;")
    add("}")
    add("")

    # ---- initial covariance
    add("/* initial covariance P0 (thesis 4.4.1, figure 4-21), non-zero upper-triangle entries, SI */")
    add("static void covariance_init(void)")
    add("{")
    any_p0 = False
    for gi, (path, a, b) in enumerate(m.groups):
        rows = []
        for i in range(a, b):
            for j in range(i, n):
                v = float(m.P0[i, j])
                v2 = float(m.P0[j, i])
                val = v if v == v2 else 0.5 * (v + v2)
                if val != 0.0:
                    rows.append(f"{INDENT}E[{i}][{j}] = E[{j}][{i}] = {_num(val)};" if i != j else f"{INDENT}E[{i}][{i}] = {_num(val)};")
        if rows:
            add(f"{INDENT}/* {c_comment(path)} */")
            L.extend(rows)
            any_p0 = True
    if not any_p0:
        add(f"{INDENT}/* P0 = 0 */")
    add("}")
    add("")

    # ---- time grid
    add("/* ---- the time grid (lincov Simulation.times()): phases of fixed steps, the last step of a")
    add(" * phase shortened to land on its end ---- */")
    nph = len(m.phases)
    add(f"static const double phase_until[{max(nph, 1)}] = {{{', '.join(_num(p.until) for p in m.phases) or '0.0'}}};")
    add(f"static const double phase_step[{max(nph, 1)}] = {{{', '.join(_num(p.step) for p in m.phases) or '1.0'}}};")
    add("static double *grid;")
    add("static long n_grid;")
    add("static void grid_build(int fill)")
    add("{")
    add(f"{INDENT}double t = {_num(m.start)}, end = {_num(m.end)};")
    add(f"{INDENT}long count = 1, k;")
    add(f"{INDENT}int p;")
    add(f"{INDENT}if (fill) grid[0] = t;")
    add(f"{INDENT}for (p = 0; p < {nph}; ++p) {{")
    add(f"{INDENT}{INDENT}double until = phase_until[p] < end ? phase_until[p] : end;")
    add(f"{INDENT}{INDENT}long n = (long)ceil((until - t) / phase_step[p] - TIME_TOL);")
    add(f"{INDENT}{INDENT}for (k = 1; k <= n; ++k) {{")
    add(f"{INDENT}{INDENT}{INDENT}double x = t + (double)k * phase_step[p];")
    add(f"{INDENT}{INDENT}{INDENT}if (fill) grid[count] = (until < x) ? until : x;")
    add(f"{INDENT}{INDENT}{INDENT}++count;")
    add(f"{INDENT}{INDENT}}}")
    add(f"{INDENT}{INDENT}t = until;")
    add(f"{INDENT}{INDENT}if (t >= end) break;")
    add(f"{INDENT}}}")
    add(f"{INDENT}n_grid = count;")
    add("}")
    add("")
    cs = m.covariance_steps
    add(f"/* step boundaries nearest each requested covariance time */")
    add(f"static const long cov_step[{max(len(cs), 1)}] = {{{', '.join(str(c) for c in cs) or '-1'}}};")
    add(f"#define NCOV {len(cs)}")
    add("")

    # ---- header
    add("static void write_header(void)")
    add("{")
    add(f"{INDENT}int i;")
    add(f"{INDENT}put_bytes(\"LINCOVR1\", 8);")
    add(f"{INDENT}put_u32(1); /* format version */")
    add(f"{INDENT}put_str({c_string(m.name)});")
    add(f"{INDENT}put_str({c_string(m.spec_sha256)});")
    add(f"{INDENT}put_str(\"c\");")
    add(f"{INDENT}put_u32(N);")
    add(f"{INDENT}for (i = 0; i < N; ++i) {{ put_str(state_name[i]); put_str(state_units[i]); put_u8((unsigned)state_consider[i]); }}")
    add(f"{INDENT}put_u32(NGROUP);")
    add(f"{INDENT}for (i = 0; i < NGROUP; ++i) {{ put_str(group_name[i]); put_u32((uint32_t)group_start[i]); put_u32((uint32_t)group_stop[i]); }}")
    add(f"{INDENT}put_u32(NPLAT);")
    for p in m.platforms:
        add(f"{INDENT}put_str({c_string(p.name)});")
    add(f"{INDENT}put_u32({len(m.bodies)}); /* bodies: at the inertial origin, at rest */")
    for b in m.bodies:
        add(f"{INDENT}put_str({c_string(b.name)});")
    add(f"{INDENT}put_u32(NMEAS);")
    if m.measurements:
        add(f"{INDENT}for (i = 0; i < NMEAS; ++i) {{ put_str(meas_name[i]); put_str(meas_sensor[i]); put_str(meas_target[i]); }}")
    add(f"{INDENT}put_f64({_num(m.start)});")
    add(f"{INDENT}put_f64({_num(m.end)});")
    add(f"{INDENT}put_u32({len(m.covariance_requested)}); /* requested covariance times */")
    for tc in m.covariance_requested:
        add(f"{INDENT}put_f64({_num(tc)});")
    add(f"{INDENT}put_u32(NPAIR); /* covariance pairs kept at every output time */")
    if m.kept_pairs:
        add(f"{INDENT}for (i = 0; i < NPAIR; ++i) {{ put_u32((uint32_t)pair_i[i]); put_u32((uint32_t)pair_j[i]); }}")
    add(f"{INDENT}put_u32(CONTEXT_BYTES); /* mission facts (JSON) for the analysis stage */")
    add(f"{INDENT}for (i = 0; i < (int)(sizeof context_json / sizeof context_json[0]); ++i) put_bytes(context_json[i], strlen(context_json[i]));")
    add("}")
    add("")

    # ---- main
    every = m.output_every
    add("/* ---- main: initialization (thesis 4.4.1) and the simulation loop (thesis 4.4.2, figure 4-20) ---- */")
    add("int main(int argc, char **argv)")
    add("{")
    add(f"{INDENT}long k, c = 0, report;")
    add(f"{INDENT}int a = 1;")
    add(f"{INDENT}double last_out;")
    if need_table:
        add(f"{INDENT}{{ /* trajectory files live beside the program unless -d DIR says otherwise */")
        add(f"{INDENT}{INDENT}const char *slash = strrchr(argv[0], '/');")
        add(f"{INDENT}{INDENT}if (slash) {{ size_t len = (size_t)(slash - argv[0]); if (len >= sizeof data_dir) len = sizeof data_dir - 1; memcpy(data_dir, argv[0], len); data_dir[len] = 0; }}")
        add(f"{INDENT}}}")
    add(f"{INDENT}if (argc >= 3 && strcmp(argv[1], \"-d\") == 0) {{")
    if need_table:
        add(f"{INDENT}{INDENT}strncpy(data_dir, argv[2], sizeof data_dir - 1);")
    add(f"{INDENT}{INDENT}a = 3;")
    add(f"{INDENT}}}")
    add(f"{INDENT}if (argc != a + 1) {{")
    add(f"{INDENT}{INDENT}fprintf(stderr, \"usage: %s [-d DATA_DIR] RESULTS\\n\", argv[0]);")
    add(f"{INDENT}{INDENT}return 2;")
    add(f"{INDENT}}}")
    add(f"{INDENT}results_path = argv[a];")
    add(f"{INDENT}if (strlen(results_path) > sizeof tmp_path - 8) {{ fprintf(stderr, \"error: results path too long\\n\"); return 2; }}")
    add(f"{INDENT}sprintf(tmp_path, \"%s.tmp\", results_path);")
    add(f"{INDENT}results_file = fopen(tmp_path, \"wb\");")
    add(f"{INDENT}if (!results_file) {{ fprintf(stderr, \"error: cannot write %s\\n\", tmp_path); return 2; }}")
    add(f"{INDENT}grid_build(0);")
    add(f"{INDENT}grid = (double *)malloc((size_t)n_grid * sizeof(double));")
    add(f"{INDENT}if (!grid) {{ fprintf(stderr, \"error: out of memory\\n\"); return 2; }}")
    add(f"{INDENT}grid_build(1);")
    add(f"{INDENT}/* initialization: covariance, bodies and platforms, constant F and Q */")
    add(f"{INDENT}covariance_init();")
    add(f"{INDENT}nominal_init();")
    add(f"{INDENT}dynamics_init();")
    for si in range(len(m.schedules)):
        add(f"{INDENT}sched_next[{si}] = grid[0];")
    add(f"{INDENT}nominal_at(grid[0], 0, grid[0], n_grid > 1 ? grid[1] : grid[0]);")
    add(f"{INDENT}dynamics_at(grid[0]);")
    add(f"{INDENT}write_header();")
    add(f"{INDENT}output_at(grid[0]);")
    add(f"{INDENT}last_out = grid[0];")
    add(f"{INDENT}while (c < NCOV && cov_step[c] == 0) {{ covariance_at(grid[0], 0); ++c; }}")
    add(f"{INDENT}report = (n_grid - 1) / 100 + 1;")
    add(f"{INDENT}for (k = 0; k + 1 < n_grid; ++k) {{")
    add(f"{INDENT}{INDENT}double t0 = grid[k], t1 = grid[k + 1];")
    for p in m.platforms:
        if p.kind == "orbiter":
            add(f"{INDENT}{INDENT}orbit_step(&orbit_{p.name}, t1 - t0);")
    add(f"{INDENT}{INDENT}propagate(t0, t1); /* leaves the nominal states, F and Q at t1 */")
    add(f"{INDENT}{INDENT}measurements_at(t1);")
    if m.measurements:
        add(f"{INDENT}{INDENT}update_flush(); /* the last block of the time */")
    if every is None:
        add(f"{INDENT}{INDENT}output_at(t1); /* every step */")
    else:
        add(f"{INDENT}{INDENT}if (k + 2 == n_grid || t1 >= last_out + {_num(every)} - TIME_TOL) {{ output_at(t1); last_out = t1; }}")
    add(f"{INDENT}{INDENT}while (c < NCOV && cov_step[c] == k + 1) {{ covariance_at(t1, k + 1); ++c; }}")
    for p in m.platforms:
        if p.kind == "orbiter":
            add(f"{INDENT}{INDENT}orbit_advance(&orbit_{p.name});")
    add(f"{INDENT}{INDENT}if ((k + 1) % report == 0) {{ fprintf(stderr, \"progress %.4f\\n\", (double)(k + 1) / (double)(n_grid - 1)); fflush(stderr); }}")
    add(f"{INDENT}}}")
    add(f"{INDENT}(void)last_out;")
    if m.measurements:
        add(f"{INDENT}flush_measurements();")
    add(f"{INDENT}put_u8('E');")
    add(f"{INDENT}put_u64(n_output_records);")
    add(f"{INDENT}put_u64({'n_meas_records' if m.measurements else '0'});")
    add(f"{INDENT}put_u64(n_cov_records);")
    add(f"{INDENT}if (fclose(results_file) != 0) {{ results_file = NULL; fprintf(stderr, \"error: cannot write %s\\n\", tmp_path); remove(tmp_path); return 2; }}")
    add(f"{INDENT}results_file = NULL;")
    add(f"{INDENT}if (rename(tmp_path, results_path) != 0) {{ fprintf(stderr, \"error: cannot rename %s to %s\\n\", tmp_path, results_path); return 2; }}")
    for p in m.platforms:
        if p.kind == "tabulated":
            add(f"{INDENT}table_free(&table_{p.name});")
    add(f"{INDENT}free(grid);")
    add(f"{INDENT}fprintf(stderr, \"progress 1\\n\");")
    add(f"{INDENT}return 0;")
    add("}")
    return "\n".join(L) + "\n"


#: C spelling of the pointer table of each quantity of the platforms' nominal signals
_SIGNAL_TABLE = {"r": "r_of", "v": "v_of", "a": "a_of", "S": "S_of"}


def _specific_force_used(m: CodeModel) -> set[int]:
    """The platforms whose specific force S = a - g(r) some expression reads: an
    S signal in F or Q, or (any platform) an S slot of a measurement form."""
    if any("S" in q for f in m.forms for q in f.slot_quantities()):
        return set(range(len(m.platforms)))
    used = set()
    for blk in (*m.F_blocks, *m.Q_blocks):
        for en in blk.entries:
            for sym in getattr(en.expr, "free_symbols", ()):
                ref = m.signals.get(sym)
                if ref is not None and ref.quantity == "S":
                    used.add(ref.platform)
    return used


def _stage_lines(m: CodeModel, plan) -> list[str]:
    """``stage_FQ(s)``: the possibly non-zero entries of F and Q into the flat stage copy s."""
    out = ["/* the possibly non-zero entries of F and Q (upper triangle) into stage copy s of the rk4 step */",
           "static void stage_FQ(int s)", "{", f"{INDENT}int i;",
           f"{INDENT}double *f = FS[s], *q = QS[s];"]
    body = []
    for which, arr, entries in (("F", "f", plan.f_entries), ("Q", "q", plan.q_entries)):
        for st in copy_steps(entries):
            if isinstance(st, CopyRun):
                body.append(f"{INDENT}for (i = {st.first}; i < {st.stop}; ++i) {arr}[{plus('i', st.k0 - st.first)}] = {which}[i][i];")
            else:
                k, r, c = st
                body.append(f"{INDENT}{arr}[{k}] = {which}[{r}][{c}];")
    code = "\n".join(body)
    if "[i]" not in code:
        out.append(f"{INDENT}(void)i;")
    if not plan.f_entries:
        out.append(f"{INDENT}(void)f; (void)F; /* F = 0 */")
    if not plan.q_entries:
        out.append(f"{INDENT}(void)q; (void)Q; /* Q = 0 */")
    return out + body + ["}"]


def _panel_lines(m: CodeModel, plan) -> list[str]:
    """The tables and arrays of the rk4 step's row panels (routines.rk4_propagate), stage_FQ
    and ``lyapunov(p, s)``: FXP = the rows of panel p of F X + Q/2 and FXTP = its rows of
    X F' + Q/2, from XP = the panel's rows of X, with F and Q of stage copy s.  Row i of
    X F' is sum_k X[i][k] F[j][k] over F's row j, the products and the order of row j of
    F X (X is exactly symmetric): FXTP[i][j] is FX[j][i] bit for bit."""
    first, rows, local = plan.tables()
    segs = plan.segments
    out = [
        "/* f(X) = F X + X F' + Q (thesis eq. 2, the Lyapunov equation) for symmetric X: X F' = (F X)',",
        " * so f(X) = FX + FXT with FX = F X + Q/2 (half of each entry of Q at (i, j) and at (j, i)) and",
        " * FXT = FX'.  By row panels of the components of F's coupling graph (a component's rows of F X",
        " * read only its rows of X; a row of X F' is a row of X times F'), so the four stages of a panel",
        " * stay in its rows.  Panels: " + "; ".join(
            (f"{c_comment(m.state_names[sg.rows[0]])}..{c_comment(m.state_names[sg.rows[-1]])}"
             + (" (one component)" if sg.kind == "block" else f" (single states, {sg.panels[1] - sg.panels[0]} panels)"))
            for sg in segs) + ".",
        f" * Active states (rows of F or Q not all zero): {', '.join(f'{a}..{b - 1}' for a, b in plan.runs)} */",
        f"#define NPANEL {len(plan.panels)}",
        f"#define PANEL_ROWS {plan.max_rows}",
        f"static const int pan_first[{len(first)}] = {{" + ", ".join(map(str, first)) + "};",
        f"static const int pan_row[{len(rows)}] = {{" + ", ".join(map(str, rows)) + "};",
        f"static const int pan_local[{len(local)}] = {{" + ", ".join(map(str, local)) + "};",
    ]
    if plan.inactive_read:
        act = plan.active()
        out.append("static const int row_on[N] = {" + ", ".join("1" if i in act else "0" for i in range(m.n)) + "};")
    out += [
        f"static double FS[3][{max(1, len(plan.f_entries))}], QS[3][{max(1, len(plan.q_entries))}]; /* F, Q at t0, tm, t1 */",
        "static double XP[PANEL_ROWS][N], KP[PANEL_ROWS][N], FXP[PANEL_ROWS][N], FXTP[PANEL_ROWS][N];",
    ]
    out += _stage_lines(m, plan)
    I2, I3 = INDENT * 2, INDENT * 3

    def prods(group, xrow, col) -> str:
        return " + ".join(f"f[{k}] * XP[{xrow(c)}][{col(c)}]" for c, k in group)

    def component_rows(sg, dst, xref) -> tuple[int, list[str]]:
        """(k0, the lines of a block's rows of F X or X F'): row i's sums as ``dst(l, i) = ...``
        with the F entries counted from the block's first, k0 (``g = f + k0``), X's entries
        ``xref(c)``; the same text for blocks of one shape."""
        k0 = min((k for i in sg.rows for group in plan.recipe.get(i, ()) for _, k in group), default=0)
        lines = []
        for l, i in enumerate(sg.rows):
            rec = plan.recipe.get(i)
            if not rec:
                lines.append(f"{I3}{dst(l, i)} = 0.0; /* no row in F */")
            for g, group in enumerate(rec or ()):
                terms = " + ".join(f"g[{k - k0}] * {xref(c)}" for c, k in group)
                lines.append(f"{I3}{dst(l, i)} {'+=' if g else '='} {terms};")
        return k0, lines

    fx: list[list[str]] = []  # per segment (the blocks' code is printed once per shape, below)
    qx: list[list[str]] = []
    shapes: dict[tuple, int] = {}  # a block's loop, its F entries counted from its first: shape id
    pan_shape, pan_fbase = [-1] * len(plan.panels), [0] * len(plan.panels)
    for sg in segs:
        lines, qlines = [], []
        if sg.kind == "block":
            # one loop over the columns for all of the block's rows (each entry's sums as before:
            # one pass over j, and one loop for the compiler to vectorize, not one per row); the
            # blocks of one shape (the orbiters of a constellation) share it, with g = f + their
            # first F entry: source and compilation that grow with the shapes, not the platforms
            loc = {i: l for l, i in enumerate(sg.rows)}
            k0, body = component_rows(sg, lambda l, i: f"FXP[{l}][j]", lambda c: f"XP[{loc[c]}][j]")
            for l, i in enumerate(sg.rows):
                for c, k in plan.q_terms.get(i, ()):
                    qlines.append(f"{I2}FXP[{l}][{c}] += 0.5 * q[{k}]; FXTP[{l}][{c}] += 0.5 * q[{k}];")
            pan_shape[sg.panels[0]] = shapes.setdefault(tuple(body), len(shapes))
            pan_fbase[sg.panels[0]] = k0
        else:
            a = sg.rows[0]
            if sg.f0 is None:
                lines.append(f"{I2}for (l = 0; l < np; ++l) for (j = 0; j < N; ++j) FXP[l][j] = 0.0; /* no row in F */")
            else:
                lines += [f"{I2}const int r0 = pan_row[q0];",
                          f"{I2}for (l = 0; l < np; ++l) {{",
                          f"{I3}const double d = f[{plus('r0', sg.f0 - a)} + l];",
                          f"{I3}for (j = 0; j < N; ++j) FXP[l][j] = d * XP[l][j];",
                          f"{I2}}}"]
            if sg.q0 is not None:
                qlines += [f"{I2}const int r0 = pan_row[q0];",
                           f"{I2}for (l = 0; l < np; ++l) {{",
                           f"{I3}const double d = 0.5 * q[{plus('r0', sg.q0 - a)} + l];",
                           f"{I3}FXP[l][r0 + l] += d;",
                           f"{I3}FXTP[l][r0 + l] += d;",
                           f"{I2}}}"]
        fx.append(lines)
        qx.append(qlines)

    def chain(parts: list[list[str]]) -> list[str]:
        """``if (p < stop) { ... } else if ...`` over the segments with lines."""
        res = []
        for sg, lines, lo, hi, below in panel_chain(segs, parts):
            name = (f"{c_comment(m.state_names[sg.rows[0]])}..{c_comment(m.state_names[sg.rows[-1]])}")
            cond = f"p < {hi}" if below else f"p >= {lo} && p < {hi}"
            res.append(f"{INDENT}{'} else if' if res else 'if'} ({cond}) {{ /* {name} */")
            res += lines
        if res:
            res.append(f"{INDENT}}}")
        return res

    # FXT: every row j of F applied to row l of X (runs of diagonal rows as one loop).  The rows
    # of contiguous, wholly active components of one shape are one loop over those components
    # (the entries' sums unchanged), when the steps below do not straddle them
    active = plan.active()
    tshapes: dict[tuple, list[tuple[int, int, int]]] = {}  # shape -> (first state, k0, states)
    for sg in segs:
        b = sg.rows[0] if sg.kind == "block" else -1
        if b < 0 or sg.rows != tuple(range(b, b + len(sg.rows))) or not set(sg.rows) <= active:
            continue
        k0, lines = component_rows(sg, lambda l, i, b=b: f"FXTP[l][b + {i - b}]", lambda c, b=b: f"XP[l][b + {c - b}]")
        tshapes.setdefault(tuple(lines), []).append((b, k0, len(sg.rows)))
    tshapes = {key: comps for key, comps in tshapes.items() if len(comps) >= 2}
    shared = {b + r for comps in tshapes.values() for b, _, size in comps for r in range(size)}
    steps = list(transpose_steps(plan))
    if any(shared & set(range(st.first, st.stop)) and not set(range(st.first, st.stop)) <= shared for st in steps):
        tshapes, shared = {}, set()
    fxt = []
    for sid, (key, comps) in enumerate(tshapes.items()):
        fxt += [f"{I2}for (c = 0; c < {len(comps)}; ++c) {{ /* {len(comps)} components of one shape */",
                f"{I3}const int b = tshape{sid}_first[c];"]
        if any("g[" in x for x in key):
            fxt.append(f"{I3}const double *g = f + tshape{sid}_fbase[c];")
        fxt += [*key, f"{I2}}}"]
        out += [f"static const int tshape{sid}_first[{len(comps)}] = {{" + ", ".join(str(b) for b, _, _ in comps) + "};",
                f"static const int tshape{sid}_fbase[{len(comps)}] = {{" + ", ".join(str(k) for _, k, _ in comps) + "};"]
    for st in steps:
        if st.first in shared:
            continue
        if st.kind == "diag":
            fxt.append(f"{I2}for (r = {st.first}; r < {st.stop}; ++r) FXTP[l][r] = f[{plus('r', st.k0 - st.first)}] * XP[l][r];")
        elif st.kind == "zeros" and st.stop - st.first >= 3:
            fxt.append(f"{I2}for (r = {st.first}; r < {st.stop}; ++r) FXTP[l][r] = 0.0; /* no row in F */")
        elif st.kind == "zeros":
            fxt += [f"{I2}FXTP[l][{i}] = 0.0; /* {c_comment(m.state_names[i])}: no row in F */" for i in range(st.first, st.stop)]
        else:
            for g, group in enumerate(st.recipe):
                fxt.append(f"{I2}FXTP[l][{st.first}] {'+=' if g else '='} {prods(group, lambda c: 'l', lambda c: c)};")
    body = ["/* FXP = rows of F X + Q/2 and FXTP = rows of X F' + Q/2 of panel p, from XP = its rows of X,",
            " * with F and Q of stage copy s (FXTP's inactive columns stay zero) */",
            "static void lyapunov(int p, int s)", "{"]
    by_shape = []
    if shapes:
        by_shape.append(f"{INDENT}switch (pan_shape[p]) {{ /* the components, by shape */")
        for body_lines, sid in shapes.items():
            g = [f"{I2}const double *g = f + pan_fbase[p];"] if any("g[" in b for b in body_lines) else []
            by_shape += [f"{INDENT}case {sid}: {{", *g,
                         f"{I2}for (j = 0; j < N; ++j) {{", *body_lines, f"{I2}}}", f"{I2}break;", f"{INDENT}}}"]
        by_shape += [f"{INDENT}default: break; /* a run of single states */", f"{INDENT}}}"]
        out += ["static const int pan_shape[NPANEL] = {" + ", ".join(map(str, pan_shape)) + "}; /* -1: a run */",
                "static const int pan_fbase[NPANEL] = {" + ", ".join(map(str, pan_fbase)) + "}; /* a block's first F entry */"]
    inner = [f"{INDENT}/* FXP = F X: the panel's rows of F read only its rows of X */", *by_shape, *chain(fx),
             f"{INDENT}/* FXTP = X F': row l of X times every row of F */",
             f"{INDENT}for (l = 0; l < np; ++l) {{", *fxt, f"{INDENT}}}",
             f"{INDENT}/* + Q/2 on both */", *chain(qx)]
    text = "\n".join(inner)
    code = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    ints = [v for v in ("l", "j", "r", "c") if re.search(rf"\b{v}\b", code)]
    body.append(f"{INDENT}const double *f = FS[s], *q = QS[s];")
    body.append(f"{INDENT}const int q0 = pan_first[p], np = pan_first[p + 1] - q0;")
    if ints:
        body.append(f"{INDENT}int {', '.join(ints)};")
    if not plan.f_entries:
        body.append(f"{INDENT}(void)f;")
    if not plan.q_entries:
        body.append(f"{INDENT}(void)q;")
    if not re.search(r"\bq0\b", code):
        body.append(f"{INDENT}(void)q0;")
    return out + body + inner + ["}"]


def _int_table(name: str, rows: list[list[int]]) -> str:
    width = len(rows[0]) if rows else 0
    body = ", ".join("{" + ", ".join(map(str, r)) + "}" for r in rows)
    return f"static const int {name}[{len(rows)}][{width}] = {{{body}}};"


def _form_tables_and_kernels(em: _Emitter, m: CodeModel) -> list[str]:
    """The measurement kernels (one C function per :class:`MeasurementForm`,
    taking the row ``i`` of its instance tables) and their tables: the
    measurement, the bound platforms, the sensitivity's state indices and the
    parameters of every instance (ISSUE 12: source that grows with the sensor
    models, not with the pairs)."""
    out: list[str] = []
    add = out.append
    used_q = sorted({q for f in m.forms for qs in f.slot_quantities() for q in qs}, key="rvaS".index)
    if used_q:
        add("/* the nominal signals of platform p, by quantity: r_of[p][0..2] ... (measurement kernels) */")
        for q in used_q:
            add(f"static const double *const {_SIGNAL_TABLE[q]}[NPLAT] = {{"
                + ", ".join(f"{p.name}_{q}" for p in m.platforms) + "};")
        add("")
    base = dict(em.base_symbols)
    for f in m.forms:
        ni, nb, npar = len(f.instances), len(f.sensitivity), len(f.params)
        first = m.measurements[f.instances[0].measurement]
        add(f"/* measurement form {f.index}: {ni} measurement{'s' if ni != 1 else ''} like {c_comment(first.name)}"
            f" (sensor {c_comment(first.sensor)}; {f.n_slots} platform slot{'s' if f.n_slots != 1 else ''},"
            f" {nb} sensitivity entr{'ies' if nb != 1 else 'y'}, {npar} parameter{'s' if npar != 1 else ''}) */")
        add(f"static const int form{f.index}_meas[{ni}] = {{" + ", ".join(str(x.measurement) for x in f.instances) + "};")
        if f.n_slots:
            add(_int_table(f"form{f.index}_plat", [list(x.platforms) for x in f.instances]))
        if nb:
            add(_int_table(f"form{f.index}_idx", [list(x.indices) for x in f.instances]))
        if npar:
            add(f"static const double form{f.index}_par[{ni}][{npar}] = {{"
                + ", ".join("{" + ", ".join(_num(v) for v in x.params) + "}" for x in f.instances) + "};")
        add(f"static void measure_form{f.index}(double t, int on, int i)")
        add("{")
        symbols = dict(base)
        quantities = f.slot_quantities()
        for sym, (slot, q, c) in f.slots.items():
            symbols[sym] = f"slot_{q}{slot}[{c}]"
        for j, p in enumerate(f.params):
            symbols[p] = f"form{f.index}_par[i][{j}]"
        em.base_symbols = symbols
        for slot, qs in enumerate(quantities):
            for q in qs:
                add(f"{INDENT}const double *const slot_{q}{slot} = {_SIGNAL_TABLE[q]}[form{f.index}_plat[i][{slot}]];")
        add(f"{INDENT}const int meas = form{f.index}_meas[i];")
        if nb:
            add(f"{INDENT}double b[{nb}], alpha2;")
        else:
            add(f"{INDENT}double alpha2;")
        add(f"{INDENT}int ok = on;")
        em.uses_t = False
        body = []
        what = f"measurement {first.name}"
        if f.constraints:
            body.append(f"{INDENT}if (ok) {{")
            body.append(f"{INDENT}{INDENT}/* constraints: " + "; ".join(c_comment(c.kind) for c in f.constraints) + " */")
            body.extend(_constraint_lines(em, f, INDENT * 2, first.name))
            body.append(f"{INDENT}}}")
        body.append(f"{INDENT}if (!ok) {{ log_measurement(t, meas, 0, NAN); return; }}")
        body.append(f"{INDENT}/* sensitivity b (non-zero entries) and variance alpha2 (thesis 3.1) */")
        tg = [f"b[{q}]" for q in range(nb)] + ["alpha2"]
        body.extend(em.cse_block(tg, [*f.sensitivity, f.variance], INDENT, what))
        if f.varying_variance:
            body.append(f"{INDENT}if (alpha2 < 0.0) negative_variance(t, meas_name[meas], meas_source[meas], alpha2);")
        if nb:
            body.append(f"{INDENT}log_measurement(t, meas, 1, update(form{f.index}_idx[i], b, {nb}, alpha2));")
        else:
            body.append(f"{INDENT}log_measurement(t, meas, 1, update(NULL, NULL, 0, alpha2));")
        if not em.uses_t:
            add(f"{INDENT}(void)t;")
        if not (f.n_slots or nb or npar):
            add(f"{INDENT}(void)i;")
        out.extend(body)
        add("}")
        add("")
    em.base_symbols = base
    return out


def _constraint_lines(em: _Emitter, mm, indent: str, name: str) -> list[str]:
    """Constraint checks: one ``if (!(...)) ok = 0;`` per constraint, with the
    common subexpressions of all of them hoisted (sympy.cse)."""
    temps, reduced, pr = em.reduce([c.expr for c in mm.constraints], f"constraint of {name}")
    lines = [f"{indent}const {'int' if boolean else 'double'} {tname} = {text};" for tname, boolean, text in temps]
    for c, e in zip(mm.constraints, reduced):
        text = em.text(pr, e, f"constraint {c.label!r} of {name}")
        lines.append(f"{indent}if (!({text})) ok = 0; /* {c_comment(c.label)} */")
    return lines


MAKEFILE = """\
# Makefile for the generated lincov program (plain C99 + libm)
CC = cc
CFLAGS = -std=c99 -O2 -Wall -Wextra -Werror

mission: mission.c
\t$(CC) $(CFLAGS) -o mission mission.c -lm

clean:
\trm -f mission

.PHONY: clean
"""


def readme(model: CodeModel) -> str:
    tables = ", ".join(sorted(model.tables)) or "none"
    return f"""\
# {comment_text(model.name)}: generated linear covariance program

Generated by lincov from the mission's Problem (`lincov codegen`); do not edit.

    make              # builds ./mission (C99 + libm, -Wall -Wextra -Werror)
    ./mission RESULTS # runs the analysis and writes RESULTS

`RESULTS` is a binary results file (magic `LINCOVR1`) that
`lincov.open_results(RESULTS)` reads.  Progress is reported on stderr as
`progress <fraction>` lines.  Exit status: 0 ok, 2 usage or I/O error,
3 numerical failure (`numerical failure at t=... in block ...`).

Trajectory files ({tables}) are read at start from the directory of the
program, or from `DIR` with `./mission -d DIR RESULTS`.

{model.n} error states, {len(model.measurements)} measurements, integrator
`{model.integrator}`, update form `{model.update}`.
"""
