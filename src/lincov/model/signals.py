"""Nominal signals and the SymPy values that mission names stand for.

The formulation turns every mission name an expression can use (LANGUAGE.md
section 3 "Names and their sources") into a SymPy value: platform states
become the per-component signal symbols of the Problem, the single celestial
body sits at the origin with zero state, constants and mission loads become
numbers, and frames become direction cosine matrices built from the signals.
"""
from __future__ import annotations

import sympy as sp

from lincov import expr as ex
from lincov.model.problem import Signal, T
from lincov.spec.mission import BodyDef, Mission

QUANTITIES = ("r", "v", "a", "S")
ZERO3 = sp.ImmutableMatrix([0, 0, 0])


def vec(values) -> sp.ImmutableMatrix:
    return sp.ImmutableMatrix([sp.sympify(v) for v in values])


def signal_symbol(obj: str, quantity: str, k: int) -> sp.Symbol:
    return sp.Symbol(f"{obj}.{quantity}[{k}]", real=True)


def platform_signals(name: str) -> list[Signal]:
    return [Signal(name, q, k, signal_symbol(name, q, k)) for q in QUANTITIES for k in range(3)]


def platform_vector(name: str, quantity: str) -> sp.ImmutableMatrix:
    return sp.ImmutableMatrix([signal_symbol(name, quantity, k) for k in range(3)])


def skew(w) -> sp.ImmutableMatrix:
    """Thesis 3.1 M_x(V): the cross-product matrix, skew(w) * v = w x v."""
    x, y, z = w
    return sp.ImmutableMatrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def body_rotation(body: BodyDef) -> sp.ImmutableMatrix:
    """Body-fixed to inertial DCM R(t) = exp(skew(w) t) by Rodrigues' formula
    (SEMANTICS.md: body frame equal to the inertial frame at t = 0)."""
    w = [float(c) for c in body.rotation]
    rate = sum(c * c for c in w) ** 0.5
    if rate == 0.0:
        return sp.ImmutableMatrix(sp.eye(3))
    axis = [c / rate for c in w]
    K = sp.Matrix(skew(axis))
    angle = rate * T
    R = sp.eye(3) + sp.sin(angle) * K + (1 - sp.cos(angle)) * (K * K)
    return sp.ImmutableMatrix(R)


def gravity(body: BodyDef, r: sp.ImmutableMatrix) -> sp.ImmutableMatrix:
    """Gravitational acceleration of ``body`` at inertial position ``r``.

    Point mass: a = -mu r / |r|^3.  With J2 (zonal, about the unit pole p;
    Vallado, *Fundamentals of Astrodynamics*, 4th ed., eq. 8-30 written
    about a general pole): with z = p.r and k = 3/2 J2 (R/|r|)^2,
    a = -mu/|r|^3 [ (1 - k (5 z^2/|r|^2 - 1)) r + 2 k z p ].
    """
    x = sp.Matrix(r)
    rn2 = (x.T * x)[0]
    rn = sp.sqrt(rn2)
    a = -body.mu * x / rn**3
    if body.gravity == "j2" and body.j2:
        w = [float(c) for c in body.rotation]
        wn = sum(c * c for c in w) ** 0.5
        p = sp.Matrix([c / wn for c in w]) if wn else sp.Matrix([0, 0, 1])
        z = (p.T * x)[0]
        k = sp.Rational(3, 2) * body.j2 * body.radius**2 / rn2
        a = -body.mu / rn**3 * ((1 - k * (5 * z**2 / rn2 - 1)) * x + 2 * k * z * p)
    return sp.ImmutableMatrix(a)


_GRADIENTS: dict = {}


def gravity_gradient(body: BodyDef, r: sp.ImmutableMatrix) -> sp.ImmutableMatrix:
    """G_R = d g / d r (thesis 3.1: (3 i_R i_R' - I) mu / r^3 for a point mass),
    taken symbolically from :func:`gravity` so J2 comes along exactly; derived
    once per body model and bound to each platform's position by substitution."""
    key = (body.mu, body.radius, body.j2, body.gravity, tuple(body.rotation))
    generic = sp.ImmutableMatrix(sp.symbols("gr0:3", real=True))
    if key not in _GRADIENTS:
        _GRADIENTS[key] = sp.ImmutableMatrix(sp.Matrix(gravity(body, generic)).jacobian(sp.Matrix(generic)))
    return _GRADIENTS[key].xreplace(dict(zip(generic, r)))


def unit(v: sp.Matrix) -> sp.Matrix:
    v = sp.Matrix(v)
    return v / sp.sqrt((v.T * v)[0])


def ric_dcm(r, v) -> sp.ImmutableMatrix:
    """Inertial -> RIC (radial, in-track, cross-track) DCM; rows are the axes."""
    r, v = sp.Matrix(r), sp.Matrix(v)
    i_r = unit(r)
    i_c = unit(r.cross(v))
    i_i = i_c.cross(i_r)
    return sp.ImmutableMatrix(sp.Matrix.vstack(i_r.T, i_i.T, i_c.T))


def enu_dcm(site_r, pole) -> sp.ImmutableMatrix:
    """Inertial -> local east, north, up of a site on a spherical body."""
    up = unit(site_r)
    p = sp.Matrix(pole)
    east = unit(p.cross(up))
    north = up.cross(east)
    return sp.ImmutableMatrix(sp.Matrix.vstack(east.T, north.T, up.T))


AXES = {"x": 0, "y": 1, "z": 2}


