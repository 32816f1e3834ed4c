"""The studio: lincov's local web application (ARCHITECTURE.md, ``studio/``).

``lincov studio [MISSION.yaml]`` serves, on 127.0.0.1 only, a page that edits
one mission file (forms generated from the JSON Schema of ``lincov schema``,
a YAML pane, the sensor palette), checks it as it is typed with the same
loader as ``lincov check``, writes it back with comments and key order kept
(ruamel round-trip), runs it on the numpy or C backend with streamed
progress, and shows the results. The only package that serves.
"""
from __future__ import annotations

__all__ = ["create_app"]


def create_app(mission, allow_roots=()):
    """The ASGI application editing ``mission`` (a path to a mission file)."""
    from lincov.studio.app import create_app as _create

    return _create(mission, allow_roots=allow_roots)
