# included by orbit.yaml: a case must resolve it from the mission's directory
constants:
  noise_scale: 1.0
