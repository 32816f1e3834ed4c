"""Platforms and their sensors (LANGUAGE.md section 6; thesis 2.1.2, 4.1.1.2, 4.3.2).

Four types, each with its required and allowed fields (``PLATFORM_FIELDS``
of the section table): vehicles and rovers follow a trajectory file,
orbiters start from six elements, beacons sit at a latitude and longitude
on a body.  A manifestation puts a sensor definition on a platform with an
implementation, the terms it models and those it only considers.
"""
from __future__ import annotations

import math
from pathlib import Path

from lincov import expr as X
from lincov.spec import quantities as Q
from lincov.spec import values as V
from lincov.spec.bodies import RESERVED, elements
from lincov.spec.context import Context, PlatformInfo
from lincov.spec.diagnostics import did_you_mean, got
from lincov.spec.expressions import span_at
from lincov.spec.mission import Elements, Manifestation, PlatformDef, SurfaceConstraint, TrajectoryEquation, TrajectoryFile
from lincov.spec.places import Places
from lincov.spec.sections import (
    MANIFESTATION,
    PLATFORM,
    PLATFORM_COMMON,
    PLATFORM_FIELDS,
    PLATFORM_TYPES,
    PROCESS_NOISE,
    SURFACE_CONSTRAINT,
    TRAJECTORY,
    TRAJECTORY_COLUMNS,
    TRAJECTORY_FRAMES,
)
from lincov.spec.source import YMap, YNode, YScalar

#: names a manifestation cannot take (they are a platform's own paths)
#: the surface pseudo-measurement's name in the log: ``<rover>.surface_constraint``
SURFACE_NAME = "surface_constraint"
MANIFESTATION_RESERVED = {"r", "v", "a", "S", "dr", "dv", "position", "velocity"}


def platform_infos(ctx: Context, node: YMap | None) -> dict[str, tuple[YScalar, YMap, PlatformInfo]]:
    """First pass: names and types (so sensors and frames can refer to platforms)."""
    out = {}
    for key, value in node.entries if node else []:
        if not V.check_name(key, ctx.report, "platform"):
            continue
        if key.text in RESERVED:
            ctx.report.error(key.span, f"'{key.text}' is a reserved name and cannot be a platform", "choose another name")
            continue
        if key.text in ctx.bodies:
            ctx.report.error(key.span, f"platform '{key.text}' has the name of a body", "bodies and platforms share one namespace")
            continue
        m = V.mapping(value, ctx.report, f"platform '{key.text}'", PLATFORM)
        if m is None:
            continue
        ptype = V.enum(m.get("type"), PLATFORM_TYPES, ctx.report, "platform type") if m.get("type") is not None else None
        cb = m.get("central_body")
        b = m.get("body")
        info = PlatformInfo(
            key.text,
            ptype,
            cb.text if isinstance(cb, YScalar) and ptype in ("vehicle", "orbiter") else None,
            b.text if isinstance(b, YScalar) and ptype in ("rover", "beacon") else None,
        )
        if info.type == "rover" and info.body:
            info.central_body = None
        out[key.text] = (key, m, info)
    return out


def build_platforms(ctx: Context, staged: dict[str, tuple[YScalar, YMap, PlatformInfo]]) -> dict[str, PlatformDef]:
    out: dict[str, PlatformDef] = {}
    for name, (key, m, info) in staged.items():
        p = _platform(ctx, name, key, m, info)
        if p is not None:
            out[name] = p
    return out


def _body_ref(ctx: Context, node: YNode | None, what: str) -> str | None:
    name = V.name(node, ctx.report, what)
    if name is None:
        return None
    if name in ctx.invalid:
        return name  # reported where the body is defined
    if name not in ctx.bodies:
        hint = did_you_mean(name, ctx.bodies, "bodies")
        if name in ctx.catalog:
            hint = f"'{name}' is a catalog body: add '{name}: {{}}' under bodies"
        ctx.report.error(node.span, f"{what} must be a body of the mission {got(name)}", hint)
        return None
    return name


