"""The ``lincov`` command (ARCHITECTURE.md): the only module that prints or exits.

Exit codes: 0 ok, 1 invalid mission (diagnostics on stderr), 2 usage
(click's default), 3 numerical failure.
"""
from __future__ import annotations

import gc
import json
import math
import sys
from contextlib import contextmanager
from typing import TYPE_CHECKING

import click

from lincov.spec.diagnostics import SpecError

# rich (Console, Table, Text) is imported where a table is printed: `lincov --help`
# never needs it, and `lincov check` imports it with the collector paused (issue 12)
if TYPE_CHECKING:
    from rich.console import Console
    from rich.table import Table


def _stdout() -> Console:
    from rich.console import Console

    # markup off: mission text ("Mission [x]") is shown as written, never read as rich markup
    return Console(file=sys.stdout, highlight=False, soft_wrap=True, markup=False)


def _report(exc: SpecError) -> None:
    for d in exc.diagnostics:
        click.echo(str(d), err=True)
    n = len(exc.diagnostics)
    click.echo(f"{n} error{'s' if n != 1 else ''}", err=True)


class _Group(click.Group):
    """Turns an unexpected exception into one line and exit code 1, never a traceback.

    The analysis commands are imported only when used (they bring matplotlib and xarray)."""

    LAZY = {
        "plot": ("lincov.analysis.cli_plot", "plot_command"),
        "budget": ("lincov.analysis.cli_studies", "budget_command"),
        "montecarlo": ("lincov.analysis.cli_studies", "montecarlo_command"),
        "report": ("lincov.analysis.cli_studies", "report_command"),
        "studio": ("lincov.studio.command", "studio_command"),
        "filter": ("lincov.filter.cli_filter", "filter_command"),
        "filter-check": ("lincov.analysis.cli_filter_check", "filter_check_command"),
        "sweep": ("lincov.analysis.cli_sweep", "sweep_command"),
    }

    #: the first paragraph of each lazy command's help, so that `lincov --help`
    #: imports none of them (tests/cli/test_cli_start.py checks each against the command's own)
    SHORT_HELP = {
        "plot": "Plot output expressions of a saved results file.",
        "budget": "Error budget of MISSION: each error source's part of the variance (frozen gains).",
        "montecarlo": "Monte Carlo validation of MISSION's covariance: sample against predicted variance.",
        "report": "One self-contained HTML report of a mission (run here) or of a results file.",
        "studio": "The studio: edit, check and run a mission in the browser (127.0.0.1 only).",
        "filter": "Generate MISSION's navigation filter: a C99 extended Kalman filter library (`make -C OUT`).",
        "filter-check": "Check the generated filter against simulated truths: sigma ratios and NEES; exit 4 when "
                        "inconsistent.",
        "sweep": "Run MISSION once per case of a parameter sweep; a summary table and plots of the metrics.",
    }

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(set(super().list_commands(ctx)) | set(self.LAZY))

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        """click's command list, with the lazy commands' help taken from SHORT_HELP."""
        names = self.list_commands(ctx)
        limit = formatter.width - 6 - max(len(n) for n in names)
        rows = []
        for name in names:
            if name in self.LAZY and name in self.SHORT_HELP:
                # a stand-in command with the same help: click shortens it as it would the real one
                rows.append((name, click.Command(name, help=self.SHORT_HELP[name]).get_short_help_str(limit)))
                continue
            cmd = self.get_command(ctx, name)
            if cmd is not None and not cmd.hidden:
                rows.append((name, cmd.get_short_help_str(limit)))
        with formatter.section("Commands"):
            formatter.write_dl(rows)

    def get_command(self, ctx: click.Context, name: str):
        if name in self.LAZY:
            import importlib

            module, attr = self.LAZY[name]
            return getattr(importlib.import_module(module), attr)
        return super().get_command(ctx, name)

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException, SystemExit):
            raise
        except SpecError as exc:
            _report(exc)
            sys.exit(1)
        except KeyboardInterrupt:
            click.echo("lincov: interrupted", err=True)
            sys.exit(130)
        except Exception as exc:  # the final catch-all: no traceback for users
            text = " ".join(str(exc).split())[:200]
            click.echo(f"lincov: internal error: {type(exc).__name__}: {text} (please report this)", err=True)
            sys.exit(1)


