# Issue 13: a body on an ephemeris. The Moon's positions come from the DE421
# kernel that the skyfield-data package ships, from the simulation epoch; a
# low lunar orbiter with the Earth as a third body is ranged from a beacon
# on the Moon, the other body (the Earth) able to block the line of sight.
lincov: 1
name: Lunar orbiter on a DE421 Moon
include: [lib:sensors/two_way_range]
bodies:
  earth: {}
  moon: {ephemeris: de421, gravity: j2}
platforms:
  lo:
    type: orbiter
    central_body: moon
    third_bodies: [earth]
    elements: {a: 1837.4 km, e: 0.01, i: 80 deg, raan: 20 deg, argp: 30 deg, nu: 10 deg}
    sensors:
      radio: {sensor: two_way_range, implementation: litton_cc121, model: [clock_bias, delay_bias]}
  crater:
    type: beacon
    body: moon
    latitude: -43.3 deg
    longitude: -11.36 deg
    elevation_mask: 5 deg
    sensors: {radio: {sensor: two_way_range, model: []}}
measurements:
  - {sensor: lo.radio, other: [crater], frequency: 1/30 Hz}
simulation: {end: 4 h, step: 30 s, epoch: 2026-03-01T00:00:00 TDB}
initial_covariance: {lo.r: 500 m, lo.v: 0.5 m/s, crater.r: 50 m}