def _platform(ctx: Context, name: str, key: YScalar, m: YMap, info: PlatformInfo) -> PlatformDef | None:
    r = ctx.report
    n_before = len(r)
    what = f"platform '{name}'"
    ptype = info.type
    if ptype is None:
        return None
    rules = PLATFORM_FIELDS[ptype]
    article = "an" if ptype[0] in "aeiou" else "a"
    allowed = set(rules["allowed"]) | set(PLATFORM_COMMON)
    for k, _ in m.entries:
        if k.text in PLATFORM.names and k.text not in allowed:
            r.error(k.span, f"'{k.text}' is not a field of {article} {ptype} ({what})", f"{article} {ptype} takes: {', '.join(sorted(allowed - {'type', 'description'}))}")
    for req in rules["required"]:
        if req not in m.keys():
            r.error(m.span, f"{what} ({article} {ptype}) is missing the required key '{req}'", f"add '{req}:'")
    central = _body_ref(ctx, m.get("central_body"), "central_body") if "central_body" in allowed else None
    body = _body_ref(ctx, m.get("body"), "body") if "body" in allowed else None
    trajectory = None
    if "trajectory" in allowed and m.get("trajectory") is not None:
        trajectory = _trajectory(ctx, m.get("trajectory"), what, ptype, central)
    el = None
    if "elements" in allowed and m.get("elements") is not None:
        em = V.mapping(m.get("elements"), r, f"elements of '{name}'")
        t = elements(ctx, em, f"elements of '{name}'") if em is not None else None
        el = Elements(*t, span=em.span) if t is not None else None
    third: list[str] = []
    if "third_bodies" in allowed and m.get("third_bodies") is not None:
        for tb, node in V.names(m.get("third_bodies"), r, "third_bodies") or []:
            ref = _body_ref(ctx, node, "third_bodies")
            if ref is None:
                continue
            if ref == central:
                r.error(node.span, f"{what}: its central body '{ref}' cannot also be a third body",
                        "its gravity is already the central field")
            elif ref in third:
                r.error(node.span, f"{what}: third body '{ref}' is listed twice", "")
            else:
                third.append(ref)
        if not central and third:
            r.error(m.get("third_bodies").span, f"{what} has third_bodies but no central_body",
                    "third-body perturbations are written about a central body: add 'central_body:'")
    lat = lon = alt = None
    mask = 0.0
    if ptype == "beacon":
        lat = Q.quantity(m.get("latitude"), "rad", r, "latitude")
        lon = Q.quantity(m.get("longitude"), "rad", r, "longitude")
        alt = Q.quantity(m.get("altitude"), "m", r, "altitude") if m.get("altitude") is not None else 0.0
        if lat is not None and abs(lat) > math.pi / 2 + 1e-12:
            r.error(m.get("latitude").span, f"latitude must be within [-90 deg, 90 deg] (got {math.degrees(lat):g} deg)", "")
        if m.get("elevation_mask") is not None:
            mask = Q.quantity(m.get("elevation_mask"), "rad", r, "elevation_mask")
            if mask is not None and not (0 <= mask < math.pi / 2):
                r.error(m.get("elevation_mask").span, f"elevation_mask must be within [0, 90 deg) (got {math.degrees(mask):g} deg)", "")
    noise = None
    if m.get("process_noise") is not None:
        pm = V.mapping(m.get("process_noise"), r, "process_noise", PROCESS_NOISE)
        if pm is not None and pm.get("velocity") is not None:
            noise = Q.vector(pm.get("velocity"), "m^2/s^3", r, "process_noise velocity", repeat=True)
            if noise is not None and any(x < 0 for x in noise):
                shown = ", ".join(f"{x:g}" for x in noise)
                r.error(pm.get("velocity").span, f"process_noise velocity must not be negative (got {shown})", "a noise intensity is >= 0")
    surface = None
    if m.get("surface_constraint") is not None:
        sc = V.mapping(m.get("surface_constraint"), r, "surface_constraint", SURFACE_CONSTRAINT)
        if sc is not None:
            sigma = Q.quantity(sc.get("sigma"), "m", r, "surface_constraint sigma")
            freq = Q.quantity(sc.get("frequency"), "Hz", r, "surface_constraint frequency")
            if sigma is not None and sigma <= 0:
                r.error(sc.get("sigma").span, f"surface_constraint sigma must be positive (got {sigma:g} m)",
                        "a pseudo-measurement of the height needs a noise: e.g. 1 m")
                sigma = None
            if freq is not None and freq <= 0:
                r.error(sc.get("frequency").span, f"surface_constraint frequency must be positive (got {freq:g} Hz)", "")
                freq = None
            if sigma is not None and freq is not None:
                surface = SurfaceConstraint(sigma, freq, sc.span)
    attitude = None
    if m.get("attitude") is not None:
        attitude = frame_text(ctx, m.get("attitude"), "attitude")
    consider: list[str] = []
    for c, item in V.names(m.get("consider"), r, "consider") or []:
        ok = ("position", "velocity") if ptype != "beacon" else ("position",)
        if c not in ok:
            r.error(item.span, f"unknown platform consider state {got(c)} for a {ptype}", did_you_mean(c, ok, "platform states"))
        elif c in consider:
            r.error(item.span, f"'{c}' is listed twice in consider", "")
        else:
            consider.append(c)
    sensors: dict[str, Manifestation] = {}
    sm = V.mapping(m.get("sensors"), r, f"sensors of '{name}'")
    for skey, svalue in sm.entries if sm else []:
        if not V.check_name(skey, r, "sensor manifestation"):
            ctx.invalid.add(f"{name}.{skey.text}")
            continue
        if skey.text in MANIFESTATION_RESERVED:
            r.error(skey.span, f"'{skey.text}' cannot name a sensor on a platform", "it is a platform state path; choose another name")
            ctx.invalid.add(f"{name}.{skey.text}")
            continue
        man = _manifestation(ctx, name, skey, svalue)
        if man is not None:
            sensors[skey.text] = man
        else:
            ctx.invalid.add(f"{name}.{skey.text}")
    _coupled(ctx, name, sensors)
    if len(r) > n_before:
        ctx.invalid.add(name)  # kept, so later sections do not cascade; the mission is invalid anyway
    if mask is None:
        mask = 0.0
    if surface is not None and SURFACE_NAME in sensors:
        r.error(sensors[SURFACE_NAME].span, f"'{SURFACE_NAME}' cannot name a sensor of '{name}', which has a surface_constraint",
                "the surface pseudo-measurement is logged under that name: choose another")
    return PlatformDef(name, ptype, central, body, trajectory, el, lat, lon, alt, mask, noise, attitude, tuple(consider), sensors, key.span, tuple(third), surface)  # type: ignore[arg-type]


