"""Quantities with units (LANGUAGE.md section 1), through pint; SI floats out.

A quantity is a plain number (already SI) or ``"<number> <unit>"``; a vector
is a list of quantities or one string ``"[a, b, c] unit"``.  A unit of the
wrong dimension is a diagnostic: ``expected a time, got '5 kg' (mass)``.
"""
from __future__ import annotations

import math
import re
from functools import lru_cache
from typing import Any


#: what pint's compatibility module imports only to offer features lincov never uses:
#: Dask arrays (``dask.base``, installed here for ``lincov sweep --dask``, costs more
#: than numpy's whole import) and SciPy (only for ``Quantity.to_preferred``'s integer
#: program; lincov converts to SI base units)
_PINT_OPTIONAL = ("dask", "scipy")


def _import_pint():
    """``import pint``, without letting it import Dask or SciPy (``_PINT_OPTIONAL``).
    ``find_spec`` answers None and ``import`` fails for a module whose
    ``sys.modules`` entry is None, so pint takes them as absent; the entries
    are removed right after, and both import normally later.  One that is
    already imported is left as it is (pint then sees it)."""
    import sys

    if "pint" in sys.modules:
        import pint
        return pint
    kept_out = [name for name in _PINT_OPTIONAL if name not in sys.modules]
    for name in kept_out:
        sys.modules[name] = None  # type: ignore[assignment]
    try:
        import pint
    finally:
        for name in kept_out:
            del sys.modules[name]
    return pint


pint = _import_pint()

from lincov.spec.diagnostics import Report, got
from lincov.spec.source import YNode, YScalar, YSeq

#: the one unit registry of lincov
def _registry() -> pint.UnitRegistry:
    """pint's registry, its parsed definitions cached on disk (pint's own
    ``cache_folder``: ten times quicker to start); in memory when the cache
    directory cannot be used."""
    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except Exception:  # an unwritable or foreign cache directory: parse the definitions
        return pint.UnitRegistry()


UREG = _registry()
# one millionth / thousandth of standard gravity (9.80665 m/s^2, CGPM 1901), for
# accelerometer biases written as in data sheets
UREG.define("micro_g = 1e-6 * g_0 = ug_0")
UREG.define("milli_g = 1e-3 * g_0 = mg_0")

_DIMENSION_NAMES: dict[tuple, str] = {
    (): "dimensionless number",
    (("[length]", 1),): "length",
    (("[time]", 1),): "time",
    (("[mass]", 1),): "mass",
    (("[temperature]", 1),): "temperature",
    (("[current]", 1),): "current",
    (("[time]", -1),): "frequency",
    (("[length]", 1), ("[time]", -1)): "velocity",
    (("[length]", 1), ("[time]", -2)): "acceleration",
    (("[length]", 3), ("[time]", -2)): "gravitational parameter",
    (("[length]", 2), ("[time]", -3)): "velocity noise intensity",
    (("[length]", 2),): "area",
    (("[length]", 3),): "volume",
    (("[length]", 1), ("[mass]", 1), ("[time]", -2)): "force",
}

#: how an expected unit is named in a message
_EXPECTED_NAMES = {
    "s": "a time",
    "m": "a length",
    "rad": "an angle",
    "1": "a dimensionless number",
    "Hz": "a frequency",
    "m/s": "a velocity",
    "m/s^2": "an acceleration",
    "m^3/s^2": "a gravitational parameter",
    "rad/s": "an angular rate",
    "m^2/s^3": "a velocity noise intensity (m^2/s^3)",
}

_EXAMPLES = {
    "s": "'30 s', '4.0 min' or '2 h'",
    "m": "'6378 km' or '10 m'",
    "rad": "'8 deg' or '0.1 rad'",
    "Hz": "'5 Hz'",
    "m^3/s^2": "'3.986e14 m^3/s^2'",
    "rad/s": "'7.29e-5 rad/s'",
}


class UnitsError(ValueError):
    pass


#: what a number too large for a double is told (IEEE 754 binary64: |x| < 1.8e308)
OUT_OF_RANGE = "is out of range (a double holds magnitudes below 1.8e308)"


def double(value, text: str = "") -> float:
    """``float(value)`` for an int or float from YAML (written ``text``);
    UnitsError when it does not fit a double (a 400-digit integer, ``1e400``,
    "out of range") or is an infinity or nan written as such."""
    try:
        f = float(value)
    except OverflowError:
        raise UnitsError(f"the number {OUT_OF_RANGE}") from None
    if math.isfinite(f):
        return f
    if math.isinf(f) and "inf" not in text.lower():
        raise UnitsError(f"the number {OUT_OF_RANGE}")
    raise UnitsError(f"a quantity must be finite (got '{value}')")


