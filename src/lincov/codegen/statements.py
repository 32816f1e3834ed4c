"""A statement-level code model that both printers print (issue 12).

The parts of a generated program that are the same algorithm in C and in Ada
(the block-diagonal products of the ``stm`` integrator, the scalar measurement
update) are built once, by :mod:`lincov.codegen.routines`, as trees of the
nodes below, and printed by :class:`CPrinter` (C99) or :class:`AdaPrinter`
(Ada 2012).  The tree fixes the arithmetic, operation by operation, so the two
programs compute the same numbers in the same order.

Indices are *logical*: counted from 0, as in the thesis's equations and in the
code model.  An index expression :class:`Ix` is ``base + offset`` where the
base is nothing (a constant), a loop or index variable, a named count such as
``N``, or an entry of an *index table* (a table whose entries are indices,
such as ``comp_member``).  C spells indices as they are; the Ada printer counts
them from 1: its loop and index variables and its index tables hold the
logical value + 1, and it adds 1 to constants and counts.  Loops run over
``lo <= v < hi``, C's ``for (v = lo; v < hi; ++v)`` and Ada's
``for V in lo + 1 .. hi loop``.

Names are the C spellings; the Ada printer capitalizes each word
(``comp_first`` -> ``Comp_First``) unless told otherwise (``ada_names``).
"""
from __future__ import annotations

from dataclasses import dataclass, field


# --------------------------------------------------------------------------
# Index expressions
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class IxVar:
    """A loop variable or an index variable (a local holding an index)."""

    name: str


@dataclass(frozen=True)
class Count:
    """A named number of things (``N``): as an index, one past the last."""

    name: str


@dataclass(frozen=True)
class Lookup:
    """Entry ``index`` of the index table ``table``."""

    table: str
    index: "Ix"


@dataclass(frozen=True)
class Ix:
    """``base + offset``: an index (logical, from 0)."""

    base: IxVar | Count | Lookup | None = None
    offset: int = 0

    def __add__(self, k: int) -> "Ix":
        return Ix(self.base, self.offset + k)


def ix(x) -> Ix:
    """An :class:`Ix` from an int, a variable, a count, a lookup or an Ix."""
    if isinstance(x, Ix):
        return x
    if isinstance(x, int):
        return Ix(None, x)
    return Ix(x, 0)


# --------------------------------------------------------------------------
# Real and boolean expressions
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Var:
    """A real scalar variable or parameter."""

    name: str


@dataclass(frozen=True)
class Ref:
    """Element ``indices`` of the real array ``array`` (a vector or a matrix)."""

    array: str
    indices: tuple[Ix, ...]


@dataclass(frozen=True)
class Lit:
    value: float


@dataclass(frozen=True)
class Bin:
    """``a op b``, op one of ``+ - * /``; printed with the parentheses its tree needs."""

    op: str
    a: object
    b: object


@dataclass(frozen=True)
class Fn:
    """A function of reals: ``sqrt``, ``abs``, ``pow``, ``scale`` (x 2^k), ``isfinite``,
    or a routine of the program (by name)."""

    name: str
    args: tuple


@dataclass(frozen=True)
class Cmp:
    """``a op b``, op one of ``> >= < <= == !=``."""

    op: str
    a: object
    b: object


@dataclass(frozen=True)
class Logic:
    """``a and b`` / ``a or b`` (short-circuit) or ``not a`` (b None)."""

    op: str
    a: object
    b: object = None


@dataclass(frozen=True)
class Cond:
    """``then if cond else orelse`` as an expression."""

    cond: object
    then: object
    orelse: object


@dataclass(frozen=True)
class BoolVar:
    name: str


@dataclass(frozen=True)
class BoolLit:
    value: bool


@dataclass(frozen=True)
class Name:
    """An array (or another entity) passed by its name, as a call argument."""

    name: str


