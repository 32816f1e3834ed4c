"""The warm run cache: a second ``lincov run --backend c`` of an unchanged
mission skips formulation, generation and compilation (issue 12).

The key is the sha256 of everything the Problem and the program are made from:

* every YAML file the mission load read (the mission itself, each include,
  the body catalog), by the sha256 of the very text the validated Mission was
  parsed from (``Mission.meta["source_sha256"]``, recorded by
  :func:`lincov.spec.source.read_yaml`);
* every data file formulation reads (trajectory files, SPK ephemeris kernels),
  by the sha256 of its bytes;
* lincov's version and the sha256 of its own package files (every module and
  library file outside the studio: an edited checkout never reuses an entry),
  the Python, NumPy, SymPy and SciPy versions, the target language and the
  compiler flags.

An entry ``<cache>/runs/<lang>/<key>/`` holds the pickled Problem (everything
the results writer needs: state layout, groups, measurement plan, meta) with
its sha256, and the cache path of the compiled program.  A warm run is: load
and validate the mission, compute the key, unpickle the Problem, run the
program, read the results.  Nothing stale is served: any changed byte of an
input changes the key; a data file that changes while the mission is being
formulated is noticed (the key is computed again after formulation and the
entry is then not stored); an entry whose Problem fails its sha256 or cannot
be unpickled, or whose program is gone, is a miss.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import pickle
import sys
from pathlib import Path

from lincov.codegen.build import cache_dir, prune, run_and_read, touch, version

#: bumped when the layout of an entry changes
ENTRY_FORMAT = "1"
_PACKAGE: dict[str, str] = {}


def package_digest() -> str:
    """sha256 of lincov's own files (modules and library data; not the studio's
    web files), read once per process."""
    if "d" not in _PACKAGE:
        root = Path(__file__).resolve().parent.parent
        h = hashlib.sha256()
        for f in sorted(root.rglob("*")):
            rel = f.relative_to(root)
            if not f.is_file() or "__pycache__" in rel.parts or rel.parts[0] == "studio" or f.suffix == ".pyc":
                continue
            h.update(str(rel).encode() + b"\0" + f.read_bytes() + b"\0")
        _PACKAGE["d"] = h.hexdigest()
    return _PACKAGE["d"]


def data_files(mission) -> list[str]:
    """The paths of the data files formulating ``mission`` reads: every
    TrajectoryFile and Ephemeris anywhere in the Mission, in a fixed order."""
    from lincov.spec.mission import Ephemeris, TrajectoryFile

    found: set[str] = set()
    seen: set[int] = set()

    def walk(obj) -> None:
        if id(obj) in seen or isinstance(obj, (str, bytes, int, float, bool, type(None))):
            return
        seen.add(id(obj))
        if isinstance(obj, (TrajectoryFile, Ephemeris)):
            found.add(str(obj.file))
            return
        if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
            for f in dataclasses.fields(obj):
                walk(getattr(obj, f.name, None))
        elif isinstance(obj, dict):
            for v in obj.values():
                walk(v)
        elif isinstance(obj, (list, tuple, set, frozenset)):
            for v in obj:
                walk(v)

    walk(mission)
    return sorted(found)


def _file_digest(path: str) -> str:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError as exc:  # formulation will report it; the key just records that it was unreadable
        return f"unreadable:{type(exc).__name__}"
    return h.hexdigest()


def run_key(mission, lang: str, flags: tuple[str, ...]) -> str | None:
    """The cache key of running ``mission`` on ``lang`` compiled with
    ``flags``; ``None`` when the Mission does not say what it was read from
    (a Mission not made by :func:`lincov.spec.load.load`)."""
    sources = (getattr(mission, "meta", None) or {}).get("source_sha256")
    if not sources or not getattr(mission, "source", ""):
        return None
    import numpy
    import scipy
    import sympy

    parts = {
        "format": ENTRY_FORMAT,
        "lincov": version(),
        "package": package_digest(),
        "python": sys.version,
        "numpy": numpy.__version__,
        "sympy": sympy.__version__,  # the pickled Problem is SymPy trees; formulation is SymPy's work
        "scipy": scipy.__version__,
        "lang": lang,
        "flags": list(flags),
        "mission": str(mission.source),
        "sources": sorted(sources.items()),
        "data": [(p, _file_digest(p)) for p in data_files(mission)],
    }
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()


# ------------------------------------------------------------------ pickling
# SymPy's own pickles rebuild every node through its constructor, which
# evaluates and asks assumptions again: unpickling B1's Problem so takes
# longer than formulating it.  A cached Problem is pickled instead as each
# compound node's class, its already canonical args and its instance
# attributes (LatticeOp's _argset, Add's is_commutative, ...), rebuilt by
# Basic.__new__ with no evaluation: the same tree.  store() checks that the
# rebuilt Problem is the same as the formulated one (same_tree) before keeping it.
_BASIC_SLOTS = frozenset(("_mhash", "_args", "_assumptions"))


def _rebuild(cls, args, state):
    from sympy import Basic

    obj = Basic.__new__(cls, *args)
    for name, value in state:
        setattr(obj, name, frozenset(value[1]) if isinstance(value, tuple) and value[:1] == (_SET,) else value)
    return obj


#: a frozenset attribute (LatticeOp's _argset) is pickled as (_SET, its members in
#: SymPy's canonical order): the pickle does not depend on the hash order of a set
_SET = "lincov-frozenset"


def _node_state(obj) -> tuple:
    state = []
    for klass in type(obj).__mro__:
        for name in getattr(klass, "__slots__", ()):
            if name not in _BASIC_SLOTS and name != "__dict__":
                try:
                    state.append((name, getattr(obj, name)))
                except AttributeError:  # a slot never set
                    pass
    state.extend(sorted(getattr(obj, "__dict__", {}).items()))
    from sympy import ordered

    return tuple((k, (_SET, tuple(ordered(v))) if isinstance(v, frozenset) else v) for k, v in dict(state).items())


def _float(mpf, prec):
    from sympy import Float

    return Float._new(mpf, prec)


class _ProblemPickler(pickle.Pickler):
    def reducer_override(self, obj):
        sympy = sys.modules.get("sympy")
        if sympy is None or not isinstance(obj, sympy.Basic):
            return NotImplemented
        if type(obj) is sympy.Float:  # its constructor's input checks cost 0.2 ms a number
            return _float, (obj._mpf_, obj._prec)
        if isinstance(obj, (sympy.Atom, sympy.MatrixBase)):
            return NotImplemented
        if type(obj).__reduce_ex__ is not sympy.Basic.__reduce_ex__ or not obj.args:
            return NotImplemented  # a class with its own pickling keeps it
        return _rebuild, (type(obj), obj.args, _node_state(obj))


def same_tree(a, b) -> bool:
    """True when ``b`` is ``a`` rebuilt: the same types all the way down, equal
    numbers (arrays bit for bit, NaN equal to NaN), SymPy trees node by node
    (class, args, instance attributes)."""
    import numpy as np

    sympy = sys.modules.get("sympy")
    seen: set[tuple[int, int]] = set()
    stack = [(a, b)]
    while stack:
        x, y = stack.pop()
        if type(x) is not type(y):
            return False
        if (id(x), id(y)) in seen:
            continue
        seen.add((id(x), id(y)))
        if sympy is not None and isinstance(x, sympy.Basic):
            if type(x) is sympy.Float:
                if (x._mpf_, x._prec) != (y._mpf_, y._prec):
                    return False
            elif isinstance(x, sympy.Atom) or isinstance(x, sympy.MatrixBase):
                if x != y or x._hashable_content() != y._hashable_content():
                    return False
                if isinstance(x, sympy.MatrixBase):
                    stack.extend(zip(x, y))
            else:
                sx, sy = _node_state(x), _node_state(y)
                if [k for k, _ in sx] != [k for k, _ in sy] or len(x.args) != len(y.args):
                    return False
                stack.extend(zip([v for _, v in sx], [v for _, v in sy]))
                stack.extend(zip(x.args, y.args))
        elif isinstance(x, np.ndarray):
            if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes():
                return False
        elif dataclasses.is_dataclass(x) and not isinstance(x, type):
            stack.extend((getattr(x, f.name), getattr(y, f.name)) for f in dataclasses.fields(x))
        elif isinstance(x, (tuple, list)):
            if len(x) != len(y):
                return False
            stack.extend(zip(x, y))
        elif isinstance(x, dict):
            if list(x) != list(y):
                return False
            stack.extend((x[k], y[k]) for k in x)
        elif isinstance(x, float):
            if not (x == y or (x != x and y != y)):
                return False
        elif isinstance(x, (frozenset, set)):
            if x != y:
                return False
        elif x != y:
            return False
    return True


def dumps_problem(problem) -> bytes:
    """The cache's pickle of a Problem (SymPy nodes rebuilt without evaluation)."""
    import io

    buf = io.BytesIO()
    _ProblemPickler(buf, protocol=5).dump(problem)
    return buf.getvalue()


