"""Covariance propagation over one step (thesis 2.3.1 eq. 2, 2.5.1; docs/SEMANTICS.md).

``rk4``: the Lyapunov equation ``E' = F E + E F' + Q`` (thesis eq. 2) by
classical RK4 with F and Q at the stage times t, t+dt/2, t+dt (never frozen
over the step).  Since E stays symmetric, ``E F' = (F E)'``, so each
derivative costs one block-structured product ``F E``.

``stm`` (the default): ``E <- Phi E Phi' + Qd`` with Phi and Qd the matrix
exponential and Van Loan integral of the step's fourth-order Magnus
generator of ``[[F, Q], [0, -F']]`` (:meth:`Propagator.discrete`): exact when
F and Q are constant over the step, at any step; fourth-order along a
trajectory; E stays PSD (a congruence plus a PSD Qd).  Phi shares F's
block-diagonal structure (per coupled component of F).

A stage is a pair ``(fvals, qvals)`` of time-varying F and Q entries (see
:class:`lincov.engine.dynamics.Dynamics`).
"""
from __future__ import annotations

import numpy as np

from lincov.engine.dynamics import Dynamics


def symmetrize(E: np.ndarray, work: np.ndarray) -> None:
    """``E <- (E + E')/2`` in place (thesis 2.3.2)."""
    np.add(E, E.T, out=work)
    np.multiply(work, 0.5, out=E)


