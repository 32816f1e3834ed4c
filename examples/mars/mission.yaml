# A Mars rover ranged by a relay orbiter (issue 13). Where each number comes
# from: examples/mars/README.md.
lincov: 1
name: Mars rover ranged by a relay orbiter
description: >-
  A rover driving east across Jezero crater is ranged every minute by a
  low-altitude relay orbiter whenever each is above the other's horizon; the
  orbiter is tracked only through the rover. Mars moves on its heliocentric
  conic (the Sun is the inertial origin) and perturbs nothing but the
  orbiter's third-body term.

include: [lib:sensors/two_way_range]

bodies:
  sun: {}
  mars:
    gravity: j2                     # catalog J2 (GSFC Mars fact sheet)

platforms:
  relay:
    type: orbiter
    central_body: mars
    third_bodies: [sun]
    elements: {a: 3716.19 km, e: 0.001, i: 92.6 deg, raan: 120 deg, argp: 0 deg, nu: 0 deg}
    process_noise: {velocity: 1e-11 m^2/s^3}
    sensors:
      radio: {sensor: two_way_range, implementation: litton_cc121, model: [clock_bias, delay_bias, clock_drift]}

  rover:
    type: rover
    body: mars
    trajectory: {file: rover.csv, columns: [t, x, y, z], frame: body_fixed}
    process_noise: {velocity: 1e-10 m^2/s^3}  # wheel slip, in the body frame
    sensors:
      radio: {sensor: two_way_range, model: []}

measurements:
  - {sensor: relay.radio, other: [rover], frequency: 1/60 Hz}

simulation:
  end: 12 h
  step: 20 s

initial_covariance:
  relay.r: 500 m
  relay.v: 0.5 m/s
  rover.r: 100 m
  rover.v: 0.01 m/s
