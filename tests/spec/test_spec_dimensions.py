"""Dimensional analysis of expressions and the signs known at load (issue 11 section 2).

References: the units rules of docs/EXPRESSIONS.md "Units" applied by hand (m * m
= m^2, (m/s)^2/s = m^2/s^3, rad dimensionless so rad/s ~ 1/s; 1 deg = pi/180 rad);
offsets counted by hand in each text.  Mission variants start from the
bad-mission corpus base (tests/missions/bad/rate_units.yaml with the rate fixed).
"""
from __future__ import annotations

import math
from pathlib import Path

import pytest

import lincov
from lincov import expr as X
from lincov.spec import dimensions as D
from lincov.spec import quantities as Q
from lincov.spec.diagnostics import Report
from lincov.spec.source import YMap, parse_yaml

BAD = Path(__file__).resolve().parents[1] / "missions" / "bad"
MODEL = Path(__file__).resolve().parents[1] / "model" / "missions"

ENV = D.Units({"x": "m", "y": "m", "t": "s", "v": "m/s", "r": "m", "w": "rad/s", "k": "1",
               "q": "m^2/s^3", "sig": "m", "bias": "s"},
              {"dcm": lambda node: D.DIMENSIONLESS})


def units(text: str):
    return D.infer(X.parse(text), ENV, text)


@pytest.mark.parametrize("text, expected", [
    ("x + y", "m"),
    ("x * y", "m^2"),
    ("x / t", "m/s"),
    ("x^2 / t", "m^2/s"),
    ("sqrt(x * y)", "m"),
    ("x^(1/2)", "m^0.5"),
    ("x^-1", "1/m"),
    ("norm(r) - x", "m"),
    ("dot(r, v)", "m^2/s"),
    ("cross(r, v)", "m^2/s"),
    ("cross(r)", "m"),
    ("unit(r)", "1"),
    ("sin(x / y) * t", "s"),
    ("exp(-t / 100)", "1"),       # a number divides a time: free, so exp() is satisfied
    ("abs(x) + norm(r)", "m"),
    ("min(x, y, 3)", "m"),
    ("if(x > 0, x, 2)", "m"),
    ("dcm(inertial, body(host)) * r", "m"),
    ("[x, 0, y]", "m"),
    ("w * t", "1"),               # rad/s * s: an angle, dimensionless
    ("atan2(x, y)", "1"),
])
def test_units_of_an_expression(text, expected):
    u = units(text)
    assert D.same(u, D.si(expected)), (D.show(u), expected)


@pytest.mark.parametrize("text", ["2", "2 * x", "1e-6 * x * sig^2", "x * 7e6", "(x / 7e6)^2"])
def test_a_product_with_a_number_is_free(text):
    assert units(text) is None


@pytest.mark.parametrize("text, message, offset", [
    ("norm(r) + bias", "cannot add m 'norm(r)' and s 'bias'", 8),
    ("x - t", "cannot subtract s 't' from m 'x'", 2),
    ("x < t", "'<' compares m 'x' and s 't'", 2),
    ("sin(x)", "sin() takes a dimensionless argument (got m 'x')", 4),
    ("exp(t)", "exp() takes a dimensionless argument (got s 't')", 4),
    ("k^x", "an exponent must be dimensionless (got m 'x')", 1),
    ("x^k", "a quantity with units (m 'x') can only be raised to a constant power (got 'k')", 1),
    ("[x, t, 0]", "the components of a vector have one unit, got m 'x' and s 't'", 4),
    ("min(x, t)", "min() takes values of the same units, got m 'x' and s 't'", 7),
    ("atan2(x, t)", "atan2() takes two values of the same units, got m 'x' and s 't'", 9),
    ("if(x > 0, x, t)", "if() chooses between values of the same units, got m 'x' and s 't'", 13),
    ("x > 0 and t < x", "'<' compares s 't' and m 'x'", 12),
])
def test_a_mismatch_names_both_units_and_points_at_the_operator(text, message, offset):
    with pytest.raises(X.ExprError) as info:
        units(text)
    assert info.value.message == message
    assert info.value.offset == offset