class Propagator:
    """One-step covariance propagation with preallocated work arrays."""

    def __init__(self, dyn: Dynamics):
        self.dyn = dyn
        n = dyn.n
        self.A = np.zeros((n, n))  # rows without dynamics stay zero (Dynamics.times_matrix)
        # RK4 work: k1, k2 + k3 (accumulated), and one array for each stage's E and derivative:
        # four n x n arrays with A, the same operations in the same order as six
        self.k1 = np.empty((n, n))
        self.k23 = np.empty((n, n))
        self.X = np.empty((n, n))
        self._cache = None  # (h, discrete(h)) when F and Q are constant

    def release(self) -> None:
        """Drop the work arrays (the run is over); :meth:`rk4` and :meth:`stm` then fail."""
        self.A = self.k1 = self.k23 = self.X = None

    @property
    def work(self) -> np.ndarray:
        """A scratch (n, n) array (free between steps)."""
        return self.k1

    def _lyap(self, E: np.ndarray, out: np.ndarray) -> np.ndarray:
        """``out = F E + E F' + Q`` (thesis eq. 2) for symmetric E; ``out`` may be E itself."""
        A = self.dyn.times_matrix(E, self.A)
        np.add(A, A.T, out=out)
        self.dyn.add_Q(out)
        return out

    def rk4(self, E: np.ndarray, h: float, s0, sm, s1) -> None:
        """One classical RK4 step of the Lyapunov equation, in place, then symmetrized:
        ``k1 = f(t, E)``, ``k2 = f(t+h/2, E + h/2 k1)``, ``k3 = f(t+h/2, E + h/2 k2)``,
        ``k4 = f(t+h, E + h k3)``, ``E <- E + h/6 (k1 + 2 k2 + 2 k3 + k4)`` (summed as
        ``((k2 + k3) 2 + k1 + k4) h/6``).  Each stage's E is overwritten by its derivative
        (``f`` needs only ``F E``).  For an exactly symmetric E and a Q whose (i, j) and (j, i)
        entries are one expression, every stage is exactly symmetric (``A + A'`` is, and so
        are the sums of symmetric arrays), so the symmetrization would change no bit and is
        skipped: at n = 1600 it was a transposed pass over E, 12% of the step
        (tests/engine/test_engine_rk4_symmetry.py runs the step both ways)."""
        d, k1, k23, X = self.dyn, self.k1, self.k23, self.X
        d.set_stage(*s0)
        self._lyap(E, k1)
        d.set_stage(*sm)
        np.multiply(k1, 0.5 * h, out=X)
        X += E
        self._lyap(X, k23)  # k2
        np.multiply(k23, 0.5 * h, out=X)
        X += E
        self._lyap(X, X)  # k3
        k23 += X
        d.set_stage(*s1)
        X *= h
        X += E
        self._lyap(X, X)  # k4
        k23 *= 2.0
        k23 += k1
        k23 += X
        k23 *= h / 6.0
        E += k23
        if not d.q_exactly_symmetric:
            symmetrize(E, k1)

    # ------------------------------------------------------------------ stm
    def _snapshots(self, s0, sm, s1):
        d = self.dyn
        snaps = []
        for s in (s0, sm, s1):
            d.set_stage(*s)
            snaps.append((d.diag.copy(), [Fc.copy() for _, Fc in d.comps], d.Q.copy()))
        return snaps

    def discrete(self, h: float, s0, sm, s1, qmask: np.ndarray | None = None
                 ) -> tuple[np.ndarray, list[np.ndarray], np.ndarray]:
        """Phi and Qd over one step (SEMANTICS ``stm``): the diagonal part of Phi
        (n,), one dense Phi block per coupled component of F, and the dense Qd
        (with ``qmask`` (S, n, n), a stack of S parts: Qd of Q * qmask[s] each).

        The step's generator is the fourth-order Magnus exponent of the
        augmented system ``[[F, Q], [0, -F']]`` from the stage values at t,
        t + h/2, t + h (Simpson weights plus the commutator term):
        ``Omega = h/6 (F0 + 4 Fm + F1) + h^2/12 [dF, Fm]`` and
        ``S = h/6 (Q0 + 4 Qm + Q1) - h^2/12 (W + W')``, ``W = Fm dQ - dF Qm``,
        ``dF = F1 - F0``, ``dQ = Q1 - Q0``.  Then ``Phi = expm(Omega)`` and
        ``Qd = int_0^1 expm(Omega s) S expm(Omega s)' ds`` (Van Loan), both by
        scaling, Taylor series and doubling (:func:`exponential`).  Exact when
        F and Q are constant over the step, whatever the step."""
        c = self._cache
        if self.dyn.constant and c is not None and c[0] == h and c[1] is qmask:
            return c[2]
        (g0, C0, Q0), (gm, Cm, Qm), (g1, C1, Q1) = self._snapshots(s0, sm, s1)
        if qmask is not None:
            Q0, Qm, Q1 = Q0 * qmask, Qm * qmask, Q1 * qmask
        w = h / 6.0
        cc = h * h / 12.0
        om_diag = w * (g0 + 4.0 * gm + g1)
        oms = []
        dCs = []
        for F0, Fm, F1 in zip(C0, Cm, C1):
            dF = F1 - F0
            dCs.append(dF)
            oms.append(w * (F0 + 4.0 * Fm + F1) + cc * (dF @ Fm - Fm @ dF))
        idx = [i for i, _ in self.dyn.comps]
        S = w * (Q0 + 4.0 * Qm + Q1)
        if not self.dyn.constant:
            W = _bd_apply(gm, idx, Cm, Q1 - Q0) - _bd_apply(g1 - g0, idx, dCs, Qm)
            W += np.swapaxes(W, -1, -2)
            W *= cc
            S -= W
        out = exponential(om_diag, idx, oms, S)
        if self.dyn.constant:
            self._cache = (h, qmask, out)
        return out

    def transition(self, h: float, s0, sm, s1) -> tuple[np.ndarray, list[np.ndarray]]:
        """Phi over one step (:meth:`discrete`): the diagonal part (n,) and one
        dense matrix per coupled component of F."""
        phi_diag, phis, _ = self.discrete(h, s0, sm, s1)
        return phi_diag, phis

    def stm(self, E: np.ndarray, h: float, s0, sm, s1) -> None:
        """``E <- Phi E Phi' + Qd``, symmetrized (SEMANTICS ``stm``)."""
        phi_diag, phis, Qd = self.discrete(h, s0, sm, s1)
        _congruence(phi_diag, [i for i, _ in self.dyn.comps], phis, E, self.work)
        E += Qd
        symmetrize(E, self.work)


#: the scaled generator's size bound and the Taylor degree of :func:`exponential`:
#: with alpha(A) <= 1/8 the truncated terms are below 1e-18 relative (2^-13 / 14!)
THETA = 0.125
TAYLOR = 12


def scaling(alpha: float) -> int:
    """The number s of doublings: the least s >= 0 with alpha / 2^s <= THETA
    (0 when alpha is not finite: the non-finite values then reach the PSD check)."""
    s = 0
    if not np.isfinite(alpha):
        return 0
    while alpha > THETA * 2.0 ** s:
        s += 1
    return s


