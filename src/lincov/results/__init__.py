"""Results of a run: the :class:`Result` dataset (xarray, NetCDF) and its readers.

``open_results(path)`` reads a NetCDF file written by :meth:`Result.to_netcdf`,
or a generated program's binary results file (``lincov.results.binary``).
"""
from __future__ import annotations

import re

from lincov.results.dataset import HDF5_MAGIC, MeasurementLog, Result, open_netcdf


def open_results(path) -> Result:
    """Open a results file: NetCDF (HDF5 signature) or a generated program's binary file.
    Any other file is a ValueError saying which files are expected (a mission
    file: run it first)."""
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