def _base() -> str:
    return (BAD / "rate_units.yaml").read_text().replace("rate: drift * sigma", "rate: drift")


def _load(tmp_path, text):
    path = tmp_path / "m.yaml"
    path.write_text(text)
    (tmp_path / "atlantis_pv.csv").write_text((BAD / "atlantis_pv.csv").read_text())
    return lincov.load(path)


def _diagnostics(tmp_path, text):
    with pytest.raises(lincov.SpecError) as info:
        _load(tmp_path, text)
    return [d.message for d in info.value.diagnostics]


def test_the_corpus_base_loads(tmp_path):
    _load(tmp_path, _base())


def test_the_issue_measurement_metres_plus_seconds(tmp_path):
    # issue 11: norm(other.r - host.r) + clock_bias passed; two_way_range's own clock_bias is in s
    text = _base().replace("    measurement: host.r[0] + bias + offset",
                           "    measurement: host.r[0] + bias + offset + t")
    (msg,) = _diagnostics(tmp_path, text)
    assert msg == "measurement: cannot add m 'host.r[0] + bias + offset' and s 't'"


def test_variance_of_a_measurement_given_by_its_sensitivity_alone(tmp_path):
    # sensitivity to host.dr is unit(host.r) (dimensionless): the measurement is in m, the variance m^2
    text = _base().replace("    measurement: host.r[0] + bias + offset\n",
                           "    sensitivity: {host.dr: unit(host.r), bias: 1, offset: 1}\n")
    _load(tmp_path, text)
    (msg,) = _diagnostics(tmp_path, text.replace("variance: sigma^2\n    implementations:\n      basic:\n        parameters: {sigma: 10 m}",
                                                 "variance: sigma\n    implementations:\n      basic:\n        parameters: {sigma: 10 m}"))
    assert msg == "variance must be in m^2, the square of the measurement's units (got m: 'sigma')"


def test_a_noise_expression_may_start_with_a_number(tmp_path):
    # issue 11 section 3: "2 * q * (norm(host.r)/7e6)^2" was refused as a malformed quantity,
    # the same written "q * 2 * ..." accepted.  Both are expressions of the same value.
    base = _base().replace("      sigma: {units: m}\n    error_terms:\n      bias:",
                           "      sigma: {units: m}\n      q: {units: m^2/s^3}\n    error_terms:\n      bias:")
    base = base.replace("parameters: {sigma: 10 m}\n        initial: {drift",
                        "parameters: {sigma: 10 m, q: 1e-6 m^2/s^3}\n        initial: {drift")
    texts = {}
    for noise in ("2 * q * (norm(host.r)/7e6)^2", "q * 2 * (norm(host.r)/7e6)^2"):
        m = _load(tmp_path, base.replace("random_walk: {noise: 1e-6 m^2/s^3}", f'random_walk: {{noise: "{noise}"}}'))
        texts[noise] = m.sensors["fix"].error_terms["drift"].noise.text
    assert list(texts.values()) == list(texts)
    # and a number-and-units string is still a quantity, checked for its dimension
    msgs = _diagnostics(tmp_path, base.replace("random_walk: {noise: 1e-6 m^2/s^3}", "random_walk: {noise: 1e-6 m^2/s}"))
    assert msgs == ["random_walk noise of 'drift': expected a quantity in (m/s)^2/s (velocity noise intensity), "
                    "got '1e-6 m^2/s' ([length] ** 2 / [time])"]


def test_signs_name_the_implementation(tmp_path):
    # sigma^2 with sigma = 10 m is 100 m^2: -sigma^2 is -100 m^2 with implementation 'basic'
    (msg,) = _diagnostics(tmp_path, _base().replace("    variance: sigma^2\n    implementations:\n      basic:\n        parameters: {sigma: 10 m}",
                                                    "    variance: -sigma^2\n    implementations:\n      basic:\n        parameters: {sigma: 10 m}"))
    assert msg == "variance must not be negative (got -100 m^2 with implementation 'basic')"