def size_estimate(diag: np.ndarray, comps: list[np.ndarray]) -> float:
    """``alpha = max(||A^4||^(1/4), ||A^5||^(1/5))`` (infinity norm) of the
    block-diagonal A (Al-Mohy and Higham 2009: it bounds the Taylor tail
    better than ||A|| for the non-normal position/velocity coupling)."""
    a = 0.0
    if diag.size:
        d2 = diag * diag
        d4 = d2 * d2
        d5 = d4 * diag
        a = max(float(np.max(np.abs(d4))) ** 0.25, float(np.max(np.abs(d5))) ** 0.2)
    for M in comps:
        M2 = M @ M
        M4 = M2 @ M2
        M5 = M4 @ M
        n4 = float(np.max(np.sum(np.abs(M4), axis=1)))
        n5 = float(np.max(np.sum(np.abs(M5), axis=1)))
        a = max(a, n4 ** 0.25, n5 ** 0.2)
    return a


def _bd_apply(diag: np.ndarray, idx: list, comps: list[np.ndarray], X: np.ndarray) -> np.ndarray:
    """``A @ X`` (X (..., n, n)) for the block-diagonal A given by ``diag`` (every row) with the
    component blocks ``comps`` on the index sets ``idx`` overriding their rows."""
    Y = diag[:, None] * X
    for i, M in zip(idx, comps):
        Y[..., i, :] = M @ X[..., i, :]
    return Y


def _congruence(diag: np.ndarray, idx: list, comps: list[np.ndarray], X: np.ndarray, work: np.ndarray) -> None:
    """``X <- A X A'`` in place (X (..., n, n)) for the block-diagonal A (``work`` a scratch like X)."""
    np.multiply(diag[:, None], X, out=work)
    for i, M in zip(idx, comps):
        work[..., i, :] = M @ X[..., i, :]
    np.multiply(work, diag[None, :], out=X)
    for i, M in zip(idx, comps):
        X[..., :, i] = work[..., :, i] @ M.T


def exponential(om_diag: np.ndarray, idx: list, oms: list[np.ndarray], S: np.ndarray
                ) -> tuple[np.ndarray, list[np.ndarray], np.ndarray]:
    """``Phi = expm(Omega)`` and ``Qd = int_0^1 expm(Omega s) S expm(Omega s)' ds``
    for the block-diagonal Omega (``om_diag`` on every row, dense blocks
    ``oms`` on the index sets ``idx``) and the symmetric S.

    Scaling and doubling: with ``A = Omega / 2^s`` (:func:`scaling` of
    :func:`size_estimate`) and ``B = S / 2^s``, ``Phi_0 = sum_k A^k / k!`` and
    ``Qd_0 = sum_k L^k(B) / (k+1)!``, ``L(X) = A X + X A'`` (k <= TAYLOR,
    Horner form), then s times ``Qd <- Phi Qd Phi' + Qd``, ``Phi <- Phi Phi``
    (the exact doubling of both integrals).  A PSD S gives a PSD Qd: every
    doubling adds a congruence of a PSD matrix to it."""
    s = scaling(size_estimate(om_diag, oms))
    f = 2.0 ** -s
    a_diag = om_diag * f
    As = [M * f for M in oms]
    B = S * f
    # Phi_0 by Horner: P <- I + A P / k, k = TAYLOR .. 1
    p_diag = np.ones_like(a_diag)
    for k in range(TAYLOR, 0, -1):
        p_diag = 1.0 + a_diag * p_diag / k
    phis = []
    for A in As:
        eye = np.eye(A.shape[0])
        P = eye.copy()
        for k in range(TAYLOR, 0, -1):
            P = eye + (A @ P) / k
        phis.append(P)
    # Qd_0 by Horner: T <- B + L(T) / (k + 1), k = TAYLOR .. 1
    T = B.copy()
    for k in range(TAYLOR, 0, -1):
        Y = _bd_apply(a_diag, idx, As, T)
        Y += np.swapaxes(Y, -1, -2)
        Y /= k + 1
        T = B + Y
    work = np.empty_like(T)
    for _ in range(s):
        X = T.copy()
        _congruence(p_diag, idx, phis, X, work)
        T = X + T
        T = 0.5 * (T + np.swapaxes(T, -1, -2))
        p_diag = p_diag * p_diag
        phis = [P @ P for P in phis]
    return p_diag, phis, T
