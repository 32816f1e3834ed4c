# A low lunar orbiter tracked from the Earth (issue 13). Where each number
# comes from: examples/lunar/README.md.
lincov: 1
name: Low lunar orbiter tracked from three DSN-like stations
description: >-
  A 100 km polar lunar orbiter, perturbed by the Earth as a third body, is
  ranged and Doppler-tracked from three Earth stations at the longitudes of
  the Deep Space Network complexes, and ranged from a beacon on the lunar
  surface. The Moon occults it for part of every orbit.

include: [lib:sensors/two_way_range, lib:sensors/range_rate]

bodies:
  earth:
    flattening: 0.0033528106647474805   # WGS-84, 1/298.257223563: the stations are geodetic
  moon:
    gravity: j2                          # catalog GRAIL J2

platforms:
  lro:
    type: orbiter
    central_body: moon
    third_bodies: [earth]
    elements: {a: 1837.4 km, e: 0.0012, i: 89.7 deg, raan: 30 deg, argp: 90 deg, nu: 0 deg}
    process_noise: {velocity: 1e-12 m^2/s^3}     # unmodelled lunar gravity and solar pressure
    sensors:
      radio: {sensor: two_way_range, implementation: litton_cc121, model: [clock_bias, delay_bias, clock_drift]}
      doppler: {sensor: range_rate}

  goldstone:
    type: beacon
    body: earth
    consider: [position]           # station coordinates known to ~1 m, not estimated
    latitude: 35.4267 deg
    longitude: -116.8900 deg
    altitude: 1.0 km
    elevation_mask: 10 deg
    sensors:
      radio: {sensor: two_way_range, model: []}
      doppler: {sensor: range_rate, model: []}
  madrid:
    type: beacon
    body: earth
    consider: [position]           # station coordinates known to ~1 m, not estimated
    latitude: 40.4314 deg
    longitude: -4.2481 deg
    altitude: 0.83 km
    elevation_mask: 10 deg
    sensors:
      radio: {sensor: two_way_range, model: []}
      doppler: {sensor: range_rate, model: []}
  canberra:
    type: beacon
    body: earth
    consider: [position]           # station coordinates known to ~1 m, not estimated
    latitude: -35.4014 deg
    longitude: 148.9817 deg
    altitude: 0.69 km
    elevation_mask: 10 deg
    sensors:
      radio: {sensor: two_way_range, model: []}
      doppler: {sensor: range_rate, model: []}

  tranquility:                     # a surface transponder at the Apollo 11 site
    type: beacon
    body: moon
    latitude: 0.6741 deg
    longitude: 23.4730 deg
    altitude: 0 km
    elevation_mask: 5 deg
    consider: [position]
    sensors:
      radio: {sensor: two_way_range, model: []}

measurements:
  - {sensor: lro.radio, other: [goldstone, madrid, canberra, tranquility], frequency: 1/60 Hz}
  - {sensor: lro.doppler, other: [goldstone, madrid, canberra], frequency: 1/60 Hz}

simulation:
  end: 8 h
  step: 20 s

initial_covariance:
  lro.r: 1 km
  lro.v: 1 m/s
  tranquility.r: 30 m
  goldstone.r: 1 m
  madrid.r: 1 m
  canberra.r: 1 m
