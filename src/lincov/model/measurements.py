"""Measurements: sensitivities, variances, constraints and schedules.

One scalar measurement per (sensor manifestation, bound bodies).  The
sensitivity b (thesis 2.1.3: b = (dq/de)') is the symbolic derivative of the
sensor's ``measurement`` model with respect to every error state it touches,
or the hand-written ``sensitivity``; beacon position errors live in the body
frame, so their entries go through the body rotation (chain rule).

Derivation is done once per sensor definition and binding kind (a
*template* over generic symbols ``host.r[0]``, ``other.r[0]``, ``param.sigma``,
``term.clock_bias``...) and then bound to each actual pair by substitution:
the 20-orbiter, 380-measurement constellation formulates in seconds.
"""
from __future__ import annotations

import itertools
import random
from dataclasses import dataclass

import numpy as np
import sympy as sp

from lincov.model.dynamics import parameter_values
from lincov.model.expressions import build_in, fail, make_scope
from lincov.model.layout import Layout, coupled_target
from lincov.model.problem import Constraint, Measurement, Schedule, state_symbol
from lincov.model.signals import QUANTITIES, World, signal_symbol, skew
from lincov.spec.mission import Manifestation, Mission
from lincov.spec.platforms import SURFACE_NAME


@dataclass
class Template:
    h: sp.Expr | None  # measurement model (a scalar, or an n-vector, n >= 2, for a vector measurement)
    b: list[dict[str, sp.Expr]]  # per component: generic error-state key -> d h_k / d key
    variance: sp.Basic  # a scalar; for a vector measurement also an n-vector or an n x n matrix
    constraints: list[tuple[str, sp.Basic, str]]
    vector: bool = False  # a vector measurement: one scalar measurement per component


def ldl(R: sp.Matrix) -> tuple[sp.Matrix, list]:
    """R = L D L' with L unit lower triangular and D = diag(d): the exact,
    square-root-free form of the Cholesky factorisation R = (L D^1/2)(L D^1/2)'.
    Symbolic: entries may depend on the trajectory."""
    n = R.shape[0]
    L = sp.eye(n)
    d: list = []
    for j in range(n):
        d.append(R[j, j] - sum((L[j, k] ** 2 * d[k] for k in range(j)), sp.Integer(0)))
        for i in range(j + 1, n):
            L[i, j] = (R[i, j] - sum((L[i, k] * L[j, k] * d[k] for k in range(j)), sp.Integer(0))) / d[j]
    return L, d


def decorrelate(rows: list[dict[int, sp.Expr]], R, models: list | None = None) -> list[tuple[dict[int, sp.Expr], sp.Basic, sp.Basic | None]]:
    """Thesis 2.3.2: a measurement z = H x + n with correlated noise, cov(n) = R,
    becomes independent scalar measurements z' = L^-1 z = (L^-1 H) x + L^-1 n,
    cov(L^-1 n) = D, with R = L D L'.  Returns (sensitivity row, variance) per
    component; the sequential scalar updates with them equal one batch update
    with (H, R) exactly (tests/model/test_vector_measurements.py).  A scalar
    or vector R is independent components (L = I).  ``models`` (the model h_k
    of each component, or None) is decorrelated alike: h'_k = (L^-1 h)_k."""
    n = len(rows)
    models = list(models) if models is not None else [None] * n
    if not isinstance(R, sp.MatrixBase):
        return [(row, R, h) for row, h in zip(rows, models)]
    if R.shape != (n, n):
        return [(row, R[k], h) for k, (row, h) in enumerate(zip(rows, models))]
    Rm = sp.Matrix(R)
    if all(Rm[i, j] == 0 for i in range(n) for j in range(n) if i != j):
        return [(row, Rm[k, k], h) for k, (row, h) in enumerate(zip(rows, models))]
    L, d = ldl(Rm)
    Linv = L.inv()  # unit lower triangular: exact, no division
    out = []
    for k in range(n):
        row: dict[int, sp.Expr] = {}
        h = sp.Integer(0) if models[0] is not None else None
        for j in range(k + 1):
            c = Linv[k, j]
            if c == 0:
                continue
            for i, v in rows[j].items():
                row[i] = row.get(i, 0) + c * v
            if h is not None:
                h = h + c * models[j]
        out.append((row, d[k], h))
    return out


