"""Mission -> Problem: the automatic formulation of thesis chapter 4.3-4.4."""
from __future__ import annotations

import numpy as np

from lincov.model.dynamics import formulate_dynamics
from lincov.model.expressions import FormulationError, fail
from lincov.model.initial import initial_covariance
from lincov.model.layout import lay_out
from lincov.model.measurements import formulate_measurements
from lincov.model.pairs import kept_pairs
from lincov.model.problem import (Body, path_indices, FixedTrajectory, OrbiterTrajectory, Phase, Problem, Simulation,
                                  TabulatedTrajectory)
from lincov.model.signals import World, platform_signals
from lincov.spec.diagnostics import Diagnostic
from lincov.spec.mission import Mission, Span


def _bodies(mission: Mission) -> tuple[Body, ...]:
    bodies = list(mission.bodies.values())
    if len(bodies) > 1:
        fail(bodies[1].span, f"missions with several bodies are not yet supported (found {', '.join(mission.bodies)})",
             "keep the one body the platforms move about; several bodies come with a later version")
    return tuple(Body(b.name, b.mu, b.radius, b.atmosphere_height, tuple(b.rotation), b.j2, b.gravity)
                 for b in bodies)


def _trajectories(mission: Mission):
    from lincov.astro.orbits import elements_to_state
    from lincov.astro.surface import geodetic_to_body_fixed
    from lincov.model.trajectory_files import TrajectoryFileError, read_trajectory

    out = []
    for p in mission.platforms.values():
        if p.type == "orbiter":
            el = p.elements
            body = mission.bodies[p.central_body]
            r, v = elements_to_state(el.a, el.e, el.i, el.raan, el.argp, el.nu, body.mu)
            out.append(OrbiterTrajectory(p.name, body.name, tuple(map(float, r)), tuple(map(float, v))))
        elif p.type == "beacon":
            body = mission.bodies[p.body]
            rb = geodetic_to_body_fixed(p.latitude, p.longitude, p.altitude, body.radius)
            out.append(FixedTrajectory(p.name, body.name, tuple(map(float, rb))))
        else:
            tf = p.trajectory
            try:
                data = read_trajectory(tf.file, tf.columns, tf.frame)
            except TrajectoryFileError as err:
                # point at the offending row of the data file itself, and say who uses it
                span = Span(tf.file, err.row, err.column or 1) if err.row else tf.span
                raise FormulationError([Diagnostic(span, f"trajectory of {p.name}: {err.message}",
                                                   f"the file is named at {tf.span}")]) from None
            sim = mission.simulation
            if data.t[0] > sim.start + 1e-9 or data.t[-1] < sim.end - 1e-9:
                fail(tf.span, f"trajectory of {p.name} covers {data.t[0]:g} s to {data.t[-1]:g} s, the run "
                              f"{sim.start:g} s to {sim.end:g} s", "extend the file or shorten the simulation")
            body = p.central_body if p.type == "vehicle" else p.body
            out.append(TabulatedTrajectory(p.name, data.t, data.r, data.v, data.a,
                                           "body_fixed" if p.type == "rover" else tf.frame, body, tf.file))
    return tuple(out)


def _simulation(mission: Mission) -> Simulation:
    sim = mission.simulation
    consider = any(m.consider for p in mission.platforms.values() for m in p.sensors.values()) or any(
        p.consider for p in mission.platforms.values())
    # `auto` is the cheapest valid form (thesis 2.5.2); spec/load.py has already refused
    # optimal and reduced where they are not valid
    update = sim.update
    if update == "auto":
        update = "shepperd" if consider else "reduced"
    return Simulation(
        start=sim.start, end=sim.end,
        phases=tuple(Phase(until, step) for until, step in sim.phases),
        underweighting=sim.underweighting, integrator=sim.integrator, update=update,
        output_every=sim.output_every, covariance_times=tuple(sim.covariance_times))


def formulate(mission: Mission) -> Problem:
    """Formulate a validated Mission into a Problem (raises FormulationError,
    a SpecError, with diagnostics)."""
    bodies = _bodies(mission)
    world = World(mission)
    layout = lay_out(mission)
    if not layout.states:
        raise FormulationError([Diagnostic(Span(mission.source, 1, 1),
                                           "the mission has no error states: it has no platform to analyse",
                                           "add a platform (docs/LANGUAGE.md section 6)")])
    signals = tuple(s for name in mission.platforms for s in platform_signals(name))
    symbols = {s.symbol for s in signals}
    F, Q = formulate_dynamics(mission, layout, world, symbols)
    schedules, measurements = formulate_measurements(mission, layout, world)
    P0 = initial_covariance(mission, layout, world)

    return Problem(
        name=mission.name,
        states=layout.states,
        groups=layout.groups,
        bodies=bodies,
        trajectories=_trajectories(mission),
        signals=signals,
        F=F, Q=Q,
        schedules=schedules,
        measurements=measurements,
        simulation=_simulation(mission),
        P0=np.asarray(P0, dtype=float),
        spec_sha256=mission.spec_sha256,
        outputs=tuple(mission.outputs),
        kept_pairs=kept_pairs(layout.groups, mission.outputs, lambda path: path_indices(layout.groups, path)),
        source=mission.source,
        # what the analysis stage needs to read output expressions without the mission file
        meta={"frames": dict(mission.frames), "constants": dict(mission.constants),
              "attitudes": {p.name: p.attitude for p in mission.platforms.values() if p.attitude}},
    )
