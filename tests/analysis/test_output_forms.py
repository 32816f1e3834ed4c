"""Output expressions and output forms from a Result (issue 6; LANGUAGE.md
section 10; thesis 2.2.4, 4.1.3).

Reference values: the closed-form orbit and the random covariances of
analysis_cases (sigma = sqrt of the stored diagonal, corr = E_ab/sqrt(E_aa E_bb)
from the full matrices), the measurement log written there, and an engine
run of a small Problem for the write_outputs round trip.  Plots are checked
through matplotlib's objects (panels, labels, line data), not pixels.
"""
from __future__ import annotations

import os

import numpy as np
import pytest

import analysis_cases as C
from lincov import expr as X
from lincov.analysis.expressions import OutputError, evaluate
from lincov.analysis.outputs import covariance_tables, default_outputs, write_outputs
from lincov.analysis.plots import PlotRequest, plot
from lincov.analysis.views import browse, covariance_view, read_browse
from lincov.results import open_results
from lincov.results.frames import covariance_block
from lincov.spec.mission import BrowseView, CovarianceView, Expr, PlotDef, Span

SPAN = Span("test.yaml", 1, 1)


@pytest.fixture(scope="module")
def case():
    return C.make_result()


def _e(text):
    return Expr(text, SPAN, X.parse(text))


# ------------------------------------------------------------ expressions
def test_nominal_expressions(case):
    result, _ = case
    t = result.time
    np.testing.assert_allclose(evaluate("t / 60", result), t / 60)
    # circular orbit: altitude is a - R everywhere
    np.testing.assert_allclose(evaluate("norm(sat1.r - earth.r) - earth.radius", result),
                               np.full(t.shape, C.A_SAT - C.R_EARTH), rtol=1e-12)
    np.testing.assert_allclose(evaluate("sat1.v", result), C.orbit(t)[1], rtol=1e-12)
    # the orbiter's specific force a - g(r) vanishes: the closed-form a is -mu r / |r|^3
    assert np.abs(evaluate("sat1.S", result)).max() < 1e-9
    # dcm(inertial, ric(sat1)) * r = (|r|, 0, 0)
    np.testing.assert_allclose(evaluate("dcm(inertial, ric(sat1)) * sat1.r", result),
                               np.tile([C.A_SAT, 0, 0], (t.size, 1)), atol=1e-6)
    np.testing.assert_allclose(evaluate("c * 2", result), np.full(t.shape, 2 * 299792458.0))


def test_analysis_variables(case):
    result, E = case
    d = np.diagonal(E, axis1=1, axis2=2)
    np.testing.assert_allclose(evaluate("sigma(sat1.r)", result), np.sqrt(d[:, :3]))
    np.testing.assert_allclose(evaluate("var(sat1.v[2])", result), d[:, 5])
    np.testing.assert_allclose(evaluate("3 * sigma(sat1.radio.clock_bias) * c", result),
                               3 * np.sqrt(d[:, 9]) * 299792458.0)
    np.testing.assert_allclose(evaluate("cov(sat1.r[0], sat1.v[1])", result), E[:, 0, 4])
    np.testing.assert_allclose(evaluate("corr(sat1.r[1], station.r[2])", result),
                               E[:, 1, 8] / np.sqrt(d[:, 1] * d[:, 8]))
    np.testing.assert_allclose(evaluate("cov(sat1.r, sat1.v)", result), E[:, :3, 3:6])
    # a frame: the norm of the 1-sigma vector is the same in every frame (trace invariance)
    ric = evaluate("norm(sigma(sat1.r, frame=ric(sat1)))", result)
    np.testing.assert_allclose(ric, np.sqrt(d[:, :3].sum(axis=1)), rtol=1e-12)
    # --frame: the default frame of sigma() calls that name none
    np.testing.assert_allclose(evaluate("sigma(sat1.r)", result, default_frame="ric(sat1)"),
                               evaluate("sigma(sat1.r, frame=ric(sat1))", result))