@dataclass(frozen=True)
class Int:
    """An integer that is not an index (a stage number, a count), as a call argument."""

    value: int


@dataclass(frozen=True)
class Counter:
    """An integer variable that is not an index (the same value in every target):
    an iteration count, a scaling exponent."""

    name: str


@dataclass(frozen=True)
class Real:
    """``counter + offset`` as a real."""

    counter: Counter
    offset: int = 0


@dataclass(frozen=True)
class IxEq:
    """Two indices equal (a boolean)."""

    a: "Ix"
    b: "Ix"


# --------------------------------------------------------------------------
# Statements
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class Assign:
    """``target := value`` (target a Var, Ref or BoolVar)."""

    target: object
    value: object


@dataclass(frozen=True)
class SetIndex:
    """``var := value`` for an index variable."""

    var: IxVar
    value: Ix


@dataclass(frozen=True)
class For:
    """``for var in lo <= var < hi``, ascending (descending when ``reverse``)."""

    var: IxVar
    lo: Ix
    hi: Ix
    body: tuple
    reverse: bool = False


@dataclass(frozen=True)
class If:
    cond: object
    then: tuple
    orelse: tuple = ()


@dataclass(frozen=True)
class Return:
    value: object


@dataclass(frozen=True)
class Count_For:
    """``for var = lo .. hi`` over counters (both bounds included), descending when ``reverse``."""

    var: Counter
    lo: object  # int or Counter
    hi: object
    body: tuple
    reverse: bool = False


@dataclass(frozen=True)
class While:
    cond: object
    body: tuple


@dataclass(frozen=True)
class Increment:
    """``counter := counter + 1``."""

    var: Counter


@dataclass(frozen=True)
class Copy:
    """``dst := src`` for whole N x N matrices; ``src`` None: ``dst := 0``."""

    dst: str
    src: str | None = None


@dataclass(frozen=True)
class Call:
    """A procedure call statement ``name(args)``; a trailing comment optional."""

    name: str
    args: tuple = ()
    comment: str = ""


@dataclass(frozen=True)
class Comment:
    text: str


@dataclass(frozen=True)
class Param:
    """A parameter: kind ``matrix`` (N x N reals; mode ``in``, ``out`` or
    ``in out``), ``real``, ``reals`` (a vector of reals), ``indices`` (an index
    table) or ``count`` (the length of the array before it: C passes it, Ada
    reads the array's ``'Length``)."""

    name: str
    kind: str
    mode: str = "in"


@dataclass(frozen=True)
class Local:
    """A local: kind ``real``, ``index`` or ``bool``, with an optional initial value."""

    name: str
    kind: str
    init: object = None
    constant: bool = False


@dataclass(frozen=True)
class Function:
    """A routine; ``returns`` None (a procedure) or ``"real"``."""

    name: str
    params: tuple[Param, ...]
    returns: str | None
    locals: tuple[Local, ...]
    body: tuple
    comment: tuple[str, ...] = ()


# --------------------------------------------------------------------------
# Printers
# --------------------------------------------------------------------------
_PREC = {"+": 1, "-": 1, "*": 2, "/": 2}


