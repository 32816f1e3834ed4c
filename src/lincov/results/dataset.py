"""The Result of a run: an xarray Dataset with the accessors of ARCHITECTURE.md.

Layout (also the NetCDF layout, written with h5netcdf):

* dims ``time``, ``state`` (coordinate: state names), ``state_`` (the second
  covariance axis), ``cov_time``, ``meas``, ``object``, ``xyz``;
* ``units(state)`` (str), ``consider(state)`` (bool);
* ``variance(time, state)`` (SI units squared), values after that time's updates;
* ``covariance(cov_time, state, state_)`` full matrices at the step
  boundaries nearest the requested times ``cov_requested(cov_req)``;
* the measurement log ``meas_time, meas_sensor, meas_target,
  meas_residual_sigma, meas_taken`` on ``meas`` (due measurements; not
  taken ones have NaN residual sigma);
* ``nominal_r``, ``nominal_v``, ``nominal_a`` ``(time, object, xyz)``: the
  nominal inertial state of every platform and body at the output times;
* global attributes ``mission``, ``lincov_version``, ``backend``, ``spec_sha256``.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from lincov.model.problem import TIME_TOL
from lincov.results.atomic import atomic_path

HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"


@functools.lru_cache(maxsize=1)
def _version() -> str:
    """lincov's installed version, looked up once per process (importlib.metadata scans the path)."""
    try:
        from importlib.metadata import version

        return version("lincov")
    except Exception:  # not installed (running from a source tree)
        return "0+unknown"


@dataclass(frozen=True)
class StringCodes:
    """Strings given as a table of the distinct ones and an index into it per item
    (a results file's measurement log: a few sensor names, many records)."""

    table: tuple[str, ...]
    codes: np.ndarray  # (M,) int, each in 0 .. len(table) - 1


def _strings(values) -> np.ndarray:
    """A numpy array of Python strings (object dtype: variable-length in NetCDF).
    :class:`StringCodes` are looked up in their table (converted once) in one step."""
    if isinstance(values, StringCodes):
        return _strings(values.table)[np.asarray(values.codes, dtype=np.intp).reshape(-1)]
    arr = np.empty(len(values), dtype=object)
    arr[:] = [str(v) for v in values]
    return arr


@dataclass(frozen=True, eq=False)
class MeasurementLog:
    """Every due measurement, in processing order: when, which sensor and
    target, the prior residual sigma sqrt(b' E b) (NaN when not taken), and
    whether it was taken (sensor on and every constraint met)."""

    time: np.ndarray  # (M,) s
    sensor: np.ndarray  # (M,) str
    target: np.ndarray  # (M,) str
    residual_sigma: np.ndarray  # (M,) measurement units
    taken: np.ndarray  # (M,) bool

    def __len__(self) -> int:
        return int(self.time.shape[0])