def test_residual_sigma_from_the_log(case):
    # the log (analysis_cases) has one measurement every 10 s at the output times,
    # residual sigma 3 + t/600, not taken from 200 s to 300 s
    result, _ = case
    t = result.time
    got = evaluate("residual_sigma(sat1.radio, station)", result)
    off = (t >= 200) & (t <= 300)
    assert np.all(np.isnan(got[off | (t == 0)]))
    keep = ~off & (t > 0)
    np.testing.assert_allclose(got[keep], 3.0 + t[keep] / 600.0)
    np.testing.assert_allclose(evaluate("residual_sigma(sat1.radio)", result), got, equal_nan=True)


@pytest.mark.parametrize("text, where, words", [
    ("sigma(sat1.q)", 6, "no error state 'sat1.q'"),
    ("sigma(sat1.r, frame=rick(sat1))", 20, "frames here are"),
    ("sigma(sat1.radio.clock_bias, frame=ric(sat1))", 6, "3-vector"),
    ("residual_sigma(sat1.radar)", 15, "did you mean 'sat1.radio'"),
    ("residual_sigma(sat1.radio, moon)", 27, "no target 'moon'"),
    ("norm(sat2.r)", 5, "unknown name 'sat2.r'"),
    ("sigma(sat1.r", 12, "unexpected end"),
])
def test_bad_expressions_say_what_and_where(case, text, where, words):
    result, _ = case
    with pytest.raises(OutputError) as err:
        evaluate(text, result)
    assert words in str(err.value)
    assert err.value.offset == where


# ------------------------------------------------------------ plots
def test_vector_against_scalar_gives_one_panel_per_component(case, tmp_path):
    result, E = case
    req = PlotRequest(y="3 * sigma(sat1.r, frame=ric(sat1))", x="t / 60", file="pos.png", title="position")
    fig = plot(req, result, tmp_path)
    axes = fig.axes
    assert len(axes) == 3
    assert [a.get_ylabel() for a in axes] == ["radial (m)", "in-track (m)", "cross-track (m)"]
    assert axes[-1].get_xlabel() == "t / 60 (min)"
    assert axes[0].get_title() == "position"
    A = C.orbit_axes(result.time)
    ref = 3 * np.sqrt(np.diagonal(A @ E[:, :3, :3] @ np.swapaxes(A, 1, 2), axis1=1, axis2=2))
    for k, ax in enumerate(axes):
        (line,) = ax.get_lines()
        np.testing.assert_allclose(line.get_xdata(), result.time / 60)
        np.testing.assert_allclose(line.get_ydata(), ref[:, k], rtol=1e-12)
        assert ax.get_legend().get_texts()[0].get_text().endswith(f"[{('radial', 'in-track', 'cross-track')[k]}]")
    assert (tmp_path / "pos.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_two_vectors_pair_their_components(case, tmp_path):
    result, _ = case
    fig = plot(PlotRequest(y="sat1.v", x="sat1.r", file="phase.svg"), result, tmp_path)
    r, v = result.nominal("sat1.r"), result.nominal("sat1.v")
    assert len(fig.axes) == 3
    for k, ax in enumerate(fig.axes):
        (line,) = ax.get_lines()
        np.testing.assert_allclose(line.get_xdata(), r[:, k])
        np.testing.assert_allclose(line.get_ydata(), v[:, k])
        assert ax.get_xlabel() == f"sat1.r {'xyz'[k]} (m)"
        assert ax.get_ylabel() == f"{'xyz'[k]} (m/s)"
    assert (tmp_path / "phase.svg").read_text().lstrip().startswith("<?xml")


def test_scalar_plot_with_given_labels(case, tmp_path):
    result, _ = case
    pd = PlotDef(x=_e("t / 60"), y=_e("(norm(sat1.r) - earth.radius) / 1000"), file="alt.png", title=None,
                 x_label="time (min)", y_label="altitude (km)", span=SPAN)
    fig = plot(pd, result)
    (ax,) = fig.axes
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("time (min)", "altitude (km)")
    assert ax.get_title() == "(norm(sat1.r) - earth.radius) / 1000"
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), (C.A_SAT - C.R_EARTH) / 1000, rtol=1e-12)
    assert fig.lincov_path is None
    # units are inferred when no label is given
    fig = plot(PlotRequest(y="(norm(sat1.r) - earth.radius) / 1000", x="t / 3600"), result)
    assert (fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()) == (
        "t / 3600 (h)", "(norm(sat1.r) - earth.radius) / 1000 (km)")


