"""docs/LANGUAGE.md is the user's complete reference (issue 14): its key
tables are the validator's own table (spec/sections.py), every YAML example
parses, the whole-mission example loads and runs, and `lincov library` lists
every built-in entry."""
from __future__ import annotations

import re
from pathlib import Path

from click.testing import CliRunner
from ruamel.yaml import YAML

import lincov
from lincov.cli import lincov as cli
from lincov.spec.places import library_root
from lincov.spec.reference import BEGIN, DEFAULTS, END, key_tables
from lincov.spec.sections import RECORDS

DOC = Path(__file__).parents[2] / "docs" / "LANGUAGE.md"
TEXT = DOC.read_text(encoding="utf-8")
BLOCKS = re.findall(r"```yaml\n(.*?)```", TEXT, flags=re.S)


def test_the_key_tables_are_the_validators_table():
    inside = TEXT[TEXT.index(BEGIN):TEXT.index(END) + len(END)] + "\n"
    assert inside == key_tables(), "run scripts/make_reference.py"
    for name, record in RECORDS.items():
        assert f"### `{name}`" in inside
        for f in record.fields:
            assert f"| `{f.name}` |" in inside


def test_every_default_names_a_real_key():
    for record, key in DEFAULTS:
        assert RECORDS[record].field(key) is not None, (record, key)


def test_every_yaml_example_parses():
    assert len(BLOCKS) >= 9
    for block in BLOCKS:
        YAML(typ="rt").load(block)


def test_the_whole_mission_example_loads_and_runs(tmp_path):
    whole = [b for b in BLOCKS if b.startswith("lincov: 1\nname: orbiter and beacon")]
    assert len(whole) == 1
    path = tmp_path / "mission.yaml"
    path.write_text(whole[0])
    result = lincov.run(path, backend="numpy")
    assert result.measurements.taken.sum() > 0
    # measurements only remove uncertainty: with the same propagation, the covariance with
    # updates is below the one without in the Loewner order, so every variance is too
    blind = tmp_path / "blind.yaml"
    blind.write_text(whole[0].replace("    frequency: 0.1 Hz", "    frequency: 0.1 Hz\n    off: [[start, end]]"))
    unranged = lincov.run(blind, backend="numpy")
    assert unranged.measurements.taken.sum() == 0
    assert (result.variance[-1] <= unranged.variance[-1] * (1 + 1e-12)).all()
    assert result.sigma("sat1.r")[-1].sum() < unranged.sigma("sat1.r")[-1].sum()


def test_lincov_library_lists_every_entry_and_its_implementations():
    out = CliRunner().invoke(cli, ["library"])
    assert out.exit_code == 0, out.output
    for path in library_root().rglob("*.yaml"):
        assert "lib:" + str(path.relative_to(library_root()).with_suffix("")) in out.output
    assert "two_way_range" in out.output and "implementations:" in out.output and "earth" in out.output
