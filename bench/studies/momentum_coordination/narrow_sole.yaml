# Momentum coordination's value on a narrower sole (issue 26): pa45-narrow-sole (soles 0.05 m wide instead of
# 0.10 m, in the simulation, the control model and the controller's CoP box; study_robots.py writes it) walking
# 30 s at 0.48 m/s, 16 sensor-noise seeds × the 4 arms of walk_048.yaml.
scenario: walk
robot: pa45-narrow-sole
duration: 30
timeout: 900
parameters:
  speed: 0.48
  noise_seed: {range: [1, 16]}
  momentum_coordination: [true, false]
  angular_momentum_weight_scale: [1.0, 0.0]
