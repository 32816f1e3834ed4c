# bad mission: with a surface constraint, no sensor may be named surface_constraint (the log's name).
# The expected diagnostics are in surface_name_clash.expect (exact line, column and message).
lincov: 1
include: [lib:sensors/altimeter]
bodies:
  mars: {}
platforms:
  rover_1:
    type: rover
    body: mars
    trajectory: {file: surface_rover.csv, columns: [t, x, y, z], frame: body_fixed}
    surface_constraint: {sigma: 1 m, frequency: 1 Hz}
    sensors:
      surface_constraint: {sensor: altimeter}
simulation: {end: 10 min, step: 1 s}
initial_covariance: {rover_1.r: 10 m, rover_1.v: 0.1 m/s}
