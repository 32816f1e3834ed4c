# Star tracker (`lib:sensors/star_tracker`): a three-axis attitude fix of the
# host, coupled to the host's IMU (LANGUAGE.md section 5, "Coupled sensors"
# and "Vector measurements"). The host's attitude error is the IMU's
# misalignment e_psi (thesis 3.1, inertial frame); the tracker sees it in the
# body frame, through its own mounting misalignment:
#   z = M_B-I e_psi + mount            (three small angles, body axes)
# Accuracy about the boresight (here the body z axis) is several times worse
# than across it: C. C. Liebe, "Accuracy performance of star trackers - a
# tutorial", IEEE Transactions on Aerospace and Electronic Systems 38(2),
# 2002, derives the roll error as the cross-boresight error times a factor
# set by the field of view. The numbers below are illustrative of the class,
# not vendor data. Needs `lib:sensors/imu` mounted on the same host.
lincov: 1
include: [lib:sensors/imu]

sensors:
  star_tracker:
    label: STR
    description: >-
      Star tracker: the host IMU's misalignment seen in the body frame plus
      the tracker's mounting misalignment; vector measurement, independent
      cross- and about-boresight noise.
    parameters:
      sigma_cross: {units: rad}      # cross-boresight noise, 1-sigma (body x and y)
      sigma_roll: {units: rad}       # about-boresight noise, 1-sigma (body z)
    error_terms:
      mount:
        units: rad
        shape: 3
        constant: true
    measurement: dcm(inertial, body(host)) * host.imu.misalignment + mount
    variance: "[sigma_cross^2, sigma_cross^2, sigma_roll^2]"
    implementations:
      generic_str:
        description: illustrative arc-second class tracker
        parameters: {sigma_cross: 3 arcsec, sigma_roll: 25 arcsec}
        initial: {mount: 10 arcsec}
        source: "illustrative; roll/cross ratio after Liebe 2002"
    default_implementation: generic_str