@dataclass
class _Printer:
    """What both printers share: walking the tree, expression precedence."""

    indent: str = "    "
    literal: object = repr  # float -> target literal
    names: dict = field(default_factory=dict)

    def expr(self, e, outer: int = 0, right: bool = False) -> str:
        if isinstance(e, Bin):
            p = _PREC[e.op]
            text = f"{self.expr(e.a, p)} {e.op} {self.expr(e.b, p, right=True)}"
            need = p < outer or (p == outer and right)  # a right operand of equal precedence keeps its order
            return f"({text})" if need else text
        if isinstance(e, Var):
            return self.name(e.name)
        if isinstance(e, BoolVar):
            return self.name(e.name)
        if isinstance(e, BoolLit):
            return self.boolean(e.value)
        if isinstance(e, Name):
            return self.name(e.name)
        if isinstance(e, Int):
            return str(int(e.value))
        if isinstance(e, Counter):
            return self.name(e.name)
        if isinstance(e, Real):
            return self.real(e)
        if isinstance(e, IxEq):
            return self.ixeq(e)
        if isinstance(e, Ref):
            return self.ref(e)
        if isinstance(e, Lit):
            return self.literal(float(e.value))
        if isinstance(e, Fn):
            return self.fn(e)
        if isinstance(e, Cmp):
            return self.cmp(e)
        if isinstance(e, Logic):
            return self.logic(e)
        if isinstance(e, Cond):
            return self.cond(e)
        raise TypeError(f"not an expression node: {e!r}")

    def name(self, n: str) -> str:
        return n

    def arg(self, a) -> str:
        """A call argument: an index is spelled as an index, anything else as an expression."""
        return self.index(a) if isinstance(a, Ix) else self.expr(a)

    def lines(self, stmts, depth: int) -> list[str]:
        out: list[str] = []
        for s in stmts:
            out.extend(self.stmt(s, depth))
        return out


