"""Derive the numbers of src/lincov/library/bodies/catalog.yaml that are not
copied verbatim from a table: rotation vectors (rad/s) from the IAU WGCCRE
prime-meridian rates (deg/day), and the classical elements (argp, true
anomaly) from the JPL approximate mean elements at J2000.

Sources (numbers typed in below, as published):
- Archinal et al. (2018), "Report of the IAU Working Group on Cartographic
  Coordinates and Rotational Elements: 2015", Celest. Mech. Dyn. Astr. 130:22,
  Tables 1-2: W = W0 + Wdot * d, Wdot in deg/day.
- E. M. Standish, "Keplerian Elements for Approximate Positions of the Major
  Planets" (JPL Solar System Dynamics), Table 1 (J2000 ecliptic and equinox,
  valid 1800-2050): a (au), e, I, L, long. perihelion, long. node (deg).
- Moon: mean elements of date J2000 from J. Meeus, "Astronomical Algorithms"
  (2nd ed., 1998), ch. 47 (Chapront ELP-2000/82 mean arguments): L' =
  218.3164477, perigee longitude 83.3532465, node longitude 125.0445479 deg;
  e = 0.0549, i = 5.145 deg to the ecliptic (NASA GSFC Moon Fact Sheet).

Run: python scripts/make_catalog_elements.py  (numpy only, deterministic).
"""
from __future__ import annotations

import math

DAY = 86400.0  # s

# IAU WGCCRE 2015 prime-meridian rates, deg/day (Archinal et al. 2018)
W_DOT = {
    "sun": 14.1844000,
    "mercury": 6.1385108,
    "venus": -1.4813688,
    "earth": 360.9856235,
    "mars": 350.89198226,
    "jupiter": 870.5360000,
    "saturn": 810.7939024,
    "uranus": -501.1600928,
    "neptune": 536.3128492,
    "moon": 13.17635815,
}

# Standish Table 1: a [au], e, I, L, varpi, Omega [deg] at J2000
STANDISH = {
    "mercury": (0.38709927, 0.20563593, 7.00497902, 252.25032350, 77.45779628, 48.33076593),
    "venus": (0.72333566, 0.00677672, 3.39467605, 181.97909950, 131.60246718, 76.67984255),
    "earth": (1.00000261, 0.01671123, -0.00001531, 100.46457166, 102.93768193, 0.0),
    "mars": (1.52371034, 0.09339410, 1.84969142, -4.55343205, -23.94362959, 49.55953891),
    "jupiter": (5.20288700, 0.04838624, 1.30439695, 34.39644051, 14.72847983, 100.47390909),
    "saturn": (9.53667594, 0.05386179, 2.48599187, 49.95424423, 92.59887831, 113.66242448),
    "uranus": (19.18916464, 0.04725744, 0.77263783, 313.23810451, 170.95427630, 74.01692503),
    "neptune": (30.06992276, 0.00859048, 1.77004347, -55.12002969, 44.96476227, 131.78422574),
}
# IAU WGCCRE 2015 north poles at J2000 (T = d = 0), Archinal et al. (2018) Tables 1-2:
# right ascension alpha0 and declination delta0 (deg) of the ICRF.  Neptune and the Moon
# carry the report's periodic terms, evaluated at J2000 below.
POLES = {
    "sun": (286.13, 63.87),
    "mercury": (281.0103, 61.4155),
    "venus": (272.76, 67.16),
    "earth": (0.0, 90.0),
    "mars": (317.269202, 54.432516),
    "jupiter": (268.056595, 64.495303),
    "saturn": (40.589, 83.537),
    "uranus": (257.311, -15.175),
}


def neptune_pole() -> tuple[float, float]:
    """alpha0 = 299.36 + 0.70 sin N, delta0 = 43.46 - 0.51 cos N, N = 357.85 + 52.316 T."""
    n = math.radians(357.85)
    return 299.36 + 0.70 * math.sin(n), 43.46 - 0.51 * math.cos(n)