@click.group(cls=_Group)
@click.version_option(package_name="lincov")
@click.option("--allow-root", "allow_roots", multiple=True, type=click.Path(file_okay=False),
              help="a directory outside the mission's own that its includes and trajectory files may read "
                   "(repeatable; docs/SECURITY.md)")
@click.pass_context
def lincov(ctx: click.Context, allow_roots: tuple[str, ...]) -> None:
    """Linear covariance analysis from a mission specification."""
    ctx.obj = {"allow_roots": tuple(allow_roots)}


def allowed_roots() -> tuple[str, ...]:
    """The ``--allow-root`` directories of this command line."""
    ctx = click.get_current_context(silent=True)
    obj = ctx.find_root().obj if ctx is not None else None
    return tuple((obj or {}).get("allow_roots", ()))


def _si(value: float, unit: str) -> str:
    return f"{value:.6g} {unit}"


def _pole_text(rotation) -> str:
    """The rotation axis as right ascension and declination in the inertial (ICRF) axes, and
    the rotation period: the IAU pole for the catalog bodies (catalog.yaml)."""
    import math

    wx, wy, wz = (float(c) for c in rotation)
    rate = math.sqrt(wx * wx + wy * wy + wz * wz)
    if rate == 0.0:
        return "does not rotate (pole: the inertial z axis)"
    ra = math.degrees(math.atan2(wy, wx)) % 360.0
    dec = math.degrees(math.asin(max(-1.0, min(1.0, wz / rate))))
    hours = 2.0 * math.pi / rate / 3600.0
    return f"pole RA {ra:.4f} deg, Dec {dec:.4f} deg, rotation {rate:.6g} rad/s (period {hours:.6g} h)"


def _gravity_text(b) -> str:
    if b.gravity == "j2":
        return f"gravity point mass + J2 = {b.j2:.6g} about the pole"
    if b.gravity == "zonal":
        js = ", ".join(f"J{n} = {j:.6g}" for n, j in enumerate((b.j2, *b.zonals), start=2))
        return f"gravity zonal about the pole: {js}"
    return "gravity point mass"


def _body_tree(mission) -> list[str]:
    """The central_body tree, as text (docs/SEMANTICS.md "Bodies"): the root at the
    inertial origin, every other body on its conic or its ephemeris, each body's mu,
    radius, flattening, pole and gravity model, and each platform under the body it
    belongs to (the body an orbiter or vehicle moves about, a beacon or rover stands on)."""
    from lincov.model.bodies import root_of

    root = root_of(mission)
    children: dict[str, list[str]] = {}
    for b in mission.bodies.values():
        if b.name == root:
            continue
        if b.orbit is not None and getattr(b, "ephemeris", None) is None:
            children.setdefault(b.orbit.central_body, []).append(b.name)
        else:
            children.setdefault(root, []).append(b.name)
    on: dict[str, list[str]] = {}
    verb = {"orbiter": "orbits", "vehicle": "moves relative to", "beacon": "stands on", "rover": "drives on"}
    for p in mission.platforms.values():
        body = p.central_body if p.type in ("orbiter", "vehicle") else p.body
        extra = f"; third bodies {', '.join(p.third_bodies)}" if getattr(p, "third_bodies", ()) else ""
        on.setdefault(body or "", []).append(f"{p.name} ({p.type}, {verb.get(p.type, 'on')} {body}{extra})")
    lines = ["Body tree (inertial axes: ICRF/EME2000 equatorial; the root is the inertial origin, every other "
             "body on a Keplerian conic about its parent or on its ephemeris):"]
    epoch = getattr(mission.simulation, "epoch_jd", None)

    def walk(name: str, depth: int) -> None:
        b = mission.bodies[name]
        pad = "  " * depth
        if getattr(b, "ephemeris", None) is not None:
            e = b.ephemeris
            what = (f"ephemeris {e.kernel or e.file} (NAIF {e.naif_id}), relative to {root}"
                    + (f", from the epoch JD {epoch:.6f} TDB" if epoch is not None else ""))
        elif name == root:
            what = "root: the inertial origin, at rest"
        else:
            o = b.orbit
            what = (f"conic about {o.central_body}: a = {o.a / 1e3:.6g} km, e = {o.e:.4g}, i = "
                    f"{o.i * 57.29577951308232:.6g} deg, mu = mu_{o.central_body} + mu_{name}, elements at the "
                    f"simulation start in {o.axes} axes")
        source = f"catalog entry {b.catalog}" if b.catalog else "defined in the mission"
        lines.append(f"{pad}- {name}: {what}")
        lines.append(f"{pad}    mu {b.mu:.12g} m^3/s^2, radius {b.radius / 1e3:.6g} km"
                     + (f" + atmosphere {b.atmosphere_height / 1e3:.6g} km" if b.atmosphere_height else "")
                     + f", flattening {b.flattening:.10g}" + (" (sphere)" if not b.flattening else "")
                     + f"; {source}")
        lines.append(f"{pad}    {_pole_text(b.rotation)}; {_gravity_text(b)}")
        for p in on.get(name, []):
            lines.append(f"{pad}    platform {p}")
        for c in children.get(name, []):
            walk(c, depth + 1)

    if root is not None:
        walk(root, 1)
    if on.get(""):
        lines.append("  free space: " + ", ".join(on[""]))
    return lines


