"""Read the binary results file a generated program writes (``lincov.codegen``).

Format (all little-endian; ``str`` is a u32 byte count then UTF-8 bytes):

header
    ``LINCOVR1`` (8 bytes), u32 format version (1), str mission, str
    spec_sha256, str backend, u32 n, n x (str name, str units, u8 consider),
    u32 groups, groups x (str path, u32 start, u32 stop), u32 platforms,
    platforms x str, u32 bodies, bodies x str, u32 measurements,
    measurements x (str name, str sensor, str target), f64 start, f64 end,
    u32 requested covariance times, that many f64, u32 kept pairs, pairs x
    (u32 i, u32 j), str mission facts (JSON, lincov.results.facts.MissionFacts).
records, each introduced by one tag byte, the tags in any order (the records of
one tag in time order; a C program writes its measurement records in blocks)
    ``O`` output: f64 t, n x f64 variance, per platform r, v, a (9 x f64),
    one f64 per kept pair E[i, j];
    ``M`` measurement log: f64 t, u32 measurement, u8 taken, f64 residual sigma;
    ``C`` covariance: f64 t, u64 step, n x n f64 (row major);
    ``F`` failure (at most one, just before ``E``): f64 t, u32 state - the
    covariance failed the PSD check at the output time t, the state named
    most involved; the records before it are the run up to the last good
    output time, and the Result is marked incomplete (``complete = 0``,
    ``incomplete_reason``);
    ``E`` end: u64 outputs, u64 measurement records, u64 covariances.

A file without its ``E`` record (a killed run) is rejected.  Bodies sit at
the inertial origin at rest (single-body missions), so their nominal states
are zero.
"""
from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from lincov.results.dataset import Result, StringCodes
from lincov.results.facts import CONTEXT_ATTR
from lincov.results.pairs import attach_pairs

MAGIC = b"LINCOVR1"
VERSION = 1


class BinaryFormatError(ValueError):
    """A file that is not a complete lincov binary results file."""


class _Reader:
    def __init__(self, data: bytes, path: str):
        self.d = memoryview(data)
        self.pos = 0
        self.path = path

    def take(self, n: int) -> memoryview:
        if self.pos + n > len(self.d):
            raise BinaryFormatError(
                f"{self.path}: truncated results file (wanted {n} bytes at offset {self.pos}, "
                f"file has {len(self.d)}); was the run interrupted?"
            )
        out = self.d[self.pos:self.pos + n]
        self.pos += n
        return out

    def u8(self) -> int:
        return self.take(1)[0]

    def u32(self) -> int:
        return struct.unpack("<I", self.take(4))[0]

    def u64(self) -> int:
        return struct.unpack("<Q", self.take(8))[0]

    def f64(self) -> float:
        return struct.unpack("<d", self.take(8))[0]

    def f64s(self, k: int) -> np.ndarray:
        return np.frombuffer(self.take(8 * k), dtype="<f8").astype(float)

    def str(self) -> str:
        return bytes(self.take(self.u32())).decode("utf-8")