def test_a_variance_of_the_trajectory_is_not_judged_at_load(tmp_path):
    # its sign is known only over the run (tests/engine/test_engine_variance.py)
    _load(tmp_path, _base().replace("    variance: sigma^2\n    implementations:\n      basic:\n        parameters: {sigma: 10 m}",
                                    "    variance: sigma^2 * (norm(host.r) - 6.5e6) / 1e6\n    implementations:\n      basic:\n        parameters: {sigma: 10 m}"))


def test_a_phase_step_longer_than_the_run(tmp_path):
    text = _base().replace("  step: 1 s\n", "  phases: [{until: 5 min, step: 1 s}, {until: end, step: 11 min}]\n")
    (msg,) = _diagnostics(tmp_path, text)
    assert msg == "phase 2 step is longer than the run (got 660 s; the run lasts 600 s)"
    # a phase step longer than its phase (not the run) is one shortened step: allowed
    _load(tmp_path, _base().replace("  step: 1 s\n", "  phases: [{until: 5 min, step: 1 s}, {until: end, step: 8 min}]\n"))


def _node(text: str):
    tree = parse_yaml(f"v: {text}\n", "t.yaml", Report())
    assert isinstance(tree, YMap)
    return tree.get("v")


@pytest.mark.parametrize("text", ["51.6", '"51.6"', "-0.5"])
def test_a_bare_number_for_an_angle_is_refused(text):
    r = Report()
    assert Q.quantity(_node(text), "rad", r, "i") is None
    (d,) = r.items
    assert d.message == f"i: a bare number where an angle is expected (got {text.strip(chr(34))})"
    v = float(text.strip('"'))
    assert d.hint.startswith(f"write the unit: '{text.strip(chr(34))} deg' or '{math.radians(v):.3g} rad'")


@pytest.mark.parametrize("text, value", [("0", 0.0), ("51.6 deg", math.radians(51.6)), ("0.9 rad", 0.9)])
def test_angles_with_units_and_zero(text, value):
    r = Report()
    assert Q.quantity(_node(text), "rad", r, "i") == pytest.approx(value, rel=1e-15)
    assert not r.items


def test_a_bare_number_is_still_si_where_no_angle_is_expected():
    r = Report()
    assert Q.quantity(_node("51.6"), "s", r, "t") == 51.6
    assert not r.items


def test_a_vector_of_bare_angles_is_refused():
    r = Report()
    assert Q.vector(_node('"[1e-5, 2e-5, 0]"'), "rad", r, "initial sigma of 'misalignment'") is None
    (d,) = r.items
    assert d.message == "initial sigma of 'misalignment': bare numbers where angles are expected (got '[1e-5, 2e-5, 0]')"
    r = Report()
    assert Q.vector(_node('"[1, 2, 0] deg"'), "rad", r) == pytest.approx(tuple(math.radians(x) for x in (1, 2, 0)))
    assert Q.vector(_node('"[0, 0, 0]"'), "rad", r) == (0.0, 0.0, 0.0)
    assert Q.vector(_node("[1 deg, 2 deg, 0]"), "rad", r) == pytest.approx((math.radians(1), math.radians(2), 0.0))
    assert not r.items


def test_an_invalid_constant_is_one_diagnostic(tmp_path):
    # the constant is reported where it is written; its uses are not "unknown name" again
    text = _base().replace("  k_gain: 2.0\n", "  k_gain: 2.0 m/ss\n").replace(
        "    measurement: host.r[0] + bias + offset", "    measurement: host.r[0] + bias + offset * k_gain")
    assert _diagnostics(tmp_path, text) == ["constant 'k_gain': cannot read '2.0 m/ss' as a quantity"]


def test_odd_units_text():
    # "1e-6" is a number pint reads as a dimensionless quantity; unreadable text is free, never a crash
    assert D.show(D.si("1e-6")) == "dimensionless"
    assert D.si("s^2/s") == D.si("s")
    assert D.si("?!") is None
    assert D.show(D.si("ppm")) == "dimensionless"
    assert D.phrase(D.si("1")) == "dimensionless" and D.phrase(D.si("km")) == "in m"
