"""The Ada 2012 printer: a code model (:mod:`lincov.codegen.model`) -> GNAT sources.

The thesis generated Ada (4.4, figure 4-19); this printer reads the same code
model as the C printer (lincov/codegen/c.py) and mirrors its program: the
same initialization (4.4.1) and simulation loop (4.4.2), the same structure
exploitation (constant F and Q entries set once, block-sparse F products,
upper-triangle covariance updates, sparse measurement sensitivities, the
block-diagonal transition matrix of ``stm``), the same arithmetic order, the
same results file, progress lines and exit codes.  It runs docs/SEMANTICS.md.

Files: ``mission.adb`` (the main procedure: command line, exit status),
``mission_simulation.ads/.adb`` (the generated mission: state layout, F, Q,
measurements, propagation, output) and ``lincov_runtime.ads/.adb`` (fixed
kernels, :mod:`lincov.codegen.ada_runtime`).  Indices are 1-based as in the
thesis's Ada (``F(7..9, 7..9)``).

Expressions are printed by :class:`MissionAdaPrinter`, a SymPy CodePrinter
with Ada syntax (``**`` for integer powers, ``and then``/``or else``,
if-expressions, Long_Float literals such as ``1.0E-06``); it refuses what it
cannot print (:class:`~lincov.codegen.model.CodegenError`), never falling back
silently.
"""
from __future__ import annotations

import re

import sympy as sp
from sympy.printing.codeprinter import CodePrinter

from lincov.astro.rotation import pole as body_pole
from lincov.codegen.ada_runtime import FILES as RUNTIME_FILES, SPEC as RUNTIME_SPEC
from lincov.codegen.model import TIME_TOL, CodegenError, CodeModel, MatrixBlock, schedule_runs
from lincov.codegen.printing import EXACT_INT, CseBlocks, ExactPrinting, comment_text, finite_repr, plus
from lincov.codegen.routines import block_arrays, block_diagonal, block_kind, blocked_update, rk4_propagate, stm_propagate
from lincov.model.blocking import SHRINK_LIMIT, program_block_size
from lincov.codegen.sparsity import (CopyRun, DiagonalRun, component_tables, copy_steps, panel_chain, panel_plan, q_steps,
                                     transpose_steps)
from lincov.codegen.statements import AdaPrinter

INDENT = "   "  # GNAT style: three spaces
GNATFLAGS = ("-gnat2012", "-O2", "-gnatwa", "-gnatwe", "-gnata")
# an Ada identifier: letter {[_] letter_or_digit} (Ada 2012 RM 2.3, ASCII subset)
_ADA_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9]*(_[A-Za-z0-9]+)*")
_RESERVED = frozenset(
    """abort abs abstract accept access aliased all and array at begin body case constant declare delay
    delta digits do else elsif end entry exception exit for function generic goto if in interface is
    limited loop mod new not null of or others out overriding package pragma private procedure protected
    raise range record rem renames requeue return reverse select separate some subtype synchronized
    tagged task terminate then type until use when while with xor""".split()
)


# --------------------------------------------------------------------------
# Expression printer
# --------------------------------------------------------------------------
def ada_float(v: float) -> str:
    """An Ada real literal denoting exactly the double ``v`` (GNAT rounds static
    reals correctly, and repr is the shortest round-trip decimal)."""
    s = finite_repr(v, "Ada")
    mant, _, exp = s.partition("e")
    if "." not in mant:
        mant += ".0"
    if exp:
        sign = "-" if exp.startswith("-") else "+"
        exp = sign + exp.lstrip("+-").rjust(2, "0")
        return f"{mant}E{exp}"
    return mant


class MissionAdaPrinter(ExactPrinting, CodePrinter):
    """Ada 2012 expressions of type Long_Float (or Boolean) over the program's variables.

    ``symbols`` maps every SymPy symbol an expression may contain (signals,
    time, CSE temporaries) to its Ada spelling; any other symbol is an error.
    Functions come from ``Lincov_Runtime`` (renames of
    Ada.Numerics.Long_Elementary_Functions, and ``Atan2``).  The names,
    number and refusal rules are :class:`ExactPrinting`'s.
    """

    printmethod = "_lincov_ada"
    language = "Ada"
    target = "Ada"
    target_real = "an Ada Long_Float"
    floor_call = "Long_Float'Floor "
    _default_settings = dict(CodePrinter._default_settings, strict=True)

    _functions = {
        "sqrt": "Sqrt", "exp": "Exp", "log": "Log", "sin": "Sin", "cos": "Cos", "tan": "Tan",
        "asin": "Arcsin", "acos": "Arccos", "atan": "Arctan", "sinh": "Sinh", "cosh": "Cosh",
        "tanh": "Tanh", "asinh": "Arcsinh", "acosh": "Arccosh", "atanh": "Arctanh", "atan2": "Atan2",
    }

    def __init__(self, symbols: dict):
        super().__init__()
        self.symbol_map = dict(symbols)

    def literal(self, v: float) -> str:
        return ada_float(v)

    def doprint(self, expr, assign_to=None):  # noqa: D401 - SymPy signature
        if assign_to is not None:
            raise CodegenError("the Ada printer prints expressions only")
        return super().doprint(expr)

    # CodePrinter's abstract hooks (only statements would use them)
    def _format_code(self, lines):
        return lines

    def _get_comment(self, text):
        return f"--  {text}"

    def _get_statement(self, codestring):
        return f"{codestring};"

    def _declare_number_const(self, name, value):
        raise CodegenError(f"the number constant {name} has no Ada spelling")

    def _rate_index_position(self, p):
        return p

    def _traverse_matrix_indices(self, mat):  # pragma: no cover - matrices are never printed
        raise CodegenError("matrices are printed entry by entry")

    def _get_loop_opening_ending(self, indices):  # pragma: no cover
        raise CodegenError("loops are not printed from expressions")

    # ---- numbers: exact round trip or refusal; every number is a Long_Float literal
    def _print_Float(self, flt):
        return ada_float(float(flt))

    def _print_Integer(self, expr):
        v = int(expr)
        if abs(v) <= EXACT_INT:
            return ada_float(float(v))
        raise CodegenError(f"the integer {v} has no exact double representation")

    _print_Zero = _print_Integer
    _print_One = _print_Integer
    _print_NegativeOne = _print_Integer

    def _print_int(self, expr):
        return self._print_Integer(sp.Integer(expr))

    _print_Half = ExactPrinting._print_Rational

    def _print_BooleanTrue(self, expr):
        return "True"

    def _print_BooleanFalse(self, expr):
        return "False"

    # ---- operators
    def _atom(self, expr) -> str:
        """``expr`` as an Ada primary (a name, a literal, a call or a parenthesized expression)."""
        text = self._print(expr)
        if isinstance(expr, sp.Symbol) or (expr.is_Number and expr >= 0 and not expr.is_Rational or
                                           (expr.is_Integer and expr >= 0)):
            return text
        if isinstance(expr, sp.Function) and not isinstance(expr, (sp.Abs, sp.Min, sp.Max)):
            return text
        return f"({text})"

    def _print_Pow(self, expr):
        b, e = expr.base, expr.exp
        if e == sp.S.Half:
            return f"Sqrt ({self._print(b)})"
        if e == -sp.S.Half:
            return f"1.0/Sqrt ({self._print(b)})"
        if e == -1:
            return f"1.0/{self._atom(b)}"
        if e.is_Integer:
            n = int(e)
            if abs(n) > 2**31 - 1:
                raise CodegenError(f"the exponent {n} of {expr} is not an Ada Integer")
            # Long_Float ** Integer (Ada RM 4.5.6): repeated multiplication
            return f"{self._atom(b)} ** {n}" if n >= 0 else f"{self._atom(b)} ** ({n})"
        if b == sp.E:
            return f"Exp ({self._print(e)})"
        # Long_Elementary_Functions."**" (Long_Float, Long_Float)
        return f"{self._atom(b)} ** {self._atom(e)}"

    def _print_Abs(self, expr):
        return f"abs ({self._print(expr.args[0])})"

    def _minmax(self, expr, attr):
        args = [self._print(a) for a in expr.args]
        out = args[0]
        for a in args[1:]:
            out = f"Long_Float'{attr} ({out}, {a})"
        return out

    def _print_Min(self, expr):
        return self._minmax(expr, "Min")

    def _print_Max(self, expr):
        return self._minmax(expr, "Max")

    def _print_floor(self, expr):
        return f"Long_Float'Floor ({self._print(expr.args[0])})"

    def _print_ceiling(self, expr):
        return f"Long_Float'Ceiling ({self._print(expr.args[0])})"

    def _print_sign(self, expr):
        x = self._print(expr.args[0])
        return f"(if {x} > 0.0 then 1.0 elsif {x} < 0.0 then -1.0 else 0.0)"

    def _print_Heaviside(self, expr):
        raise CodegenError(f"cannot print {expr} as Ada (Heaviside at 0 is ambiguous); use Piecewise")

    def _print_Function(self, expr):
        name = type(expr).__name__
        if name in self._functions:
            args = ", ".join(self._print(a) for a in expr.args)
            return f"{self._functions[name]} ({args})"
        return self._print_not_supported(expr)

    def _print_Piecewise(self, expr):
        otherwise = self._piecewise_otherwise(expr)
        parts = []
        for k, (e, c) in enumerate(expr.args[:-1]):
            parts.append(f"{'if' if k == 0 else 'elsif'} {self._print(c)} then {self._print(e)}")
        if not parts:
            return self._print(otherwise)
        return f"({' '.join(parts)} else {self._print(otherwise)})"

    _relops = {"==": "=", "!=": "/=", "<": "<", "<=": "<=", ">": ">", ">=": ">="}

    def _print_Relational(self, expr):
        op = self._relops.get(expr.rel_op)
        if op is None:
            raise CodegenError(f"cannot print the relation {expr} as Ada")
        return f"{self._print(expr.lhs)} {op} {self._print(expr.rhs)}"

    def _bool_operand(self, a) -> str:
        text = self._print(a)
        if isinstance(a, (sp.Symbol, sp.logic.boolalg.BooleanAtom)):
            return text
        return f"({text})"

    def _print_And(self, expr):
        return " and then ".join(self._bool_operand(a) for a in expr.args)

    def _print_Or(self, expr):
        return " or else ".join(self._bool_operand(a) for a in expr.args)

    def _print_Xor(self, expr):
        return " xor ".join(self._bool_operand(a) for a in expr.args)

    def _print_Not(self, expr):
        return f"not {self._bool_operand(expr.args[0])}"

    # SymPy's string-printer fallbacks would print Python syntax: refuse instead
    _print_not_supported = ExactPrinting._print_not_supported
    _print_Basic = _print_not_supported
    _print_Expr = _print_not_supported
    _print_BooleanFunction = _print_not_supported
    _print_Derivative = _print_not_supported
    _print_Integral = _print_not_supported
    _print_Sum = _print_not_supported
    _print_Limit = _print_not_supported
    _print_MatrixBase = _print_not_supported
    _print_Subs = _print_not_supported
    _print_Order = _print_not_supported


