"""Sequential scalar measurement updates on a sparse sensitivity (thesis 2.3.2, 2.5.2).

For one scalar measurement with sensitivity b (non-zero only at ``idx``),
variance alpha2, underweighting beta and consider mask C (docs/SEMANTICS.md
"Scalar update"):

    U = E b;  s2 = b' U;  k = s2 + alpha2                 (thesis 2.3.2)
    w = U / k;  w_hat = U / ((1 + beta) s2 + alpha2), w_hat[C] = 0

and one of

    optimal:  E <- E - w U'                               (thesis 2.3.2, (I - w b') E)
    joseph:   E <- (I - w_hat b') E (I - w_hat b')' + alpha2 w_hat w_hat'   (thesis 2.3.2)
    shepperd: E <- E - k w w' + k (w_hat - w)(w_hat - w)'                   (thesis 2.5.2)
    reduced:  E <- E + [(k / ((1 + beta) s2 + alpha2) - 1)^2 - 1] / k U U'  (thesis 2.5.2)

then ``E <- (E + E')/2``.  Cost (thesis 2.5.2): U from the m non-zero entries
of b is O(n m) (``U = E[idx]' b``, E symmetric); each rank-one term O(n^2).
No form ever builds ``I - w_hat b'`` densely: Joseph is applied as two rank-one
products, ``E1 = E - w_hat (b'E) = E - w_hat U'`` and ``E1 (I - w_hat b')' =
E1 - (E1 b) w_hat'``.

The optimal, Shepperd and reduced forms are evaluated as sums of
``+/- y y'`` terms (``y = sqrt(|c|) x`` for a term ``c x x'``), which are exactly
symmetric in floating point, so for them the final symmetrization is a
bitwise no-op and is skipped.

If ``k <= 0`` (a zero-variance measurement of a perfectly known quantity)
the update is skipped: U = 0 then, so every form leaves E unchanged.

:class:`BlockedUpdate` is the same algorithm with the updates of one time
deferred (docs/SEMANTICS.md "Blocked updates"): every form's change of E is
a symmetric term in U and w_hat, ``c U U'`` (rank one) without consider
states and ``Y Z' + Z Y'`` (rank two) with them, so with E_0 fixed
``U_j = E_{j-1} b_j = E_0 b_j + sum_{i<j} (term_i) b_j``, and a block of k
updates is applied at once as one rank-k (rank-2k) product.  The sequential
:class:`ScalarUpdate` is its reference (tests/engine/test_blocked_updates.py).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solve_triangular
from scipy.linalg.blas import dsyr2k as _syr2k
from scipy.linalg.lapack import dpotrf as _potrf, dtrtri as _trtri

from lincov.model.blocking import SHRINK_LIMIT, update_block_size


FORMS = ("optimal", "joseph", "shepperd", "reduced")

#: from this many states on, the engine gives :meth:`BlockedUpdate.apply_rows` a scratch array for
#: each block's change (:func:`symmetric_rank2k`): two n x n temporaries a block are then tens of MB,
#: while below it the plain products are faster (the triangle's mirroring is Python work)
LEAN_N = 512


class ScalarUpdate:
    """A scalar update of one form, with preallocated work arrays."""

    def __init__(self, n: int, form: str, beta: float = 0.0, consider: np.ndarray | None = None):
        self._validate(n, form, beta, consider)
        consider = np.zeros(n, dtype=bool) if consider is None else np.asarray(consider, dtype=bool)
        self.n = n
        self.form = form
        self.beta = float(beta)
        # gain mask: 1 for estimated states, 0 for consider states (w_hat[C] = 0)
        self.mask = None if not consider.any() else (~consider).astype(float)
        self.buf = np.empty((n, n))
        self.buf2 = np.empty((n, n))
        self._apply = getattr(self, "_" + form)

    @staticmethod
    def _validate(n: int, form: str, beta: float, consider) -> None:
        if form not in FORMS:
            raise ValueError(f"unknown update form {form!r}; expected one of {', '.join(FORMS)}")
        consider = np.zeros(n, dtype=bool) if consider is None else np.asarray(consider, dtype=bool)
        if form == "optimal" and (consider.any() or beta != 0.0):
            raise ValueError("the optimal update is valid only without consider states and underweighting; use joseph or shepperd")
        if form == "reduced" and consider.any():
            raise ValueError("the reduced update is valid only without consider states (thesis 2.5.2); use shepperd")

    def __call__(self, E: np.ndarray, idx, b: np.ndarray, alpha2: float) -> float:
        """Update E in place with one scalar measurement; returns s2 = b' E b (before the update)."""
        # U = E b, with b non-zero only at idx (thesis 2.5.2); E symmetric so E b = (b' E[idx])'
        U = b @ E[idx]
        # s2 = sigma_residual^2 = b' U (thesis 2.3.2)
        s2 = float(b @ U[idx])
        k = s2 + alpha2
        if k > 0.0:
            self._apply(E, idx, b, U, s2, alpha2, k)
        return s2

    def apply(self, E: np.ndarray, updates: list) -> list[float]:
        """The updates ``[(idx, b, alpha2), ...]`` one after the other; returns each one's s2."""
        return [self(E, idx, b, a2) for idx, b, a2 in updates]

    def apply_rows(self, E: np.ndarray, rows: "Rows") -> np.ndarray:
        """The updates of ``rows`` (:class:`Rows`) one after the other; returns their s2."""
        out = np.empty(len(rows.alpha2))
        for j, (idx, b) in enumerate(rows.sensitivities()):
            out[j] = self(E, idx, b, float(rows.alpha2[j]))
        return out

    def flush(self, E: np.ndarray) -> None:
        """Nothing is deferred (the interface of :class:`BlockedUpdate`)."""

    def _w_hat(self, U, s2, alpha2):
        # w_hat = U / ((1 + beta_uw) sigma_residual^2 + alpha_meas^2), zero on consider states (thesis 2.3.2)
        w_hat = U * (1.0 / ((1.0 + self.beta) * s2 + alpha2))
        if self.mask is not None:
            w_hat *= self.mask
        return w_hat

    def _sym_rank1(self, E, x, c):
        """E += c x x', as +/- y y' with y = sqrt(|c|) x: exactly symmetric."""
        if c == 0.0:
            return
        y = x * math.sqrt(abs(c))
        np.multiply.outer(y, y, out=self.buf)
        if c > 0.0:
            E += self.buf
        else:
            E -= self.buf

    def _optimal(self, E, idx, b, U, s2, alpha2, k):
        # E_new = (I - w b') E = E - w U' = E - U U' / k   (thesis 2.3.2, w = U / k)
        self._sym_rank1(E, U, -1.0 / k)

    def _joseph(self, E, idx, b, U, s2, alpha2, k):
        w_hat = self._w_hat(U, s2, alpha2)
        # E1 = (I - w_hat b') E = E - w_hat U'   (b' E = U', E symmetric)
        np.multiply.outer(w_hat, U, out=self.buf)
        E -= self.buf
        # E2 = E1 (I - w_hat b')' = E1 - (E1 b) w_hat'
        c = E[:, idx] @ b
        np.multiply.outer(c, w_hat, out=self.buf)
        E -= self.buf
        # + alpha_meas^2 w_hat w_hat'   (thesis 2.3.2 Joseph form)
        np.multiply.outer(w_hat, w_hat, out=self.buf)
        self.buf *= alpha2
        E += self.buf
        # E = (E + E')/2
        np.add(E, E.T, out=self.buf2)
        np.multiply(self.buf2, 0.5, out=E)

    def _shepperd(self, E, idx, b, U, s2, alpha2, k):
        # E_new = E - k w w' + k (w_hat - w)(w_hat - w)'   (thesis 2.5.2, Shepperd)
        w = U * (1.0 / k)
        dw = self._w_hat(U, s2, alpha2) - w
        self._sym_rank1(E, w, -k)
        self._sym_rank1(E, dw, k)

    def _reduced(self, E, idx, b, U, s2, alpha2, k):
        # E_new = E + [(k / ((1 + beta_uw) s2 + alpha2) - 1)^2 - 1] (1/k) U U'   (thesis 2.5.2)
        c = ((k / ((1.0 + self.beta) * s2 + alpha2) - 1.0) ** 2 - 1.0) / k
        self._sym_rank1(E, U, c)


