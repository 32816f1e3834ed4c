"""The built-in library's YAML files are parsed ahead (src/lincov/library/trees.json,
issue 12).  The reference is the YAML reader itself: the tree read from the file
must be the tree ``parse_yaml`` gives for the file's text, node for node, with
every line, column, value, style and character offset, and a file whose text is
not the text a tree was made from is parsed as before."""
from __future__ import annotations

from pathlib import Path

import pytest

from lincov.spec.diagnostics import Report
from lincov.spec.places import library_root
from lincov.spec.source import LIBRARY_TREES, library_tree, library_trees_text, parse_yaml, read_yaml, text_digest

ROOT = library_root()
FILES = sorted(Path(ROOT).rglob("*.yaml"))


def test_the_shipped_trees_are_of_the_library_as_it_is():
    assert (ROOT / LIBRARY_TREES).read_text(encoding="utf-8") == library_trees_text(), \
        "a library file changed: run scripts/make_library_trees.py"


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_each_library_tree_is_the_parsed_file(path):
    text = path.read_text(encoding="utf-8")
    shown = str(path)
    ahead = library_tree(path, shown, text, text_digest(text))
    assert ahead is not None
    assert ahead == parse_yaml(text, shown, Report())
    # and the reader returns it, spans in the name the file was reached by
    relative = Path("lib-alias") / path.name
    assert library_tree(path, str(relative), text, text_digest(text)).span.file == str(relative)


def test_other_text_or_other_files_are_parsed(tmp_path):
    catalog = ROOT / "bodies" / "catalog.yaml"
    text = catalog.read_text(encoding="utf-8")
    assert library_tree(catalog, str(catalog), text, "0" * 64) is None  # the file was edited
    copy = tmp_path / "catalog.yaml"
    copy.write_text(text, encoding="utf-8")
    assert library_tree(copy, str(copy), text, text_digest(text)) is None  # not in the library
    edited = text.replace("bodies:", "bodies:\n  extra: {mu: 1 m^3/s^2}", 1)
    copy.write_text(edited, encoding="utf-8")
    report = Report()
    tree = read_yaml(copy, report)
    assert not report.items and "extra" in tree.get("bodies").keys()
