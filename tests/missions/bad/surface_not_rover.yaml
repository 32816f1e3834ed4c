# bad mission: a surface constraint belongs to rovers only (an orbiter is refused).
# The expected diagnostics are in surface_not_rover.expect (exact line, column and message).
lincov: 1
include: [lib:sensors/altimeter]
bodies:
  mars: {}
platforms:
  rover_1:
    type: orbiter
    central_body: mars
    elements: {a: 4000 km, e: 0, i: 0 deg, raan: 0 deg, argp: 0 deg, nu: 0 deg}
    surface_constraint: {sigma: 1 m, frequency: 1 Hz}

simulation: {end: 10 min, step: 1 s}
initial_covariance: {rover_1.r: 10 m, rover_1.v: 0.1 m/s}