def ada_string(s: str) -> str:
    """An Ada String expression for ``s`` (ASCII; other UTF-8 bytes as Character'Val)."""
    parts: list[str] = []
    run: list[str] = []
    for byte in s.encode("utf-8"):
        ch = chr(byte)
        if 32 <= byte < 127:
            run.append('""' if ch == '"' else ch)
        else:
            if run:
                parts.append('"' + "".join(run) + '"')
                run = []
            parts.append(f"Character'Val ({byte})")
    if run or not parts:
        parts.append('"' + "".join(run) + '"')
    return " & ".join(parts)


def ada_comment(s: str) -> str:
    """Mission text on one Ada comment line (:func:`comment_text`): printable
    ASCII only, so no CR, VT, FF or other line end of GNAT ends the comment."""
    return comment_text(s)


_num = ada_float

#: the printer of the statement trees the C and Ada printers share (lincov/codegen/routines.py)
_STATEMENTS = AdaPrinter(indent=INDENT, literal=ada_float, names={"nb": "Idx'Length", "NBLOCK": "N_Block", "NPANEL": "N_Panel", "stage_FQ": "Stage_FQ"})


def _agg(values: list[str], first: int = 1) -> str:
    """A positional-or-named array aggregate that is legal for any length >= 1
    (a single value needs a name: ``(first => v)``)."""
    if len(values) == 1:
        return f"({first} => {values[0]})"
    return "(" + ", ".join(values) + ")"


def _agg0(values: list[str]) -> str:
    """Aggregate for an array indexed from 0."""
    return _agg(values, first=0)


# --------------------------------------------------------------------------
# Blocks of straight-line code with CSE
# --------------------------------------------------------------------------
def _declare_block(decls: list[str], body: list[str], indent: str) -> list[str]:
    """``body`` at ``indent``; inside ``declare decls begin ... end;`` when there are declarations."""
    if not decls:
        return [indent + ln for ln in body]
    return ([f"{indent}declare"] + [indent + INDENT + d for d in decls] + [f"{indent}begin"]
            + [indent + INDENT + ln for ln in body] + [f"{indent}end;"])


class _Emitter(CseBlocks):
    printer = MissionAdaPrinter
    temp_prefix = "C"

    def __init__(self, model: CodeModel, plat_ident: dict[int, str]):
        base_symbols = {model.time_symbol: "T"}
        for sym, ref in model.signals.items():
            base_symbols[sym] = f"{plat_ident[ref.platform]}_{ref.quantity.upper()} ({ref.component + 1})"
        super().__init__(model, base_symbols)

    def _cse(self, exprs, what):
        temps, reduced, pr = self.reduce(exprs, what)
        decls = [f"{name} : constant {'Boolean' if boolean else 'Long_Float'} := {text};"
                 for name, boolean, text in temps]
        return decls, reduced, pr

    def cse_block(self, targets: list[str], exprs: list, indent: str, what: str) -> list[str]:
        """``Target := expr;`` lines with common subexpressions hoisted into
        ``C<k> : constant`` locals (sympy.cse) of their own declare block."""
        decls, reduced, pr = self._cse(exprs, what)
        body = [f"{tgt} := {self.text(pr, e, what)};" for tgt, e in zip(targets, reduced)]
        return _declare_block(decls, body, indent)

    def constraint_lines(self, mm, indent: str, name: str) -> list[str]:
        """``if not (...) then Ok := False; end if;`` per constraint, with the
        common subexpressions of all of them hoisted (sympy.cse)."""
        decls, reduced, pr = self._cse([c.expr for c in mm.constraints], f"constraint of {name}")
        body = []
        for c, e in zip(mm.constraints, reduced):
            text = self.text(pr, e, f"constraint {c.label!r} of {name}")
            body.append(f"if not ({text}) then  --  {ada_comment(c.label)}")
            body.append(f"{INDENT}Ok := False;")
            body.append("end if;")
        return _declare_block(decls, body, indent)


def _panel_lines(m, plan) -> list[str]:
    """The row panels of the rk4 step (routines.rk4_propagate): tables, the flat stage copies
    FS, QS of F's and Q's possibly non-zero entries, ``Stage_FQ (S)`` and ``Lyapunov (P, S)``:
    FXP = the rows of panel P of F X + Q/2 and FXTP = its rows of X F' + Q/2 from XP = its
    rows of X, with stage copy S (the C printer's lyapunov, the same arithmetic: row i of
    X F' is sum_k X(i, k) F(j, k) over F's row j, X exactly symmetric)."""
    I1, I2, I3, I4 = (INDENT * k for k in range(1, 5))
    first, rows, local = plan.tables(base=1)
    segs = plan.segments
    nf, nq = len(plan.f_entries), len(plan.q_entries)
    out = [
        f"{I1}--  f(X) = F X + X F' + Q (thesis eq. 2, the Lyapunov equation) for symmetric X: X F' = (F X)',",
        f"{I1}--  so f(X) = FX + FXT with FX = F X + Q/2 (half of each entry of Q at (i, j) and at (j, i)) and",
        f"{I1}--  FXT = FX'.  By row panels of the components of F's coupling graph (a component's rows of F X",
        f"{I1}--  read only its rows of X; a row of X F' is a row of X times F'), so the four stages of a panel",
        f"{I1}--  stay in its rows.  Active states (rows of F or Q not all zero): "
        + (", ".join(f"{a + 1}..{b}" for a, b in plan.runs)),
        f"{I1}N_Panel : constant := {len(plan.panels)};",
        f"{I1}Panel_Rows : constant := {plan.max_rows};",
        f"{I1}Pan_First : constant Index_Array (1 .. {len(first)}) := {_agg([str(v) for v in first])};",
        f"{I1}Pan_Row : constant Index_Array (1 .. {len(rows)}) := {_agg([str(v) for v in rows])};",
        f"{I1}Pan_Local : constant Index_Array (1 .. {len(local)}) := {_agg([str(v) for v in local])};",
    ]
    if plan.inactive_read:
        act = plan.active()
        out.append(f"{I1}Row_On : constant Index_Array (1 .. N) := {_agg(['2' if i in act else '1' for i in range(m.n)])};")
    if nf:
        out.append(f"{I1}FS : Matrix (1 .. 3, 1 .. {nf}) := (others => (others => 0.0));  --  F at t0, tm, t1")
    if nq:
        out.append(f"{I1}QS : Matrix (1 .. 3, 1 .. {nq}) := (others => (others => 0.0));  --  Q at t0, tm, t1")
    out += [f"{I1}subtype Matrix_P is Matrix (1 .. Panel_Rows, 1 .. N);",
            f"{I1}XP, KP, FXP, FXTP : Matrix_P := (others => (others => 0.0));"]
    if not nf:
        out.append(f"{I1}pragma Warnings (Off, XP);  --  F = 0: f = Q, the stages write X but nothing reads it")
    out.append("")
    # ---- Stage_FQ
    body = []
    for which, arr, entries in (("F", "FS", plan.f_entries), ("Q", "QS", plan.q_entries)):
        for st in copy_steps(entries):
            if isinstance(st, CopyRun):
                body += [f"{I2}for I in {st.first + 1} .. {st.stop} loop",
                         f"{I3}{arr} (S + 1, {plus('I', st.k0 - st.first)}) := {which} (I, I);", f"{I2}end loop;"]
            else:
                k, r, c = st
                body.append(f"{I2}{arr} (S + 1, {k + 1}) := {which} ({r + 1}, {c + 1});")
    out += [f"{I1}--  the possibly non-zero entries of F and Q (upper triangle) into stage copy S of the rk4 step",
            f"{I1}procedure Stage_FQ (S : Natural) is", f"{I1}begin", *body, f"{I1}end Stage_FQ;", ""]

    def f_(k):
        return f"FS (S + 1, {k + 1})"

    def prods(group, xrow, col) -> str:
        return " + ".join(f"{f_(k)} * XP ({xrow(c)}, {col(c)})" for c, k in group)

    fx, qx = [], []
    uses_r0 = uses_d = False
    for sg in segs:
        lines, qlines = [], []
        if sg.kind == "block":
            loc = {i: l for l, i in enumerate(sg.rows)}
            for l, i in enumerate(sg.rows):
                rec = plan.recipe.get(i)
                if not rec:
                    lines += [f"{I3}for J in 1 .. N loop  --  {ada_comment(m.state_names[i])}: no row in F",
                              f"{I4}FXP ({l + 1}, J) := 0.0;", f"{I3}end loop;"]
                for g, group in enumerate(rec or ()):
                    terms = prods(group, lambda c: loc[c] + 1, lambda c: "J")
                    rhs = (f"FXP ({l + 1}, J) + " + (f"({terms})" if len(group) > 1 else terms)) if g else terms
                    lines += [f"{I3}for J in 1 .. N loop", f"{I4}FXP ({l + 1}, J) := {rhs};", f"{I3}end loop;"]
                for c, k in plan.q_terms.get(i, ()):
                    for arr in ("FXP", "FXTP"):
                        qlines.append(f"{I3}{arr} ({l + 1}, {c + 1}) := {arr} ({l + 1}, {c + 1}) + 0.5 * QS (S + 1, {k + 1});")
        else:
            a = sg.rows[0]
            if sg.f0 is None:
                lines += [f"{I3}for L in 1 .. Np loop  --  no row in F", f"{I4}for J in 1 .. N loop",
                          f"{I4}{INDENT}FXP (L, J) := 0.0;", f"{I4}end loop;", f"{I3}end loop;"]
            else:
                uses_d = uses_r0 = True
                lines.append(f"{I3}R0 := Pan_Row (Q0);")
                # logical f index f0 - a + r0 + l; Ada R0 = r0 + 1, L = l + 1, column + 1
                lines += [f"{I3}for L in 1 .. Np loop",
                          f"{I4}D := FS (S + 1, {plus('R0 + L', sg.f0 - a - 1)});",
                          f"{I4}for J in 1 .. N loop", f"{I4}{INDENT}FXP (L, J) := D * XP (L, J);", f"{I4}end loop;",
                          f"{I3}end loop;"]
            if sg.q0 is not None:
                uses_d = uses_r0 = True
                qlines += [f"{I3}R0 := Pan_Row (Q0);",
                           f"{I3}for L in 1 .. Np loop",
                           f"{I4}D := 0.5 * QS (S + 1, {plus('R0 + L', sg.q0 - a - 1)});",
                           f"{I4}FXP (L, R0 + L - 1) := FXP (L, R0 + L - 1) + D;",
                           f"{I4}FXTP (L, R0 + L - 1) := FXTP (L, R0 + L - 1) + D;",
                           f"{I3}end loop;"]
        fx.append(lines)
        qx.append(qlines)

    def chain(parts) -> list[str]:
        res = []
        for sg, lines, lo, hi, below in panel_chain(segs, parts):
            cond = f"P = {hi}" if hi - lo == 1 else f"P <= {hi}" if below else f"P in {lo + 1} .. {hi}"
            name = f"{ada_comment(m.state_names[sg.rows[0]])}..{ada_comment(m.state_names[sg.rows[-1]])}"
            res.append(f"{I2}{'elsif' if res else 'if'} {cond} then  --  {name}")
            res += lines
        if res:
            res.append(f"{I2}end if;")
        return res

    fxt = []
    for st in transpose_steps(plan):
        if st.kind == "diag":
            fxt += [f"{I3}for R in {st.first + 1} .. {st.stop} loop",
                    f"{I4}FXTP (L, R) := FS (S + 1, {plus('R', st.k0 - st.first)}) * XP (L, R);", f"{I3}end loop;"]
        elif st.kind == "zeros" and st.stop - st.first >= 3:
            fxt += [f"{I3}for R in {st.first + 1} .. {st.stop} loop  --  no row in F", f"{I4}FXTP (L, R) := 0.0;", f"{I3}end loop;"]
        elif st.kind == "zeros":
            fxt += [f"{I3}FXTP (L, {i + 1}) := 0.0;  --  {ada_comment(m.state_names[i])}: no row in F"
                    for i in range(st.first, st.stop)]
        else:
            i = st.first
            for g, group in enumerate(st.recipe):
                terms = prods(group, lambda c: "L", lambda c: c + 1)
                rhs = (f"FXTP (L, {i + 1}) + " + (f"({terms})" if len(group) > 1 else terms)) if g else terms
                fxt.append(f"{I3}FXTP (L, {i + 1}) := {rhs};")
    decls = [f"{I2}Q0 : constant Positive := Pan_First (P);", f"{I2}Np : constant Natural := Pan_First (P + 1) - Q0;"]
    if uses_r0:
        decls.append(f"{I2}R0 : Positive;")
    if uses_d:
        decls.append(f"{I2}D : Long_Float;")
    out += [f"{I1}--  FXP = rows of F X + Q/2 and FXTP = rows of X F' + Q/2 of panel P, from XP = its rows of X,",
            f"{I1}--  with F and Q of stage copy S (FXTP's inactive columns stay zero)",
            f"{I1}procedure Lyapunov (P : Positive; S : Natural) is", *decls, f"{I1}begin",
            f"{I2}--  FXP = F X: the panel's rows of F read only its rows of X", *chain(fx),
            f"{I2}--  FXTP = X F': row L of X times every row of F",
            f"{I2}for L in 1 .. Np loop", *fxt, f"{I2}end loop;",
            *([f"{I2}--  + Q/2 on both", *q] if (q := chain(qx)) else []),
            f"{I1}end Lyapunov;"]
    return out