def _generic_state(prefix: str, quantity: str) -> sp.ImmutableMatrix:
    return sp.ImmutableMatrix([signal_symbol(prefix, quantity, k) for k in range(3)])


def _generic_terms(mission: Mission, m: Manifestation, owner: str) -> dict:
    """The manifestation's error terms as generic symbols ``<owner>.<term>[k]``."""
    sensor = mission.sensors[m.sensor]
    out = {}
    for name, t in sensor.error_terms.items():
        if name in m.model:
            if t.shape == 3:
                out[name] = sp.ImmutableMatrix([sp.Symbol(f"{owner}.{name}[{k}]", real=True) for k in range(3)])
            else:
                out[name] = sp.Symbol(f"{owner}.{name}", real=True)
        else:
            out[name] = sp.ImmutableMatrix([0, 0, 0]) if t.shape == 3 else sp.Integer(0)
    return out


def _flat(v):
    return list(v) if isinstance(v, sp.MatrixBase) else [v]


def _dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def segment_clear(a, b, radius) -> sp.Basic:
    """The segment a-b misses the sphere of ``radius`` about the origin.

    With d = b - a the closest point is a + s d, s = -a.d / |d|^2 clamped to
    [0, 1]; written without the clamp (whose SymPy form is slow to build):
    both ends outside, and the closest point an end (a.d >= 0 or b.d <= 0) or
    the perpendicular distance clear: |a|^2 |d|^2 - (a.d)^2 > R^2 |d|^2.
    Relationals are built unevaluated: these are run-time tests, nothing to simplify.
    """
    a, b = list(a), list(b)
    d = [y - x for x, y in zip(a, b)]
    aa, bb, dd, ad, bd = _dot(a, a), _dot(b, b), _dot(d, d), _dot(a, d), _dot(b, d)
    R2 = sp.Float(float(radius) ** 2)
    gt = lambda x, y: sp.StrictGreaterThan(x, y, evaluate=False)  # noqa: E731
    return _unevaluated(sp.And, gt(aa, R2), gt(bb, R2),
                        _unevaluated(sp.Or, sp.GreaterThan(ad, 0, evaluate=False),
                                     sp.LessThan(bd, 0, evaluate=False), gt(aa * dd - ad**2, R2 * dd)))


def _unevaluated(op, *args):
    """``And``/``Or`` without SymPy's argument canonicalisation, which costs
    tens of milliseconds per constraint and has nothing to simplify here."""
    obj = sp.Basic.__new__(op, *args)
    obj._argset = frozenset(args)
    return obj


def elevation_ok(site, target, mask: float, up=None) -> sp.Basic:
    """Target at or above ``mask`` over the site's local horizontal:
    unit(up) . unit(target - site) >= sin(mask); ``up`` defaults to the site
    position (a spherical body at the origin)."""
    site, target = list(site), list(target)
    up = site if up is None else list(up)
    los = [y - x for x, y in zip(site, target)]
    return sp.GreaterThan(_dot(up, los) / sp.sqrt(_dot(up, up) * _dot(los, los)),
                          sp.Float(float(np.sin(mask))), evaluate=False)


