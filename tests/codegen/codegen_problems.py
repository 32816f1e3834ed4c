"""Hand-built Problems for the code generator's tests (no formulation involved).

Each builder returns a small ``lincov.model.problem.Problem`` exercising one
feature of docs/SEMANTICS.md: Gauss-Markov states, a double integrator,
consider states with underweighting, an orbiter with a beacon and line-of-sight
and elevation constraints, off periods, phases, tabulated trajectories
(inertial and body-fixed), rk4 and stm, and every update form.
"""
from __future__ import annotations

import math

import numpy as np
import sympy as sp

from lincov.model.problem import (
    Block,
    Body,
    Constraint,
    FixedTrajectory,
    Measurement,
    OrbiterTrajectory,
    Phase,
    Problem,
    Schedule,
    Signal,
    Simulation,
    State,
    StateGroup,
    T,
    TabulatedTrajectory,
)

EARTH = Body("earth", 3.986004418e14, 6378137.0, 1.0e5, (0.0, 0.0, 7.2921159e-5), 1.08262668e-3, "j2")
EARTH_PM = Body("earth", 3.986004418e14, 6378137.0, 1.0e5, (0.0, 0.0, 7.2921159e-5), 0.0, "point_mass")


def sig(obj: str, q: str, k: int) -> sp.Symbol:
    return sp.Symbol(f"{obj}.{q}[{k}]", real=True)


def signals(*objs: str) -> tuple[Signal, ...]:
    return tuple(Signal(o, q, k, sig(o, q, k)) for o in objs for q in "rvaS" for k in range(3))


def vec(obj: str, q: str) -> sp.ImmutableMatrix:
    return sp.ImmutableMatrix([sig(obj, q, k) for k in range(3)])


def M(rows) -> sp.ImmutableMatrix:
    return sp.ImmutableMatrix(rows)


def eye(k: int, c=1) -> sp.ImmutableMatrix:
    return sp.ImmutableMatrix(sp.eye(k) * sp.sympify(c))


def sim(end=100.0, step=10.0, **kw) -> Simulation:
    phases = kw.pop("phases", (Phase(end, step),))
    return Simulation(start=kw.pop("start", 0.0), end=end, phases=phases, **kw)


def gauss_markov(update="reduced", integrator="rk4") -> Problem:
    """Three first-order Gauss-Markov states (thesis 3.1: F = -1/tau, Q = 2 sigma^2/tau),
    one measured directly at 0.2 Hz, one through a time-varying sensitivity."""
    taus = (50.0, 200.0, 1000.0)
    sig2 = (4.0, 1.0, 0.25)
    states = tuple(State(f"box.drift[{k}]", "m") for k in range(3))
    groups = (StateGroup("box.drift", 0, 3, "box", "drift"),)
    F = (Block(0, 0, M(np.diag([-1.0 / t for t in taus]).tolist()), True, "box.drift markov -1/tau"),)
    Q = (Block(0, 0, M(np.diag([2.0 * s / t for s, t in zip(sig2, taus)]).tolist()), True, "box.drift markov 2 sigma^2/tau"),)
    meas = (
        Measurement("box.meter", "box.meter", "", 0, ((0, sp.Integer(1)),), sp.Float(0.01)),
        Measurement("box.mixer", "box.mixer", "", 1, ((1, sp.cos(T / 100)), (2, sp.sin(T / 100))),
                    sp.Float(0.04) + T / 1e4),
    )
    return Problem(
        name="gauss_markov", states=states, groups=groups, bodies=(), trajectories=(), signals=(),
        F=F, Q=Q, schedules=(Schedule("box.meter", 0.2), Schedule("box.mixer", 0.05)),
        measurements=meas, simulation=sim(200.0, 1.0, update=update, integrator=integrator, output_every=5.0,
                                          covariance_times=(0.0, 63.0, 200.0)),
        P0=np.diag(sig2),
    )


