"""Issue 10, denial of service and out-of-range numbers: a small file cannot
make the loader do exponential or quadratic work, and a number no double
holds is a diagnostic at its line, never an internal error.  (Speed itself is
measured by make bench; these tests count work, not seconds.)"""
from __future__ import annotations

import pytest

import lincov
from lincov.spec import diagnostics
from lincov.spec.diagnostics import Report, SpecError
from lincov.spec.source import ALIAS_BUDGET, YMap, YSeq, parse_yaml

from hostile import BASE


def _count(node) -> int:
    if isinstance(node, YMap):
        return 1 + sum(_count(k) + _count(v) for k, v in node.entries)
    if isinstance(node, YSeq):
        return 1 + sum(_count(i) for i in node.items)
    return 1


def _bomb(levels: int = 9, fan: int = 9) -> str:
    """The billion-laughs shape: each level lists the previous one ``fan`` times
    (9 levels of 9: 9^9 = 387 million nodes from about 300 bytes)."""
    names = [chr(ord("a") + k) for k in range(levels)]
    text = f"{names[0]}: &{names[0]} [" + ", ".join(["x"] * fan) + "]\n"
    for prev, cur in zip(names, names[1:]):
        text += f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * fan) + "]\n"
    return text


def test_an_alias_bomb_is_one_diagnostic_and_expands_within_the_budget():
    text = _bomb()
    assert len(text) < 400
    report = Report()
    tree = parse_yaml(text, "bomb.yaml", report)
    assert [d.message for d in report.items] == [f"YAML aliases of &b expand to more than {ALIAS_BUDGET} nodes"] or (
        len(report.items) == 1 and "expand to more than" in report.items[0].message), report.items
    assert _count(tree) <= 2 * ALIAS_BUDGET + 100


def test_small_aliases_still_work():
    report = Report()
    tree = parse_yaml("a: &a [1, 2, 3]\nb: *a\nc: *a\n", "ok.yaml", report)
    assert not report.items
    assert [i.value for i in tree.get("c").items] == [1, 2, 3]


def test_a_recursive_alias_is_a_diagnostic():
    report = Report()
    parse_yaml("a: &a [1, *a]\n", "rec.yaml", report)
    assert len(report.items) >= 1


def test_repeated_keys_are_reported_with_linear_work(monkeypatch):
    """10,000 repeats of one key: one diagnostic each, and each diagnostic is
    compared with a handful of others (hash collisions), not with all before it."""
    n = 10_000
    compared = [0]
    eq = diagnostics.Diagnostic.__eq__

    def counting(self, other):
        compared[0] += 1
        return eq(self, other)

    monkeypatch.setattr(diagnostics.Diagnostic, "__eq__", counting)
    report = Report()
    parse_yaml("name: x\n" * (n + 1), "dups.yaml", report)
    assert len(report.items) == n
    assert compared[0] < 3 * n


BIG = "9" * 400


def _errors_of_edited(tmp_path, old: str, new: str) -> tuple[object, list[str]]:
    """The diagnostics of the base mission with ``old`` replaced by ``new``."""
    text = BASE.read_text()
    assert old in text
    path = tmp_path / "m.yaml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(SpecError) as exc:
        lincov.load(path)
    return path, [str(d) for d in exc.value.diagnostics]


@pytest.mark.parametrize("old,new,line", [
    ("sat1.r: 100 m", f"sat1.r: {BIG} m", 65),
    ("sat1.r: 100 m", f"sat1.r: {BIG}", 65),
    ("step: 10 s", f"step: {BIG}", 60),
    ("e: 0.001", f"e: {BIG}", 40),
    ("e: 0.001", "e: 1e400", 40),
    ("sigma: 3 m,", f"sigma: {BIG} m,", 33),
    ("variance: sigma^2", f"variance: {BIG} * sigma^2", 28),
    ("sat1.r: 100 m", "sat1.r: 1e160 m", 65),  # its variance, 1e320, is no double
])
def test_numbers_no_double_holds_are_out_of_range_at_their_line(tmp_path, old, new, line):
    path, errors = _errors_of_edited(tmp_path, old, new)
    assert len(errors) == 1, errors
    assert errors[0].startswith(f"{path}:{line}:") and "out of range" in errors[0], errors[0]
    assert len(errors[0]) < 400  # the 400 digits are shortened


@pytest.mark.parametrize("old,new", [
    ("initial: {clock_bias: 1e-6 s, delay_bias: 1e-8 s}", "initial: {clock_bias: 1e300 s, delay_bias: 1e-8 s}"),
    ("markov: {tau: tau_drift, sigma: 1e-9}", "markov: {tau: tau_drift, sigma: 1e300}"),
])
def test_a_default_sigma_whose_square_overflows_is_a_diagnostic(tmp_path, old, new):
    _, errors = _errors_of_edited(tmp_path, old, new)
    # one per state that takes the default: both platforms carry this radio implementation
    assert len(errors) == 2 and all("default initial sigma" in e and "out of range" in e for e in errors), errors
    assert "'sat1.radio." in errors[0] and "'station.radio." in errors[1]
