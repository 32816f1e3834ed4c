"""A case where rounding is amplified, and its reference in extended precision, shared by the
numpy engine's and the generated programs' blocked-update tests (tests/engine/test_blocked_updates.py,
tests/codegen/test_codegen_statements.py)."""
from __future__ import annotations

import numpy as np


def precise_measurements(seed: int, n: int = 30, m: int = 120):
    """E0 and ``m`` updates ``(idx, b, alpha2)`` at one time: a prior 1e4 times the unit-scaled
    sensitivities (``b`` scaled by ``1/sqrt(E0_ii)``) meets variances of 1e-6 .. 1e-3."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) * np.exp(rng.uniform(-3, 3, n))[:, None]
    E0 = 1e4 * (A @ A.T) + np.diag(np.exp(rng.uniform(-2, 2, n)))
    E0 = 0.5 * (E0 + E0.T)
    updates = []
    for _ in range(m):
        nb = int(rng.integers(1, 6))
        idx = np.sort(rng.choice(n, nb, replace=False))
        b = rng.standard_normal(nb) / np.sqrt(np.diagonal(E0)[idx])
        updates.append((idx, b, float(10 ** rng.uniform(-6, -3))))
    return E0, updates


def joseph_extended(E, updates):
    """The sequential Joseph form (thesis 2.3.2) in extended precision (np.longdouble), dense:
    E after ``updates`` and each update's s2, as float64."""
    E = np.asarray(E, dtype=np.longdouble)
    n = E.shape[0]
    s2s = []
    for idx, b, a in updates:
        bb = np.zeros(n, dtype=np.longdouble)
        bb[idx] = b
        U = E @ bb
        s2 = bb @ U
        w = U / (s2 + a)
        A = np.eye(n, dtype=np.longdouble) - np.outer(w, bb)
        E = A @ E @ A.T + a * np.outer(w, w)
        E = (E + E.T) / 2
        s2s.append(s2)
    return E.astype(float), np.asarray(s2s, dtype=float)
