"""Issue 10, crashes and partial outputs: a mission's text is shown as written
(never read as rich markup or a format string), outputs are validated before
the simulation, every output is written atomically with ordinary permissions,
a run's output set is marked complete only at its end (MANIFEST.json), and
stale temporaries of killed runs are cleaned."""
from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import pytest
from click.testing import CliRunner

from lincov.cli import lincov as cli
from lincov.results.atomic import MANIFEST, RunManifest, atomic_path, clean_stale, file_mode

from hostile import BASE


def _mission(tmp_path: Path, name: str = "security base", extra: str = "") -> Path:
    path = tmp_path / "m.yaml"
    path.write_text(BASE.read_text().replace("name: security base", f"name: {name!r}") + extra)
    return path


def _run(*args):
    return CliRunner().invoke(cli, list(args))


@pytest.mark.parametrize("name", ["Mission {x}", "Mission [bold]x[/bold] [red", "{0} {} %s $x", "[link=file:///etc]x[/link]"])
def test_names_with_markup_or_format_text_run_and_are_printed_as_written(tmp_path, name):
    path = _mission(tmp_path, name)
    check = _run("check", str(path))
    assert check.exit_code == 0, check.output
    assert name in check.output
    run = _run("run", str(path), "-o", str(tmp_path / "out"), "--backend", "numpy")
    assert run.exit_code == 0, run.output


def test_invalid_outputs_stop_before_the_simulation_and_write_nothing(tmp_path):
    path = _mission(tmp_path, extra='outputs:\n  - {plot: {y: "sigma(nosuch.r)"}}\n')
    out = tmp_path / "out"
    run = _run("run", str(path), "-o", str(out), "--backend", "numpy")
    assert run.exit_code == 1
    assert "nosuch" in run.output
    assert not out.exists()


def test_a_finished_run_lists_its_files_in_a_complete_manifest_with_ordinary_modes(tmp_path):
    out = tmp_path / "out"
    run = _run("run", str(_mission(tmp_path)), "-o", str(out), "--backend", "numpy")
    assert run.exit_code == 0, run.output
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["complete"] is True and manifest["mission"] == "security base"
    assert "results.nc" in manifest["files"] and all((out / f).is_file() for f in manifest["files"])
    for f in manifest["files"] + [MANIFEST]:
        assert stat.S_IMODE((out / f).stat().st_mode) == file_mode()  # 0666 & ~umask, not mkstemp's 0600
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]


def test_a_run_killed_while_writing_leaves_an_incomplete_manifest(tmp_path, monkeypatch):
    """The kill is simulated by an interrupt inside the output writers, after
    the new results file is in place beside an earlier run's outputs."""
    out = tmp_path / "out"
    assert _run("run", str(_mission(tmp_path)), "-o", str(out), "--backend", "numpy").exit_code == 0
    import lincov.analysis.outputs as outputs

    def killed(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(outputs, "write_outputs", killed)
    run = _run("run", str(_mission(tmp_path)), "-o", str(out), "--backend", "numpy")
    assert run.exit_code != 0
    manifest = RunManifest.read(out)
    assert manifest is not None and manifest["complete"] is False


def test_stale_temporaries_of_dead_processes_are_cleaned_and_live_ones_kept(tmp_path):
    dead = 2**22 + 12345  # above Linux's default pid_max of 2^22: no such process
    stale = tmp_path / f".results.nc.lincov-{dead}-abc123.tmp"
    stale_dir = tmp_path / f"lincov-run-{dead}-xyz_9"
    live = tmp_path / f".plot.png.lincov-{os.getpid()}-def456.tmp"
    other = tmp_path / ".notes.tmp"
    for p in (stale, live, other):
        p.write_text("partial")
    stale_dir.mkdir()
    (stale_dir / "results.bin.tmp").write_text("partial")
    removed = clean_stale(tmp_path)
    assert set(removed) == {stale, stale_dir}
    assert live.exists() and other.exists()


def test_atomic_path_leaves_the_old_file_when_the_writer_fails(tmp_path):
    target = tmp_path / "r.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["r.txt"]
