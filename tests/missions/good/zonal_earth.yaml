# Issue 13: the Earth's zonal field J2..J6 (gravity: zonal; catalog J3..J6 from
# EGM2008) on a low orbiter ranged from a geodetic (WGS-84) ground station,
# with the Moon and the Sun as third bodies.
lincov: 1
name: Zonal Earth gravity with third bodies
include: [lib:sensors/two_way_range]
bodies:
  earth: {gravity: zonal, flattening: 0.0033528106647474805}
  moon: {}
platforms:
  leo:
    type: orbiter
    central_body: earth
    third_bodies: [moon]
    elements: {a: 6778 km, e: 0.002, i: 51.6 deg, raan: 10 deg, argp: 20 deg, nu: 30 deg}
    sensors:
      radio: {sensor: two_way_range, implementation: litton_cc121, model: [clock_bias, delay_bias]}
  station:
    type: beacon
    body: earth
    latitude: 40.4314 deg
    longitude: 25 deg
    altitude: 0.83 km
    elevation_mask: 10 deg
    sensors: {radio: {sensor: two_way_range, model: []}}
measurements:
  - {sensor: leo.radio, other: [station], frequency: 1/10 Hz}
simulation: {end: 3 h, step: 10 s}
initial_covariance: {leo.r: 100 m, leo.v: 0.1 m/s, station.r: 5 m}
