"""lincov sweep (issue 15): cases from --set and sweep files, edited missions,
reruns that skip finished cases, failures that stop nothing, and a worker
killed mid-sweep that loses no case and duplicates none.

The reference numbers of every comparison are direct ``lincov.run`` calls on
a copy of the mission edited by plain text replacement (not through the
sweep's YAML editing), on the same numpy backend."""
from __future__ import annotations

import math
import multiprocessing
import os
import shutil
import signal
from pathlib import Path

import numpy as np
import pytest

import lincov
from lincov.results import open_results
from lincov.studies.sweep import (CASE_ATTR, Parameter, Sweep, SweepError, cases_of, check_paths, done, edit,
                                  jobs, load_sweep_file, parse_set, run_case, run_sweep)

HERE = Path(__file__).parent / "missions"
MISSION = HERE / "orbit.yaml"
SIG = "sensors.fix.implementations.basic.parameters.sig"
R0 = "initial_covariance.sat.r"


def direct(tmp_path, replacements: dict[str, str]):
    """A direct run of the mission edited by text replacement, in a copy of its directory."""
    d = tmp_path / "direct"
    if d.exists():
        shutil.rmtree(d)
    shutil.copytree(HERE, d)
    text = MISSION.read_text()
    for old, new in replacements.items():
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    (d / "orbit.yaml").write_text(text)
    return lincov.run(lincov.formulate(lincov.load(d / "orbit.yaml")), backend="numpy")


def same_numbers(a, b) -> None:
    assert np.array_equal(a.time, b.time)
    assert np.allclose(a.variance, b.variance, rtol=1e-12, atol=0)
    ma, mb = a.measurements, b.measurements
    assert np.array_equal(ma.time, mb.time) and np.array_equal(ma.taken, mb.taken)
    assert np.allclose(ma.residual_sigma, mb.residual_sigma, rtol=1e-12, equal_nan=True)


# ------------------------------------------------------------------ cases
def test_grid_is_every_combination_last_fastest_and_zip_pairs():
    a, b = Parameter("a", ("1", "2")), Parameter("b", ("x", "y", "z"))
    grid = cases_of([a, b])
    assert [c.values for c in grid[:4]] == [(("a", "1"), ("b", "x")), (("a", "1"), ("b", "y")),
                                            (("a", "1"), ("b", "z")), (("a", "2"), ("b", "x"))]
    assert len(grid) == 6 and [c.id for c in grid] == ["0000", "0001", "0002", "0003", "0004", "0005"]
    z = cases_of([Parameter("a", ("1", "2", "3")), Parameter("b", ("x", "y", "z"))], "zip")
    assert [dict(c.values) for c in z] == [{"a": "1", "b": "x"}, {"a": "2", "b": "y"}, {"a": "3", "b": "z"}]
    with pytest.raises(SweepError, match="as many values each"):
        cases_of([a, b], "zip")
    with pytest.raises(SweepError, match="given twice"):
        cases_of([a, a])


def test_parse_set_keeps_brackets_and_units_together():
    p = parse_set("platforms.sat.elements.a=7000 km, 7100 km")
    assert p == Parameter("platforms.sat.elements.a", ("7000 km", "7100 km"))
    assert parse_set("x.rotation=[0, 0, 1] rad/s,'a, b'").values == ("[0, 0, 1] rad/s", "'a, b'")
    with pytest.raises(SweepError, match="expected PATH=V1,V2"):
        parse_set("no-equals-sign")


def test_edit_changes_only_the_named_values_and_keeps_the_lines():
    text = MISSION.read_text()
    out = edit(text, [(SIG, "3 m"), (R0, "50 m"), ("measurements[0].frequency", "1 Hz"),
                      ("platforms.sat.elements.a", "7100 km")])
    changed = [(a, b) for a, b in zip(text.splitlines(), out.splitlines()) if a.strip() != b.strip()]
    assert len(text.splitlines()) == len(out.splitlines())  # diagnostics keep their line numbers
    assert [b.strip() for _, b in changed] == ["parameters: {sig: 3 m}",
                                               "elements: {a: 7100 km, e: 0, i: 30 deg, raan: 0 deg, argp: 0 deg, nu: 0 deg}",
                                               "frequency: 1 Hz", "sat.r: 50 m"]
    assert "# A small orbiter mission" in out  # comments kept


