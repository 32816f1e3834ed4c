"""Write the parsed trees of the built-in library's YAML files to
src/lincov/library/trees.json, after any library file changes; until then lincov
parses a changed file at every load, and tests/spec/test_library_trees.py fails.

    .venv/bin/python scripts/make_library_trees.py
"""
from lincov.spec.places import library_root
from lincov.spec.source import LIBRARY_TREES, library_trees_text

if __name__ == "__main__":
    out = library_root() / LIBRARY_TREES
    out.write_text(library_trees_text(), encoding="utf-8")
    print(f"{out}: written")
