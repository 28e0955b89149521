# Robustness (issue 26): pa45 walking 30 s at 0.48 m/s, the simulated robot differing from its model over the
# issue's ranges (as stand_push_pa45.yaml). 40 random samples (seed 1).
scenario: walk
robot: pa45
duration: 30
timeout: 900
sampling: random
samples: 40
seed: 1
parameters:
  speed: 0.48
  mass_scale: {range: [0.85, 1.15]}
  com_offset_x: {range: [-0.02, 0.02]}
  com_offset_y: {range: [-0.02, 0.02]}
  inertia_scale: {range: [0.85, 1.15]}
  friction: {range: [0.5, 1.2]}
  noise_scale: {range: [0, 2]}
  latency_ms: {range: [0, 3]}
  torque_limit_scale: {range: [0.8, 1.2]}
  noise_seed: {range: [1, 1000]}