def test_a_matrix_cannot_be_plotted(case):
    result, _ = case
    with pytest.raises(OutputError, match="3x3 matrix"):
        plot(PlotRequest(y="cov(sat1.r, sat1.v)"), result)


# ------------------------------------------------------------ views
def _numbers(line: str) -> list[float]:
    return [float(w) for w in line.split()[1:]]


def test_covariance_view_is_a_labelled_table_in_its_frames(case):
    result, _ = case
    view = CovarianceView("sat1.r", "sat1.v", "ric(sat1)", "inertial", (0.0, 600.0), None, SPAN)
    text = covariance_view(view, result)
    blocks = text.strip().split("\n\n")
    assert len(blocks) == 2
    for block, t in zip(blocks, (0.0, 600.0)):
        lines = block.splitlines()
        assert lines[0].startswith("covariance of sat1.r (ric(sat1), m) with sat1.v (inertial, m/s) at t = ")
        assert lines[1].split() == ["sat1.v[0]", "sat1.v[1]", "sat1.v[2]"]
        assert [ln.split()[0] for ln in lines[2:5]] == ["sat1.r[R]", "sat1.r[I]", "sat1.r[C]"]
        ref = covariance_block(result, "sat1.r", "sat1.v", t, "ric(sat1)", "inertial")
        np.testing.assert_allclose([_numbers(ln) for ln in lines[2:5]], ref, rtol=1e-4)


def test_covariance_view_at_a_time_not_kept_names_the_kept_ones(case):
    result, _ = case
    with pytest.raises(OutputError, match="available: 0 s, 300 s, 600 s"):
        covariance_view(CovarianceView("sat1.r", None, None, None, (100.0,), None, SPAN), result)


def test_browse_writes_the_whole_matrix(case, tmp_path):
    result, E = case
    path = browse(BrowseView((0.0, 600.0), "all.csv", SPAN), result, tmp_path / "all.csv")
    back = read_browse(path)
    assert sorted(back) == [0.0, 600.0]
    states, M = back[600.0]
    assert states == result.states
    np.testing.assert_array_equal(M, E[-1])  # repr() round-trips floats exactly


# ------------------------------------------------------------ a run
def test_default_outputs_are_3_sigma_position_and_velocity_in_ric_for_orbiters():
    outs = default_outputs(C.engine_problem())
    assert [o.y.text for o in outs] == ["3 * sigma(sat1.r, frame=ric(sat1))", "3 * sigma(sat1.v, frame=ric(sat1))"]
    assert [o.file for o in outs] == ["sat1_position.png", "sat1_velocity.png"]


def test_write_outputs_from_an_engine_run(tmp_path):
    from lincov.engine import run

    outputs = (
        PlotDef(x=_e("t / 60"), y=_e("3 * sigma(sat1.r, frame=ric(sat1))"), file="pos.png", title="pos",
                x_label=None, y_label=None, span=SPAN),
        PlotDef(x=None, y=_e("residual_sigma(sat1.radio)"), file="res.svg", title=None, x_label=None,
                y_label=None, span=SPAN),
        CovarianceView("sat1.r", "sat1.v", "ric(sat1)", None, (0.0, 1200.0), None, SPAN),
        BrowseView((1200.0,), None, SPAN),
    )
    problem = C.engine_problem(outputs)
    result = run(problem)
    files = write_outputs(problem, result, tmp_path / "out")
    assert [f.name for f in files] == ["pos.png", "res.svg", "covariance_sat1.r_sat1.v_ric_sat1.txt", "browse.csv"]  # named after what they show (issue 15)
    assert all(f.exists() and f.stat().st_size > 0 for f in files)
    assert (tmp_path / "out" / "covariance_sat1.r_sat1.v_ric_sat1.txt").read_text() == covariance_tables(problem, result)[0]
    # the engine's own final matrix is what browse wrote
    np.testing.assert_array_equal(read_browse(files[3])[1200.0][1], result.covariance(at=1200.0))
    # the saved file alone serves the same expression (the facts went in with write_outputs)
    back = open_results(result.to_netcdf(tmp_path / "results.nc"))
    np.testing.assert_allclose(evaluate("sigma(sat1.r, frame=ric(sat1))", back),
                               evaluate("sigma(sat1.r, frame=ric(sat1))", result, problem), rtol=1e-12)


