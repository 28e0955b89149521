# Robustness (issue 26): pa45 standing 10 s, pushed forward at 2 s with 0.5 × its LIPM ankle-only bound
# (18.35 N·s forward: 9.17 N·s), the simulated robot differing from its model over the issue's ranges (every link's
# mass, CoM and inertia; the soles' friction; the sensors' noise and latency; the actuators' torque limits).
# 40 random samples (seed 1); the controller runs on the robot's own file, unchanged.
scenario: push
robot: pa45
duration: 10
sampling: random
samples: 40
seed: 1
parameters:
  push_impulse: 9.17
  push_direction: forward
  push_time: 2.0
  mass_scale: {range: [0.85, 1.15]}
  com_offset_x: {range: [-0.02, 0.02]}
  com_offset_y: {range: [-0.02, 0.02]}
  inertia_scale: {range: [0.85, 1.15]}
  friction: {range: [0.5, 1.2]}
  noise_scale: {range: [0, 2]}
  latency_ms: {range: [0, 3]}
  torque_limit_scale: {range: [0.8, 1.2]}
  noise_seed: {range: [1, 1000]}
