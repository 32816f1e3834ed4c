# bad mission: a far end's error term used by the measurement (other.delay_bias) is modelled by the bound platform.
# The expected diagnostics are in far_term_not_modelled.expect (exact line, column and message).
lincov: 1
constants: {c: 299792458 m/s}
bodies: {earth: {}}
sensors:
  radio:
    associated_bodies: {other: platform_with_same_sensor}
    error_terms:
      delay_bias: {units: s, constant: true}
    measurement: norm(other.r - host.r) + c * (delay_bias + other.delay_bias)
    variance: 1
    implementations: {plain: {initial: {delay_bias: 1e-8 s}}}
platforms:
  a:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0, i: 0, raan: 0, argp: 0, nu: 0}
    sensors: {radio: {sensor: radio}}
  b:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0, i: 0, raan: 0, argp: 0, nu: 0.1 rad}
    sensors: {radio: {sensor: radio, model: []}}
  d:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0, i: 0, raan: 0, argp: 0, nu: 0.2 rad}
    sensors: {radio: {sensor: radio}}
measurements:
  - {sensor: a.radio, other: [b, d], frequency: 1 Hz}
simulation: {end: 1 h, step: 10 s}
initial_covariance: {a.r: 1 km, a.v: 1 m/s, b.r: 1 km, b.v: 1 m/s, d.r: 1 km, d.v: 1 m/s}
