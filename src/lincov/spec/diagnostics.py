"""Diagnostics: what a user sees when a mission is wrong (LANGUAGE.md, top).

Every problem becomes one line ``FILE:LINE:COL: error: WHAT (got VALUE); HINT``.
Validation collects them all (a :class:`Report`) and raises one
:class:`SpecError` at the end, so a file's problems are reported at once.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

from lincov.spec.mission import Span


@dataclass(frozen=True)
class Diagnostic:
    """One problem in a mission file.

    ``message`` says what is wrong (and, where it helps, ``(got VALUE)``);
    ``hint`` says how to fix it (may be empty).
    """

    span: Span
    message: str
    hint: str = ""

    def __str__(self) -> str:
        text = f"{self.span}: error: {self.message}"
        if self.hint:
            text += f"; {self.hint}"
        return shown(text)  # one line, nothing a terminal would act on


class SpecError(Exception):
    """A mission file is invalid; ``.diagnostics`` lists every problem found."""

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics: tuple[Diagnostic, ...] = tuple(diagnostics)
        super().__init__("\n".join(str(d) for d in self.diagnostics))


def got(value: object, limit: int = 60) -> str:
    """``(got VALUE)`` text for a message, shortened when long."""
    text = value if isinstance(value, str) else repr(value)
    text = " ".join(str(text).split())
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return f"(got '{shown(text)}')"


def shown(text: str) -> str:
    """``text`` safe to print on a terminal: every character that is not
    printable (escape sequences, NUL, bidirectional overrides) as ``\\uXXXX``."""
    return "".join(ch if ch.isprintable() else f"\\u{ord(ch):04x}" for ch in str(text))


def did_you_mean(word: str, choices: Iterable[str], what: str = "") -> str:
    """A "did you mean" hint from ``difflib``, or the list of choices."""
    import difflib  # only when there is a diagnostic to write (`lincov check` of a valid mission never needs it)

    choices = sorted({str(c) for c in choices})
    close = difflib.get_close_matches(str(word), choices, n=1, cutoff=0.6)
    if close:
        return f"did you mean '{close[0]}'?"
    if not choices:
        return ""
    listed = ", ".join(choices[:12]) + (", ..." if len(choices) > 12 else "")
    return f"{what or 'expected one of'}: {listed}"


@dataclass
class Report:
    """The diagnostics collected while loading one mission."""

    items: list[Diagnostic] = field(default_factory=list)
    _seen: set[Diagnostic] = field(default_factory=set, repr=False, compare=False)

    def error(self, span: Span, message: str, hint: str = "") -> None:
        """Record one problem; the same diagnostic twice is kept once (a set:
        linear in the number of problems, SECURITY.md)."""
        diagnostic = Diagnostic(span, message, hint)
        if diagnostic not in self._seen:
            self._seen.add(diagnostic)
            self.items.append(diagnostic)

    def __bool__(self) -> bool:
        return bool(self.items)

    def __len__(self) -> int:
        return len(self.items)

    def raise_if_any(self) -> None:
        if self.items:
            ordered = sorted(self.items, key=lambda d: (d.span.file, d.span.line, d.span.col))
            raise SpecError(ordered)
