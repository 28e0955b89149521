# Momentum coordination's value, pushed while walking (issue 26): pa45 at 0.48 m/s for 10 s, pushed forward on
# the pelvis (0.1 s) at eight gait phases (push_time 4.0 … 4.7 s, an eighth of the 0.8 s gait period apart), 2
# sensor-noise seeds each, at five impulses across the fall boundaries of a first pass of this study (at 22 N·s
# 4 of 8 runs fell with momentum coordination off, none with it on) × the 4 arms of walk_048.yaml. Pairs: the
# same impulse, phase and seed.
scenario: walk
robot: pa45
duration: 10
timeout: 600
parameters:
  speed: 0.48
  push_direction: forward
  push_impulse: [18.0, 20.0, 22.0, 24.0, 26.0]
  push_time: {range: [4.0, 4.7], steps: 8}
  noise_seed: {range: [1, 2]}
  momentum_coordination: [true, false]
  angular_momentum_weight_scale: [1.0, 0.0]
