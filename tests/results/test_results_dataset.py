"""The Result dataset: accessors, NetCDF round trip, atomic writes."""
import os
import sys
from pathlib import Path

import numpy as np
import pytest

import lincov
from lincov.results import Result, open_results

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "engine"))
import problems as P  # noqa: E402  (the engine tests' hand-built Problems)


def _small():
    rng = np.random.default_rng(0)
    T, n = 4, 3
    A = rng.normal(size=(2, n, n))
    return dict(
        time=[0.0, 10.0, 20.0, 30.0],
        states=["sat.r[0]", "sat.r[1]", "sat.radio.bias"],
        units=["m", "m", "s"],
        consider=[False, False, True],
        variance=rng.random((T, n)),
        cov_time=[0.0, 30.0],
        covariance=A @ A.transpose(0, 2, 1),
        cov_requested=[0.0, 29.0],
        meas_time=[10.0, 20.0, 20.0],
        meas_sensor=["sat.radio", "sat.radio", "sat.gps"],
        meas_target=["beacon_1", "beacon_2", ""],
        meas_residual_sigma=[1.5, np.nan, 0.25],
        meas_taken=[True, False, True],
        objects=["sat", "earth"],
        nominal_r=rng.normal(size=(T, 2, 3)),
        nominal_v=rng.normal(size=(T, 2, 3)),
        nominal_a=rng.normal(size=(T, 2, 3)),
        mission="demo",
        backend="numpy",
        spec_sha256="ab" * 32,
    )


def test_accessors():
    a = _small()
    res = Result.from_arrays(**a)
    np.testing.assert_array_equal(res.time, a["time"])
    assert res.states == a["states"]
    np.testing.assert_array_equal(res.sigma("sat.r"), np.sqrt(a["variance"][:, :2]))
    np.testing.assert_array_equal(res.sigma("sat.r[1]")[:, 0], np.sqrt(a["variance"][:, 1]))
    np.testing.assert_array_equal(res.sigma("sat.radio.bias")[:, 0], np.sqrt(a["variance"][:, 2]))
    np.testing.assert_array_equal(res.covariance(at=30.0), a["covariance"][1])
    np.testing.assert_array_equal(res.covariance(at=29.0), a["covariance"][1])  # requested time
    np.testing.assert_array_equal(res.nominal("earth.v"), a["nominal_v"][:, 1])
    log = res.measurements
    assert len(log) == 3 and list(log.target) == ["beacon_1", "beacon_2", ""]
    assert log.taken.tolist() == [True, False, True]
    np.testing.assert_array_equal(res.sigma("sat.r", frame="inertial"), res.sigma("sat.r"))
    with pytest.raises(KeyError, match="available: 0 s, 30 s"):
        res.covariance(at=15.0)
    with pytest.raises(KeyError):
        res.sigma("sat.v")
    with pytest.raises(KeyError):
        res.nominal("moon.r")


def _same(a: Result, b: Result):
    np.testing.assert_array_equal(a.time, b.time)
    assert a.states == b.states and a.units == b.units
    np.testing.assert_array_equal(a.consider, b.consider)
    np.testing.assert_array_equal(a.variance, b.variance)
    np.testing.assert_array_equal(a.covariance_times, b.covariance_times)
    for t in a.covariance_times:
        np.testing.assert_array_equal(a.covariance(at=t), b.covariance(at=t))
    for o in a.objects:
        for q in "rva":
            np.testing.assert_array_equal(a.nominal(f"{o}.{q}"), b.nominal(f"{o}.{q}"))
    la, lb = a.measurements, b.measurements
    np.testing.assert_array_equal(la.time, lb.time)
    assert list(la.sensor) == list(lb.sensor) and list(la.target) == list(lb.target)
    np.testing.assert_array_equal(la.residual_sigma, lb.residual_sigma)
    np.testing.assert_array_equal(la.taken, lb.taken)
    assert la.taken.dtype == bool
    for k in ("mission", "backend", "spec_sha256", "lincov_version"):
        assert a.attrs[k] == b.attrs[k]


def test_netcdf_round_trip(tmp_path):
    res = Result.from_arrays(**_small())
    path = res.to_netcdf(tmp_path / "results.nc")
    back = open_results(path)
    _same(res, back)
    assert lincov.open_results(path).states == res.states
    assert back.dataset["variance"].dims == ("time", "state")
    assert back.dataset["covariance"].dims == ("cov_time", "state", "state_")
    assert back.dataset["nominal_r"].dims == ("time", "object", "xyz")
    assert sorted(os.listdir(tmp_path)) == ["results.nc"]  # no temporary left


