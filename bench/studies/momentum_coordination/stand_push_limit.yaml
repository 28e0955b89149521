# Momentum coordination's value standing, pushed, with the push-recovery mode off (issue 26): the largest 0.1 s
# pelvis push pa45 survives standing (poise bench push's scan and bisection, one trajectory per impulse),
# forward and to the left, 8 sensor-noise seeds × the 4 arms of walk_048.yaml. The search resolves 0.25 N·s
# (its bisection tolerance): a difference of one or two steps is at its resolution.
scenario: push_limit
robot: pa45
config: no_push_recovery.yaml
timeout: 1800
parameters:
  push_direction: [forward, left]
  noise_seed: {range: [1, 8]}
  momentum_coordination: [true, false]
  angular_momentum_weight_scale: [1.0, 0.0]
