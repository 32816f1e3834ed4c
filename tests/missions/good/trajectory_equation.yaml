# Trajectories by equation (issue 14, thesis 3.2; LANGUAGE.md section 6
# "Trajectories by equation"): a vehicle on a circular orbit written as r(t)
# (velocity and acceleration by symbolic differentiation) and a rover driving
# along the equator in the body-fixed frame with its velocity given, both
# carrying a three-axis position fix.
lincov: 1
name: trajectories by equation
include: [lib:sensors/position_fix]
constants:
  a0: 7000 km
  n: 1.0780e-3 rad/s          # sqrt(mu/a0^3) of the Earth
  rover_speed: 2 m/s
bodies:
  earth: {gravity: point_mass}
platforms:
  ship:
    type: vehicle
    central_body: earth
    trajectory: {r: "a0 * [cos(n*t), sin(n*t), 0]"}
    sensors:
      fix: {sensor: position_fix}
  rover_1:
    type: rover
    body: earth
    trajectory:
      r: "earth.radius * [cos(rover_speed*t/earth.radius), sin(rover_speed*t/earth.radius), 0]"
      v: "rover_speed * [-sin(rover_speed*t/earth.radius), cos(rover_speed*t/earth.radius), 0]"
    surface_constraint: {sigma: 1 m, frequency: 0.2 Hz}
    sensors:
      fix: {sensor: position_fix}
measurements:
  - {sensor: ship.fix, frequency: 0.1 Hz}
  - {sensor: rover_1.fix, frequency: 0.05 Hz}
simulation:
  end: 30 min
  step: 10 s
initial_covariance:
  ship.r: 100 m
  ship.v: 0.1 m/s
  rover_1.r: 10 m
  rover_1.v: 0.1 m/s
outputs:
  - plot: {title: "ship position, 1-sigma", y: "sigma(ship.r)"}
  - plot: {title: "ship altitude", y: "norm(ship.r) - earth.radius"}
