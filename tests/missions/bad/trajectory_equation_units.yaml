# bad mission: a trajectory's r is a position (here a velocity, m/s).
# The expected diagnostics are in trajectory_equation_units.expect (exact line, column and message).
lincov: 1
constants:
  a0: 7000 km
  n: 1.078e-3 rad/s
bodies:
  earth: {}
platforms:
  sat1:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0, i: 0 deg, raan: 0 deg, argp: 0 deg, nu: 0 deg}
  ship:
    type: vehicle
    central_body: earth
    trajectory: {r: "a0 * n * [cos(n*t), sin(n*t), 0]"}
simulation: {end: 10 min, step: 10 s}
initial_covariance: {sat1.r: 1 km, sat1.v: 1 m/s, ship.r: 1 km, ship.v: 1 m/s}
