"""Constants and celestial bodies (LANGUAGE.md sections 2 and 4; thesis 2.1.1, 3.1).

A body named after a catalog entry, or with ``use: <catalog name>``, takes
every field from the catalog, overridden by what is written.  A catalog
orbit is kept only when its central body is in the mission.  One body is
the inertial origin: the only body, or the root of the ``central_body`` tree.
"""
from __future__ import annotations

from lincov.spec import quantities as Q
from lincov.spec import values as V
from lincov.spec.context import Context
from lincov.spec.diagnostics import did_you_mean, got
from lincov.spec.includes import Definition
from lincov.spec.mission import BodyDef, Constant, Ephemeris, Orbit
from lincov.spec.sections import BODY, EPHEMERIS, GRAVITY_MODELS, ORBIT, ORBIT_AXES, ELEMENTS
from lincov.spec.source import YMap, YNode, YScalar, YSeq

RESERVED = {"pi", "t", "dt", "start", "end", "underweighting", "host", "inertial", "e"}


def build_constants(ctx: Context, defs: dict[str, Definition]) -> dict[str, Constant]:
    out: dict[str, Constant] = {}
    for name, d in defs.items():
        if name in RESERVED - {"e"}:
            ctx.report.error(d.key.span, f"'{name}' is a reserved name and cannot be a constant", "choose another name")
            continue
        node = d.value
        is_vector = isinstance(node, YSeq) or (isinstance(node, YScalar) and isinstance(node.value, str) and node.value.strip().startswith("["))
        units = _units_of(node)
        if is_vector:
            v = Q.vector(node, None, ctx.report, f"constant '{name}'")
            if v is not None:
                out[name] = Constant(name, v, units, d.key.span)
        else:
            s = Q.quantity(node, None, ctx.report, f"constant '{name}'")
            if s is not None:
                out[name] = Constant(name, s, units, d.key.span)
        if name not in out:
            ctx.bad_constants[name] = 3 if is_vector else 1  # reported: a stand-in, so uses do not cascade
    return out


def _units_of(node: YNode) -> str:
    """SI units of a written quantity ("1" for a plain number)."""
    text = None
    if isinstance(node, YScalar) and isinstance(node.value, str):
        text = node.value.strip()
        if text.startswith("["):
            text = text[text.find("]") + 1 :]
        else:
            parts = text.split(None, 1)
            text = parts[1] if len(parts) > 1 else ""
    elif isinstance(node, YSeq) and node.items and isinstance(node.items[0], YScalar):
        return _units_of(node.items[0])
    if not text:
        return "1"
    return Q.si_units(text)


def _merged_fields(ctx: Context, name: str, d: Definition) -> tuple[dict[str, YNode], str | None]:
    written = V.mapping(d.value, ctx.report, f"body '{name}'", BODY)
    if written is None:
        return {}, None
    base_name = None
    use = written.get("use")
    if use is not None:
        base_name = V.name(use, ctx.report, "use")
        if base_name is not None and base_name not in ctx_catalog(ctx):
            ctx.report.error(use.span, f"unknown catalog body {got(base_name)}", did_you_mean(base_name, ctx_catalog(ctx), "catalog bodies"))
            return {}, None
        if base_name is None:
            return {}, None
    elif name in ctx_catalog(ctx):
        base_name = name
    fields: dict[str, YNode] = {}
    if base_name is not None:
        base = ctx_catalog(ctx)[base_name]
        if isinstance(base.value, YMap):
            for key, value in base.value.items():
                if key in BODY.names and key != "use":
                    fields[key] = value
        if "orbit" in fields and "orbit" in written:
            del fields["orbit"]
    for key, value in written.items():
        if key != "use":
            fields[key] = value
    if base_name is not None and "orbit" not in written:
        fields["__catalog_orbit__"] = fields.pop("orbit", None)  # type: ignore[assignment]
    return fields, base_name


def ctx_catalog(ctx: Context) -> dict[str, Definition]:
    return ctx.catalog