def _range_label(blk: MatrixBlock, which: str) -> str:
    m, k = blk.shape
    return f"{which}({blk.row0 + 1}..{blk.row0 + m}, {blk.col0 + 1}..{blk.col0 + k}): {ada_comment(blk.label)}"


#: identifiers of lincov_runtime's spec and of the generated package's own entities
_FIXED_NAMES = frozenset(w.lower() for w in re.findall(r"[A-Za-z][A-Za-z0-9_]*", RUNTIME_SPEC)) | frozenset(
    w.lower() for w in """N N_Group Matrix_N Zero_N State_Name State_Units State_Consider Group_Name Group_First
    Group_Last State_Group Time_Tol E F Q Nominal_Init Nominal_At Dynamics_Init Dynamics_At Mul_F Add_Q Tile
    Mirror FX FXT Lyapunov K Kacc X P Pacc PX Phi T1m Comp_Of Comp_First Comp_Member Propagate U W
    F0s Fms Q0s Qms Q1s Om Am Sg Qd X1 X2 P2 P4 P5 Bd_Mul Bd_Mul_Bd Bd_Norm
    Wh Consider_Index Update Update_Flush Rank_K_Symmetric Rows_Times Block_Rows_Combine N_Block Blk_P Blk_G Blk_M Blk_W Blk_X Blk_S Blk_L
    Blk_Sh Blk_A Blk_R Blk_Cv Blk_T Blk_C Blk_Kh Blk_U N_Meas_Records Log_Measurement No_Index No_B Sched_Next
    Measurements_At R_Of V_Of A_Of S_Of Meas_Name Meas_Source Numerical_Failure Failed_T Failed_State N_Pair Pair_I Pair_J Context_Json N_Output_Records Output_At
    N_Cov_Records Covariance_At Covariance_Init Phase_Until Phase_Step Grid N_Grid Grid_Build N_Cov Cov_Step
    Write_Header Run Mission Mission_Simulation Lincov_Runtime
    N_Panel Panel_Rows Pan_First Pan_Row Pan_Local Row_On FS QS Matrix_P XP KP FXP FXTP Stage_FQ Np Q0 R0 D""".split()
)


def _identifiers(m: CodeModel) -> tuple[dict[int, str], dict[int, str]]:
    """Ada spellings of platform and body names; refuses names that are not
    Ada identifiers or that collide (Ada is case-insensitive)."""
    seen: dict[str, str] = {}
    plats, bodies = {}, {}
    for what, names, out in (("platform", [p.name for p in m.platforms], plats),
                             ("body", [b.name for b in m.bodies], bodies)):
        for k, nm in enumerate(names):
            if not _ADA_IDENT.fullmatch(nm) or nm.lower() in _RESERVED:
                raise CodegenError(
                    f"{what} name {nm!r} is not an Ada identifier (a letter, then letters, digits and "
                    "single underscores, not ending in one, not a reserved word); "
                    "the generator does not rename silently: rename it in the mission"
                )
            key = f"{what}:{nm.lower()}"
            if key in seen:
                raise CodegenError(
                    f"{what} names {seen[key]!r} and {nm!r} differ only in case; Ada identifiers do not: "
                    "rename one in the mission"
                )
            seen[key] = nm
            out[k] = nm
    # the platforms' derived names must not meet each other (e.g. Orbit_X, Table_X)
    derived: dict[str, str] = {}
    for k, nm in plats.items():
        for d in (f"{nm}_R", f"{nm}_V", f"{nm}_A", f"{nm}_S", f"{nm}_Rb", f"Orbit_{nm}", f"Table_{nm}"):
            if d.lower() in derived and derived[d.lower()] != nm:
                raise CodegenError(f"platform names {derived[d.lower()]!r} and {nm!r} both give the Ada name {d}")
            derived[d.lower()] = nm
    for k, nm in bodies.items():
        d = f"Body_{nm}"
        if d.lower() in derived:
            raise CodegenError(f"body {nm!r} and platform {derived[d.lower()]!r} both give the Ada name {d}")
        derived[d.lower()] = nm
    # nor the names of the runtime package and of the generated program's own entities
    for d, nm in derived.items():
        if d in _FIXED_NAMES:
            raise CodegenError(
                f"the name {nm!r} gives the Ada name {d}, which the generated program already uses; "
                "rename it in the mission"
            )
    return plats, bodies


WRAP_AT = 200  # longer generated lines are folded (GNAT's limit is 32766 characters)


def _split_code(code: str) -> tuple[str, str]:
    """``code`` split into its Ada text and its trailing comment (``--`` outside strings)."""
    in_str = False
    k = 0
    while k < len(code):
        ch = code[k]
        if ch == '"':
            in_str = not in_str  # a doubled quote inside a string toggles twice
        elif not in_str and code.startswith("--", k):
            return code[:k], code[k:]
        k += 1
    return code, ""


def _fold(line: str, width: int = 100) -> list[str]:
    """One long generated line as several: code broken at blanks outside string
    literals (Ada is free-form there), comments re-wrapped as comment lines."""
    if len(line) <= WRAP_AT:
        return [line]
    indent = line[: len(line) - len(line.lstrip(" "))]
    code, comment = _split_code(line[len(indent):])
    out: list[str] = []
    if code.strip():
        pieces, cur, in_str = [], "", False
        for ch in code.rstrip():
            if ch == '"':
                in_str = not in_str
            if ch == " " and not in_str and len(cur) >= width:
                pieces.append(cur)
                cur = ""
                continue
            cur += ch
        pieces.append(cur)
        out.append(indent + pieces[0])
        out.extend(indent + INDENT * 2 + p.lstrip(" ") for p in pieces[1:])
    if comment:
        words = comment[2:].split()
        cur = ""
        for w in words:
            if cur and len(cur) + 1 + len(w) > width:
                out.append(f"{indent}--  {cur}")
                cur = w
            else:
                cur = f"{cur} {w}" if cur else w
        out.append(f"{indent}--  {cur}")
    return out