def coupled_manifestation(sensors: dict[str, Manifestation], sensor: str) -> list[Manifestation]:
    """The host's manifestations of sensor definition ``sensor`` (a coupled
    reference ``host.<sensor>.<term>`` needs exactly one)."""
    return [m for m in sensors.values() if m.sensor == sensor]


def _coupled(ctx: Context, platform: str, sensors: dict[str, Manifestation]) -> None:
    """Coupled sensors (issue 14): a sensor using ``host.<sensor>.<term>`` needs
    its host to carry exactly one manifestation of <sensor>, modelling <term>."""
    for man in sensors.values():
        sensor = ctx.sensors.get(man.sensor)
        for ref in sensor.coupled if sensor is not None else ():
            other, term = ref.split(".", 1)
            found = coupled_manifestation(sensors, other)
            uses = f"sensor '{man.name}' of '{platform}' ({man.sensor}) uses host.{ref}"
            if not found:
                ctx.report.error(man.span, f"{uses}, but '{platform}' carries no '{other}' sensor",
                                 f"mount one on '{platform}': sensors: {{{other}: {{sensor: {other}}}}}")
            elif len(found) > 1:
                ctx.report.error(man.span, f"{uses}, but '{platform}' carries {len(found)} '{other}' sensors "
                                 f"({', '.join(m.name for m in found)}): host.{other} is ambiguous",
                                 f"keep one '{other}' sensor on '{platform}'")
            elif term not in found[0].model:
                ctx.report.error(man.span, f"{uses}, but {found[0].path} does not model '{term}'",
                                 f"add '{term}' to the model of {found[0].path}")


def frame_text(ctx: Context, node: YNode, what: str) -> str | None:
    """A frame reference written as text (attitude, covariance frame)."""
    text = V.text(node, ctx.report, what)
    if text is None:
        return None
    try:
        tree = X.parse(text)
        ctx.check_frame_node(tree)
    except X.ExprError as exc:
        span = span_at(node, exc.offset) if isinstance(node, YScalar) else node.span
        ctx.report.error(span, f"{what}: {exc.message}", exc.hint or "")
        return None
    except RecursionError:
        ctx.report.error(node.span, f"{what}: expression nested too deeply", "")
        return None
    return text


