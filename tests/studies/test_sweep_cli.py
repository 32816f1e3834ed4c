"""``lincov sweep`` on the command line (issue 15): summary NetCDF and CSV,
metric values, plots, failures and bad paths reported without a traceback.
Reference numbers: the Result's own sigma arrays reduced with numpy."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import xarray as xr
from click.testing import CliRunner

from lincov.analysis.sweep import metric
from lincov.cli import lincov
from lincov.results import open_results

MISSION = Path(__file__).parent / "missions" / "orbit.yaml"
SIG = "sensors.fix.implementations.basic.parameters.sig"
R0 = "initial_covariance.sat.r"


def sweep(*args):
    return CliRunner().invoke(lincov, ["sweep", *map(str, args)], catch_exceptions=False)


def test_grid_sweep_writes_cases_summary_and_plots(tmp_path):
    out = tmp_path / "out"
    r = sweep(MISSION, "--set", f"{SIG}=1 m,4 m", "--set", f"{R0}=10 m,20 m,ten", "--metric",
              "max(3*sigma(sat.r))", "--metric", "sigma(sat.v)", "-o", out)
    assert r.exit_code == 1  # the two 'ten' cases are invalid; the four others ran
    assert "case 0002" in r.stderr and "case 0005" in r.stderr and ":38:10: error:" in r.stderr
    assert "6 cases: 4 run, 0 already done, 2 failed" in r.stdout
    ds = xr.open_dataset(out / "summary.nc", engine="h5netcdf").load()
    assert list(ds["status"].values) == ["ok", "ok", "invalid", "ok", "ok", "invalid"]
    assert list(ds[f"{R0} (SI)"].values[:2]) == [10.0, 20.0]
    names = {ds[v].attrs["long_name"]: v for v in ds.data_vars if v.startswith("metric_")}
    assert list(names) == ["max(3*sigma(sat.r))", "sigma(sat.v)[0]", "sigma(sat.v)[1]", "sigma(sat.v)[2]"]
    res = open_results(out / "cases" / "0004.nc")  # 4 m, 20 m
    assert ds[names["max(3*sigma(sat.r))"]].values[4] == np.max(3 * res.sigma("sat.r"))
    assert ds[names["sigma(sat.v)[1]"]].values[4] == res.sigma("sat.v")[-1, 1]
    assert np.isnan(ds[names["max(3*sigma(sat.r))"]].values[2])
    rows = list(csv.reader((out / "summary.csv").open()))
    assert rows[0][:4] == ["case", SIG, R0, f"{SIG} (SI)"] and rows[0][6] == "max(3*sigma(sat.r))"
    assert rows[5][1:3] == ["4 m", "20 m"] and float(rows[5][6]) == np.max(3 * res.sigma("sat.r"))
    assert all((out / f"metric_{k}.png").stat().st_size > 5000 for k in range(4))
    # a rerun keeps the finished cases: the same sweep reruns only the failed ones
    r2 = sweep(MISSION, "--set", f"{SIG}=1 m,4 m", "--set", f"{R0}=10 m,20 m,ten", "-o", out)
    assert r2.exit_code == 1 and "6 cases: 0 run, 4 already done, 2 failed" in r2.stdout
    # cases are numbered by position: a smaller grid keeps 0000 and 0001 (same values), reruns 0002 and 0003
    r3 = sweep(MISSION, "--set", f"{SIG}=1 m,4 m", "--set", f"{R0}=10 m,20 m", "-o", out)
    assert r3.exit_code == 0 and "4 cases: 2 run, 2 already done, 0 failed" in r3.stdout


def test_metric_reductions_against_numpy():
    import lincov

    res = lincov.run(lincov.formulate(lincov.load(MISSION)), backend="numpy")
    s = res.sigma("sat.r")
    assert metric("max(3*sigma(sat.r))", res) == [("max(3*sigma(sat.r))", float(np.max(3 * s)))]
    assert metric("min(sigma(sat.r)[1])", res)[0][1] == float(np.min(s[:, 1]))
    assert np.isclose(metric("rms(sigma(sat.r))", res)[0][1], np.sqrt(np.mean(s ** 2)), rtol=1e-15)
    assert metric("final(norm(sigma(sat.r)))", res)[0][1] == np.linalg.norm(s[-1])
    assert metric("max(sigma(sat.r)[0], sigma(sat.r)[1])", res)[0][1] == max(s[-1, 0], s[-1, 1])  # element-wise


def test_zip_and_one_parameter_plot(tmp_path):
    r = sweep(MISSION, "--set", f"{SIG}=1 m,10 m,100 m", "--set", f"{R0}=10 m,20 m,30 m", "--zip",
              "--metric", "sigma(sat.r)[0]", "-o", tmp_path)
    assert r.exit_code == 0, r.output
    assert "3 cases: 3 run" in r.stdout and (tmp_path / "metric_0.png").exists()


def test_bad_paths_and_usage_without_traceback(tmp_path):
    # 21:9 is where the mapping of implementations.basic starts (orbit.yaml, "parameters:")
    r = sweep(MISSION, "--set", "sensors.fix.implementations.basic.parameter.sig=1 m", "-o", tmp_path)
    assert r.exit_code == 1 and "Traceback" not in r.output
    assert f"{MISSION}:21:9: error: the mission has no value at sensors.fix.implementations.basic.parameter.sig" \
        in r.stderr and "did you mean 'parameters'" in r.stderr
    r = sweep(MISSION, "--set", f"{SIG}=1 m,2 m", "--set", f"{R0}=1 m", "--zip", "-o", tmp_path)
    assert r.exit_code == 1 and "as many values each" in r.stderr
    r = sweep(MISSION, "-o", tmp_path)
    assert r.exit_code == 2 and "--set" in r.stderr


def test_sweep_file_on_the_command_line(tmp_path):
    f = tmp_path / "study.yaml"
    f.write_text(f"mission: {MISSION}\nparameters:\n  {SIG}: {{log: {{from: 1 m, to: 100 m, count: 3}}}}\n"
                 "metrics: ['max(sigma(sat.r))']\n")
    r = sweep("--sweep", f, "-o", tmp_path / "out")
    assert r.exit_code == 0, r.output
    rows = list(csv.reader((tmp_path / "out" / "summary.csv").open()))
    assert [row[1] for row in rows[1:]] == ["1 m", "10 m", "100 m"]


def test_bad_metrics_are_reported_once_or_before_running(tmp_path):
    r = sweep(MISSION, "--set", f"{SIG}=1 m", "--metric", "max(3*sigma(sat.r)", "-o", tmp_path / "a")
    assert r.exit_code == 1 and "--metric 'max(3*sigma(sat.r)'" in r.stderr
    assert not (tmp_path / "a" / "cases").exists()  # nothing ran
    r = sweep(MISSION, "--set", f"{SIG}=1 m,2 m,3 m", "--metric", "sigma(sat.w)", "--metric", "sigma(sat.r)[0]",
              "-o", tmp_path / "b")
    assert r.exit_code == 1 and r.stderr.count("--metric 'sigma(sat.w)'") == 1 and "sat.w" in r.stderr
    rows = list(csv.reader((tmp_path / "b" / "summary.csv").open()))
    assert rows[0][-1] == "sigma(sat.r)[0]" and all(row[-1] for row in rows[1:])  # the good metric is there
