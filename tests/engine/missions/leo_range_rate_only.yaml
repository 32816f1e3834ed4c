# The LEO two-station mission tracked by precise range-rate only (issue 11 section 1):
# with the former default (rk4) it stopped on a non-PSD covariance at the second pass.
lincov: 1
name: leo range-rate only
bodies:
  earth:
    mu: 3.986004418e14 m^3/s^2
    radius: 6378.137 km
    atmosphere_height: 100 km
    rotation: "[0, 0, 7.2921159e-5] rad/s"
    gravity: j2
    j2: 1.08263e-3
sensors:
  radio:
    associated_bodies:
      other: {type: platform_with_same_sensor}
    parameters:
      sigma: {units: m}
    support:
      rho: norm(other.r - host.r)
    measurement: rho
    variance: sigma^2
    constraints:
      - line_of_sight: other
    implementations:
      ranging:
        parameters: {sigma: 5 m}
    default_implementation: ranging
  doppler:
    associated_bodies:
      other: {type: platform_with_same_sensor}
    parameters:
      sigma: {units: m/s}
    support:
      los: unit(other.r - host.r)
    measurement: dot(los, other.v - host.v)
    variance: sigma^2
    constraints:
      - line_of_sight: other
    implementations:
      precise:
        parameters: {sigma: 0.1 mm/s}
    default_implementation: precise
platforms:
  sat:
    type: orbiter
    central_body: earth
    elements: {a: 6778 km, e: 0.001, i: 51.6 deg, raan: 30 deg, argp: 40 deg, nu: 0 deg}
    process_noise: {velocity: 1e-12 m^2/s^3}
    sensors:
      radio: {sensor: radio}
      doppler: {sensor: doppler}
  north:
    type: beacon
    body: earth
    latitude: 40 deg
    longitude: 20 deg
    altitude: 0.2 km
    elevation_mask: 10 deg
    sensors:
      radio: {sensor: radio}
      doppler: {sensor: doppler}
  south:
    type: beacon
    body: earth
    latitude: -20 deg
    longitude: 100 deg
    altitude: 0.1 km
    elevation_mask: 10 deg
    sensors:
      radio: {sensor: radio}
      doppler: {sensor: doppler}
measurements:
  - sensor: sat.doppler
    other: [north, south]
    frequency: 0.1 Hz
simulation:
  start: 0 s
  end: 16800 s
  step: 10 s
  output: {every: 60 s}
initial_covariance:
  sat.r: 1 km
  sat.v: 1 m/s
  north.r: 0 m   # stations known exactly: the reference has no station errors
  south.r: 0 m
