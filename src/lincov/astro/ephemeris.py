"""Body positions from JPL SPK kernels, read with ``jplephem`` (docs/SEMANTICS.md "Bodies").

A kernel holds Chebyshev segments (center -> target); a body's position
relative to the solar-system barycentre is the sum of the segments down its
chain to id 0, and a body's position in a mission is that of the body less
that of the mission's root.  Axes: the kernel's, ICRF (DE4xx), the inertial
axes of lincov.  Time: simulation time t (s) is the TDB Julian date
``epoch + t/86400``, passed to jplephem as two parts to keep its precision.
Velocities come with the positions (Chebyshev derivatives); accelerations
are the central difference of the velocities over +-60 s (error ~h^2 a'''/6,
below 1e-12 m/s^2 for the Moon and the planets).

Units out: m, m/s, m/s^2.
"""
from __future__ import annotations

import numpy as np

_KM = 1000.0
_DAY = 86400.0
_H = 60.0  # s, central-difference step of the acceleration
J2000_JD = 2451545.0  # 2000-01-01T12:00:00 TDB


class EphemerisError(ValueError):
    """``kind`` is "file" (unreadable kernel, body not in it) or "span" (times outside it)."""

    def __init__(self, message: str, kind: str = "file", hint: str = ""):
        super().__init__(message)
        self.kind = kind
        self.hint = hint


class Kernel:
    """The state of ``target`` relative to ``origin`` (NAIF ids) from an SPK file,
    for simulation times from the TDB Julian date ``epoch_jd``."""

    def __init__(self, path: str, target: int, origin: int, epoch_jd: float):
        from jplephem.spk import SPK

        try:
            self.spk = SPK.open(path)
        except (OSError, ValueError) as err:
            raise EphemerisError(f"cannot read the SPK file: {err}") from None
        self.path = path
        self.epoch_jd = float(epoch_jd)
        self.epoch_1 = float(np.floor(epoch_jd))
        self.epoch_2 = float(epoch_jd) - self.epoch_1
        tc, oc = self._chain(target), self._chain(origin)
        self._all = tc + oc
        # segments both chains hold cancel: leave them out (the Earth-Moon barycentre's
        # 1 au would otherwise cost ~1e-5 m of rounding in the Moon's geocentric position)
        common = {id(s) for s in tc} & {id(s) for s in oc}
        self.target = [s for s in tc if id(s) not in common]
        self.origin = [s for s in oc if id(s) not in common]

    def _chain(self, naif: int) -> list:
        by_target = {}
        for seg in self.spk.segments:
            by_target.setdefault(seg.target, seg)
        out, cur, seen = [], naif, set()
        while cur != 0:
            if cur not in by_target or cur in seen:
                have = ", ".join(str(t) for t in sorted(by_target))
                raise EphemerisError(f"NAIF id {naif} is not in the kernel (no segment reaches {cur} "
                                     f"from the barycentre); its targets are {have}",
                                     hint="give the body's naif_id, or use a kernel that holds it")
            seen.add(cur)
            seg = by_target[cur]
            out.append(seg)
            cur = seg.center
        return out

    def span_jd(self) -> tuple[float, float]:
        segs = self._all
        return max(s.start_jd for s in segs), min(s.end_jd for s in segs)

    def check_span(self, t0: float, t1: float) -> None:
        lo, hi = self.span_jd()
        a = self.epoch_jd + (t0 - _H) / _DAY
        b = self.epoch_jd + (t1 + _H) / _DAY
        if a < lo or b > hi:
            def iso(jd):
                import datetime as dt

                return (dt.datetime(2000, 1, 1, 12) + dt.timedelta(days=jd - J2000_JD)).isoformat(timespec="seconds")

            raise EphemerisError(f"the run ({iso(a)} to {iso(b)} TDB) is outside the kernel's span "
                                 f"({iso(lo)} to {iso(hi)} TDB)", kind="span",
                                 hint="move the simulation epoch into the kernel's span, or use a kernel that covers it")

    def _sum(self, segs, t) -> tuple[np.ndarray, np.ndarray]:
        r = np.zeros((3, t.shape[0]))
        v = np.zeros_like(r)
        tdb2 = self.epoch_2 + t / _DAY
        for seg in segs:
            p, dp = seg.compute_and_differentiate(self.epoch_1, tdb2)
            r += np.asarray(p).reshape(3, -1)
            v += np.asarray(dp).reshape(3, -1)
        return r, v

    def position_velocity(self, t) -> tuple[np.ndarray, np.ndarray]:
        """(N, 3) r (m) and v (m/s) of target less origin at simulation times ``t`` (s)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        rt, vt = self._sum(self.target, t)
        ro, vo = self._sum(self.origin, t)
        return ((rt - ro) * _KM).T, ((vt - vo) * (_KM / _DAY)).T

    def state(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        r, v = self.position_velocity(t)
        _, vp = self.position_velocity(t + _H)
        _, vm = self.position_velocity(t - _H)
        return r, v, (vp - vm) / (2.0 * _H)
