# Position fix (`lib:sensors/position_fix`): an external fix of the host's
# inertial position, e.g. from a GPS receiver's navigation solution.
#
# `position_fix` is one sensor with a vector measurement (LANGUAGE.md section
# 5, "Vector measurements"): the three inertial components of the host
# position plus a vector Gauss-Markov bias, with a full variance matrix. The
# correlation between axes stands for the geometry (DOP) of a real receiver's
# solution; the value below is illustrative, not vendor data.
#
# position_fix_x, _y and _z are the older scalar form (one sensor per axis,
# independent), kept for missions that mount the axes separately. None has
# associated bodies (LANGUAGE.md section 5: "a position fix,
# measurement: host.r[0] + bias").
lincov: 1

sensors:
  position_fix_x:
    label: FIX-X
    description: Inertial x component of the host position, with a Markov bias.
    parameters:
      sigma: {units: m}              # white noise, 1-sigma
      tau_bias: {units: s}
      sigma_bias: {units: m}         # steady-state bias
    error_terms:
      bias:
        units: m
        markov: {tau: tau_bias, sigma: sigma_bias}
    measurement: host.r[0] + bias
    variance: sigma^2
    implementations:
      # illustrative, not vendor data: a standard-positioning-service receiver
      generic_gps_fix:
        parameters: {sigma: 10 m, tau_bias: 30 min, sigma_bias: 5 m}
    default_implementation: generic_gps_fix

  position_fix_y:
    label: FIX-Y
    description: Inertial y component of the host position, with a Markov bias.
    parameters:
      sigma: {units: m}
      tau_bias: {units: s}
      sigma_bias: {units: m}
    error_terms:
      bias:
        units: m
        markov: {tau: tau_bias, sigma: sigma_bias}
    measurement: host.r[1] + bias
    variance: sigma^2
    implementations:
      # illustrative, not vendor data
      generic_gps_fix:
        parameters: {sigma: 10 m, tau_bias: 30 min, sigma_bias: 5 m}
    default_implementation: generic_gps_fix

  position_fix_z:
    label: FIX-Z
    description: Inertial z component of the host position, with a Markov bias.
    parameters:
      sigma: {units: m}
      tau_bias: {units: s}
      sigma_bias: {units: m}
    error_terms:
      bias:
        units: m
        markov: {tau: tau_bias, sigma: sigma_bias}
    measurement: host.r[2] + bias
    variance: sigma^2
    implementations:
      # illustrative, not vendor data
      generic_gps_fix:
        parameters: {sigma: 10 m, tau_bias: 30 min, sigma_bias: 5 m}
    default_implementation: generic_gps_fix

  position_fix:
    label: FIX
    description: Inertial host position, three components at once, with a vector Markov bias and correlated noise.
    parameters:
      sigma: {units: m}              # white noise, 1-sigma per axis
      rho_xy: {units: "1"}           # correlation of the x and y noise
      rho_z: {units: "1"}            # correlation of z with x and with y
      tau_bias: {units: s}
      sigma_bias: {units: m}         # steady-state bias, per axis
    error_terms:
      bias:
        units: m
        shape: 3
        markov: {tau: tau_bias, sigma: sigma_bias}
    measurement: host.r + bias
    variance: "sigma^2 * [[1, rho_xy, rho_z], [rho_xy, 1, rho_z], [rho_z, rho_z, 1]]"
    implementations:
      # illustrative, not vendor data: a standard-positioning-service receiver
      generic_gps_fix:
        parameters: {sigma: 10 m, rho_xy: 0.2, rho_z: 0.3, tau_bias: 30 min, sigma_bias: 5 m}
    default_implementation: generic_gps_fix
