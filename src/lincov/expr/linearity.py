"""Linearity in the error states: ``value = A * symbols + rest``.

Rates and ``velocity_error`` (LANGUAGE.md section 5) must be linear in the
error terms, so the formulation can read the dynamics matrix F off them
(thesis 2.2.1: de/dt = F e + G u).  Measurement models are linearized
instead: their sensitivity is the Jacobian (thesis 2.2.2, b = dh/dx).
"""
from __future__ import annotations

from typing import Sequence

import sympy as sp

from .errors import ExprError
from .shapes import describe, is_scalar, is_vector


def _components(value: object, what: str) -> list[sp.Expr]:
    if is_scalar(value):
        return [value]
    if is_vector(value):
        return list(value)
    raise ExprError(f"{what} must be a scalar or a 3-vector, got {describe(value)}", 0)


def _affine_split(expr: sp.Expr, symbols: Sequence[sp.Symbol]) -> tuple[list[sp.Expr], sp.Expr] | None:
    """(coefficients, rest) with expr == sum(c_j s_j) + rest, all free of ``symbols``; None if
    there is no such split (expr is not affine in the symbols)."""
    wanted = set(symbols)
    free = expr.free_symbols
    if not free & wanted:
        return [sp.Integer(0)] * len(symbols), expr
    coeffs = []
    for s in symbols:
        if isinstance(s, sp.Symbol) and s not in free:  # d expr / d s is 0, without building the derivative
            coeffs.append(sp.Integer(0))
            continue
        # A[i, j] = d value_i / d symbol_j, which must not depend on any symbol
        c = sp.diff(expr, s)
        if c.free_symbols & wanted:
            return None
        coeffs.append(c)
    # setting a symbol the expression does not hold to 0 changes nothing: only the others
    rest = expr.subs({s: 0 for s in symbols if not isinstance(s, sp.Symbol) or s in free})
    # a symbol hidden where derivatives do not see it (a Piecewise condition) breaks the identity
    residual = expr - sum((c * s for c, s in zip(coeffs, symbols)), sp.Integer(0)) - rest
    if rest.free_symbols & wanted or residual.free_symbols & wanted or rest.has(sp.zoo, sp.nan):
        return None
    return coeffs, rest


def _offending_term(expr: sp.Expr, symbols: Sequence[sp.Symbol]) -> sp.Expr:
    """The first term of the expanded expression that is not linear in ``symbols``."""
    for term in sp.Add.make_args(sp.expand(expr)):
        if _affine_split(term, symbols) is None:
            return term
    return expr


def linear_coefficients(
    value: object,
    symbols: Sequence[sp.Symbol],
    *,
    what: str = "expression",
    wrt: str = "the error terms",
) -> tuple[sp.ImmutableMatrix, sp.ImmutableMatrix]:
    """Split a scalar or 3-vector ``value`` as ``A * symbols + rest``.

    ``A`` is m x len(symbols) and ``rest`` m x 1 (m = 1 or 3), both free of
    ``symbols``, and ``value == A * Matrix(symbols) + rest`` exactly.  If
    ``value`` is not linear in ``symbols`` raise :class:`ExprError` naming the
    offending term: "rate is not linear in the error terms: term clock_drift**2".
    """
    symbols = list(symbols)
    rows = _components(value, what)
    coeffs: list[sp.Expr] = []
    rest: list[sp.Expr] = []
    for e in rows:
        split = _affine_split(e, symbols)
        if split is None:
            term = _offending_term(e, symbols)
            raise ExprError(f"{what} is not linear in {wrt}: term {sp.sstr(term)}", 0,
                            "products, powers and functions of error terms cannot be used here")
        coeffs += split[0]
        rest.append(split[1])
    return (sp.ImmutableMatrix(len(rows), len(symbols), coeffs),
            sp.ImmutableMatrix(len(rows), 1, rest))


def jacobian(value: object, symbols: Sequence[sp.Symbol], *, what: str = "expression") -> sp.ImmutableMatrix:
    """d value / d symbols (m x len(symbols)) for a scalar or 3-vector value
    (the measurement sensitivity b = dh/dx of thesis 2.2.2 when m = 1)."""
    rows = _components(value, what)
    symbols = list(symbols)
    frees = [sp.sympify(e).free_symbols for e in rows]
    return sp.ImmutableMatrix(len(rows), len(symbols),
                              [sp.Integer(0) if isinstance(s, sp.Symbol) and s not in free else sp.diff(e, s)
                               for e, free in zip(rows, frees) for s in symbols])