def test_text_is_stored_as_characters_and_older_files_still_read(tmp_path):
    """The measurement log's sensor and target names are NetCDF character arrays (h5py sees
    bytes, not variable-length strings); a file written with HDF5 variable-length strings, as
    before, reads the same."""
    import h5py

    res = Result.from_arrays(**_small())
    path = res.to_netcdf(tmp_path / "results.nc")
    with h5py.File(path, "r") as f:
        assert f["meas_sensor"].dtype == np.dtype("S1") and f["meas_sensor"].ndim == 2
        assert f["meas_target"].dtype == np.dtype("S1")
    older = tmp_path / "older.nc"
    res.dataset.to_netcdf(older, engine="h5netcdf")  # xarray's default: variable-length strings
    with h5py.File(older, "r") as f:
        assert h5py.check_string_dtype(f["meas_sensor"].dtype) is not None
    for p in (path, older):
        back = open_results(p)
        _same(res, back)
        assert list(back.measurements.sensor) == ["sat.radio", "sat.radio", "sat.gps"]
        assert list(back.measurements.target) == ["beacon_1", "beacon_2", ""]


def test_round_trip_of_an_engine_run_with_empty_tables(tmp_path):
    # a run without measurements and covariance times: zero-length meas and cov_time dims
    res = lincov.run(P.gauss_markov(end=20.0), backend="numpy")
    back = open_results(res.to_netcdf(tmp_path / "gm.nc"))
    _same(res, back)
    assert len(back.measurements) == 0 and back.covariance_times.size == 0
    assert back.attrs["backend"] == "numpy" and back.attrs["mission"] == "gauss_markov"


def test_round_trip_of_an_orbiter_run(tmp_path):
    r0, v0 = P.circular_orbit()
    res = lincov.run(P.orbiter(r0, v0, end=600.0, beacon=(P.R_EARTH, 0.0, 0.0), covariance_times=(300.0,)), backend="numpy")
    back = open_results(res.to_netcdf(tmp_path / "orb.nc"))
    _same(res, back)
    np.testing.assert_allclose(back.nominal("sat.r")[0], r0)
    assert back.objects == ["sat", "beacon", "earth"]


def test_failed_write_leaves_no_partial_file_and_keeps_the_old_one(tmp_path, monkeypatch):
    path = tmp_path / "results.nc"
    path.write_bytes(b"previous results")
    res = Result.from_arrays(**_small())
    ds_type = type(res.dataset)
    real = ds_type.dump_to_store

    def failing(self, store, *args, **kw):
        real(self, store, *args, **kw)  # the whole dataset is in the temporary file now...
        raise OSError("disk full")  # ...and then the write fails

    monkeypatch.setattr(ds_type, "dump_to_store", failing)
    with pytest.raises(OSError, match="disk full"):
        res.to_netcdf(path)
    assert path.read_bytes() == b"previous results"
    assert sorted(os.listdir(tmp_path)) == ["results.nc"]


def test_writing_a_results_file_does_not_import_dask_distributed(tmp_path):
    """Dataset.to_netcdf asks Dask which scheduler runs, importing Dask distributed (0.13 s;
    xarray itself imports Dask to recognise its arrays); the results writer gives h5netcdf
    its lock itself.  In a fresh interpreter."""
    import subprocess

    code = ("import sys, numpy as np\n"
            "from lincov.results.dataset import write_netcdf\n"
            "import xarray as xr\n"
            f"write_netcdf(xr.Dataset({{'v': ('t', np.arange(3.0)), 's': ('t', ['a', 'bb', ''])}}), {str(tmp_path / 'x.nc')!r})\n"
            "print(sorted(m for m in sys.modules if m.startswith(('distributed', 'dask.distributed'))))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    import xarray as xr
    with xr.open_dataset(tmp_path / "x.nc", engine="h5netcdf") as ds:
        assert list(ds["s"].values) == ["a", "bb", ""] and list(ds["v"].values) == [0.0, 1.0, 2.0]


def test_write_replaces_an_existing_file(tmp_path):
    path = tmp_path / "results.nc"
    path.write_bytes(b"old")
    Result.from_arrays(**_small()).to_netcdf(path)
    assert open_results(path).attrs["mission"] == "demo"
