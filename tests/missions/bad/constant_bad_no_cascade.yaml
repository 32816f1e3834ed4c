# bad mission: one mistake, one diagnostic: a constant that cannot be read is not also an unknown name where it is used.
# The expected diagnostics are in constant_bad_no_cascade.expect (exact line, column and message).
lincov: 1
name: corpus base
include: [lib:sensors/imu, lib:sensors/two_way_range]
constants:
  k_gain: 2.0 m/ss
bodies:
  earth:
    gravity: j2
sensors:
  fix:
    parameters:
      sigma: {units: m}
    error_terms:
      bias:
        units: m
        markov: {tau: 10 min, sigma: 5 m}
      drift:
        units: m/s
        random_walk: {noise: 1e-6 m^2/s^3}
      offset:
        units: m
        rate: drift
    measurement: host.r[0] + bias + offset * k_gain
    variance: sigma^2
    implementations:
      basic:
        parameters: {sigma: 10 m}
        initial: {drift: 0.01 m/s, offset: 1 m}
  alt:
    associated_bodies:
      planet: {type: celestial_body}
    parameters:
      sigma: {units: m}
    support:
      height: norm(host.r - planet.r) - planet.radius
    measurement: height
    variance: sigma^2
    constraints:
      - expr: height < 2e6
      - range: {to: planet, max: 10000 km}
    implementations:
      basic:
        parameters: {sigma: 5 m}
platforms:
  atlantis:
    type: vehicle
    central_body: earth
    trajectory:
      file: atlantis_pv.csv
      columns: [t, x, y, z, vx, vy, vz]
    process_noise: {velocity: 1e-10 m^2/s^3}
    sensors:
      imu: {sensor: imu}
      radio: {sensor: two_way_range, consider: [clock_drift]}
      fix: {sensor: fix}
      alt: {sensor: alt}
  tdrss_1:
    type: orbiter
    central_body: earth
    elements: {a: 42164 km, e: 0, i: 0 deg, raan: 0 deg, argp: 0 deg, nu: -41 deg}
    sensors:
      radio: {sensor: two_way_range, model: []}
  beacon_1:
    type: beacon
    body: earth
    latitude: 41.75 deg
    longitude: -125.12 deg
    sensors:
      radio: {sensor: two_way_range, model: []}
measurements:
  - sensor: atlantis.radio
    other: [beacon_1, tdrss_1]
    frequency: 5 Hz
    off: [[4.0 min, 5.2 min]]
  - {sensor: atlantis.fix, frequency: 1 Hz}
  - {sensor: atlantis.alt, planet: earth, frequency: 1 Hz}
frames:
  los:
    primary: {axis: x, direction: tdrss_1.r - atlantis.r}
    secondary: {axis: z, direction: cross(atlantis.r, atlantis.v)}
simulation:
  end: 10 min
  step: 1 s
  output: {every: 10 s, covariance: [0 s, end]}
initial_covariance:
  atlantis.r: 1 km
  atlantis.v: 1 m/s
  tdrss_1.r: 75 m
  tdrss_1.v: 0.01 m/s
  beacon_1.r: 10 m
  correlations: [["atlantis.r[0]", "atlantis.v[0]", 0.5]]
outputs:
  - plot:
      x: t / 60
      y: 3 * sigma(atlantis.r, frame=ric(atlantis))
      file: pos.png
  - covariance: {rows: atlantis.r, cols: atlantis.v, frame: los, at: [end]}
  - browse: {at: [end]}
