"""The simulation section (LANGUAGE.md section 8; thesis 2.2.3, 4.3.3).

Times are ordered (start < end), steps positive, phases contiguous and
ending at ``end``; integrator and update names are known; underweighting is
not negative.  ``start`` and ``end`` are accepted wherever a simulation time
is expected.
"""
from __future__ import annotations

from lincov.spec import quantities as Q
from lincov.spec import values as V
from lincov.spec.context import Context
from lincov.spec.mission import SimulationDef, Span
from lincov.spec.sections import INTEGRATORS, PHASE, SIM_OUTPUT, SIMULATION, UPDATES
from lincov.spec.source import YNode, YScalar

TOLERANCE = 1e-9  # s, as in SEMANTICS.md


def time_value(ctx: Context, node: YNode | None, what: str, inside: bool = True) -> float | None:
    """A simulation time in seconds; ``start``/``end`` allowed; checked inside the run."""
    if node is None:
        return None
    if isinstance(node, YScalar) and node.value in ("start", "end"):
        value = ctx.start if node.value == "start" else ctx.end
        return value
    value = Q.quantity(node, "s", ctx.report, what)
    if value is None or not inside or ctx.end is None:
        return value
    if value < ctx.start - TOLERANCE or value > ctx.end + TOLERANCE:
        ctx.report.error(
            node.span,
            f"{what} is outside the run (got {value:g} s; the run is {ctx.start:g} s to {ctx.end:g} s)",
            "give a time between simulation start and end",
        )
        return None
    return value


def times(ctx: Context, node: YNode | None, what: str) -> tuple[float, ...] | None:
    if node is None:
        return ()
    if isinstance(node, YScalar) and node.value is not None:
        v = time_value(ctx, node, what)
        return None if v is None else (v,)
    seq = V.sequence(node, ctx.report, what)
    if seq is None:
        return None
    out = [time_value(ctx, item, what) for item in seq.items]
    return None if any(v is None for v in out) else tuple(out)  # type: ignore[arg-type]


def build_simulation(ctx: Context, node: YNode | None, top_span: Span) -> SimulationDef | None:
    r = ctx.report
    if node is None:
        return None  # reported as a missing required key
    m = V.mapping(node, r, "simulation", SIMULATION)
    if m is None:
        return None
    start = Q.quantity(m.get("start"), "s", r, "simulation start") if "start" in m.keys() else 0.0
    end_node = m.get("end")
    end = Q.quantity(end_node, "s", r, "simulation end") if end_node is not None else None
    ok = start is not None and end is not None
    if ok and not end > start:
        r.error(end_node.span, f"simulation end must be after start (got end {end:g} s, start {start:g} s)", "")
        ok = False
    ctx.start = start if start is not None else 0.0
    ctx.end = end if ok else None
    phases: list[tuple[float, float]] = []
    step_node, phases_node = m.get("step"), m.get("phases")
    if isinstance(phases_node, YScalar) and phases_node.value is None:
        phases_node = None  # `phases:` left empty (LANGUAGE.md 8 writes it so, as a comment)
    if step_node is not None and phases_node is not None:
        r.error(m.key_node("phases").span, "simulation takes either step or phases, not both", "remove one")
    elif step_node is None and phases_node is None:
        r.error(m.span, "simulation needs a step or phases", "add 'step: 1 s' or 'phases: [{until: end, step: 1 s}]'")
    elif step_node is not None:
        step = _step(ctx, step_node, "simulation step")
        if step is not None and ok and step > end - start + TOLERANCE:
            r.error(step_node.span, f"simulation step is longer than the run (got {step:g} s; the run lasts {end - start:g} s)",
                    "give a step no longer than end - start")
            step = None
        if step is not None and end is not None:
            phases.append((end, step))
    else:
        seq = V.sequence(phases_node, r, "phases")
        previous = start
        for k, item in enumerate(seq.items if seq else []):
            pm = V.mapping(item, r, f"phase {k + 1}", PHASE)
            if pm is None:
                continue
            until = _until(ctx, pm.get("until"), f"phase {k + 1} until")
            step = _step(ctx, pm.get("step"), f"phase {k + 1} step")
            if until is not None and previous is not None and until <= previous + TOLERANCE:
                r.error(pm.get("until").span, f"phases must follow one another: phase {k + 1} ends at {until:g} s, not after {previous:g} s", "give increasing 'until' times")
                until = None
            if step is not None and ok and step > end - start + TOLERANCE:
                r.error(pm.get("step").span, f"phase {k + 1} step is longer than the run (got {step:g} s; the run lasts {end - start:g} s)",
                        "give a step no longer than end - start (a phase's last step is shortened to end at 'until')")
                step = None
            if until is not None and step is not None:
                phases.append((until, step))
            previous = until if until is not None else None
        if seq is not None and seq.items and end is not None:
            if phases and len(phases) == len(seq.items) and abs(phases[-1][0] - end) > TOLERANCE:
                r.error(seq.items[-1].span, f"the last phase must end at the simulation end (got until {phases[-1][0]:g} s, end {end:g} s)", "write 'until: end' in the last phase")
        if seq is not None and not seq.items:
            r.error(seq.span, "phases is empty", "give at least one {until, step}")
    uw = V.number(m.get("underweighting"), r, "underweighting") if "underweighting" in m.keys() else 0.0
    if uw is not None and uw < 0:
        r.error(m.get("underweighting").span, f"underweighting must not be negative (got {uw:g})", "beta_uw >= 0; 0 disables it")
        uw = None
    integrator = V.enum(m.get("integrator"), INTEGRATORS, r, "integrator") if "integrator" in m.keys() else "stm"
    update = V.enum(m.get("update"), UPDATES, r, "update") if "update" in m.keys() else "auto"
    every, cov_times = None, ()
    out = V.mapping(m.get("output"), r, "simulation output", SIM_OUTPUT)
    if out is not None:
        if out.get("every") is not None:
            every = _step(ctx, out.get("every"), "output every")
        cov_times = times(ctx, out.get("covariance"), "covariance output time") if ctx.end is not None else ()
    if not ok or uw is None or integrator is None or update is None or cov_times is None:
        return None
    epoch = epoch_span = None
    if m.get("epoch") is not None:
        epoch = _epoch(ctx, m.get("epoch"))
        epoch_span = m.get("epoch").span
        if epoch is None:
            return None
    return SimulationDef(start, end, tuple(phases), uw, integrator, update, every, tuple(cov_times), m.span,  # type: ignore[arg-type]
                         epoch, epoch_span)