def moon_pole() -> tuple[float, float]:
    """The Moon's pole with the report's E1..E13 terms at d = 0 (only those in alpha0, delta0)."""
    E = {1: 125.045, 2: 250.089, 3: 260.008, 4: 176.625, 6: 311.589, 7: 134.963, 10: 15.134, 13: 25.053}
    s = {k: math.sin(math.radians(v)) for k, v in E.items()}
    c = {k: math.cos(math.radians(v)) for k, v in E.items()}
    alpha = (269.9949 - 3.8787 * s[1] - 0.1204 * s[2] + 0.0700 * s[3] - 0.0172 * s[4] + 0.0072 * s[6]
             - 0.0052 * s[10] + 0.0043 * s[13])
    delta = (66.5392 + 1.5419 * c[1] + 0.0239 * c[2] - 0.0278 * c[3] + 0.0068 * c[4] - 0.0029 * c[6]
             + 0.0009 * c[7] + 0.0008 * c[10] - 0.0009 * c[13])
    return alpha, delta


def rotation_vector(name: str) -> tuple[float, float, float]:
    """w = Wdot * (cos d cos a, cos d sin a, sin d), rad/s, in ICRF axes; a negative Wdot
    (Venus, Uranus) points w to the IAU south pole (the right-hand pole)."""
    poles = dict(POLES, neptune=neptune_pole(), moon=moon_pole())
    a, d = (math.radians(x) for x in poles[name])
    rate = math.radians(W_DOT[name]) / DAY
    if name == "earth":
        return (0.0, 0.0, rate)
    return (rate * math.cos(d) * math.cos(a), rate * math.cos(d) * math.sin(a), rate * math.sin(d))


MOON = (0.0549, 218.3164477, 83.3532465, 125.0445479)  # e, L, varpi, Omega [deg]


def true_anomaly(mean_anomaly: float, e: float) -> float:
    """Kepler's equation M = E - e sin E by Newton, then nu from E (rad)."""
    big_e = mean_anomaly if e < 0.8 else math.pi
    for _ in range(50):
        big_e -= (big_e - e * math.sin(big_e) - mean_anomaly) / (1.0 - e * math.cos(big_e))
    return 2.0 * math.atan2(math.sqrt(1.0 + e) * math.sin(big_e / 2.0), math.sqrt(1.0 - e) * math.cos(big_e / 2.0))


def wrap360(deg: float) -> float:
    return deg % 360.0


def main() -> None:
    print("rotation rates (rad/s) = Wdot * pi/180 / 86400:")
    for name, w in W_DOT.items():
        print(f"  {name:8s} {math.radians(w) / DAY: .7e}")
    print("\nrotation vectors (rad/s, ICRF) from the IAU poles:")
    for name in W_DOT:
        w = rotation_vector(name)
        print(f"  {name:8s} rotation: \"[{w[0]:.8e}, {w[1]:.8e}, {w[2]:.8e}] rad/s\"")
    print("\nelements (Standish J2000): argp = varpi - Omega, M = L - varpi, nu from Kepler:")
    for name, (a, e, inc, mean_lon, varpi, node) in STANDISH.items():
        argp = wrap360(varpi - node)
        nu = wrap360(math.degrees(true_anomaly(math.radians(wrap360(mean_lon - varpi)), e)))
        print(f"  {name:8s} a={a:.8f} au e={e:.8f} i={inc:.5f} raan={wrap360(node):.5f} argp={argp:.5f} nu={nu:.5f}")
    e, mean_lon, varpi, node = MOON
    argp = wrap360(varpi - node)
    nu = wrap360(math.degrees(true_anomaly(math.radians(wrap360(mean_lon - varpi)), e)))
    print(f"  moon     e={e} raan={node:.5f} argp={argp:.5f} nu={nu:.5f}")


if __name__ == "__main__":
    main()
