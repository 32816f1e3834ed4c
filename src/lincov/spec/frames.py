"""Custom frames (LANGUAGE.md section 9; thesis 4.3.1).

A custom frame gives a primary axis and direction and a secondary axis and
direction (3-vector expressions of the nominal states); the secondary is
made normal to the primary and the third axis completes a right-handed frame.
"""
from __future__ import annotations

from lincov.spec import values as V
from lincov.spec.context import BUILTIN_FRAMES, Context
from lincov.spec.mission import FrameDef
from lincov.spec.sections import AXES, AXIS_DIRECTION, FRAME
from lincov.spec.source import YMap, YScalar


def frame_names(ctx: Context, node: YMap | None) -> dict[str, tuple[YScalar, object]]:
    out = {}
    for key, value in node.entries if node else []:
        if not V.check_name(key, ctx.report, "frame"):
            continue
        if key.text in BUILTIN_FRAMES:
            ctx.report.error(key.span, f"'{key.text}' is a built-in frame and cannot be redefined", "choose another name")
            continue
        out[key.text] = (key, value)
    return out


def build_frames(ctx: Context, staged: dict[str, tuple[YScalar, object]]) -> dict[str, FrameDef]:
    r = ctx.report
    out: dict[str, FrameDef] = {}
    scope = ctx.scope({}, "a frame direction")
    units = ctx.common_units()
    for name, (key, value) in staged.items():
        m = V.mapping(value, r, f"frame '{name}'", FRAME)
        if m is None:
            continue
        parts = []
        for which in ("primary", "secondary"):
            am = V.mapping(m.get(which), r, f"{which} of frame '{name}'", AXIS_DIRECTION)
            if am is None:
                parts.append(None)
                continue
            axis = V.enum(am.get("axis"), AXES, r, "axis") if am.get("axis") is not None else None
            direction, value = ctx.checker.check(am.get("direction"), scope, f"{which} direction of frame '{name}'", ("vector",),
                                                 units)
            direction = direction if value is not None else None
            parts.append((axis, direction, am))
        if None in parts or any(p[0] is None or p[1] is None for p in parts):
            continue
        (pa, pd, _), (sa, sd, sm) = parts
        if pa == sa:
            r.error(sm.get("axis").span, f"frame '{name}': the secondary axis must differ from the primary (got {sa} twice)", f"use one of {', '.join(a for a in AXES if a != pa)}")
            continue
        out[name] = FrameDef(name, pa, pd, sa, sd, key.span)  # type: ignore[arg-type]
    return out
