"""The error state vector layout: the only place state indices are assigned.

Thesis figure 2-1 and section 4.4: the vector is arranged by platform; each
platform's part starts with its position and velocity errors (beacons:
position only, in the body frame), followed by the error terms of the sensors
coupled to them (sensors with a velocity-error contribution or whose rates use
the host's position or velocity errors, and sensors coupled to each other
through their error terms, ``host.imu.misalignment``, kept together), then the
terms of the other sensors.
Terms left out of a manifestation's ``model`` get no state.
"""
from __future__ import annotations

from dataclasses import dataclass

from lincov import expr as ex
from lincov.model.problem import State, StateGroup, find_group
from lincov.spec.mission import Manifestation, Mission, SensorDef

def si_units(units: str) -> str:
    """Printable SI units of an error term's declared units ("ppm" -> "1", "km" -> "m")."""
    from lincov.spec.quantities import UREG  # lincov's one unit registry

    try:
        q = UREG.Quantity(1.0, units).to_base_units()
    except Exception:  # units were validated by spec; keep what was written if pint cannot say
        return units
    text = f"{q.units:~}".replace(" ", "")
    return text or "1"



def is_coupled(sensor: SensorDef, manifestation: Manifestation) -> bool:
    """Thesis 2.5.2: a sensor whose terms feed the host's velocity error or
    whose rates use host.dr / host.dv goes first, next to the host states."""
    if sensor.velocity_error is not None:
        return True
    for term in manifestation.model:
        rate = sensor.error_terms[term].rate
        if rate is not None and any(n.startswith(("host.dr", "host.dv")) for n, _ in ex.names_in(rate.tree)):
            return True
    return False


def coupled_target(mission: Mission, platform: str, ref: str) -> tuple[Manifestation, str]:
    """The manifestation and term a coupled reference ``host.<sensor>.<term>``
    (``ref`` = "<sensor>.<term>") names on ``platform``: its one manifestation of
    that sensor definition (spec/platforms.py checked there is exactly one,
    modelling the term)."""
    sensor, term = ref.split(".", 1)
    for m in mission.platforms[platform].sensors.values():
        if m.sensor == sensor:
            return m, term
    raise KeyError(f"{platform} carries no {sensor}")


def _clusters(mission: Mission, manifs: list[Manifestation]) -> list[list[Manifestation]]:
    """Manifestations of one platform joined by coupled references (issue 14),
    in the order written: each cluster is kept together in the state vector."""
    parent = {m.path: m.path for m in manifs}

    def root(x):
        while parent[x] != x:
            x = parent[x]
        return x

    for m in manifs:
        for ref in mission.sensors[m.sensor].coupled:
            other, _ = coupled_target(mission, m.platform, ref)
            a, b = root(m.path), root(other.path)
            if a != b:
                parent[max(a, b)] = min(a, b)
    out: dict[str, list[Manifestation]] = {}
    for m in manifs:
        out.setdefault(root(m.path), []).append(m)
    return list(out.values())


@dataclass(frozen=True)
class Layout:
    states: tuple[State, ...]
    groups: tuple[StateGroup, ...]

    def group(self, path: str) -> StateGroup:
        return find_group(self.groups, path)

    def has(self, path: str) -> bool:
        return any(g.path == path for g in self.groups)


def lay_out(mission: Mission) -> Layout:
    states: list[State] = []
    groups: list[StateGroup] = []

    def add(path, size, units, consider, owner, term, sensor=None):
        start = len(states)
        for k in range(size):
            states.append(State(f"{path}[{k}]" if size == 3 else path, units, consider))
        groups.append(StateGroup(path, start, len(states), owner, term, sensor))

    for p in mission.platforms.values():
        add(f"{p.name}.r", 3, "m", "position" in p.consider, p.name, "r")
        if p.type != "beacon":
            add(f"{p.name}.v", 3, "m/s", "velocity" in p.consider, p.name, "v")
        # coupled sensors first (to the host, or to each other: thesis figure 2-1), each
        # cluster of sensors coupled through their error terms kept together
        clusters = _clusters(mission, list(p.sensors.values()))
        first = [c for c in clusters if len(c) > 1 or any(is_coupled(mission.sensors[m.sensor], m) for m in c)]
        ordered = [m for c in first + [c for c in clusters if c not in first] for m in c]
        for m in ordered:
            sensor = mission.sensors[m.sensor]
            for name, term in sensor.error_terms.items():
                if name not in m.model:
                    continue
                add(f"{m.path}.{name}", term.shape, si_units(term.units), name in m.consider,
                    p.name, name, m.path)
    return Layout(tuple(states), tuple(groups))
