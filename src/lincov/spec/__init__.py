"""The front of the pipeline: mission files in, a validated :class:`Mission` out.

``load`` is imported when first used: the diagnostics alone (what ``lincov
--help`` and the CLI's start need) bring neither pint nor SymPy."""
from lincov.spec.diagnostics import Diagnostic, SpecError

__all__ = ["load", "SpecError", "Diagnostic"]


def __getattr__(name: str):
    if name == "load":
        from lincov.spec.load import load

        return load
    raise AttributeError(f"module 'lincov.spec' has no attribute {name!r}")