class Rows:
    """The taken scalar updates of one time as arrays, in processing order: update j has
    ``b_j`` non-zero on ``cols[j, :nnz[j]]`` with values ``vals[j, :nnz[j]]`` (the rest of the
    row is padding: column 0, value 0.0) and variance ``alpha2[j]``."""

    __slots__ = ("cols", "vals", "nnz", "alpha2")

    def __init__(self, cols: np.ndarray, vals: np.ndarray, nnz: np.ndarray, alpha2: np.ndarray):
        self.cols, self.vals, self.nnz, self.alpha2 = cols, vals, nnz, alpha2

    def __len__(self) -> int:
        return len(self.alpha2)

    @classmethod
    def from_updates(cls, updates: list, n: int) -> "Rows":
        """From ``[(idx, b, alpha2), ...]`` (idx a slice or an index array)."""
        cs = [np.arange(n)[idx] if isinstance(idx, slice) else np.asarray(idx, dtype=int) for idx, _, _ in updates]
        q = len(updates)
        w = max((c.size for c in cs), default=0)
        cols = np.zeros((q, w), dtype=np.intp)
        vals = np.zeros((q, w))
        nnz = np.empty(q, dtype=np.intp)
        for j, (c, (_, b, _)) in enumerate(zip(cs, updates)):
            cols[j, :c.size] = c
            vals[j, :c.size] = b
            nnz[j] = c.size
        return cls(cols, vals, nnz, np.fromiter((u[2] for u in updates), float, q))

    def sensitivities(self):
        """``(idx, b)`` of every update, unpadded."""
        for j in range(len(self.alpha2)):
            m = self.nnz[j]
            yield self.cols[j, :m], self.vals[j, :m]


