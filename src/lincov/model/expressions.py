"""Mission expressions to SymPy, with the actual bodies bound.

The spec stage has already checked names and shapes against placeholders;
here the same trees are built again against the nominal world (signals,
numbers, direction cosine matrices).  A failure here is still reported as a
diagnostic at the expression's place in the file.
"""
from __future__ import annotations

import sympy as sp

from lincov import expr as ex
from lincov.spec.mission import Expr
from lincov.spec.diagnostics import Diagnostic, SpecError


class FormulationError(SpecError):
    """A mission that validated but cannot be formulated (exit code 1)."""


def fail(span, message: str, hint: str | None = None):
    raise FormulationError([Diagnostic(span, message, hint)])


def frame_ref(node, aliases: dict[str, str]) -> tuple[str, str | None]:
    """Read a frame reference node: ``inertial``, ``body_fixed(earth)``,
    ``body(host)``, ``ric(sat1)``, ``enu(beacon_1)`` or a custom frame name."""
    if isinstance(node, ex.Name):
        return node.dotted, None
    if isinstance(node, ex.Call) and len(node.args) == 1 and isinstance(node.args[0], ex.Name):
        arg = node.args[0].dotted
        return node.func, aliases.get(arg, arg)
    raise ex.ExprError("expected a frame: inertial, body_fixed(b), body(p), ric(p), enu(b) or a frame name",
                       getattr(node, "offset", 0))


def make_scope(values: dict, world, aliases: dict[str, str] | None = None, context="an expression",
               extra_special: dict | None = None, actual: dict[str, str] | None = None) -> ex.Scope:
    """``aliases`` maps the names written in frame references to the names
    whose signals build the frame; ``actual`` maps a template's generic names
    (``host``, ``other``) to the actual platforms, for their ``body()`` frame."""
    aliases = aliases or {}

    def dcm(args, kwargs, offset):
        if len(args) != 2 or kwargs:
            raise ex.ExprError("dcm(from_frame, to_frame) takes two frames", offset)
        a = world.frame_to_inertial(*frame_ref(args[0], aliases), actual)
        b = world.frame_to_inertial(*frame_ref(args[1], aliases), actual)
        # v_to = C_to' C_from v_from
        return sp.ImmutableMatrix(sp.Matrix(b).T * sp.Matrix(a))

    special = {"dcm": dcm}
    if extra_special:
        special.update(extra_special)
    return ex.Scope(values, special=special, context=context)


def build_in(e: Expr, scope: ex.Scope):
    """Build ``e`` in ``scope``; errors become diagnostics at e's place."""
    try:
        return ex.to_sympy(e.tree, scope)
    except ex.ExprError as err:
        fail(e.span, f"in '{e.text}': {err.message}", getattr(err, "hint", None))
    except KeyError as err:
        fail(e.span, f"in '{e.text}': unknown frame or object {err}")
    except ValueError as err:  # an attitude loop
        fail(e.span, f"in '{e.text}': {err}")


def build(e: Expr, values: dict, world, aliases: dict[str, str] | None = None, context="an expression"):
    return build_in(e, make_scope(values, world, aliases, context))