class Result:
    """Variances, covariances, nominal states and the measurement log of one run."""

    def __init__(self, dataset: xr.Dataset):
        self._ds = dataset
        self._states = [str(s) for s in dataset["state"].values]
        self._index = {s: i for i, s in enumerate(self._states)}
        self._objects = [str(o) for o in dataset["object"].values]

    # ------------------------------------------------------------ construction
    @classmethod
    def from_arrays(
        cls,
        *,
        time,
        states,
        units,
        consider,
        variance,
        cov_time=(),
        covariance=None,
        cov_requested=None,
        meas_time=(),
        meas_sensor=(),
        meas_target=(),
        meas_residual_sigma=(),
        meas_taken=(),
        objects=(),
        nominal_r=None,
        nominal_v=None,
        nominal_a=None,
        mission: str = "",
        backend: str = "numpy",
        spec_sha256: str = "",
        lincov_version: str | None = None,
    ) -> "Result":
        """Build a Result from plain arrays (every backend's reader uses this).

        time (T,) s; states (n,) names; units (n,) str; consider (n,) bool;
        variance (T, n); cov_time (C,) s; covariance (C, n, n); cov_requested
        the requested covariance times (default: cov_time); meas_* (M,);
        objects (P,) names; nominal_r/v/a (T, P, 3) inertial m, m/s, m/s^2.
        meas_sensor and meas_target may be :class:`StringCodes`.
        """
        time = np.asarray(time, dtype=float).reshape(-1)
        n = len(states)
        T = time.shape[0]
        variance = np.asarray(variance, dtype=float).reshape(T, n)
        cov_time = np.asarray(cov_time, dtype=float).reshape(-1)
        C = cov_time.shape[0]
        covariance = np.zeros((0, n, n)) if covariance is None else np.asarray(covariance, dtype=float).reshape(C, n, n)
        cov_requested = cov_time if cov_requested is None else np.asarray(cov_requested, dtype=float).reshape(-1)
        P = len(objects)
        nom = {}
        for q, arr in (("r", nominal_r), ("v", nominal_v), ("a", nominal_a)):
            nom[q] = np.full((T, P, 3), np.nan) if arr is None else np.asarray(arr, dtype=float).reshape(T, P, 3)
        meas_time = np.asarray(meas_time, dtype=float).reshape(-1)
        M = meas_time.shape[0]
        ds = xr.Dataset(
            data_vars={
                "units": (("state",), _strings(units)),
                "consider": (("state",), np.asarray(consider, dtype=bool).reshape(n)),
                "variance": (("time", "state"), variance),
                "covariance": (("cov_time", "state", "state_"), covariance),
                "cov_requested": (("cov_req",), cov_requested),
                "meas_time": (("meas",), meas_time),
                # built here as Python strings: xarray's own check of object arrays (through a pandas
                # Series, 10 ms per 100,000 strings) is skipped
                "meas_sensor": xr.Variable(("meas",), _strings(meas_sensor), fastpath=True),
                "meas_target": xr.Variable(("meas",), _strings(meas_target), fastpath=True),
                "meas_residual_sigma": (("meas",), np.asarray(meas_residual_sigma, dtype=float).reshape(M)),
                "meas_taken": (("meas",), np.asarray(meas_taken, dtype=bool).reshape(M)),
                "nominal_r": (("time", "object", "xyz"), nom["r"]),
                "nominal_v": (("time", "object", "xyz"), nom["v"]),
                "nominal_a": (("time", "object", "xyz"), nom["a"]),
            },
            coords={
                "time": (("time",), time, {"units": "s"}),
                "state": (("state",), _strings(states)),
                "cov_time": (("cov_time",), cov_time, {"units": "s"}),
                "object": (("object",), _strings(objects)),
                "xyz": (("xyz",), _strings(["x", "y", "z"])),
            },
            attrs={
                "mission": str(mission),
                "lincov_version": lincov_version or _version(),
                "backend": str(backend),
                "spec_sha256": str(spec_sha256),
                "complete": 1,
            },
        )
        ds["variance"].attrs["long_name"] = "error variance after the updates at that time (SI units squared)"
        ds["covariance"].attrs["long_name"] = "full error covariance at the step boundaries nearest cov_requested"
        ds["meas_residual_sigma"].attrs["long_name"] = "prior residual sigma sqrt(b' E b); NaN when not taken"
        for q, u in (("r", "m"), ("v", "m/s"), ("a", "m/s^2")):
            ds[f"nominal_{q}"].attrs["units"] = u
        return cls(ds)

    # --------------------------------------------------------------- accessors
    @property
    def dataset(self) -> xr.Dataset:
        return self._ds

    @property
    def time(self) -> np.ndarray:
        return self._ds["time"].values

    @property
    def states(self) -> list[str]:
        return list(self._states)

    @property
    def units(self) -> list[str]:
        return [str(u) for u in self._ds["units"].values]

    @property
    def consider(self) -> np.ndarray:
        return self._ds["consider"].values.astype(bool)

    @property
    def variance(self) -> np.ndarray:
        return self._ds["variance"].values

    @property
    def objects(self) -> list[str]:
        return list(self._objects)

    @property
    def covariance_times(self) -> np.ndarray:
        return self._ds["cov_time"].values

    def indices(self, path: str) -> list[int]:
        """State indices of an error-state path: ``sat1.r`` (every component),
        ``sat1.r[0]``, ``sat1.radio.clock_bias``."""
        if path in self._index:
            return [self._index[path]]
        prefix = path + "["
        found = [(s, i) for s, i in self._index.items() if s.startswith(prefix) and s.endswith("]")]
        if not found:
            near = ", ".join(sorted({s.split("[")[0] for s in self._states}))
            raise KeyError(f"no error state {path!r} in this result; states are: {near}")
        found.sort(key=lambda si: int(si[0][len(prefix):-1]))
        return [i for _, i in found]

    def sigma(self, path: str, frame: str | None = None) -> np.ndarray:
        """1-sigma of an error state path, (T, k), as stored (inertial), or in
        ``frame`` (``ric(p)``, ``enu(b)``...: ``lincov.results.frames``).

        Rounding-negative variances read as 0."""
        if frame is not None:
            from lincov.results.frames import sigma_in_frame

            return sigma_in_frame(self, path, frame)
        idx = self.indices(path)
        return np.sqrt(np.maximum(self.variance[:, idx], 0.0))

    def covariance(self, at: float) -> np.ndarray:
        """The full (n, n) covariance at a stored covariance time, or at one of
        the requested times (which maps to its nearest step boundary)."""
        at = float(at)
        stored = self._ds["cov_time"].values
        tol = TIME_TOL * max(1.0, abs(at))
        hit = np.flatnonzero(np.abs(stored - at) <= tol)
        if hit.size == 0 and stored.size:
            requested = self._ds["cov_requested"].values
            if np.any(np.abs(requested - at) <= tol):
                hit = np.array([int(np.argmin(np.abs(stored - at)))])
        if hit.size == 0:
            avail = ", ".join(f"{t:g} s" for t in stored) or "none (add times to output: covariance)"
            raise KeyError(f"no covariance stored at t = {at:g} s; available: {avail}")
        return self._ds["covariance"].values[int(hit[0])]

    def covariance_block(self, rows: str, cols: str | None = None, at: float | None = None,
                         row_frame: str | None = None, col_frame: str | None = None) -> np.ndarray:
        """Sub-matrix E[rows, cols] at a covariance time, rows and columns each in
        its own frame (``lincov.results.frames.covariance_block``)."""
        from lincov.results.frames import covariance_block

        return covariance_block(self, rows, cols, at, row_frame, col_frame)

    def nominal(self, path: str) -> np.ndarray:
        """(T, 3) nominal inertial position, velocity or acceleration of a
        platform or body: ``atlantis.r``, ``atlantis.v``, ``atlantis.a``."""
        obj, _, q = path.rpartition(".")
        if q not in ("r", "v", "a") or not obj:
            raise KeyError(f"nominal({path!r}): expected <object>.r, <object>.v or <object>.a")
        if obj not in self._objects:
            raise KeyError(f"nominal({path!r}): no object {obj!r}; objects are: {', '.join(self._objects)}")
        return self._ds[f"nominal_{q}"].values[:, self._objects.index(obj), :]

    @property
    def measurements(self) -> MeasurementLog:
        """The measurement log, built once per set of the dataset's meas_* variables
        (every plot of a run asks for it; a replaced variable builds it again)."""
        ds = self._ds
        names = ("meas_time", "meas_sensor", "meas_target", "meas_residual_sigma", "meas_taken")
        key = tuple(ds.variables[k] for k in names)  # the objects themselves, compared by identity
        cached = getattr(self, "_log", None)
        if cached is not None and all(a is b for a, b in zip(cached[0], key)):
            return cached[1]
        log = MeasurementLog(
            time=ds["meas_time"].values,
            sensor=np.asarray([str(s) for s in ds["meas_sensor"].values], dtype=object),
            target=np.asarray([str(s) for s in ds["meas_target"].values], dtype=object),
            residual_sigma=ds["meas_residual_sigma"].values,
            taken=ds["meas_taken"].values.astype(bool),
        )
        self._log = (key, log)
        return log

    @property
    def attrs(self) -> dict:
        return dict(self._ds.attrs)

    @property
    def complete(self) -> bool:
        """False when the run stopped early (e.g. on a non-PSD covariance): the
        results then end at the last good output time; ``incomplete_reason``
        says why."""
        return int(self._ds.attrs.get("complete", 1)) == 1

    def mark_incomplete(self, reason: str) -> None:
        """Flag the Result as stopped early: global attributes ``complete = 0``
        and ``incomplete_reason``."""
        self._ds.attrs["complete"] = 0
        self._ds.attrs["incomplete_reason"] = str(reason)

    def __repr__(self) -> str:
        a = self._ds.attrs
        return (
            f"<Result {a.get('mission', '')!r} backend={a.get('backend', '')}: "
            f"{self.time.shape[0]} times, {len(self._states)} states, {self._ds.sizes['meas']} measurements>"
        )

    # ---------------------------------------------------------------- writing
    def to_netcdf(self, path) -> Path:
        """Write the dataset to ``path`` (:func:`write_netcdf`)."""
        return write_netcdf(self._ds, path)