def double_integrator(update="joseph", integrator="rk4", phases=None) -> Problem:
    """x'' = w (white acceleration, q = 1e-4 m^2/s^3) in one axis, position measured:
    F = [[0, 1], [0, 0]], Q = diag(0, q)."""
    states = (State("cart.x", "m"), State("cart.xdot", "m/s"))
    groups = (StateGroup("cart.x", 0, 1, "cart", "x"), StateGroup("cart.xdot", 1, 2, "cart", "xdot"))
    F = (Block(0, 1, M([[1]]), True, "cart.x kinematics dx/dt = xdot"),)
    Q = (Block(1, 1, M([[1e-4]]), True, "cart.xdot white acceleration"),)
    meas = (Measurement("cart.ruler", "cart.ruler", "", 0, ((0, sp.Integer(1)),), sp.Float(0.25)),)
    ph = phases or (Phase(30.0, 0.5), Phase(60.0, 2.0), Phase(101.0, 7.0))
    return Problem(
        name="double_integrator", states=states, groups=groups, bodies=(), trajectories=(), signals=(),
        F=F, Q=Q, schedules=(Schedule("cart.ruler", 1.0 / 3.0, off=((10.0, 20.0), (70.0, 71.0))),),
        measurements=meas,
        simulation=sim(100.0, 1.0, phases=ph, update=update, integrator=integrator, covariance_times=(45.0,)),
        P0=np.diag([100.0, 1.0]),
    )


def static_states(read: bool, update="joseph", integrator="rk4") -> Problem:
    """A cart whose position, a state with no dynamics and no noise, and velocity are
    states 0, 1, 2 (the inactive state between two active ones: rk4 visits the active
    rows 0 and 2, codegen/sparsity.active_runs).  ``read``: state 1 is a random-constant
    acceleration bias, v' = b (F reads the inactive column); else a constant range bias
    of the measurement alone (E's row 1 is mirrored after each step).  Q = q on v, a
    position fix with the bias in it and a velocity fix."""
    states = (State("cart.x", "m"), State("cart.b", "m/s^2" if read else "m"), State("cart.v", "m/s"))
    groups = (StateGroup("cart.x", 0, 1, "cart", "x"), StateGroup("cart.b", 1, 2, "cart", "b"),
              StateGroup("cart.v", 2, 3, "cart", "v"))
    F = (Block(0, 2, M([[1]]), True, "cart.x kinematics dx/dt = v"),
         Block(2, 1, M([[1]]), True, "cart.v driven by the bias dv/dt = b")) if read else (
        Block(0, 2, M([[1]]), True, "cart.x kinematics dx/dt = v"),
        Block(2, 2, M([[-0.02]]), True, "cart.v drag"))
    Q = (Block(2, 2, M([[3e-4]]), True, "cart.v white acceleration"),)
    meas = (Measurement("cart.fix", "cart.fix", "", 0, ((0, sp.Integer(1)), (1, sp.Integer(0 if read else 1))),
                        sp.Float(0.5)),
            Measurement("cart.speed", "cart.speed", "", 1, ((2, sp.Integer(1)),), sp.Float(0.01)))
    P0 = np.array([[50.0, 1.0, 0.5], [1.0, 4.0, 0.2], [0.5, 0.2, 1.0]])
    return Problem(
        name="static_states", states=states, groups=groups, bodies=(), trajectories=(), signals=(),
        F=F, Q=Q, schedules=(Schedule("cart.fix", 0.25), Schedule("cart.speed", 0.5, off=((30.0, 50.0),))),
        measurements=meas,
        simulation=sim(90.0, 1.5, update=update, integrator=integrator, covariance_times=(45.0, 90.0)),
        P0=P0,
    )