def two_vector_dcm(primary_axis: str, primary, secondary_axis: str, secondary) -> sp.ImmutableMatrix:
    """Thesis 4.3.1: the primary direction fixes one axis, the part of the
    secondary direction normal to it a second, and the third completes a
    right-handed frame.  Returns the inertial -> frame DCM (rows = axes)."""
    a = unit(primary)
    s = sp.Matrix(secondary)
    b = unit(s - (a.T * s)[0] * a)
    i, j = AXES[primary_axis], AXES[secondary_axis]
    k = 3 - i - j
    axes = [None, None, None]
    axes[i], axes[j] = a, b
    # right-handed: e_k = e_i x e_j when (i, j, k) is a cyclic permutation
    cyclic = (j - i) % 3 == 1
    axes[k] = a.cross(b) if cyclic else b.cross(a)
    return sp.ImmutableMatrix(sp.Matrix.vstack(*[ax.T for ax in axes]))


def attitude_frame(text: str) -> tuple[str, str | None]:
    """A frame reference as written (``ric(sat1)``, ``los``) -> (frame, argument)."""
    node = ex.parse(text)
    if isinstance(node, ex.Name):
        return node.dotted, None
    if isinstance(node, ex.Call) and len(node.args) == 1 and isinstance(node.args[0], ex.Name):
        return node.func, node.args[0].dotted
    raise ValueError(f"not a frame reference: {text!r}")


class World:
    """The nominal world of a single-body mission as SymPy values."""

    def __init__(self, mission: Mission):
        self.mission = mission
        self.body: BodyDef | None = next(iter(mission.bodies.values()), None)
        self.rotation = body_rotation(self.body) if self.body else sp.ImmutableMatrix(sp.eye(3))

    # ---- states of platforms and bodies
    def state(self, name: str, quantity: str) -> sp.ImmutableMatrix:
        if name in self.mission.platforms:
            return platform_vector(name, quantity)
        if name in self.mission.bodies:
            return ZERO3  # the single body is the inertial origin (thesis 4.4.1)
        raise KeyError(name)

    def body_values(self, prefix: str, body: BodyDef) -> dict:
        w = vec(body.rotation)
        return {
            f"{prefix}.r": ZERO3,
            f"{prefix}.v": ZERO3,
            f"{prefix}.a": ZERO3,
            f"{prefix}.mu": sp.Float(body.mu),
            f"{prefix}.radius": sp.Float(body.radius),
            f"{prefix}.atmosphere_height": sp.Float(body.atmosphere_height),
            f"{prefix}.rotation": w,
            f"{prefix}.j2": sp.Float(body.j2),
        }

    def platform_values(self, prefix: str, platform: str) -> dict:
        return {f"{prefix}.{q}": platform_vector(platform, q) for q in QUANTITIES}

    def object_values(self, prefix: str, name: str) -> dict:
        if name in self.mission.bodies:
            return self.body_values(prefix, self.mission.bodies[name])
        return self.platform_values(prefix, name)

    def global_values(self) -> dict:
        """Names every expression may use: pi, constants, every body and
        platform by name, simulation parameters."""
        m = self.mission
        values: dict = {"pi": sp.pi, "t": T}
        for c in m.constants.values():
            values[c.name] = vec(c.value) if isinstance(c.value, tuple) else sp.Float(c.value)
        for name in m.bodies:
            values.update(self.object_values(name, name))
        for name in m.platforms:
            values.update(self.object_values(name, name))
        sim = m.simulation
        values["start"] = sp.Float(sim.start)
        values["end"] = sp.Float(sim.end)
        values["underweighting"] = sp.Float(sim.underweighting)
        # the step in effect at t (phases are contiguous)
        pieces = [(sp.Float(step), T <= until) for until, step in sim.phases[:-1]]
        pieces.append((sp.Float(sim.phases[-1][1]), True))
        values["dt"] = sp.Piecewise(*pieces) if len(pieces) > 1 else pieces[0][0]
        return values

    # ---- frames
    def frame_to_inertial(self, frame: str, arg: str | None = None, actual: dict[str, str] | None = None,
                          _depth: int = 0) -> sp.ImmutableMatrix:
        """DCM from ``frame`` to inertial: v_inertial = C v_frame.

        ``actual`` maps the generic names of a sensor template (``host``,
        ``other``) to the actual platforms, whose ``attitude`` gives ``body()``.
        The attitude frame (any frame of LANGUAGE.md section 9) is built on the
        actual platforms' nominal states: the body frame follows the nominal
        trajectory, so a sensitivity is not differentiated through it."""
        m = self.mission
        if frame == "inertial":
            return sp.ImmutableMatrix(sp.eye(3))
        if frame == "body_fixed":
            return self.rotation
        if frame == "body":
            p = m.platforms[(actual or {}).get(arg, arg)]
            if p.attitude in (None, "inertial"):
                return sp.ImmutableMatrix(sp.eye(3))
            if _depth > 8:
                raise ValueError(f"the attitude of '{p.name}' refers to body frames in a loop")
            inner, inner_arg = attitude_frame(p.attitude)
            return self.frame_to_inertial(inner, inner_arg, None, _depth + 1)
        if frame == "ric":
            return ric_dcm(platform_vector(arg, "r"), platform_vector(arg, "v")).T
        if frame == "enu":
            pole = vec(self.body.rotation) if self.body and any(self.body.rotation) else vec((0, 0, 1))
            return enu_dcm(platform_vector(arg, "r"), pole).T
        if frame in m.frames:
            from lincov.model.expressions import build  # late: frames use expressions

            f = m.frames[frame]
            scope_values = self.global_values()
            prim = build(f.primary, scope_values, self)
            sec = build(f.secondary, scope_values, self)
            return two_vector_dcm(f.primary_axis, prim, f.secondary_axis, sec).T
        raise KeyError(frame)