def _print_summary(console: Console, mission) -> None:
    from rich.table import Table
    from rich.text import Text

    console.print(Text(mission.name, style="bold") + Text(f"  ({mission.source})"))
    if mission.description:
        console.print(mission.description)
    bodies = Table(title="Bodies")
    for col in ("body", "mu (m^3/s^2)", "radius (m)", "gravity", "catalog", "orbit"):
        bodies.add_column(col)
    for b in mission.bodies.values():
        eph = getattr(b, "ephemeris", None)
        orbit = (f"ephemeris {eph.kernel or eph.file}" if eph is not None
                 else f"about {b.orbit.central_body}, a = {b.orbit.a:.6g} m" if b.orbit else "inertial origin")
        bodies.add_row(b.name, f"{b.mu:.6g}", f"{b.radius:.6g}", b.gravity, b.catalog or "", orbit)
    console.print(bodies)
    if mission.bodies:
        for line in _body_tree(mission):
            console.print(line, markup=False, highlight=False, soft_wrap=True)
    platforms = Table(title="Platforms")
    for col in ("platform", "type", "about", "sensors (sensor / implementation)", "consider"):
        platforms.add_column(col)
    for p in mission.platforms.values():
        about = p.central_body or p.body or "free space"
        sensors = "\n".join(
            f"{m.name}: {m.sensor} / {m.implementation or '-'}"
            + (f" (model {', '.join(m.model) or 'none'}" + (f"; consider {', '.join(m.consider)}" if m.consider else "") + ")")
            for m in p.sensors.values()
        )
        platforms.add_row(p.name, p.type, about, sensors or "-", ", ".join(p.consider) or "")
    console.print(platforms)
    meas = Table(title="Measurements")
    for col in ("sensor", "bound bodies", "frequency (Hz)", "off (s)"):
        meas.add_column(col)
    for m in mission.measurements:
        bound = "; ".join(f"{k}: {', '.join(v)}" for k, v in m.bindings.items()) or "(own platform)"
        off = ", ".join(f"[{a:g}, {b:g}]" for a, b in m.off) or "-"
        meas.add_row(m.sensor, bound, f"{m.frequency:g}", off)
    console.print(meas)
    s = mission.simulation
    steps = ", ".join(f"step {step:g} s until {until:g} s" for until, step in s.phases)
    console.print(f"Simulation: {s.start:g} s to {s.end:g} s; {steps}; integrator {s.integrator}; update {s.update}")


