"""Nominal-state kernels, exactly as docs/SEMANTICS.md "Nominal states" fixes them.

Every backend (numpy engine, generated C, generated Ada) evaluates the nominal
signals r, v, a of each platform with these formulas, so that their variances
agree to 1e-9 relative.  Keep this file and SEMANTICS.md in step.

* Orbiter: one classical RK4 step of ``r' = v, v' = g(r)`` per interval of the
  time grid (:func:`rk4_orbit`); inside an interval r is the cubic Hermite
  interpolant of (r, v), v the cubic Hermite interpolant of (v, a), and
  ``a = g(r)`` (:func:`orbit_state`).
* Tabulated: Hermite on (r, v), Hermite on (v, a), linear a, times clamped to
  the table (:func:`tabulated_state`).
* Rotating body frame -> inertial (:func:`rotating_to_inertial`,
  :func:`fixed_point_state`).

Units: s, m, m/s, m/s^2, rad/s.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from lincov.astro.rotation import body_to_inertial


def rk4_orbit(r0, v0, times, accel: Callable[[np.ndarray], np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate ``r' = v, v' = accel(r)`` with one classical RK4 step per
    interval of ``times`` (s, increasing, (N,)).

    ``r0`` (m), ``v0`` (m/s) the state at ``times[0]``; ``accel`` maps a (3,)
    position (m) to a (3,) acceleration (m/s^2).  Returns ``R`` (N, 3) m,
    ``V`` (N, 3) m/s and ``A = accel(R)`` (N, 3) m/s^2 at every time.

    Classical RK4 (SEMANTICS.md, Orbiter), with h = t_{k+1} - t_k:
    ``k1 = (v, g(r))``, ``k2 = (v + h/2 k1v, g(r + h/2 k1r))``,
    ``k3 = (v + h/2 k2v, g(r + h/2 k2r))``, ``k4 = (v + h k3v, g(r + h k3r))``,
    ``y <- y + h/6 (k1 + 2 k2 + 2 k3 + k4)``.
    """
    r0 = np.asarray(r0, dtype=float).reshape(1, 3)
    v0 = np.asarray(v0, dtype=float).reshape(1, 3)
    R, V, A = rk4_orbits(r0, v0, times, lambda r: np.asarray(accel(r[0]), dtype=float).reshape(1, 3))
    return R[:, 0], V[:, 0], A[:, 0]