def consider_underweight(update="shepperd", integrator="rk4") -> Problem:
    """A random constant bias (consider) added to a Gauss-Markov position, with 30 %
    underweighting: w_hat of the consider state zeroed (SEMANTICS.md)."""
    states = (State("probe.x", "m"), State("probe.v", "m/s"), State("probe.alt.bias", "m", consider=True))
    groups = (StateGroup("probe.x", 0, 1, "probe", "x"), StateGroup("probe.v", 1, 2, "probe", "v"),
              StateGroup("probe.alt.bias", 2, 3, "probe", "bias", "probe.alt"))
    F = (Block(0, 0, M([[0, 1], [0, -0.01]]), True, "probe.x, probe.v kinematics and drag"),)
    Q = (Block(1, 1, M([[2e-4]]), True, "probe.v noise"),)
    meas = (
        Measurement("probe.alt", "probe.alt", "", 0, ((0, sp.Integer(1)), (2, sp.Integer(1))), sp.Float(1.0)),
        Measurement("probe.doppler", "probe.doppler", "", 1, ((1, sp.Float(1.0)),), sp.Float(1e-4)),
    )
    P0 = np.array([[400.0, 2.0, 0.0], [2.0, 0.09, 0.0], [0.0, 0.0, 25.0]])
    return Problem(
        name="consider_underweight", states=states, groups=groups, bodies=(), trajectories=(), signals=(),
        F=F, Q=Q, schedules=(Schedule("probe.alt", 0.1), Schedule("probe.doppler", 0.5, off=((40.0, 60.0),))),
        measurements=meas,
        simulation=sim(120.0, 2.0, update=update, integrator=integrator, underweighting=0.3),
        P0=P0,
    )


def _gravity_gradient(obj: str, mu: float) -> sp.ImmutableMatrix:
    """thesis 3.1: G_R = (3 u u' - I) mu / r^3 in the orbiter's nominal position signals."""
    r = vec(obj, "r")
    rn = sp.sqrt(r.dot(r))
    return sp.ImmutableMatrix((3 * r * r.T / rn**2 - sp.eye(3)) * mu / rn**3)


