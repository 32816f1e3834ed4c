# Cross-check mission of validation/orekit_crosscheck.py (issue 11).
#
# A LEO orbiter with J2, tracked by two ground stations with two-way range
# and two-way range-rate (the built-in library radios), 10 s step, 3 orbits.
# The state is the orbiter's position and velocity errors plus the beacons'
# position errors (kept at zero: the stations are taken as perfectly
# surveyed): the radios model no error terms, so the comparison tool needs
# no clock model. The orbiter carries a small white acceleration noise so
# that the discrete process noise Qd is exercised too.
lincov: 1
name: LEO orbiter, two ground stations, range and range-rate
include: [lib:sensors/two_way_range, lib:sensors/range_rate]

bodies:
  earth:                                  # every value written: the comparison uses them verbatim
    mu: 3.986004418e14 m^3/s^2            # EGM2008 / WGS 84 GM
    radius: 6378137 m                     # WGS 84 equatorial radius (sphere here)
    j2: 1.08262668e-3                     # EGM2008 C20 unnormalized, sign flipped
    rotation: "[0, 0, 7.292115e-5] rad/s" # IERS Conventions 2010 nominal rate
    atmosphere_height: 0 km
    gravity: j2

platforms:
  sat:
    type: orbiter
    central_body: earth
    elements: {a: 6878137 m, e: 0.001, i: 51.6 deg, raan: 30 deg, argp: 40 deg, nu: -40 deg}
    process_noise: {velocity: 1e-12 m^2/s^3}
    sensors:
      ranging: {sensor: two_way_range, model: []}
      doppler: {sensor: range_rate, model: []}

  station_a:
    type: beacon
    body: earth
    latitude: 40 deg
    longitude: 70 deg
    altitude: 0.5 km
    elevation_mask: 10 deg
    sensors:
      ranging: {sensor: two_way_range, model: []}
      doppler: {sensor: range_rate, model: []}

  station_b:
    type: beacon
    body: earth
    latitude: -20 deg
    longitude: 170 deg
    altitude: 0.1 km
    elevation_mask: 5 deg
    sensors:
      ranging: {sensor: two_way_range, model: []}
      doppler: {sensor: range_rate, model: []}

measurements:
  - {sensor: sat.ranging, other: [station_a, station_b], frequency: 0.1 Hz}
  - {sensor: sat.doppler, other: [station_a, station_b], frequency: 0.1 Hz}

simulation:
  start: 0 s
  end: 17030 s                            # 3 periods of a = 6878.137 km (5676.98 s each)
  step: 10 s
  integrator: stm
  update: auto
  output: {every: 10 s}

initial_covariance:
  sat.r: 1 km
  sat.v: 1 m/s
  station_a.r: 0 m
  station_b.r: 0 m

outputs:
  - plot:
      title: Orbiter position error, 1-sigma, RIC
      x: t / 60
      x_label: time (min)
      y: sigma(sat.r, frame=ric(sat))
      y_label: 1-sigma (m)
      file: sat_position.png
  - plot:
      title: Orbiter velocity error, 1-sigma, RIC
      x: t / 60
      x_label: time (min)
      y: sigma(sat.v, frame=ric(sat))
      y_label: 1-sigma (m/s)
      file: sat_velocity.png
