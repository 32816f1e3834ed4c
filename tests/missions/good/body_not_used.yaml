# A body the generated programs do not use: the vehicle's trajectory is
# inertial and names no central body, so nothing refers to the Earth (issue 11
# section 3: the generated C failed -Werror with 'body_earth' defined but not used).
lincov: 1
bodies: {earth: {}}
platforms:
  atlantis:
    type: vehicle
    trajectory: {file: atlantis_r.csv, columns: [t, x, y, z]}
simulation: {end: 1 min, step: 1 s}
initial_covariance:
  atlantis.r: 1 km
  atlantis.v: 1 m/s