def _load(path):
    """Load and validate a mission file; diagnostics and exit 1 when it is invalid."""
    from lincov.spec.load import load

    try:
        return load(path, allow_roots=allowed_roots())
    except SpecError as exc:
        _report(exc)
        sys.exit(1)


def _formulate(mission):
    """Formulate, turning a mission that cannot be formulated into diagnostics (exit 1)."""
    from lincov.model.formulate import formulate

    try:
        return formulate(mission)
    except SpecError as exc:
        _report(exc)
        sys.exit(1)


def _print_layout(mission) -> None:
    """The state vector layout (index, path, units, consider) and the measurement
    list of the formulated problem (ARCHITECTURE.md, `lincov check`)."""
    from rich.table import Table

    problem = _formulate(mission)
    console = _stdout()
    layout = Table(title=f"State vector (n = {problem.n})")
    for col in ("index", "path", "units", "consider"):
        layout.add_column(col, justify="right" if col == "index" else "left")
    for i, s in enumerate(problem.states):
        layout.add_row(str(i), s.path, s.units, "consider" if s.consider else "")
    console.print(layout)
    meas = Table(title=f"Scalar measurements ({len(problem.measurements)})")
    for col in ("measurement", "every (s)", "sensitive to", "constraints"):
        meas.add_column(col)
    for m in problem.measurements:
        sched = problem.schedules[m.schedule]
        groups = sorted({g.path for i, _ in m.sensitivity for g in problem.groups if g.start <= i < g.stop})
        meas.add_row(m.name, f"{1 / sched.frequency:g}", ", ".join(groups),
                     "; ".join(c.label for c in m.constraints) or "-")
    console.print(meas)
    sim = problem.simulation
    console.print(f"F: {len(problem.F)} non-zero blocks ({sum(b.constant for b in problem.F)} constant); "
                  f"Q: {len(problem.Q)} blocks; update form: {sim.update}; integrator: {sim.integrator}")


def _sigma_table(result, problem) -> Table:
    """Final 1-sigma position and velocity per platform (inertial axes and RSS)."""
    from rich.table import Table

    table = Table(title=f"1-sigma at t = {result.time[-1]:g} s")
    for col in ("platform", "position x, y, z (m)", "RSS (m)", "velocity x, y, z (m/s)", "RSS (m/s)"):
        table.add_column(col)
    for g in problem.groups:
        if g.term != "r":
            continue
        r = result.sigma(g.path)[-1]
        row = [g.owner, ", ".join(f"{x:.4g}" for x in r), f"{math.sqrt(float((r**2).sum())):.4g}"]
        vpath = f"{g.owner}.v"
        if any(h.path == vpath for h in problem.groups):
            v = result.sigma(vpath)[-1]
            row += [", ".join(f"{x:.4g}" for x in v), f"{math.sqrt(float((v**2).sum())):.4g}"]
        else:
            row += ["(beacon: body-fixed position only)", ""]
        table.add_row(*row)
    return table


#: set by a command whose objects all live until the process exits (`lincov check`):
#: :func:`main` then freezes them (``gc.freeze``) before the interpreter's exit-time
#: collections, which would otherwise walk every one of them once more
_LIVE_UNTIL_EXIT = {"set": False}