def entry_dir(lang: str, key: str) -> Path:
    return cache_dir() / "runs" / lang / key


def lookup(lang: str, key: str):
    """``(problem, program_dir)`` of the entry ``key``, or ``None`` (a miss:
    no entry, a damaged one, or its program is gone)."""
    entry = entry_dir(lang, key)
    try:
        info = json.loads((entry / "entry.json").read_text(encoding="utf-8"))
        data = (entry / "problem.pickle").read_bytes()
    except (OSError, ValueError):
        return None
    if not isinstance(info, dict) or info.get("key") != key or info.get("format") != ENTRY_FORMAT:
        return None
    if hashlib.sha256(data).hexdigest() != info.get("problem_sha256"):
        return None
    program = cache_dir() / str(info.get("program", ""))
    if not info.get("program") or not (program / "mission").is_file():
        return None
    try:
        problem = pickle.loads(data)
    except Exception:  # noqa: BLE001 - any entry that does not unpickle is a miss, never an error
        return None
    from lincov.model.problem import Problem

    if not isinstance(problem, Problem):
        return None
    touch(entry)
    touch(program)  # used: neither is pruned before entries used less recently
    return problem, program


def store(lang: str, key: str, problem, program_dir: Path) -> bool:
    """Keep ``problem`` and the compiled ``program_dir`` under ``key``; False
    when the Problem cannot be pickled or the cache cannot be written."""
    from lincov.results.atomic import atomic_path, write_text

    try:
        data = dumps_problem(problem)
        program = Path(program_dir).resolve().relative_to(cache_dir().resolve())
        if not same_tree(problem, pickle.loads(data)):  # the rebuilt Problem is not the same: never cache it
            return False
    except (pickle.PicklingError, TypeError, AttributeError, RecursionError, ValueError):
        return False
    entry = entry_dir(lang, key)
    try:
        entry.mkdir(parents=True, exist_ok=True)
        with atomic_path(entry / "problem.pickle") as tmp:
            tmp.write_bytes(data)
        # written last: an entry is complete once entry.json names its Problem's digest
        write_text(entry / "entry.json", json.dumps({
            "format": ENTRY_FORMAT, "key": key, "problem_sha256": hashlib.sha256(data).hexdigest(),
            "program": str(program), "mission": str(problem.name),
        }))
    except OSError:  # a read-only cache: every run is cold
        return False
    prune(entry.parent)
    return True


