"""Blocked updates (SEMANTICS "Blocked updates") against the sequential form.

Reference: ``ScalarUpdate``, the sequential scalar update of every form
(itself checked against the dense textbook forms in the engine's update
tests).  The blocked form is the same algorithm with the updates of one time
deferred, so on random PSD covariances and random sparse sensitivities every
entry agrees to 1e-9 relative to sqrt(E_ii E_jj), and every returned s2 to
1e-9 relative, for every form, with consider states and underweighting, and
for any block size (1, a block that ends mid-sequence, one block for all).
"""
from __future__ import annotations

import numpy as np
import pytest

from extended_reference import joseph_extended, precise_measurements
from lincov.engine.updates import BlockedUpdate, ScalarUpdate
from lincov.model.blocking import update_block_size

CASES = [
    ("optimal", 0.0, False),
    ("reduced", 0.0, False),
    ("reduced", 0.3, False),
    ("joseph", 0.0, False),
    ("joseph", 0.25, False),
    ("joseph", 0.0, True),
    ("joseph", 0.25, True),
    ("shepperd", 0.0, False),
    ("shepperd", 0.25, False),
    ("shepperd", 0.0, True),
    ("shepperd", 0.25, True),
]


def _random_problem(rng, n, m):
    A = rng.standard_normal((n, n)) * np.exp(rng.uniform(-4, 4, n))[:, None]  # mixed units
    E = A @ A.T + 1e-3 * np.diag(np.exp(rng.uniform(-8, 8, n)))
    E = 0.5 * (E + E.T)
    updates = []
    for _ in range(m):
        nb = int(rng.integers(1, 6))
        idx = np.sort(rng.choice(n, nb, replace=False))
        b = rng.standard_normal(nb) / np.sqrt(np.diagonal(E)[idx])
        alpha2 = float(rng.uniform(0.05, 2.0))
        updates.append((idx, b, alpha2))
    return E, updates


def _relative(E, ref):
    d = np.sqrt(np.abs(np.diagonal(ref)))
    return np.max(np.abs(E - ref) / np.outer(d, d))


@pytest.mark.parametrize("form,beta,consider", CASES)
@pytest.mark.parametrize("block", [1, 5, 64])
def test_blocked_matches_sequential(form, beta, consider, block):
    rng = np.random.default_rng([CASES.index((form, beta, consider)), block])
    n, m = 30, 41
    E0, updates = _random_problem(rng, n, m)
    mask = np.zeros(n, dtype=bool)
    if consider:
        mask[rng.choice(n, 6, replace=False)] = True
    seq = ScalarUpdate(n, form, beta, mask)
    blk = BlockedUpdate(n, form, beta, mask, block=block)
    Es, Eb = E0.copy(), E0.copy()
    for idx, b, a2 in updates:
        s_ref = seq(Es, idx, b, a2)
        s_blk = blk(Eb, idx, b, a2)
        assert s_blk == pytest.approx(s_ref, rel=1e-9, abs=1e-12 * abs(s_ref))
    blk.flush(Eb)
    assert _relative(Eb, Es) < 1e-9
    assert np.array_equal(Eb, Eb.T)  # every block term is exactly symmetric
    # the updates did something: E moved well beyond rounding
    assert _relative(E0, Es) > 1e-3
    # apply(): the whole time at once (the engine's path), same numbers
    Ea = E0.copy()
    s2 = BlockedUpdate(n, form, beta, mask, block=block).apply(Ea, updates)
    Es2 = E0.copy()
    ref = [seq(Es2, *u) for u in updates]
    assert np.allclose(s2, ref, rtol=1e-9, atol=0.0)
    assert _relative(Ea, Es) < 1e-9
    assert np.array_equal(Ea, Ea.T)


