"""``lincov plot RESULTS --y EXPR [--x EXPR] [--frame F] -o FILE`` from a saved
results file alone (issue 6).  Reference values: the factory's covariances
(analysis_cases) turned with its closed-form RIC axes, compared with the line
data of the figure the command drew."""
from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

import analysis_cases as C
from lincov.analysis.cli_plot import plot_command


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    result, E = C.make_result(T=21)
    return result.to_netcdf(d / "results.nc"), E, d


def test_plot_from_a_saved_file(saved):
    path, _, d = saved
    out = d / "pos.svg"
    run = CliRunner().invoke(plot_command, [str(path), "--y", "3*sigma(sat1.r)", "--x", "t/60",
                                            "--frame", "ric(sat1)", "-o", str(out)])
    assert run.exit_code == 0, run.output
    assert f"wrote {out}" in run.output
    assert out.read_text().lstrip().startswith("<?xml")


def test_the_frame_option_turns_sigma(saved, monkeypatch):
    # the figure handed to savefig carries the RIC sigmas: sqrt(diag(A E A'))
    import lincov.analysis.plots as plots

    path, E, d = saved
    seen = {}
    real = plots.plot

    def spy(*a, **k):
        seen["fig"] = real(*a, **k)
        return seen["fig"]

    monkeypatch.setattr("lincov.analysis.cli_plot.plot", spy)
    run = CliRunner().invoke(plot_command, [str(path), "--y", "sigma(sat1.r)", "--frame", "ric(sat1)",
                                            "-o", str(d / "f.png")])
    assert run.exit_code == 0, run.output
    t = np.linspace(0.0, 600.0, 21)
    A = C.orbit_axes(t)
    ref = np.sqrt(np.diagonal(A @ E[:, :3, :3] @ np.swapaxes(A, 1, 2), axis1=1, axis2=2))
    axes = seen["fig"].axes
    assert [a.get_ylabel() for a in axes] == ["radial (m)", "in-track (m)", "cross-track (m)"]
    for k, ax in enumerate(axes):
        np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), ref[:, k], rtol=1e-12)


@pytest.mark.parametrize("args, words", [
    (["--y", "sigma(sat1.q)"], "no error state 'sat1.q'"),
    (["--y", "sigma(sat1.r"], "unexpected end"),
    (["--y", "sigma(sat1.r)", "--frame", "ric(bob)"], "no platform 'bob'"),
    (["--y", "t", "--x", "norm(sat7.r)"], "unknown name 'sat7.r'"),
])
def test_bad_input_is_a_usage_error_not_a_traceback(saved, args, words):
    path, _, d = saved
    run = CliRunner().invoke(plot_command, [str(path), *args, "-o", str(d / "bad.png")])
    assert run.exit_code == 2
    assert words in run.output
    assert "Traceback" not in run.output
    assert not (d / "bad.png").exists()


def test_a_mission_file_is_not_a_results_file_and_says_what_to_do(saved):
    _, _, d = saved
    mission = d / "mission.yaml"
    mission.write_text("lincov: 1\nbodies: {earth: {}}\n")
    run = CliRunner().invoke(plot_command, [str(mission), "--y", "t", "-o", str(d / "m.png")])
    assert run.exit_code == 2 and "Traceback" not in run.output
    text = " ".join(run.output.split())  # click wraps long messages
    assert f"{mission} is not a lincov results file" in text
    assert "expected a results.nc written by `lincov run`" in text
    assert "a results.bin written by a generated program" in text
    assert f"looks like a mission file: run it first with `lincov run {mission} -o DIR`" in text
    assert not (d / "m.png").exists()


def test_another_file_names_the_expected_results_files(saved):
    _, _, d = saved
    other = d / "notes.txt"
    other.write_text("hello\n")
    run = CliRunner().invoke(plot_command, [str(other), "--y", "t", "-o", str(d / "n.png")])
    assert run.exit_code == 2
    text = " ".join(run.output.split())
    assert "expected a results.nc written by `lincov run`" in text and "results.bin" in text
    assert "looks like a mission" not in text
