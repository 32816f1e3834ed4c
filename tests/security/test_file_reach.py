"""Issue 10, file-system reach: a mission reads only inside its own directory
tree, the built-in library and the directories allowed on the command line;
it writes only inside the output directory; diagnostics never echo the
content of a file that is not a mission (docs/SECURITY.md)."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

import lincov
from lincov.cli import lincov as cli
from lincov.results.atomic import OutsidePath, inside
from lincov.spec.diagnostics import SpecError

from hostile import BASE

SECRET = "s3cr3t-Pa55w0rd-do-not-print"


def _mission(dir_: Path, text: str, name: str = "m.yaml") -> Path:
    dir_.mkdir(parents=True, exist_ok=True)
    path = dir_ / name
    path.write_text(text)
    return path


def _errors(path: Path, **kw) -> list[str]:
    with pytest.raises(SpecError) as exc:
        lincov.load(path, **kw)
    return [str(d) for d in exc.value.diagnostics]


def _with_include(entry: str) -> str:
    return BASE.read_text().replace("name: security base", f"name: security base\ninclude: [{entry!r}]")


@pytest.fixture
def outside(tmp_path):
    """A directory beside the mission's, holding a file of secrets and a sensor file."""
    d = tmp_path / "elsewhere"
    d.mkdir()
    (d / "secrets.yaml").write_text(f"{SECRET}\n")
    (d / "secrets_map.yaml").write_text(f"api_key: {SECRET}\npassword: {SECRET}\n")
    (d / "sensor.yaml").write_text("lincov: 1\nconstants: {g0: 9.80665 m/s^2}\n")
    return d


@pytest.mark.parametrize("entry", ["../elsewhere/sensor.yaml", "{abs}/sensor.yaml", "/etc/passwd", "lib:../../../../etc/passwd",
                                   "lib:../spec/sections"])
def test_include_outside_the_mission_tree_is_a_diagnostic_at_its_line(tmp_path, outside, entry):
    entry = entry.format(abs=outside)
    path = _mission(tmp_path / "mission", _with_include(entry))
    errors = _errors(path)
    assert len(errors) == 1, errors
    assert errors[0].startswith(f"{path}:4:11:")  # the entry on the include line
    assert "outside the places a mission may read" in errors[0] or "must name a file of the built-in library" in errors[0]
    assert "root:" not in errors[0]  # nothing of /etc/passwd


def test_a_symbolic_link_leading_out_of_the_tree_is_outside(tmp_path, outside):
    mission_dir = tmp_path / "mission"
    mission_dir.mkdir()
    os.symlink(outside / "sensor.yaml", mission_dir / "link.yaml")
    errors = _errors(_mission(mission_dir, _with_include("link.yaml")))
    assert len(errors) == 1 and "outside the places a mission may read" in errors[0]


def test_an_allowed_root_admits_includes_there_by_api_and_command_line(tmp_path, outside):
    path = _mission(tmp_path / "mission", _with_include("../elsewhere/sensor.yaml"))
    mission = lincov.load(path, allow_roots=[outside])
    assert "g0" in mission.constants
    ok = CliRunner().invoke(cli, ["--allow-root", str(outside), "check", str(path)])
    assert ok.exit_code == 0, ok.output
    refused = CliRunner().invoke(cli, ["check", str(path)])
    assert refused.exit_code == 1 and "--allow-root" in refused.output


@pytest.mark.parametrize("name", ["secrets.yaml", "secrets_map.yaml"])
def test_a_non_mission_file_is_refused_without_echoing_its_content(tmp_path, outside, name):
    mission_dir = tmp_path / "mission"
    mission_dir.mkdir()
    shutil.copy(outside / name, mission_dir / name)
    errors = _errors(_mission(mission_dir, _with_include(name)))
    assert any("is not a lincov file" in e for e in errors), errors
    assert not any(SECRET in e or "api_key" in e or "password" in e for e in errors), errors
    main = CliRunner().invoke(cli, ["check", str(mission_dir / name)])  # the file given as the mission itself
    assert main.exit_code == 1 and "is not a lincov file" in main.output and SECRET not in main.output


def test_trajectory_file_outside_the_tree_is_refused(tmp_path):
    traj = Path(__file__).parents[1] / "missions" / "good" / "atlantis_pv.csv"
    text = (Path(__file__).parents[1] / "missions" / "good" / "language_8_simulation.yaml").read_text()
    text = text.replace("file: atlantis_r.csv", f"file: {traj}")
    errors = _errors(_mission(tmp_path / "m", text))
    assert len(errors) == 1 and "trajectory file is outside the places a mission may read" in errors[0]


@pytest.mark.parametrize("file", ["../../x.txt", "/tmp/x.txt", "a/../../x.txt", "..\\\\x.txt", "C:\\\\x.txt", "dir/"])
@pytest.mark.parametrize("form", ["covariance", "browse", "plot"])
def test_output_files_outside_the_output_directory_are_diagnostics(tmp_path, file, form):
    output = {"covariance": "{covariance: {rows: sat1.r, at: [end], file: \"%s\"}}",
              "browse": "{browse: {at: [end], file: \"%s\"}}",
              "plot": "{plot: {y: \"sigma(sat1.r)\", file: \"%s\"}}"}[form] % file
    text = BASE.read_text() + f"outputs:\n  - {output}\n"
    path = _mission(tmp_path / "m", text)
    errors = _errors(path)
    assert len(errors) == 1, errors
    line = len(BASE.read_text().splitlines()) + 2
    assert errors[0].startswith(f"{path}:{line}:") and "outputs are written inside the output directory" in errors[0]


def test_a_subdirectory_of_the_output_directory_is_fine(tmp_path):
    text = BASE.read_text() + 'outputs:\n  - {covariance: {rows: sat1.r, at: [end], file: "views/sat1.txt"}}\n'
    out = tmp_path / "out"
    run = CliRunner().invoke(cli, ["run", str(_mission(tmp_path / "m", text)), "-o", str(out), "--backend", "numpy"])
    assert run.exit_code == 0, run.output
    assert (out / "views" / "sat1.txt").is_file()


def test_the_writers_last_guard_refuses_a_path_out(tmp_path):
    (tmp_path / "out").mkdir()
    os.symlink(tmp_path, tmp_path / "out" / "up")
    for name in ("../x", "/etc/x", "up/x"):
        with pytest.raises(OutsidePath):
            inside(tmp_path / "out", name)
    assert inside(tmp_path / "out", "a/b.txt") == tmp_path / "out" / "a" / "b.txt"
