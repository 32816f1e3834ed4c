"""Reading a YAML file into a located tree (every node keeps its line and column).

The round-trip composer of ruamel.yaml gives the node graph with marks; we
turn it into :class:`YMap` / :class:`YSeq` / :class:`YScalar`, so that every
later diagnostic can point at the exact place.  Duplicate keys are
diagnostics, not exceptions; a YAML syntax error is one diagnostic.
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

from ruamel.yaml import YAML
from ruamel.yaml.error import MarkedYAMLError, YAMLError
from ruamel.yaml.nodes import MappingNode, ScalarNode, SequenceNode

from lincov.spec.diagnostics import Report
from lincov.spec.mission import Span


@dataclass
class YNode:
    span: Span


@dataclass
class YScalar(YNode):
    value: Any  # str, int, float, bool or None
    style: str | None = None  # None (plain), "'", '"', "|", ">"
    source: "SourceText | None" = None
    start: int = 0  # character index of the node in the file
    end: int = 0

    @property
    def text(self) -> str:
        return "" if self.value is None else str(self.value)

    @property
    def written(self) -> str:
        """The scalar as written in the file (``1e400``, not its value ``inf``)."""
        if self.source is not None and self.end > self.start:
            return self.source.text[self.start:self.end]
        return self.text


@dataclass
class YSeq(YNode):
    items: list[YNode] = field(default_factory=list)


@dataclass
class YMap(YNode):
    entries: list[tuple[YScalar, YNode]] = field(default_factory=list)

    def keys(self) -> list[str]:
        return [k.text for k, _ in self.entries]

    def get(self, key: str) -> YNode | None:
        for k, v in self.entries:
            if k.text == key:
                return v
        return None

    def key_node(self, key: str) -> YScalar | None:
        for k, _ in self.entries:
            if k.text == key:
                return k
        return None

    def __contains__(self, key: str) -> bool:
        return self.get(key) is not None or any(k.text == key for k, _ in self.entries)

    def items(self) -> Iterator[tuple[str, YNode]]:
        for k, v in self.entries:
            yield k.text, v


@dataclass
class SourceText:
    """One file's text, to turn character indices back into line and column."""

    path: str
    text: str

    def span_at(self, index: int) -> Span:
        index = max(0, min(index, len(self.text)))
        line = self.text.count("\n", 0, index) + 1
        col = index - (self.text.rfind("\n", 0, index) + 1) + 1
        return Span(self.path, line, col)


def _scalar_value(node: ScalarNode) -> Any:
    text = node.value
    tag = node.tag or ""
    if node.style is not None or not tag.startswith("tag:yaml.org,2002:"):
        if node.style == ">":
            text = text.replace("\a", "")
        return text
    kind = tag.rsplit(":", 1)[-1]
    try:
        if kind == "int":
            clean = text.replace("_", "")
            try:
                return int(clean, 10)
            except ValueError:
                return int(clean, 0)
        if kind == "float":
            clean = text.replace("_", "").lower()
            if clean.endswith(".inf"):
                return -math.inf if clean.startswith("-") else math.inf
            if clean.endswith(".nan"):
                return math.nan
            return float(clean)
        if kind == "bool":
            return text.lower() in ("true", "yes", "on")
        if kind == "null":
            return None
    except ValueError:
        return text
    return text


#: how many nodes YAML aliases may add to a document by repeating what their
#: anchor holds (SECURITY.md: a few hundred bytes of nested aliases would
#: otherwise expand to billions of nodes); a mission's own nodes are not counted
ALIAS_BUDGET = 10_000


@dataclass
class _Expansion:
    """Per document: the subtree size of every collection node converted so
    far (by node identity), the nodes being converted, and what aliases added."""

    sizes: dict[int, int] = field(default_factory=dict)
    open: set[int] = field(default_factory=set)
    aliased: int = 0
    refused: bool = False


