"""Turn an expression tree into SymPy, node by node, in a :class:`Scope`.

No ``eval``, no ``exec`` and no ``sympify`` of user text: every SymPy object
is built from the tree.  Shapes are checked at every node (scalar, 3-vector,
3x3 matrix, condition) and every error names the shapes involved.
"""
from __future__ import annotations

import math
from typing import Callable

import sympy as sp

from .errors import ExprError
from .nodes import BoolOp, Binary, Call, Compare, Index, Name, Node, Not, Num, Unary, VectorLit
from .scope import Scope
from .shapes import describe, is_column, is_condition, is_matrix, is_scalar, is_vector

Value = object


def to_sympy(node: Node, scope: Scope) -> Value:
    """The SymPy value of ``node`` in ``scope``: a scalar ``Expr``, a 3x1 or
    3x3 ``ImmutableMatrix``, or a SymPy boolean.  Raises :class:`ExprError`."""
    try:
        return _Builder(scope).value(node)
    except _SpecialFormFailure as failure:
        raise failure.original  # the caller's own special form failed: its exception, untouched
    except RecursionError:
        raise ExprError("expression nested too deeply", getattr(node, "offset", 0)) from None


class _SpecialFormFailure(Exception):
    """Carries an exception raised by a caller's special form past the
    SymPy-failure handling, so the caller sees its own exception."""

    def __init__(self, original: BaseException) -> None:
        super().__init__(str(original))
        self.original = original


# --------------------------------------------------------------- helpers
def _did_you_mean(word: str, candidates: list[str]) -> str | None:
    import difflib  # only for a diagnostic

    close = difflib.get_close_matches(word, candidates, n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None


def _vec(items: list) -> sp.ImmutableMatrix:
    return sp.ImmutableMatrix(3, 1, items)


def skew(v: sp.MatrixBase) -> sp.ImmutableMatrix:
    """The cross-product matrix M_x(V) of thesis 3.1:
    [[0, -Vz, Vy], [Vz, 0, -Vx], [-Vy, Vx, 0]], so M_x(a) b = a x b."""
    x, y, z = v[0], v[1], v[2]
    return sp.ImmutableMatrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def diag3(v: sp.MatrixBase) -> sp.ImmutableMatrix:
    """M_diag(V) of thesis 3.1: the diagonal matrix of V's components."""
    return sp.ImmutableMatrix([[v[0], 0, 0], [0, v[1], 0], [0, 0, v[2]]])


def _norm(v: sp.MatrixBase) -> sp.Expr:
    # |v| = sqrt(vx^2 + vy^2 + vz^2)
    return sp.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)


def _elementwise(f: Callable, *mats):
    m0 = mats[0]
    return sp.ImmutableMatrix(m0.rows, m0.cols, [f(*(m[i] for m in mats)) for i in range(len(m0))])


def _exact_power_too_big(a: sp.Rational, b: sp.Rational) -> bool:
    digits = max(len(str(abs(a.p))), len(str(a.q)))
    if b.is_Integer:
        return abs(int(b)) * digits > 300
    return digits > 12 or abs(b.p) > 64


class _Fn:
    """A built-in function: its signature text, argument count range and body."""

    def __init__(self, signature: str, nmin: int, nmax: int | None, body: Callable) -> None:
        self.signature = signature
        self.nmin = nmin
        self.nmax = nmax
        self.body = body

    def count_text(self) -> str:
        if self.nmax is None:
            return f"at least {self.nmin} arguments"
        if self.nmin == self.nmax:
            return f"{self.nmin} argument" + ("" if self.nmin == 1 else "s")
        return f"{self.nmin} or {self.nmax} arguments"


#: names that are special forms of some contexts (frames, analysis variables):
#: they work only where the caller's Scope provides them
SPECIAL_NAMES = ("dcm", "sigma", "var", "cov", "corr", "residual_sigma", "body", "ric", "enu",
                 "body_fixed", "inertial")