def _dim_key(dimensionality: Any) -> tuple:
    return tuple(sorted((str(k), int(v) if float(v).is_integer() else float(v)) for k, v in dict(dimensionality).items()))


def dimension_name(dimensionality: Any) -> str:
    key = _dim_key(dimensionality)
    if key in _DIMENSION_NAMES:
        return _DIMENSION_NAMES[key]
    return str(dimensionality)


def expected_name(units: str) -> str:
    if units in _EXPECTED_NAMES:
        return _EXPECTED_NAMES[units]
    dim = units_dimensionality(units)
    name = dimension_name(dim)
    return f"a quantity in {units} ({name})"


def units_dimensionality(units: str) -> Any:
    """Dimensionality of a units string such as ``"s^2/s"``; ``UnitsError`` if unknown."""
    text = (units or "1").strip() or "1"
    try:
        return UREG.parse_units(text.replace("^", "**")).dimensionality
    except Exception:  # pint raises many types on bad text
        try:
            return UREG.Quantity(text.replace("^", "**")).dimensionality
        except Exception as exc:
            raise UnitsError(f"unknown units '{units}'") from exc


def si_units(units: str) -> str:
    """SI base units of ``units`` as a short string (``"km/h"`` -> ``"m/s"``)."""
    try:
        q = UREG.Quantity(1.0, UREG.parse_units((units or "1").replace("^", "**"))).to_base_units()
    except Exception:
        return units
    text = f"{q.units:~}".replace(" ** ", "^").replace("**", "^").replace(" / ", "/").replace(" * ", "*")
    return text or "1"


def same_dimension(units_a: str, units_b: str) -> bool:
    return _dim_key(units_dimensionality(units_a)) == _dim_key(units_dimensionality(units_b))


def _to_si(text: str, expect: str | None) -> float:
    """Parse one quantity string; ``UnitsError`` with the message to show."""
    value, error = _to_si_cached(text, expect)
    if error is not None:
        raise UnitsError(error)
    return value


@lru_cache(maxsize=4096)
def _to_si_cached(text: str, expect: str | None) -> tuple[float, str | None]:
    try:
        return _parse_si(text, expect), None
    except UnitsError as exc:
        return 0.0, str(exc)


def _parse_si(text: str, expect: str | None) -> float:
    clean = text.strip().replace("^", "**")
    if clean.lower() in ("nan", "inf", "+inf", "-inf"):
        raise UnitsError("a quantity must be a finite number")
    try:
        plain = float(clean)
    except ValueError:
        plain = None
    if plain is not None:
        if not math.isfinite(plain):  # "1e400" or 400 digits: not "inf", refused above
            raise UnitsError(f"the number {OUT_OF_RANGE} {got(text)}")
        return plain  # a plain number is SI
    try:
        q = UREG.Quantity(clean)
    except OverflowError:
        raise UnitsError(f"the number {OUT_OF_RANGE} {got(text)}") from None
    except Exception as exc:
        raise UnitsError(f"cannot read {got(text)[5:-1]} as a quantity") from exc
    if not isinstance(q, pint.Quantity):
        q = UREG.Quantity(q)
    try:
        magnitude = q.magnitude
        if not math.isfinite(float(magnitude)):
            raise OverflowError
    except OverflowError:
        raise UnitsError(f"the number {OUT_OF_RANGE} {got(text)}") from None
    except Exception as exc:
        raise UnitsError(f"cannot read {got(text)[5:-1]} as a quantity") from exc
    if expect is not None:
        want = units_dimensionality(expect)
        if _dim_key(q.dimensionality) != _dim_key(want):
            raise UnitsError(f"expected {expected_name(expect)}, got '{text}' ({dimension_name(q.dimensionality)})")
    try:
        value = float(q.to_base_units().magnitude)
    except OverflowError:
        raise UnitsError(f"the quantity {OUT_OF_RANGE} in SI units {got(text)}") from None
    except Exception as exc:
        raise UnitsError(f"cannot convert {got(text)[5:-1]} to SI units") from exc
    if not math.isfinite(value):
        raise UnitsError(f"the quantity {OUT_OF_RANGE} in SI units {got(text)}")
    return value