class Formulator:
    def __init__(self, mission: Mission, layout: Layout, world: World):
        self.mission = mission
        self.layout = layout
        self.world = world
        self.templates: dict[tuple, Template] = {}
        self.gvals = world.global_values()

    # ---------------------------------------------------------------- helpers
    def _far_manifestation(self, platform: str, sensor: str) -> Manifestation | None:
        for m in self.mission.platforms[platform].sensors.values():
            if m.sensor == sensor:
                return m
        return None

    def _binding_kind(self, m: Manifestation, targets: dict[str, str]) -> tuple:
        kinds = []
        for assoc, name in targets.items():
            if name in self.mission.bodies:
                kinds.append((assoc, "body", name))
            else:
                far = self._far_manifestation(name, m.sensor)
                ptype = self.mission.platforms[name].type
                kinds.append((assoc, ptype, far.model if far else ()))
        host_type = self.mission.platforms[m.platform].type
        shapes = tuple(isinstance(v, sp.MatrixBase) for v in parameter_values(self.mission, m).values())
        # body(host), body(other): the actual platforms' attitudes shape the template
        attitudes = (self.mission.platforms[m.platform].attitude,
                     *(self.mission.platforms[n].attitude for n in targets.values() if n in self.mission.platforms))
        return (m.sensor, m.model, host_type, tuple(kinds), shapes, attitudes)

    # -------------------------------------------------------------- templates
    def template(self, m: Manifestation, targets: dict[str, str]) -> Template:
        key = self._binding_kind(m, targets)
        if key in self.templates:
            return self.templates[key]
        mission, sensor = self.mission, self.mission.sensors[m.sensor]
        values = dict(self.gvals)
        params = {}
        for name, value in parameter_values(mission, m).items():
            if isinstance(value, sp.MatrixBase):
                params[name] = sp.ImmutableMatrix([sp.Symbol(f"param.{name}[{k}]", real=True) for k in range(3)])
            else:
                params[name] = sp.Symbol(f"param.{name}", real=True)
        values.update(params)
        for q in QUANTITIES:
            values[f"host.{q}"] = _generic_state("host", q)
        error_syms: dict[str, list] = {}
        own = _generic_terms(mission, m, "self")
        values.update(own)
        for n, v in own.items():
            if n in m.model:
                error_syms[n] = _flat(v)
        for ref in sensor.coupled:  # coupled sensors (issue 14): host.<sensor>.<term>
            sname, tname = ref.split(".", 1)
            t = mission.sensors[sname].error_terms[tname]
            sym = (sp.ImmutableMatrix([sp.Symbol(f"coupled.{ref}[{k}]", real=True) for k in range(3)])
                   if t.shape == 3 else sp.Symbol(f"coupled.{ref}", real=True))
            values[f"host.{ref}"] = sym
            error_syms[f"host.{ref}"] = _flat(sym)
        error_syms["host.dr"] = list(_generic_state("host", "r"))
        # beacons have no velocity error, but a model using their velocity is still
        # sensitive to their (body-fixed) position error: kept here, folded at binding
        error_syms["host.dv"] = list(_generic_state("host", "v"))
        for assoc, name in targets.items():
            if name in mission.bodies:
                values.update(self.world.body_values(assoc, mission.bodies[name]))
                continue
            for q in QUANTITIES:
                values[f"{assoc}.{q}"] = _generic_state(assoc, q)
            error_syms[f"{assoc}.dr"] = list(_generic_state(assoc, "r"))
            error_syms[f"{assoc}.dv"] = list(_generic_state(assoc, "v"))
            far = self._far_manifestation(name, m.sensor)
            if far is not None:
                far_terms = _generic_terms(mission, far, assoc)
                for n, v in far_terms.items():
                    values[f"{assoc}.{n}"] = v
                    if n in far.model:
                        error_syms[f"{assoc}.{n}"] = _flat(v)
        aliases = {"host": "host", **{a: a for a in targets}}
        actual = {"host": m.platform, **{a: n for a, n in targets.items() if n in mission.platforms}}
        ctx = f"sensor {sensor.name}"
        scope = make_scope(values, self.world, aliases, ctx, actual=actual)
        for name, e in sensor.support.items():
            values[name] = build_in(e, scope)
            scope = make_scope(values, self.world, aliases, ctx, actual=actual)

        term_keys = [k for k in error_syms if not k.endswith((".dr", ".dv"))]
        zero = {s: 0 for k in term_keys for s in error_syms[k] if isinstance(s, sp.Symbol)}
        # the generic state symbols double as nominal values: a derivative with respect
        # to host.r[k] is the sensitivity to the host's position error.
        h = None
        b: dict[str, sp.Expr] = {}
        rows: list[dict[str, sp.Expr]] = []
        vector = False
        if sensor.measurement is not None:
            h = build_in(sensor.measurement, scope)
            vector = isinstance(h, sp.MatrixBase)
            for hk in _flat(h):  # per component of a vector measurement
                row: dict[str, sp.Expr] = {}
                free = sp.sympify(hk).free_symbols
                for key_, syms in error_syms.items():
                    for k, s in enumerate(syms):
                        if isinstance(s, sp.Symbol) and s not in free:
                            continue  # d hk / d s = 0: no entry
                        d = sp.diff(hk, s).xreplace(zero)
                        if d != 0:
                            row[f"{key_}[{k}]" if len(syms) == 3 else key_] = d
                rows.append(row)
            b = rows[0]
        if sensor.sensitivity is not None:
            n_rows = h.rows if vector else 1
            given_rows: list[dict[str, sp.Expr]] = [{} for _ in range(n_rows)]
            for skey, e in sensor.sensitivity.items():
                val = build_in(e, scope)
                syms = error_syms.get(skey)
                if syms is None:
                    continue  # a term left out of the model, or a beacon's velocity: dropped
                vals = _flat(val)  # a vector measurement's matrix: row-major, row k for component k
                if len(vals) != len(syms) * n_rows:
                    fail(e.span, f"sensitivity {skey} has {len(vals)} components, the error state has {len(syms)}")
                for i in range(n_rows):
                    for k in range(len(syms)):
                        v = vals[i * len(syms) + k]
                        if v != 0:
                            given_rows[i][f"{skey}[{k}]" if len(syms) == 3 else skey] = v
            if h is not None:
                for derived, given in zip(rows, given_rows):
                    self._check_agree(sensor, derived, given)
            else:
                rows = given_rows
        variance = build_in(sensor.variance, scope) if sensor.variance is not None else sp.Integer(0)
        constraints = []
        for c in sensor.constraints:
            constraints.extend(self._constraint(c, scope, targets, key))
        tpl = Template(h, rows, variance, constraints, vector)
        self.templates[key] = tpl
        return tpl

    def _check_agree(self, sensor, derived: dict, given: dict):
        """`measurement` and `sensitivity` both given: they must agree.  Compared
        numerically at random points (a symbolic simplify can take minutes)."""
        rng = random.Random(1)
        keys = sorted(set(derived) | set(given))
        syms = set()
        for k in keys:
            for e in (derived.get(k, 0), given.get(k, 0)):
                syms |= sp.sympify(e).free_symbols
        for _ in range(3):
            point = {s: rng.uniform(1e6, 4e7) * rng.choice((-1, 1)) if "." in s.name and "[" in s.name
                     else rng.uniform(0.5, 2.0) for s in syms}
            for k in keys:
                a = complex(sp.sympify(derived.get(k, 0)).xreplace(point).evalf())
                g = complex(sp.sympify(given.get(k, 0)).xreplace(point).evalf())
                if abs(a - g) > 1e-9 * max(1.0, abs(a), abs(g)):
                    span = sensor.sensitivity and next(
                        (e.span for sk, e in sensor.sensitivity.items() if k.startswith(sk)), sensor.span)
                    fail(span or sensor.span,
                         f"sensor {sensor.name}: the given sensitivity for {k} does not agree with the derivative "
                         f"of the measurement model (derived {a.real:.6g}, given {g.real:.6g} at a test point)",
                         "fix one of them, or drop `sensitivity:` and let lincov derive it")

    def _constraint(self, c, scope, targets: dict[str, str], key) -> list:
        """Template form of a constraint: geometric ones stay descriptors and are
        built at binding time (masks and radii belong to the actual bodies)."""
        if c.kind == "expr":
            return [("expr", build_in(c.expr, scope), c.expr.text)]
        return [(c.kind, c, "")]

    def _geometry(self, c, m: Manifestation, targets: dict[str, str]) -> list[Constraint]:
        mission, body = self.mission, self.world.body
        host = m.platform
        name = targets[c.target]
        host_r = self.world.state(host, "r")
        other_r = self.world.state(name, "r")
        out = []
        if c.kind == "line_of_sight":
            host_beacon = mission.platforms[host].type == "beacon"
            other_beacon = name in mission.platforms and mission.platforms[name].type == "beacon"
            if len(mission.bodies) <= 1:
                if name in mission.bodies:
                    return out  # the body itself is the target: nothing in between (single-body missions)
                if body is not None and not (host_beacon or other_beacon):
                    out.append(Constraint("line_of_sight",
                                          segment_clear(host_r, other_r, body.radius + body.atmosphere_height),
                                          f"line of sight {host}-{name} past {body.name} and its atmosphere"))
            else:
                # several bodies: every body of the mission blocks, but the target itself and
                # the body a beacon or rover at either end stands on (its elevation mask, or
                # its local horizontal for a rover, says whether it sees)
                own = set()
                for end in (host, name):
                    if end in mission.platforms and mission.platforms[end].type in ("beacon", "rover"):
                        own.add(mission.platforms[end].body)
                for bname, b in mission.bodies.items():
                    if bname == name or bname in own:
                        continue
                    rb = sp.Matrix(self.world.body_r(bname))
                    a_rel = list(sp.Matrix(host_r) - rb) if self.world.system.moving(bname) else list(host_r)
                    b_rel = list(sp.Matrix(other_r) - rb) if self.world.system.moving(bname) else list(other_r)
                    out.append(Constraint("line_of_sight",
                                          segment_clear(a_rel, b_rel, b.radius + b.atmosphere_height),
                                          f"line of sight {host}-{name} past {bname} and its atmosphere"))
            if name in mission.bodies:
                return out
            # a beacon at either end needs the other above its elevation mask (LANGUAGE.md section 5)
            several = len(mission.bodies) > 1
            for site, far in ((host, name), (name, host)):
                ptype = mission.platforms[site].type
                if ptype == "beacon":
                    mask = mission.platforms[site].elevation_mask
                elif ptype == "rover" and several:
                    mask = 0.0
                else:
                    continue
                site_r, far_r = self.world.state(site, "r"), self.world.state(far, "r")
                up = self.world.site_up(site) if (several or mission.bodies[mission.platforms[site].body].flattening) \
                    else site_r
                out.append(Constraint("elevation", elevation_ok(site_r, far_r, mask, up),
                                      f"{far} above {site}'s {'elevation mask' if ptype == 'beacon' else 'horizon'}"))
        elif c.kind == "range":
            d = sp.Matrix(other_r) - sp.Matrix(host_r)
            dist = sp.sqrt((d.T * d)[0])
            if c.min is not None:
                out.append(Constraint("range", sp.GreaterThan(dist, c.min, evaluate=False), f"range {host}-{name} >= {c.min:g} m"))
            if c.max is not None:
                out.append(Constraint("range", sp.LessThan(dist, c.max, evaluate=False), f"range {host}-{name} <= {c.max:g} m"))
        return out

    # ---------------------------------------------------------------- binding
    def bind(self, m: Manifestation, targets: dict[str, str], schedule: int) -> list[Measurement]:
        """The scalar measurements of one manifestation and bound bodies: one, or
        one per component of a vector measurement (decorrelated, ``decorrelate``)."""
        tpl = self.template(m, targets)
        mission = self.mission
        sensor_def = mission.sensors[m.sensor]
        sub: dict = {}
        for q in QUANTITIES:
            for k in range(3):
                sub[signal_symbol("host", q, k)] = signal_symbol(m.platform, q, k)
        for assoc, name in targets.items():
            if name in mission.platforms:
                for q in QUANTITIES:
                    for k in range(3):
                        sub[signal_symbol(assoc, q, k)] = signal_symbol(name, q, k)
        for name, value in parameter_values(mission, m).items():
            if isinstance(value, sp.MatrixBase):
                for k in range(3):
                    sub[sp.Symbol(f"param.{name}[{k}]", real=True)] = value[k]
            else:
                sub[sp.Symbol(f"param.{name}", real=True)] = value

        def bound(e):
            return sp.sympify(e).xreplace(sub)

        rows = [self._entries(m, targets, row, bound) for row in tpl.b]
        variance = bound(tpl.variance)
        constraints = []
        for kind, payload, label in tpl.constraints:
            if kind == "expr":
                constraints.append(Constraint("expr", bound(payload), label))
            else:
                constraints.extend(self._geometry(payload, m, targets))
        constraints = tuple(constraints)
        target = "+".join(targets.values())
        source = (f"{sensor_def.variance.span}: variance '{sensor_def.variance.text}'"
                  if sensor_def.variance is not None else "")
        models = None
        if tpl.h is not None:
            # error terms enter h as their values: the generic term symbols of the
            # manifestation (self.<term>), of far ends (<assoc>.<term>) and of coupled
            # sensors (coupled.<sensor>.<term>) become the state symbols of their indices
            # (lincov.filter evaluates h at a full state)
            terms: dict = {}

            def name_state(prefix: str, man: Manifestation, tname: str):
                g = self.layout.group(f"{man.path}.{tname}")
                if g.size == 1:
                    terms[sp.Symbol(prefix, real=True)] = state_symbol(g.start)
                for k in range(g.size):
                    terms[sp.Symbol(f"{prefix}[{k}]", real=True)] = state_symbol(g.start + k)

            owners = {"self": m}
            for assoc, name in targets.items():
                far = self._far_manifestation(name, m.sensor) if name in mission.platforms else None
                if far is not None:
                    owners[assoc] = far
            for owner, man in owners.items():
                for tname in man.model:
                    name_state(f"{owner}.{tname}", man, tname)
            for ref in sensor_def.coupled:
                other, tname = coupled_target(mission, m.platform, ref)
                name_state(f"coupled.{ref}", other, tname)
            models = [bound(e).xreplace(terms) for e in _flat(tpl.h)]
        out = []
        for k, (entries, var, model) in enumerate(decorrelate(rows, variance, models)):
            path = f"{m.path}[{k}]" if tpl.vector else m.path
            sens = tuple(sorted((i, v) for i, v in entries.items() if v != 0))
            out.append(Measurement(
                name=f"{path}->{target}" if target else path,
                sensor=path,  # a vector measurement's components log as sat1.fix[0], ...
                target=target,
                schedule=schedule,
                sensitivity=sens,
                variance=var,
                constraints=constraints,
                variance_source=source + (f" (pivot {k} of R = L D L')" if tpl.vector and isinstance(variance, sp.MatrixBase)
                                          and variance.cols > 1 and source else ""),
                model=model,
            ))
        return out

    def surface(self, platform: str, schedule: int) -> Measurement:
        """A rover's surface constraint (issue 14, LANGUAGE.md section 6): its height
        above the body's surface as a pseudo-measurement of variance sigma^2, then,
        as for every rover, turned into the body frame of its errors (``_entries``).

        A sphere (flattening 0): h = |r - r_body| - radius and b = dh/dr =
        unit(r - r_body)', taken symbolically.  An ellipsoid (``flattening`` f > 0,
        equatorial radius a = radius, polar a (1 - f)): h is the ellipsoidal
        (geodetic) height of the body-fixed position p = (R B0)' (r - r_body), by
        the closed form of ``geodetic_height``, and b is its exact gradient, the
        unit ellipsoid normal at the foot point turned inertial: dh/dr = (R B0 n)'."""
        p = self.mission.platforms[platform]
        sc = p.surface_constraint
        body = self.mission.bodies[p.body]
        radius = body.radius
        r = self.world.state(platform, "r")
        d = sp.Matrix(r) - sp.Matrix(self.world.state(p.body, "r"))
        if not body.flattening:
            h = sp.sqrt((d.T * d)[0]) - sp.Float(radius)
            row = {f"host.dr[{k}]": sp.diff(h, r[k]) for k in range(3)}
        else:
            C = sp.Matrix(self.world.body_fixed(p.body))  # body-fixed -> inertial, orthonormal
            q = C.T * d
            h, normal = geodetic_height(q[0], q[1], q[2], float(radius), float(body.flattening))
            n_inertial = C * sp.Matrix(normal)
            row = {f"host.dr[{k}]": n_inertial[k] for k in range(3)}
        stand_in = Manifestation(SURFACE_NAME, platform, "", "", (), (), sc.span)
        entries = self._entries(stand_in, {}, row, sp.sympify)
        return Measurement(
            name=f"{platform}.{SURFACE_NAME}",
            sensor=f"{platform}.{SURFACE_NAME}",
            target="",
            schedule=schedule,
            sensitivity=tuple(sorted((i, v) for i, v in entries.items() if v != 0)),
            variance=sp.Float(sc.sigma) ** 2,
            variance_source=f"{sc.span}: surface_constraint sigma",
            model=h,
        )

    def _entries(self, m: Manifestation, targets: dict[str, str], row: dict[str, sp.Expr], bound) -> dict[int, sp.Expr]:
        """One component's sensitivity: generic error-state keys -> state indices."""
        mission = self.mission
        entries: dict[int, sp.Expr] = {}

        def put(index: int, value):
            entries[index] = entries.get(index, 0) + value

        def rotations(platform):
            # R(t) of the body the platform stands on, and d(R r_b)/dt = skew(w) R r_b
            # the errors live in the body's geographic frame R(t) B0 (SEMANTICS.md "Body rotation";
            # B0 = I, and this is R(t), for a pole along +z)
            body = mission.platforms[platform].body
            if body is None:
                rot = self.world.rotation
                w = self.world.body.rotation if self.world.body else None
            else:
                rot = self.world.body_fixed(body)
                w = mission.bodies[body].rotation
            # d(R B0 r_b)/dt = skew(w) R B0 r_b (w inertial, the rotation axis)
            return rot, (sp.ImmutableMatrix(sp.Matrix(skew(w)) * sp.Matrix(rot)) if w is not None else rot)
        for key, d in row.items():
            base, _, comp = key.partition("[")
            k = int(comp[:-1]) if comp else 0
            owner, what = base.split(".", 1) if "." in base else ("self", base)
            if owner == "host" and what not in ("dr", "dv"):
                # a coupled sensor's term: the host's manifestation of that sensor
                other, term = coupled_target(mission, m.platform, what)
                put(self.layout.group(f"{other.path}.{term}").start + k, bound(d))
            elif what in ("dr", "dv"):
                platform = m.platform if owner == "host" else targets[owner]
                ptype = mission.platforms[platform].type
                if ptype in ("beacon", "rover"):
                    # errors fixed in the rotating body frame (LANGUAGE.md section 6): with
                    # r_i = R r_b and v_i = R (v_b + w x r_b) (SEMANTICS.md; beacons: v_b = 0),
                    # dr_i/dr_b = R, dv_i/dr_b = R skew(w), dv_i/dv_b = R, so by the chain rule
                    # b_r,body = R' b_r + (R skew(w))' b_v and b_v,body = R' b_v
                    g = self.layout.group(f"{platform}.r")
                    rot, rot_w = rotations(platform)
                    M = rot if what == "dr" else rot_w
                    for j in range(3):
                        put(g.start + j, bound(d) * M[k, j])
                    if what == "dv" and ptype == "rover":
                        gv = self.layout.group(f"{platform}.v")
                        for j in range(3):
                            put(gv.start + j, bound(d) * rot[k, j])
                else:
                    put(self.layout.group(f"{platform}.{what[1]}").start + k, bound(d))
            elif owner == "self":
                put(self.layout.group(f"{m.path}.{what}").start + k, bound(d))
            else:  # the far end's term of a platform_with_same_sensor body
                far = self._far_manifestation(targets[owner], m.sensor)
                put(self.layout.group(f"{far.path}.{what}").start + k, bound(d))
        return entries