def write_netcdf(ds: xr.Dataset, path) -> Path:
    """Write ``ds`` to ``path`` (NetCDF4/HDF5 via h5netcdf): first to a temporary file in
    the same directory, then renamed over ``path`` (``os.replace``), so a failed or killed
    write never leaves a partial file.  (Results, error budgets, Monte Carlo studies.)

    * Text variables are NetCDF character arrays (UTF-8, the CF convention xarray decodes
      back to the same strings), not HDF5 variable-length strings: B1's measurement log of
      547,200 records made a 58 MB file that took 0.57 s to write and 0.57 s to read; as
      characters, 18 MB, 0.34 s and 0.21 s.  Files written either way read the same.
    * The file's lock is a plain one: ``Dataset.to_netcdf`` asks Dask which scheduler is
      running to choose one, which imports Dask distributed (0.13 s of every ``lincov run``)
      when nothing here computes with Dask."""
    import threading

    from xarray.backends import H5NetCDFStore

    path = Path(path)
    encoding = {name: {"dtype": "S1"} for name, v in ds.variables.items()
                if name not in ds.dims and v.size
                and (v.dtype.kind == "U" or (v.dtype.kind == "O" and isinstance(v.values.flat[0], str)))}
    with atomic_path(path) as tmp:
        store = H5NetCDFStore.open(str(tmp), mode="w", lock=threading.Lock())
        try:
            ds.dump_to_store(store, encoding=encoding)
        finally:
            store.close()
    return path


def open_netcdf(path) -> Result:
    """Read a NetCDF results file written by :meth:`Result.to_netcdf`."""
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        ds = ds.load()
    return Result(ds)