def read_binary(path) -> Result:
    """The Result stored in a generated program's results file."""
    path = str(path)
    data = Path(path).read_bytes()
    if data[:8] != MAGIC:
        raise BinaryFormatError(f"{path}: not a lincov binary results file (magic {data[:8]!r}, expected {MAGIC!r})")
    rd = _Reader(data, path)
    rd.take(8)
    version = rd.u32()
    if version != VERSION:
        raise BinaryFormatError(f"{path}: results format version {version}; this lincov reads version {VERSION}")
    mission, sha, backend = rd.str(), rd.str(), rd.str()
    n = rd.u32()
    states, units, consider = [], [], []
    for _ in range(n):
        states.append(rd.str())
        units.append(rd.str())
        consider.append(bool(rd.u8()))
    for _ in range(rd.u32()):  # groups: path, start, stop (the layout; not needed by Result)
        rd.str(), rd.u32(), rd.u32()
    platforms = [rd.str() for _ in range(rd.u32())]
    bodies = [rd.str() for _ in range(rd.u32())]
    # a moving body (several-body missions) has a trajectory: it is listed once, with the platforms
    bodies = [b for b in bodies if b not in platforms]
    meas = [(rd.str(), rd.str(), rd.str()) for _ in range(rd.u32())]
    rd.f64(), rd.f64()  # start, end
    cov_requested = [rd.f64() for _ in range(rd.u32())]
    npair = rd.u32()
    pairs = [(rd.u32(), rd.u32()) for _ in range(npair)]
    context = rd.str()
    P = len(platforms)

    # records have a fixed size per tag: walk runs of one tag (a strided look at the
    # tag bytes, no Python step per record), then view each run in place as structured records
    fields_o = [("tag", "u1"), ("t", "<f8"), ("var", "<f8", (n,))]
    if P:
        fields_o.append(("nom", "<f8", (9 * P,)))
    if npair:
        fields_o.append(("pair", "<f8", (npair,)))
    dtypes = {
        ord("O"): np.dtype(fields_o),
        ord("M"): np.dtype([("tag", "u1"), ("t", "<f8"), ("i", "<u4"), ("taken", "u1"), ("rs", "<f8")]),
        ord("C"): np.dtype([("tag", "u1"), ("t", "<f8"), ("step", "<u8"), ("cov", "<f8", (n, n))]),
    }
    runs: dict[int, list[tuple[int, int]]] = {tag: [] for tag in dtypes}  # (offset, records) of each run
    last: dict[int, int] = {tag: 0 for tag in dtypes}  # the length of the tag's previous run: the first guess
    buf = np.frombuffer(data, dtype=np.uint8)
    pos = rd.pos
    end = len(data)
    counts = None
    failure = None
    while pos < end:
        tag = data[pos]
        dt = dtypes.get(tag)
        if dt is None:
            if tag == ord("F") and failure is None:
                rd.pos = pos + 1
                failure = (rd.f64(), rd.u32())
                pos = rd.pos
                continue
            if tag == ord("E"):
                rd.pos = pos + 1
                counts = (rd.u64(), rd.u64(), rd.u64())
                break
            raise BinaryFormatError(f"{path}: unknown record tag {tag!r} at offset {pos}")
        size = dt.itemsize
        limit = (end - pos) // size  # whole records that fit in what is left
        # records in this run: a strided look at the tag bytes, first as long as the previous
        # run of this tag and one more (runs repeat: one look), then in doubling chunks
        k, chunk = 0, max(last[tag] + 1, 64)
        while k < limit:
            look = buf[pos + k * size: pos + min(limit, k + chunk) * size: size] != tag
            first = int(look.argmax())  # the first record of another tag, if look has one
            if look[first]:
                k += first
                break
            k += look.size
            chunk *= 2
        if k == 0:  # a record cut short by the end of the file
            raise BinaryFormatError(f"{path}: truncated results file (no end record); was the run interrupted?")
        runs[tag].append((pos, k))
        last[tag] = k
        pos += k * size
    if counts is None or pos > end:
        raise BinaryFormatError(f"{path}: truncated results file (no end record); was the run interrupted?")

    def gather(tag: int) -> np.ndarray:
        """The records of one tag as one structured array: the bytes of its runs joined, viewed once."""
        dt, parts = dtypes[tag], runs[tag]
        if not parts:
            return np.zeros(0, dtype=dt)
        if len(parts) == 1:
            return np.frombuffer(data, dtype=dt, count=parts[0][1], offset=parts[0][0])
        view = memoryview(data)
        joined = b"".join(view[o:o + k * dt.itemsize] for o, k in parts)
        return np.frombuffer(joined, dtype=dt)

    rec_o, rec_m, rec_c = gather(ord("O")), gather(ord("M")), gather(ord("C"))
    times = rec_o["t"].astype(float)
    if counts != (len(rec_o), len(rec_m), len(rec_c)):
        raise BinaryFormatError(f"{path}: record counts {counts} do not match the records read")
    variances = rec_o["var"].astype(float).reshape(len(rec_o), n)
    noms = rec_o["nom"].astype(float).reshape(len(rec_o), 9 * P) if P else np.zeros((len(rec_o), 0))
    m_t, m_i = rec_m["t"].astype(float), rec_m["i"].astype(np.int64)
    m_taken, m_rs = rec_m["taken"].astype(bool), rec_m["rs"].astype(float)
    c_t, covs = rec_c["t"].astype(float), rec_c["cov"].astype(float).reshape(len(rec_c), n, n)
    T = len(times)
    nom = np.zeros((T, P + len(bodies), 9))
    if P:
        nom[:, :P, :] = noms.reshape(T, P, 9)
    if m_i.size and int(m_i.max()) >= len(meas):
        raise BinaryFormatError(f"{path}: measurement index {int(m_i.max())} outside the {len(meas)} measurements")
    names_sensor = tuple(x[1] for x in meas)
    names_target = tuple(x[2] for x in meas)
    result = Result.from_arrays(
        time=times,
        states=states,
        units=units,
        consider=np.asarray(consider, dtype=bool),
        variance=variances,
        cov_time=c_t,
        covariance=covs,
        cov_requested=np.asarray(cov_requested, dtype=float),
        meas_time=m_t,
        meas_sensor=StringCodes(names_sensor, m_i),
        meas_target=StringCodes(names_target, m_i),
        meas_residual_sigma=m_rs,
        meas_taken=m_taken,
        objects=platforms + bodies,
        nominal_r=nom[:, :, 0:3],
        nominal_v=nom[:, :, 3:6],
        nominal_a=nom[:, :, 6:9],
        mission=mission,
        backend=backend,
        spec_sha256=sha,
    )
    # the covariance pairs and mission facts the output forms need (as the engine keeps them)
    I = np.asarray([i for i, _ in pairs], dtype=int)
    J = np.asarray([j for _, j in pairs], dtype=int)
    values = rec_o["pair"].astype(float).reshape(T, npair) if npair else np.zeros((T, 0))
    attach_pairs(result, I, J, values)
    if context:
        result.dataset.attrs[CONTEXT_ATTR] = context
    if failure is not None:
        t_fail, state = failure
        name = states[state] if state < n else f"state {state}"
        result.mark_incomplete(f"covariance not positive semi-definite at t = {t_fail:.9g} s (state {name}); "
                               "results end at the last good output time")
    return result


#: ``lincov.results.open_results`` dispatches here on the LINCOVR1 magic
read = read_binary
