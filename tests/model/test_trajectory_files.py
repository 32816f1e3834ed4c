"""Trajectory files: parsing, diagnostics with their rows, and differentiation accuracy."""
import math

import numpy as np
import pytest

from lincov.model.trajectory_files import TrajectoryFileError, read_trajectory

MU = 3.986004418e14  # m^3/s^2 (Earth GM), a scale only
R_ORB = 7.0e6  # m
N_RATE = math.sqrt(MU / R_ORB**3)  # rad/s, circular-orbit mean motion
C7 = ("t", "x", "y", "z", "vx", "vy", "vz")


def _circular(t):
    # closed-form circular orbit in the x-y plane: r, v, a
    c, s = np.cos(N_RATE * t), np.sin(N_RATE * t)
    r = R_ORB * np.column_stack([c, s, 0 * t])
    v = R_ORB * N_RATE * np.column_stack([-s, c, 0 * t])
    a = -(N_RATE**2) * r
    return r, v, a


def _write(tmp_path, text, name="traj.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _rows(n=10, dt=10.0, ncol=7):
    return "".join(",".join(f"{k * dt + j:.1f}" if j == 0 else f"{k + j}.5" for j in range(ncol)) + "\n" for k in range(n))


def test_reads_comma_whitespace_comments_and_header(tmp_path):
    # reference: the numbers written into the file
    t = np.arange(6) * 10.0
    r, v, a = _circular(t)
    body = "".join(
        f"{float(ti)!r}, {float(ri[0])!r}, {float(ri[1])!r}, {float(ri[2])!r}, {float(vi[0])!r}, {float(vi[1])!r}, {float(vi[2])!r}, {float(ai[0])!r}, {float(ai[1])!r}, {float(ai[2])!r}  # row\n"
        for ti, ri, vi, ai in zip(t, r, v, a)
    )
    p = _write(tmp_path, "# a circular orbit\n\n" + body)
    d = read_trajectory(p, ("t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az"), "inertial")
    assert np.array_equal(d.t, t) and np.array_equal(d.r, r) and np.array_equal(d.v, v) and np.array_equal(d.a, a)
    assert d.differentiated == () and d.frame == "inertial" and d.source == str(p)
    # whitespace separated, header in another order with an extra column, body-fixed
    lines = ["vz  z y x t  extra"] + [f"{float(vi[2])!r} {float(ri[2])!r} {float(ri[1])!r} {float(ri[0])!r} {float(ti)!r} 99" for ti, ri, vi in zip(t, r, v)]
    with pytest.raises(TrajectoryFileError) as err:  # 'extra' is not a known column
        read_trajectory(_write(tmp_path, "\n".join(lines)), ("t", "x", "y", "z"), "body_fixed")
    assert err.value.row == 1 and err.value.column == 14
    lines[0] = "vz  z y x t  ax"
    d = read_trajectory(_write(tmp_path, "\n".join(lines)), ("t", "x", "y", "z"), "body_fixed")
    assert np.array_equal(d.t, t) and np.array_equal(d.r, r)
    assert d.differentiated == ("v", "a") and d.frame == "body_fixed"


@pytest.mark.parametrize(
    "text, row, message",
    [
        # a row with too few numbers: line 3 of the file (after a comment line)
        ("# c\n" + _rows(1) + "1.0,2,3,4,5\n" + _rows(5), 3, "expected 7 numbers (t x y z vx vy vz), found 5"),
        ("0,1,2,3,4,5,6\n10,1,2,3,4,5,6,7\n", 2, "expected 7 numbers (t x y z vx vy vz), found 8"),
        ("0,1,2,3,4,5,6\n10,1,2,abc,4,5,6\n", 2, "'abc' in column z is not a number"),
        ("0,1,2,3,4,5,6\n10,1,2,,4,5,6\n", 2, "'' in column z is not a number"),
        ("0,1,2,3,4,5,6\n10,1,nan,3,4,5,6\n", 2, "y = nan is not a finite number"),
        ("0,1,2,3,4,5,6\n12.5,1,2,3,4,5,6\n12.0,1,2,3,4,5,6\n", 3, "time 12.0 s is not after the previous row's 12.5 s"),
        ("0,1,2,3,4,5,6\n12.5,1,2,3,4,5,6\n12.5,1,2,3,4,5,6\n", 3, "time 12.5 s is not after the previous row's 12.5 s"),
        ("t x y z vx vy vz\nt x y z vx vy vz\n", 2, "'t' in column t is not a number"),
        ("t x y z\n0 1 2 3\n", 1, "the header has no column vx (the mission asks for t x y z vx vy vz)"),
    ],
)
def test_row_errors(tmp_path, text, row, message):
    # reference: the rows and messages the brief specifies, counted by hand in each text
    with pytest.raises(TrajectoryFileError) as err:
        read_trajectory(_write(tmp_path, text), C7, "inertial")
    assert err.value.row == row
    assert err.value.message == message
    assert str(err.value) == f"row {row}: {message}"


def test_gap_is_reported_at_the_row_after_it(tmp_path):
    # reference: 10 s spacing, then one 300 s step into file line 80 (one comment line first)
    times = list(np.arange(0.0, 780.0, 10.0)) + [770.0 + 300.0 + 10.0 * k for k in range(5)]
    text = "# header comment\n" + "".join(f"{t:g} 1 2 3\n" for t in times)
    with pytest.raises(TrajectoryFileError) as err:
        read_trajectory(_write(tmp_path, text), ("t", "x", "y", "z"), "inertial")
    assert err.value.row == 80
    assert str(err.value) == "row 80: gap of 300 s after 10 s spacing"


def test_column_of_a_bad_field(tmp_path):
    # reference: character position of 'x1' counted by hand (1-based)
    with pytest.raises(TrajectoryFileError) as err:
        read_trajectory(_write(tmp_path, "0 1 2 3\n10   x1 2 3\n"), ("t", "x", "y", "z"), "inertial")
    assert (err.value.row, err.value.column) == (2, 6)


def test_whole_file_errors(tmp_path):
    # reference: file-level problems carry no row
    with pytest.raises(TrajectoryFileError) as err:
        read_trajectory(tmp_path / "missing.csv", C7, "inertial")
    assert err.value.row is None and "cannot read trajectory file" in err.value.message
    with pytest.raises(TrajectoryFileError) as err:
        read_trajectory(_write(tmp_path, _rows(3)), C7, "inertial")
    assert err.value.row is None and err.value.message.endswith("has 3 data rows; at least 4 are needed")
    p = tmp_path / "binary.csv"
    p.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(TrajectoryFileError):
        read_trajectory(p, C7, "inertial")


def test_bad_arguments():
    # reference: the column rules of LANGUAGE.md sec. 6 (t x y z required, whole vectors only)
    for cols in (("t", "x", "y"), ("t", "x", "y", "z", "vx"), ("t", "x", "y", "z", "w"), ("t", "t", "x", "y", "z")):
        with pytest.raises(TrajectoryFileError) as err:
            read_trajectory("unused.csv", cols, "inertial")
        assert err.value.row is None
    with pytest.raises(TrajectoryFileError):
        read_trajectory("unused.csv", ("t", "x", "y", "z"), "ecef")


def _differentiation_errors(tmp_path, dt):
    t = np.arange(0.0, 1200.0 + 1e-9, dt)
    r, v, a = _circular(t)
    text = "".join(f"{float(ti)!r},{float(ri[0])!r},{float(ri[1])!r},{float(ri[2])!r}\n" for ti, ri in zip(t, r))
    d = read_trajectory(_write(tmp_path, text, f"c{dt}.csv"), ("t", "x", "y", "z"), "inertial")
    ev = np.linalg.norm(d.v - v, axis=1)
    ea = np.linalg.norm(d.a - a, axis=1)
    return ev, ea


def test_differentiation_accuracy_on_a_circular_orbit(tmp_path):
    # reference: closed-form circular orbit.  Central differences (numpy.gradient interior)
    # have leading error h^2/6 |r'''| = h^2 n^2 |v| / 6 for v, and (h^2/6 + ...) for a
    # differentiated twice; halving h must cut both errors by ~4 (second order)
    h = 20.0
    ev, ea = _differentiation_errors(tmp_path, h)
    lead_v = h**2 * N_RATE**2 * (R_ORB * N_RATE) / 6.0
    assert np.allclose(ev[1:-1], lead_v, rtol=0.01)
    ev2, ea2 = _differentiation_errors(tmp_path, h / 2)
    order_v = math.log2(ev.max() / ev2.max())
    # a is v's differences differenced again: second order away from the ends, but the
    # jump between the interior and the one-sided edge formulas of v makes the first and
    # last two rows of a only first order (a property of SEMANTICS' numpy.gradient rule)
    order_a = math.log2(ea[2:-2].max() / ea2[2:-2].max())
    order_a_edge = math.log2(max(ea[0], ea[-1]) / max(ea2[0], ea2[-1]))
    assert 1.8 < order_v < 2.2 and 1.8 < order_a < 2.2 and 0.8 < order_a_edge < 1.2
    # interior a = (r[k+2] - 2 r[k] + r[k-2]) / (2h)^2: leading error (2h)^2/12 |r''''| = h^2 n^4 R / 3
    assert np.allclose(ea[2:-2], h**2 * N_RATE**4 * R_ORB / 3.0, rtol=0.01)
    assert max(ea[0], ea[-1]) < 0.03 * R_ORB * N_RATE**2  # edge rows: within 3% of |a| at 20 s


def test_velocity_from_the_file_is_used_for_acceleration(tmp_path):
    # reference: closed-form circular orbit; a comes from the file's v (not from r twice)
    t = np.arange(0.0, 600.0 + 1e-9, 10.0)
    r, v, a = _circular(t)
    text = "".join(",".join(repr(float(x)) for x in (ti, *ri, *vi)) + "\n" for ti, ri, vi in zip(t, r, v))
    d = read_trajectory(_write(tmp_path, text), C7, "inertial")
    assert np.array_equal(d.v, v) and d.differentiated == ("a",)
    assert np.allclose(d.a, np.gradient(v, t, axis=0, edge_order=2), rtol=0, atol=0)


REPO = __import__("pathlib").Path(__file__).parents[2]
CSV_FILES = sorted(p for p in REPO.glob("**/*.csv") if ".venv" not in p.parts and "out" not in p.parts)


@pytest.mark.parametrize("path", CSV_FILES, ids=lambda p: str(p.relative_to(REPO)))
def test_rows_read_at_once_are_the_rows_read_field_by_field(path, monkeypatch):
    # reference: the same file read with every row taken apart field by field (the reading
    # that gives the diagnostics), bit for bit; a row of numbers is otherwise read at once
    import lincov.model.trajectory_files as TF

    header = next(ln for ln in path.read_text().splitlines() if ln.split("#")[0].strip())
    names = [t.strip().lower() for t in header.replace(",", " ").split()]
    cols = tuple(names) if all(n in TF.COLUMNS for n in names) else ("t", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az")[:len(names)]
    quick = read_trajectory(path, cols, "inertial")
    monkeypatch.setattr(TF, "_numbers", lambda line, count: None)
    slow = read_trajectory(path, cols, "inertial")
    for name in ("t", "r", "v", "a"):
        assert np.array_equal(getattr(quick, name), getattr(slow, name)), name
    assert quick.lines == slow.lines and quick.differentiated == slow.differentiated


@pytest.mark.parametrize(
    "text, row, column, message",
    [
        # reference: rows and columns counted by hand; each bad row comes after good ones
        ("0,1,2,3\n10,1_0,2,3\n", 2, 4, "'1_0' in column x is not a number"),
        ("0,1,2,3\n10,1,2,inf\n", 2, 8, "z = inf is not a finite number"),
        ("0,1,2,3\n10,1,2,1e400\n", 2, 8, "z = 1e400 is not a finite number"),
        ("0,1,2,3\n10,1,2,3,\n", 2, None, "expected 4 numbers (t x y z), found 5"),
        ("0 1 2 3\n10\t1\t2\n", 2, None, "expected 4 numbers (t x y z), found 3"),
        ("0 1 2 3\n10 1 2 x\n", 2, 8, "'x' in column z is not a number"),
    ],
)
def test_row_errors_after_rows_of_numbers(tmp_path, text, row, column, message):
    with pytest.raises(TrajectoryFileError) as err:
        read_trajectory(_write(tmp_path, text), ("t", "x", "y", "z"), "inertial")
    assert (err.value.row, err.value.column, err.value.message) == (row, column, message)


def test_spaces_and_tabs_around_numbers_read_as_written(tmp_path):
    # reference: the numbers written, separated by commas with spaces or by tabs
    text = "0, 1.5 ,2,3\n 10 ,\t2.5, 3 , 4\n20\t3.5\t4\t5\n30 4.5  5 6 \n"
    d = read_trajectory(_write(tmp_path, text), ("t", "x", "y", "z"), "inertial")
    assert np.array_equal(d.t, [0.0, 10.0, 20.0, 30.0])
    assert np.array_equal(d.r, [[1.5, 2, 3], [2.5, 3, 4], [3.5, 4, 5], [4.5, 5, 6]])
    assert d.lines == (1, 2, 3, 4)


def test_median_spacing_is_numpy_s_median():
    # reference: numpy.median, on odd and even counts, repeated and random steps
    from lincov.model.trajectory_files import _median

    rng = np.random.default_rng(12)
    for n in (3, 4, 5, 10, 11, 1507):
        for x in (rng.uniform(0.0, 100.0, n), rng.integers(1, 4, n).astype(float) * 0.1, np.full(n, 10.0)):
            assert _median(x) == float(np.median(x))
