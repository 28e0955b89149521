# Momentum coordination's value, pushed sideways while walking (issue 26): as walk_push_forward.yaml, pushed to
# the left, at five impulses across the fall boundaries of a first pass of this study (8 N·s: no arm fell;
# 11 N·s: every run fell with momentum coordination on and off, 4 of 8 with the angular-momentum task off).
scenario: walk
robot: pa45
duration: 10
timeout: 600
parameters:
  speed: 0.48
  push_direction: left
  push_impulse: [8.0, 9.0, 10.0, 11.0, 12.0]
  push_time: {range: [4.0, 4.7], steps: 8}
  noise_seed: {range: [1, 2]}
  momentum_coordination: [true, false]
  angular_momentum_weight_scale: [1.0, 0.0]
