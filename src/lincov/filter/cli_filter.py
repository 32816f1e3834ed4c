"""``lincov filter`` and ``lincov filter-check`` (issue 17; docs/FILTER.md)."""
from __future__ import annotations

import sys
from pathlib import Path

import click


def _problem(mission: str):
    from lincov.model.formulate import formulate
    from lincov.spec.diagnostics import SpecError
    from lincov.spec.load import load

    try:
        obj = click.get_current_context().find_root().obj or {}
        m = load(mission, allow_roots=obj.get("allow_roots", ()))
        return m, formulate(m)
    except SpecError as exc:
        _diagnostics(exc)


def _diagnostics(exc) -> None:
    for d in exc.diagnostics:
        click.echo(str(d), err=True)
    n = len(exc.diagnostics)
    click.echo(f"{n} error{'s' if n != 1 else ''}", err=True)
    sys.exit(1)


def _refuse(mission, exc, what: str) -> None:
    """A CodegenError: a diagnostic at the platform it names (FILE:LINE:COL), else one line; exit 1."""
    from lincov.filter.generate import Unsupported
    from lincov.spec.diagnostics import Diagnostic, SpecError

    if isinstance(exc, Unsupported) and exc.name in mission.platforms:
        _diagnostics(SpecError([Diagnostic(mission.platforms[exc.name].span, str(exc))]))
    click.echo(f"lincov: cannot {what}: {exc}", err=True)
    sys.exit(1)


def _platform(problem, platform: str | None) -> None:
    owners = sorted({g.owner for g in problem.groups})
    if platform is not None and platform not in owners:
        raise click.BadParameter(f"no platform {platform!r} with error states (platforms: {', '.join(owners)})",
                                 param_hint="--platform")


@click.command("filter")
@click.argument("mission", type=click.Path(exists=True, dir_okay=False))
@click.option("--lang", type=click.Choice(["c"]), default="c", show_default=True)
@click.option("-o", "--out", "out_dir", required=True, help="directory for the filter library")
@click.option("--platform", default=None, help="the navigating platform (default: the first vehicle or orbiter)")
def filter_command(mission: str, lang: str, out_dir: str, platform: str | None) -> None:
    """Generate MISSION's navigation filter: a C99 extended Kalman filter library (`make -C OUT`)."""
    from lincov.codegen.model import CodegenError
    from lincov.filter.generate import generate

    m, problem = _problem(mission)
    _platform(problem, platform)
    try:
        src = generate(problem, platform)
    except CodegenError as exc:
        _refuse(m, exc, "generate the filter")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for name, text in src.files.items():
        (out / name).write_text(text)
    click.echo(f"wrote {len(src.files)} files to {out_dir} (navigating platform {src.platform}, "
               f"{src.n} states); build with: make -C {out_dir}")


@click.command("filter-check")
@click.argument("mission", type=click.Path(exists=True, dir_okay=False))
@click.option("-n", "--runs", "runs", type=click.IntRange(min=2), required=True, help="number of truth runs")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0), help="random seed")
@click.option("--platform", default=None, help="the navigating platform (default: the first vehicle or orbiter)")
@click.option("-o", "--out", "out_dir", default="out", show_default=True, help="directory for the plot")
def filter_check_command(mission: str, runs: int, seed: int, platform: str | None, out_dir: str) -> None:
    """Check the generated filter against simulated truths: sigma ratios and NEES; exit 4 when inconsistent."""
    from rich.console import Console
    from rich.table import Table

    from lincov.codegen.build import BackendError
    from lincov.codegen.model import CodegenError
    from lincov.engine import NumericalError
    from lincov.filter.check import filter_check, plot, table

    m, problem = _problem(mission)
    _platform(problem, platform)
    try:
        fc = filter_check(problem, runs=runs, seed=seed, platform=platform)
    except CodegenError as exc:
        _refuse(m, exc, "generate the filter")
    except BackendError as exc:
        click.echo(f"lincov: {exc}", err=True)
        sys.exit(3)
    except NumericalError as exc:
        click.echo(f"lincov: numerical failure: {exc}", err=True)
        sys.exit(3)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    png = plot(fc, out / "filter_check.png")
    console = Console(file=sys.stdout, highlight=False, soft_wrap=True, markup=False,
                      width=None if sys.stdout.isatty() else 200)
    t = Table(title=f"{problem.name}: filter-check, {runs} runs (seed {seed})")
    for h in ("t (s)", "mean NEES", "NEES band lo", "NEES band hi", "min sigma ratio", "max sigma ratio"):
        t.add_column(h, justify="right")
    for row in table(fc):
        t.add_row(f"{row[0]:g}", *(f"{v:.4g}" for v in row[1:]))
    console.print(t)
    console.print(fc.summary(), style="bold green" if fc.passed else "bold red")
    console.print(f"wrote {png}")
    if not fc.passed:
        sys.exit(4)
