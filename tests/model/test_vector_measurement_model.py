"""A decorrelated vector measurement carries its decorrelated model h'_k =
(L^-1 h)_k (``Measurement.model``, read by lincov.filter): its derivative with
respect to the error states (central differences here, numpy) is the
component's sensitivity, and at zero errors it is L^-1 applied to the nominal
host.r, with L of R = L D L' factored here by numpy's Cholesky (L_chol =
L D^1/2)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import lincov
from lincov.model.problem import state_symbol

ROOT = Path(__file__).resolve().parents[2]
GOOD = ROOT / "tests" / "missions" / "good" / "vector_measurement.yaml"
R_FIX = 100.0 * np.array([[1, 0.4, 0], [0.4, 1, 0.4], [0, 0.4, 1]])


def test_decorrelated_models_match_their_sensitivities():
    p = lincov.formulate(lincov.load(GOOD))
    fix = [m for m in p.measurements if m.sensor.startswith("sat1.fix")]
    rng = np.random.default_rng(7)
    signals = {s.symbol: rng.uniform(-7e6, 7e6) for s in p.signals}
    bias = p.indices("sat1.fix.bias")
    x = {state_symbol(i): rng.uniform(-5, 5) for i in bias}
    r = np.array([signals[sp.Symbol(f"sat1.r[{k}]", real=True)] for k in range(3)])
    C = np.linalg.cholesky(R_FIX)
    Lunit = C / np.diag(C)  # unit lower triangular L of R = L D L'
    expected = np.linalg.solve(Lunit, r + np.array([x[state_symbol(i)] for i in bias]))
    for k, m in enumerate(fix):
        h = sp.sympify(m.model).xreplace(signals)
        assert float(h.xreplace(x)) == pytest.approx(expected[k], rel=1e-12)
        b = dict(m.sensitivity)
        for i in bias:  # d h'_k / d bias_i: the bias enters h exactly as the position does
            d = float(sp.diff(h, state_symbol(i)).xreplace(x))
            assert abs(d - float(sp.sympify(b.get(i, 0)))) <= 1e-12