class CPrinter(_Printer):
    """C99 text of a statement tree."""

    def name(self, n: str) -> str:
        return self.names.get(n, n)

    def index(self, i: Ix) -> str:
        b = i.base
        if b is None:
            return str(i.offset)
        if isinstance(b, Lookup):
            base = f"{self.name(b.table)}[{self.index(b.index)}]"
        else:
            base = self.name(b.name)
        if i.offset == 0:
            return base
        return f"{base} {'+' if i.offset > 0 else '-'} {abs(i.offset)}"

    def ref(self, e: Ref) -> str:
        return self.name(e.array) + "".join(f"[{self.index(i)}]" for i in e.indices)

    @staticmethod
    def boolean(v: bool) -> str:
        return "1" if v else "0"

    def real(self, e: Real) -> str:
        k = self.name(e.counter.name)
        return f"(double){k}" if e.offset == 0 else f"(double)({k} + {e.offset})"

    def ixeq(self, e: IxEq) -> str:
        return f"{self.index(e.a)} == {self.index(e.b)}"

    def fn(self, e: Fn) -> str:
        if e.name == "isfinite":
            return f"isfinite({self.expr(e.args[0])})"
        spelled = {"sqrt": "sqrt", "abs": "fabs", "pow": "pow", "scale": "ldexp"}.get(e.name) or self.name(e.name)
        return f"{spelled}({', '.join(self.expr(a) for a in e.args)})"

    def cmp(self, e: Cmp) -> str:
        return f"{self.expr(e.a, 1)} {e.op} {self.expr(e.b, 1)}"

    def logic(self, e: Logic) -> str:
        if e.op == "not":
            return f"!({self.expr(e.a)})"
        op = {"and": "&&", "or": "||"}[e.op]
        return f"{self.expr(e.a)} {op} {self.expr(e.b)}"

    def cond(self, e: Cond) -> str:  # parenthesized: the conditional operator binds loosest
        return f"({self.expr(e.cond)} ? {self.expr(e.then)} : {self.expr(e.orelse)})"

    def stmt(self, s, depth: int) -> list[str]:
        pad = self.indent * depth
        if isinstance(s, Assign):
            target = self.expr(s.target)
            v = s.value
            if isinstance(v, Bin) and v.op in "+-" and v.a == s.target and not (
                    isinstance(v.b, Bin) and _PREC[v.b.op] == 1):
                return [f"{pad}{target} {v.op}= {self.expr(v.b, 1, right=True)};"]
            return [f"{pad}{target} = {self.expr(v)};"]
        if isinstance(s, SetIndex):
            return [f"{pad}{self.name(s.var.name)} = {self.index(s.value)};"]
        if isinstance(s, For):
            v = self.name(s.var.name)
            if s.reverse:
                head = f"{pad}for ({v} = {self.index(s.hi + -1)}; {v} >= {self.index(s.lo)}; --{v})"
            else:
                head = f"{pad}for ({v} = {self.index(s.lo)}; {v} < {self.index(s.hi)}; ++{v})"
            body = self.lines(s.body, depth + 1)
            if len(body) == 1 and not isinstance(s.body[0], If):
                return [head, body[0]]
            return [head + " {", *body, f"{pad}}}"]
        if isinstance(s, If):
            out = [f"{pad}if ({self.expr(s.cond)}) {{", *self.lines(s.then, depth + 1)]
            if s.orelse:
                out += [f"{pad}}} else {{", *self.lines(s.orelse, depth + 1)]
            return out + [f"{pad}}}"]
        if isinstance(s, Return):
            return [f"{pad}return {self.expr(s.value)};"]
        if isinstance(s, Call):
            note = f" /* {s.comment} */" if s.comment else ""
            return [f"{pad}{self.name(s.name)}({', '.join(self.arg(a) for a in s.args)});{note}"]
        if isinstance(s, Copy):
            d = self.name(s.dst)
            if s.src is None:
                return [f"{pad}memset({d}, 0, sizeof {d});"]
            return [f"{pad}memcpy({d}, {self.name(s.src)}, sizeof {d});"]
        if isinstance(s, Increment):
            return [f"{pad}++{self.name(s.var.name)};"]
        if isinstance(s, (While, Count_For)):
            if isinstance(s, While):
                head = f"{pad}while ({self.expr(s.cond)})"
            else:
                v, lo, hi = self.name(s.var.name), self.expr(_count(s.lo)), self.expr(_count(s.hi))
                head = (f"{pad}for ({v} = {hi}; {v} >= {lo}; --{v})" if s.reverse
                        else f"{pad}for ({v} = {lo}; {v} <= {hi}; ++{v})")
            body = self.lines(s.body, depth + 1)
            if len(body) == 1 and not isinstance(s.body[0], If):
                return [head, body[0]]
            return [head + " {", *body, f"{pad}}}"]
        if isinstance(s, Comment):
            return [f"{pad}/* {s.text} */"]
        raise TypeError(f"not a statement node: {s!r}")

    def function(self, f: Function) -> list[str]:
        params = []
        for p in f.params:
            n = self.name(p.name)
            params.append({
                "matrix": f"double (*{n})[N]",
                "real": f"double {n}",
                "reals": f"const double *{n}",
                "indices": f"const int *{n}",
                "count": f"int {n}",
            }[p.kind])
        out = [f"/* {c} */" if k == 0 else f" * {c} */" for k, c in enumerate(f.comment[:1])]
        if len(f.comment) > 1:
            out = [f"/* {f.comment[0]}"] + [f" * {c}" for c in f.comment[1:-1]] + [f" * {f.comment[-1]} */"]
        ret = "double" if f.returns == "real" else "void"
        out.append(f"static {ret} {self.name(f.name)}({', '.join(params) or 'void'})")
        out.append("{")
        pad = self.indent
        loop_vars = sorted({v for v in _loop_vars(f.body)} - {lo.name for lo in f.locals}, key=_var_order)
        ints = [self.name(v) for v in loop_vars]
        ints += [self.name(v) for v in sorted(_counter_vars(f.body) - set(loop_vars))]
        if ints:
            out.append(f"{pad}int {', '.join(ints)};")
        for lo in f.locals:
            ctype = {"real": "double", "index": "int", "bool": "int", "count": "int"}[lo.kind]
            init = "" if lo.init is None else f" = {self.expr(lo.init) if lo.kind != 'index' else self.index(lo.init)}"
            out.append(f"{pad}{'const ' if lo.constant else ''}{ctype} {self.name(lo.name)}{init};")
        out.extend(self.lines(f.body, 1))
        out.append("}")
        return out


def _var_order(v: str):
    return (len(v), v)


def _count(x):
    return Int(x) if isinstance(x, int) else x