def build_bodies(ctx: Context, defs: dict[str, Definition]) -> dict[str, BodyDef]:
    r = ctx.report
    staged: dict[str, tuple[dict, str | None, Definition]] = {}
    for name, d in defs.items():
        if name in RESERVED:
            r.error(d.key.span, f"'{name}' is a reserved name and cannot be a body", "choose another name")
            continue
        n0 = len(r)
        fields, base = _merged_fields(ctx, name, d)
        if len(r) > n0 and not fields:
            ctx.invalid.add(name)
            continue
        staged[name] = (fields, base, d)
    out: dict[str, BodyDef] = {}
    for name, (fields, base, d) in staged.items():
        n0 = len(r)
        what = f"body '{name}'"
        span = d.key.span
        mu = Q.quantity(fields.get("mu"), "m^3/s^2", r, f"{what} mu")
        radius = Q.quantity(fields.get("radius"), "m", r, f"{what} radius")
        for req, val in (("mu", mu), ("radius", radius)):
            if req not in fields:
                r.error(span, f"{what} has no {req}", "give it, or name the body after a catalog body (or use: <catalog name>)")
        atm = Q.quantity(fields.get("atmosphere_height"), "m", r, f"{what} atmosphere_height") if "atmosphere_height" in fields else 0.0
        rot = Q.vector(fields.get("rotation"), "rad/s", r, f"{what} rotation") if "rotation" in fields else (0.0, 0.0, 0.0)
        j2 = V.number(fields.get("j2"), r, f"{what} j2") if "j2" in fields else 0.0
        flat = V.number(fields.get("flattening"), r, f"{what} flattening") if "flattening" in fields else 0.0
        if flat is not None and not 0.0 <= flat < 1.0:
            r.error(fields["flattening"].span, f"{what} flattening must be in [0, 1) (got {flat})",
                    "f = (a - b)/a: 0 for a sphere, 1/298.257223563 for WGS-84")
            flat = None
        gravity = V.enum(fields.get("gravity"), GRAVITY_MODELS, r, "gravity model") if "gravity" in fields else "point_mass"
        if gravity in ("j2", "zonal") and "j2" not in fields:
            g = fields["gravity"]
            r.error(g.span, f"{what} uses gravity: {gravity} but has no j2 coefficient", "add 'j2:' or use gravity: point_mass")
        zonals = tuple(V.number(fields.get(k), r, f"{what} {k}") if k in fields else 0.0 for k in ("j3", "j4", "j5", "j6"))
        if None in zonals:
            zonals = (0.0, 0.0, 0.0, 0.0)
            ctx.invalid.add(name)
        for val, key in ((mu, "mu"), (radius, "radius"), (atm, "atmosphere_height")):
            if val is not None and val < 0 or (key == "mu" and val is not None and val <= 0):
                r.error(fields[key].span, f"{what} {key} must be positive (got {val})", "")
        orbit = None
        if fields.get("orbit") is not None:
            orbit = _orbit(ctx, fields["orbit"], staged, name, strict=True)
        elif fields.get("__catalog_orbit__") is not None:
            cat = fields["__catalog_orbit__"]
            central = cat.get("central_body") if isinstance(cat, YMap) else None
            if isinstance(central, YScalar) and central.text in staged and central.text != name:
                orbit = _orbit(ctx, cat, staged, name, strict=False)
        if None in (mu, radius, atm, rot, j2, gravity, flat) or len(r) > n0:
            ctx.invalid.add(name)
            mu, radius, atm, j2 = (x if x is not None else 1.0 for x in (mu, radius, atm, j2))
            rot = rot or (0.0, 0.0, 0.0)
            gravity = gravity or "point_mass"
            flat = flat or 0.0
            # kept (with stand-in values) so later sections do not cascade; the mission is invalid anyway
        if fields.get("orbit") is not None and orbit is None:
            ctx.invalid.add(name)
        eph = None
        if fields.get("ephemeris") is not None:
            eph = _ephemeris(ctx, fields["ephemeris"], name, base)
            if eph is None:
                ctx.invalid.add(name)
            if fields.get("orbit") is not None:
                r.error(fields["ephemeris"].span, f"{what} has both an orbit and an ephemeris", "keep one of them")
                ctx.invalid.add(name)
            orbit = None  # the ephemeris replaces the catalog's conic
        out[name] = BodyDef(name, mu, radius, atm, rot, j2, gravity, orbit, span, base, flat, eph, zonals)  # type: ignore[arg-type]
    _check_tree(ctx, out, staged)
    return out


#: NAIF ids of the catalog bodies (NAIF "Integer ID codes" required reading): the planets'
#: barycentres for Jupiter ... Neptune, whose planet centres DE421 does not hold
NAIF_IDS = {"sun": 10, "mercury": 199, "venus": 299, "earth": 399, "moon": 301, "mars": 499,
            "jupiter": 5, "saturn": 6, "uranus": 7, "neptune": 8}
KERNELS = ("de421",)


def kernel_path(kernel: str) -> str:
    """The SPK file of a built-in kernel name: DE421 as the skyfield-data package ships it."""
    from importlib import resources

    return str(resources.files("skyfield_data") / "data" / f"{kernel}.bsp")