#: Julian date of J2000.0, 2000-01-01T12:00:00 TDB
J2000_JD = 2451545.0


def _epoch(ctx: Context, node: YNode) -> float | None:
    """``2026-03-01T00:00:00 TDB`` -> TDB Julian date (TDB is uniform: no leap seconds)."""
    import datetime as dt

    r = ctx.report
    text = str(node.value).strip() if isinstance(node, YScalar) else None
    hint = "write an ISO date and time and the time scale TDB, e.g. epoch: 2026-03-01T00:00:00 TDB"
    if not text:
        r.error(node.span, "simulation epoch must be a date and time with its time scale", hint)
        return None
    parts = text.split()
    if len(parts) != 2 or parts[1] != "TDB":
        scale = parts[1] if len(parts) == 2 else "none"
        r.error(node.span, f"simulation epoch needs the time scale TDB (got {scale!r} in {text!r})",
                "ephemerides are tabulated in TDB; " + hint)
        return None
    try:
        when = dt.datetime.fromisoformat(parts[0])
    except ValueError:
        r.error(node.span, f"simulation epoch {parts[0]!r} is not an ISO date and time", hint)
        return None
    if when.tzinfo is not None:
        r.error(node.span, f"simulation epoch {parts[0]!r} has a UTC offset; TDB takes none", hint)
        return None
    delta = when - dt.datetime(2000, 1, 1, 12, 0, 0)
    return J2000_JD + delta.days + (delta.seconds + delta.microseconds * 1e-6) / 86400.0


def _step(ctx: Context, node: YNode | None, what: str) -> float | None:
    if node is None:
        return None
    value = Q.quantity(node, "s", ctx.report, what)
    if value is not None and value <= 0:
        ctx.report.error(node.span, f"{what} must be positive (got {value:g} s)", "")
        return None
    return value


def _until(ctx: Context, node: YNode | None, what: str) -> float | None:
    if node is None:
        return None
    if isinstance(node, YScalar) and node.value in ("start", "end"):
        if node.value == "start":
            ctx.report.error(node.span, f"{what} cannot be start", "a phase ends after the start")
            return None
        return ctx.end
    value = Q.quantity(node, "s", ctx.report, what)
    if value is not None and ctx.end is not None and value > ctx.end + TOLERANCE:
        ctx.report.error(node.span, f"{what} is after the simulation end (got {value:g} s, end {ctx.end:g} s)", "the last phase ends at 'end'")
        return None
    return value