def orbiter_beacon(update="joseph", integrator="rk4", j2=True) -> Problem:
    """A LEO orbiter (RK4 nominal, point-mass gravity gradient in F) ranging to a
    beacon fixed on the rotating Earth, gated by line of sight past the Earth and a
    10 deg elevation mask; plus a gyro-like Markov term coupled into velocity."""
    body = EARTH if j2 else EARTH_PM
    mu = body.mu
    a = 6778137.0
    vc = math.sqrt(mu / a)
    inc = math.radians(51.6)
    r0 = (a, 0.0, 0.0)
    v0 = (0.0, vc * math.cos(inc), vc * math.sin(inc))
    lat, lon = math.radians(5.0), math.radians(25.0)
    rb = (body.radius * math.cos(lat) * math.cos(lon), body.radius * math.cos(lat) * math.sin(lon), body.radius * math.sin(lat))
    states = tuple(State(f"sat.r[{k}]", "m") for k in range(3)) + tuple(State(f"sat.v[{k}]", "m/s") for k in range(3)) \
        + tuple(State(f"sat.imu.bias[{k}]", "m/s^2") for k in range(3)) + (State("sat.radio.clock", "m"),) \
        + tuple(State(f"site.r[{k}]", "m") for k in range(3))
    groups = (StateGroup("sat.r", 0, 3, "sat", "r"), StateGroup("sat.v", 3, 6, "sat", "v"),
              StateGroup("sat.imu.bias", 6, 9, "sat", "bias", "sat.imu"),
              StateGroup("sat.radio.clock", 9, 10, "sat", "clock", "sat.radio"),
              StateGroup("site.r", 10, 13, "site", "r"))
    G = _gravity_gradient("sat", mu)
    F = (
        Block(0, 3, eye(3), True, "sat.r kinematics dr/dt = v"),
        Block(3, 0, G, False, "sat.v gravity gradient G_R (thesis 3.1)"),
        Block(3, 6, eye(3), True, "sat.v <- sat.imu.bias"),
        Block(6, 6, eye(3, sp.Rational(-1, 300)), True, "sat.imu.bias markov -1/tau"),
    )
    Q = (
        Block(3, 3, eye(3, 1e-8), True, "sat.v process noise"),
        Block(6, 6, eye(3, 2 * 1e-10 / 300), True, "sat.imu.bias markov 2 sigma^2/tau"),
        Block(9, 9, M([[0.01]]), True, "sat.radio.clock random walk"),
    )
    rs, rt = vec("sat", "r"), vec("site", "r")
    d = rs - rt
    rng = sp.sqrt(d.dot(d))
    u = d / rng
    sens = tuple((k, u[k]) for k in range(3)) + ((9, sp.Integer(1)),) + tuple((10 + k, -u[k]) for k in range(3))
    # line of sight past the Earth: closest approach of segment site->sat beyond the radius
    lam = sp.Max(0, sp.Min(1, -(rt.dot(d)) / d.dot(d)))
    closest = rt + lam * d
    los = sp.sqrt(closest.dot(closest)) > body.radius - 1.0
    elev = sp.asin(d.dot(rt) / (rng * sp.sqrt(rt.dot(rt)))) > math.radians(10.0)
    meas = (
        Measurement("sat.radio->site", "sat.radio", "site", 0, sens, sp.Float(25.0) + sp.Float(1e-12) * rng**2,
                    (Constraint("line_of_sight", los, "line of sight sat-site past earth"),
                     Constraint("elevation", elev, "elevation of sat at site >= 10 deg"))),
        Measurement("sat.accel", "sat.accel", "", 1,
                    tuple((6 + k, vec("sat", "S")[k] * 0 + sp.Float(1.0) + vec("sat", "a")[k] / 100) for k in range(3)),
                    sp.Float(1e-12)),
    )
    P0 = np.diag([1e6] * 3 + [1.0] * 3 + [1e-10] * 3 + [100.0] + [25.0] * 3)
    P0[0, 3] = P0[3, 0] = 10.0
    return Problem(
        name="orbiter_beacon", states=states, groups=groups, bodies=(body,),
        trajectories=(OrbiterTrajectory("sat", "earth", r0, v0), FixedTrajectory("site", "earth", rb)),
        signals=signals("sat", "site"), F=F, Q=Q,
        schedules=(Schedule("sat.radio", 0.1, off=((3000.0, 3300.0),)), Schedule("sat.accel", 1.0 / 120.0)),
        measurements=meas,
        simulation=sim(5400.0, 20.0, phases=(Phase(1200.0, 20.0), Phase(5400.0, 30.0)), update=update,
                       integrator=integrator, output_every=60.0, covariance_times=(600.0, 5400.0)),
        P0=P0,
    )