def test_a_missing_path_names_it_with_did_you_mean_and_its_place():
    with pytest.raises(SweepError) as e:
        check_paths(MISSION, [Parameter("sensors.fix.implementations.basic.parameters.sigma", ("1 m",))])
    (msg,) = e.value.diagnostics
    # orbit.yaml line 21, column 21: the value of 'parameters' ({sig: 10 m})
    assert msg.startswith(f"{MISSION}:21:21: error: the mission has no value at "
                          "sensors.fix.implementations.basic.parameters.sigma")
    assert "did you mean 'sig'" in msg
    with pytest.raises(SweepError, match=r"list of 1 items: give an index 0..0"):
        check_paths(MISSION, [Parameter("measurements.3.frequency", ("1 Hz",))])
    with pytest.raises(SweepError, match="is a mapping, not a value"):
        check_paths(MISSION, [Parameter("platforms.sat", ("1",))])
    with pytest.raises(SweepError, match="not the files it includes"):
        check_paths(MISSION, [Parameter("constants.noise_scale", ("2",))])


# ------------------------------------------------------------- one case
def test_a_case_has_the_numbers_of_a_direct_run_of_the_edited_mission(tmp_path):
    sw = Sweep(MISSION, [parse_set(f"{SIG}=3 m"), parse_set(f"{R0}=50 m")])
    (job,) = jobs(sw, tmp_path / "out")
    outcome = run_case(job)
    assert outcome.status == "ok", outcome.messages
    ref = direct(tmp_path, {"parameters: {sig: 10 m}": "parameters: {sig: 3 m}", "sat.r: 100 m": "sat.r: 50 m"})
    same_numbers(open_results(outcome.path), ref)
    # the include (parts/scale.yaml) was read from the mission's directory, not from the output directory
    assert not (tmp_path / "out" / "parts").exists()


def test_a_bad_value_is_the_usual_diagnostic_naming_the_case(tmp_path):
    sw = Sweep(MISSION, [parse_set(f"{R0}=10 m,ten metres,20 m")])
    outcomes = run_sweep(sw, tmp_path / "out", workers=1)
    assert [o.status for o in outcomes] == ["ok", "invalid", "ok"]
    (msg,) = outcomes[1].messages
    # line 38 column 10 of orbit.yaml: the value of 'sat.r' under initial_covariance
    assert msg.startswith(f"case 0001 ({R0}=ten metres): {MISSION}:38:10: error: ")
    assert "ten metres" in msg
    assert sorted(p.name for p in (tmp_path / "out" / "cases").glob("*.nc")) == ["0000.nc", "0002.nc"]


def test_a_rerun_skips_finished_cases_and_redoes_changed_or_half_written_ones(tmp_path):
    out = tmp_path / "out"
    sw = Sweep(MISSION, [parse_set(f"{SIG}=1 m,2 m,4 m")])
    first = run_sweep(sw, out, workers=1)
    assert [o.status for o in first] == ["ok"] * 3
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "cases").glob("*.nc")}
    again = run_sweep(sw, out, workers=1)
    assert [o.status for o in again] == ["skipped"] * 3
    assert {p.name: p.stat().st_mtime_ns for p in (out / "cases").glob("*.nc")} == stamps
    # case 0001 truncated by a kill (no rename guard), case 0002's definition changed, a dead writer's temporary
    (out / "cases" / "0001.nc").write_bytes(b"\x89HDF\r\n\x1a\n truncated")
    stale = out / "cases" / ".0000.nc.lincov-999999999-abc.tmp"
    stale.write_bytes(b"partial")
    sw2 = Sweep(MISSION, [parse_set(f"{SIG}=1 m,2 m,5 m")])
    third = run_sweep(sw2, out, workers=1)
    assert [o.status for o in third] == ["skipped", "ok", "ok"]
    assert not stale.exists()
    ref = direct(tmp_path, {"parameters: {sig: 10 m}": "parameters: {sig: 5 m}"})
    same_numbers(open_results(out / "cases" / "0002.nc"), ref)
    assert done(out / "cases" / "0002.nc", jobs(sw2, out)[2].stamp)


def test_a_local_worker_killed_mid_sweep_loses_no_case(tmp_path):
    out = tmp_path / "out"
    sw = Sweep(MISSION, [parse_set(f"{SIG}=" + ",".join(f"{k} m" for k in range(1, 9)))])
    killed = []

    def kill_one(outcome):
        if len(killed) == 0:
            kids = multiprocessing.active_children()  # the pool's worker processes
            if kids:
                os.kill(kids[0].pid, signal.SIGKILL)
                killed.append(kids[0].pid)

    outcomes = run_sweep(sw, out, on_outcome=kill_one, workers=2)
    assert killed
    # a case whose worker died after renaming its file into place is found done by its rerun: 'skipped'
    assert all(o.status in ("ok", "skipped") for o in outcomes) and len(outcomes) == 8
    assert sorted(p.name for p in (out / "cases").iterdir() if p.suffix == ".nc") == [f"{k:04d}.nc" for k in range(8)]