def test_zero_variance_of_known_quantity_is_skipped():
    """k = s2 + alpha2 <= 0 leaves E unchanged in both forms (SEMANTICS edge case)."""
    n = 6
    E = np.diag([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    idx = np.array([0])
    b = np.array([1.0])
    for form in ("optimal", "joseph", "shepperd", "reduced"):
        blk = BlockedUpdate(n, form, 0.0, None, block=4)
        Eb = E.copy()
        assert blk(Eb, idx, b, 0.0) == 0.0
        blk(Eb, np.array([2]), np.array([1.0]), 1.0)
        blk.flush(Eb)
        Es = E.copy()
        seq = ScalarUpdate(n, form)
        seq(Es, idx, b, 0.0)
        seq(Es, np.array([2]), np.array([1.0]), 1.0)
        assert np.allclose(Eb, Es, rtol=1e-12, atol=1e-14)


def test_slice_index_and_block_size_rule():
    rng = np.random.default_rng(7)
    n = 12
    E0, _ = _random_problem(rng, n, 1)
    b = rng.standard_normal(3)
    seq, blk = ScalarUpdate(n, "reduced"), BlockedUpdate(n, "reduced")
    Es, Eb = E0.copy(), E0.copy()
    for a2 in (0.5, 0.1, 2.0):
        seq(Es, slice(3, 6), b, a2)
        blk(Eb, slice(3, 6), b, a2)
    blk.flush(Eb)
    assert _relative(Eb, Es) < 1e-9
    assert [update_block_size(x) for x in (3, 40, 160, 1600)] == [4, 10, 40, 64]


def test_invalid_forms_rejected_like_sequential():
    with pytest.raises(ValueError):
        BlockedUpdate(4, "optimal", 0.1)
    with pytest.raises(ValueError):
        BlockedUpdate(4, "reduced", 0.0, np.array([True, False, False, False]))
    with pytest.raises(ValueError):
        BlockedUpdate(4, "kalman")


def test_symmetric_rank2k_is_the_plain_product_and_exactly_symmetric():
    """Reference: NumPy's ``A' B + B' A``; the BLAS triangle plus its mirror equals it to rounding
    and is bitwise symmetric, for strips that do and do not divide n."""
    from lincov.engine.updates import symmetric_rank2k

    rng = np.random.default_rng(11)
    for n, k, rows in ((7, 3, 256), (50, 9, 16), (123, 20, 40)):
        A, B = rng.standard_normal((k, n)), rng.standard_normal((k, n))
        out = np.full((n, n), np.nan)
        got = symmetric_rank2k(A, B, out, rows=rows)
        ref = A.T @ B + B.T @ A
        assert got is out
        assert np.array_equal(out, out.T)
        assert np.max(np.abs(out - ref)) <= 1e-13 * np.max(np.abs(ref))


@pytest.mark.parametrize("form,beta", [("reduced", 0.0), ("joseph", 0.25), ("shepperd", 0.0)])
def test_rows_with_scratch_match_sequential(form, beta):
    """``apply_rows`` with a scratch array (the engine's path from LEAN_N states on) against the
    sequential ScalarUpdate: the same 1e-9 agreement, exactly symmetric, and the scratch only
    overwritten (E never aliases it)."""
    from lincov.engine.updates import Rows

    rng = np.random.default_rng([5, FORMS_SEEN.index(form)])
    n, m = 40, 57
    E0, updates = _random_problem(rng, n, m)
    Es = E0.copy()
    ref = ScalarUpdate(n, form, beta).apply(Es, updates)
    Eb = E0.copy()
    work = np.full((n, n), np.nan)
    s2 = BlockedUpdate(n, form, beta, block=8).apply_rows(Eb, Rows.from_updates(updates, n), work)
    assert np.allclose(s2, ref, rtol=1e-9, atol=0.0)
    assert _relative(Eb, Es) < 1e-9
    assert np.array_equal(Eb, Eb.T)
    assert _relative(E0, Es) > 1e-3


FORMS_SEEN = ["optimal", "reduced", "joseph", "shepperd"]


@pytest.mark.parametrize("seed", range(4))
def test_kalman_block_with_precise_measurements_against_extended_precision(seed):
    """The Kalman block (no underweighting, ``BlockedUpdate._kalman``) where rounding is amplified:
    a prior 1e4 times the unit-scaled sensitivities meets variances of 1e-6 .. 1e-3, 120 updates
    at one time in blocks of 40.  Reference: the sequential Joseph form in extended precision
    (tests/extended_reference.py).  Measured: the float64 sequential forms are 4e-12 ..
    1.5e-10 from it, this block (``-H'H``, ``H = C^-1 G``) 4e-11 .. 1.9e-10 (the change as
    ``T + T'`` with an explicit ``M^-1`` was 2.2e-8 on seed 1), so 1e-9 bounds every entry
    relative to sqrt(E_ii E_jj), and every s2."""
    from lincov.engine.updates import Rows

    E0, updates = precise_measurements(seed)
    n = E0.shape[0]
    ref, ref_s2 = joseph_extended(E0, updates)
    Eb = E0.copy()
    s2 = BlockedUpdate(n, "reduced", block=40).apply_rows(Eb, Rows.from_updates(updates, n))
    assert _relative(Eb, ref) < 1e-9
    assert np.max(np.abs(s2 - ref_s2) / np.abs(ref_s2)) < 1e-9
    assert np.array_equal(Eb, Eb.T)
