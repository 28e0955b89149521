# Momentum coordination's value, the baseline (issue 26): pa45 walking 60 s at 0.48 m/s, 16 sensor-noise seeds
# × 4 arms. The arms: momentum_coordination true / false (false: l̇_ref = −K_l·l, the damping only) ×
# angular_momentum_weight_scale 1 / 0 (0: the WBC's angular-momentum task off). Each seed runs in every arm, so
# `poise compare` pairs the arms on it. Figures: com_std_{x,y}_mm, zmp_err_max_{x,y}_mm over the steady part.
scenario: walk
robot: pa45
duration: 60
timeout: 900
parameters:
  speed: 0.48
  momentum_coordination: [true, false]
  angular_momentum_weight_scale: [1.0, 0.0]
  noise_seed: {range: [1, 16]}