def symmetric_rank2k(A: np.ndarray, B: np.ndarray, out: np.ndarray, rows: int = 256) -> np.ndarray:
    """``out = A' B + B' A`` for (k, n) A and B, exactly symmetric: BLAS ``dsyr2k`` fills one
    triangle (each entry one sum, as ``T + T'`` of ``T = A' B`` up to its order) and the other is
    copied from it, strip by strip (``out`` C-contiguous (n, n), overwritten)."""
    n = out.shape[0]
    if A.shape[0] == 0:
        out[...] = 0.0
        return out
    # out.T is Fortran-ordered: its lower triangle is out's upper one
    got = _syr2k(1.0, A, B, 0.0, out.T, trans=1, lower=1, overwrite_c=1)
    if not np.shares_memory(got, out):  # the wrapper copied (never for a C-contiguous out)
        out[...] = got.T
    for i in range(0, n, rows):
        j = min(n, i + rows)
        d = out[i:j, i:j]
        lo = np.tril_indices(j - i, -1)
        d[lo] = d.T[lo]
        out[j:, i:j] = out[i:j, j:].T
    return out


def rank_one_coefficient(form: str, beta: float, s2: float, alpha2: float, k: float) -> float:
    """c with ``E_new = E + c U U'`` for ``form`` without consider states (SEMANTICS "Scalar update",
    each form's own expression with ``w = U / k`` and ``w_hat = U / kh``, ``kh = (1 + beta) s2 + alpha2``)."""
    if form == "optimal":
        return -1.0 / k  # E - w U'
    kh = (1.0 + beta) * s2 + alpha2
    if form == "reduced":
        return ((k / kh - 1.0) ** 2 - 1.0) / k
    if form == "joseph":
        return (k / kh - 2.0) / kh  # -w_hat U' - U w_hat' + k w_hat w_hat'
    d = 1.0 / kh - 1.0 / k  # shepperd: -k w w' + k (w_hat - w)(w_hat - w)'
    return -1.0 / k + k * d * d


