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
from lincov.model.layout import Layout
from lincov.model.problem import Constraint, Measurement, Schedule, state_symbol
from lincov.model.signals import QUANTITIES, World, signal_symbol, skew
from lincov.spec.mission import Manifestation, Mission


@dataclass
class Template:
    h: sp.Expr | None  # measurement model
    b: dict[str, sp.Expr]  # generic error-state key -> d h / d key (see _keys)
    variance: sp.Expr
    constraints: list[tuple[str, sp.Basic, str]]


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
        if sensor.measurement is not None:
            h = build_in(sensor.measurement, scope)
            for key_, syms in error_syms.items():
                for k, s in enumerate(syms):
                    d = sp.diff(h, s).xreplace(zero)
                    if d != 0:
                        b[f"{key_}[{k}]" if len(syms) == 3 else key_] = d
        if sensor.sensitivity is not None:
            given: dict[str, sp.Expr] = {}
            for skey, e in sensor.sensitivity.items():
                val = build_in(e, scope)
                syms = error_syms.get(skey)
                if syms is None:
                    continue  # a term left out of the model, or a beacon's velocity: dropped
                vals = _flat(val)
                if len(vals) != len(syms):
                    fail(e.span, f"sensitivity {skey} has {len(vals)} components, the error state has {len(syms)}")
                for k, v in enumerate(vals):
                    if v != 0:
                        given[f"{skey}[{k}]" if len(syms) == 3 else skey] = v
            if h is not None:
                self._check_agree(sensor, b, given)
            else:
                b = given
        variance = build_in(sensor.variance, scope) if sensor.variance is not None else sp.Integer(0)
        constraints = []
        for c in sensor.constraints:
            constraints.extend(self._constraint(c, scope, targets, key))
        tpl = Template(h, b, variance, constraints)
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
    def bind(self, m: Manifestation, targets: dict[str, str], schedule: int) -> Measurement:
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

        # error-state key -> state index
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
        for key, d in tpl.b.items():
            base, _, comp = key.partition("[")
            k = int(comp[:-1]) if comp else 0
            owner, what = base.split(".", 1) if "." in base else ("self", base)
            if what in ("dr", "dv"):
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
        sens = tuple(sorted((i, v) for i, v in entries.items() if v != 0))
        constraints = []
        for kind, payload, label in tpl.constraints:
            if kind == "expr":
                constraints.append(Constraint("expr", bound(payload), label))
            else:
                constraints.extend(self._geometry(payload, m, targets))
        constraints = tuple(constraints)
        model = None
        if tpl.h is not None:
            # error terms enter h as their values: the generic term symbols of the
            # manifestation (self.<term>) and of far ends (<assoc>.<term>) become the
            # state symbols of their indices (lincov.filter evaluates h at a full state)
            terms: dict = {}
            owners = {"self": m}
            for assoc, name in targets.items():
                far = self._far_manifestation(name, m.sensor) if name in mission.platforms else None
                if far is not None:
                    owners[assoc] = far
            for owner, man in owners.items():
                for tname in man.model:
                    g = self.layout.group(f"{man.path}.{tname}")
                    if g.size == 1:
                        terms[sp.Symbol(f"{owner}.{tname}", real=True)] = state_symbol(g.start)
                    for k in range(g.size):
                        terms[sp.Symbol(f"{owner}.{tname}[{k}]", real=True)] = state_symbol(g.start + k)
            model = bound(tpl.h).xreplace(terms)
        target = "+".join(targets.values())
        return Measurement(
            name=f"{m.path}->{target}" if target else m.path,
            sensor=m.path,
            target=target,
            schedule=schedule,
            sensitivity=sens,
            variance=bound(tpl.variance),
            constraints=constraints,
            variance_source=(f"{sensor_def.variance.span}: variance '{sensor_def.variance.text}'"
                             if sensor_def.variance is not None else ""),
            model=model,
        )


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
            measurements.append(f.bind(m, dict(zip(assocs, combo)), index))
    return tuple(schedules), tuple(measurements)