class _Builder:
    def __init__(self, scope: Scope) -> None:
        self.scope = scope

    # ---------------------------------------------------------------- nodes
    def value(self, node: Node) -> Value:
        try:
            method = getattr(self, "_" + type(node).__name__)
            return method(node)
        except ExprError:
            raise
        except RecursionError:
            raise
        except (TypeError, ValueError, ArithmeticError, AttributeError, NotImplementedError,
                IndexError, KeyError) as exc:
            raise ExprError(f"cannot compute this expression: {exc}", node.offset, end=node.end) from None

    def _Num(self, node: Num) -> Value:
        if isinstance(node.value, int):
            if abs(node.value) >= 2**1024:  # no double holds it (IEEE 754 binary64 max ~1.8e308)
                raise ExprError("number out of range", node.offset, end=node.end)
            return sp.Integer(node.value)
        if math.isinf(node.value) or math.isnan(node.value):
            raise ExprError("number out of range", node.offset, end=node.end)
        return sp.Float(node.value)

    def _Name(self, node: Name) -> Value:
        scope = self.scope
        if node.dotted in scope.values:
            return scope.values[node.dotted]
        if node.dotted == "pi":
            return sp.pi
        reason = getattr(scope, "unavailable", {}).get(node.dotted)
        if reason is not None:
            raise ExprError(f"'{node.dotted}' cannot be used in {scope.context}", node.offset, reason,
                            end=node.end)
        if node.dotted in _FUNCTIONS or node.dotted in scope.special:
            sig = _FUNCTIONS[node.dotted].signature if node.dotted in _FUNCTIONS else f"{node.dotted}(...)"
            raise ExprError(f"'{node.dotted}' is a function", node.offset, f"call it as {sig}", end=node.end)
        raise ExprError(f"unknown name '{node.dotted}' in {scope.context}", node.offset,
                        _did_you_mean(node.dotted, scope.names()), end=node.end)

    def _Index(self, node: Index) -> Value:
        base = self.value(node.base)
        if is_vector(base):
            if node.k > 2:
                raise ExprError(f"component index {node.k} is out of range for a 3-vector", node.offset,
                                "components are 0, 1 and 2", end=node.end)
            return base[node.k]
        if is_matrix(base):
            if node.k >= base.rows:
                kind = "component" if base.cols == 1 and not isinstance(node.base, Index) else "row"
                raise ExprError(f"{kind} index {node.k} is out of range for {describe(base)}", node.offset,
                                end=node.end)
            if base.cols == 1 and (base.rows > 1 or isinstance(node.base, Index)):
                # a column (a row of E, F or Q, taken as a column): its component is a
                # scalar, as for a 3-vector, so E[1][4] + 1 adds scalars.  A 1x1 E
                # (one state) keeps E[0] as its row and E[0][0] as the scalar.
                return base[node.k, 0]
            return sp.ImmutableMatrix(base.row(node.k).T)
        raise ExprError(f"cannot take component [{node.k}] of {describe(base)}", node.offset, end=node.end)

    def _Unary(self, node: Unary) -> Value:
        x = self.value(node.x)
        if is_condition(x):
            raise ExprError(f"cannot apply '{node.op}' to a condition", node.offset, "use 'not'",
                            end=node.end)
        if node.op == "+":
            return x
        return sp.ImmutableMatrix(-x) if isinstance(x, sp.MatrixBase) else -x

    def _Binary(self, node: Binary) -> Value:
        a = self.value(node.a)
        b = self.value(node.b)
        op = node.op
        at = node.op_offset

        def err(message: str, hint: str | None = None) -> ExprError:
            return ExprError(message, at, hint, end=at + 1)

        if is_condition(a) or is_condition(b):
            verb = {"+": "add", "-": "subtract", "*": "multiply", "/": "divide", "^": "raise"}[op]
            raise err(f"cannot {verb} {describe(a)} and {describe(b)}",
                      "a condition is true or false; use if(cond, a, b) to choose a value")
        if op in "+-":
            if is_scalar(a) and is_scalar(b):
                return a + b if op == "+" else a - b
            if isinstance(a, sp.MatrixBase) and isinstance(b, sp.MatrixBase) and a.shape == b.shape:
                return sp.ImmutableMatrix(a + b if op == "+" else a - b)
            if op == "+":
                raise err(f"cannot add {describe(a)} and {describe(b)}")
            raise err(f"cannot subtract {describe(b)} from {describe(a)}")
        if op == "*":
            if is_scalar(a) and is_scalar(b):
                return a * b
            if is_scalar(a):
                return sp.ImmutableMatrix(b * a)
            if is_scalar(b):
                return sp.ImmutableMatrix(a * b)
            if is_vector(a) and is_vector(b):
                raise err("'*' between a 3-vector and a 3-vector is not defined", "use dot() or cross()")
            if is_column(a) and is_column(b):
                raise err(f"'*' between {describe(a)} and {describe(b)} is not defined", "multiply components x[0] * y[0]")
            if not is_vector(a) and a.cols == b.rows:
                return sp.ImmutableMatrix(a * b)
            hint = "write the matrix first: M * v" if is_vector(a) and is_matrix(b) else None
            raise err(f"'*' between {describe(a)} and {describe(b)} is not defined", hint)
        if op == "/":
            if not is_scalar(b):
                raise err(f"'/' divides by a scalar only, got {describe(a)} / {describe(b)}")
            if b.is_zero:
                raise err("division by zero")
            return a / b if is_scalar(a) else sp.ImmutableMatrix(a / b)
        # op == "^": scalar ** scalar only
        if not (is_scalar(a) and is_scalar(b)):
            raise err(f"'^' takes a scalar base and a scalar exponent, got {describe(a)} ^ {describe(b)}")
        if a.is_zero and b.is_negative:
            raise err("division by zero: 0 raised to a negative power")
        if a.is_Rational and b.is_Rational and not a.is_zero and _exact_power_too_big(a, b):
            # an exact power this large is of no use to a navigation model (and slow):
            # evaluate it in floating point
            return sp.Float(a) ** b
        return a ** b

    def _Compare(self, node: Compare) -> Value:
        a = self.value(node.a)
        b = self.value(node.b)
        if not (is_scalar(a) and is_scalar(b)):
            raise ExprError(f"'{node.op}' compares scalars, got {describe(a)} and {describe(b)}",
                            node.op_offset, "compare components x[0] or norms norm(x)",
                            end=node.op_offset + len(node.op))
        rel = {"<": sp.Lt, "<=": sp.Le, ">": sp.Gt, ">=": sp.Ge, "==": sp.Eq, "!=": sp.Ne}[node.op]
        return rel(a, b)

    def _BoolOp(self, node: BoolOp) -> Value:
        a = self.value(node.a)
        b = self.value(node.b)
        for side in (a, b):
            if not is_condition(side):
                raise ExprError(f"'{node.op}' joins conditions, got {describe(a)} and {describe(b)}",
                                node.op_offset, "write a comparison such as x > 0",
                                end=node.op_offset + len(node.op))
        return sp.And(a, b) if node.op == "and" else sp.Or(a, b)

    def _Not(self, node: Not) -> Value:
        x = self.value(node.x)
        if not is_condition(x):
            raise ExprError(f"'not' takes a condition, got {describe(x)}", node.offset,
                            "write a comparison such as x > 0", end=node.offset + 3)
        return sp.Not(x)

    def _VectorLit(self, node: VectorLit) -> Value:
        # [a, b, c] is a 3-vector; [a, b] or [p1, p2, p3, p4] an n-vector (the components
        # of a vector measurement); a literal of n equal-length vectors is an n x m matrix
        # (its rows): [[a, b], [b, a]] is 2x2, three 3-vectors make a 3x3 matrix
        if len(node.items) < 2:
            raise ExprError(f"a vector literal has at least 2 components, got {len(node.items)}", node.offset,
                            "a single value is a scalar: write it without brackets", end=node.end)
        items = [self.value(item) for item in node.items]
        if all(is_scalar(x) for x in items):
            return sp.ImmutableMatrix(len(items), 1, items)
        if all(is_column(x) for x in items):  # rows of a matrix
            m = items[0].rows
            for item, x in zip(node.items, items):
                if x.rows != m:
                    raise ExprError(f"the rows of a matrix literal have one length, got {describe(items[0])} "
                                    f"and {describe(x)}", item.offset, "write every row with the same number of entries",
                                    end=item.end)
            return sp.ImmutableMatrix([list(r) for r in items])
        for item, x in zip(node.items, items):
            if not is_scalar(x):
                raise ExprError(f"vector literal components are scalars, got {describe(x)}", item.offset,
                                "vectors of one length [a, b, c] make the rows of a matrix", end=item.end)
        raise ExprError("bad vector literal", node.offset)  # pragma: no cover

    def _Call(self, node: Call) -> Value:
        scope = self.scope
        if node.func in scope.special:
            try:
                return scope.special[node.func](node.args, dict(node.kwargs), node.offset)
            except ExprError:
                raise
            except Exception as exc:
                raise _SpecialFormFailure(exc) from exc
        fn = _FUNCTIONS.get(node.func)
        if fn is None:
            if node.func in SPECIAL_NAMES:
                raise ExprError(f"{node.func}() cannot be used in {scope.context}", node.offset, end=node.end)
            if node.func in scope.values:
                raise ExprError(f"'{node.func}' is a value, not a function", node.offset,
                                "use '*' to multiply", end=node.end)
            raise ExprError(f"unknown function '{node.func}' in {scope.context}", node.offset,
                            _did_you_mean(node.func, sorted(set(_FUNCTIONS) | set(scope.special))),
                            end=node.end)
        if node.kwargs:
            key, value = node.kwargs[0]
            raise ExprError(f"{node.func}() takes no keyword arguments (got {key}=)", value.offset,
                            f"call it as {fn.signature}", end=value.end)
        n = len(node.args)
        if n < fn.nmin or (fn.nmax is not None and n > fn.nmax):
            got = f"{n} argument" + ("" if n == 1 else "s")
            raise ExprError(f"{node.func}() takes {fn.count_text()}: {fn.signature}; got {got}", node.offset,
                            end=node.end)
        values = [self.value(a) for a in node.args]
        return fn.body(_Args(node, values))