# --------------------------------------------------------------------------
# The program
# --------------------------------------------------------------------------
def print_simulation_spec(model: CodeModel) -> str:
    return (
        f"--  mission_simulation.ads: linear covariance analysis of {ada_comment(model.name)}\n"
        "--  generated by lincov; do not edit (regenerate with `lincov codegen --lang ada`).\n"
        "package Mission_Simulation is\n\n"
        "   --  run the analysis and write the results file Results_Path (lincov/results/binary.py);\n"
        "   --  trajectory tables are read from Data_Dir.  Lincov_Runtime.Stop on failure.\n"
        "   procedure Run (Results_Path : String; Data_Dir : String);\n\n"
        "end Mission_Simulation;\n"
    )


MAIN = """\
--  mission.adb: the main procedure of a lincov generated program.
--  Usage: mission [-d DATA_DIR] RESULTS   (trajectory files are read from DATA_DIR,
--  by default the directory of the program).  Exit status: 0 ok, 2 usage or I/O
--  error, 3 numerical failure (or any other failure of the program).
with Ada.Command_Line;
with Ada.Exceptions;
with Ada.Text_IO;
with Lincov_Runtime;
with Mission_Simulation;

procedure Mission is
   use Ada.Command_Line;
   First : Positive := 1;
begin
   if Argument_Count >= 2 and then Argument (1) = "-d" then
      First := 3;
   end if;
   if Argument_Count /= First then
      Ada.Text_IO.Put_Line (Ada.Text_IO.Standard_Error, "usage: " & Command_Name & " [-d DATA_DIR] RESULTS");
      Set_Exit_Status (2);
      return;
   end if;
   Mission_Simulation.Run
     (Results_Path => Argument (First),
      Data_Dir => (if First = 3 then Argument (2) else Lincov_Runtime.Program_Directory));
exception
   when Lincov_Runtime.Stop =>
      Lincov_Runtime.Discard_Results;
      Set_Exit_Status (Exit_Status (Lincov_Runtime.Exit_Code));
   when Occurrence : others =>
      Ada.Text_IO.Put_Line (Ada.Text_IO.Standard_Error,
                            "error: the generated program failed: " & Ada.Exceptions.Exception_Information (Occurrence));
      Lincov_Runtime.Discard_Results;
      Set_Exit_Status (3);
end Mission;
"""


