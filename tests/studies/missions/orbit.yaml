# A small orbiter mission for the sweep tests (issue 15): a position fix with a
# Markov bias and white noise, 2 minutes at 2 s steps.  A constant comes from
# an included file next to it, so a case must resolve includes from here.
lincov: 1
name: sweep orbit
include: [parts/scale.yaml]
bodies:
  earth: {gravity: point_mass}
sensors:
  fix:
    parameters:
      sig: {units: m}
    error_terms:
      bias:
        units: m
        markov: {tau: 10 min, sigma: 5 m}
    measurement: host.r[0] + bias
    variance: (noise_scale * sig)^2
    implementations:
      basic:
        parameters: {sig: 10 m}
platforms:
  sat:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0, i: 30 deg, raan: 0 deg, argp: 0 deg, nu: 0 deg}
    process_noise: {velocity: 1e-8 m^2/s^3}
    sensors:
      fix: {sensor: fix, implementation: basic}
measurements:
  - sensor: sat.fix
    frequency: 0.5 Hz
simulation:
  end: 2 min
  step: 2 s
  output: {every: 10 s}
initial_covariance:
  sat.r: 100 m
  sat.v: 0.1 m/s