class _Args:
    """The evaluated arguments of one call, with checks that point at the argument."""

    def __init__(self, node: Call, values: list) -> None:
        self.node = node
        self.values = values

    def _fail(self, i: int, wanted: str) -> ExprError:
        arg = self.node.args[i]
        return ExprError(f"{self.node.func}() takes {wanted}, got {describe(self.values[i])}", arg.offset,
                         end=arg.end)

    def scalar(self, i: int) -> sp.Expr:
        if not is_scalar(self.values[i]):
            raise self._fail(i, "a scalar")
        return self.values[i]

    def vector(self, i: int) -> sp.ImmutableMatrix:
        if not is_vector(self.values[i]):
            raise self._fail(i, "a 3-vector")
        return self.values[i]

    def matrix3(self, i: int) -> sp.ImmutableMatrix:
        v = self.values[i]
        if not (is_matrix(v) and v.shape == (3, 3)):
            raise self._fail(i, "a 3x3 matrix")
        return v

    def square(self, i: int) -> sp.ImmutableMatrix:
        v = self.values[i]
        if not (is_matrix(v) and v.rows == v.cols):
            raise self._fail(i, "a square matrix")
        return v

    def condition(self, i: int) -> object:
        if not is_condition(self.values[i]):
            raise self._fail(i, "a condition as its first argument")
        return self.values[i]


