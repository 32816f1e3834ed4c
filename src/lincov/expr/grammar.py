"""The expression grammar of LANGUAGE.md section 3, and ``parse``.

A lark LALR(1) grammar reads the text; the lark tree is then turned into our
own immutable nodes (:mod:`lincov.expr.nodes`).  Precedence, lowest first:
``or`` < ``and`` < ``not`` < comparison < ``+ -`` < ``* /`` < unary ``-`` <
``^`` (right associative, so ``-x^2`` is ``-(x^2)``) < postfix ``[k]`` and
calls.  Comparisons do not chain (``a < b < c`` is a syntax error).
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import lark

from .errors import ExprError
from .nodes import BoolOp, Call, Compare, Index, Name, Node, Not, Num, Unary, Binary, VectorLit

GRAMMAR = r"""
?start: expr

?expr: or_expr
?or_expr: and_expr
        | or_expr OR and_expr        -> boolop
?and_expr: not_expr
         | and_expr AND not_expr     -> boolop
?not_expr: comparison
         | NOT not_expr              -> not_
?comparison: sum
           | sum COMP_OP sum         -> compare
?sum: product
    | sum ADD_OP product             -> binary
?product: unary
        | product MUL_OP unary       -> binary
?unary: power
      | ADD_OP unary                 -> unary
?power: postfix
      | postfix POW_OP unary         -> binary
?postfix: atom
        | postfix LSQB NUMBER RSQB   -> index
        | NAME LPAR [arglist] RPAR   -> call
?atom: NUMBER                        -> number
     | NAME                          -> name
     | LPAR expr RPAR                -> group
     | LSQB [items] RSQB             -> vector
items: expr (COMMA expr)*
arglist: arg (COMMA arg)*
?arg: expr
    | NAME EQUAL expr                -> kwarg

