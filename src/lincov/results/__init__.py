"""Results of a run: the :class:`Result` dataset (xarray, NetCDF) and its readers.

``open_results(path)`` reads a NetCDF file written by :meth:`Result.to_netcdf`,
or a generated program's binary results file (``lincov.results.binary``).
The dataset module (xarray, pandas) is imported when first used, so the
frame and file helpers of this package stay cheap for ``lincov check``.
"""
from __future__ import annotations

_DATASET = ("Result", "MeasurementLog", "open_netcdf", "HDF5_MAGIC")


def __getattr__(name: str):
    if name in _DATASET:
        from lincov.results import dataset

        return getattr(dataset, name)
    raise AttributeError(f"module 'lincov.results' has no attribute {name!r}")


def open_results(path):
    """Open a results file: NetCDF (HDF5 signature) or a generated program's binary file."""
    from lincov.results.dataset import HDF5_MAGIC, open_netcdf

    with open(path, "rb") as f:
        magic = f.read(len(HDF5_MAGIC))
    if magic == HDF5_MAGIC:
        return open_netcdf(path)
    from lincov.results import binary  # the generated programs' format (codegen)

    return binary.read(path)


__all__ = ["Result", "MeasurementLog", "open_results", "open_netcdf"]