def _scalar1(f: Callable) -> Callable:
    return lambda a: f(a.scalar(0))


def _scalars(f: Callable) -> Callable:
    return lambda a: f(*[a.scalar(i) for i in range(len(a.values))])


def _cross(a: _Args) -> Value:
    if len(a.values) == 1:
        return skew(a.vector(0))  # thesis 3.1 M_x(V)
    u, w = a.vector(0), a.vector(1)
    return sp.ImmutableMatrix(u.cross(w))


def _unit(a: _Args) -> Value:
    v = a.vector(0)
    n = _norm(v)
    if n.is_zero:
        raise ExprError("unit() of a zero vector", a.node.args[0].offset, end=a.node.args[0].end)
    return sp.ImmutableMatrix(v / n)


def _transpose(a: _Args) -> Value:
    v = a.values[0]
    if is_vector(v):
        raise a._fail(0, "a matrix")
    if not is_matrix(v):
        raise a._fail(0, "a matrix")
    return sp.ImmutableMatrix(v.T)


def _eye(a: _Args) -> Value:
    n = a.values[0]
    if not (is_scalar(n) and n == 3):
        arg = a.node.args[0]
        raise ExprError(f"eye() takes the size 3, got {n if is_scalar(n) else describe(n)}", arg.offset,
                        "write eye(3)", end=arg.end)
    return sp.ImmutableMatrix(sp.eye(3))


