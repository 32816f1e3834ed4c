"""Expression printing that the C and Ada printers share (ARCHITECTURE.md ``codegen/``).

Both printers (:mod:`lincov.codegen.c`, :mod:`lincov.codegen.ada`) print
SymPy expressions over the program's variables, exactly or not at all:

* :class:`ExactPrinting` - a mixin for a SymPy code printer: only mapped
  symbols, numbers that round-trip as doubles, refusals (a
  :class:`~lincov.codegen.model.CodegenError` naming the expression) for
  infinities, nan, the imaginary unit and anything without an equivalent;
  the target's literal spelling comes from :meth:`ExactPrinting.literal`;
* :func:`finite_repr` - the shortest round-trip decimal of a finite double;
* :class:`CseBlocks` - straight-line code with its common subexpressions
  hoisted into numbered temporaries (``sympy.cse``); the printers lay the
  declarations and assignments out in their own syntax.
"""
from __future__ import annotations

import math

import sympy as sp
from sympy.logic.boolalg import Boolean

from lincov.codegen.model import CodegenError

#: integers of at most this magnitude are exact doubles (IEEE 754 binary64: 53-bit significand)
EXACT_INT = 2**53
#: why an unknown symbol cannot be printed
NO_VARIABLE = (
    "is neither a nominal signal of the Problem nor the time t; the generated program has no variable for it"
)


#: characters every generated comment escapes: the escape mark itself and the
#: backslash (a line splice in C, before any other lexing)
_ALWAYS_ESCAPED = "%\\"


def plus(base: str, d: int) -> str:
    """``base + d`` as program text (C and Ada alike): ``base`` itself for d = 0."""
    return base if d == 0 else f"{base} {'+' if d > 0 else '-'} {abs(d)}"


def comment_text(text: str, reserved: str = "") -> str:
    """``text`` from a mission (names, descriptions, labels, file names) as the
    body of a one-line comment, for any target: printable ASCII (0x20-0x7E) is
    kept, except ``%``, the backslash and the target's ``reserved`` characters;
    every other character is written as its UTF-8 bytes, ``%XX`` each.

    The result holds no line terminator of any lexer (LF, CR, VT, FF, NEL,
    U+2028/U+2029), no backslash (so no C line splice) and, with ``reserved``,
    nothing that could close the target's comment.  SECURITY.md: free text
    reaches generated source only through this function or a target's string
    literal function (``c_string``, ``ada_string``)."""
    out = []
    for ch in str(text):
        if " " <= ch <= "~" and ch not in _ALWAYS_ESCAPED and ch not in reserved:
            out.append(ch)
        else:
            out.extend(f"%{b:02X}" for b in ch.encode("utf-8", "surrogatepass"))
    return "".join(out)


def finite_repr(v: float, target: str, shown=None) -> str:
    """``repr`` of the double ``v`` (the shortest decimal that reads back as
    ``v``); CodegenError when ``v`` is not finite (``shown`` is how the message
    names the number, ``v!r`` by default)."""
    v = float(v)
    if not math.isfinite(v):
        shown = repr(v) if shown is None else shown
        raise CodegenError(f"the number {shown} is not finite; {target} has no literal for it")
    return repr(v)


def is_boolean(e) -> bool:
    """True for a SymPy truth value (relations included) rather than a real."""
    return isinstance(e, Boolean) or bool(getattr(e, "is_Boolean", False))


class ExactPrinting:
    """Mixin (before the SymPy printer class in the bases) for expressions over
    ``symbol_map`` that print exactly or raise CodegenError.

    A printer sets ``target`` (its language as the messages name it, "C99"),
    ``target_real`` (its real type with article, "a C99 double"),
    ``floor_call`` (the spelling of floor before its parenthesized argument)
    and :meth:`literal`.
    """

    target = ""
    target_real = ""
    floor_call = ""
    symbol_map: dict

    def literal(self, v: float) -> str:  # pragma: no cover - every printer defines it
        raise NotImplementedError

    def doprint(self, expr, assign_to=None):  # noqa: D401 - SymPy signature
        try:
            return super().doprint(expr, assign_to)
        except CodegenError:
            raise
        except Exception as exc:  # SymPy's PrintMethodNotImplementedError and kin
            raise CodegenError(f"cannot print {expr} as {self.target}: {exc}".split("\nSet the printer")[0]) from exc

    # ---- names: no silent renames
    def _print_Symbol(self, expr):
        if expr in self.symbol_map:
            return self.symbol_map[expr]
        raise CodegenError(f"symbol {expr.name!r} {NO_VARIABLE}")

    _print_Dummy = _print_Symbol

    # ---- numbers: exact round trip or refusal
    def _print_Rational(self, expr):
        p, q = int(expr.p), int(expr.q)
        if abs(p) > EXACT_INT or abs(q) > EXACT_INT:
            raise CodegenError(f"the rational {expr} has no exact double numerator/denominator")
        return f"{self.literal(p)}/{self.literal(q)}"

    def _print_Pi(self, expr):
        return self.literal(math.pi)

    def _print_Exp1(self, expr):
        return self.literal(math.e)

    def _print_Infinity(self, expr):
        raise CodegenError(f"infinity (oo) cannot be printed exactly as {self.target_real} expression")

    _print_NegativeInfinity = _print_Infinity
    _print_ComplexInfinity = _print_Infinity

    def _print_NaN(self, expr):
        raise CodegenError("nan cannot appear in a generated expression")

    def _print_ImaginaryUnit(self, expr):
        raise CodegenError(f"the imaginary unit I cannot be printed as a real {self.target} expression")

    def _print_Mod(self, expr):
        # SymPy's Mod has the sign of the divisor (Python %): x - y floor(x / y)
        # (C's fmod and Ada's rem take the sign of the dividend instead)
        x, y = (self._print(a) for a in expr.args)
        return f"(({x}) - ({y})*{self.floor_call}(({x})/({y})))"

    def _piecewise_otherwise(self, expr):
        """The otherwise branch of a Piecewise; CodegenError when it has none."""
        if expr.args[-1].cond != True:  # noqa: E712 - SymPy truth
            raise CodegenError(f"Piecewise {expr} has no otherwise branch (True condition)")
        return expr.args[-1].expr

    def _print_not_supported(self, expr):
        raise CodegenError(
            f"cannot print {expr} as {self.target} ({type(expr).__name__} has no {self.target} equivalent)"
        )


