"""Reading vehicle and rover trajectory files (thesis 4.4.2; LANGUAGE.md sec. 6).

A trajectory file is text: one row per time, numbers separated by commas or
by whitespace, ``#`` starting a comment (whole line or end of line), and an
optional first line of column names.  Its columns are the mission's
``columns`` (a subset of ``t x y z vx vy vz ax ay az`` with ``t x y z``
required) in that order; with a header line, the header says which column is
which and may hold extra, ignored columns.  Units are SI (s, m, m/s, m/s^2).

Missing velocity columns are differentiated from position, and missing
acceleration from velocity, with ``numpy.gradient(..., edge_order=2)``
(docs/SEMANTICS.md, Tabulated), so every backend gets a complete table.

Problems with the file raise :class:`TrajectoryFileError` carrying the 1-based
line number in the file (and column when known), which the spec/model layer
turns into a ``FILE:LINE:COL: error:`` diagnostic.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: every column a trajectory file may hold, in canonical order
COLUMNS = ("t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az")
_VECTORS = {"r": ("x", "y", "z"), "v": ("vx", "vy", "vz"), "a": ("ax", "ay", "az")}
#: a step larger than this many median spacings is a gap
GAP_FACTOR = 10.0
#: fewest rows: cubic Hermite needs two, edge_order=2 differentiation three; we ask four
MIN_ROWS = 4


class TrajectoryFileError(ValueError):
    """A trajectory file that cannot be used (or bad ``columns``/``frame`` arguments).

    ``message`` says what is wrong (without location); ``row`` is the 1-based
    line number in the file, or None for a problem with the whole file
    (unreadable, too few rows); ``column`` the 1-based character column of the
    offending field when known.  ``str(err)`` is ``"row N: message"``.
    """

    def __init__(self, message: str, row: int | None = None, column: int | None = None):
        self.message = message
        self.row = row
        self.column = column
        super().__init__(f"row {row}: {message}" if row is not None else message)


@dataclass(frozen=True, eq=False)
class TableData:
    """A complete trajectory table: ``t`` (N,) s, strictly increasing; ``r``
    (N, 3) m, ``v`` (N, 3) m/s, ``a`` (N, 3) m/s^2, in ``frame``
    (``inertial`` or ``body_fixed``); ``differentiated`` names the vectors
    (``"v"``, ``"a"``) that were not in the file; ``source`` the path."""

    t: np.ndarray
    r: np.ndarray
    v: np.ndarray
    a: np.ndarray
    frame: str = "inertial"
    differentiated: tuple[str, ...] = ()
    source: str = ""
    #: the 1-based line in the file of each row (diagnostics point at it)
    lines: tuple[int, ...] = ()


def _check_columns(columns) -> tuple[str, ...]:
    cols = tuple(str(c) for c in columns)
    unknown = [c for c in cols if c not in COLUMNS]
    if unknown:
        raise TrajectoryFileError(f"unknown trajectory column {unknown[0]!r} (known: {' '.join(COLUMNS)})")
    if len(set(cols)) != len(cols):
        raise TrajectoryFileError(f"repeated trajectory column in {list(cols)}")
    for required in ("t", "x", "y", "z"):
        if required not in cols:
            raise TrajectoryFileError(f"trajectory columns must include t, x, y and z (got {list(cols)})")
    for name, comps in _VECTORS.items():
        present = [c for c in comps if c in cols]
        if present and len(present) != 3:
            raise TrajectoryFileError(f"trajectory columns give part of {name}: {present}; give all of {list(comps)} or none")
    return cols


def _fields(line: str) -> list[tuple[str, int]]:
    """Split a (comment-free) line into (token, 1-based column) pairs."""
    out: list[tuple[str, int]] = []
    if "," in line:
        pos = 0
        for piece in line.split(","):
            stripped = piece.strip()
            lead = len(piece) - len(piece.lstrip())
            out.append((stripped, pos + lead + 1))
            pos += len(piece) + 1
        return out
    pos = 0
    n = len(line)
    while pos < n:
        while pos < n and line[pos].isspace():
            pos += 1
        if pos >= n:
            break
        start = pos
        while pos < n and not line[pos].isspace():
            pos += 1
        out.append((line[start:pos], start + 1))
    return out


def _is_number(tok: str) -> bool:
    try:
        float(tok)
    except ValueError:
        return False
    return "_" not in tok


def _median(x: np.ndarray) -> float:
    """``numpy.median`` of finite values, as numpy computes it (the middle one, or the
    mean of the middle two), without the NaN check for which numpy imports its masked
    arrays (issue 12: a tenth of `import numpy`)."""
    s = np.sort(x)
    k = len(s) // 2
    return float(s[k]) if len(s) % 2 else float((s[k - 1] + s[k]) / 2)


def _numbers(line: str, count: int) -> list[float] | None:
    """The ``count`` finite numbers of a (comment-free) data line, read as
    :func:`_fields` and :func:`_is_number` read them; None when the line is
    anything else, and is then read field by field for its diagnostic."""
    pieces = line.split(",") if "," in line else line.split()
    if len(pieces) != count or "_" in line:
        return None
    try:
        values = [float(p) for p in pieces]  # float() ignores the spaces _fields strips
    except ValueError:
        return None
    return values if all(map(math.isfinite, values)) else None


def read_trajectory(path, columns, frame: str = "inertial") -> TableData:
    """Read a trajectory file into a complete :class:`TableData`.

    ``path`` the file; ``columns`` the column names in file order (ignored in
    favour of the header line when the file has one, except that every name
    in ``columns`` must then appear in it); ``frame`` ``"inertial"`` or
    ``"body_fixed"`` (carried through; rows of a body-fixed file are in the
    body's rotating frame and are differentiated there).

    Raises :class:`TrajectoryFileError` for an unreadable file, a row with the
    wrong number of fields or a field that is not a finite number, times that
    do not increase, a gap longer than 10 median spacings, or fewer than 4
    rows; also (with ``row`` None) for bad ``columns`` or ``frame`` arguments,
    which the mission validator normally rejects first.
    """
    cols = _check_columns(columns)
    if frame not in ("inertial", "body_fixed"):
        raise TrajectoryFileError(f"trajectory frame must be inertial or body_fixed (got {frame!r})")
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except UnicodeDecodeError:
        raise TrajectoryFileError(f"cannot read trajectory file {str(path)!r}: not a UTF-8 text file") from None
    except OSError as exc:
        raise TrajectoryFileError(f"cannot read trajectory file {str(path)!r}: {exc.strerror or exc}") from None

    file_cols = cols  # names of the fields of every data row, in order
    data_rows: list[list[float]] = []
    row_lines: list[int] = []
    header_seen = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0]
        if not line.strip():
            continue
        if data_rows:  # past the header (if any): a row of numbers is read at once
            quick = _numbers(line, len(file_cols))
            if quick is not None:
                data_rows.append(quick)
                row_lines.append(lineno)
                continue
        fields = _fields(line)
        if not header_seen and not data_rows and not any(_is_number(tok) for tok, _ in fields):
            header_seen = True
            names = [tok.lower() for tok, _ in fields]
            for (tok, col), name in zip(fields, names):
                if name not in COLUMNS:
                    raise TrajectoryFileError(
                        f"unknown column {tok!r} in the header (known: {' '.join(COLUMNS)})", lineno, col
                    )
            if len(set(names)) != len(names):
                raise TrajectoryFileError(f"repeated column name in the header {' '.join(names)}", lineno)
            missing = [c for c in cols if c not in names]
            if missing:
                raise TrajectoryFileError(
                    f"the header has no column {missing[0]} (the mission asks for {' '.join(cols)})", lineno
                )
            file_cols = tuple(names)
            continue
        if len(fields) != len(file_cols):
            raise TrajectoryFileError(
                f"expected {len(file_cols)} numbers ({' '.join(file_cols)}), found {len(fields)}", lineno
            )
        values = []
        for (tok, col), name in zip(fields, file_cols):
            if not _is_number(tok):
                raise TrajectoryFileError(f"{tok!r} in column {name} is not a number", lineno, col)
            x = float(tok)
            if not math.isfinite(x):
                raise TrajectoryFileError(f"{name} = {tok} is not a finite number", lineno, col)
            values.append(x)
        data_rows.append(values)
        row_lines.append(lineno)

    table = np.array(data_rows, dtype=float).reshape(len(data_rows), len(file_cols))
    index = {name: k for k, name in enumerate(file_cols)}
    t = table[:, index["t"]].copy()

    # times strictly increasing
    later = t[1:] > t[:-1]
    if not later.all():
        k = int(np.flatnonzero(~later)[0]) + 1  # the first row whose time is not after the previous one's
        raise TrajectoryFileError(
            f"time {float(t[k])!r} s is not after the previous row's {float(t[k - 1])!r} s", row_lines[k]
        )
    if len(t) < MIN_ROWS:
        raise TrajectoryFileError(
            f"trajectory file {str(path)!r} has {len(t)} data rows; at least {MIN_ROWS} are needed"
        )
    steps = np.diff(t)
    spacing = _median(steps)
    gaps = np.flatnonzero(steps > GAP_FACTOR * spacing)
    if gaps.size:
        k = int(gaps[0]) + 1
        raise TrajectoryFileError(f"gap of {steps[k - 1]:g} s after {spacing:g} s spacing", row_lines[k])

    def vector(name):
        return table[:, [index[c] for c in _VECTORS[name]]].copy()

    r = vector("r")
    differentiated = []
    if "vx" in cols:
        v = vector("v")
    else:
        # SEMANTICS.md: missing v = numpy.gradient(r, t, edge_order=2)
        v = np.gradient(r, t, axis=0, edge_order=2)
        differentiated.append("v")
    if "ax" in cols:
        a = vector("a")
    else:
        # SEMANTICS.md: missing a likewise from v
        a = np.gradient(v, t, axis=0, edge_order=2)
        differentiated.append("a")
    return TableData(t=t, r=r, v=v, a=a, frame=frame, differentiated=tuple(differentiated), source=str(path),
                     lines=tuple(row_lines))


#: a given velocity (acceleration) may differ from the finite differences of the
#: positions (velocities) by this fraction of the trajectory's scale (consistency_error)
CONSISTENCY_RTOL = 1e-2


def consistency_error(t: np.ndarray, x: np.ndarray, dx: np.ndarray, rtol: float = CONSISTENCY_RTOL):
    """Where a given derivative ``dx`` (N, 3) of ``x`` (N, 3) over times ``t`` (N,)
    disagrees with the finite differences of ``x``: the first row k where dx_k is
    farther than rtol * scale from all of the central difference
    (``numpy.gradient(x, t, edge_order=2)``, second order) and the backward and
    forward differences (x_k - x_k-1) / dt, (x_k+1 - x_k) / dt, with
    scale = max(max_k |dx_k|, max_k |D x_k|); or None.  Returns
    (k, D x_k, |dx_k - D x_k|, rtol * scale), D the central difference.

    The one-sided differences let a derivative jump at a row (an engine burn
    starting: the acceleration steps), where the central difference straddles
    the jump.  The tolerance is meant for mistakes (a velocity in km/s, the
    wrong sign, columns out of order, another trajectory's velocities), not for
    the truncation error of a coarse table, which for any sensibly sampled
    trajectory is far below 1% of its speed."""
    fd = np.gradient(x, t, axis=0, edge_order=2)
    steps = np.diff(x, axis=0) / np.diff(t)[:, None]
    backward = np.vstack([fd[:1], steps])
    forward = np.vstack([steps, fd[-1:]])
    diff = np.linalg.norm(dx - fd, axis=1)
    off = np.minimum(diff, np.minimum(np.linalg.norm(dx - backward, axis=1), np.linalg.norm(dx - forward, axis=1)))
    scale = max(float(np.max(np.linalg.norm(dx, axis=1))), float(np.max(np.linalg.norm(fd, axis=1))))
    tol = rtol * scale
    bad = np.flatnonzero(off > tol)
    if not bad.size:
        return None
    k = int(bad[0])
    return k, fd[k], float(diff[k]), tol