def _if(a: _Args) -> Value:
    cond = a.condition(0)
    x, y = a.values[1], a.values[2]
    if is_condition(x) and is_condition(y):
        return sp.Or(sp.And(cond, x), sp.And(sp.Not(cond), y))
    if is_scalar(x) and is_scalar(y):
        return sp.Piecewise((x, cond), (y, True))
    if isinstance(x, sp.MatrixBase) and isinstance(y, sp.MatrixBase) and x.shape == y.shape:
        return _elementwise(lambda p, q: sp.Piecewise((p, cond), (q, True)), x, y)
    arg = a.node.args[2]
    raise ExprError(f"if() takes two values of the same shape, got {describe(x)} and {describe(y)}",
                    arg.offset, end=arg.end)


_FUNCTIONS: dict[str, _Fn] = {
    "sqrt": _Fn("sqrt(x)", 1, 1, _scalar1(sp.sqrt)),
    "exp": _Fn("exp(x)", 1, 1, _scalar1(sp.exp)),
    "log": _Fn("log(x)", 1, 1, _scalar1(sp.log)),
    "sin": _Fn("sin(x)", 1, 1, _scalar1(sp.sin)),
    "cos": _Fn("cos(x)", 1, 1, _scalar1(sp.cos)),
    "tan": _Fn("tan(x)", 1, 1, _scalar1(sp.tan)),
    "asin": _Fn("asin(x)", 1, 1, _scalar1(sp.asin)),
    "acos": _Fn("acos(x)", 1, 1, _scalar1(sp.acos)),
    "atan": _Fn("atan(x)", 1, 1, _scalar1(sp.atan)),
    "atan2": _Fn("atan2(y, x)", 2, 2, _scalars(sp.atan2)),
    "abs": _Fn("abs(x)", 1, 1, _scalar1(sp.Abs)),
    "sign": _Fn("sign(x)", 1, 1, _scalar1(sp.sign)),
    "min": _Fn("min(a, b, ...)", 2, None, _scalars(sp.Min)),
    "max": _Fn("max(a, b, ...)", 2, None, _scalars(sp.Max)),
    "norm": _Fn("norm(v)", 1, 1, lambda a: _norm(a.vector(0))),
    "unit": _Fn("unit(v)", 1, 1, _unit),
    "dot": _Fn("dot(a, b)", 2, 2, lambda a: a.vector(0).dot(a.vector(1))),
    "cross": _Fn("cross(v) or cross(a, b)", 1, 2, _cross),
    "outer": _Fn("outer(a, b)", 2, 2, lambda a: sp.ImmutableMatrix(a.vector(0) * a.vector(1).T)),
    "trace": _Fn("trace(M)", 1, 1, lambda a: a.square(0).trace()),
    "transpose": _Fn("transpose(M)", 1, 1, _transpose),
    "diag": _Fn("diag(v)", 1, 1, lambda a: diag3(a.vector(0))),  # thesis 3.1 M_diag(V)
    "eye": _Fn("eye(3)", 1, 1, _eye),
    "if": _Fn("if(cond, a, b)", 3, 3, _if),
}

#: the built-in function names and their signatures, for documentation and completion
FUNCTIONS: dict[str, str] = {name: fn.signature for name, fn in _FUNCTIONS.items()}
