"""Refresh the key tables of docs/LANGUAGE.md from lincov's section table
(src/lincov/spec/sections.py); tests/spec/test_reference.py fails until this
has been run after a key is added or changed.

    .venv/bin/python scripts/make_reference.py
"""
from pathlib import Path

from lincov.spec.reference import write_reference

DOC = Path(__file__).resolve().parents[1] / "docs" / "LANGUAGE.md"

if __name__ == "__main__":
    print(f"{DOC}: {'updated' if write_reference(DOC) else 'up to date'}")