def rk4_orbits(r0, v0, times, accel: Callable[[np.ndarray], np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`rk4_orbit` for P orbits under one field at once: ``r0``, ``v0`` (P, 3),
    ``accel`` maps (P, 3) positions to (P, 3) accelerations row by row; returns ``R``, ``V``,
    ``A`` (N, P, 3).  Every operation is the single orbit's, row-wise, so each orbit's
    values are those of its own :func:`rk4_orbit` as long as ``accel`` treats rows alone
    (the gravity models of :mod:`lincov.astro.gravity` do)."""
    times = np.asarray(times, dtype=float)
    n = times.shape[0]
    r = np.array(r0, dtype=float).reshape(-1, 3)
    v = np.array(v0, dtype=float).reshape(-1, 3)
    R = np.empty((n,) + r.shape)
    V = np.empty((n,) + r.shape)
    A = np.empty((n,) + r.shape)
    R[0], V[0] = r, v
    A[0] = accel(r)
    for k in range(n - 1):
        h = times[k + 1] - times[k]
        k1r, k1v = v, A[k]  # A[k] = accel(r_k), the k1 stage
        k2r = v + 0.5 * h * k1v
        k2v = accel(r + 0.5 * h * k1r)
        k3r = v + 0.5 * h * k2v
        k3v = accel(r + 0.5 * h * k2r)
        k4r = v + h * k3v
        k4v = accel(r + h * k3r)
        r = r + h / 6.0 * (k1r + 2.0 * k2r + 2.0 * k3r + k4r)
        v = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        R[k + 1], V[k + 1] = r, v
        A[k + 1] = accel(r)
    return R, V, A


def hermite(t0, t1, y0, dy0, y1, dy1, t) -> tuple[np.ndarray, np.ndarray]:
    """Cubic Hermite interpolant on [t0, t1] through (y0, dy0), (y1, dy1): its
    value and its time derivative at ``t``.

    With ``h = t1 - t0`` and ``s = (t - t0)/h`` (standard Hermite basis):
    ``y = (2s^3 - 3s^2 + 1) y0 + (s^3 - 2s^2 + s) h dy0 + (-2s^3 + 3s^2) y1 + (s^3 - s^2) h dy1``.
    All arguments broadcast together (NumPy rules): for (N, 3) values at (N,)
    times, pass the times with shape (N, 1).  Exact for cubics.
    """
    h = np.asarray(t1, dtype=float) - np.asarray(t0, dtype=float)
    s = (np.asarray(t, dtype=float) - t0) / h
    s2 = s * s
    s3 = s2 * s
    h00 = 2.0 * s3 - 3.0 * s2 + 1.0
    h10 = s3 - 2.0 * s2 + s
    h01 = -2.0 * s3 + 3.0 * s2
    h11 = s3 - s2
    y = h00 * y0 + h10 * h * dy0 + h01 * y1 + h11 * h * dy1
    # d/dt = (d/ds) / h
    d00 = 6.0 * s2 - 6.0 * s
    d10 = 3.0 * s2 - 4.0 * s + 1.0
    d11 = 3.0 * s2 - 2.0 * s
    dy = d00 * (np.asarray(y0) - y1) / h + d10 * dy0 + d11 * dy1
    return y, dy


def bracket(t_table, t) -> tuple[np.ndarray, np.ndarray]:
    """Clamped time(s) and the row index k of the bracketing interval
    ``[t_table[k], t_table[k+1]]``: k is the largest index with
    ``t_table[k] <= t``, capped to ``len(t_table) - 2`` (SEMANTICS: times
    outside the table clamp to its ends)."""
    t_table = np.asarray(t_table, dtype=float)
    tc = np.clip(np.asarray(t, dtype=float), t_table[0], t_table[-1])
    k = np.searchsorted(t_table, tc, side="right") - 1
    k = np.clip(k, 0, t_table.shape[0] - 2)
    return tc, k


def tabulated_state(t_table, R, V, A, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """r (m), v (m/s), a (m/s^2) of a complete table at ``t`` (s; scalar ->
    (3,), (M,) -> (M, 3)) per SEMANTICS.md: r the cubic Hermite interpolant of
    (r, v) on the bracketing rows, v the cubic Hermite interpolant of (v, a),
    a linear in time; t clamped to [t_table[0], t_table[-1]].

    ``t_table`` (N,) strictly increasing, N >= 2; ``R``, ``V``, ``A`` (N, 3).
    """
    t_table = np.asarray(t_table, dtype=float)
    R = np.asarray(R, dtype=float)
    V = np.asarray(V, dtype=float)
    A = np.asarray(A, dtype=float)
    tc, k = bracket(t_table, t)
    t0 = t_table[k][..., None]
    t1 = t_table[k + 1][..., None]
    tt = tc[..., None]
    r, _ = hermite(t0, t1, R[k], V[k], R[k + 1], V[k + 1], tt)
    v, _ = hermite(t0, t1, V[k], A[k], V[k + 1], A[k + 1], tt)
    s = (tt - t0) / (t1 - t0)
    a = (1.0 - s) * A[k] + s * A[k + 1]
    return r, v, a


def orbit_state(times, R, V, A, t, accel: Callable[[np.ndarray], np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orbiter nominal state at ``t`` from an :func:`rk4_orbit` solution:
    r and v as :func:`tabulated_state`, and ``a = accel(r)`` (SEMANTICS.md,
    Orbiter).  At a grid time this returns the RK4 values exactly.  With an
    array ``t``, ``accel`` receives an (M, 3) array (as
    :func:`lincov.astro.gravity.acceleration` accepts)."""
    r, v, _ = tabulated_state(times, R, V, A, t)
    return r, v, np.asarray(accel(r), dtype=float)


def rotating_to_inertial(w, t, r_b, v_b, a_b) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inertial r, v, a of a point given in a body's rotating frame (a rover).

    ``w`` (3,) body rotation vector (rad/s); ``t`` (s) scalar or (N,);
    ``r_b`` (m), ``v_b`` (m/s), ``a_b`` (m/s^2) body-frame position and its
    first two body-frame time derivatives, (3,) or (N, 3).  SEMANTICS.md
    (transport theorem), with ``R = body_to_inertial(w, t)``:
    ``r = R r_b``, ``v = R (v_b + w x r_b)``, ``a = R (a_b + 2 w x v_b + w x (w x r_b))``.
    """
    w = np.asarray(w, dtype=float).reshape(3)
    r_b = np.asarray(r_b, dtype=float)
    v_b = np.asarray(v_b, dtype=float)
    a_b = np.asarray(a_b, dtype=float)
    Rm = body_to_inertial(w, t)
    wr = np.cross(w, r_b)
    r = np.einsum("...ij,...j->...i", Rm, r_b)
    v = np.einsum("...ij,...j->...i", Rm, v_b + wr)
    a = np.einsum("...ij,...j->...i", Rm, a_b + 2.0 * np.cross(w, v_b) + np.cross(w, wr))
    return r, v, a


def fixed_point_state(w, t, r_b) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inertial r, v, a of a point fixed in a rotating body (a beacon).

    SEMANTICS.md: ``r = R(t) r_b``, ``v = w x r``, ``a = w x (w x r)``.
    ``w`` (3,) rad/s, ``t`` s (scalar or (N,)), ``r_b`` (3,) m.
    """
    w = np.asarray(w, dtype=float).reshape(3)
    r = np.einsum("...ij,j->...i", body_to_inertial(w, t), np.asarray(r_b, dtype=float).reshape(3))
    v = np.cross(w, r)
    return r, v, np.cross(w, v)
