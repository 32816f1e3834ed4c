# Camera bearing to a landmark (`lib:sensors/target_bearing`): the two angles
# of the line of sight to a landmark (a beacon, or any platform) in the
# host's body frame, with the camera boresight along body x:
#   d = M_B-I (r_landmark - r_host)
#   azimuth   = atan2(d_y, d_x) + bias_az
#   elevation = atan2(d_z, sqrt(d_x^2 + d_y^2)) + bias_el
# Modelling choice, stated honestly: vector measurements in this language
# have three components, and a bearing has two, so the camera is two sensors,
# camera_azimuth and camera_elevation, mounted together (like
# lib:sensors/position_fix's axes). Each angle has a constant mounting bias
# and white noise sigma = (centroiding error in pixels) x (angle per pixel);
# the implementation's 0.1 pixel of a 50 microradian pixel is illustrative.
# The host's attitude error is not in this model (mount the star tracker and
# the IMU for that).
lincov: 1

sensors:
  camera_azimuth:
    label: CAM-AZ
    description: Azimuth of a landmark in the body frame (boresight body x), with a mounting bias.
    associated_bodies:
      landmark: {type: platform}
    parameters:
      sigma: {units: rad}
    error_terms:
      bias: {units: rad, constant: true}
    support:
      d: dcm(inertial, body(host)) * (landmark.r - host.r)
    measurement: atan2(d[1], d[0]) + bias
    variance: sigma^2
    constraints:
      - line_of_sight: landmark
    implementations:
      generic_camera:
        parameters: {sigma: 5e-6 rad}          # 0.1 px x 50 urad/px, illustrative
        initial: {bias: 20e-6 rad}
        source: illustrative
    default_implementation: generic_camera
  camera_elevation:
    label: CAM-EL
    description: Elevation of a landmark over the body x-y plane, with a mounting bias.
    associated_bodies:
      landmark: {type: platform}
    parameters:
      sigma: {units: rad}
    error_terms:
      bias: {units: rad, constant: true}
    support:
      d: dcm(inertial, body(host)) * (landmark.r - host.r)
    measurement: atan2(d[2], sqrt(d[0]^2 + d[1]^2)) + bias
    variance: sigma^2
    constraints:
      - line_of_sight: landmark
    implementations:
      generic_camera:
        parameters: {sigma: 5e-6 rad}
        initial: {bias: 20e-6 rad}
        source: illustrative
    default_implementation: generic_camera
