"""Where a mission may reach on disk (docs/SECURITY.md).

A mission file reads other files (``include:`` entries, trajectory files) and
names files that ``lincov run`` writes (outputs' ``file:``).  Reading is
confined to the *roots*: the directory tree of the mission file, the built-in
library, and any directory the user allows explicitly (``lincov
--allow-root DIR ...``, ``lincov.load(path, allow_roots=[DIR])``).  A path is
judged after resolving ``..`` and symbolic links, so a link inside the
mission's tree that points outside it is outside.  Writing is confined to the
output directory: an output ``file:`` is a relative path without ``..``.
"""
from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path, PurePosixPath, PureWindowsPath


def library_root() -> Path:
    """The built-in library (``lib:`` entries): ``src/lincov/library``."""
    return Path(str(resources.files("lincov") / "library"))


def _resolved(path: Path) -> Path | None:
    try:
        return Path(path).resolve()
    except (OSError, ValueError, RuntimeError):
        return None


@dataclass(frozen=True)
class Places:
    """The directories a mission's file references may resolve into."""

    mission_dir: Path
    allowed: tuple[Path, ...] = ()

    @classmethod
    def of(cls, mission_path: str | Path, allow_roots=()) -> "Places":
        mission_dir = _resolved(Path(mission_path).absolute().parent) or Path(mission_path).absolute().parent
        allowed = tuple(p for p in (_resolved(Path(a)) for a in allow_roots) if p is not None)
        return cls(mission_dir, allowed)

    @property
    def roots(self) -> tuple[Path, ...]:
        return (self.mission_dir, _resolved(library_root()) or library_root(), *self.allowed)

    def admits(self, path: Path) -> bool:
        """True when ``path`` resolves inside one of the roots."""
        real = _resolved(path)
        return real is not None and any(real == r or real.is_relative_to(r) for r in self.roots)

    def in_library(self, path: Path) -> bool:
        real, lib = _resolved(path), _resolved(library_root())
        return real is not None and lib is not None and real.is_relative_to(lib)

    def hint(self) -> str:
        return (f"a mission reads files only inside its own directory ({self.mission_dir}) and the built-in "
                "library; to allow another directory, run lincov --allow-root DIR (Python: "
                "lincov.load(path, allow_roots=[DIR])); see docs/SECURITY.md")


def output_file_problem(text: str) -> str | None:
    """Why ``text`` cannot name a file inside the output directory, or None.

    An output file is a relative path whose parts are plain names: no absolute
    path (POSIX or Windows), no ``..``, no empty name, no control character."""
    if not text.strip():
        return "is empty"
    if any(ord(ch) < 32 or ord(ch) == 127 for ch in text):
        return "holds a control character"
    if PurePosixPath(text).is_absolute() or PureWindowsPath(text).is_absolute() or PureWindowsPath(text).drive:
        return "is an absolute path"
    parts = PureWindowsPath(text).parts  # splits at / and at \
    if any(p == ".." for p in parts):
        return "leaves the output directory (..)"
    if text.endswith(("/", "\\")):
        return "names a directory"
    return None
