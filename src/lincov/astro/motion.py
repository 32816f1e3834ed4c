"""Motion of the celestial bodies of a mission (docs/SEMANTICS.md "Bodies").

The root of the ``central_body`` tree sits at the inertial origin, at rest.
Every other body moves on a Keplerian conic about its central body: relative
two-body motion with ``mu = mu_central + mu_body`` (Battin 1987, ch. 3: the
relative motion of two point masses), from its elements at the simulation
start, in the inertial axes.  Its inertial state is the sum of the relative
states down the chain to the root.

The inertial axes are equatorial (ICRF / EME2000).  Elements written in the
ecliptic axes of J2000 (the catalog's planets, after Standish) are turned
about the x axis (the equinox) by the obliquity of the ecliptic at J2000,
``eps0 = 84381.406 arcsec`` (IAU 2006 precession, Capitaine et al. 2003;
IERS Conventions 2010, eq. 5.40).

Units: m, m/s, m/s^2, s, rad.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lincov.astro.orbits import elements_to_state, kepler_propagate

#: obliquity of the ecliptic at J2000, rad (IAU 2006: 84381.406 arcsec)
OBLIQUITY_J2000 = math.radians(84381.406 / 3600.0)


def ecliptic_to_equatorial(eps: float = OBLIQUITY_J2000) -> np.ndarray:
    """DCM from ecliptic to equatorial axes, a rotation about the common x axis
    (the equinox) by the obliquity: ``x_eq = R1(-eps) x_ecl``."""
    c, s = math.cos(eps), math.sin(eps)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


@dataclass(frozen=True)
class Conic:
    """A body's relative two-body motion about ``central``: the relative state
    ``r0`` (m), ``v0`` (m/s) at time ``t0`` (s) under ``mu`` (m^3/s^2, the sum of
    the two GMs), in the inertial axes."""

    central: str
    mu: float
    r0: tuple[float, float, float]
    v0: tuple[float, float, float]
    t0: float


def conic_from_elements(central: str, mu_central: float, mu_body: float, a: float, e: float, i: float,
                        raan: float, argp: float, nu: float, t0: float, axes: str = "equatorial") -> Conic:
    mu = mu_central + mu_body
    r, v = elements_to_state(a, e, i, raan, argp, nu, mu)
    if axes == "ecliptic":
        M = ecliptic_to_equatorial()
        r, v = M @ r, M @ v
    elif axes != "equatorial":
        raise ValueError(f"orbit axes must be equatorial or ecliptic (got {axes!r})")
    return Conic(central, mu, tuple(map(float, r)), tuple(map(float, v)), float(t0))


def conic_state(c: Conic, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Relative r, v, a of a conic at times ``t`` (s, (N,)) -> three (N, 3) arrays;
    ``a = -mu r/|r|^3``."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    r, v = kepler_propagate(c.r0, c.v0, c.mu, t - c.t0)
    r = np.asarray(r).reshape(-1, 3)
    v = np.asarray(v).reshape(-1, 3)
    rn = np.linalg.norm(r, axis=-1, keepdims=True)
    return r, v, -c.mu * r / rn**3


def body_states(conics: dict[str, Conic], name: str, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inertial r, v, a of body ``name`` at times ``t`` ((N,) s): zero for the root
    (a body without a conic), else its conic plus its central body's state."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    r = np.zeros((t.shape[0], 3))
    v = np.zeros_like(r)
    a = np.zeros_like(r)
    seen = set()
    while name in conics:
        if name in seen:
            raise ValueError(f"the central_body chain of {name!r} loops")
        seen.add(name)
        c = conics[name]
        dr, dv, da = conic_state(c, t)
        r, v, a = r + dr, v + dv, a + da
        name = c.central
    return r, v, a
