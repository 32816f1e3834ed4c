# Vector measurements (issue 14, LANGUAGE.md section 5 "Vector measurements"):
# a three-axis position fix with correlated noise (a full variance matrix,
# decorrelated by R = L D L' before the sequential scalar updates) and a
# relative-position sensor with independent components (a variance vector).
lincov: 1
name: vector measurements
bodies:
  earth: {gravity: point_mass}
sensors:
  fix3:
    description: Three-axis inertial position fix with a vector Markov bias and correlated noise.
    parameters:
      sigma: {units: m}
      rho: {units: "1"}
      tau_bias: {units: s}
      sigma_bias: {units: m}
    error_terms:
      bias:
        units: m
        shape: 3
        markov: {tau: tau_bias, sigma: sigma_bias}
    measurement: host.r + bias
    variance: "sigma^2 * [[1, rho, 0], [rho, 1, rho], [0, rho, 1]]"
    implementations:
      illustrative:
        parameters: {sigma: 10 m, rho: 0.4, tau_bias: 30 min, sigma_bias: 5 m}
  relpos:
    description: Relative position to another platform, independent components growing with range.
    associated_bodies:
      other: platform
    parameters:
      sigma: {units: m}
    measurement: other.r - host.r
    sensitivity:                 # optional for a vector measurement: row k is component k's gradient
      host.dr: "-eye(3)"
      other.dr: eye(3)
    variance: "[sigma^2, sigma^2, 4 * sigma^2] + 1e-8 * norm(other.r - host.r)^2 * [1, 1, 1]"
    implementations:
      illustrative:
        parameters: {sigma: 2 m}
platforms:
  sat1:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0.001, i: 30 deg, raan: 0 deg, argp: 0 deg, nu: 0 deg}
    sensors:
      fix: {sensor: fix3}
      rel: {sensor: relpos}
  sat2:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0.001, i: 30 deg, raan: 0 deg, argp: 0 deg, nu: 0.5 deg}
measurements:
  - {sensor: sat1.fix, frequency: 0.1 Hz}
  - sensor: sat1.rel
    other: [sat2]
    frequency: 0.05 Hz
simulation:
  end: 20 min
  step: 10 s
initial_covariance:
  sat1.r: 1 km
  sat1.v: 1 m/s
  sat2.r: 100 m
  sat2.v: 0.1 m/s
outputs:
  - plot: {title: "sat1 position, 1-sigma", y: "sigma(sat1.r)"}
  - plot: {title: "fix residual sigma, component 1", y: "residual_sigma(sat1.fix[1])"}
  - plot: {title: "relative position residual sigma", y: "residual_sigma(sat1.rel, sat2)"}
