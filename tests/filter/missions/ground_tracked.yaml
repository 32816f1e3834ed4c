# A ground-tracked orbiter (issue 17): a station on the equator measures the
# range and range rate of an inclined orbiter; the orbiter carries no sensor
# and navigates from the station's tracking (LANGUAGE.md sections 5-8).
lincov: 1
name: ground-tracked orbiter
bodies:
  earth:
    mu: 3.986004418e14 m^3/s^2
    radius: 6378.137 km
    atmosphere_height: 25 km
    rotation: "[0, 0, 7.2921159e-5] rad/s"
    gravity: j2
    j2: 1.08262668e-3
sensors:
  tracking:
    associated_bodies:
      target: {type: platform}
    parameters:
      sigma_range: {units: m}
      
    error_terms:
      range_bias: {units: m, constant: true}
    support:
      los: target.r - host.r
      rho: norm(los)
    measurement: rho + range_bias
    variance: sigma_range^2
    constraints:
      - line_of_sight: target
    implementations:
      basic:
        parameters: {sigma_range: 5 m}
        initial: {range_bias: 3 m}
    default_implementation: basic
  doppler:
    associated_bodies:
      target: {type: platform}
    parameters:
      sigma: {units: m/s}
    support:
      los: target.r - host.r
      rate: dot(target.v - host.v, los) / norm(los)
    measurement: rate
    variance: sigma^2
    constraints:
      - line_of_sight: target
    implementations:
      basic:
        parameters: {sigma: 1 cm/s}
    default_implementation: basic
platforms:
  sat:
    type: orbiter
    central_body: earth
    elements: {a: 6900 km, e: 0.002, i: 30 deg, raan: 0 deg, argp: 0 deg, nu: 5 deg}
    process_noise: {velocity: 1e-9 m^2/s^3}
  station:
    type: beacon
    body: earth
    latitude: 5 deg
    longitude: 10 deg
    altitude: 0.2 km
    elevation_mask: 5 deg
    sensors:
      radar: {sensor: tracking}
      doppler: {sensor: doppler}
measurements:
  - sensor: station.radar
    target: [sat]
    frequency: 0.2 Hz
  - sensor: station.doppler
    target: [sat]
    frequency: 0.2 Hz
simulation:
  start: 0 s
  end: 5 min
  step: 5 s
  update: auto
  output: {every: 10 s}
initial_covariance:
  sat.r: 200 m
  sat.v: 0.2 m/s
  station.r: 5 m
