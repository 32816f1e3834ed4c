"""Write rover.csv: a Mars rover driving due east from Jezero crater's floor.

Body-fixed (Mars geographic) positions on the catalog's sphere, radius
3396.19 km (IAU WGCCRE 2015), at latitude 18.4447 deg N from east longitude
77.4508 deg (the Perseverance landing site, Octavia E. Butler Landing),
driving east at 4.2 cm/s (150 m/h, about Perseverance's autonomous-drive
speed), one row a minute for 12 h.  lincov differentiates the velocity and
acceleration columns.  Run: python make_rover_trajectory.py
"""
from __future__ import annotations

import math
from pathlib import Path

RADIUS = 3396.19e3  # m
LAT = math.radians(18.4447)
LON0 = math.radians(77.4508)
SPEED = 0.042  # m/s
END = 12 * 3600.0
STEP = 60.0


def main() -> None:
    rows = ["t,x,y,z"]
    n = int(END / STEP) + 1
    for k in range(n):
        t = k * STEP
        lon = LON0 + SPEED * t / (RADIUS * math.cos(LAT))
        x = RADIUS * math.cos(LAT) * math.cos(lon)
        y = RADIUS * math.cos(LAT) * math.sin(lon)
        z = RADIUS * math.sin(LAT)
        rows.append(f"{t:.1f},{x:.6f},{y:.6f},{z:.6f}")
    Path(__file__).with_name("rover.csv").write_text("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