def print_simulation_body(model: CodeModel, version: str = "") -> str:
    """The text of ``mission_simulation.adb`` for ``model``."""
    m = model
    plat_id, body_id = _identifiers(m)
    em = _Emitter(m, plat_id)
    n = m.n
    L: list[str] = []
    add = L.append
    I1, I2, I3, I4, I5 = (INDENT * k for k in range(1, 6))
    kinds = {p.kind for p in m.platforms}
    need_table = "tabulated" in kinds
    used_bodies = sorted({p.body for p in m.platforms if p.body >= 0})
    # platforms whose specific force S appears in an expression (others never compute it)
    all_symbols = set()
    for blk in (*m.F_blocks, *m.Q_blocks):
        for en in blk.entries:
            all_symbols |= sp.sympify(en.expr).free_symbols
    for mm in m.measurements:
        for e in [*(e for _, e in mm.sensitivity), mm.variance, *(c.expr for c in mm.constraints)]:
            all_symbols |= sp.sympify(e).free_symbols
    uses_S = {ref.platform for sym, ref in m.signals.items() if ref.quantity == "S" and sym in all_symbols}
    used_bodies = sorted({
        p.body for k, p in enumerate(m.platforms)
        if p.body >= 0 and (p.kind != "tabulated" or p.frame == "body_fixed" or k in uses_S)
    })

    # ---- heading
    add(f"--  mission_simulation.adb: linear covariance analysis of {ada_comment(m.name)}")
    add(f"--  generated by lincov {version} from its Problem (spec sha256 {m.spec_sha256 or 'n/a'}).")
    add("--  Do not edit: regenerate with `lincov codegen --lang ada`.  Semantics: lincov docs/SEMANTICS.md;")
    add("--  structure: thesis 4.4 (4.4.1 initialization, 4.4.2 main simulation loop, figure 4-19).")
    add("with Lincov_Runtime; use Lincov_Runtime;")
    add("")
    add("package body Mission_Simulation is")
    add("")
    add(f"{I1}N : constant := {n};  --  error states")
    add(f"{I1}N_Group : constant := {len(m.groups)};")
    add(f"{I1}Time_Tol : constant Long_Float := {_num(TIME_TOL)};  --  s: the time tolerance of the run semantics")
    add(f"{I1}subtype Matrix_N is Matrix (1 .. N, 1 .. N);")
    add(f"{I1}Zero_N : constant Matrix_N := (others => (others => 0.0));")
    add("")

    # ---- state layout
    add(f"{I1}--  ---- error state vector (thesis figure 2-1)")
    add(f"{I1}State_Name : constant Name_Array (1 .. N) :=")
    names = [f"{i + 1} => new String'({ada_string(m.state_names[i])})" for i in range(n)]
    add(f"{I2}(" + f",\n{I2} ".join(names) + ");")
    add(f"{I1}State_Units : constant Name_Array (1 .. N) :=")
    add(f"{I2}(" + ", ".join(f"{i + 1} => new String'({ada_string(u)})" for i, u in enumerate(m.state_units)) + ");")
    add(f"{I1}State_Consider : constant array (1 .. N) of Boolean :=")
    add(f"{I2}(" + ", ".join(f"{i + 1} => {'True' if c else 'False'}" for i, c in enumerate(m.consider)) + ");")
    add(f"{I1}Group_Name : constant Name_Array (1 .. N_Group) :=")
    add(f"{I2}(" + ", ".join(f"{k + 1} => new String'({ada_string(g[0])})" for k, g in enumerate(m.groups)) + ");")
    add(f"{I1}Group_First : constant Index_Array (1 .. N_Group) := {_agg([str(g[1] + 1) for g in m.groups])};")
    add(f"{I1}Group_Last : constant Index_Array (1 .. N_Group) := {_agg([str(g[2]) for g in m.groups])};")
    add(f"{I1}State_Group : constant Index_Array (1 .. N) := {_agg([str(g + 1) for g in m.group_of_state])};")
    add("")
    add(f"{I1}--  covariance E, dynamics F and noise intensity Q (thesis 2.3.1)")
    add(f"{I1}E : Matrix_N := Zero_N;")
    if any(blk.entries for blk in m.F_blocks):
        add(f"{I1}F : Matrix_N := Zero_N;")
    else:
        add(f"{I1}--  F = 0: no error state has dynamics")
    if any(blk.entries for blk in m.Q_blocks):
        add(f"{I1}Q : Matrix_N := Zero_N;")
    else:
        add(f"{I1}--  Q = 0: no process noise")
    add("")

    # ---- bodies and platforms
    if used_bodies:
        add(f"{I1}--  ---- celestial bodies (thesis 2.1.1: single body at the inertial origin)")
    for bi in used_bodies:
        b = m.bodies[bi]
        pole = [float(c) for c in body_pole(b.rotation)]
        j2_on = "True" if (b.gravity == "j2" and b.j2 != 0.0) else "False"
        add(f"{I1}--  {ada_comment(b.name)}: mu m^3/s^2, radius m, w rad/s, J2 ({b.gravity})")
        add(f"{I1}Body_{body_id[bi]} : constant Celestial_Body :=")
        add(f"{I2}(Mu => {_num(b.mu)}, Radius => {_num(b.radius)}, W => ({', '.join(_num(c) for c in b.rotation)}),")
        add(f"{I2} J2 => {_num(b.j2)}, J2_On => {j2_on}, Pole => ({', '.join(_num(c) for c in pole)}));")
    if m.platforms:
        add("")
        add(f"{I1}--  ---- nominal signals: inertial r, v, a and specific force S = a - g(r) of every platform")
    for k, p in enumerate(m.platforms):
        nm = plat_id[k]
        add(f"{I1}{nm}_R, {nm}_V, {nm}_A : Vec3 := (others => 0.0);  --  {ada_comment(p.kind)}")
        if k in uses_S:
            if p.kind == "orbiter":
                add(f"{I1}{nm}_S : constant Vec3 := (others => 0.0);  --  free fall: no specific force")
            else:
                add(f"{I1}{nm}_S : Vec3 := (others => 0.0);")
    for k, p in enumerate(m.platforms):
        nm = plat_id[k]
        if p.kind == "orbiter":
            if p.body < 0:
                raise CodegenError(f"orbiter {p.name} has no central body")
            add(f"{I1}Orbit_{nm} : Orbit := (Center => Body_{body_id[p.body]}, others => (others => 0.0));")
        elif p.kind == "tabulated":
            if p.table_rows < 2:
                raise CodegenError(f"trajectory {p.name} has {p.table_rows} rows; at least 2 are needed")
            add(f"{I1}Table_{nm} : Table;")
        elif p.kind == "fixed":
            add(f"{I1}{nm}_Rb : constant Vec3 := ({', '.join(_num(c) for c in p.r_body)});  --  body-fixed position, m")
    add("")

    # initialization of nominal states
    add(f"{I1}procedure Nominal_Init (Data_Dir : String) is")
    init_lines = []
    for k, p in enumerate(m.platforms):
        nm = plat_id[k]
        if p.kind == "orbiter":
            o = f"Orbit_{nm}"
            init_lines.append(f"{I2}--  {nm}: orbiter about {ada_comment(m.bodies[p.body].name)}, initial inertial state (thesis 4.4.1, eq. 3-4)")
            init_lines.append(f"{I2}{o}.R0 := ({', '.join(_num(c) for c in p.r0)});")
            init_lines.append(f"{I2}{o}.V0 := ({', '.join(_num(c) for c in p.v0)});")
            init_lines.append(f"{I2}{o}.A0 := Gravity ({o}.Center, {o}.R0);")
        elif p.kind == "tabulated":
            init_lines.append(f"{I2}--  {nm}: trajectory table {ada_comment(p.table_file)} ({p.frame})")
            init_lines.append(f"{I2}Table_Read (Table_{nm}, Data_Dir & \"/\" & {ada_string(p.table_file)}, {p.table_rows});")
    if not need_table:
        add(f"{I2}pragma Unreferenced (Data_Dir);")
    add(f"{I1}begin")
    L.extend(init_lines or [f"{I2}null;  --  no orbiter or table"])
    add(f"{I1}end Nominal_Init;")
    add("")

    add(f"{I1}--  nominal states of every platform at time T, stage 0/1/2 of the step [T0, T1] (thesis 4.4.2)")
    add(f"{I1}procedure Nominal_At (T : Long_Float; Stage : Natural; T0, T1 : Long_Float) is")
    used = set()
    body_lines = []
    for k, p in enumerate(m.platforms):
        nm = plat_id[k]
        if p.kind == "orbiter":
            body_lines.append(f"{I2}Orbit_At (Orbit_{nm}, Stage, T0, T1, T, {nm}_R, {nm}_V, {nm}_A);")
            used |= {"T", "Stage", "T0", "T1"}
        elif p.kind == "tabulated":
            used.add("T")
            body_lines.append(f"{I2}--  {ada_comment(nm)}: tabulated ({ada_comment(p.frame)})")
            if p.frame == "body_fixed":
                bn = f"Body_{body_id[p.body]}"
                body_lines += [
                    f"{I2}declare",
                    f"{I3}Rm : constant Mat3 := Body_To_Inertial ({bn}, T);",
                    f"{I3}Rb, Vb, Ab, X, Y, Z : Vec3;",
                    f"{I2}begin",
                    f"{I3}Table_At (Table_{nm}, T, Rb, Vb, Ab);",
                    f"{I3}--  r = R r_b, v = R (v_b + w x r_b), a = R (a_b + 2 w x v_b + w x (w x r_b))",
                    f"{I3}{nm}_R := Rotate (Rm, Rb);",
                    f"{I3}X := Cross ({bn}.W, Rb);",
                    f"{I3}for I in 1 .. 3 loop",
                    f"{I4}Y (I) := Vb (I) + X (I);",
                    f"{I3}end loop;",
                    f"{I3}{nm}_V := Rotate (Rm, Y);",
                    f"{I3}Y := Cross ({bn}.W, Vb);",
                    f"{I3}Z := Cross ({bn}.W, X);",
                    f"{I3}for I in 1 .. 3 loop",
                    f"{I4}Y (I) := Ab (I) + 2.0 * Y (I) + Z (I);",
                    f"{I3}end loop;",
                    f"{I3}{nm}_A := Rotate (Rm, Y);",
                    f"{I2}end;",
                ]
            else:
                body_lines.append(f"{I2}Table_At (Table_{nm}, T, {nm}_R, {nm}_V, {nm}_A);")
        elif p.kind == "fixed":
            used.add("T")
            bn = f"Body_{body_id[p.body]}"
            body_lines.append(f"{I2}--  {nm}: fixed on {ada_comment(m.bodies[p.body].name)}: r = R(t) r_b, v = w x r, a = w x v")
            body_lines.append(f"{I2}{nm}_R := Rotate (Body_To_Inertial ({bn}, T), {nm}_Rb);")
            body_lines.append(f"{I2}{nm}_V := Cross ({bn}.W, {nm}_R);")
            body_lines.append(f"{I2}{nm}_A := Cross ({bn}.W, {nm}_V);")
        if p.kind != "orbiter" and k in uses_S:
            if p.body >= 0:  # S = a - g(r)
                body_lines += [
                    f"{I2}declare",
                    f"{I3}G : constant Vec3 := Gravity (Body_{body_id[p.body]}, {nm}_R);",
                    f"{I2}begin",
                    f"{I3}for I in 1 .. 3 loop",
                    f"{I4}{nm}_S (I) := {nm}_A (I) - G (I);",
                    f"{I3}end loop;",
                    f"{I2}end;",
                ]
            else:
                body_lines.append(f"{I2}{nm}_S := {nm}_A;  --  free space: g = 0")
    unused = [v for v in ("T", "Stage", "T0", "T1") if v not in used]
    if unused:
        add(f"{I2}pragma Unreferenced ({', '.join(unused)});")
    add(f"{I1}begin")
    L.extend(body_lines or [f"{I2}null;  --  no platform"])
    add(f"{I1}end Nominal_At;")
    add("")

    # ---- F and Q
    def matrix_fn(name: str, comment: str, blocks, const: bool) -> None:
        add(f"{I1}--  {comment}")
        em.uses_t = False
        lines = []
        for which, blist in blocks:
            for blk in blist:
                if blk.constant != const:
                    continue
                lines.append(f"{I2}--  {_range_label(blk, which)}")
                targets = [f"{which} ({en.row + 1}, {en.col + 1})" for en in blk.entries]
                lines.extend(em.cse_block(targets, [en.expr for en in blk.entries], I2,
                                          f"{which} block {blk.label!r}"))
        add(f"{I1}procedure {name}{'' if const else ' (T : Long_Float)'} is")
        if not const and not em.uses_t:
            add(f"{I2}pragma Unreferenced (T);")
        add(f"{I1}begin")
        L.extend(lines or [f"{I2}null;  --  none"])
        add(f"{I1}end {name};")
        add("")

    matrix_fn("Dynamics_Init", "constant entries of F and Q, set once (thesis 4.4.1)",
              [("F", m.F_blocks), ("Q", m.Q_blocks)], True)
    matrix_fn("Dynamics_At", "time-varying entries of F and Q at a stage time (thesis 4.4.2)",
              [("F", m.F_blocks), ("Q", m.Q_blocks)], False)

    # ---- Q added through its non-zero entries only (stm: the step's Q0, Qm, Q1)
    q_start = len(L)
    has_Q = any(blk.entries for blk in m.Q_blocks)
    add(f"{I1}--  Out_M += Q through the non-zero entries of Q only (symmetric: upper entries added twice)")
    add(f"{I1}procedure Add_Q (Out_M : in out Matrix_N) is")
    q_lines = []
    for blk in m.Q_blocks:
        q_lines.append(f"{I2}--  {_range_label(blk, 'Q')}")
        for en in q_steps(blk.entries):
            if isinstance(en, DiagonalRun):
                q_lines += [f"{I2}for I in {en.first + 1} .. {en.stop} loop",
                            f"{I3}Out_M (I, I) := Out_M (I, I) + Q (I, I);",
                            f"{I2}end loop;"]
                continue
            r, c = en.row + 1, en.col + 1
            q_lines.append(f"{I2}Out_M ({r}, {c}) := Out_M ({r}, {c}) + Q ({r}, {c});")
            if r != c:
                q_lines.append(f"{I2}Out_M ({c}, {r}) := Out_M ({c}, {r}) + Q ({r}, {c});")
    if not has_Q:
        add(f"{I2}pragma Unmodified (Out_M);")
    add(f"{I1}begin")
    L.extend(q_lines or [f"{I2}null;  --  Q = 0"])
    add(f"{I1}end Add_Q;")
    add("")
    if m.integrator == "rk4":
        del L[q_start:]

    def tiled(name: str, params: str, comment: str, inner: list[str], diag: bool) -> None:
        lo = "I" if diag else "I + 1"
        add(f"{I1}--  {comment}")
        add(f"{I1}procedure {name} ({params}) is")
        add(f"{I2}Ie, Je : Positive;")
        add(f"{I1}begin")
        add(f"{I2}for Ib in 0 .. (N - 1) / Tile loop")
        add(f"{I3}for Jb in Ib .. (N - 1) / Tile loop")
        add(f"{I4}Ie := Positive'Min (Ib * Tile + Tile, N);")
        add(f"{I4}Je := Positive'Min (Jb * Tile + Tile, N);")
        add(f"{I4}for I in Ib * Tile + 1 .. Ie loop")
        add(f"{I5}for J in Positive'Max (Jb * Tile + 1, {lo}) .. Je loop")
        for ln in inner:
            add(f"{I5}{INDENT}{ln}")
        add(f"{I5}end loop;")
        add(f"{I4}end loop;")
        add(f"{I3}end loop;")
        add(f"{I2}end loop;")
        add(f"{I1}end {name};")
        add("")

    need_mirror = m.integrator == "stm"
    if need_mirror:
        add(f"{I1}Tile : constant := 32;  --  tiles of 32 x 32 keep the transposed reads in cache")
        tiled("Mirror", "A : in out Matrix_N", "A (J, I) := A (I, J) for J > I, by tiles: the lower triangle mirrors the upper one",
              ["A (J, I) := A (I, J);"], False)

    if m.integrator == "rk4":
        plan = panel_plan(n, m.F_product, m.Q_blocks, m.F_components)
        if plan.panels:  # (F = 0 and Q = 0: E never changes)
            L.extend(_panel_lines(m, plan))
            add("")

    # ---- propagation
    add(f"{I1}--  ---- covariance propagation over one step (SEMANTICS.md); every step below is")
    add(f"{I1}--  elementwise on symmetric matrices, so E stays exactly symmetric")
    if m.integrator == "rk4":
        L.extend(_STATEMENTS.function(rk4_propagate(plan)))
    else:
        Fn = "F" if any(blk.entries for blk in m.F_blocks) else "Zero_N"
        comps = m.F_components
        comp_of, first, members = component_tables(n, comps, base=1)
        coupled = "; ".join(f"{ada_comment(m.state_names[c[0]])}..{ada_comment(m.state_names[c[-1]])}"
                            for c in comps if len(c) > 1)
        add(f"{I1}--  stm (SEMANTICS.md): the step's fourth-order Magnus generator of [[F, Q], [0, -F']] from F and Q")
        add(f"{I1}--  at T0, Tm and T1: Omega = dt/6 (F0 + 4 Fm + F1) + dt^2/12 [dF, Fm] and")
        add(f"{I1}--  S = dt/6 (Q0 + 4 Qm + Q1) - dt^2/12 (W + W'), W = Fm dQ - dF Qm (dF = F1 - F0, dQ = Q1 - Q0);")
        add(f"{I1}--  Phi = expm(Omega) and Qd = int_0^1 expm(Omega s) S expm(Omega s)' ds (Van Loan) by scaling,")
        add(f"{I1}--  Taylor series of degree 12 and doubling; E <- Phi E Phi' + Qd.  Exact when F and Q are constant.")
        add(f"{I1}F0s, Fms, Q0s, Qms, Q1s, Om, Am, Sg, Phi, Qd, T1m, X1, X2, P2, P4, P5 : Matrix_N := Zero_N;")
        add(f"{I1}--  components of F's coupling graph ({len(comps)}): {coupled} coupled; the others alone")
        add(f"{I1}Comp_Of : constant Index_Array (1 .. N) := {_agg([str(c) for c in comp_of])};")
        add(f"{I1}Comp_First : constant Index_Array (1 .. {len(first)}) := {_agg([str(c) for c in first])};")
        add(f"{I1}Comp_Member : constant Index_Array (1 .. N) := {_agg([str(c) for c in members])};")
        add("")
        for fn in block_diagonal():
            L.extend(_STATEMENTS.function(fn))
            add("")

        L.extend(AdaPrinter(indent=INDENT, literal=ada_float, names={"F": Fn}).function(stm_propagate()))
    add("")

    # ---- scalar update
    beta = m.underweighting
    cons_idx = [i + 1 for i, c in enumerate(m.consider) if c]
    if m.measurements:
        form = m.update
        add(f"{I1}--  ---- scalar measurement update (thesis 2.3.2, 2.5.2; SEMANTICS.md) through the non-zero")
        add(f"{I1}--  entries of b only: U = E b; s2 = b' U; k = s2 + alpha2; residual_sigma = sqrt(s2)")
        consider = tuple(i - 1 for i in cons_idx) if form in ("joseph", "shepperd") else ()
        add(f"{I1}--  deferred and applied in blocks (SEMANTICS.md \"Blocked updates\")")
        add(f"{I1}N_Block : constant := {program_block_size(n)};  --  updates a block (lincov.model.blocking)")
        dims = {"NBLOCK": "N_Block", "N": "N"}
        for name, shape in block_arrays(block_kind(beta, consider)).items():
            what = _STATEMENTS.name(name)
            if len(shape) == 2:
                add(f"{I1}{what} : Matrix (1 .. {dims[shape[0]]}, 1 .. {dims[shape[1]]}) := (others => (others => 0.0));")
            else:
                add(f"{I1}{what} : Real_Array (1 .. {dims[shape[0]]}) := (others => 0.0);")
        add(f"{I1}Blk_P : Positive := 1;  --  deferred updates + 1")
        if consider:
            add(f"{I1}Consider_Index : constant Index_Array := {_agg([str(i) for i in cons_idx])};")
        add(f"{I1}procedure Update_Flush;")
        update, flush = blocked_update(form, beta, consider, SHRINK_LIMIT)
        L.extend(_STATEMENTS.function(update))
        L.extend(_STATEMENTS.function(flush))
        add("")
        add(f"{I1}N_Meas_Records : Natural := 0;")
        add(f"{I1}procedure Log_Measurement (T : Long_Float; Meas : Natural; Taken : Boolean; Residual_Sigma : Long_Float) is")
        add(f"{I1}begin")
        add(f"{I2}Put_Tag ('M');")
        add(f"{I2}Put_F64 (T);")
        add(f"{I2}Put_Index (Meas);")
        add(f"{I2}Put_Flag (Taken);")
        add(f"{I2}if Taken then")
        add(f"{I3}Put_F64 (Residual_Sigma);")
        add(f"{I2}else")
        add(f"{I3}Put_NaN;")
        add(f"{I2}end if;")
        add(f"{I2}N_Meas_Records := N_Meas_Records + 1;")
        add(f"{I1}end Log_Measurement;")
        add("")
        if any(not f.sensitivity for f in m.forms):
            add(f"{I1}No_Index : constant Index_Array (1 .. 0) := (others => 1);")
            add(f"{I1}No_B : constant Real_Array (1 .. 0) := (others => 0.0);")
            add("")

    # ---- measurements: one kernel per form, a row of tables per measurement
    L.extend(_form_tables_and_kernels(em, m, plat_id, uses_S))

    # ---- schedules
    add(f"{I1}--  ---- measurement schedules (thesis 4.4.2): due when next <= t + Time_Tol, then next += 1/f;")
    add(f"{I1}--  the sensor is off inside any closed off period (widened by Time_Tol)")
    ns = len(m.schedules)
    if ns:
        add(f"{I1}Sched_Next : Real_Array (0 .. {ns - 1}) := (others => 0.0);")
    add(f"{I1}procedure Measurements_At (T : Long_Float) is")
    if not ns:
        add(f"{I2}pragma Unreferenced (T);")
    elif any(s.measurements for s in m.schedules):
        add(f"{I2}On : Boolean;")
    add(f"{I1}begin")
    if not ns:
        add(f"{I2}null;  --  no sensor")
    for si, s in enumerate(m.schedules):
        add(f"{I2}--  schedule {si}: {ada_comment(s.sensor)} at {_num(s.frequency)} Hz")
        add(f"{I2}if Sched_Next ({si}) <= T + Time_Tol then")
        if s.measurements:
            add(f"{I3}On := True;")
        # 1/f and the off-period bounds as the C program's doubles (a static Ada
        # expression would be evaluated exactly and rounded once, not per operation)
        add(f"{I3}Sched_Next ({si}) := Sched_Next ({si}) + {_num(1.0 / s.frequency)};  --  1/f")
        if s.measurements:
            for a, b in s.off:
                add(f"{I3}if T >= {_num(a - TIME_TOL)} and then T <= {_num(b + TIME_TOL)} then  --  off [{_num(a)}, {_num(b)}] s +- Time_Tol")
                add(f"{I4}On := False;")
                add(f"{I3}end if;")
            for f, a, b in schedule_runs(m, s):
                if b - a == 1:
                    add(f"{I3}Measure_Form{f} (T, On, {a + 1});  --  {ada_comment(m.measurements[m.forms[f].instances[a].measurement].name)}")
                else:
                    add(f"{I3}for I in {a + 1} .. {b} loop")
                    add(f"{I4}Measure_Form{f} (T, On, I);")
                    add(f"{I3}end loop;")
        add(f"{I2}end if;")
    add(f"{I1}end Measurements_At;")
    add("")

    # ---- output
    add(f"{I1}--  where the PSD check failed (State 0: it did not): Run then keeps the records so far,")
    add(f"{I1}--  the run up to the last good output time, flagged by an 'F' record")
    add(f"{I1}Failed_T : Long_Float := 0.0;")
    add(f"{I1}Failed_State : Natural := 0;")
    add(f"{I1}procedure Numerical_Failure (T : Long_Float; State : Positive) is")
    add(f"{I1}begin")
    add(f"{I2}Failed_T := T;")
    add(f"{I2}Failed_State := State;")
    add(f"{I2}Fail (3, \"numerical failure at t=\" & Image_G9 (T) & \" in block \" & Group_Name (State_Group (State)).all")
    add(f"{I2}      & \" (state \" & State_Name (State).all & \"): covariance not positive semi-definite\");")
    add(f"{I1}end Numerical_Failure;")
    add("")
    # the results format with covariance pairs and mission facts (when the code model has them)
    with_pairs = hasattr(m, "kept_pairs")
    pairs = tuple(getattr(m, "kept_pairs", ()))
    if pairs:
        add(f"{I1}--  covariance pairs kept at every output time: r-v blocks, vector terms, output expressions")
        add(f"{I1}N_Pair : constant := {len(pairs)};")
        add(f"{I1}Pair_I : constant Index_Array (1 .. N_Pair) := {_agg([str(i + 1) for i, _ in pairs])};")
        add(f"{I1}Pair_J : constant Index_Array (1 .. N_Pair) := {_agg([str(j + 1) for _, j in pairs])};")
    if with_pairs:
        text = getattr(m, "context_json", "") or ""
        chunks = [text[k:k + 80] for k in range(0, len(text), 80)] or [""]
        add(f"{I1}--  mission facts (JSON) that lincov's analysis stage reads back from the results")
        add(f"{I1}Context_Json : constant String :=")
        add(f"{I2}" + f"\n{I2}& ".join(ada_string(c) for c in chunks) + ";")
    add(f"{I1}N_Output_Records : Natural := 0;")
    add(f"{I1}--  an output record: time, variances, nominal r, v, a of every platform;")
    add(f"{I1}--  the PSD check of SEMANTICS.md \"Output\" first")
    add(f"{I1}procedure Output_At (T : Long_Float) is")
    add(f"{I2}Bad : constant Natural := Failing_State (E, State_Group, Group_First, Group_Last);")
    add(f"{I1}begin")
    add(f"{I2}if Bad > 0 then")
    add(f"{I3}Numerical_Failure (T, Bad);")
    add(f"{I2}end if;")
    add(f"{I2}Put_Tag ('O');")
    add(f"{I2}Put_F64 (T);")
    add(f"{I2}for I in 1 .. N loop")
    add(f"{I3}Put_F64 (E (I, I));")
    add(f"{I2}end loop;")
    for k in range(len(m.platforms)):  # per platform: r (3), v (3), a (3)
        nm = plat_id[k]
        add(f"{I2}for I in 1 .. 3 loop")
        add(f"{I3}Put_F64 ({nm}_R (I));")
        add(f"{I2}end loop;")
        add(f"{I2}for I in 1 .. 3 loop")
        add(f"{I3}Put_F64 ({nm}_V (I));")
        add(f"{I2}end loop;")
        add(f"{I2}for I in 1 .. 3 loop")
        add(f"{I3}Put_F64 ({nm}_A (I));")
        add(f"{I2}end loop;")
    if pairs:
        add(f"{I2}for K in 1 .. N_Pair loop")
        add(f"{I3}Put_F64 (E (Pair_I (K), Pair_J (K)));")
        add(f"{I2}end loop;")
    add(f"{I2}N_Output_Records := N_Output_Records + 1;")
    add(f"{I1}end Output_At;")
    add("")
    cs = m.covariance_steps
    if cs:
        add(f"{I1}N_Cov_Records : Natural := 0;")
        add(f"{I1}procedure Covariance_At (T : Long_Float; Step : Natural) is")
        add(f"{I1}begin")
        add(f"{I2}Put_Tag ('C');")
        add(f"{I2}Put_F64 (T);")
        add(f"{I2}Put_Count (Step);")
        add(f"{I2}for I in 1 .. N loop")
        add(f"{I3}for J in 1 .. N loop")
        add(f"{I4}Put_F64 (E (I, J));")
        add(f"{I3}end loop;")
        add(f"{I2}end loop;")
        add(f"{I2}N_Cov_Records := N_Cov_Records + 1;")
        add(f"{I1}end Covariance_At;")
        add("")

    # ---- initial covariance
    add(f"{I1}--  initial covariance P0 (thesis 4.4.1, figure 4-21), non-zero upper-triangle entries, SI")
    add(f"{I1}procedure Covariance_Init is")
    add(f"{I1}begin")
    any_p0 = False
    for path, a, b in m.groups:
        rows = []
        for i in range(a, b):
            for j in range(i, n):
                v, v2 = float(m.P0[i, j]), float(m.P0[j, i])
                val = v if v == v2 else 0.5 * (v + v2)
                if val != 0.0:
                    rows.append(f"{I2}E ({i + 1}, {j + 1}) := {_num(val)};")
                    if i != j:
                        rows.append(f"{I2}E ({j + 1}, {i + 1}) := {_num(val)};")
        if rows:
            add(f"{I2}--  {ada_comment(path)}")
            L.extend(rows)
            any_p0 = True
    if not any_p0:
        add(f"{I2}null;  --  P0 = 0")
    add(f"{I1}end Covariance_Init;")
    add("")

    # ---- time grid
    nph = len(m.phases)
    add(f"{I1}--  ---- the time grid (lincov Simulation.times()): phases of fixed steps, the last step of a")
    add(f"{I1}--  phase shortened to land on its end")
    if nph:
        add(f"{I1}Phase_Until : constant Real_Array (0 .. {nph - 1}) := {_agg0([_num(p.until) for p in m.phases])};")
        add(f"{I1}Phase_Step : constant Real_Array (0 .. {nph - 1}) := {_agg0([_num(p.step) for p in m.phases])};")
    add(f"{I1}Grid : Real_Array_Access;")
    add(f"{I1}N_Grid : Natural := 0;")
    add(f"{I1}procedure Grid_Build (Fill : Boolean) is")
    add(f"{I2}T : Long_Float := {_num(m.start)};")
    add(f"{I2}Stop_T : constant Long_Float := {_num(m.end)};")
    add(f"{I2}Count : Natural := 1;")
    if nph:
        add(f"{I2}Until_T, X : Long_Float;")
        add(f"{I2}Steps : Integer;")
    add(f"{I1}begin")
    add(f"{I2}if Fill then")
    add(f"{I3}Grid (0) := T;")
    add(f"{I2}end if;")
    if nph:
        add(f"{I2}for Ph in 0 .. {nph - 1} loop")
        add(f"{I3}Until_T := (if Phase_Until (Ph) < Stop_T then Phase_Until (Ph) else Stop_T);")
        add(f"{I3}Steps := Integer (Long_Float'Ceiling ((Until_T - T) / Phase_Step (Ph) - Time_Tol));")
        add(f"{I3}for K in 1 .. Steps loop")
        add(f"{I4}X := T + Long_Float (K) * Phase_Step (Ph);")
        add(f"{I4}if Fill then")
        add(f"{I5}Grid (Count) := (if Until_T < X then Until_T else X);")
        add(f"{I4}end if;")
        add(f"{I4}Count := Count + 1;")
        add(f"{I3}end loop;")
        add(f"{I3}T := Until_T;")
        add(f"{I3}exit when T >= Stop_T;")
        add(f"{I2}end loop;")
    else:
        add(f"{I2}pragma Assert (T <= Stop_T);")
    add(f"{I2}N_Grid := Count;")
    add(f"{I1}end Grid_Build;")
    add("")
    if cs:
        add(f"{I1}--  step boundaries nearest each requested covariance time")
        add(f"{I1}N_Cov : constant := {len(cs)};")
        add(f"{I1}Cov_Step : constant Index_Array (1 .. N_Cov) := {_agg([str(c) for c in cs])};")
        add("")

    # ---- header
    add(f"{I1}procedure Write_Header is")
    add(f"{I1}begin")
    add(f"{I2}Put_Raw (\"LINCOVR1\");")
    add(f"{I2}Put_Index (1);  --  format version")
    add(f"{I2}Put_Str ({ada_string(m.name)});")
    add(f"{I2}Put_Str ({ada_string(m.spec_sha256)});")
    add(f"{I2}Put_Str (\"ada\");")
    add(f"{I2}Put_Index (N);")
    add(f"{I2}for I in 1 .. N loop")
    add(f"{I3}Put_Str (State_Name (I).all);")
    add(f"{I3}Put_Str (State_Units (I).all);")
    add(f"{I3}Put_Flag (State_Consider (I));")
    add(f"{I2}end loop;")
    add(f"{I2}Put_Index (N_Group);")
    add(f"{I2}for G in 1 .. N_Group loop")
    add(f"{I3}Put_Str (Group_Name (G).all);")
    add(f"{I3}Put_Index (Group_First (G) - 1);")
    add(f"{I3}Put_Index (Group_Last (G));")
    add(f"{I2}end loop;")
    add(f"{I2}Put_Index ({len(m.platforms)});  --  platforms")
    for p in m.platforms:
        add(f"{I2}Put_Str ({ada_string(p.name)});")
    add(f"{I2}Put_Index ({len(m.bodies)});  --  bodies: at the inertial origin, at rest")
    for b in m.bodies:
        add(f"{I2}Put_Str ({ada_string(b.name)});")
    add(f"{I2}Put_Index ({len(m.measurements)});  --  measurements: name, sensor, target")
    for mm in m.measurements:
        add(f"{I2}Put_Str ({ada_string(mm.name)});")
        add(f"{I2}Put_Str ({ada_string(mm.sensor)});")
        add(f"{I2}Put_Str ({ada_string(mm.target)});")
    add(f"{I2}Put_F64 ({_num(m.start)});")
    add(f"{I2}Put_F64 ({_num(m.end)});")
    add(f"{I2}Put_Index ({len(m.covariance_requested)});  --  requested covariance times")
    for tc in m.covariance_requested:
        add(f"{I2}Put_F64 ({_num(tc)});")
    if with_pairs:
        add(f"{I2}Put_Index ({len(pairs)});  --  covariance pairs kept at every output time")
        if pairs:
            add(f"{I2}for K in 1 .. N_Pair loop")
            add(f"{I3}Put_Index (Pair_I (K) - 1);")
            add(f"{I3}Put_Index (Pair_J (K) - 1);")
            add(f"{I2}end loop;")
        add(f"{I2}Put_Str (Context_Json);  --  mission facts (JSON) for the analysis stage")
    add(f"{I1}end Write_Header;")
    add("")

    # ---- run
    every = m.output_every
    add(f"{I1}--  ---- initialization (thesis 4.4.1) and the simulation loop (thesis 4.4.2, figure 4-20)")
    add(f"{I1}procedure Run (Results_Path : String; Data_Dir : String) is")
    add(f"{I2}Report : Positive;")
    add(f"{I2}T0, T1 : Long_Float;")
    if cs:
        add(f"{I2}C : Integer := 1;  --  next covariance request")
    if every is not None:
        add(f"{I2}Last_Out : Long_Float;")
    add(f"{I1}begin")
    add(f"{I2}Open_Results (Results_Path);")
    add(f"{I2}Grid_Build (False);")
    add(f"{I2}Grid := new Real_Array (0 .. N_Grid - 1);")
    add(f"{I2}Grid_Build (True);")
    add(f"{I2}--  initialization: covariance, bodies and platforms, constant F and Q")
    add(f"{I2}Covariance_Init;")
    add(f"{I2}Nominal_Init (Data_Dir);")
    add(f"{I2}Dynamics_Init;")
    for si in range(ns):
        add(f"{I2}Sched_Next ({si}) := Grid (0);")
    add(f"{I2}Nominal_At (Grid (0), 0, Grid (0), (if N_Grid > 1 then Grid (1) else Grid (0)));")
    add(f"{I2}Dynamics_At (Grid (0));")
    add(f"{I2}Write_Header;")
    add(f"{I2}Output_At (Grid (0));")
    if every is not None:
        add(f"{I2}Last_Out := Grid (0);")
    if cs:
        add(f"{I2}while C <= N_Cov and then Cov_Step (C) = 0 loop")
        add(f"{I3}Covariance_At (Grid (0), 0);")
        add(f"{I3}C := C + 1;")
        add(f"{I2}end loop;")
    add(f"{I2}Report := (N_Grid - 1) / 100 + 1;")
    add(f"{I2}for K in 0 .. N_Grid - 2 loop")
    add(f"{I3}T0 := Grid (K);")
    add(f"{I3}T1 := Grid (K + 1);")
    for k, p in enumerate(m.platforms):
        if p.kind == "orbiter":
            add(f"{I3}Orbit_Step (Orbit_{plat_id[k]}, T1 - T0);")
    add(f"{I3}Propagate (T0, T1);  --  leaves the nominal states, F and Q at T1")
    add(f"{I3}Measurements_At (T1);")
    if m.measurements:
        add(f"{I3}Update_Flush;  --  the last block of the time")
    if every is None:
        add(f"{I3}Output_At (T1);  --  every step")
    else:
        add(f"{I3}if K + 2 = N_Grid or else T1 >= Last_Out + {_num(every)} - Time_Tol then")
        add(f"{I4}Output_At (T1);")
        add(f"{I4}Last_Out := T1;")
        add(f"{I3}end if;")
    if cs:
        add(f"{I3}while C <= N_Cov and then Cov_Step (C) = K + 1 loop")
        add(f"{I4}Covariance_At (T1, K + 1);")
        add(f"{I4}C := C + 1;")
        add(f"{I3}end loop;")
    for k, p in enumerate(m.platforms):
        if p.kind == "orbiter":
            add(f"{I3}Orbit_Advance (Orbit_{plat_id[k]});")
    add(f"{I3}if (K + 1) mod Report = 0 then")
    add(f"{I4}Progress (Long_Float (K + 1) / Long_Float (N_Grid - 1));")
    add(f"{I3}end if;")
    add(f"{I2}end loop;")
    add(f"{I2}Put_Tag ('E');")
    add(f"{I2}Put_Count (N_Output_Records);")
    add(f"{I2}Put_Count ({'N_Meas_Records' if m.measurements else '0'});")
    add(f"{I2}Put_Count ({'N_Cov_Records' if cs else '0'});")
    add(f"{I2}Close_Results;")
    add(f"{I2}Progress_Done;")
    add(f"{I1}exception")
    add(f"{I2}when Stop =>")
    add(f"{I3}if Failed_State > 0 then  --  keep the good part, flagged (lincov/results/binary.py 'F')")
    add(f"{I4}Put_Tag ('F');")
    add(f"{I4}Put_F64 (Failed_T);")
    add(f"{I4}Put_Index (Failed_State - 1);")
    add(f"{I4}Put_Tag ('E');")
    add(f"{I4}Put_Count (N_Output_Records);")
    add(f"{I4}Put_Count ({'N_Meas_Records' if m.measurements else '0'});")
    add(f"{I4}Put_Count ({'N_Cov_Records' if cs else '0'});")
    add(f"{I4}Close_Results;")
    add(f"{I3}end if;")
    add(f"{I3}raise;")
    add(f"{I1}end Run;")
    add("")
    add("end Mission_Simulation;")
    return "\n".join(folded for line in "\n".join(L).split("\n") for folded in _fold(line)) + "\n"


