# Momentum coordination's value walking faster (issue 26): pa45-long-step (pa45 with steps up to 0.3 m, so the
# command reaches 0.6 m/s; study_robots.py writes it) walking 30 s at 0.6 m/s, 16 sensor-noise seeds × the 4
# arms of walk_048.yaml.
scenario: walk
robot: pa45-long-step
duration: 30
timeout: 900
parameters:
  speed: 0.6
  noise_seed: {range: [1, 16]}
  momentum_coordination: [true, false]
  angular_momentum_weight_scale: [1.0, 0.0]
