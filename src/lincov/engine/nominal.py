"""Nominal trajectories and signals at the stage times (docs/SEMANTICS.md "Nominal states").

Every platform's inertial r, v, a and specific force S = a - g(r) are
computed once for the whole time grid: at every step boundary ``t_k`` and at
every step midpoint ``(t_k + t_{k+1})/2`` (the RK4 stage times).  The kernels
are ``lincov.astro`` (orbit RK4, Hermite interpolation, tables, rotating
frames); this module only applies them to a Problem.

Thesis 2.3.1: orbiters are integrated under their central body's gravity,
beacons move with their body's rotation, rovers and vehicles come from
tables.  Single-body missions: the body sits at the inertial origin.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lincov.astro import gravity, propagation, rotation
from lincov.model.problem import (
    Body,
    FixedTrajectory,
    OrbiterTrajectory,
    Problem,
    TabulatedTrajectory,
)

_QUANTITY = {"r": 0, "v": 1, "a": 2, "S": 3}


def gravity_of(body: Body | None):
    """g(r) of a body's gravity model (point mass, J2 or zonal, as the formulation), for (3,) or (N, 3) positions; zero in free space."""
    if body is None:
        return lambda r: np.zeros_like(np.asarray(r, dtype=float))
    pole = rotation.pole(body.rotation)  # the J2 (zonal) axis (SEMANTICS)
    return lambda r: gravity.body_acceleration(r, body.mu, body.radius, body.gravity, body.j2, body.zonals, pole)


@dataclass(frozen=True, eq=False)
class PlatformStates:
    """(4, K, 3) arrays of r, v, a, S at the boundaries (K = N+1) and midpoints (K = N)."""

    boundary: np.ndarray
    midpoint: np.ndarray


class Nominal:
    """Every platform's nominal state at the stage times of ``times``."""

    def __init__(self, problem: Problem, times: np.ndarray):
        self.problem = problem
        self.times = np.asarray(times, dtype=float)
        self.mid_times = 0.5 * (self.times[:-1] + self.times[1:])
        self.platforms: dict[str, PlatformStates] = {}
        self._orbits = self._integrate_orbiters(problem)
        for tr in problem.trajectories:
            self.platforms[tr.name] = self._platform(tr)
        self._signal_index = [(s.obj, _QUANTITY[s.quantity], s.component) for s in problem.signals]
        for obj, _, _ in self._signal_index:
            if obj not in self.platforms and not self._is_body(obj):
                raise ValueError(f"signal of unknown object {obj!r}: not a trajectory or body of the Problem")

    def _is_body(self, name: str) -> bool:
        return any(b.name == name for b in self.problem.bodies)

    def _body(self, name: str | None) -> Body | None:
        return None if name is None else self.problem.body(name)

    # ---------------------------------------------------------------- platforms
    def _integrate_orbiters(self, problem: Problem) -> dict:
        """name -> (R, V, A) of every orbiter on the grid: the orbiters of one central body are
        integrated together (:func:`lincov.astro.propagation.rk4_orbits`, row by row the values
        of each one's own :func:`~lincov.astro.propagation.rk4_orbit`)."""
        groups: dict = {}
        for tr in problem.trajectories:
            if isinstance(tr, OrbiterTrajectory):
                groups.setdefault(tr.body, []).append(tr)
        out = {}
        for body, trs in groups.items():
            r0 = np.array([np.asarray(tr.r0, dtype=float).reshape(3) for tr in trs])
            v0 = np.array([np.asarray(tr.v0, dtype=float).reshape(3) for tr in trs])
            R, V, A = propagation.rk4_orbits(r0, v0, self.times, gravity_of(self._body(body)))
            for p, tr in enumerate(trs):
                out[tr.name] = (R[:, p], V[:, p], A[:, p])
        return out

    def _platform(self, tr) -> PlatformStates:
        t, tm = self.times, self.mid_times
        if isinstance(tr, OrbiterTrajectory):
            body = self._body(tr.body)
            g = gravity_of(body)
            # SEMANTICS, Orbiter: one classical RK4 step per simulation step
            R, V, A = self._orbits[tr.name]
            # midpoints: r Hermite of (r, v), v Hermite of (v, a), a = g(r_mid)
            t0, t1, tt = t[:-1, None], t[1:, None], tm[:, None]
            rm, _ = propagation.hermite(t0, t1, R[:-1], V[:-1], R[1:], V[1:], tt)
            vm, _ = propagation.hermite(t0, t1, V[:-1], A[:-1], V[1:], A[1:], tt)
            am = np.asarray(g(rm), dtype=float).reshape(-1, 3)
            zb, zm = np.zeros_like(R), np.zeros_like(rm)
            return PlatformStates(np.stack([R, V, A, zb]), np.stack([rm, vm, am, zm]))
        if isinstance(tr, TabulatedTrajectory):
            body = self._body(tr.body)
            g = gravity_of(body)

            def at(times):
                r, v, a = propagation.tabulated_state(tr.t, tr.r, tr.v, tr.a, times)
                r, v, a = (np.asarray(x, dtype=float).reshape(-1, 3) for x in (r, v, a))
                if tr.frame == "body_fixed":
                    if body is None:
                        raise ValueError(f"{tr.name}: a body-fixed table needs a body")
                    r, v, a = propagation.rotating_to_inertial(body.rotation, times, r, v, a)
                s = a - np.asarray(g(r), dtype=float).reshape(-1, 3)
                return np.stack([r, v, a, s])

            return PlatformStates(at(t), at(tm))
        if isinstance(tr, FixedTrajectory):
            body = self._body(tr.body)
            g = gravity_of(body)

            def at(times):
                r, v, a = propagation.fixed_point_state(body.rotation, times, tr.r_body)
                r, v, a = (np.asarray(x, dtype=float).reshape(-1, 3) for x in (r, v, a))
                return np.stack([r, v, a, a - np.asarray(g(r), dtype=float).reshape(-1, 3)])

            return PlatformStates(at(t), at(tm))
        raise TypeError(f"unknown trajectory type {type(tr).__name__}")

    # ------------------------------------------------------------------ signals
    def signals(self, stage: str, k0: int, k1: int) -> np.ndarray:
        """``(n_signals, k1 - k0)`` signal values at boundaries (``stage ==
        "boundary"``) or midpoints (``"midpoint"``) ``k0 .. k1-1``, in
        ``Problem.signals`` order.  Bodies sit at the inertial origin."""
        out = np.zeros((len(self._signal_index), k1 - k0))
        for i, (obj, q, c) in enumerate(self._signal_index):
            ps = self.platforms.get(obj)
            if ps is None:
                continue  # a body: single-body missions put it at the origin, at rest
            arr = ps.boundary if stage == "boundary" else ps.midpoint
            out[i] = arr[q, k0:k1, c]
        return out

    def objects(self) -> list[str]:
        """Every platform, then every body (names), as stored in results."""
        return list(self.platforms) + [b.name for b in self.problem.bodies if b.name not in self.platforms]

    def boundary_states(self, name: str, rows: np.ndarray) -> np.ndarray:
        """(3, len(rows), 3) r, v, a of an object at boundary indices ``rows``."""
        ps = self.platforms.get(name)
        if ps is None:
            return np.zeros((3, len(rows), 3))
        return ps.boundary[:3, rows, :]
