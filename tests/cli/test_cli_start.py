"""The command line starts lean (issue 12, "Lean and quick"; docs/STARTUP.md):
`lincov --help` imports none of the heavy libraries and `lincov check` none of
the plotting, dataset or SciPy ones; check reads the parser tables and the
library's parsed trees instead of working them out, and pauses the garbage
collector.  What is imported and done is checked, not how long it takes."""
from __future__ import annotations

import importlib
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

from lincov.cli import _Group

ROOT = Path(__file__).parents[2]
HEAVY = {"sympy", "pint", "matplotlib", "xarray", "pandas", "scipy", "starlette", "uvicorn", "lark", "dask"}


def _imported(*argv: str) -> set[str]:
    code = ("import sys\nfrom lincov.cli import main\nsys.argv = ['lincov', *sys.argv[1:]]\n"
            "try:\n    main()\nexcept SystemExit:\n    pass\n"
            "print('MODULES', ' '.join(sorted({m.split('.')[0] for m in sys.modules})))")
    out = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, cwd=ROOT).stdout
    line = [ln for ln in out.splitlines() if ln.startswith("MODULES ")][-1]
    return set(line.split()[1:])


SHUTTLE = ROOT / "examples" / "shuttle" / "mission.yaml"  # the README's example (make demo)


def test_help_imports_no_heavy_library():
    assert not (_imported("--help") & (HEAVY | {"rich", "difflib"}))  # rich where a table is printed, difflib for a hint


def test_check_imports_no_plotting_or_dataset_library():
    mods = _imported("check", str(SHUTTLE))
    assert "sympy" in mods  # it does formulate
    # dask and scipy are installed here (`studies` and `test` dependencies) and pint would
    # import them: lincov keeps them out
    assert importlib.util.find_spec("dask") is not None and importlib.util.find_spec("scipy") is not None
    assert not (mods & {"matplotlib", "xarray", "pandas", "starlette", "dask", "scipy"})


def test_check_reads_the_parser_tables_and_parses_only_the_mission_file():
    # what `lincov check` of the example reads from the package rather than works out
    code = ("import sys\nimport lincov.spec.source as S\nparsed = []\nreal = S.parse_yaml\n"
            "def parse(text, shown, report):\n    parsed.append(shown)\n    return real(text, shown, report)\n"
            "S.parse_yaml = parse\nfrom lincov.cli import main\nsys.argv = ['lincov', *sys.argv[1:]]\n"
            "try:\n    main()\nexcept SystemExit:\n    pass\n"
            "import lincov.expr.grammar as G\nprint('PARSED', G.PARSER_SOURCE, *parsed)\n"
            "print('MASKED', 'numpy.ma' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, "check", str(SHUTTLE)], capture_output=True, text=True, cwd=ROOT)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("PARSED ")]
    assert line, out.stderr
    assert line[-1].split()[1:] == ["tables", str(SHUTTLE)]  # the includes and the catalog were parsed ahead
    assert "MASKED False" in out.stdout  # numpy's masked arrays (imported by numpy.median) are not needed


def test_check_pauses_the_collector_and_restores_it():
    import gc

    from click.testing import CliRunner

    import lincov.cli as C

    seen = []
    real = C._print_layout

    def layout(mission):
        seen.append(gc.isenabled())
        return real(mission)

    assert gc.isenabled()
    C._print_layout = layout
    try:
        result = CliRunner().invoke(C.lincov, ["check", str(SHUTTLE)])
    finally:
        C._print_layout = real
    assert result.exit_code == 0, result.output
    assert seen == [False] and gc.isenabled()
    bad = CliRunner().invoke(C.lincov, ["check", str(ROOT / "tests" / "missions" / "bad" / "output_folded.yaml")])
    assert bad.exit_code == 1 and gc.isenabled()  # also after an invalid mission


def test_dask_still_imports_after_pint_was_kept_from_it():
    code = ("import lincov.spec.quantities, sys\nassert 'dask' not in sys.modules\n"
            "import dask.array as da\nprint(int(da.ones(3).sum().compute()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.stdout.strip() == "3", out.stderr


def test_scipy_still_imports_after_pint_was_kept_from_it():
    # reference: scipy.linalg.det of diag(2, 3) is 6; pint itself runs without SciPy
    code = ("import lincov.spec.quantities as Q, sys\nassert 'scipy' not in sys.modules\n"
            "import pint.compat, scipy.linalg, numpy as np\nassert not pint.compat.HAS_SCIPY\n"
            "print(round(float(scipy.linalg.det(np.diag([2.0, 3.0])))), Q._to_si('1 km', 'm'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.stdout.split() == ["6", "1000.0"], out.stderr


@pytest.mark.parametrize("name", sorted(_Group.LAZY))
def test_the_kept_help_of_each_lazy_command_is_its_own(name):
    module, attr = _Group.LAZY[name]
    command = getattr(importlib.import_module(module), attr)
    assert _Group.SHORT_HELP[name] == command.help.split("\n\n")[0].strip()
