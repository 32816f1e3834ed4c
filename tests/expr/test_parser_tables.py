"""The expression parser is read from lark's tables shipped in
src/lincov/expr/parser_tables.json (issue 12: building it from the grammar took
a tenth of `import numpy` at every start).  The reference is lark's own analysis
of the grammar: the parser it builds now (``build_parser``) must give the same
tree, token for token and position for position, and the same error, for every
text below."""
from __future__ import annotations

import json
import random

import lark
import pytest

from lincov.expr import grammar as G

BUILT = G.build_parser()

TEXTS = [
    "-x^2", "a^b^c", "a - b * c", "f(x, y=2)", "atlantis.r[0]", "[1, 2, 3]", "[]", "g()",
    "x < 3 and not y >= 2 or z == 1", "sqrt(dot(host.r - other.r, host.r - other.r))",
    "1e-6 * x", ".5", "2.5e3 ** -1", "(a + (b * (c - d)))", "norm(cross(a, b))[2]",
    # errors: unexpected characters, tokens and end of input
    "a +", "a b", "(a", "a)", "a = b", "a < b < c", "[1, 2", "f(x,", "3 $ 4", "x[1.5]", "a..b",
    "not", "f(y=)", "**2", "a ++ b", "[,]", "x[", "1e", "'a'", "a & b",
]


def _tokens(tree):
    out = []
    for tok in tree.scan_values(lambda v: isinstance(v, lark.Token)):
        out.append((tok.type, str(tok), tok.start_pos, tok.end_pos, tok.line, tok.column))
    return out


def _outcome(parser: lark.Lark, text: str):
    try:
        tree = parser.parse(text)
    except lark.exceptions.UnexpectedInput as exc:
        return ("error", type(exc).__name__, exc.pos_in_stream, exc.line, exc.column,
                sorted(getattr(exc, "expected", None) or getattr(exc, "allowed", None) or ()),
                str(getattr(exc, "token", "")))
    return ("tree", tree, _tokens(tree), tree.meta.start_pos if not tree.meta.empty else None)


def _random_texts(n: int, seed: int) -> list[str]:
    pieces = ["a", "b.c", "x1", "1", "2.5e3", ".5", "+", "-", "*", "/", "^", "**", "(", ")", "[", "]",
              ",", "=", "<", "<=", "==", "!=", "and", "or", "not", "f(", " ", "$"]
    rng = random.Random(seed)
    return ["".join(rng.choice(pieces) + rng.choice(["", " "]) for _ in range(rng.randint(1, 9)))
            for _ in range(n)]


def test_the_shipped_tables_are_of_this_grammar_and_this_lark():
    saved = json.loads(G.TABLES.read_text(encoding="utf-8"))
    assert saved["grammar"] == G.grammar_key(), "the grammar changed: run scripts/make_parser_tables.py"
    assert saved["lark"] == lark.__version__, "lark was upgraded: run scripts/make_parser_tables.py"
    assert G.PARSER_SOURCE == "tables"


@pytest.mark.parametrize("text", TEXTS)
def test_the_tables_parse_as_the_grammar_does(text):
    assert _outcome(G._PARSER, text) == _outcome(BUILT, text)


def test_the_tables_parse_random_token_strings_as_the_grammar_does():
    texts = _random_texts(3000, seed=12)
    errors = 0
    for text in texts:
        got, want = _outcome(G._PARSER, text), _outcome(BUILT, text)
        assert got == want, text
        errors += got[0] == "error"
    assert 0 < errors < len(texts)  # both outcomes are exercised


def test_tables_of_another_grammar_are_not_used(tmp_path, monkeypatch):
    saved = json.loads(G.TABLES.read_text(encoding="utf-8"))
    saved["grammar"] = "0" * 64
    stale = tmp_path / "parser_tables.json"
    stale.write_text(json.dumps(saved), encoding="utf-8")
    monkeypatch.setattr(G, "TABLES", stale)
    parser, source = G._load_parser()
    assert source == "grammar"
    assert _outcome(parser, "f(x, y=2) + a[1]") == _outcome(BUILT, "f(x, y=2) + a[1]")
    stale.write_text("{not json", encoding="utf-8")
    assert G._load_parser()[1] == "grammar"


def test_the_written_tables_read_back_to_lark_s_own_serialization():
    from lark.grammar import Rule
    from lark.lexer import TerminalDef

    text = G.tables_text(BUILT)
    saved = json.loads(text, object_hook=G._decode_object)
    data, memo = BUILT.memo_serialize([TerminalDef, Rule])
    assert saved["parser"] == {"data": data, "memo": memo}