def _convert(node: Any, src: SourceText, report: Report, depth: int = 0, exp: _Expansion | None = None) -> YNode:
    exp = exp if exp is not None else _Expansion()
    mark = node.start_mark
    span = Span(src.path, mark.line + 1, mark.column + 1)
    if depth > 200:
        report.error(span, "the YAML nesting is too deep", "simplify the structure")
        return YScalar(span, None)
    if isinstance(node, ScalarNode):
        return YScalar(span, _scalar_value(node), node.style, src, mark.index, node.end_mark.index)
    if not isinstance(node, (SequenceNode, MappingNode)):
        report.error(span, "unsupported YAML node", "use mappings, lists and scalars")
        return YScalar(span, None)
    key = id(node)
    if key in exp.open:
        report.error(span, "a YAML alias refers to the collection that holds it", "an anchored value cannot contain itself")
        return YScalar(span, None)
    if key in exp.sizes:  # a second visit: an alias of this anchored collection
        exp.aliased += exp.sizes[key]
        if exp.aliased > ALIAS_BUDGET:
            if not exp.refused:
                anchor = getattr(node, "anchor", None)
                report.error(
                    span,
                    f"YAML aliases{f' of &{anchor}' if anchor else ''} expand to more than {ALIAS_BUDGET} nodes",
                    "aliases may repeat small values only; write the repeated parts out or use include:",
                )
                exp.refused = True
            return YScalar(span, None)
    exp.open.add(key)
    if isinstance(node, SequenceNode):
        items = _rejoin_sequence(node.value, src) if node.flow_style else node.value
        out: YNode = YSeq(span, [_convert(item, src, report, depth + 1, exp) for item in items])
        size = 1 + sum(_size(item, exp) for item in items)
    else:
        out = _convert_mapping(node, span, src, report, depth, exp)
        size = 1 + sum(_size(k, exp) + _size(v, exp) for k, v in node.value)
    exp.open.discard(key)
    exp.sizes.setdefault(key, size)
    return out


def _size(node: Any, exp: _Expansion) -> int:
    """Nodes under ``node`` as converted (collections from the table, scalars 1)."""
    return exp.sizes.get(id(node), 1)


def _convert_mapping(node: MappingNode, span: Span, src: SourceText, report: Report, depth: int, exp: _Expansion) -> YMap:
    out = YMap(span)
    seen: dict[str, YScalar] = {}
    pairs = _rejoin_mapping(node.value, src) if node.flow_style else node.value
    for key_node, value_node in pairs:
        key = _convert(key_node, src, report, depth + 1, exp)
        value = _convert(value_node, src, report, depth + 1, exp)
        if not isinstance(key, YScalar) or isinstance(key.value, bool) or key.value is None:
            report.error(key.span, "a key must be a plain name", "write the key as a word")
            continue
        key.value = key.text
        if key.text in seen:
            first = seen[key.text].span
            report.error(
                key.span,
                f"duplicate key '{key.text}' (first defined at {first})",
                "a key may appear only once in a mapping; remove or rename one",
            )
            continue
        seen[key.text] = key
        out.entries.append((key, value))
    return out


def _unbalanced(text: str) -> bool:
    return text.count("(") > text.count(")") or text.count("[") > text.count("]")


def _plain_text(node: Any) -> bool:
    return isinstance(node, ScalarNode) and node.style is None and isinstance(node.value, str)


def _null(node: Any) -> bool:
    return isinstance(node, ScalarNode) and node.tag.endswith(":null") and node.value in ("", None)


def _joined(first: Any, last: Any, src: SourceText) -> ScalarNode:
    text = src.text[first.start_mark.index : last.end_mark.index]
    return ScalarNode("tag:yaml.org,2002:str", text, first.start_mark, last.end_mark, style=None)


def _rejoin_mapping(pairs: list, src: SourceText) -> list:
    """In a flow mapping ``{y: max(a, b)}`` YAML splits the expression at the
    comma (``b)`` becomes a key without value); join it back (LANGUAGE_NOTES.md)."""
    out = []
    i = 0
    while i < len(pairs):
        key, value = pairs[i]
        j = i
        if _plain_text(value) and _unbalanced(value.value):
            text = value.value
            while j + 1 < len(pairs) and _unbalanced(text) and _plain_text(pairs[j + 1][0]) and _null(pairs[j + 1][1]):
                j += 1
                text = text + ", " + pairs[j][0].value
            if j > i:
                value = _joined(value, pairs[j][0], src)
        out.append((key, value))
        i = j + 1
    return out