def _hint(expect: str | None) -> str:
    if expect in _EXAMPLES:
        return f"write a number (SI) or a quantity such as {_EXAMPLES[expect]}"
    if expect:
        return f"write a number (SI) or '<number> <unit>' with units like {expect}"
    return "write a number (SI) or '<number> <unit>'"


#: units that make a quantity an angle: a bare number there is refused (51.6 is not 51.6 rad)
ANGLE_UNITS = ("rad", "deg", "degree", "radian", "arcsec", "arcmin", "mrad", "urad")


def bare_angle(node: YScalar, expect: str | None) -> float | None:
    """The number written, when a plain number (not 0) stands where an angle is expected."""
    if expect is None or expect.strip() not in ANGLE_UNITS or isinstance(node.value, bool):
        return None
    v = node.value
    if isinstance(v, str):
        try:
            v = float(v.strip())
        except ValueError:
            return None
    if not isinstance(v, (int, float)) or not math.isfinite(float(v)) or float(v) == 0.0:
        return None
    return float(v)


def quantity(node: YNode | None, expect: str | None, report: Report, what: str = "value") -> float | None:
    """A scalar quantity in SI, or ``None`` after reporting why not."""
    if node is None:
        return None
    if isinstance(node, YScalar) and bare_angle(node, expect) is not None:
        v = bare_angle(node, expect)
        report.error(node.span, f"{what}: a bare number where an angle is expected (got {node.text})",
                     f"write the unit: '{node.text.strip()} deg' or '{math.radians(v):.3g} rad' (0 alone is allowed)")
        return None
    if isinstance(node, YScalar):
        v = node.value
        if isinstance(v, bool) or v is None:
            report.error(node.span, f"{what}: expected a number or quantity (got '{node.text or 'null'}')", _hint(expect))
            return None
        if isinstance(v, (int, float)):
            try:
                return double(v, node.written)
            except UnitsError as exc:
                report.error(node.span, f"{what}: {exc} {got(node.written)}", _hint(expect))
                return None
        try:
            return _to_si(str(v), expect)
        except UnitsError as exc:
            report.error(node.span, f"{what}: {exc}", _hint(expect))
            return None
    report.error(node.span, f"{what}: expected a number or quantity, not a {_kind(node)}", _hint(expect))
    return None


def _kind(node: YNode) -> str:
    return "list" if isinstance(node, YSeq) else "mapping" if not isinstance(node, YScalar) else "scalar"


_VECTOR_STRING = re.compile(r"^\s*\[(?P<items>[^\[\]]*)\]\s*(?P<unit>.*?)\s*$")


def vector(
    node: YNode | None, expect: str | None, report: Report, what: str = "value", repeat: bool = False, size: int = 3
) -> tuple[float, ...] | None:
    """A vector of ``size`` SI floats; a scalar is repeated when ``repeat``."""
    if node is None:
        return None
    if isinstance(node, YSeq):
        if len(node.items) != size:
            report.error(node.span, f"{what}: expected {size} components (got {len(node.items)})", f"write [a, b, c]")
            return None
        out = [quantity(item, expect, report, what) for item in node.items]
        return None if any(v is None for v in out) else tuple(out)  # type: ignore[arg-type]
    if isinstance(node, YScalar) and isinstance(node.value, str):
        m = _VECTOR_STRING.match(node.value)
        if m:
            parts = [p.strip() for p in m.group("items").split(",")]
            if len(parts) != size or any(not p for p in parts):
                report.error(node.span, f"{what}: expected {size} components {got_text(node)}", "write '[a, b, c] unit'")
                return None
            unit = m.group("unit")
            if not unit and expect is not None and expect.strip() in ANGLE_UNITS and any(p not in ("0", "0.0", "-0") for p in parts):
                report.error(node.span, f"{what}: bare numbers where angles are expected {got_text(node)}",
                             f"write the unit after the list: '{node.value.strip()} deg' or '... rad' (0 alone is allowed)")
                return None
            try:
                out = tuple(_to_si(f"{p} {unit}" if unit else p, expect) for p in parts)
            except UnitsError as exc:
                report.error(node.span, f"{what}: {exc}", _hint(expect))
                return None
            return out
    if repeat and isinstance(node, YScalar):
        v = quantity(node, expect, report, what)
        return None if v is None else tuple([v] * size)
    report.error(node.span, f"{what}: expected a vector of {size} quantities {got_text(node)}", "write [a, b, c] or '[a, b, c] unit'")
    return None


def got_text(node: YNode) -> str:
    if isinstance(node, YScalar):
        return f"(got '{node.text}')"
    return f"(got a {_kind(node)})"