def tabulated(update="joseph", integrator="rk4") -> Problem:
    """A vehicle from a table (inertial) and a rover (body-fixed) on a slowly turning
    body, range between them, F and Q driven by their nominal signals."""
    body = Body("moon", 4.9028e12, 1737400.0, 0.0, (0.0, 0.0, 2.6617e-6), 0.0, "point_mass")
    tt = np.linspace(0.0, 400.0, 21)
    rv = np.stack([1.9e6 + 10.0 * tt, 300.0 * np.sin(tt / 50.0), 1e5 + 0.01 * tt**2], axis=1)
    vv = np.stack([10.0 + 0 * tt, 6.0 * np.cos(tt / 50.0), 0.02 * tt], axis=1)
    av = np.stack([0 * tt, -0.12 * np.sin(tt / 50.0), 0.02 + 0 * tt], axis=1)
    tr = np.linspace(-10.0, 410.0, 8)
    rr = np.stack([1737400.0 + 0 * tr, 2.0 * tr, 0 * tr], axis=1)
    vr = np.stack([0 * tr, 2.0 + 0 * tr, 0 * tr], axis=1)
    ar = np.zeros_like(rr)
    states = tuple(State(f"lander.r[{k}]", "m") for k in range(3)) + tuple(State(f"lander.v[{k}]", "m/s") for k in range(3)) \
        + tuple(State(f"rover.r[{k}]", "m") for k in range(3))
    groups = (StateGroup("lander.r", 0, 3, "lander", "r"), StateGroup("lander.v", 3, 6, "lander", "v"),
              StateGroup("rover.r", 6, 9, "rover", "r"))
    S = vec("lander", "S")
    F = (
        Block(0, 3, eye(3), True, "lander.r kinematics"),
        Block(3, 0, _gravity_gradient("lander", body.mu), False, "lander.v gravity gradient"),
    )
    Q = (Block(3, 3, sp.ImmutableMatrix(sp.diag(*[1e-6 * (1 + S[k] ** 2) for k in range(3)])), False,
               "lander.v accelerometer noise ~ |S|"),
         Block(6, 6, eye(3, 1e-4), True, "rover.r random walk"))
    d = vec("lander", "r") - vec("rover", "r")
    rng = sp.sqrt(d.dot(d))
    u = d / rng
    sens = tuple((k, u[k]) for k in range(3)) + tuple((6 + k, -u[k]) for k in range(3))
    meas = (Measurement("lander.radar->rover", "lander.radar", "rover", 0, sens, sp.Float(4.0) + (rng / 1e5) ** 2),
            Measurement("lander.speed", "lander.speed", "", 0, ((4, sp.Integer(1)),), sp.Float(0.01) + vec("rover", "v")[1] ** 2 / 100))
    return Problem(
        name="tabulated", states=states, groups=groups, bodies=(body,),
        trajectories=(TabulatedTrajectory("lander", tt, rv, vv, av, "inertial", "moon"),
                      TabulatedTrajectory("rover", tr, rr, vr, ar, "body_fixed", "moon")),
        signals=signals("lander", "rover"), F=F, Q=Q, schedules=(Schedule("lander.radar", 0.25),),
        measurements=meas,
        simulation=sim(420.0, 3.0, update=update, integrator=integrator, start=-5.0, output_every=9.0),
        P0=np.diag([1e4] * 3 + [1.0] * 3 + [100.0] * 3),
    )


def _diag(values) -> sp.ImmutableMatrix:
    """A diagonal block whose off-diagonal entries are exact zeros (structurally absent)."""
    return M([[v if i == j else 0 for j in range(len(values))] for i, v in enumerate(values)])


