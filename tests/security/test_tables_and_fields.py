"""Issue 10: the trajectory tables a generated program reads are validated as
the formulation validates them (times strictly increasing, finite values),
and hostile text in every text field of the language goes through the loader,
the formulation and both printers without changing the generated program."""
from __future__ import annotations

import math
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lincov
from lincov.codegen import compiler_available
from lincov.codegen import write as write_program
from lincov.codegen.ada_program import generate_ada
from lincov.codegen.program import generate
from lincov.spec.diagnostics import SpecError

from hostile import BASE, gnat_available, printable_hostile, strip_ada, strip_c

needs_cc = pytest.mark.skipif(not compiler_available(), reason="no C compiler (cc) on PATH")
needs_gnat = pytest.mark.skipif(not gnat_available(), reason="no GNAT (gnatmake) on PATH")

VEHICLE = """
  rocket:
    type: vehicle
    central_body: earth
    description: a vehicle flying a sampled circular orbit
    trajectory: {file: rocket.csv, columns: [t, x, y, z, vx, vy, vz]}
"""


def _vehicle_mission(tmp_path: Path) -> Path:
    """The base mission plus a vehicle on a 7000 km circular orbit sampled every 10 s
    (r = a (cos nt, sin nt, 0), v its derivative: a closed form)."""
    mu, a = 3.986004418e14, 7.0e6
    n = math.sqrt(mu / a**3)
    rows = ["t,x,y,z,vx,vy,vz"]
    for k in range(0, 1801, 10):
        c, s = math.cos(n * k), math.sin(n * k)
        rows.append(f"{k},{a * c!r},{a * s!r},0,{-a * n * s!r},{a * n * c!r},0")
    (tmp_path / "rocket.csv").write_text("\n".join(rows) + "\n")
    text = BASE.read_text().replace("platforms:\n", "platforms:" + VEHICLE, 1)
    text = text.replace("  station.r: 10 m", "  station.r: 10 m\n  rocket.r: 50 m\n  rocket.v: 0.05 m/s")
    path = tmp_path / "m.yaml"
    path.write_text(text)
    return path


def _scramble(table: Path, how: str) -> None:
    lines = table.read_text().splitlines()
    data = [k for k, ln in enumerate(lines) if ln.strip() and not ln.startswith("#")]
    i, j = data[5], data[6]
    if how == "swapped":
        lines[i], lines[j] = lines[j], lines[i]
    elif how == "repeated":
        lines[j] = lines[i]
    else:  # a value that is not finite
        parts = lines[j].split()
        parts[1] = "nan"
        lines[j] = " ".join(parts)
    table.write_text("\n".join(lines) + "\n")


def _program_refuses(out: Path, how: str) -> None:
    tables = sorted(out.glob("*.traj.txt"))
    assert tables, list(out.iterdir())
    _scramble(tables[0], how)
    run = subprocess.run([str(out / "mission"), str(out / "r.bin")], capture_output=True, text=True)
    assert run.returncode == 2, (run.returncode, run.stderr)
    assert "row 7" in run.stderr
    assert ("times must increase" in run.stderr) if how != "nan" else ("not finite" in run.stderr)
    assert not (out / "r.bin").exists()


@needs_cc
@pytest.mark.parametrize("how", ["swapped", "repeated", "nan"])
def test_the_generated_c_reader_refuses_a_bad_table_with_its_row(tmp_path, how):
    problem = lincov.formulate(lincov.load(_vehicle_mission(tmp_path)))
    out = tmp_path / "c"
    write_program(problem, out, lang="c")
    assert subprocess.run(["make", "-C", str(out)], capture_output=True).returncode == 0
    _program_refuses(out, how)


@needs_gnat
def test_the_generated_ada_reader_refuses_a_bad_table_with_its_row(tmp_path):
    problem = lincov.formulate(lincov.load(_vehicle_mission(tmp_path)))
    out = tmp_path / "ada"
    write_program(problem, out, lang="ada")
    build = subprocess.run(["make", "-C", str(out)], capture_output=True, text=True)
    assert build.returncode == 0, build.stdout + build.stderr
    _program_refuses(out, "swapped")


def test_the_formulation_refuses_a_bad_table_with_its_line(tmp_path):
    path = _vehicle_mission(tmp_path)
    csv = tmp_path / "rocket.csv"
    lines = csv.read_text().splitlines()
    lines[7], lines[8] = lines[8], lines[7]
    csv.write_text("\n".join(lines) + "\n")
    with pytest.raises(SpecError) as exc:
        lincov.formulate(lincov.load(path))
    assert "not after the previous row" in str(exc.value)


# ------------------------------------------------------------- every text field
#: the text fields of the language a mission can fill freely, as (old, new) edits of the base mission
FIELDS = (
    ("name: security base", "name: {t}"),
    ("lincov: 1\n", "lincov: 1\ndescription: {t}\n"),
    ("    gravity: point_mass\n", "    gravity: point_mass\n    description: {t}\n"),
    ("  radio:\n    associated_bodies:", "  radio:\n    label: {t}\n    description: {t}\n    associated_bodies:"),
    ("      other: {{type: platform_with_same_sensor}}", "      other: {{type: platform_with_same_sensor, description: {t}}}"),
    ("      sigma: {{units: m}}", "      sigma: {{units: m, description: {t}}}"),
    ("      delay_bias: {{units: s, constant: true}}", "      delay_bias: {{units: s, constant: true, description: {t}}}"),
    ("    type: beacon\n", "    type: beacon\n    description: {t}\n"),
)


def _fill(text: str) -> str:
    out = BASE.read_text()
    quoted = '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t") + '"'
    for old, new in FIELDS:
        old = old.format()
        assert old in out, old
        out = out.replace(old, new.format(t=quoted), 1)
    return out + f"outputs:\n  - {{plot: {{y: \"sigma(sat1.r)\", title: {quoted}, x_label: {quoted}, y_label: {quoted}}}}}\n"


_BENIGN: dict = {}


def _benign_at(path: Path):
    """The stripped program of the benign mission written at ``path`` (the
    mission's path is inside the program's context literal, whose length sets
    how many literal pieces it takes: compare at one path)."""
    path.write_text(_fill("benign"))
    return _stripped(lincov.formulate(lincov.load(path)))


def _stripped(problem):
    c = strip_c(generate(problem, "c")["mission.c"]) if compiler_available() else None
    ada = {k: strip_ada(v) for k, v in generate_ada(problem).items() if k.endswith((".ads", ".adb"))}
    return c, ada


@pytest.mark.parametrize("text", printable_hostile(), ids=range(len(printable_hostile())))
def test_hostile_text_in_every_field_leaves_the_program_unchanged(tmp_path, text):
    path = tmp_path / "m.yaml"
    benign = _benign_at(path)
    path.write_text(_fill(text))
    mission = lincov.load(path)
    assert mission.name == text
    assert _stripped(lincov.formulate(mission)) == benign


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(st.characters(blacklist_categories=("Cs",)), max_size=40))
def test_fuzz_any_text_in_every_field_is_refused_cleanly_or_changes_nothing(tmp_path, text):
    path = tmp_path / "fuzz" / "m.yaml"
    path.parent.mkdir(exist_ok=True)
    benign = _BENIGN.get(path) or _BENIGN.setdefault(path, _benign_at(path))
    path.write_text(_fill(text))
    try:
        mission = lincov.load(path)
    except SpecError as exc:  # a refused text: diagnostics only (control characters, and so on)
        assert exc.diagnostics and all(str(d).isprintable() for d in exc.diagnostics)
        return
    assert _stripped(lincov.formulate(mission)) == benign
