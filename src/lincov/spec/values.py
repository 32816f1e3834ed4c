"""Reading typed values out of the located tree, against the section table."""
from __future__ import annotations

import re
import unicodedata

from lincov.spec.diagnostics import Report, did_you_mean, got
from lincov.spec.quantities import OUT_OF_RANGE, UnitsError, double
from lincov.spec.sections import NAME_PATTERN, Record
from lincov.spec.source import YMap, YNode, YScalar, YSeq

_NAME = re.compile(NAME_PATTERN)


def kind_of(node: YNode) -> str:
    if isinstance(node, YMap):
        return "a mapping"
    if isinstance(node, YSeq):
        return "a list"
    return "a scalar"


def mapping(node: YNode | None, report: Report, what: str, record: Record | None = None) -> YMap | None:
    """``node`` as a mapping, its keys checked against ``record``."""
    if node is None:
        return None
    if isinstance(node, YScalar) and node.value is None:
        node = YMap(node.span)
    if not isinstance(node, YMap):
        report.error(node.span, f"{what} must be a mapping {got_node(node)}", "write 'key: value' pairs")
        return None
    if record is not None:
        check_keys(node, record, report, what)
    return node


def check_keys(node: YMap, record: Record, report: Report, what: str, allowed: tuple[str, ...] | None = None) -> None:
    names = allowed if allowed is not None else record.names
    if record.extra is None:
        for key, _ in node.entries:
            if key.text not in names:
                report.error(key.span, f"unknown key '{key.text}' in {what}", did_you_mean(key.text, names, "allowed keys"))
    for req in record.required:
        if req not in node.keys() and (allowed is None or req in allowed):
            report.error(node.span, f"{what} is missing the required key '{req}'", f"add '{req}:'")
    if record.one_of:
        present = [k for k in record.one_of if k in node.keys()]
        if not present and record.extra is None:
            if not any(k.text not in names for k, _ in node.entries):
                report.error(node.span, f"{what} needs one of: {', '.join(record.one_of)}", "")
        elif len(present) > 1:
            key = node.key_node(present[1])
            report.error(key.span if key else node.span, f"{what} takes only one of {', '.join(present)}", "split it into separate entries")


def got_node(node: YNode) -> str:
    if isinstance(node, YScalar):
        return got(node.text)
    return f"(got {kind_of(node)})"


def sequence(node: YNode | None, report: Report, what: str) -> YSeq | None:
    if node is None:
        return None
    if isinstance(node, YScalar) and node.value is None:
        return YSeq(node.span)
    if not isinstance(node, YSeq):
        report.error(node.span, f"{what} must be a list {got_node(node)}", "write [a, b] or '- item' lines")
        return None
    return node


def text(node: YNode | None, report: Report, what: str) -> str | None:
    if node is None:
        return None
    if not isinstance(node, YScalar) or isinstance(node.value, bool) or node.value is None:
        report.error(node.span, f"{what} must be text {got_node(node)}", "")
        return None
    bad = next((ch for ch in node.text if _control(ch)), None)
    if bad is not None:
        report.error(node.span, f"{what} holds the control character U+{ord(bad):04X} {got_node(node)}",
                     "text may hold printable characters, tabs and line breaks only")
        return None
    return node.text


def _control(ch: str) -> bool:
    """A C0/C1 control or format character other than tab and line feed
    (carriage returns, escapes, NUL, bidirectional overrides ...)."""
    return ch not in "\t\n" and unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp")


def name(node: YNode | None, report: Report, what: str) -> str | None:
    value = text(node, report, what)
    if value is None:
        return None
    if not _NAME.match(value):
        report.error(node.span, f"{what} must be a name [a-z][a-z0-9_]* {got(value)}", "use lower-case letters, digits and _")
        return None
    return value


def check_name(key: YScalar, report: Report, what: str) -> bool:
    if not _NAME.match(key.text):
        report.error(key.span, f"{what} name must match [a-z][a-z0-9_]* {got(key.text)}", "use lower-case letters, digits and _")
        return False
    return True


def enum(node: YNode | None, choices: tuple[str, ...], report: Report, what: str) -> str | None:
    value = text(node, report, what)
    if value is None:
        return None
    if value not in choices:
        report.error(node.span, f"unknown {what} {got(value)}", did_you_mean(value, choices))
        return None
    return value


def boolean(node: YNode | None, report: Report, what: str) -> bool | None:
    if node is None:
        return None
    if not isinstance(node, YScalar) or not isinstance(node.value, bool):
        report.error(node.span, f"{what} must be true or false {got_node(node)}", "")
        return None
    return node.value


def integer(node: YNode | None, report: Report, what: str) -> int | None:
    if node is None:
        return None
    if not isinstance(node, YScalar) or isinstance(node.value, bool) or not isinstance(node.value, int):
        report.error(node.span, f"{what} must be an integer {got_node(node)}", "")
        return None
    return node.value


def number(node: YNode | None, report: Report, what: str) -> float | None:
    """A plain (dimensionless) number; a quoted number is accepted."""
    if node is None:
        return None
    if isinstance(node, YScalar) and not isinstance(node.value, bool):
        v = node.value
        if isinstance(v, (int, float)):
            try:
                return double(v, node.written)
            except UnitsError as exc:  # too large for a double (out of range), or written inf / nan
                if "out of range" not in str(exc):
                    report.error(node.span, f"{what} must be a finite number {got_node(node)}", "")
                    return None
                report.error(node.span, f"{what}: {exc} {got(node.written)}", "")
                return None
        if isinstance(v, str):
            try:
                f = float(v)
                if f == f and abs(f) != float("inf"):
                    return f
                if v.strip().lower().lstrip("+-") not in ("inf", "infinity", "nan"):
                    report.error(node.span, f"{what}: the number {OUT_OF_RANGE} {got_node(node)}", "")
                    return None
            except ValueError:
                pass
    report.error(node.span, f"{what} must be a number {got_node(node)}", "")
    return None


def names(node: YNode | None, report: Report, what: str, single_ok: bool = True) -> list[tuple[str, YScalar]] | None:
    """A list of names (a single name is a list of one)."""
    if node is None:
        return None
    if isinstance(node, YScalar) and single_ok and isinstance(node.value, str):
        items = [node]
    elif isinstance(node, YSeq):
        items = node.items
    else:
        report.error(node.span, f"{what} must be a list of names {got_node(node)}", "write [a, b]")
        return None
    out = []
    for item in items:
        if not isinstance(item, YScalar) or not isinstance(item.value, str):
            report.error(item.span, f"{what} must be a list of names {got_node(item)}", "write [a, b]")
            continue
        out.append((item.text, item))
    return out
