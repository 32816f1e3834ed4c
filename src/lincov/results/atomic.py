"""Writing output files so that a killed run never leaves a half-written one
(docs/SECURITY.md, ARCHITECTURE.md "Rules that hold everywhere").

* :func:`atomic_path` - a temporary name in the same directory, renamed over
  the target only when the writer finished; the temporary is removed on
  failure; the file gets the permissions of any other file the user creates
  (``0666 & ~umask``), not ``mkstemp``'s 0600.
* :func:`clean_stale` - removes the temporaries and scratch directories that
  a killed lincov left behind (their names carry the writer's process id, so
  a temporary of a lincov that is still running is left alone).
* :class:`RunManifest` - ``MANIFEST.json`` of an output directory: written
  ``complete: false`` before a run writes anything, and rewritten with the
  list of files and ``complete: true`` only at the end, so a directory whose
  manifest is missing or says false is known to be incomplete.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

#: ``.NAME.lincov-PID-RANDOM.tmp``: the temporaries of :func:`atomic_path`
_TMP = re.compile(r"^\..+\.lincov-(?P<pid>\d+)-[a-z0-9_]+\.tmp$")
#: ``lincov-run-PID-RANDOM``: the scratch directories of a run (codegen.build)
_SCRATCH = re.compile(r"^lincov-(run|report|build)-(?P<pid>\d+)-[a-z0-9_]+$")
MANIFEST = "MANIFEST.json"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def file_mode() -> int:
    """The mode of a new ordinary file: 0666 less the process's umask."""
    return 0o666 & ~_umask()


@contextmanager
def atomic_path(path) -> Iterator[Path]:
    """A temporary path to write instead of ``path``; renamed over ``path``
    when the ``with`` block ends normally, removed when it raises."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    directory.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.lincov-{os.getpid()}-", suffix=".tmp", dir=directory)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.chmod(tmp, file_mode())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


class OutsidePath(ValueError):
    """A file name that would leave the directory it is meant to stay in."""


def inside(directory, name) -> Path:
    """``directory / name``, refusing a name that resolves outside ``directory``
    (an absolute path, ``..``, a symbolic link leading out): the last guard
    behind the spec's own check of output ``file:`` values (docs/SECURITY.md)."""
    base = Path(directory).resolve()
    path = base / name
    real = path.resolve()
    if real != base and not real.is_relative_to(base):
        raise OutsidePath(f"the output file {str(name)!r} would be written outside {base}")
    return path


def write_text(path, text: str) -> Path:
    """``path.write_text(text)`` atomically (UTF-8)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def scratch_dir(kind: str = "run") -> tempfile.TemporaryDirectory:
    """A scratch directory ``lincov-KIND-PID-*`` in the system temporary
    directory, removed at the end of its ``with`` block (and by a later
    :func:`clean_stale` when the process was killed)."""
    clean_stale(Path(tempfile.gettempdir()))
    return tempfile.TemporaryDirectory(prefix=f"lincov-{kind}-{os.getpid()}-")


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def clean_stale(directory) -> list[Path]:
    """Remove the temporaries and scratch directories in ``directory`` whose
    lincov process is gone; returns what was removed."""
    removed = []
    try:
        entries = list(Path(directory).iterdir())
    except OSError:
        return removed
    for p in entries:
        m = _TMP.match(p.name) or _SCRATCH.match(p.name)
        if m is None or _alive(int(m.group("pid"))):
            continue
        try:
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)
            removed.append(p)
        except OSError:
            pass
    return removed


class RunManifest:
    """``MANIFEST.json`` of one run's output directory."""

    def __init__(self, out_dir, mission: str = "", backend: str = ""):
        self.path = Path(out_dir) / MANIFEST
        self.info = {"mission": mission, "backend": backend, "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}

    def begin(self) -> None:
        """Mark the directory incomplete before anything of this run is written."""
        self._write({**self.info, "complete": False, "files": []})

    def finish(self, files, complete: bool = True, reason: str = "") -> None:
        """The list of this run's files; ``complete`` only when every output was written."""
        names = sorted({str(Path(f).resolve().relative_to(self.path.parent.resolve())) for f in files})
        data = {**self.info, "complete": bool(complete), "files": names}
        if reason:
            data["reason"] = reason
        self._write(data)

    def _write(self, data: dict) -> None:
        write_text(self.path, json.dumps(data, indent=2) + "\n")

    @staticmethod
    def read(out_dir) -> dict | None:
        try:
            return json.loads((Path(out_dir) / MANIFEST).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
