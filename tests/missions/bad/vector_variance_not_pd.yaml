# bad mission: a variance matrix must be positive definite (a correlation of 1.2 between x and y).
# The expected diagnostics are in vector_variance_not_pd.expect (exact line, column and message).
lincov: 1
bodies:
  earth: {}
sensors:
  fix3:
    parameters:
      sigma: {units: m}
    error_terms:
      bias: {units: m, shape: 3, markov: {tau: 30 min, sigma: 5 m}}
    measurement: host.r + bias
    variance: "sigma^2 * [[1, 1.2, 0], [1.2, 1, 0], [0, 0, 1]]"
    implementations:
      one: {parameters: {sigma: 10 m}}
platforms:
  sat1:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0, i: 0 deg, raan: 0 deg, argp: 0 deg, nu: 0 deg}
    sensors: {fix: {sensor: fix3}}
measurements:
  - {sensor: sat1.fix, frequency: 0.1 Hz}
simulation: {end: 10 min, step: 10 s}
initial_covariance: {sat1.r: 1 km, sat1.v: 1 m/s}
