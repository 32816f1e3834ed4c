"""Hostile text for the security tests (docs/SECURITY.md): what an attacker or
a careless editor may put in a mission's free text, and the helpers that strip
generated source of its comments and literals the way the compilers read it."""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

HERE = Path(__file__).parent
BASE = HERE / "missions" / "base.yaml"

#: the injection reported in issue 10: `*\` CR `/` closes a C comment (line
#: splice), digraphs supply braces, a constructor runs at program start
C_INJECTION = '*\\\r/ __attribute__((constructor)) static void pwn(void) <% system("touch /tmp/lincov-pwned"); %> /*'
#: GNAT ends a line at CR, VT and FF too
ADA_INJECTION = "x\rpragma Assert (False);\v--\fwith Ada.Text_IO;"
CORPUS = (
    C_INJECTION,
    ADA_INJECTION,
    "*/ int injected; /*",
    "/* nested",
    "end of line \\",
    "trigraph ??/\nsplice ??= ??( ??) ??< ??> ??! ??' ??-",
    "digraphs <% %> <: :> %: %:%:",
    '" ); system("id"); ("',
    "%s%n%x%p%%",
    "-- Ada comment; \"\"quoted\"\"; Character'Val (0)",
    "tab\there, SOH\x01, bell\x07, escape\x1b[31m red, DEL\x7f",  # NUL: refused, test_codegen_text.py
    "line\u2028separator\u2029paragraph\u0085next",
    "bidi \u202eevil\u202c override",
    "unicode: \u00e9\u00e8 \u4e2d\u6587 \U0001f680",
    "{x} [bold] $math$ {0}",
    "\\x41\\101\\u0041",
)


def printable_hostile() -> list[str]:
    """The corpus strings a mission file may hold (no control or format
    characters: the loader refuses those, tests/security/test_text_fields.py)."""
    import unicodedata

    return [s for s in CORPUS if not any(ch not in "\t\n" and unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp") for ch in s)]


def strip_c(text: str) -> str:
    """C source without comments, with every string and character literal
    emptied, as the compiler reads it: gcc's own preprocessor (``-E``) removes
    the comments after the translation phases the reported injection used
    (trigraphs, line splices, a lone CR read as a line end).  The standard
    headers the generator includes become marker lines first, so that their
    text is not compared; an ``#include`` of any other form is preprocessed."""
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    text = re.sub(r"^#include <([a-z]+)\.h>$", r"lincov_include_\1", text, flags=re.M)
    proc = subprocess.run(["cc", "-std=c99", "-trigraphs", "-E", "-P", "-x", "c", "-"],
                          input=text.encode("utf-8", "surrogateescape"), capture_output=True, check=True)
    out = proc.stdout.decode("utf-8", "replace")
    out = re.sub(r'"(\\.|[^"\\\n])*"', '""', out)
    out = re.sub(r"'(\\.|[^'\\\n])+'", "''", out)
    return " ".join(out.split())


#: GNAT's line ends (the Ada RM's format effectors and line terminators)
_ADA_LINES = re.compile(r"\r\n|[\n\r\v\f\x85\u2028\u2029]")


def strip_ada(text: str) -> str:
    """Ada source without comments (``--`` to the end of a line, a line ending
    at LF, CR, VT, FF and the Unicode line ends) and with string literals
    emptied; character literals ``'x'`` emptied too."""
    out = []
    for line in _ADA_LINES.split(text):
        code, i, in_str = [], 0, False
        while i < len(line):
            ch = line[i]
            if in_str:
                if ch == '"' and line[i + 1:i + 2] == '"':
                    i += 2
                    continue
                if ch == '"':
                    in_str = False
                    code.append('""')
                i += 1
                continue
            if ch == '"':
                in_str = True
            elif line.startswith("--", i):
                break
            elif ch == "'" and i + 2 < len(line) and line[i + 2] == "'" and not (code and (code[-1].isalnum() or code[-1] in ")_")):
                code.append("''")
                i += 3
                continue
            else:
                code.append(ch)
            i += 1
        out.append("".join(code))
    flat = " ".join(" ".join(out).split())
    # one string expression of ada_string ("a" & Character'Val (13) & "b") is one literal
    piece = r"(?:\"\"|Character'Val \(\d+\))"
    return re.sub(rf"{piece}(?: & {piece})*", '""', flat)


def gnat_available() -> bool:
    return shutil.which("gnatmake") is not None
