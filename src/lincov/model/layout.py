"""The error state vector layout: the only place state indices are assigned.

Thesis figure 2-1 and section 4.4: the vector is arranged by platform; each
platform's part starts with its position and velocity errors (beacons:
position only, in the body frame), followed by the error terms of the sensors
coupled to them (sensors with a velocity-error contribution or whose rates use
the host's position or velocity errors), then the terms of the other sensors.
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
        manifs = list(p.sensors.values())
        coupled = [m for m in manifs if is_coupled(mission.sensors[m.sensor], m)]
        rest = [m for m in manifs if m not in coupled]
        for m in coupled + rest:
            sensor = mission.sensors[m.sensor]
            for name, term in sensor.error_terms.items():
                if name not in m.model:
                    continue
                add(f"{m.path}.{name}", term.shape, si_units(term.units), name in m.consider,
                    p.name, name, m.path)
    return Layout(tuple(states), tuple(groups))
