"""Results of a run: the :class:`Result` dataset (xarray, NetCDF) and its readers.

``open_results(path)`` reads a NetCDF file written by :meth:`Result.to_netcdf`,
or a generated program's binary results file (``lincov.results.binary``).
The dataset module (xarray, pandas) is imported when first used, so the
frame and file helpers of this package stay cheap for ``lincov check``.
"""
from __future__ import annotations

import re

_DATASET = ("Result", "MeasurementLog", "open_netcdf", "HDF5_MAGIC")


def __getattr__(name: str):
    if name in _DATASET:
        from lincov.results import dataset

        return getattr(dataset, name)
    raise AttributeError(f"module 'lincov.results' has no attribute {name!r}")


def open_results(path):
    """Open a results file: NetCDF (HDF5 signature) or a generated program's binary file.
    Any other file is a ValueError saying which files are expected (a mission
    file: run it first)."""
    from lincov.results.dataset import HDF5_MAGIC, open_netcdf

    with open(path, "rb") as f:
        head = f.read(4096)
    if head[:len(HDF5_MAGIC)] == HDF5_MAGIC:
        return open_netcdf(path)
    from lincov.results import binary  # the generated programs' format (codegen)

    if head[:len(binary.MAGIC)] != binary.MAGIC:
        raise ValueError(_not_results(path, head))
    return binary.read(path)


def _not_results(path, head: bytes) -> str:
    msg = (f"{path} is not a lincov results file: expected a results.nc written by `lincov run` "
           "(or Result.to_netcdf), or a results.bin written by a generated program (`lincov codegen`)")
    text = head.decode("utf-8", errors="replace")
    if str(path).lower().endswith((".yaml", ".yml")) or re.search(r"^lincov\s*:", text, re.MULTILINE):
        msg += f"; {path} looks like a mission file: run it first with `lincov run {path} -o DIR` and use DIR/results.nc"
    return msg


__all__ = ["Result", "MeasurementLog", "open_results", "open_netcdf"]
