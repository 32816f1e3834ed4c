# LANGUAGE.md section 2 (top level), with every section filled in: an included
# sensor file (sensors/radio.yaml, relative to this file) and the library IMU.
lincov: 1                 # format version, required
name: Shuttle rendezvous navigation
description: free text
include: [sensors/radio.yaml, lib:sensors/imu]   # files (relative) or built-in library entries
constants: {c: 299792458 m/s, g0: 9.80665 m/s^2}
bodies:
  earth: {}
sensors:
  star_tracker:
    error_terms:
      bias: {units: rad, shape: 3, random_walk: {noise: 1e-14 rad^2/s}}
platforms:
  atlantis:
    type: vehicle
    central_body: earth
    trajectory: {file: atlantis.csv, columns: [t, x, y, z, vx, vy, vz, ax, ay, az]}
    sensors:
      imu: {sensor: imu}
      radio: {sensor: radio}
      tracker: {sensor: star_tracker}
  station:
    type: orbiter
    central_body: earth
    elements: {a: 6778 km, e: 0, i: 51.6 deg, raan: 0 deg, argp: 0 deg, nu: 1 deg}
    sensors: {radio: {sensor: radio, model: []}}
measurements:
  - {sensor: atlantis.radio, other: [station], frequency: 1 Hz}
frames:
  los:
    primary: {axis: x, direction: station.r - atlantis.r}
    secondary: {axis: z, direction: cross(atlantis.r, atlantis.v)}
simulation: {end: 10 min, step: 1 s}
initial_covariance:
  atlantis.r: 100 m
  atlantis.v: 0.1 m/s
  atlantis.tracker.bias: 1e-5 rad
  station.r: 10 m
  station.v: 0.01 m/s
outputs:
  - plot: {x: t, y: sigma(atlantis.r, frame=los), file: los.png}