MAKEFILE = """\
# Makefile for the generated lincov program (Ada 2012, GNAT)
GNATMAKE = gnatmake
GNATFLAGS = """ + " ".join(GNATFLAGS) + """

SOURCES = mission.adb mission_simulation.ads mission_simulation.adb lincov_runtime.ads lincov_runtime.adb

mission: $(SOURCES)
\t$(GNATMAKE) -q $(GNATFLAGS) -o mission mission.adb

clean:
\trm -f mission *.o *.ali

.PHONY: clean
"""


#: Ada functions giving a platform's nominal signal by its 1-based index (measurement kernels);
#: no platform-derived name (``X_R``, ``Orbit_X``...) can take these forms
_SIGNAL_FN = {"r": "R_Of", "v": "V_Of", "a": "A_Of", "S": "S_Of"}


def _form_tables_and_kernels(em: _Emitter, m: CodeModel, plat_id: dict, uses_S: set) -> list[str]:
    """The measurement kernels (one procedure per :class:`MeasurementForm`,
    taking the 1-based row ``I`` of its instance tables) and their tables, as
    the C printer's (lincov/codegen/c.py ``_form_tables_and_kernels``)."""
    out: list[str] = []
    add = out.append
    I1, I2, I3 = INDENT, INDENT * 2, INDENT * 3
    if not m.forms:
        return out
    used_q = sorted({q for f in m.forms for qs in f.slot_quantities() for q in qs}, key="rvaS".index)
    for q in used_q:
        add(f"{I1}--  the nominal {q} of platform P (measurement kernels)")
        add(f"{I1}function {_SIGNAL_FN[q]} (P : Positive) return Vec3 is")
        add(f"{I1}begin")
        add(f"{I2}case P is")
        for k in range(len(m.platforms)):
            if q != "S" or k in uses_S:
                add(f"{I3}when {k + 1} => return {plat_id[k]}_{q.upper()};")
        add(f"{I3}when others => raise Program_Error;  --  no such platform")
        add(f"{I2}end case;")
        add(f"{I1}end {_SIGNAL_FN[q]};")
        add("")
    if any(f.varying_variance for f in m.forms):
        add(f"{I1}Meas_Name : constant Name_Array (1 .. {len(m.measurements)}) :=")
        add(f"{I2}(" + f",\n{I2} ".join(f"{k + 1} => new String'({ada_string(x.name)})" for k, x in enumerate(m.measurements)) + ");")
        tails = [" s" + (f" ({x.variance_source})" if x.variance_source else "") for x in m.measurements]
        add(f"{I1}--  the end of each measurement's negative-variance message: where its variance is written")
        add(f"{I1}Meas_Source : constant Name_Array (1 .. {len(m.measurements)}) :=")
        add(f"{I2}(" + f",\n{I2} ".join(f"{k + 1} => new String'({ada_string(t)})" for k, t in enumerate(tails)) + ");")
    add("")
    base = dict(em.base_symbols)
    for f in m.forms:
        ni, nb, npar = len(f.instances), len(f.sensitivity), len(f.params)
        first = m.measurements[f.instances[0].measurement]
        fn = f"Form{f.index}"
        add(f"{I1}--  measurement form {f.index}: {ni} measurement{'s' if ni != 1 else ''} like {ada_comment(first.name)}"
            f" (sensor {ada_comment(first.sensor)}; {f.n_slots} platform slot{'s' if f.n_slots != 1 else ''},"
            f" {nb} sensitivity entr{'ies' if nb != 1 else 'y'}, {npar} parameter{'s' if npar != 1 else ''})")
        add(f"{I1}{fn}_Meas : constant Index_Array (1 .. {ni}) := {_agg([str(x.measurement) for x in f.instances])};")
        if f.n_slots:
            add(f"{I1}type {fn}_Plat_Rows is array (1 .. {ni}) of Index_Array (1 .. {f.n_slots});")
            add(f"{I1}{fn}_Plat : constant {fn}_Plat_Rows :=")
            add(f"{I2}" + _agg([_agg([str(p + 1) for p in x.platforms]) for x in f.instances]) + ";")
        if nb:
            add(f"{I1}type {fn}_Idx_Rows is array (1 .. {ni}) of Index_Array (1 .. {nb});")
            add(f"{I1}{fn}_Idx : constant {fn}_Idx_Rows :=")
            add(f"{I2}" + _agg([_agg([str(i + 1) for i in x.indices]) for x in f.instances]) + ";")
        if npar:
            add(f"{I1}type {fn}_Par_Rows is array (1 .. {ni}) of Real_Array (1 .. {npar});")
            add(f"{I1}{fn}_Par : constant {fn}_Par_Rows :=")
            add(f"{I2}" + _agg([_agg([_num(v) for v in x.params]) for x in f.instances]) + ";")
        add(f"{I1}procedure Measure_{fn} (T : Long_Float; On : Boolean; I : Positive) is")
        symbols = dict(base)
        for sym, (slot, q, c) in f.slots.items():
            symbols[sym] = f"Slot_{q.upper()}{slot} ({c + 1})"
        for j, p in enumerate(f.params):
            symbols[p] = f"{fn}_Par (I) ({j + 1})"
        em.base_symbols = symbols
        for slot, qs in enumerate(f.slot_quantities()):
            for q in qs:
                add(f"{I2}Slot_{q.upper()}{slot} : constant Vec3 := {_SIGNAL_FN[q]} ({fn}_Plat (I) ({slot + 1}));")
        add(f"{I2}Meas : constant Natural := {fn}_Meas (I);")
        if nb:
            add(f"{I2}B : Real_Array (1 .. {nb});")
        add(f"{I2}Alpha2 : Long_Float;")
        if f.constraints:
            add(f"{I2}Ok : Boolean := On;")
        add(f"{I1}begin")
        ok = "On"
        if f.constraints:
            ok = "Ok"
            add(f"{I2}if Ok then")
            add(f"{I3}--  constraints: " + "; ".join(ada_comment(c.kind) for c in f.constraints))
            out.extend(em.constraint_lines(f, I3, first.name))
            add(f"{I2}end if;")
        add(f"{I2}if not {ok} then")
        add(f"{I3}Log_Measurement (T, Meas, False, 0.0);")
        add(f"{I3}return;")
        add(f"{I2}end if;")
        add(f"{I2}--  sensitivity b (non-zero entries) and variance alpha2 (thesis 3.1)")
        tg = [f"B ({q + 1})" for q in range(nb)] + ["Alpha2"]
        out.extend(em.cse_block(tg, [*f.sensitivity, f.variance], I2, f"measurement {first.name}"))
        if f.varying_variance:
            # a variance of the trajectory is checked over the run (a constant one was checked at load)
            add(f"{I2}if Alpha2 < 0.0 then")
            add(f"{I3}Fail (3, \"measurement \" & Meas_Name (Meas + 1).all & \": variance \" & Image_G9 (Alpha2)")
            add(f"{I3}      & \" is negative at t = \" & Image_G9 (T) & Meas_Source (Meas + 1).all);")
            add(f"{I2}end if;")
        if nb:
            add(f"{I2}Log_Measurement (T, Meas, True, Update ({fn}_Idx (I), B, Alpha2));")
        else:
            add(f"{I2}Log_Measurement (T, Meas, True, Update (No_Index, No_B, Alpha2));")
        add(f"{I1}end Measure_{fn};")
        add("")
    em.base_symbols = base
    return out


