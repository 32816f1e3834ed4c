# The filter tests' orbiter ranging to a beacon (tests/model/missions/orbiter_beacon.yaml, 5 min):
# (LANGUAGE.md sections 5-8), with output every 10 s.
lincov: 1
name: orbiter and beacon
constants: {c: 299792458 m/s}
bodies:
  earth:
    mu: 3.986004418e14 m^3/s^2
    radius: 6378.137 km
    atmosphere_height: 25 km
    rotation: "[0, 0, 7.2921159e-5] rad/s"
    gravity: point_mass
sensors:
  radio:
    associated_bodies:
      other: {type: platform_with_same_sensor}
    parameters:
      sigma: {units: m}
      tau_drift: {units: s}
    error_terms:
      clock_bias: {units: s, rate: clock_drift, noise: 1e-22}
      clock_drift:
        units: s/s
        markov: {tau: tau_drift, sigma: 1e-9}
      delay_bias: {units: s, constant: true}
    support:
      rho: norm(other.r - host.r)
    measurement: rho + c*(clock_bias + delay_bias)
    variance: sigma^2
    constraints:
      - line_of_sight: other
    implementations:
      basic:
        parameters: {sigma: 3 m, tau_drift: 1 h}
        initial: {clock_bias: 1e-6 s, delay_bias: 1e-8 s}
    default_implementation: basic
platforms:
  sat1:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0.001, i: 0 deg, raan: 0 deg, argp: 0 deg, nu: 0 deg}
    process_noise: {velocity: 1e-10 m^2/s^3}
    sensors:
      radio: {sensor: radio, consider: [clock_drift]}
  station:
    type: beacon
    body: earth
    latitude: 0 deg
    longitude: 10 deg
    altitude: 0.5 km
    elevation_mask: 5 deg
    sensors:
      radio: {sensor: radio, model: [clock_bias, clock_drift]}
measurements:
  - sensor: sat1.radio
    other: [station]
    frequency: 0.1 Hz
simulation:
  start: 0 s
  end: 5 min
  step: 10 s
  integrator: rk4
  update: auto
  output: {every: 10 s, covariance: [0 s, end]}
initial_covariance:
  sat1.r: 100 m
  sat1.v: 0.1 m/s
  station.r: 10 m