def _compile(problem, lang: str) -> Path:
    from lincov.codegen.program import compile_cached, generate_cached

    if lang == "ada":
        from lincov.codegen.ada_program import RUN_GNATFLAGS, compile_cached_ada

        return compile_cached_ada(generate_cached(problem, "ada"), RUN_GNATFLAGS)
    return compile_cached(generate_cached(problem, "c"))


def flags_of(lang: str) -> tuple[str, ...]:
    from lincov.codegen.program import RUN_CFLAGS, native_tag

    if lang == "ada":
        from lincov.codegen.ada_program import RUN_GNATFLAGS

        return (*RUN_GNATFLAGS, native_tag())

    return (*RUN_CFLAGS, native_tag())


class WarmRun:
    """A run of a loaded Mission on a generated-code backend through the warm cache.

        warm = WarmRun.prepare(mission, "c", formulate)   # hit: no formulation
        warm.problem                                       # for the results writer
        result = warm.run(progress)                        # compiles first on a miss
    ``hit`` says whether the entry was found."""

    def __init__(self, problem, lang: str, key: str | None, program: Path | None):
        self.problem = problem
        self.lang = lang
        self.key = key
        self.program = program
        self.hit = program is not None

    @classmethod
    def prepare(cls, mission, lang: str, formulate) -> "WarmRun":
        """Look the mission up; on a miss, ``formulate(mission)`` (its errors pass through)."""
        flags = flags_of(lang)
        key = run_key(mission, lang, flags)
        if key is not None:
            found = lookup(lang, key)
            if found is not None:
                return cls(found[0], lang, key, found[1])
        problem = formulate(mission)
        if key is not None and run_key(mission, lang, flags) != key:
            key = None  # a data file changed while it was being read: never store this Problem
        return cls(problem, lang, key, None)

    def run(self, progress=None):
        """Run the program (generating and compiling it first on a miss) and read its results."""
        if self.program is None:
            from lincov.codegen.program import compiler_available
            from lincov.codegen.build import BackendError

            if self.lang == "c" and not compiler_available():  # (compile_cached_ada says so for Ada)
                raise BackendError("no C compiler (cc) found on PATH; use the numpy backend", 2)
            self.program = _compile(self.problem, self.lang)
            if self.key is not None:
                store(self.lang, self.key, self.problem, self.program)
        return run_and_read(self.program, progress=progress)