def geodetic_height(x, y, z, a: float, f: float):
    """The ellipsoidal (geodetic) height h of the body-fixed point (x, y, z) over
    the ellipsoid of revolution of equatorial radius ``a`` and flattening ``f``
    (polar radius b = a (1 - f)), and the unit outward normal n of the ellipsoid
    at the point's foot, which is the gradient of h: (h, [n_x, n_y, n_z]).

    Closed form (no iteration; SymPy or numbers): M. Heikkinen, "Geschlossene
    Formeln zur Berechnung raeumlicher geodaetischer Koordinaten aus
    rechtwinkligen Koordinaten", Zeitschrift fuer Vermessungswesen 107, 1982,
    pp. 207-211, with e^2 = 1 - b^2/a^2, e'^2 = a^2/b^2 - 1, p = sqrt(x^2 + y^2):
    F = 54 b^2 z^2, G = p^2 + (1 - e^2) z^2 - e^2 (a^2 - b^2), c = e^4 F p^2 / G^3,
    s = (1 + c + sqrt(c^2 + 2 c))^(1/3), P = F / (3 (s + 1/s + 1)^2 G^2),
    Q = sqrt(1 + 2 e^4 P), r0 = -P e^2 p / (1 + Q)
    + sqrt(a^2/2 (1 + 1/Q) - P (1 - e^2) z^2 / (Q (1 + Q)) - P p^2 / 2),
    U = sqrt((p - e^2 r0)^2 + z^2), V = sqrt((p - e^2 r0)^2 + (1 - e^2) z^2),
    z0 = b^2 z / (a V); h = U (1 - b^2 / (a V)) and the geodetic latitude has
    tan(lat) = (z + e'^2 z0) / p, so n = (x, y, z + e'^2 z0) / sqrt(p^2 + (z + e'^2 z0)^2).
    Checked against an iterative conversion in tests/model/test_surface_constraint.py."""
    a_ = sp.Float(a)
    b_ = sp.Float(a * (1.0 - f))
    e2 = sp.Float(1.0 - (1.0 - f) ** 2)
    ep2 = sp.Float(1.0 / (1.0 - f) ** 2 - 1.0)
    p2 = x**2 + y**2
    p = sp.sqrt(p2)
    F = 54 * b_**2 * z**2
    G = p2 + (1 - e2) * z**2 - e2 * (a_**2 - b_**2)
    c = e2**2 * F * p2 / G**3
    s = sp.cbrt(1 + c + sp.sqrt(c**2 + 2 * c))
    P = F / (3 * (s + 1 / s + 1) ** 2 * G**2)
    Q = sp.sqrt(1 + 2 * e2**2 * P)
    r0 = -P * e2 * p / (1 + Q) + sp.sqrt(a_**2 / 2 * (1 + 1 / Q) - P * (1 - e2) * z**2 / (Q * (1 + Q)) - P * p2 / 2)
    U = sp.sqrt((p - e2 * r0) ** 2 + z**2)
    V = sp.sqrt((p - e2 * r0) ** 2 + (1 - e2) * z**2)
    z0 = b_**2 * z / (a_ * V)
    h = U * (1 - b_**2 / (a_ * V))
    t = z + ep2 * z0
    D = sp.sqrt(p2 + t**2)
    return h, [x / D, y / D, t / D]


def formulate_measurements(mission: Mission, layout: Layout, world: World):
    f = Formulator(mission, layout, world)
    schedules, measurements = [], []
    for md in mission.measurements:
        platform, name = md.sensor.split(".", 1)
        m = mission.platforms[platform].sensors[name]
        sensor = mission.sensors[m.sensor]
        if sensor.measurement is None and sensor.sensitivity is None:
            fail(md.span, f"sensor {sensor.name} takes no measurements (it has neither `measurement` nor "
                          "`sensitivity`)", "remove this entry; its errors act through velocity_error")
        index = len(schedules)
        schedules.append(Schedule(md.sensor, md.frequency, md.off))
        assocs = list(sensor.associated_bodies)
        combos = itertools.product(*[md.bindings[a] for a in assocs]) if assocs else [()]
        for combo in combos:
            measurements.extend(f.bind(m, dict(zip(assocs, combo)), index))
    for p in mission.platforms.values():
        if p.surface_constraint is not None:
            schedules.append(Schedule(f"{p.name}.{SURFACE_NAME}", p.surface_constraint.frequency, ()))
            measurements.append(f.surface(p.name, len(schedules) - 1))
    return tuple(schedules), tuple(measurements)