def _rejoin_sequence(items: list, src: SourceText) -> list:
    """``[max(a, b), c]`` in a flow sequence: join the pieces of one expression."""
    out = []
    i = 0
    while i < len(items):
        item = items[i]
        j = i
        if _plain_text(item) and _unbalanced(item.value):
            text = item.value
            while j + 1 < len(items) and _unbalanced(text) and _plain_text(items[j + 1]):
                j += 1
                text = text + ", " + items[j].value
            if j > i:
                item = _joined(item, items[j], src)
        out.append(item)
        i = j + 1
    return out


#: parsed files by (path, mtime, size): the library is read once per process
_CACHE: dict[tuple[str, int, int], tuple[YNode | None, list, str]] = {}


def read_yaml(path: Path, report: Report, origin: Span | None = None,
              digests: dict[str, str] | None = None) -> YNode | None:
    """The located tree of ``path``; ``None`` (and a diagnostic) when unreadable.

    Trees are cached by path, modification time and size, and are never
    modified after they are built.  ``digests``, when given, receives
    ``str(path)`` -> the sha256 of the very text the tree was parsed from
    (the warm run cache keys on it, codegen/warm.py)."""
    shown = str(path)
    where = origin or Span(shown, 1, 1)
    try:
        stat = path.stat()
        key = (shown, stat.st_mtime_ns, stat.st_size)
    except (OSError, ValueError):
        key = None
    if key is not None and key in _CACHE:
        tree, diagnostics, digest = _CACHE[key]
        for d in diagnostics:
            report.error(d.span, d.message, d.hint)
        if digests is not None and digest:
            digests[shown] = digest
        return tree
    local = Report()
    tree, digest = _read(path, shown, where, local, origin)
    for d in local.items:
        report.error(d.span, d.message, d.hint)
    if key is not None and len(_CACHE) < 256:
        _CACHE[key] = (tree, list(local.items), digest)
    if digests is not None and digest:
        digests[shown] = digest
    return tree


def _read(path: Path, shown: str, where: Span, report: Report, origin: Span | None) -> tuple[YNode | None, str]:
    """The tree of ``path`` and the sha256 of its text ("" when unreadable)."""
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        report.error(where, f"the file is not UTF-8 text {_got_path(path)}", f"byte {exc.start} cannot be decoded; save the file as UTF-8")
        return None, ""
    except ValueError:
        report.error(where, f"not a usable file name {_got_path(path)}", "file names cannot hold NUL bytes")
        return None, ""
    except FileNotFoundError:
        report.error(where, f"file not found {_got_path(path)}", "check the path (relative to the including file)" if origin else "check the path")
        return None, ""
    except OSError as exc:
        report.error(where, f"cannot read the file {_got_path(path)}", f"{type(exc).__name__}: {exc}".split("\n")[0])
        return None, ""
    digest = text_digest(text)
    tree = library_tree(path, shown, text, digest)
    return (tree if tree is not None else parse_yaml(text, shown, report)), digest


# ------------------------------------------------- the library, parsed ahead
#: the trees of the built-in library's YAML files, each with the sha256 of the text it
#: was parsed from (scripts/make_library_trees.py): a file whose text is that text is
#: not parsed again (issue 12: the body catalog alone took a quarter of `import numpy`)
LIBRARY_TREES = "trees.json"
TREES_FORMAT = 1
_TREES: dict[str, dict] = {}


def _library_entries() -> tuple[Path, dict]:
    from lincov.spec.places import library_root

    root = library_root()
    key = str(root)
    if key not in _TREES:  # read once per process
        try:
            saved = json.loads((root / LIBRARY_TREES).read_text(encoding="utf-8"))
            ok = isinstance(saved, dict) and saved.get("format") == TREES_FORMAT
            _TREES[key] = saved.get("files", {}) if ok else {}
        except (OSError, ValueError):
            _TREES[key] = {}
    return root, _TREES[key]


