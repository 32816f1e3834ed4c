"""The C runtime's kernels of the blocked update (codegen/runtime/c/rank_k.c, block_rows.c)
compiled by themselves and held to references that add the same terms in the same order, so the
comparison is bit for bit:

* ``rank_k_rows``: A[i][j] += sum_l G[l][i] M[l][j] on the upper triangle (i0 <= i <= j < n), the
  terms added one at a time, l = 0, 1, ..., as ``S += outer(G[l], M[l])`` does in NumPy (one
  rounded product and one rounded sum per term and entry, no fused multiply-add: the build flags
  below keep contraction off).  t = 1 (M = -G) and t = 2 must leave the lower triangle the exact
  mirror image of the upper one; t = 0 must not touch the rows above i0 nor the lower triangle
  outside the diagonal squares.
* ``rows_times`` and ``rows_combine``: sums of scaled rows, in order, from 0 (``rows_combine``
  with a lower-triangular C too, each row's sum stopping at its diagonal).

Sizes cover n below one group of 8, around the tile width of 32 and not multiples of 8; each
kernel is built twice, with GNU C's vector types (-march=native) and with the plain C99 loops
(-mno-avx), which must agree bit for bit."""
from __future__ import annotations

import platform
import subprocess

import numpy as np
import pytest

from codegen_support import needs_cc
from lincov.codegen.runtime_files import runtime_source

NS = (5, 8, 13, 32, 37, 64, 101)

HARNESS = r"""
#include <stdio.h>
#include <stdlib.h>
%(kernel)s
static double A[N][N], G[64][N], M[64][N], C[64 * 64];
static int idx[64];
static double b[64];
static void get(void *p, size_t size) { if (fread(p, size, 1, stdin) != 1) exit(3); }
int main(void)
{
    int what, p, t, i0, n;
    get(&what, sizeof what); get(&p, sizeof p); get(&t, sizeof t); get(&i0, sizeof i0); get(&n, sizeof n);
    get(A, sizeof A); get(G, sizeof G); get(M, sizeof M); get(C, sizeof C); get(idx, sizeof idx); get(b, sizeof b);
    if (what == 0) rank_k_rows(A, p, G, M, i0, n, t);
    else if (what == 1) rows_times(A, i0, G, idx, b, p);
    else rows_combine(A, t, p, C, 64, G, what == 3);
    fwrite(A, sizeof A, 1, stdout);
    return 0;
}
"""

VECTOR = ("-O3", "-march=native") if platform.machine() in ("x86_64", "AMD64") else ("-O3",)
PLAIN = ("-O2", "-mno-avx") if platform.machine() in ("x86_64", "AMD64") else ("-O2",)


@pytest.fixture(scope="module")
def build(tmp_path_factory):
    """(n, flags) -> the harness program for N = n."""
    made = {}

    def get(n: int, flags: tuple[str, ...]):
        if (n, flags) not in made:
            d = tmp_path_factory.mktemp(f"rank_k_{n}")
            (d / "h.c").write_text(f"#define N {n}\n" + HARNESS % {"kernel": runtime_source("c", "rank_k.c") + runtime_source("c", "block_rows.c")})
            subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off", *flags,
                            "-o", str(d / "h"), str(d / "h.c")], check=True)
            made[n, flags] = d / "h"
        return made[n, flags]
    return get


def _run(program, n, what, p, t, i0, A, G, M, C=None, idx=None, b=None) -> np.ndarray:
    def pad(x, shape):
        out = np.zeros(shape)
        if x is not None:
            out[tuple(slice(0, s) for s in x.shape)] = x
        return out
    ints = np.array([what, p, t, i0, n], dtype=np.int32).tobytes()
    data = (ints + pad(A, (n, n)).tobytes() + pad(G, (64, n)).tobytes() + pad(M, (64, n)).tobytes()
            + pad(C, (64 * 64,)).tobytes() + pad(None if idx is None else np.asarray(idx, float), (64,)).astype(np.int32).tobytes()
            + pad(b, (64,)).tobytes())
    got = subprocess.run([str(program)], input=data, capture_output=True, check=True).stdout
    return np.frombuffer(got, dtype=np.float64).reshape(n, n).copy()


def _in_order(A, G, M):
    S = A.copy()
    for l in range(G.shape[0]):
        S += np.outer(G[l], M[l])
    return S


@needs_cc
@pytest.mark.parametrize("n", NS)
@pytest.mark.parametrize("t", [0, 1, 2])
def test_rank_k_rows_adds_the_terms_in_order_and_mirrors(build, n, t):
    rng = np.random.default_rng(n * 10 + t)
    X = rng.normal(size=(n, n))
    A = X @ X.T  # symmetric, bit for bit
    p = 3 if n < 10 else 17
    G = rng.normal(size=(p, n))
    M = -G if t == 1 else rng.normal(size=(p, n))
    i0 = 0 if t else 4 * (n // 12)
    ref = _in_order(A, G, M)
    upper = np.triu_indices(n)
    keep = upper[0] >= i0
    runs = [_run(build(n, flags), n, 0, p, t, i0, A, G, M) for flags in (VECTOR, PLAIN)]
    assert np.array_equal(runs[0], runs[1])  # the vector and the plain loops
    got = runs[0]
    assert np.array_equal(got[upper][keep], ref[upper][keep])
    if t:
        assert np.array_equal(got, got.T)
    else:
        assert np.array_equal(got[:i0], A[:i0])  # rows above i0 untouched
        square = (np.arange(n)[:, None] // 8) == (np.arange(n)[None, :] // 8)
        lower = np.tril(np.ones((n, n), bool), -1) & ~square
        assert np.array_equal(got[lower], A[lower])  # the lower triangle outside the squares untouched


@needs_cc
@pytest.mark.parametrize("n", NS)
def test_rows_times_and_rows_combine_add_the_rows_in_order(build, n):
    rng = np.random.default_rng(n)
    A = rng.normal(size=(n, n))
    X = rng.normal(size=(9, n))
    idx = rng.integers(0, 9, size=7)
    b = rng.normal(size=7)
    want = np.zeros(n)
    for q in range(7):
        want = want + X[idx[q]] * b[q]
    rows, p = min(6, n), 9
    C = rng.normal(size=(rows, 64))
    Y = np.zeros((rows, n))
    for m in range(p):
        Y = Y + C[:, m:m + 1] * X[m]
    L = np.tril(C)  # lower triangular, zeros above the diagonal; each row's sum stops at m = r
    YL = np.zeros((rows, n))
    for r in range(rows):
        for m in range(min(p, r + 1)):
            YL[r] = YL[r] + L[r, m] * X[m]
    for flags in (VECTOR, PLAIN):
        got = _run(build(n, flags), n, 1, 7, 0, 2, A, X, None, idx=idx, b=b)
        assert np.array_equal(got[2], want) and np.array_equal(np.delete(got, 2, axis=0), np.delete(A, 2, axis=0))
        got = _run(build(n, flags), n, 2, p, rows, 0, A, X, None, C=C.ravel())
        assert np.array_equal(got[:rows], Y) and np.array_equal(got[rows:], A[rows:])
        got = _run(build(n, flags), n, 3, p, rows, 0, A, X, None, C=L.ravel())
        assert np.array_equal(got[:rows], YL) and np.array_equal(got[rows:], A[rows:])