OR: "or"
AND: "and"
NOT: "not"
COMP_OP: "<=" | ">=" | "==" | "!=" | "<" | ">"
ADD_OP: "+" | "-"
MUL_OP: "*" | "/"
POW_OP: "^" | "**"
LPAR: "("
RPAR: ")"
LSQB: "["
RSQB: "]"
COMMA: ","
EQUAL: "="
NUMBER: /(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?/
NAME: /[a-zA-Z_][a-zA-Z0-9_]*(\.[a-zA-Z_][a-zA-Z0-9_]*)*/

%ignore /[ \t\f\r\n]+/
"""

_OPTIONS = {"parser": "lalr", "propagate_positions": True, "maybe_placeholders": True}

#: lark's LALR(1) tables of GRAMMAR, made by scripts/make_parser_tables.py: reading them
#: is ten times quicker than lark's analysis of the grammar at every start (issue 12)
TABLES = Path(__file__).with_name("parser_tables.json")
TABLES_FORMAT = 1


def grammar_key() -> str:
    """sha256 of the grammar and the parser options: the tables are used only for these."""
    return hashlib.sha256((GRAMMAR + json.dumps(_OPTIONS, sort_keys=True)).encode("utf-8")).hexdigest()


def build_parser() -> lark.Lark:
    """The parser made by lark's analysis of GRAMMAR."""
    return lark.Lark(GRAMMAR, **_OPTIONS)


def _encode(value):
    """lark's serialized parser as JSON: tuples and dicts with non-text keys tagged."""
    if isinstance(value, tuple):
        return {"__tuple__": [_encode(v) for v in value]}
    if isinstance(value, list):
        return [_encode(v) for v in value]
    if isinstance(value, dict):
        if all(isinstance(k, str) for k in value) and not {"__tuple__", "__items__"} & set(value):
            return {k: _encode(v) for k, v in value.items()}
        return {"__items__": [[_encode(k), _encode(v)] for k, v in value.items()]}
    if value is None or isinstance(value, (bool, int, str)):
        return value
    raise TypeError(f"cannot write {type(value).__name__} into the parser tables")


def _decode_object(obj: dict):
    if len(obj) == 1 and "__tuple__" in obj:
        return tuple(obj["__tuple__"])
    if len(obj) == 1 and "__items__" in obj:
        return {k: v for k, v in obj["__items__"]}
    return obj


def tables_text(parser: lark.Lark | None = None) -> str:
    """The JSON text of TABLES for ``parser`` (a freshly built one by default)."""
    from lark.grammar import Rule
    from lark.lexer import TerminalDef

    data, memo = (parser or build_parser()).memo_serialize([TerminalDef, Rule])
    saved = {"data": data, "memo": memo}
    if json.loads(json.dumps(_encode(saved)), object_hook=_decode_object) != saved:
        raise ValueError("lark's serialized parser does not survive JSON")  # pragma: no cover
    return json.dumps({"format": TABLES_FORMAT, "lark": lark.__version__, "grammar": grammar_key(),
                       "parser": _encode(saved)}, separators=(",", ":"), sort_keys=True) + "\n"


def _load_parser() -> tuple[lark.Lark, str]:
    """The parser from TABLES when they were made from this grammar by this lark
    version, else built from the grammar; and which of the two (``tables`` or ``grammar``)."""
    try:
        saved = json.loads(TABLES.read_text(encoding="utf-8"), object_hook=_decode_object)
    except (OSError, ValueError):
        return build_parser(), "grammar"
    if (not isinstance(saved, dict) or saved.get("format") != TABLES_FORMAT
            or saved.get("lark") != lark.__version__ or saved.get("grammar") != grammar_key()):
        return build_parser(), "grammar"
    try:
        return lark.Lark.load(saved["parser"]), "tables"
    except (KeyError, TypeError, ValueError, AttributeError, IndexError, lark.exceptions.LarkError):
        return build_parser(), "grammar"


_PARSER, PARSER_SOURCE = _load_parser()

# what each terminal is called in a message, in the order they are listed
_TERMINAL_WORDS: dict[str, str] = {
    "NUMBER": "a number",
    "NAME": "a name",
    "LPAR": "'('",
    "LSQB": "'['",
    "ADD_OP": "'-'",
    "NOT": "'not'",
    "RPAR": "')'",
    "RSQB": "']'",
    "COMMA": "','",
    "EQUAL": "'='",
    "MUL_OP": "an operator",
    "POW_OP": "an operator",
    "COMP_OP": "an operator",
    "AND": "'and'",
    "OR": "'or'",
    "$END": "end of expression",
}
_HINTS = {
    "=": "use '==' to compare",
    "&": "use 'and'",
    "|": "use 'or'",
    "!": "use 'not' (or '!=' to compare)",
    "'": "names are written without quotes",
    '"': "names are written without quotes",
    "{": "group with '(' and ')'",
}


def _describe_expected(terminals: set[str]) -> tuple[str, ...]:
    words: list[str] = []
    for term in _TERMINAL_WORDS:
        if term in terminals:
            word = _TERMINAL_WORDS[term]
            if word not in words:
                words.append(word)
    return tuple(words)


def _summarize(terminals: set[str]) -> str:
    """'a number, a name or '('' where an operand may start; then operators and
    closing tokens.  '(' and '[' after a complete operand (a call or a
    component) are not worth listing."""
    if terminals == {"NUMBER"}:
        return "a component index 0, 1 or 2"
    parts: list[str] = []
    operand = bool(terminals & {"NUMBER", "NAME"})
    if operand:
        parts += ["a number", "a name", "'('"]
    if terminals & {"MUL_OP", "POW_OP", "COMP_OP", "AND", "OR"} or ("ADD_OP" in terminals and not operand):
        parts.append("an operator")
    for term in ("RPAR", "RSQB", "COMMA", "EQUAL", "$END"):
        if term in terminals:
            parts.append(_TERMINAL_WORDS[term])
    if not parts:
        return ""
    if len(parts) == 1:
        return parts[0]
    return ", ".join(parts[:-1]) + " or " + parts[-1]


def _describe_token(tok: lark.Token) -> str:
    if tok.type == "$END":
        return "end of expression"
    if tok.type == "NAME":
        return f"name '{tok}'"
    if tok.type == "NUMBER":
        return f"number '{tok}'"
    return f"'{tok}'"


def _syntax_error(text: str, exc: lark.exceptions.UnexpectedInput) -> ExprError:
    end_offset = len(text.rstrip())
    if isinstance(exc, lark.exceptions.UnexpectedCharacters):
        ch = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else ""
        return ExprError(
            f"unexpected character '{ch}' in expression",
            exc.pos_in_stream,
            _HINTS.get(ch),
            end=exc.pos_in_stream + 1,
            found=ch,
            expected=_describe_expected(set(exc.allowed or ())),
        )
    if isinstance(exc, lark.exceptions.UnexpectedToken):
        tok = exc.token
        terminals = set(getattr(exc, "accepts", None) or exc.expected or ())
        is_end = tok.type == "$END"
        offset = end_offset if is_end or tok.start_pos is None else tok.start_pos
        what = "unexpected end of expression" if is_end else f"unexpected {_describe_token(tok)} in expression"
        summary = _summarize(terminals)
        message = f"{what}; expected {summary}" if summary else what
        hint = _HINTS.get(str(tok)) if not is_end else None
        if tok.type == "COMP_OP" and "COMP_OP" not in terminals:
            hint = "comparisons do not chain: join them with 'and'"
        return ExprError(
            message,
            offset,
            hint,
            end=offset + (0 if is_end else len(tok)),
            found="" if is_end else str(tok),
            expected=_describe_expected(terminals),
        )
    if isinstance(exc, lark.exceptions.UnexpectedEOF):  # pragma: no cover - LALR reports $END tokens
        return ExprError("unexpected end of expression", end_offset, found="",
                         expected=_describe_expected(set(exc.expected or ())))
    return ExprError(f"cannot read expression: {exc}", 0)  # pragma: no cover


def parse(text: str) -> Node:
    """Read one expression into a tree of :mod:`lincov.expr.nodes`.

    Raises :class:`ExprError` (with ``offset``, ``expected`` and ``found``)
    for text that is not an expression.
    """
    if not isinstance(text, str):
        raise ExprError(f"an expression must be text, got {type(text).__name__}", 0)
    if not text.strip():
        raise ExprError("empty expression", 0, "write a number, a name or a formula")
    try:
        tree = _PARSER.parse(text)
    except lark.exceptions.UnexpectedInput as exc:
        raise _syntax_error(text, exc) from None
    except RecursionError:
        raise ExprError("expression nested too deeply", 0) from None
    try:
        return _build(tree)
    except RecursionError:
        raise ExprError("expression nested too deeply", 0) from None


# ----------------------------------------------------------- lark tree -> nodes
def _span(item: lark.Tree | lark.Token) -> tuple[int, int]:
    if isinstance(item, lark.Token):
        return item.start_pos, item.end_pos
    return item.meta.start_pos, item.meta.end_pos


def _number(tok: lark.Token) -> Num:
    s = str(tok)
    value: int | float = int(s) if s.isdigit() else float(s)
    return Num(value, tok.start_pos, tok.end_pos)


def _build(item: lark.Tree | lark.Token) -> Node:
    if isinstance(item, lark.Token):
        if item.type == "NUMBER":
            return _number(item)
        if item.type == "NAME":
            return Name(str(item), item.start_pos, item.end_pos)
        raise ExprError(f"unexpected '{item}' in expression", item.start_pos)  # pragma: no cover
    kind = item.data
    ch = item.children
    start, end = _span(item)
    if kind == "number":
        return _number(ch[0])
    if kind == "name":
        return Name(str(ch[0]), ch[0].start_pos, ch[0].end_pos)
    if kind == "group":
        return _build(ch[1])
    if kind == "binary":
        a, op, b = ch
        sym = "^" if str(op) == "**" else str(op)
        return Binary(sym, _build(a), _build(b), start, end, op.start_pos)
    if kind == "compare":
        a, op, b = ch
        return Compare(str(op), _build(a), _build(b), start, end, op.start_pos)
    if kind == "boolop":
        a, op, b = ch
        return BoolOp(str(op), _build(a), _build(b), start, end, op.start_pos)
    if kind == "not_":
        return Not(_build(ch[1]), start, end)
    if kind == "unary":
        return Unary(str(ch[0]), _build(ch[1]), start, end)
    if kind == "index":
        base, _, num, _ = ch
        s = str(num)
        if not s.isdigit():
            raise ExprError(
                f"a component index is a whole number 0, 1 or 2 (got {s})",
                num.start_pos, end=num.end_pos,
            )
        return Index(_build(base), int(s), start, end)
    if kind == "vector":
        items = ch[1]
        nodes = () if items is None else tuple(_build(c) for c in items.children if not _is_comma(c))
        return VectorLit(nodes, start, end)
    if kind == "call":
        name_tok, _, arglist, _ = ch
        args: list[Node] = []
        kwargs: list[tuple[str, Node]] = []
        seen: dict[str, int] = {}
        if arglist is not None:
            for arg in arglist.children:
                if _is_comma(arg):
                    continue
                if isinstance(arg, lark.Tree) and arg.data == "kwarg":
                    key_tok = arg.children[0]
                    key = str(key_tok)
                    if key in seen:
                        raise ExprError(
                            f"keyword argument '{key}' given twice to {name_tok}()",
                            key_tok.start_pos, end=key_tok.end_pos,
                        )
                    seen[key] = key_tok.start_pos
                    kwargs.append((key, _build(arg.children[2])))
                else:
                    if kwargs:
                        a0, _ = _span(arg)
                        raise ExprError(
                            f"positional argument after a keyword argument in {name_tok}()",
                            a0, "put positional arguments first",
                        )
                    args.append(_build(arg))
        return Call(str(name_tok), tuple(args), tuple(kwargs), start, end)
    raise ExprError(f"cannot read '{kind}' in expression", start)  # pragma: no cover


def _is_comma(item: object) -> bool:
    return isinstance(item, lark.Token) and item.type == "COMMA"