def library_tree(path: Path, shown: str, text: str, digest: str) -> YNode | None:
    """The parsed-ahead tree of a library file whose text has sha256 ``digest``
    (spans in ``shown``), or None: not a library file, or not the text the tree
    was parsed from."""
    root, entries = _library_entries()
    try:
        rel = Path(path).resolve().relative_to(Path(root).resolve()).as_posix()
    except (OSError, ValueError, RuntimeError):
        return None
    entry = entries.get(rel)
    if not isinstance(entry, dict) or entry.get("sha256") != digest:
        return None
    src = SourceText(shown, text)
    try:
        return _tree_from_json(entry["tree"], src)
    except (KeyError, TypeError, ValueError, IndexError):
        return None


def tree_to_json(node: YNode) -> list:
    """A tree as JSON lists (its spans' line and column; the file is the reader's)."""
    s = node.span
    if isinstance(node, YScalar):
        return ["s", s.line, s.col, node.value, node.style, node.start, node.end]
    if isinstance(node, YSeq):
        return ["q", s.line, s.col, [tree_to_json(item) for item in node.items]]
    if isinstance(node, YMap):
        return ["m", s.line, s.col, [[tree_to_json(k), tree_to_json(v)] for k, v in node.entries]]
    raise TypeError(f"cannot write a {type(node).__name__}")


def _tree_from_json(item: list, src: SourceText) -> YNode:
    kind, line, col = item[0], item[1], item[2]
    span = Span(src.path, line, col)
    if kind == "s":
        return YScalar(span, item[3], item[4], src, item[5], item[6])
    if kind == "q":
        return YSeq(span, [_tree_from_json(i, src) for i in item[3]])
    if kind == "m":
        entries = []
        for k, v in item[3]:
            key = _tree_from_json(k, src)
            if not isinstance(key, YScalar):
                raise ValueError("a key that is not a scalar")
            entries.append((key, _tree_from_json(v, src)))
        return YMap(span, entries)
    raise ValueError(f"unknown node kind {kind!r}")


def library_trees_text() -> str:
    """The JSON text of the library's trees file for the library's files as they are:
    every YAML file that parses without a diagnostic."""
    from lincov.spec.places import library_root

    root = library_root()
    files = {}
    for f in sorted(Path(root).rglob("*.yaml")):
        text = f.read_text(encoding="utf-8")
        report = Report()
        tree = parse_yaml(text, str(f), report)
        if tree is None or report.items:
            continue
        files[f.relative_to(root).as_posix()] = {"sha256": text_digest(text), "tree": tree_to_json(tree)}
    return json.dumps({"format": TREES_FORMAT, "files": files}, separators=(",", ":"), sort_keys=True) + "\n"


def text_digest(text: str) -> str:
    """sha256 (hex) of a source text as read (UTF-8)."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _got_path(path: Path) -> str:
    return f"(got '{path}')"


def parse_yaml(text: str, shown: str, report: Report) -> YNode | None:
    src = SourceText(shown, text)
    yaml = YAML(typ="rt")
    try:
        node = yaml.compose(text)
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        span = Span(shown, mark.line + 1, mark.column + 1) if mark else Span(shown, 1, 1)
        what = exc.problem or exc.context or "invalid YAML"
        hint = "check indentation, colons and quotes"
        if "got '['" in what or "got '{'" in what:
            hint = "inside [...] or {...} quote any text holding brackets, e.g. \"atlantis.r[0]\""
        report.error(span, f"YAML syntax error: {what}", hint)
        return None
    except RecursionError:
        report.error(Span(shown, 1, 1), "the YAML nesting is too deep", "simplify the structure")
        return None
    except (YAMLError, ValueError) as exc:
        report.error(Span(shown, 1, 1), "YAML syntax error", str(exc).split("\n")[0])
        return None
    if node is None:
        return YMap(Span(shown, 1, 1))
    return _convert(node, src, report)
