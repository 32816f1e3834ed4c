# LANGUAGE.md section 8 (simulation and initial covariance), verbatim (the
# `phases:` key left empty by the comment is absent), with the block value
# written out and the component paths inside the flow list quoted (a YAML
# rule, see docs/LANGUAGE_NOTES.md); the platform and its radio come from the library.
lincov: 1
name: LANGUAGE.md section 8
include: [lib:sensors/two_way_range]
bodies: {earth: {}}
platforms:
  atlantis:
    type: vehicle
    central_body: earth
    trajectory: {file: atlantis_r.csv, columns: [t, x, y, z]}
    sensors: {radio: {sensor: two_way_range}}
simulation:
  start: 0 s
  end: 2 h
  step: 1 s                 # or phases:
  phases:                   #   [{until: 10 min, step: 0.1 s}, {until: end, step: 10 s}]
  underweighting: 0.2       # beta_uw, global
  integrator: rk4           # stm (default): Phi P Phi' + Qd, exact | rk4: the thesis's RK4 on the Lyapunov equation (2.5.1)
  update: auto              # auto | optimal | joseph | shepperd | reduced (thesis 2.3.2, 2.5.2)
  output: {every: 10 s, covariance: [0 s, end]}   # variances every output step; full matrices at the listed times
initial_covariance:
  atlantis.r: 1 km                       # 1-sigma, every component
  atlantis.v: [1 m/s, 1 m/s, 2 m/s]      # per component
  atlantis.radio.clock_bias: {variance: 1e-12 s^2}
  correlations: [["atlantis.r[0]", "atlantis.v[0]", 0.5]]   # quoted: YAML flow lists cannot hold [ ] unquoted
  blocks: [{rows: atlantis.r, cols: atlantis.v, value: [[500, 0, 0], [0, 100, 0], [0, 0, -200]]}]
