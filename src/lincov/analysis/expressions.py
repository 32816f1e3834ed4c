"""Output expressions over a Result (LANGUAGE.md section 10, thesis 4.1.3).

An output expression uses every name of LANGUAGE.md section 3 over the
nominal trajectory (``sat1.r``, ``norm(sat1.r - earth.r) - earth.radius``,
``t / 60``) plus the analysis variables

* ``sigma(path, frame=F)`` 1-sigma of an error-state path (a vector in F),
* ``var(path, frame=F)``   its variance,
* ``cov(a, b, frame=F)``   covariance of two error-state paths (scalar, or a
  3x3 matrix for two 3-vectors, each vector turned into F),
* ``corr(a, b, frame=F)``  correlation coefficient(s),
* ``residual_sigma(sensor[, target])`` the prior residual sigma
  sqrt(b' E b) of a sensor's measurements (of that target, or of any): at
  each output time, the last one taken since the previous output time, NaN
  where none was taken.

Analysis variables are special forms of :mod:`lincov.expr`: they read their
arguments as state paths and frames, and return placeholder SymPy symbols
whose per-time values come from the Result.  The whole SymPy value is then
lambdified over NumPy arrays.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from lincov import expr as X
from lincov.model.pairs import path_text
from lincov.results.facts import TIME_TOL, FrameError, MissionFacts
from lincov.results.frames import error_dcm, frame_dcm, parse_frame, rotate_block, validate_frame
from lincov.results.nominal import Nominal
from lincov.results.nominal_scope import NominalScope
from lincov.results.pairs import block_series

ANALYSIS_FORMS = ("sigma", "var", "cov", "corr", "residual_sigma")


class OutputError(ValueError):
    """A bad output expression or a request the results cannot answer.

    ``offset``/``end`` locate the problem in the expression text, when known."""

    def __init__(self, message: str, text: str = "", offset: int | None = None, hint: str = ""):
        self.message = message
        self.text = text
        self.offset = offset
        self.hint = hint
        where = f" in '{text}'" if text else ""
        at = f" (at character {offset + 1})" if offset is not None and text else ""
        super().__init__(f"{message}{where}{at}" + (f"; {hint}" if hint else ""))

    def __reduce__(self):  # whole across processes (outputs drawn in parallel), not only its text
        return (type(self), (self.message, self.text, self.offset, self.hint))


def _text_and_tree(expr):
    """(text, tree) of a string, a spec Expr or an expression node."""
    if isinstance(expr, str):
        try:
            return expr, X.parse(expr)
        except X.ExprError as exc:
            raise OutputError(exc.message, expr, exc.offset, exc.hint or "") from None
    if hasattr(expr, "tree") and hasattr(expr, "text"):
        return expr.text, expr.tree
    if isinstance(expr, X.Node):
        return X.to_text(expr), expr
    raise TypeError(f"an output expression is text or an Expr, not {type(expr).__name__}")


def facts_for(result, source=None) -> MissionFacts:
    """The mission facts: from ``source`` (Problem, Mission, MissionFacts) or the
    Result's attribute.  Facts of a Problem that does not carry its mission's
    constants (``meta["constants"]``) take them from its mission file, when
    that file is still the one the run was made from (same SHA-256)."""
    facts = MissionFacts.of(result if source is None else source)
    if not facts.has_constants and facts.source:
        # the same mission only: its file hash must be the run's
        sha = getattr(source, "spec_sha256", "") if source is not None else result.attrs.get("spec_sha256", "")
        mission = mission_of(facts.source)
        if mission is not None and (not sha or mission.spec_sha256 == sha):
            return MissionFacts.from_mission(mission)
    return facts


def mission_of(path: str):
    """The Mission of a mission file, read once per file version (None when it cannot be read)."""
    import os

    try:
        stamp = os.stat(path).st_mtime_ns
    except OSError:
        return None
    return _mission_cached(str(path), stamp)


@lru_cache(maxsize=16)
def _mission_cached(path: str, stamp: int):
    from lincov.spec.load import load

    try:
        return load(path)
    except Exception:  # valid when formulated; if it changed since, go without its constants
        return None


class AnalysisScope(NominalScope):
    """A :class:`NominalScope` plus the analysis variables of a Result."""

    def __init__(self, result, facts: MissionFacts, default_frame=None):
        super().__init__(Nominal(result, facts))
        self.result = result
        self.default_frame = default_frame
        self.unavailable_names: dict[str, str] = {}

    # ------------------------------------------------------------ helpers
    def _path(self, node, func: str) -> tuple[str, list[int]]:
        path = path_text(node)
        if path is None:
            raise X.ExprError(f"{func}() takes an error-state path such as sat1.r or sat1.r[0]",
                              getattr(node, "offset", 0), end=getattr(node, "end", None))
        try:
            return path, self.result.indices(path)
        except KeyError:
            groups = sorted({s.split("[")[0] for s in self.result.states})
            raise X.ExprError(f"{func}(): no error state '{path}'", node.offset,
                              _did_you_mean(path, groups), end=node.end) from None

    def _frame_kw(self, kwargs: dict, func: str, offset: int):
        for key in kwargs:
            if key != "frame":
                raise X.ExprError(f"{func}() takes the keyword frame= only (got {key}=)", kwargs[key].offset)
        node = kwargs.get("frame")
        if node is None:
            return self.default_frame
        try:
            kind, _ = validate_frame(self.facts, node) if self.facts.platforms else parse_frame(node)
            if kind != "inertial":
                frame_dcm(self.nominal, node, self.t[:1] if self.t.size else None)
        except FrameError as exc:
            raise X.ExprError(str(exc), node.offset, end=node.end) from None
        return node

    def _rotated_block(self, idx, frame, path):
        C = error_dcm(self.nominal, path, idx, frame, self.t)
        if C is None:
            return None
        # E' = C E C' (thesis 2.2.4)
        return np.einsum("mij,mjk,mlk->mil", C, block_series(self.result, idx, idx), C)

    def _series(self, name: str, n: int, fn):
        """A scalar or 3-vector placeholder with values fn() -> (T,) or (T, 3)."""
        if n == 1:
            return self.provide(name, lambda: np.asarray(fn(), dtype=float).reshape(-1))
        if n == 3:
            return self.provide_vector(name, fn)
        raise X.ExprError(f"{name}: an output value is a scalar or a 3-vector, not {n} components", 0)

    def _guard(self, fn, node):
        def run():
            try:
                return fn()
            except (KeyError, FrameError) as exc:
                raise OutputError(str(exc).strip("'\""), offset=getattr(node, "offset", None)) from None
        return run

    # ------------------------------------------------------------ forms
    def analysis_forms(self) -> dict:
        def variance_form(func):
            def form(args, kwargs, offset):
                if len(args) != 1:
                    raise X.ExprError(f"{func}() takes one error-state path, e.g. {func}(sat1.r)", offset)
                path, idx = self._path(args[0], func)
                frame = self._frame_kw(kwargs, func, offset)
                try:
                    error_dcm(self.nominal, path, idx, frame, self.t[:1])
                except FrameError as exc:
                    raise X.ExprError(f"{func}(): {exc}", args[0].offset, end=args[0].end) from None
                ftext = "" if frame is None else (frame if isinstance(frame, str) else X.to_text(frame))

                def values():
                    E = self._rotated_block(idx, frame, path)
                    v = self.result.variance[:, idx] if E is None else np.diagonal(E, axis1=1, axis2=2)
                    v = np.maximum(v, 0.0)
                    v = np.sqrt(v) if func == "sigma" else v
                    return v[:, 0] if len(idx) == 1 else v

                return self._series(f"{func}({path},{ftext})", len(idx), self._guard(values, args[0]))
            return form

        def pair_form(func):
            def form(args, kwargs, offset):
                if len(args) != 2:
                    raise X.ExprError(f"{func}() takes two error-state paths, e.g. {func}(sat1.r[0], sat1.v[0])",
                                      offset)
                (pa, ia), (pb, ib) = self._path(args[0], func), self._path(args[1], func)
                frame = self._frame_kw(kwargs, func, offset)
                turns = []
                for node, path, idx in ((args[0], pa, ia), (args[1], pb, ib)):
                    try:
                        turns.append(error_dcm(self.nominal, path, idx, frame, self.t[:1]) is not None)
                    except FrameError as exc:
                        raise X.ExprError(f"{func}(): {exc}", node.offset, end=node.end) from None

                def block():
                    from lincov.results.pairs import entry_series
                    out = np.empty((self.t.size, len(ia), len(ib)))
                    for a, i in enumerate(ia):
                        for b, j in enumerate(ib):
                            out[:, a, b] = entry_series(self.result, i, j)
                    Ca = error_dcm(self.nominal, pa, ia, frame, self.t) if turns[0] else None
                    Cb = error_dcm(self.nominal, pb, ib, frame, self.t) if turns[1] else None
                    out = rotate_block(out, Ca, Cb)  # E'_ab = C_a E_ab C_b' (thesis 2.2.4)
                    if func == "corr":
                        # rho_ij = E_ij / sqrt(E_ii E_jj), every variance in the same frames
                        va = np.diagonal(rotate_block(block_series(self.result, ia, ia), Ca, Ca), axis1=1, axis2=2)
                        vb = np.diagonal(rotate_block(block_series(self.result, ib, ib), Cb, Cb), axis1=1, axis2=2)
                        with np.errstate(all="ignore"):
                            out = out / np.sqrt(va[:, :, None] * vb[:, None, :])
                    return out

                guarded = self._guard(block, args[0])
                ftext = "" if frame is None else (frame if isinstance(frame, str) else X.to_text(frame))
                name = f"{func}({pa},{pb},{ftext})"
                if len(ia) == 1 and len(ib) == 1:
                    return self.provide(name, lambda: guarded()[:, 0, 0])
                if len(ia) == 1 and len(ib) == 3:
                    return self.provide_vector(name, lambda: guarded()[:, 0, :])
                if len(ia) == 3 and len(ib) == 1:
                    return self.provide_vector(name, lambda: guarded()[:, :, 0])
                if len(ia) == 3 and len(ib) == 3:
                    return self.provide_matrix(name, guarded)
                raise X.ExprError(f"{func}(): paths of {len(ia)} and {len(ib)} components", offset)
            return form

        def residual_sigma(args, kwargs, offset):
            component = ""
            if args and isinstance(args[0], X.Index) and isinstance(args[0].base, X.Name):
                component = f"[{args[0].k}]"  # component k of a vector measurement
                args = (args[0].base, *args[1:])
            if not 1 <= len(args) <= 2 or kwargs or not all(isinstance(a, X.Name) for a in args):
                raise X.ExprError("residual_sigma() takes a sensor and optionally its target, "
                                  "e.g. residual_sigma(atlantis.radio, beacon_1)", offset)
            sensor = args[0].dotted + component
            target = args[1].dotted if len(args) == 2 else None
            log = self.result.measurements
            logged = {str(s) for s in log.sensor} | {m[0] for m in self.facts.measurements}
            sensors = sorted(logged | {s.split("[", 1)[0] for s in logged})
            if sensor not in sensors:
                raise X.ExprError(f"residual_sigma(): no measurement by sensor '{sensor}'", args[0].offset,
                                  _did_you_mean(sensor, sensors), end=args[0].end)
            targets = sorted({str(g) for s, g in zip(log.sensor, log.target) if _of_sensor(str(s), sensor)}
                             | {g for s, g in self.facts.measurements if _of_sensor(s, sensor)})
            if target is not None and target not in targets:
                raise X.ExprError(f"residual_sigma(): sensor '{sensor}' has no target '{target}'", args[1].offset,
                                  _did_you_mean(target, targets), end=args[1].end)
            return self.provide(f"residual_sigma({sensor},{'' if target is None else target})",
                                lambda: residual_sigma_series(self.result, sensor, target))

        return {
            "sigma": variance_form("sigma"),
            "var": variance_form("var"),
            "cov": pair_form("cov"),
            "corr": pair_form("corr"),
            "residual_sigma": residual_sigma,
        }


def _of_sensor(logged: str, sensor: str) -> bool:
    """A log entry of ``sensor``: the manifestation itself, or for a vector
    measurement (``sat1.fix`` logs ``sat1.fix[0]``...) any of its components
    when ``sensor`` names no component."""
    return logged == sensor or ("[" not in sensor and logged.split("[", 1)[0] == sensor)


def residual_sigma_series(result, sensor: str, target: str | None = None) -> np.ndarray:
    """(T,) residual sigma of a sensor's measurements (of one target, or of any
    target when ``target`` is None) at the output times: the last one taken in
    (previous output time, t]; NaN where none was taken."""
    log = result.measurements
    t = np.asarray(result.time, dtype=float)
    out = np.full(t.shape, np.nan)
    if len(log) == 0 or t.size == 0:
        return out
    sel = (np.asarray([_of_sensor(str(s), sensor) for s in log.sensor], dtype=bool)
           & ((np.asarray([str(g) for g in log.target]) == target) if target is not None else True)
           & np.asarray(log.taken, dtype=bool))
    if not np.any(sel):
        return out
    mt = np.asarray(log.time, dtype=float)[sel]
    rs = np.asarray(log.residual_sigma, dtype=float)[sel]
    tol = TIME_TOL * np.maximum(1.0, np.abs(t))
    k = np.searchsorted(mt, t + tol, side="right") - 1  # the last one at or before each output time
    prev = np.concatenate([[-np.inf], t[:-1] + tol[:-1]])
    kk = np.clip(k, 0, mt.size - 1)
    ok = (k >= 0) & (mt[kk] > prev)
    out[ok] = rs[kk[ok]]
    return out


def _did_you_mean(word: str, choices) -> str | None:
    import difflib

    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    if close:
        return f"did you mean '{close[0]}'?"
    listed = ", ".join(list(choices)[:10])
    return f"known: {listed}" if listed else None


def _system_matrices(scope: AnalysisScope, used: set[str], problem) -> None:
    """``E`` (the covariance), ``F`` and ``Q`` (the Problem's dynamics and noise
    matrices) at the output times, n x n, for the names the expression uses.
    E's entries come from the Result lazily (the diagonal and the kept pairs);
    F and Q are the Problem's SymPy blocks, whose signal symbols are the
    nominal symbols of the scope (``sat1.r[0]``, ``t``), so they evaluate as they stand."""
    n = len(scope.result.states)
    if "E" in used:
        from lincov.results.pairs import entry_series

        entries = [scope.provide(f"E[{i},{j}]", lambda i=i, j=j: entry_series(scope.result, min(i, j), max(i, j)))
                   for i in range(n) for j in range(n)]
        scope.values["E"] = sp.ImmutableMatrix(n, n, entries)
    for name in ("F", "Q"):
        if name not in used:
            continue
        blocks = getattr(problem, name, None)
        if blocks is None:
            scope.unavailable_names[name] = (f"{name} needs the Problem (lincov run, or evaluate(..., problem)); "
                                             f"a saved results file does not hold it")
            continue
        M = sp.zeros(n, n)
        for b in blocks:
            m, k = b.shape
            M[b.row0:b.row0 + m, b.col0:b.col0 + k] += sp.Matrix(b.expr)
        scope.values[name] = sp.ImmutableMatrix(M)


def build(expr, result, source=None, default_frame=None):
    """(text, tree, SymPy value, scope) of an output expression on a Result."""
    text, tree = _text_and_tree(expr)
    facts = facts_for(result, source)
    scope = AnalysisScope(result, facts, default_frame)
    used = {name for name, _ in X.names_in(tree, skip_calls=ANALYSIS_FORMS)}
    if used & {"E", "F", "Q"}:
        _system_matrices(scope, used, source if hasattr(source, "P0") else None)
    try:
        sc = scope.scope(scope.analysis_forms(), context="an output")
        sc.unavailable.update(scope.unavailable_names)
        value = X.to_sympy(tree, sc)
    except X.ExprError as exc:
        raise OutputError(exc.message, text, exc.offset, exc.hint or "") from None
    return text, tree, value, scope


def evaluate(expr, result, source=None, default_frame=None) -> np.ndarray:
    """Values of an output expression at the Result's output times:
    (T,) for a scalar, (T, 3) for a vector, (T, 3, 3) for a matrix.

    ``source`` is a Problem, Mission or MissionFacts (default: the facts kept
    in the Result); ``default_frame`` is the frame of ``sigma``/``var`` calls
    that name none (``lincov plot --frame``)."""
    text, _tree, value, scope = build(expr, result, source, default_frame)
    try:
        return scope.evaluate(value)
    except OutputError as exc:
        raise OutputError(exc.message, text, exc.offset, exc.hint) from None
    except (KeyError, FrameError) as exc:
        raise OutputError(str(exc).strip("'\""), text) from None