def readme(model: CodeModel) -> str:
    tables = ", ".join(sorted(model.tables)) or "none"
    return f"""\
# {comment_text(model.name)}: generated linear covariance program (Ada 2012)

Generated by lincov from the mission's Problem (`lincov codegen --lang ada`);
do not edit.  As in the thesis (4.4, figure 4-19), the program is Ada.

    make              # builds ./mission with GNAT (gnatmake {' '.join(GNATFLAGS)})
    ./mission RESULTS # runs the analysis and writes RESULTS

Sources: `mission.adb` (main procedure), `mission_simulation.adb` (this
mission: state layout, F and Q, measurements, propagation, output) and
`lincov_runtime.adb` (fixed kernels: results file, gravity, tables, PSD check).

`RESULTS` is a binary results file (magic `LINCOVR1`) that
`lincov.open_results(RESULTS)` reads; it is the C program's format.  Progress
is reported on stderr as `progress <fraction>` lines.  Exit status: 0 ok,
2 usage or I/O error, 3 numerical failure (`numerical failure at t=... in block ...`).

Trajectory files ({tables}) are read at start from the directory of the
program, or from `DIR` with `./mission -d DIR RESULTS`.

{model.n} error states, {len(model.measurements)} measurements, integrator
`{model.integrator}`, update form `{model.update}`.
"""


def print_files(model: CodeModel, version: str = "") -> dict[str, str]:
    """Every source file of the Ada program for ``model`` (name -> text), without
    the trajectory tables (``model.tables``)."""
    files = {
        "mission.adb": MAIN,
        "mission_simulation.ads": print_simulation_spec(model),
        "mission_simulation.adb": print_simulation_body(model, version),
        "Makefile": MAKEFILE,
        "README.md": readme(model),
    }
    files.update(RUNTIME_FILES)
    return files
