"""``lincov sweep`` (issue 15; docs/STUDIES.md).

``lincov sweep MISSION --set PATH=V1,V2,... [--set ...] [--grid | --zip]
[--sweep FILE] [--metric EXPR ...] [--backend numpy|c|ada] [--scheduler
ADDRESS] -o DIR``: every case is a full run (lincov.studies.sweep); DIR gets
``cases/<id>.nc`` (and the case's mission text, ``cases/<id>.yaml``),
``summary.nc``, ``summary.csv`` and a plot per metric.  A rerun skips the
cases already done.  Exit 0 when every case ran, 1 when a case failed (each
is reported with its diagnostics) or the sweep is invalid, 2 usage.
"""
from __future__ import annotations

import sys
from pathlib import Path

import click


def _fail(lines) -> None:
    for line in lines:
        click.echo(line, err=True)
    sys.exit(1)


@click.command("sweep")
@click.argument("mission", required=False, type=click.Path(dir_okay=False))
@click.option("--set", "sets", multiple=True, metavar="PATH=V1,V2,...",
              help="a mission value (dotted YAML path, list items by index) and the values it takes, "
                   "units included (repeatable)")
@click.option("--grid/--zip", "grid", default=True, help="several --set: every combination (default), or zipped lists")
@click.option("--sweep", "sweep_file", type=click.Path(exists=True, dir_okay=False), default=None,
              help="a sweep file (ranges, log spaces, seeded random samples; docs/STUDIES.md)")
@click.option("--metric", "metrics", multiple=True, metavar="EXPR",
              help="an output expression per case: its final value, or max(...)/min(...)/mean(...)/rms(...) "
                   "over the run (repeatable)")
@click.option("--backend", type=click.Choice(["numpy", "c", "ada"]), default=None,
              help="backend of every case (default numpy)")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Dask scheduler address (tcp://host:port); default: local processes")
@click.option("-o", "--out", "out_dir", required=True, help="output directory")
def sweep_command(mission, sets, grid, sweep_file, metrics, backend, scheduler, out_dir) -> None:
    """Run MISSION once per case of a parameter sweep; a summary table and plots of the metrics."""
    from lincov.studies.sweep import Sweep, SweepError, load_sweep_file, parse_set

    try:
        if sweep_file:
            sw = load_sweep_file(sweep_file, mission)
            sw.parameters += [parse_set(s) for s in sets]
            if not grid:
                sw.mode = "zip"
        else:
            if not mission:
                raise click.UsageError("give MISSION (or a sweep file that names it, --sweep FILE)")
            if not sets:
                raise click.UsageError("give at least one --set PATH=V1,V2,... (or --sweep FILE)")
            sw = Sweep(Path(mission), [parse_set(s) for s in sets], "grid" if grid else "zip")
        sw.metrics = list(sw.metrics) + list(metrics)
        if backend:
            sw.backend = backend
        if not Path(sw.mission).is_file():
            raise SweepError([f"lincov: no mission file {sw.mission}"])
        sw.cases()  # a zip of unequal lengths, a repeated path: before anything runs
        from lincov.analysis.sweep import check_syntax

        bad = check_syntax(sw.metrics)
        if bad:
            raise SweepError(bad)
        from lincov.studies.sweep import check_paths

        check_paths(Path(sw.mission), sw.parameters)
    except SweepError as exc:
        _fail(exc.diagnostics)
    run_it(sw, out_dir, scheduler)


def _allow_roots():
    ctx = click.get_current_context().find_root()
    return tuple((ctx.obj or {}).get("allow_roots", ()))


def run_it(sw, out_dir, scheduler) -> None:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from lincov.analysis.sweep import plots, summary, write_summary
    from lincov.studies.sweep import SweepError, run_sweep

    cases = sw.cases()
    out = Path(out_dir)
    failures = []
    with Progress(TextColumn("[bold]sweep[/bold]"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("{task.fields[note]}"), TimeElapsedColumn(), TimeRemainingColumn(),
                  console=Console(file=sys.stderr), transient=True) as bar:
        task = bar.add_task("cases", total=len(cases), note="")

        def seen(outcome) -> None:
            if not outcome.ok:
                failures.append(outcome)
                bar.console.print("\n".join(outcome.messages), markup=False, highlight=False)
            bar.update(task, advance=1, note=f"{len(failures)} failed" if failures else "")

        try:
            outcomes = run_sweep(sw, out, scheduler=scheduler, allow_roots=_allow_roots(), on_outcome=seen)
        except SweepError as exc:
            _fail(exc.diagnostics)
        except (OSError, TimeoutError) as exc:
            if scheduler is None:
                raise
            raise click.BadParameter(f"cannot reach the Dask scheduler {scheduler} ({exc})",
                                     param_hint="--scheduler") from None
    ds, problems = summary(sw.parameters, outcomes, sw.metrics)
    written = write_summary(ds, out)
    if sw.metrics and any(o.ok for o in outcomes):
        written += plots(ds, out, sw.mode)
    ran = sum(o.status == "ok" for o in outcomes)
    kept = sum(o.status == "skipped" for o in outcomes)
    click.echo(f"{len(outcomes)} cases: {ran} run, {kept} already done, {len(failures)} failed; "
               f"results in {out / 'cases'}")
    click.echo("wrote " + ", ".join(str(p) for p in written))
    for line in dict.fromkeys(problems):
        click.echo(f"lincov: {line}", err=True)
    if failures or problems:
        sys.exit(1)
