"""The generated program's binary results reader (results/binary.py) reads
runs of records in place (numpy views, no Python step per record).  Its
numbers are checked here against an independent reference: a plain
record-by-record ``struct`` parse of the same file, written from the format
in the module docstring; every file cut short is rejected."""
from __future__ import annotations

import shutil
import struct
from pathlib import Path

import numpy as np
import pytest

import lincov
from lincov.codegen.build import run_program
from lincov.codegen.program import compile_cached, generate
from lincov.results.binary import BinaryFormatError, read_binary

MISSION = Path(__file__).parents[1] / "security" / "missions" / "base.yaml"
pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")


class _Cursor:
    """The fields of a results file in order, by struct (the sizes of lincov/results/binary.py)."""

    def __init__(self, data: bytes, pos: int = 12):
        self.data, self.pos = data, pos

    def take(self, fmt):
        vals = struct.unpack_from("<" + fmt, self.data, self.pos)
        self.pos += struct.calcsize("<" + fmt)
        return vals

    def text(self):
        (k,) = self.take("I")
        return self.take(f"{k}s")[0].decode()

    def header(self):
        """Walks the header: (n, platforms, npair)."""
        take, text = self.take, self.text
        text(), text(), text()
        (n,) = take("I")
        for _ in range(n):
            text(), text(), take("B")
        for _ in range(take("I")[0]):
            text(), take("II")
        platforms = [text() for _ in range(take("I")[0])]
        [text() for _ in range(take("I")[0])]
        for _ in range(take("I")[0]):
            text(), text(), text()
        take("dd")
        take(f"{take('I')[0]}d")
        npair = take("I")[0]
        take(f"{2 * npair}I")
        text()
        return n, platforms, npair


def _reference(data: bytes):
    """(output times, variances, log (t, index, taken, rs) rows, covariance times) by struct, record by record."""
    cur = _Cursor(data)
    take = cur.take
    n, platforms, npair = cur.header()
    P = len(platforms)
    times, var, log, ctimes = [], [], [], []
    while True:
        tag = chr(data[cur.pos])
        cur.pos += 1
        if tag == "O":
            t, *rest = take(f"d{n}d{9 * P}d{npair}d")
            times.append(t)
            var.append(rest[:n])
        elif tag == "M":
            log.append(take("dIBd"))
        elif tag == "C":
            t, _ = take("dQ")
            take(f"{n * n}d")
            ctimes.append(t)
        elif tag == "E":
            return np.array(times), np.array(var), log, np.array(ctimes)
        else:
            raise AssertionError(f"tag {tag!r}")


@pytest.fixture(scope="module")
def results_file(tmp_path_factory):
    problem = lincov.formulate(lincov.load(MISSION))
    path = tmp_path_factory.mktemp("bin") / "results.bin"
    run_program(compile_cached(generate(problem)), path)
    return path


def test_the_reader_agrees_with_a_record_by_record_parse(results_file):
    data = results_file.read_bytes()
    times, var, log, ctimes = _reference(data)
    r = read_binary(results_file)
    assert len(log) > 10 and len(times) > 10
    assert np.array_equal(r.time, times)
    assert np.array_equal(r.variance, var)
    assert np.array_equal(r.covariance_times, ctimes)
    m = r.measurements
    assert np.array_equal(m.time, [row[0] for row in log])
    assert np.array_equal(m.taken, [bool(row[2]) for row in log])
    assert np.array_equal(m.residual_sigma, [row[3] for row in log], equal_nan=True)


def test_every_file_cut_short_is_rejected(results_file, tmp_path):
    data = results_file.read_bytes()
    cut = tmp_path / "cut.bin"
    rng = np.random.default_rng(0)
    for size in [len(data) - 1, len(data) - 25, len(data) - 26, *rng.integers(200, len(data) - 1, 20)]:
        cut.write_bytes(data[:int(size)])
        with pytest.raises(BinaryFormatError):
            read_binary(cut)


def test_the_measurement_log_is_built_once_and_again_when_replaced(results_file):
    r = read_binary(results_file)
    log = r.measurements
    assert r.measurements is log
    ds = r.dataset
    ds["meas_taken"] = ds["meas_taken"] & False
    assert r.measurements is not log and not r.measurements.taken.any() and log.taken.any()


def _records(data: bytes):
    """(header bytes, [(tag, record bytes)]) of a results file, record by record by struct
    (the sizes of the module docstring), up to and without the end record."""
    cur = _Cursor(data)
    n, platforms, npair = cur.header()
    P = len(platforms)
    pos = cur.pos
    n_header = pos
    size = {"O": 1 + 8 * (1 + n + 9 * P + npair), "M": 1 + 8 + 4 + 1 + 8, "C": 1 + 8 + 8 + 8 * n * n}
    out = []
    while chr(data[pos]) != "E":
        tag = chr(data[pos])
        out.append((tag, data[pos:pos + size[tag]]))
        pos += size[tag]
    return data[:n_header], out, data[pos:]


def test_the_order_of_the_tags_does_not_matter(results_file, tmp_path):
    """The C program writes its measurement records in blocks, the Ada program after every
    step: the same records interleaved otherwise (each tag's records in their order, runs of
    random lengths) read as the same Result."""
    header, records, end = _records(results_file.read_bytes())
    by_tag = {t: [r for tag, r in records if tag == t] for t in "OMC"}
    rng = np.random.default_rng(5)
    mixed = []
    while any(by_tag.values()):
        for t in "OMC":
            k = int(rng.integers(0, 8))
            mixed.extend(by_tag[t][:k])
            del by_tag[t][:k]
    other = tmp_path / "mixed.bin"
    other.write_bytes(header + b"".join(mixed) + end)
    a, b = read_binary(results_file).dataset, read_binary(other).dataset
    assert list(a.data_vars) == list(b.data_vars)
    for name in a.data_vars:
        x, y = a[name].values, b[name].values
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert (x == y).all() if x.dtype == object else np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name
    assert isinstance(b["meas_sensor"].values[0], str)