# ------------------------------------------------------------ Dask, 100 cases
def test_a_hundred_cases_on_a_local_cluster_with_a_worker_killed(tmp_path):
    distributed = pytest.importorskip("distributed")
    import dask

    out = tmp_path / "out"
    sigs = [f"{k} m" for k in range(1, 11)]
    r0s = [f"{10 * k} m" for k in range(1, 11)]
    sw = Sweep(MISSION, [Parameter(SIG, tuple(sigs)), Parameter(R0, tuple(r0s))], metrics=["max(3*sigma(sat.r))"])
    seen, pids = [], {}
    with dask.config.set({"distributed.worker.multiprocessing-method": "fork"}), \
            distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                     silence_logs=50) as cluster, distributed.Client(cluster) as client:
        pids.update(client.run(os.getpid))

        def kill_mid_way(outcome):
            seen.append(outcome.case.id)
            if len(seen) == 10:  # both workers are busy with later cases: one dies mid-case
                os.kill(next(iter(pids.values())), signal.SIGKILL)

        outcomes = run_sweep(sw, out, scheduler=cluster.scheduler_address, on_outcome=kill_mid_way)
        after = set(client.run(os.getpid).values())
    assert next(iter(pids.values())) not in after  # the worker really died (its nanny started another)
    assert len(seen) == 100 and len(set(seen)) == 100  # each case reported once
    assert all(o.status in ("ok", "skipped") for o in outcomes) and len(outcomes) == 100
    files = sorted(p.name for p in (out / "cases").iterdir() if p.suffix == ".nc")
    assert files == [f"{k:04d}.nc" for k in range(100)]
    assert not [p for p in (out / "cases").iterdir() if p.name.startswith(".")]  # no temporaries left
    # case 57 = sig index 5 (6 m), r0 index 7 (80 m): the numbers of a single run
    ref = direct(tmp_path, {"parameters: {sig: 10 m}": "parameters: {sig: 6 m}", "sat.r: 100 m": "sat.r: 80 m"})
    res = open_results(out / "cases" / "0057.nc")
    same_numbers(res, ref)
    import h5py

    with h5py.File(out / "cases" / "0057.nc") as f:
        assert f"[\"{SIG}\", \"6 m\"]" in str(f.attrs[CASE_ATTR])


# ------------------------------------------------------------- sweep files
def test_sweep_file_ranges_log_spaces_and_seeded_samples(tmp_path):
    f = tmp_path / "study.yaml"
    f.write_text(f"""mission: {MISSION}
mode: zip
parameters:
  {SIG}: {{range: {{from: 1 m, to: 3 m, count: 3}}}}
  {R0}: {{log: {{from: 1 m, to: 1 km, count: 3}}}}
  platforms.sat.process_noise.velocity: {{random: {{from: 1e-9 m^2/s^3, to: 1e-8 m^2/s^3, count: 3, seed: 4}}}}
metrics: [final(sigma(sat.v))]
""")
    sw = load_sweep_file(f)
    assert sw.mode == "zip" and sw.metrics == ["final(sigma(sat.v))"]
    assert sw.parameters[0].values == ("1 m", "2 m", "3 m")
    assert sw.parameters[1].values == ("1 m", "31.6227766017 m", "1000 m")  # 1 km in the unit of 'from'; sqrt(1000)
    # numpy's default_rng(4).uniform is the reference for the samples
    expect = np.random.default_rng(4).uniform(1e-9, 1e-8, 3)
    got = [float(v.split()[0]) for v in sw.parameters[2].values]
    assert np.allclose(got, expect, rtol=1e-11)
    assert load_sweep_file(f).parameters[2].values == sw.parameters[2].values  # same seed, same samples


def test_sweep_file_problems_are_located(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(f"mission: {MISSION}\nparameters:\n  {SIG}: {{range: {{from: 1 m, to: 3 kg, count: 3}}}}\n"
                 "  x.y: {linear: {from: 1, to: 2, count: 2}}\nmetrix: []\n")
    with pytest.raises(SweepError) as e:
        load_sweep_file(f)
    d = e.value.diagnostics
    assert any(m.startswith(f"{f}:3:") and "cannot be written in the unit of 'from'" in m for m in d)
    assert any(m.startswith(f"{f}:4:9:") and "unknown kind of values 'linear'" in m for m in d)
    assert any(m.startswith(f"{f}:5:1:") and "did you mean 'metrics'" in m for m in d)
