# Per-sensor run summary (issue 15): a circular orbit starting at nu = 89.5 deg,
# so host.r[0] = a cos(nu) turns negative after about 8 s; 'fix' needs
# host.r[0] > 0 and is off from 20 s to 30 s; 'never' needs host.r[0] > 1e9 m.
lincov: 1
name: gated fixes
bodies:
  earth: {gravity: point_mass}
sensors:
  fix:
    parameters:
      sig: {units: m}
    measurement: host.r[1]
    variance: sig^2
    constraints:
      - expr: host.r[0] > 0
      - expr: norm(host.r) > 6000e3
    implementations:
      basic:
        parameters: {sig: 10 m}
  never:
    parameters:
      sig: {units: m}
    measurement: host.r[2]
    variance: sig^2
    constraints:
      - expr: host.r[0] > 1e9
    implementations:
      basic:
        parameters: {sig: 10 m}
platforms:
  sat:
    type: orbiter
    central_body: earth
    elements: {a: 7000 km, e: 0, i: 30 deg, raan: 0 deg, argp: 0 deg, nu: 89.5 deg}
    sensors:
      fix: {sensor: fix, implementation: basic}
      never: {sensor: never, implementation: basic}
measurements:
  - {sensor: sat.fix, frequency: 0.5 Hz, off: [[20 s, 30 s]]}
  - {sensor: sat.never, frequency: 0.5 Hz}
simulation:
  end: 2 min
  step: 2 s
  output: {every: 10 s, covariance: [end]}
initial_covariance:
  sat.r: 100 m
  sat.v: 0.1 m/s
outputs:
  - plot: {x: t, y: 3 * sigma(sat.r)}
  - plot: {x: t, y: residual_sigma(sat.fix)}
  - covariance: {rows: sat.r, cols: sat.v, at: [end]}