def _ephemeris(ctx: Context, node: YNode, name: str, base: str | None) -> Ephemeris | None:
    from pathlib import Path

    from lincov.spec.includes import is_file
    from lincov.spec.places import Places

    r = ctx.report
    what = f"ephemeris of '{name}'"
    naif = NAIF_IDS.get(base or name)
    if isinstance(node, YScalar) and isinstance(node.value, str):
        if node.value not in KERNELS:
            r.error(node.span, f"unknown ephemeris kernel {got(node.value)}",
                    f"built-in kernels: {', '.join(KERNELS)}; or give a file: ephemeris: {{file: de440s.bsp}}")
            return None
        path, kernel = kernel_path(node.value), node.value
    elif isinstance(node, YMap):
        V.check_keys(node, EPHEMERIS, r, what)
        file = V.text(node.get("file"), r, f"{what} file")
        if file is None:
            if node.get("file") is None:
                r.error(node.span, f"{what} has no file", "write ephemeris: {file: de440s.bsp}")
            return None
        p = Path(file)
        if not p.is_absolute():
            p = ctx.path.parent / p
        places = ctx.places or Places.of(ctx.path)
        if not places.admits(p):
            r.error(node.get("file").span, f"ephemeris file is outside the places a mission may read {got(file)}",
                    places.hint())
            return None
        if not is_file(p):
            r.error(node.get("file").span, f"ephemeris file not found {got(file)}",
                    f"no file {p}; paths are relative to the mission file")
            return None
        path, kernel = str(p.resolve()), ""
        if node.get("naif_id") is not None:
            v = V.number(node.get("naif_id"), r, f"{what} naif_id")
            if v is None or v != int(v):
                r.error(node.get("naif_id").span, f"{what} naif_id must be an integer NAIF id", "e.g. 301 for the Moon")
                return None
            naif = int(v)
    else:
        r.error(node.span, f"{what} must be a kernel name (de421) or a mapping {{file: ...}}", "")
        return None
    if naif is None:
        r.error(node.span, f"{what}: '{name}' is not a catalog body, so its NAIF id is unknown",
                "give it: ephemeris: {file: ..., naif_id: <id>}")
        return None
    return Ephemeris(path, naif, node.span, kernel)


def _orbit(ctx: Context, node: YNode, staged: dict, name: str, strict: bool) -> Orbit | None:
    r = ctx.report
    what = f"orbit of '{name}'"
    m = V.mapping(node, r, what, ORBIT if strict else None)
    if m is None:
        return None
    central = V.name(m.get("central_body"), r, f"{what} central_body")
    if central is not None:
        if central == name:
            r.error(m.get("central_body").span, f"body '{name}' cannot orbit itself", "")
            central = None
        elif central not in staged:
            r.error(m.get("central_body").span, f"unknown central body {got(central)}", did_you_mean(central, staged, "bodies"))
            central = None
    el = elements(ctx, m, what, with_central=True)
    axes = V.enum(m.get("axes"), ORBIT_AXES, r, f"{what} axes") if m.get("axes") is not None else "equatorial"
    if central is None or el is None or axes is None:
        return None
    return Orbit(central, *el, span=m.span, axes=axes)


def elements(ctx: Context, m: YMap, what: str, with_central: bool = False) -> tuple | None:
    """(a, e, i, raan, argp, nu) in SI from a mapping of orbit elements (thesis eq. 3-4)."""
    r = ctx.report
    a = Q.quantity(m.get("a"), "m", r, f"{what} a")
    e = V.number(m.get("e"), r, f"{what} e")
    angles = [Q.quantity(m.get(k), "rad", r, f"{what} {k}") for k in ("i", "raan", "argp", "nu")]
    if e is not None and not 0 <= e < 1:
        r.error(m.get("e").span, f"{what}: eccentricity must be in [0, 1) (got {e})", "only elliptic orbits are supported")
        e = None
    if a is not None and a <= 0:
        r.error(m.get("a").span, f"{what}: semi-major axis must be positive (got {a} m)", "")
        a = None
    if not with_central:
        V.check_keys(m, ELEMENTS, r, what)
    if None in (a, e, *angles) or any(k not in m.keys() for k in ("a", "e", "i", "raan", "argp", "nu")):
        return None
    return (a, e, *angles)


def _check_tree(ctx: Context, bodies: dict[str, BodyDef], staged: dict) -> None:
    if len(staged) <= 1 or len(bodies) != len(staged) or ctx.invalid & set(bodies):
        return
    roots = [b for b in bodies.values() if b.orbit is None and b.ephemeris is None]
    # cycles: follow central bodies
    for b in bodies.values():
        seen = {b.name}
        cur = b
        while cur.orbit is not None and cur.orbit.central_body in bodies:
            cur = bodies[cur.orbit.central_body]
            if cur.name in seen:
                ctx.report.error(b.orbit.span if b.orbit else b.span, f"the central_body chain of '{b.name}' loops back to '{cur.name}'", "one body must be the inertial origin (no orbit)")
                return
            seen.add(cur.name)
    if len(roots) > 1:
        names = ", ".join(x.name for x in roots)
        ctx.report.error(
            roots[1].span,
            f"several bodies have no orbit about a mission body (got {names})",
            "one body is the inertial origin: give the others an orbit, or add their central body (e.g. 'sun: {}')",
        )
