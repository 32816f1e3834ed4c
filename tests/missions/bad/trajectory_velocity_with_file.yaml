# bad mission: a trajectory's v goes with r, not with a file.
# The expected diagnostics are in trajectory_velocity_with_file.expect (exact line, column and message).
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
    trajectory: {file: atlantis_pv.csv, columns: [t, x, y, z, vx, vy, vz], v: "[0, 0, 0]"}
simulation: {end: 10 min, step: 10 s}
initial_covariance: {sat1.r: 1 km, sat1.v: 1 m/s, ship.r: 1 km, ship.v: 1 m/s}