@contextmanager
def _collector_paused():
    """The cyclic garbage collector off while a short command runs, on again after.

    `lincov check` creates hundreds of thousands of objects that live until it
    ends (the modules of numpy, SymPy and pint, the mission, the SymPy
    formulation) and almost no garbage: every collection walks them for
    nothing (issue 12).  Reference counting still frees everything that is
    not a cycle; the collector's state is restored even when the command
    exits with an error."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        _LIVE_UNTIL_EXIT["set"] = True
        if was_enabled:
            gc.enable()


@lincov.command()
@click.argument("mission", type=click.Path(dir_okay=False))
def check(mission: str) -> None:
    """Validate MISSION and print its summary (exit 1 with diagnostics if invalid)."""
    with _collector_paused():
        m = _load(mission)
        from lincov.analysis.checks import check_outputs

        problems = check_outputs(m)
        if problems:
            _report(SpecError(problems))
            sys.exit(1)
        _print_summary(_stdout(), m)
        _print_layout(m)


@lincov.command()
@click.option("--indent", default=2, show_default=True, help="JSON indentation")
def schema(indent: int) -> None:
    """Print a JSON Schema (draft 2020-12) of the mission language."""
    from lincov.spec.schema import json_schema

    click.echo(json.dumps(json_schema(), indent=indent))


@lincov.command()
def library() -> None:
    """List what the built-in library (`include: [lib:...]`) holds: sensors, bodies, constants."""
    from lincov.spec.reference import library_text

    click.echo(library_text())


@lincov.command()
@click.argument("mission", type=click.Path(dir_okay=False))
@click.option("-o", "--out", "out_dir", default="out", show_default=True, help="output directory")
@click.option("--backend", type=click.Choice(["numpy", "c", "ada"]), default=None,
              help="numpy (reference), c or ada; default: c when a C compiler is found, else numpy")
@click.option("--csv", "csv", is_flag=True, help="also write each plot output's time series as CSV, named after it")
def run(mission: str, out_dir: str, backend: str | None, csv: bool = False) -> None:
    """Run MISSION: writes OUT/results.nc and the output forms, prints final 1-sigma."""
    from pathlib import Path

    import lincov
    from lincov.engine import NumericalError
    m = _load(mission)
    from lincov.analysis.checks import check_outputs

    problems = check_outputs(m)  # before the simulation: a bad output must not cost a run
    if problems:
        _report(SpecError(problems))
        sys.exit(1)
    if backend is None:
        backend = lincov.default_backend()
        if backend == "numpy":
            click.echo("lincov: no C compiler found; running the numpy backend", err=True)
    warm = None
    if backend in ("c", "ada"):  # an unchanged mission skips formulation, generation, compilation
        from lincov.codegen.warm import WarmRun

        warm = WarmRun.prepare(m, backend, _formulate)
        problem = warm.problem
    else:
        problem = _formulate(m)
    from lincov.codegen import BackendError, CodegenError

    console = _stdout()
    from lincov.analysis.progress import DelayedProgress

    with DelayedProgress(f"{problem.name} ({backend})") as bar:  # shown for runs longer than a second
        try:
            result = warm.run(progress=bar) if warm is not None else lincov.run(problem, backend=backend, progress=bar)
        except NumericalError as exc:
            bar.stop()
            click.echo(f"lincov: numerical failure: {exc}", err=True)
            _write_partial(exc.result, Path(out_dir), m.name, backend, problem, csv)
            sys.exit(3)
        except CodegenError as exc:  # a Problem the generator refuses (a number no double holds, ...)
            click.echo(f"lincov: cannot generate the {backend} program: {exc}; the numpy backend may run it "
                       "(--backend numpy)", err=True)
            sys.exit(1)
        except BackendError as exc:
            if exc.exit_code == 3:  # the generated program's PSD check, or a crash by a signal
                bar.stop()
                from lincov.engine.psd import likely_causes

                causes = "".join(f"\n  - {c}" for c in likely_causes(problem)) if exc.result is not None else ""
                click.echo(f"lincov: numerical failure ({backend} backend): {exc.message}"
                           + (f"\nlikely causes:{causes}" if causes else ""), err=True)
                if exc.result is not None:
                    exc.result.mark_incomplete(exc.message + (f"\nlikely causes:{causes}" if causes else ""))
                _write_partial(exc.result, Path(out_dir), m.name, backend, problem, csv)
                sys.exit(3)
            click.echo(f"lincov: the {backend} backend could not run: {exc.message}", err=True)
            sys.exit(1)
    from lincov.analysis.outputs import OutputsError, covariance_tables, write_outputs

    from lincov.results.atomic import RunManifest, clean_stale

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    clean_stale(out)
    manifest = RunManifest(out, mission=m.name, backend=backend)
    manifest.begin()  # the directory is incomplete until finish() below
    from lincov.analysis.outputs import keep_measurement_units

    keep_measurement_units(result, m)  # residual sigma axes of a later lincov plot get units
    written = [result.to_netcdf(out / "results.nc")]
    failed = []
    try:
        written += list(write_outputs(problem, result, out, mission=m))
    except OutputsError as exc:  # every form that could be written was; say which could not
        written += list(getattr(exc, "written", []) or [])
        failed = list(getattr(exc, "failures", []) or [str(exc)])
    if csv:
        from lincov.analysis.outputs import write_csv

        written += write_csv(problem, result, out)
    for text in covariance_tables(problem, result):
        console.print(text, highlight=False)
    console.print(_sigma_table(result, problem))
    from lincov.analysis.run_summary import sensor_summary, summary_table

    sensors = sensor_summary(problem, result)  # due, taken, off, gated out by which constraint
    console.print(summary_table(sensors))
    for w in filter(None, (r.warning() for r in sensors)):
        click.echo(f"lincov: warning: {w}", err=True)
    manifest.finish(written, complete=not failed, reason="; ".join(failed))
    console.print("wrote " + ", ".join(str(p) for p in written) + f" ({manifest.path.name} lists them)")
    if failed:
        for f in failed:
            click.echo(f"lincov: output not written: {f}", err=True)
        sys.exit(1)


def _write_partial(result, out, mission: str = "", backend: str = "", problem=None, csv: bool = False) -> None:
    """Write the results of a run that stopped early (marked incomplete: NetCDF
    attributes and the run manifest) and say so.  With the Problem, the
    per-sensor summary of what was measured before the stop is printed (it reads
    the run's own measurement log), and ``--csv``'s series are written up to it."""
    if result is None:
        return
    from lincov.results.atomic import RunManifest, clean_stale

    out.mkdir(parents=True, exist_ok=True)
    clean_stale(out)
    manifest = RunManifest(out, mission=mission, backend=backend)
    manifest.begin()
    written = [result.to_netcdf(out / "results.nc")]
    if problem is not None and csv:
        from lincov.analysis.outputs import write_csv

        written += write_csv(problem, result, out)
    manifest.finish(written, complete=False, reason=str(result.attrs.get("incomplete_reason", "stopped early")))
    t = result.time
    upto = f"up to t = {t[-1]:g} s (the last good output time)" if t.size else "(no good output time)"
    if problem is not None:
        from lincov.analysis.run_summary import sensor_summary, summary_table

        console = _stdout()
        console.print(f"Measurements before the stop ({upto}):", highlight=False)
        console.print(summary_table(sensor_summary(problem, result)))
    click.echo(f"lincov: INCOMPLETE results {upto} written to {', '.join(str(w) for w in written)}; the results' "
               "attributes complete = 0 and incomplete_reason say why; no plots or tables were written", err=True)


@lincov.command()
@click.argument("mission", type=click.Path(dir_okay=False))
@click.option("--lang", type=click.Choice(["c", "ada"]), default="c", show_default=True)
@click.option("-o", "--out", "out_dir", required=True, help="directory for the generated program")
def codegen(mission: str, lang: str, out_dir: str) -> None:
    """Generate a standalone C or Ada program for MISSION (`make -C OUT` builds OUT/mission)."""
    from lincov import codegen as cg
    m = _load(mission)
    problem = _formulate(m)
    try:
        files = cg.write(problem, out_dir, lang=lang)
    except cg.CodegenError as exc:
        click.echo(f"lincov: cannot generate {lang}: {exc}", err=True)
        sys.exit(1)
    click.echo(f"wrote {len(files) if files else ''} files to {out_dir}; build with: make -C {out_dir}")


def main() -> None:
    """Console-script entry point."""
    try:
        lincov(prog_name="lincov")
    finally:
        if _LIVE_UNTIL_EXIT["set"]:
            gc.freeze()  # the process ends here; only the exit-time collections are spared


if __name__ == "__main__":  # pragma: no cover
    main()