def _trajectory(ctx: Context, node: YNode, what: str, ptype: str, central: str | None) -> TrajectoryFile | None:
    r = ctx.report
    tm = V.mapping(node, r, f"trajectory of {what}", TRAJECTORY)
    if tm is None:
        return None
    if tm.get("r") is not None or tm.get("file") is None:
        return _trajectory_equation(ctx, tm, what, ptype, central)
    for k in ("v", "a"):
        if tm.get(k) is not None:
            r.error(tm.key_node(k).span, f"trajectory '{k}' goes with 'r' (equations of t), not with a file",
                    "a file's velocity and acceleration are its columns")
    file = V.text(tm.get("file"), r, "trajectory file")
    path = None
    if file is not None:
        path = Path(file)
        if not path.is_absolute():
            path = ctx.path.parent / path
        from lincov.spec.includes import is_file

        places = ctx.places or Places.of(ctx.path)
        if not places.admits(path):
            r.error(tm.get("file").span, f"trajectory file is outside the places a mission may read {got(file)}", places.hint())
            path = None
        elif not is_file(path):
            r.error(tm.get("file").span, f"trajectory file not found {got(file)}", f"no file {path}; paths are relative to the mission file")
            path = None
    cols: list[str] = []
    unknown = False
    for c, item in V.names(tm.get("columns"), r, "trajectory columns", single_ok=False) or []:
        if c not in TRAJECTORY_COLUMNS:
            r.error(item.span, f"unknown trajectory column {got(c)}", did_you_mean(c, TRAJECTORY_COLUMNS, "columns"))
            unknown = True
        elif c in cols:
            r.error(item.span, f"trajectory column '{c}' is listed twice", "")
        else:
            cols.append(c)
    if tm.get("columns") is not None and not unknown:
        missing = [c for c in ("t", "x", "y", "z") if c not in cols]
        if missing:
            r.error(tm.get("columns").span, f"trajectory columns must include t, x, y and z (missing {', '.join(missing)})", "")
        for group in (("vx", "vy", "vz"), ("ax", "ay", "az")):
            have = [c for c in group if c in cols]
            if have and len(have) != 3:
                r.error(tm.get("columns").span, f"trajectory columns {', '.join(group)} go together (got {', '.join(have)})", "give all three or none")
    default_frame = "body_fixed" if ptype == "rover" else "inertial"
    frame = V.enum(tm.get("frame"), TRAJECTORY_FRAMES, r, "trajectory frame") if tm.get("frame") is not None else default_frame
    if frame == "body_fixed" and ptype == "vehicle" and central is None:
        r.error(tm.get("frame").span, "a body_fixed trajectory needs the vehicle's central_body", "add 'central_body:' or use frame: inertial")
    if tm.get("columns") is None:
        r.error(tm.span, "a trajectory file needs its 'columns'", "e.g. columns: [t, x, y, z, vx, vy, vz]")
    if path is None or frame is None or tm.get("columns") is None:
        return None
    return TrajectoryFile(str(path.resolve()), tuple(cols), frame, tm.span)  # type: ignore[arg-type]


_TRAJECTORY_UNITS = {"r": ("m", "a position"), "v": ("m/s", "a velocity"), "a": ("m/s^2", "an acceleration")}


def _trajectory_equation(ctx: Context, tm: YMap, what: str, ptype: str, central: str | None) -> TrajectoryEquation | None:
    """``trajectory: {r: "<3-vector of t>", v: ..., a: ...}`` (thesis 3.2): 3-vector
    expressions of t, constants and the bodies' properties, in m, m/s, m/s^2."""
    from lincov.spec.expressions import Expected

    r = ctx.report
    n_before = len(r)
    if tm.get("file") is not None:
        r.error(tm.key_node("file").span, "a trajectory takes 'file' or 'r', not both",
                "a table (file, columns) or equations of t (r, v, a)")
    elif tm.get("columns") is not None:
        r.error(tm.key_node("columns").span, "trajectory 'columns' go with a file, not with 'r'", "remove 'columns'")
    if tm.get("r") is None:
        r.error(tm.span, f"the trajectory of {what} needs 'file' (a table) or 'r' (equations of t)",
                "e.g. r: \"[7e6*cos(1e-3*t), 7e6*sin(1e-3*t), 0]\"")
        return None
    platforms = tuple(f"{p}." for p in ctx.platform_info)
    values = {k: v for k, v in ctx.common_values().items() if not k.startswith(platforms)}
    scope = X.Scope(values, {}, "a trajectory equation")
    scope.unavailable = {k: "a trajectory is an equation of t, constants and bodies; platforms' states are not known there"  # type: ignore[attr-defined]
                         for k in ctx.common_values() if k.startswith(platforms)}
    units = ctx.common_units()
    exprs = {}
    for key in ("r", "v", "a"):
        if tm.get(key) is None:
            exprs[key] = None
            continue
        u, word = _TRAJECTORY_UNITS[key]
        exprs[key], _ = ctx.checker.check(tm.get(key), scope, f"trajectory {key}", ("vector",), units,
                                          Expected(u, word, f"the nominal {word[2:] if word.startswith('a ') else word[3:]} in SI, as a 3-vector of t"))
    default_frame = "body_fixed" if ptype == "rover" else "inertial"
    frame = V.enum(tm.get("frame"), TRAJECTORY_FRAMES, r, "trajectory frame") if tm.get("frame") is not None else default_frame
    if frame == "body_fixed" and ptype == "vehicle" and central is None:
        r.error(tm.get("frame").span, "a body_fixed trajectory needs the vehicle's central_body", "add 'central_body:' or use frame: inertial")
    if len(r) > n_before or exprs["r"] is None or frame is None:
        return None
    return TrajectoryEquation(exprs["r"], exprs["v"], exprs["a"], frame, tm.span)  # type: ignore[arg-type]