class BlockedUpdate:
    """The sequential scalar updates of one time, deferred and applied in blocks (SEMANTICS "Blocked updates").

    ``update(E, idx, b, alpha2)`` returns s2 = b' E_{j-1} b as the sequential
    form does, leaving E itself untouched until the block is full or
    :meth:`flush` is called (after the last update of a time, before E is
    read).  Two parts:

    * U_j = E_{j-1} b_j from the block's start E_0: ``g_j = E_0 b_j`` plus
      the earlier updates' changes times b_j.  Every form's change is
      ``c U U'`` without consider states and ``Y Z' + Z Y'`` with them
      (``Y = w_hat``, ``Z = -U + (k/2) w_hat``: ``E - w_hat U' - U w_hat' +
      k w_hat w_hat'``), cheap to apply to a sparse b.
    * the block, as the product of its k Joseph steps (every form equals
      Joseph's with w_hat): ``A_k ... A_1 = I - V B'`` with
      ``A_j = I - w_hat_j b_j'``, ``V = W (I + tril(B'W, -1))^-1``, so
      ``E_k = E_0 - V G' - G V' + V (B'G + diag(alpha2)) V'`` (``G = E_0 B``),
      one rank-2k symmetric update ``E += T + T'``, ``T = V H'``.  Being
      Joseph's form of exact E_0, G and B'G, it is first-order insensitive to
      rounding in the gains (the sequential form's stability; a plain sum of
      the ``c U U'`` terms is not, and loses digits when precise measurements
      meet at one time)."""

    def __init__(self, n: int, form: str, beta: float = 0.0, consider: np.ndarray | None = None,
                 block: int | None = None):
        ScalarUpdate._validate(n, form, beta, consider)
        consider = np.zeros(n, dtype=bool) if consider is None else np.asarray(consider, dtype=bool)
        self.n = n
        self.form = form
        self.beta = float(beta)
        self.block = int(block) if block is not None else update_block_size(n)
        if self.block < 1:
            raise ValueError("the block size must be >= 1")
        K = self.block
        self.mask = None if not consider.any() else (~consider).astype(float)
        self.G = np.empty((K, n))  # g_j = E_0 b_j
        self.W = np.empty((K, n))  # w_hat_j
        self.B = np.zeros((K, n))  # b_j, dense
        self.X = np.empty((K, n))  # U_j (rank one) or Z_j (rank two)
        self.c = np.empty(K)  # c_j (rank one)
        self.a = np.empty(K)  # alpha2_j
        self.idx: list = [None] * K
        self.p = 0
        self._lower = np.tril(np.ones((K, K)))
        self._T = None  # the (n, n) change of a block when no scratch is given (:meth:`_kalman`)

    def __call__(self, E: np.ndarray, idx, b: np.ndarray, alpha2: float) -> float:
        p, X, W = self.p, self.X, self.W
        g = self.G[p]
        np.matmul(b, E[idx], out=g)  # E_0 b (b non-zero only at idx, E symmetric)
        if p:
            if self.mask is None:
                v = X[:p, idx] @ b
                v *= self.c[:p]
                U = g + v @ X[:p]
            else:
                U = g + (X[:p, idx] @ b) @ W[:p]
                U += (W[:p, idx] @ b) @ X[:p]
        else:
            U = g.copy()
        s2 = float(b @ U[idx])
        if p and float(b @ g[idx]) > SHRINK_LIMIT * s2:
            self.flush(E)  # E shrank too far in b's direction within the block: apply it first
            return self(E, idx, b, alpha2)
        k = s2 + alpha2
        if not k > 0.0:
            return s2  # U = 0: every form leaves E unchanged
        w_hat = W[p]
        np.multiply(U, 1.0 / ((1.0 + self.beta) * s2 + alpha2), out=w_hat)
        if self.mask is None:
            X[p] = U
            self.c[p] = rank_one_coefficient(self.form, self.beta, s2, alpha2, k)
        else:
            w_hat *= self.mask
            np.multiply(w_hat, 0.5 * k, out=X[p])
            X[p] -= U
        self.B[p, idx] = b
        self.idx[p] = idx
        self.a[p] = alpha2
        self.p = p + 1
        if self.p == self.block:
            self.flush(E)
        return s2

    def apply(self, E: np.ndarray, updates: list) -> list[float]:
        """The updates ``[(idx, b, alpha2), ...]`` of one time, in order, applied to E (in place) in
        blocks; returns each one's s2 (:meth:`apply_rows`)."""
        if not updates:
            self.flush(E)
            return []
        return self.apply_rows(E, Rows.from_updates(updates, self.n)).tolist()

    def apply_rows(self, E: np.ndarray, rows: Rows, work: np.ndarray | None = None) -> np.ndarray:
        """The updates ``rows`` of one time, in order, applied to E (in place) in blocks; returns
        their s2.  The same as calling this object on each, then :meth:`flush`; without consider
        states every U_j lies in the span of the block's ``g_i = E_0 b_i`` (``U = R G``), so the
        recursion for U_j runs on k x k coefficients: with S = B' E_0 B,
        ``R[j] = e_j + sum_{i<j} c_i (R[i] S[:, j]) R[i]`` and ``s2_j = R[j] S[:, j]``.  Without
        underweighting every form's ``c_j`` is ``-1/k_j`` and that recursion is Gaussian elimination
        of ``S + diag(alpha2)``: ``R = L^-1`` from its Cholesky factor (:meth:`_kalman`).
        G and S come from the padded rows by gathers (``G = sum_w vals[:, w] E[cols[:, w]]``), with
        no per-update Python work.  ``work``, an (n, n) scratch array, holds each block's symmetric
        change (else an array of this object's for :meth:`_kalman`, two n x n temporaries a block
        for :meth:`_flush_span`)."""
        m = len(rows)
        if self.mask is not None:
            out = np.empty(m)
            for j, (idx, b) in enumerate(rows.sensitivities()):
                out[j] = self(E, idx, b, float(rows.alpha2[j]))
            self.flush(E)
            return out
        self.flush(E)
        out = np.empty(m)
        K = self.block
        kalman = self.beta == 0.0
        i = 0
        while i < m:
            cols, vals, a = rows.cols[i:i + K], rows.vals[i:i + K], rows.alpha2[i:i + K]
            G = np.matmul(vals[:, None, :], E[cols])[:, 0, :]  # g_j = E_0 b_j (E symmetric)
            S = np.einsum("ljw,jw->lj", G[:, cols], vals)  # S[l, j] = g_l' b_j = b_l' E_0 b_j
            used = self._kalman(E, G, S, a, out[i:i + K], work) if kalman and (a > 0.0).all() else 0
            if not used:
                R, s2, keep, used = self._recursion(S, a)
                out[i:i + used] = s2[:used]
                self._flush_span(E, R[:used, :used], G[:used], S[:used, :used], a[:used], keep[:used],
                                 s2[:used], work)
            i += used
        return out

    @staticmethod
    def _used(S, s2) -> int:
        """How many of the updates make one block: it ends before an update j > 0 whose
        ``b_j' E_0 b_j`` exceeds SHRINK_LIMIT times its s2 (E has shrunk so far in b_j's direction
        within the block that it should see the block applied)."""
        over = np.flatnonzero(np.diagonal(S)[1:] > SHRINK_LIMIT * s2[1:])
        return int(over[0]) + 1 if over.size else len(s2)

    def _kalman(self, E, G, S, a, s2_out, work=None) -> int:
        """The block without underweighting (every form's gain is then Kalman's), applied to E;
        returns how many of its updates it took (their s2 in ``s2_out``), 0 when ``M = S + D``
        (``D = diag(alpha2)``) is not numerically positive definite (the caller then runs
        :meth:`_recursion`).

        ``M = C C' = L diag(d^2) L'`` (LAPACK potrf, C lower), ``R = L^-1 = diag(d) C^-1``
        (trtri) and ``s2_j = R[j] S[:, j]``: Gaussian elimination is the recursion of
        :meth:`apply_rows` with ``c = -1/k``, and the block's change ``-G' M^-1 G`` is ``-H' H``
        with ``H = C^-1 G``, the square-root form: no gain or ``M^-1`` is formed (Cholesky is
        backward stable; the error is that of one triangular inverse, not of a squared one), and
        ``H' H`` is one BLAS syrk, exactly symmetric (SEMANTICS "Blocked updates";
        tests/engine/test_blocked_updates.py measures it against extended precision)."""
        q = len(a)
        M = S + S.T
        M *= 0.5
        M.flat[::q + 1] += a
        C, info = _potrf(M, lower=1, clean=0, overwrite_a=0)
        d = C.diagonal()
        if info or not d.min() > 0.0:
            return 0
        C *= self._lower[:q, :q]  # C's upper triangle (M's, left by potrf) to zero
        Ci, info = _trtri(C, lower=1)
        if info:
            return 0
        # s2_j = b_j' U_j = R[j] S[:, j] with R = diag(d) C^-1
        s2 = np.einsum("jl,lj->j", Ci, S)
        s2 *= d
        if not (s2 + a).min() > 0.0:
            return 0
        # the block ends before an update j > 0 with b_j' E_0 b_j > SHRINK_LIMIT s2_j (:meth:`_used`)
        over = S.diagonal()[1:] > SHRINK_LIMIT * s2[1:]
        used = int(over.argmax()) + 1 if over.any() else q
        if used < q:  # the leading block of C^-1 is the inverse of C's leading block
            Ci, G = Ci[:used, :used], G[:used]
        H = Ci @ G  # C^-1 G (C^-1 lower triangular, its upper triangle exact zeros)
        s2_out[:used] = s2[:used]
        if work is None:
            if self._T is None:
                self._T = np.empty((self.n, self.n))
            work = self._T
        np.matmul(H.T, H, out=work)  # BLAS syrk (numpy's A' A), exactly symmetric
        E -= work
        return used

    def _recursion(self, S, a):
        """R, s2 one update at a time (underweighting, zero variances)."""
        q = len(a)
        R = np.zeros((q, q))
        c = np.zeros(q)
        s2 = np.zeros(q)
        keep = np.zeros(q, dtype=bool)  # updates with k > 0 (the others leave E unchanged)
        for j in range(q):
            R[j, j] = 1.0
            if j:
                coef = R[:j, :j] @ S[:j, j]
                coef *= c[:j]
                R[j, :j] = coef @ R[:j, :j]
            s2[j] = x = float(R[j, :j + 1] @ S[:j + 1, j])
            if j and S[j, j] > SHRINK_LIMIT * x:
                return R, s2, keep, j
            k = x + a[j]
            if k > 0.0:
                keep[j] = True
                c[j] = rank_one_coefficient(self.form, self.beta, x, a[j], k)
            else:
                R[j, :] = 0.0  # U_j = 0
        return R, s2, keep, q

    def _flush_span(self, E, R, G, S, a, keep, s2, work=None) -> None:
        """The Joseph product of a block whose U = R G (no consider states): W = U / kh and
        ``(B'W)[i, j] = b_i' U_j / kh_j = (R S)[j, i] / kh_j``."""
        if not keep.any():
            return
        if not keep.all():
            R, G, S, a, s2 = R[keep][:, keep], G[keep], S[keep][:, keep], a[keep], s2[keep]
        p = len(a)
        kh = (1.0 + self.beta) * s2 + a
        # everything of :meth:`_joseph_block` is a k x k coefficient matrix times G: W = Cw G
        # (w_hat_j = U_j / kh_j), V' = Cv G with Cv = (I + L)^-T Cw, and the block's change
        # ``-V G' - G V' + V (S + D) V' = T + T'`` with ``T = G' N G``, ``N = Cv' (Sh Cv - I)``,
        # Sh = (S + D)/2: the n-sized work is two products with G, and T + T' is exactly symmetric
        Cw = R / kh[:, None]
        if p > 1:
            L = np.tril((R @ S).T / kh[None, :], -1)
            L[np.diag_indices(p)] = 1.0
            Cv = solve_triangular(L, Cw, trans="T", lower=True, unit_diagonal=True, check_finite=False)
        else:
            Cv = Cw
        Sh = S + S.T
        Sh *= 0.25
        Sh[np.diag_indices(p)] += 0.5 * a
        N = Cv.T @ (Sh @ Cv)
        N -= Cv.T
        if work is None:
            T = G.T @ (N @ G)
            T += T.T.copy()
        else:  # T + T' = G' (N G) + (N G)' G in one triangle of ``work`` (BLAS syr2k), then mirrored
            T = symmetric_rank2k(G, N @ G, work)
        E += T

    def _joseph_block(self, E, W, G, BG, a, L, p) -> None:
        """``E += -V G' - G V' + V (B'G + D) V'``, V from W and L = tril(B'W, -1); BG = B' E_0 B."""
        # V' = (I + tril(B'W, -1))^-T W': back substitution (the matrix is unit upper triangular)
        L[np.diag_indices(p)] = 1.0
        Vt = solve_triangular(L, W, trans="T", lower=True, unit_diagonal=True, check_finite=False) if p > 1 else W
        S = BG + BG.T
        S *= 0.25  # (S + S')/2, halved: H = V (S + D)/2 - G
        S[np.diag_indices(p)] += 0.5 * a
        H = S @ Vt
        H -= G
        T = Vt.T @ H
        T += T.T.copy()
        E += T

    def flush(self, E: np.ndarray) -> None:
        """Apply the deferred updates to E (in place) as one block."""
        p = self.p
        if not p:
            return
        self.p = 0
        W, G, B = self.W[:p], self.G[:p], self.B[:p]
        self._joseph_block(E, W, G, B @ G.T, self.a[:p], np.tril(B @ W.T, -1), p)
        for j in range(p):
            self.B[j, self.idx[j]] = 0.0
            self.idx[j] = None


def residual_sigma(s2: float) -> float:
    """sqrt(s2), with a rounding-negative s2 read as 0 (SEMANTICS)."""
    return math.sqrt(s2) if s2 > 0.0 else 0.0


def residual_sigmas(s2: np.ndarray) -> np.ndarray:
    """:func:`residual_sigma` of every entry."""
    s2 = np.asarray(s2, dtype=float)
    return np.sqrt(np.where(s2 > 0.0, s2, 0.0))
