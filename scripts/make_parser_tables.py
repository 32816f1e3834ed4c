"""Write lark's LALR(1) tables of the expression grammar to
src/lincov/expr/parser_tables.json, after the grammar (src/lincov/expr/grammar.py)
or the installed lark changes; until then lincov builds the parser from the grammar
at every start, and tests/expr/test_parser_tables.py fails.

    .venv/bin/python scripts/make_parser_tables.py
"""
from lincov.expr.grammar import TABLES, tables_text

if __name__ == "__main__":
    TABLES.write_text(tables_text(), encoding="utf-8")
    print(f"{TABLES}: written")