def _cse(exprs):
    """sympy.cse, with boolean trees (constraints) taken apart first: CSE runs
    on the sides of their relations, and the And/Or/Not/relation skeleton is
    rebuilt unevaluated around the reduced sides.  Rebuilding relations inside
    sympy.cse re-evaluates them, which costs tens of milliseconds each (the
    380 line-of-sight tests of a 20-satellite constellation took 20 s)."""
    def is_tree(e):
        return isinstance(e, (sp.logic.boolalg.BooleanFunction, sp.core.relational.Relational))

    if not any(is_tree(e) for e in exprs):
        return sp.cse(exprs, symbols=sp.numbered_symbols("cse"), optimizations=None)
    sides: list = []

    def collect(e):
        if isinstance(e, sp.core.relational.Relational):
            sides.extend((e.lhs, e.rhs))
        elif isinstance(e, sp.logic.boolalg.BooleanFunction):
            for a in e.args:
                collect(a)
        else:
            sides.append(e)

    for e in exprs:
        collect(e)
    repl, reduced_sides = sp.cse(sides, symbols=sp.numbered_symbols("cse"), optimizations=None)
    it = iter(reduced_sides)

    def rebuild(e):
        if isinstance(e, sp.core.relational.Relational):
            return type(e)(next(it), next(it), evaluate=False)
        if isinstance(e, sp.logic.boolalg.BooleanFunction):
            args = tuple(rebuild(a) for a in e.args)
            obj = sp.Basic.__new__(type(e), *args)
            if isinstance(e, (sp.And, sp.Or)):
                obj._argset = frozenset(args)
            return obj
        return next(it)

    return repl, [rebuild(e) for e in exprs]


class CseBlocks:
    """Blocks of straight-line code over the program's variables.

    ``base_symbols`` maps the time symbol and the nominal signals to their
    spelling in the target; ``printer`` is the target's expression printer
    class (built from a symbol map) and ``temp_prefix`` names the hoisted
    common subexpressions (``c0``, ``C0``...).  ``uses_t`` records whether
    any block read the time.
    """

    printer: type
    temp_prefix: str

    def __init__(self, model, base_symbols: dict):
        self.m = model
        self.base_symbols = base_symbols
        self.uses_t = False

    def check_symbols(self, exprs, what: str):
        for e in exprs:
            for s in sp.sympify(e).free_symbols:
                if s not in self.base_symbols:
                    raise CodegenError(f"{what}: symbol {s.name!r} in {e} {NO_VARIABLE}")

    def reduce(self, exprs, what: str):
        """Common subexpressions of ``exprs`` (sympy.cse): returns ``(temps,
        reduced, printer)`` with ``temps`` the ``(name, is_boolean, text)`` of
        each temporary in order, ``reduced`` the expressions over them and
        ``printer`` a printer that knows them.  Errors name ``what``."""
        exprs = [sp.sympify(e) for e in exprs]
        self.check_symbols(exprs, what)
        if any(self.m.time_symbol in e.free_symbols for e in exprs):
            self.uses_t = True
        try:
            repl, reduced = _cse(exprs)
        except Exception:  # cse cannot always handle booleans: print as they are
            repl, reduced = [], exprs
        symbols = dict(self.base_symbols)
        temps = []
        for k, (s, e) in enumerate(repl):
            name = f"{self.temp_prefix}{k}"
            temps.append((name, is_boolean(e), self.text(self.printer(symbols), e, what)))
            symbols[s] = name
        return temps, reduced, self.printer(symbols)

    @staticmethod
    def text(printer, expr, what: str) -> str:
        """``printer.doprint(expr)``, its CodegenError prefixed by ``what``."""
        try:
            return printer.doprint(expr)
        except CodegenError as exc:
            raise CodegenError(f"{what}: {exc}") from None