def _manifestation(ctx: Context, platform: str, key: YScalar, node: YNode) -> Manifestation | None:
    r = ctx.report
    what = f"sensor '{key.text}' of '{platform}'"
    mm = V.mapping(node, r, what, MANIFESTATION)
    if mm is None:
        return None
    sname = V.name(mm.get("sensor"), r, "sensor")
    if sname is None:
        return None
    sensor = ctx.sensors.get(sname)
    if sensor is None:
        if sname not in ctx.sensor_names and sname not in ctx.invalid:
            r.error(mm.get("sensor").span, f"unknown sensor {got(sname)}", did_you_mean(sname, ctx.sensor_names, "sensors") + _include_hint(sname))
        return None  # an invalid definition has been reported where it is written
    impl = None
    if mm.get("implementation") is not None:
        impl = V.name(mm.get("implementation"), r, "implementation")
        if impl is not None and impl not in sensor.implementations:
            r.error(mm.get("implementation").span, f"unknown implementation {got(impl)} of sensor '{sname}'", did_you_mean(impl, sensor.implementations, "implementations"))
            impl = None
        if impl is None:
            return None
    else:
        impl = sensor.default_implementation
        if impl is None:
            if sensor.implementations:
                r.error(mm.span, f"{what} needs an implementation (sensor '{sname}' has no default_implementation)", did_you_mean("", sensor.implementations, "implementations"))
                return None
            if sensor.parameters:
                r.error(mm.span, f"sensor '{sname}' has parameters but no implementation to value them", "add an implementation to the sensor definition")
                return None
            impl = ""
    terms = list(sensor.error_terms)
    model = list(terms)
    if mm.get("model") is not None:
        listed: list[str] = []
        for t, item in V.names(mm.get("model"), r, "model") or []:
            if t not in terms:
                r.error(item.span, f"unknown error term {got(t)} in model of {what}", did_you_mean(t, terms, f"error terms of '{sname}'"))
            elif t in listed:
                r.error(item.span, f"error term '{t}' is listed twice in model", "")
            else:
                listed.append(t)
        model = [t for t in terms if t in listed]
    consider: list[str] = []
    for t, item in V.names(mm.get("consider"), r, "consider") or []:
        if t not in terms:
            r.error(item.span, f"unknown error term {got(t)} in consider of {what}", did_you_mean(t, terms, f"error terms of '{sname}'"))
        elif t not in model:
            r.error(item.span, f"consider term '{t}' is not in the model of {what}", f"add '{t}' to model; consider states are modelled states that are never updated")
        elif t in consider:
            r.error(item.span, f"error term '{t}' is listed twice in consider", "")
        else:
            consider.append(t)
    consider = [t for t in model if t in consider]
    return Manifestation(key.text, platform, sname, impl, tuple(model), tuple(consider), key.span)


def _include_hint(name: str) -> str:
    from lincov.spec.includes import library_root

    from lincov.spec.includes import is_file

    if is_file(library_root() / "sensors" / f"{name}.yaml"):
        return f"; the built-in library has it: add 'lib:sensors/{name}' to include"
    return ""