def test_plots_drawn_by_several_processes_are_the_files_drawn_here(tmp_path, monkeypatch):
    """write_outputs draws many plots in forked processes (outputs.plot_workers): the same
    files, byte for byte, in the same order, and a plot that cannot be drawn is reported as
    drawn here (its line and column, output number), the others still written."""
    from lincov.analysis import outputs as O
    from lincov.analysis.outputs import OutputsError
    from lincov.engine import run

    plots = [PlotDef(x=_e("t / 60"), y=_e(y), file=None, title=None, x_label=None, y_label=None, span=SPAN)
             for y in ("3 * sigma(sat1.r, frame=ric(sat1))", "sigma(sat1.v)", "2 * sigma(sat1.v[0])",
                       "sigma(sat1.nosuch)", "residual_sigma(sat1.radio)", "sigma(sat1.r)")]
    outputs = (*plots[:3], CovarianceView("sat1.r", None, None, None, (1200.0,), None, SPAN), *plots[3:],
               PlotDef(x=None, y=_e("sigma(sat1.r)"), file=None, title="again", x_label=None, y_label=None, span=SPAN))
    problem = C.engine_problem(outputs)
    result = run(problem)
    draw, pids = O._drawn, tmp_path / "pids"

    def drawing(*args):  # which process drew each plot
        with open(pids, "a") as f:
            f.write(f"{os.getpid()}\n")
        return draw(*args)
    monkeypatch.setattr(O, "_drawn", drawing)
    got, drawers = {}, {}
    for workers in (1, 3):
        pids.write_text("")
        with pytest.raises(OutputsError) as err:
            write_outputs(problem, result, tmp_path / f"w{workers}", workers=workers)
        got[workers] = err.value
        drawers[workers] = set(pids.read_text().split())
    assert drawers[1] == {str(os.getpid())} and drawers[3] and str(os.getpid()) not in drawers[3]  # drawn by the workers
    one, three = got[1], got[3]
    assert [f.name for f in one.written] == [f.name for f in three.written]
    assert [f.name for f in one.written][-2:] == ["sigma_sat1.r.png", "sigma_sat1.r_2.png"]  # names in output order
    assert len(one.written) == len(outputs) - 1
    for a, b in zip(one.written, three.written):
        assert a.read_bytes() == b.read_bytes(), a.name
    assert one.failures == three.failures and len(one.failures) == 1
    assert one.failures[0].startswith("test.yaml:1:1: error: output 5: ") and "nosuch" in one.failures[0]
    # an OutputError crosses processes whole (its text and offset, not only its message)
    import pickle
    e = OutputError("no such state", "sigma(x)", 6, "known: a")
    back = pickle.loads(pickle.dumps(e))
    assert (type(back), str(back), back.message, back.text, back.offset, back.hint) == \
        (OutputError, str(e), e.message, e.text, e.offset, e.hint)
    assert O.plot_workers(3) == 1 and O.plot_workers(40) >= 1  # few plots: drawn here


def test_system_matrices_in_output_expressions(case):
    # E from the Result (diagonal and kept pairs); F and Q from the Problem's blocks.
    # Reference: the factory's matrices, and the point-mass gravity gradient
    # G_R = mu (3 r r'/|r|^5 - I/|r|^3) (thesis 3.1), whose xx entry at r = (a, 0, 0) is 2 mu / a^3.
    from lincov.engine import run

    result, E = case
    np.testing.assert_allclose(evaluate("E[1][4]", result), E[:, 1, 4])
    np.testing.assert_allclose(evaluate("trace(E)", result), np.trace(E, axis1=1, axis2=2))
    problem = C.engine_problem(end=60.0)
    res = run(problem)
    np.testing.assert_allclose(evaluate("F[3][0]", res, problem)[0], 2 * C.MU / C.A_SAT**3, rtol=1e-12)
    np.testing.assert_allclose(evaluate("trace(Q)", res, problem), 3e-8)
    with pytest.raises(OutputError, match="F needs the Problem"):
        evaluate("F[3][0]", res)