def _counter_vars(stmts) -> set[str]:
    """The counters that Count_For loops declare (C declares them; Ada's loops do)."""
    out: set[str] = set()
    for s in stmts:
        if isinstance(s, Count_For):
            out.add(s.var.name)
        for sub in ("body", "then", "orelse"):
            if hasattr(s, sub):
                out |= _counter_vars(getattr(s, sub))
    return out


def _loop_vars(stmts) -> set[str]:
    out: set[str] = set()
    for s in stmts:
        if isinstance(s, For):
            out.add(s.var.name)
            out |= _loop_vars(s.body)
        elif isinstance(s, If):
            out |= _loop_vars(s.then) | _loop_vars(s.orelse)
        elif isinstance(s, (While, Count_For)):
            out |= _loop_vars(s.body)
    return out


class AdaPrinter(_Printer):
    """Ada 2012 text of a statement tree (1-based indices, see the module docstring)."""

    def name(self, n: str) -> str:
        if n in self.names:
            return self.names[n]
        return "_".join(w[:1].upper() + w[1:] for w in n.split("_"))

    def _rep(self, i: Ix) -> tuple[str | None, int]:
        """The Ada (1-based) value of ``i`` as (text of its base or None, constant)."""
        b = i.base
        if b is None:
            return None, i.offset + 1
        if isinstance(b, Count):
            return self.name(b.name), i.offset + 1
        if isinstance(b, Lookup):
            return f"{self.name(b.table)} ({self.index(b.index)})", i.offset
        return self.name(b.name), i.offset

    @staticmethod
    def _join(base: str | None, k: int) -> str:
        if base is None:
            return str(k)
        if k == 0:
            return base
        return f"{base} {'+' if k > 0 else '-'} {abs(k)}"

    def index(self, i: Ix, shift: int = 0) -> str:
        base, k = self._rep(i)
        return self._join(base, k + shift)

    def ref(self, e: Ref) -> str:
        return f"{self.name(e.array)} ({', '.join(self.index(i) for i in e.indices)})"

    @staticmethod
    def boolean(v: bool) -> str:
        return "True" if v else "False"

    def real(self, e: Real) -> str:
        k = self.name(e.counter.name)
        return f"Long_Float ({k})" if e.offset == 0 else f"Long_Float ({k} + {e.offset})"

    def ixeq(self, e: IxEq) -> str:
        return f"{self.index(e.a)} = {self.index(e.b)}"

    def fn(self, e: Fn) -> str:
        if e.name == "abs":
            return f"abs ({self.expr(e.args[0])})"
        if e.name == "pow":
            return f"{self.expr(e.args[0], 3)} ** {self.expr(e.args[1], 3)}"
        if e.name == "scale":
            return f"Long_Float'Scaling ({self.expr(e.args[0])}, {self.expr(e.args[1])})"
        if e.name == "isfinite":  # for a value that is >= 0 or NaN (a norm), as C's isfinite
            return f"{self.expr(e.args[0], 1)} <= Long_Float'Last"
        spelled = "Sqrt" if e.name == "sqrt" else self.name(e.name)
        return f"{spelled} ({', '.join(self.expr(a) for a in e.args)})"

    def cmp(self, e: Cmp) -> str:
        op = {"==": "=", "!=": "/="}.get(e.op, e.op)
        return f"{self.expr(e.a, 1)} {op} {self.expr(e.b, 1)}"

    def logic(self, e: Logic) -> str:
        if e.op == "not":
            return f"not ({self.expr(e.a)})"
        op = {"and": "and then", "or": "or else"}[e.op]
        return f"{self.expr(e.a)} {op} {self.expr(e.b)}"

    def cond(self, e: Cond) -> str:
        return f"(if {self.expr(e.cond)} then {self.expr(e.then)} else {self.expr(e.orelse)})"

    def stmt(self, s, depth: int) -> list[str]:
        pad = self.indent * depth
        if isinstance(s, Assign):
            return [f"{pad}{self.expr(s.target)} := {self.expr(s.value)};"]
        if isinstance(s, SetIndex):
            return [f"{pad}{self.name(s.var.name)} := {self.index(s.value)};"]
        if isinstance(s, For):
            v = self.name(s.var.name)
            return [f"{pad}for {v} in {'reverse ' if s.reverse else ''}{self.index(s.lo)} .. {self.index(s.hi, -1)} loop",
                    *self.lines(s.body, depth + 1), f"{pad}end loop;"]
        if isinstance(s, If):
            out = [f"{pad}if {self.expr(s.cond)} then", *self.lines(s.then, depth + 1)]
            if s.orelse:
                out += [f"{pad}else", *self.lines(s.orelse, depth + 1)]
            return out + [f"{pad}end if;"]
        if isinstance(s, Return):
            return [f"{pad}return {self.expr(s.value)};"]
        if isinstance(s, Call):
            note = f"  --  {s.comment}" if s.comment else ""
            args = f" ({', '.join(self.arg(a) for a in s.args)})" if s.args else ""
            return [f"{pad}{self.name(s.name)}{args};{note}"]
        if isinstance(s, Copy):
            return [f"{pad}{self.name(s.dst)} := {self.name(s.src) if s.src else 'Zero_N'};"]
        if isinstance(s, Increment):
            v = self.name(s.var.name)
            return [f"{pad}{v} := {v} + 1;"]
        if isinstance(s, While):
            return [f"{pad}while {self.expr(s.cond)} loop", *self.lines(s.body, depth + 1), f"{pad}end loop;"]
        if isinstance(s, Count_For):
            v, lo, hi = self.name(s.var.name), self.expr(_count(s.lo)), self.expr(_count(s.hi))
            return [f"{pad}for {v} in {'reverse ' if s.reverse else ''}{lo} .. {hi} loop",
                    *self.lines(s.body, depth + 1), f"{pad}end loop;"]
        if isinstance(s, Comment):
            return [f"{pad}--  {s.text}"]
        raise TypeError(f"not a statement node: {s!r}")

    def function(self, f: Function, depth: int = 1) -> list[str]:
        pad = self.indent * depth
        groups: list[list] = []  # consecutive parameters of one kind and mode share a declaration
        for p in f.params:
            if p.kind == "count":  # an array's length is its 'Length in Ada (ada_names maps the count)
                continue
            typ = {"matrix": "Matrix_N", "real": "Long_Float", "reals": "Real_Array", "indices": "Index_Array"}[p.kind]
            mode = "" if p.mode == "in" else f"{p.mode} "
            if groups and groups[-1][1] == (mode, typ):
                groups[-1][0].append(self.name(p.name))
            else:
                groups.append([[self.name(p.name)], (mode, typ)])
        params = "; ".join(f"{', '.join(ns)} : {mode}{typ}" for ns, (mode, typ) in groups)
        head = f"function {self.name(f.name)}" if f.returns else f"procedure {self.name(f.name)}"
        sig = f"{head} ({params})" if params else head
        if f.returns:
            sig += " return Long_Float"
        out = [f"{pad}--  {c}" for c in f.comment]
        out.append(f"{pad}{sig} is")
        inner = self.indent * (depth + 1)
        for lo in f.locals:
            typ = {"real": "Long_Float", "index": "Positive", "bool": "Boolean", "count": "Natural"}[lo.kind]
            init = "" if lo.init is None else f" := {self.expr(lo.init) if lo.kind != 'index' else self.index(lo.init)}"
            out.append(f"{inner}{self.name(lo.name)} : {'constant ' if lo.constant else ''}{typ}{init};")
        out.append(f"{pad}begin")
        out.extend(self.lines(f.body, depth + 1))
        out.append(f"{pad}end {self.name(f.name)};")
        return out
