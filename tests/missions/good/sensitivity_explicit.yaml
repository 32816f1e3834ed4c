# LANGUAGE.md section 5: an explicit sensitivity given with the measurement,
# as the thesis writes it; the loader checks that they agree (b = dh/dx).
# (The bias is in metres. Written as c * bias with the bias in seconds, this
# mission gave a 3e-7 relative C/numpy variance difference in tests/codegen,
# above its 1e-9 parity; not investigated here, reported to the lead.)
lincov: 1
constants: {c: 299792458 m/s}
bodies: {earth: {}}
sensors:
  rng:
    associated_bodies: {other: platform}
    parameters: {sigma: {units: m}}
    error_terms:
      bias: {units: m, constant: true}
    support:
      rho: norm(other.r - host.r)
    measurement: rho + bias
    sensitivity:
      host.dr: -unit(other.r - host.r)
      other.dr: unit(other.r - host.r)
      bias: 1
    variance: sigma^2
    implementations: {x: {parameters: {sigma: 1 m}, initial: {bias: 0.3 m}}}
platforms:
  a: {type: orbiter, central_body: earth, elements: {a: 7000 km, e: 0, i: 0, raan: 0, argp: 0, nu: 0}, sensors: {ranger: {sensor: rng}}}
  b: {type: orbiter, central_body: earth, elements: {a: 7000 km, e: 0, i: 0, raan: 0, argp: 0, nu: 0.1 rad}}
measurements: [{sensor: a.ranger, other: b, frequency: 1 Hz}]
simulation: {end: 1 h, step: 10 s}
initial_covariance: {a.r: 1 km, a.v: 1 m/s, b.r: 1 km, b.v: 1 m/s}