def panels(read: bool = True, update="joseph", integrator="rk4", measured: bool = True, varying: bool = True) -> Problem:
    """16 states whose F coupling graph has every shape the rk4 row panels handle
    (codegen/sparsity.panel_plan): a non-contiguous component {0, 3, 5}: row 3 one sum of
    three products (plus a second block's product when ``read``), row 5 a product plus a
    second block's sum of two (a sum added to a sum: the order of the terms matters), Markov states alone (1, 2 and
    the run 9..14, longer than a panel of 4 rows), a random walk with a row of Q but none of
    F (4), two Markov states with correlated noise (7, 8: a Q entry between two components),
    an inactive state (6) that F reads when ``read`` (then every row is visited, the
    inactive ones at the active columns), and an inactive state (15) that only the update
    touches.  ``varying``: F and Q entries that depend on t.  ``measured``: position fixes
    and a fix of the inactive states; else no measurements (the covariance at the requested
    times is then the propagation's alone)."""
    names = ["a.x", "m[0]", "m[1]", "a.v", "w", "a.b", "c", "p[0]", "p[1]"] + [f"s[{k}]" for k in range(6)] + ["z"]
    states = tuple(State(nm, "m") for nm in names)
    groups = tuple(StateGroup(nm, k, k + 1, "probe", nm) for k, nm in enumerate(names))
    spring = -0.01 * (1 + sp.sin(T / 40) / 5) if varying else sp.Float(-0.01)
    F = [
        Block(0, 3, M([[1]]), True, "a.x kinematics"),
        Block(3, 0, M([[spring, 0, 0, -0.02, 0, 1]]), not varying, "a.v spring, drag and the bias a.b"),
        Block(5, 5, M([[-1 / 300]]), True, "a.b markov"),
        Block(5, 0, M([[1e-4, 0, 0, 3e-3]]), True, "a.b leaks from a.x and a.v"),
        Block(1, 1, M([[-1 / 50, 0], [0, -1 / 80]]), True, "m markov"),
        Block(7, 7, M([[-1 / 30, 0], [0, -1 / 40]]), True, "p markov"),
        Block(9, 9, _diag([-1.0 / (20 + 7 * k) for k in range(6)]), True, "s markov"),
    ]
    if read:
        F.append(Block(3, 6, M([[0.5]]), True, "a.v driven by the constant c"))
    qv = sp.Float(1e-4) * (1 + sp.cos(T / 25) ** 2) if varying else sp.Float(2e-4)
    Q = (
        Block(3, 3, M([[qv]]), not varying, "a.v noise"),
        Block(5, 5, M([[2e-6]]), True, "a.b markov noise"),
        Block(1, 1, M([[0.08, 0], [0, 0.05]]), True, "m markov noise"),
        Block(4, 4, M([[0.01]]), True, "w random walk"),
        Block(7, 7, M([[0.3, 0.1], [0.1, 0.2]]), True, "p correlated markov noise"),
        Block(9, 9, _diag([0.02 * (k + 1) for k in range(6)]), True, "s markov noise"),
    )
    meas = ()
    schedules = ()
    if measured:
        meas = (Measurement("probe.fix", "probe.fix", "", 0, ((0, sp.Integer(1)), (4, sp.Integer(1)), (15, sp.Integer(1))),
                            sp.Float(0.5)),
                Measurement("probe.sum", "probe.sum", "", 1, tuple((k, sp.Integer(1)) for k in (1, 2, 6, 7, 9, 12, 14)),
                            sp.Float(0.3)))
        schedules = (Schedule("probe.fix", 0.5), Schedule("probe.sum", 0.25, off=((20.0, 30.0),)))
    rng = np.random.default_rng(16)
    G = rng.normal(size=(16, 16))
    P0 = G @ G.T / 16 + np.diag(np.linspace(1.0, 4.0, 16))
    P0 = (P0 + P0.T) / 2  # exactly symmetric
    return Problem(
        name="panels", states=states, groups=groups, bodies=(), trajectories=(), signals=(),
        F=tuple(F), Q=Q, schedules=schedules, measurements=meas,
        simulation=(sim(60.0, 1.5, update=update, integrator=integrator, covariance_times=(30.0, 60.0)) if measured
                    # unmeasured, a.x and a.v grow correlated until rk4's truncation error breaks PSD (t = 48 s)
                    else sim(24.0, 1.5, update=update, integrator=integrator, covariance_times=(12.0, 24.0))),
        P0=P0,
    )


def zero_dynamics(integrator="rk4") -> Problem:
    """gauss_markov's states with F = 0, Q = 0 and no measurements: E never changes (the
    programs must still compile without warnings: nothing reads F or Q)."""
    import dataclasses

    p = gauss_markov(integrator=integrator)
    return dataclasses.replace(p, F=(), Q=(), measurements=(), schedules=(),
                               simulation=dataclasses.replace(p.simulation, covariance_times=(63.0,)))


#: name -> builder, every builder called with its defaults
ALL = {
    "gauss_markov": gauss_markov,
    "double_integrator": double_integrator,
    "consider_underweight": consider_underweight,
    "orbiter_beacon": orbiter_beacon,
    "tabulated": tabulated,
}
