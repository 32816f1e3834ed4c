"""The initial covariance (LANGUAGE.md section 8; thesis 2.2.3, 4.3.3).

Keys are error-state paths (``atlantis.r``, ``atlantis.r[0]``,
``atlantis.radio.clock_bias``) with a 1-sigma (every component), one sigma
per component, or ``{variance: ...}``; ``correlations`` and ``blocks`` give
off-diagonal terms.  Error terms not given take their implementation's
``initial`` sigma, Markov terms their steady-state sigma; anything else
without an initial value is a diagnostic naming it.  The assembled matrix
must be symmetric and positive semi-definite; if not, the diagnostic names
the block.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from lincov import expr as X
from lincov.spec import quantities as Q
from lincov.spec import values as V
from lincov.spec.context import Context
from lincov.spec.diagnostics import did_you_mean, got
from lincov.spec.mission import CovBlock, Correlation, InitialCovariance, SigmaEntry, Span
from lincov.spec.sections import COV_BLOCK, INITIAL_COVARIANCE, SIGMA_MAP
from lincov.spec.source import YMap, YNode, YScalar, YSeq

_PATH = re.compile(r"^(?P<base>[a-z][a-z0-9_]*(\.[a-z][a-z0-9_]*)+)(\[(?P<k>\d+)\])?$")


@dataclass
class Group:
    """One error-state path without component: its size, units and default sigma."""

    path: str
    size: int
    units: str
    default: tuple[float, ...] | None  # 1-sigma per component, or None
    start: int = 0


def state_groups(ctx: Context) -> dict[str, Group]:
    """Every error-state group of the mission, in a fixed order (platforms as written)."""
    groups: dict[str, Group] = {}
    for p in ctx.platforms.values():
        groups[f"{p.name}.r"] = Group(f"{p.name}.r", 3, "m", None)
        if p.type != "beacon":
            groups[f"{p.name}.v"] = Group(f"{p.name}.v", 3, "m/s", None)
        for man in p.sensors.values():
            sensor = ctx.sensors[man.sensor]
            impl = sensor.implementations.get(man.implementation)
            for tname in man.model:
                term = sensor.error_terms[tname]
                groups[f"{p.name}.{man.name}.{tname}"] = Group(
                    f"{p.name}.{man.name}.{tname}", term.shape, term.units, _default_sigma(ctx, sensor, impl, term)
                )
    k = 0
    for g in groups.values():
        g.start = k
        k += g.size
    return groups


def _default_sigma(ctx: Context, sensor, impl, term) -> tuple[float, ...] | None:
    if impl is not None and term.name in impl.initial:
        v = impl.initial[term.name]
        return tuple(v) if isinstance(v, tuple) else (v,) * term.shape
    if term.form != "markov":
        return None
    # steady state of a first-order Gauss-Markov process: sigma^2 = q tau / 2
    values: dict[str, object] = {n: c.value for n, c in ctx.constants.items()}
    if impl is not None:
        values.update(impl.parameters)
    scope = X.Scope(values, {}, "a Markov steady state")
    try:
        if term.sigma is not None:
            s = _numbers(X.to_sympy(term.sigma.tree, scope), term.shape)
        else:
            tau = _numbers(X.to_sympy(term.tau.tree, scope), term.shape)
            q = _numbers(X.to_sympy(term.noise.tree, scope), term.shape)
            s = tuple(math.sqrt(max(a * b / 2.0, 0.0)) for a, b in zip(q, tau))
    except (X.ExprError, TypeError, ValueError, AttributeError, ArithmeticError, RecursionError):
        return None
    return s


def _numbers(value: object, shape: int) -> tuple[float, ...]:
    if X.is_vector(value):
        return tuple(float(x) for x in value)
    return (float(value),) * shape


def build_initial_covariance(ctx: Context, node: YNode | None) -> InitialCovariance | None:
    r = ctx.report
    groups = state_groups(ctx)
    n_before = len(r)
    m = V.mapping(node, r, "initial_covariance", INITIAL_COVARIANCE) if node is not None else YMap(Span(str(ctx.path), 1, 1))
    if m is None:
        return None
    entries: list[SigmaEntry] = []
    n = sum(g.size for g in groups.values())
    variance = np.full(n, np.nan)
    written = {}  # state index -> span of the entry that gave it
    attempted: set[str] = set()  # paths whose written value was invalid (already reported)
    for key, value in m.entries:
        if key.text in ("correlations", "blocks"):
            continue
        found = _resolve(ctx, key, key.text, groups)
        if found is None:
            continue
        g, comp = found
        size = 1 if comp is not None else g.size
        e = _sigma_entry(ctx, key, value, g, size, key.text)
        if e is None:
            attempted.add(g.path)
            continue
        entries.append(e)
        base = g.start + (comp or 0)
        for j, v in enumerate(e.values):
            if base + j in written:
                r.error(key.span, f"'{key.text}' gives an initial value already given at {written[base + j]}", "give each state once")
            written[base + j] = key.span
            variance[base + j] = v if e.is_variance else v * v
            if not math.isfinite(variance[base + j]):
                r.error(value.span, f"the initial {'variance' if e.is_variance else 'sigma'} of '{key.text}' {Q.OUT_OF_RANGE} "
                        f"once squared (got {v:g})", "a 1-sigma must be below 1.3e154 in SI units")
                variance[base + j] = 0.0
    # defaults
    for g in groups.values():
        for j in range(g.size):
            if np.isnan(variance[g.start + j]) and g.default is not None:
                d = abs(float(g.default[j]))
                if not d < 1.3e154:  # its square is not a double
                    attempted.add(g.path)
                    r.error(node.span if node is not None else _owner_span(ctx, g.path),
                            f"the default initial sigma of '{g.path}' (from its implementation's initial value or "
                            f"its Markov steady state) {Q.OUT_OF_RANGE} once squared (got {d:g})",
                            f"give '{g.path}' in initial_covariance, or a smaller value in the implementation")
                    continue
                variance[g.start + j] = d * d
        missing = [j for j in range(g.size) if np.isnan(variance[g.start + j])]
        if missing and g.path not in attempted:
            where = node.span if node is not None else _owner_span(ctx, g.path)
            comp = "" if len(missing) == g.size else f" (components {', '.join(map(str, missing))})"
            hint = f"add '{g.path}: <1-sigma in {g.units}>' to initial_covariance"
            if "." in g.path[g.path.find(".") + 1 :]:
                hint += ", or an initial sigma to the implementation"
            r.error(where, f"no initial value for the error state '{g.path}'{comp}", hint)
    P = np.diag(np.nan_to_num(variance, nan=0.0))
    origin: dict[tuple[int, int], tuple[Span, str]] = {}
    correlations = _correlations(ctx, m.get("correlations"), groups, P, origin)
    blocks = _blocks(ctx, m.get("blocks"), groups, P, origin)
    if len(r) == n_before:
        _check_psd(ctx, P, groups, origin, m.span)
    if len(r) > n_before:
        return None
    return InitialCovariance(tuple(entries), tuple(correlations), tuple(blocks), m.span if node is not None else None)


def _owner_span(ctx: Context, path: str) -> Span:
    parts = path.split(".")
    p = ctx.platforms[parts[0]]
    if len(parts) == 3:
        return p.sensors[parts[1]].span
    return p.span


def _resolve(ctx: Context, node: YNode, text: str, groups: dict[str, Group]) -> tuple[Group, int | None] | None:
    match = _PATH.match(text.strip())
    if match is None:
        ctx.report.error(node.span, f"not an error-state path {got(text)}", "write platform.r, platform.v, platform.sensor.term, with [k] for a component")
        return None
    base, k = match.group("base"), match.group("k")
    if base not in groups:
        if any(base.startswith(bad + ".") for bad in ctx.invalid):
            return None  # under an invalid manifestation, already reported
        platform = base.split(".")[0]
        if platform in ctx.platform_info and platform not in ctx.platforms:
            return None  # the platform is invalid, already reported
        extra = ""
        parts = base.split(".")
        if len(parts) == 3 and parts[0] in ctx.platforms:
            p = ctx.platforms[parts[0]]
            man = p.sensors.get(parts[1])
            if man is not None and parts[2] in ctx.sensors[man.sensor].error_terms:
                extra = f" ('{parts[2]}' is not in the model of {parts[0]}.{parts[1]})"
        if base.endswith(".v") and ctx.platforms.get(base.split(".")[0]) is not None and ctx.platforms[base.split(".")[0]].type == "beacon":
            extra = " (beacons carry position errors only)"
        ctx.report.error(node.span, f"unknown error-state path {got(text)}{extra}", did_you_mean(base, groups, "error states"))
        return None
    g = groups[base]
    if k is not None:
        kk = int(k)
        if g.size == 1 or kk >= g.size:
            ctx.report.error(node.span, f"component [{kk}] is out of range for '{base}' (size {g.size})", "components are 0, 1 and 2 of a 3-vector")
            return None
        return g, kk
    return g, None


def _sigma_entry(ctx: Context, key: YScalar, value: YNode, g: Group, size: int, path: str) -> SigmaEntry | None:
    r = ctx.report
    is_var = False
    node = value
    if isinstance(value, YMap):
        sm = V.mapping(value, r, f"initial value of '{path}'", SIGMA_MAP)
        if sm is None or len([k for k in ("sigma", "variance") if k in sm.keys()]) != 1:
            return None
        is_var = "variance" in sm.keys()
        node = sm.get("variance" if is_var else "sigma")
    units = (f"{g.units}^2" if g.units.isalnum() else f"({g.units})^2") if is_var else g.units
    what = f"initial {'variance' if is_var else 'sigma'} of '{path}'"
    if size == 3 and (isinstance(node, YSeq) or (isinstance(node, YScalar) and isinstance(node.value, str) and node.value.strip().startswith("["))):
        v = Q.vector(node, units, r, what)
    elif isinstance(node, YSeq):
        r.error(node.span, f"{what}: '{path}' is a scalar state, not a vector {got(len(node.items))}", "give one value")
        return None
    else:
        s = Q.quantity(node, units, r, what)
        v = None if s is None else (s,) * size
    if v is None:
        return None
    if any(x < 0 for x in v):
        r.error(node.span, f"{what} must not be negative (got {', '.join(f'{x:g}' for x in v)})", "")
        return None
    return SigmaEntry(path, tuple(v), is_var, key.span)


def _set(ctx: Context, P, i: int, j: int, value: float, span: Span, label: str, origin) -> None:
    for a, b in ((i, j), (j, i)):
        if (a, b) in origin and not math.isclose(P[a, b], value, rel_tol=1e-12, abs_tol=1e-300):
            first, first_label = origin[(a, b)]
            ctx.report.error(span, f"{label} contradicts {first_label} at {first}: the matrix would not be symmetric", "give each off-diagonal entry once")
            return
    P[i, j] = P[j, i] = value
    origin[(i, j)] = origin[(j, i)] = (span, label)


def _state_name(groups: dict[str, Group], index: int) -> str:
    for g in groups.values():
        if g.start <= index < g.start + g.size:
            return g.path if g.size == 1 else f"{g.path}[{index - g.start}]"
    return str(index)


def _scalar_state(ctx: Context, node: YNode, groups) -> int | None:
    text = V.text(node, ctx.report, "correlation state")
    if text is None:
        return None
    found = _resolve(ctx, node, text, groups)
    if found is None:
        return None
    g, comp = found
    if comp is None and g.size != 1:
        ctx.report.error(node.span, f"a correlation links two scalar states; '{text}' is a 3-vector", f"write {text}[0], {text}[1] or {text}[2], or use blocks:")
        return None
    return g.start + (comp or 0)


def _correlations(ctx: Context, node: YNode | None, groups, P, origin) -> list[Correlation]:
    r = ctx.report
    seq = V.sequence(node, r, "correlations")
    out = []
    for item in seq.items if seq else []:
        trio = V.sequence(item, r, "correlation")
        if trio is None:
            continue
        if len(trio.items) != 3:
            r.error(trio.span, f"a correlation is [state_a, state_b, rho] (got {len(trio.items)} values)", "write [[atlantis.r[0], atlantis.v[0], 0.5]]")
            continue
        i = _scalar_state(ctx, trio.items[0], groups)
        j = _scalar_state(ctx, trio.items[1], groups)
        rho = V.number(trio.items[2], r, "correlation coefficient")
        if rho is not None and not -1.0 <= rho <= 1.0:
            r.error(trio.items[2].span, f"a correlation coefficient must be within [-1, 1] (got {rho:g})", "")
            continue
        if i is None or j is None or rho is None:
            continue
        if i == j:
            r.error(trio.span, f"a state cannot be correlated with itself (got '{_state_name(groups, i)}' twice)", "")
            continue
        label = f"correlation {_state_name(groups, i)}/{_state_name(groups, j)}"
        _set(ctx, P, i, j, rho * math.sqrt(P[i, i] * P[j, j]), trio.span, label, origin)
        out.append(Correlation(_state_name(groups, i), _state_name(groups, j), rho, trio.span))
    return out


def _indices(ctx: Context, node: YNode | None, groups, what: str) -> tuple[list[int], str] | None:
    text = V.text(node, ctx.report, what)
    if text is None:
        return None
    found = _resolve(ctx, node, text, groups)
    if found is None:
        return None
    g, comp = found
    if comp is not None:
        return [g.start + comp], g.units
    return list(range(g.start, g.start + g.size)), g.units


def _blocks(ctx: Context, node: YNode | None, groups, P, origin) -> list[CovBlock]:
    r = ctx.report
    seq = V.sequence(node, r, "blocks")
    out = []
    for item in seq.items if seq else []:
        bm = V.mapping(item, r, "covariance block", COV_BLOCK)
        if bm is None:
            continue
        rows = _indices(ctx, bm.get("rows"), groups, "block rows")
        cols = _indices(ctx, bm.get("cols"), groups, "block cols")
        vnode = bm.get("value")
        if rows is None or cols is None or vnode is None:
            continue
        (ri, ru), (ci, cu) = rows, cols
        units = f"({ru})*({cu})"
        mat_seq = V.sequence(vnode, r, "block value")
        if mat_seq is None:
            continue
        if len(mat_seq.items) != len(ri):
            r.error(vnode.span, f"block value has {len(mat_seq.items)} rows, '{bm.get('rows').text}' needs {len(ri)}", f"give a {len(ri)}x{len(ci)} matrix")
            continue
        values = []
        ok = True
        for row in mat_seq.items:
            rs = V.sequence(row, r, "block row")
            if rs is None or len(rs.items) != len(ci):
                if rs is not None:
                    r.error(rs.span, f"block row has {len(rs.items)} values, '{bm.get('cols').text}' needs {len(ci)}", f"give a {len(ri)}x{len(ci)} matrix")
                ok = False
                continue
            vals = [Q.quantity(x, units, r, "block entry") for x in rs.items]
            if any(v is None for v in vals):
                ok = False
                continue
            values.append(tuple(vals))
        if not ok:
            continue
        label = f"block rows {bm.get('rows').text}, cols {bm.get('cols').text}"
        if ri == ci:
            a = np.array(values)
            if not np.allclose(a, a.T, rtol=1e-12, atol=0):
                r.error(vnode.span, f"{label} is a diagonal block but its value is not symmetric", "give a symmetric matrix")
                continue
        for a, i in enumerate(ri):
            for b, j in enumerate(ci):
                if i == j:
                    P[i, i] = values[a][b]
                    origin[(i, i)] = (bm.span, label)
                elif ri == ci and b < a:
                    continue
                else:
                    _set(ctx, P, i, j, values[a][b], bm.span, label, origin)
        out.append(CovBlock(bm.get("rows").text, bm.get("cols").text, tuple(values), bm.span))
    return out


def _check_psd(ctx: Context, P, groups, origin, span: Span) -> None:
    r = ctx.report
    d = np.diag(P).copy()
    if not np.all(np.isfinite(P)):
        r.error(span, "the initial covariance has values too large to represent", "check the units of the initial sigmas")
        return
    for i in range(len(d)):
        if d[i] < 0:
            where, label = origin.get((i, i), (span, "initial_covariance"))
            r.error(where, f"negative initial variance of '{_state_name(groups, i)}' (got {d[i]:g}) in {label}", "a variance is >= 0")
            return
    # pairwise: |P_ij| <= sqrt(P_ii P_jj) (Cauchy-Schwarz for a PSD matrix)
    for (i, j), (where, label) in sorted(origin.items(), key=lambda kv: (kv[1][0].line, kv[0])):
        if i < j and abs(float(P[i, j])) > math.sqrt(float(d[i]) * float(d[j])) * (1 + 1e-9) + 1e-300:
            r.error(
                where,
                f"the initial covariance is not positive semi-definite: {label} gives |P| = {abs(P[i, j]):g} between "
                f"'{_state_name(groups, i)}' and '{_state_name(groups, j)}', above sqrt(P_ii P_jj) = {math.sqrt(d[i] * d[j]):g}",
                "a correlation coefficient must be within [-1, 1]",
            )
            return
    keep = [i for i in range(len(d)) if d[i] > 0]
    if not keep:
        return
    s = np.sqrt(d[keep])
    C = P[np.ix_(keep, keep)] / np.outer(s, s)
    if not np.all(np.isfinite(C)):
        return  # under- or overflow of the scaling; the pairwise check above has run
    if _psd_by_blocks(C):
        return
    # not PSD: the diagnostic comes from the whole matrix, as it always did
    w, vecs = np.linalg.eigh(C)
    if w[0] >= -1e-9:
        return
    w0, v = w[0], vecs[:, 0]
    top = [keep[k] for k in np.argsort(-np.abs(v))[:3] if abs(v[k]) > 1e-6]
    # the written off-diagonal entry touching the offending states most
    best = None
    for (i, j), (where, label) in origin.items():
        if i != j and i in top and j in top:
            best = (where, label)
            break
    if best is None:
        for (i, j), (where, label) in origin.items():
            if i != j and (i in top or j in top):
                best = (where, label)
                break
    where, label = best if best is not None else (span, "initial_covariance")
    names = ", ".join(_state_name(groups, i) for i in top)
    r.error(
        where,
        f"the initial covariance is not positive semi-definite (got smallest eigenvalue {w0:.3g} of the correlation matrix); "
        f"the offending block is {label}, involving {names}",
        "the correlations together are inconsistent; reduce them",
    )



def _psd_by_blocks(C, tol: float = 1e-9) -> bool:
    """True when the correlation matrix ``C`` (unit diagonal) has no eigenvalue
    below ``-tol``.

    The eigenvalues of ``C`` are those of its connected blocks (states coupled
    by non-zero correlations), so each block is checked alone: a single state
    needs nothing (its variance is positive), a larger block first tries a
    Cholesky factorization of ``C_b + tol I`` (it exists exactly when every
    eigenvalue of ``C_b`` is above ``-tol``; Golub & Van Loan, Matrix
    Computations, 4.2) and falls back to ``eigh`` when that fails.
    O(sum of block sizes cubed) instead of O(n^3) for the whole matrix.
    """
    nz = C != 0
    np.fill_diagonal(nz, False)
    if not nz.any():
        return True
    if len(C) <= 300:  # small: one factorization of the whole matrix is cheaper than finding blocks
        try:
            np.linalg.cholesky(C + tol * np.eye(len(C)))
            return True
        except np.linalg.LinAlgError:
            pass
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    count, labels = connected_components(csr_matrix(nz), directed=False)
    for b in range(count):
        idx = np.flatnonzero(labels == b)
        if idx.size < 2:
            continue
        Cb = C[np.ix_(idx, idx)]
        try:
            np.linalg.cholesky(Cb + tol * np.eye(idx.size))
            continue
        except np.linalg.LinAlgError:
            pass
        if np.linalg.eigvalsh(Cb)[0] < -tol:
            return False
    return True
