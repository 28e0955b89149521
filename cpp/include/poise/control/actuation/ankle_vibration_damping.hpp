#pragma once
// Ankle vibration damping for position drives (MAHRU-R §IV-A: a damping controller at the ankle joints
// that suppresses the support leg's residual vibration without changing the joints' steady-state angles).
//
// The model. On its support leg the body sways on the leg's compliance (the servos' stiffness, a harmonic
// drive's spring): with θ the body's lean about the ankle axis, u the ankle's servo reference,
//   I θ̈ + c θ̇ + (K − m g h) θ = K u ,
// a lightly damped mode ω_n² = (K − m g h) / I, ζ = c / (2 I ω_n). The controller moves the reference by
//   u = u₀ − g θ̇ ,
// which adds K g to c; a rate is zero at rest, so the steady state (u₀'s angle) is unchanged. The gain for a
// target damping ratio comes from the mode identified standing (`poise sim flexible-mode`, which derives the
// single-support mode from it: poise.sim.flexible_mode.damping_gain).
//
// On the robot. θ̇ is the base's measured angular velocity ω (world; the walking references hold the
// pelvis upright, so its rate is the sway), low-passed at `cutoff` for the gyro's noise. (No washout: a
// high-pass turns the rate's slow part into a negative feedback on the lean, which felled the push recovery;
// at rest the offsets are the estimator's gyro-bias error times g, a few 0.1 mrad.) For ankle joint j with axis a_j (world,
// the sole Jacobian's angular column), the servo reference of a loaded foot k moves by
//   Δq_j = s_k g_j a_jᵀ ω_f        [rad]
// with s_k the foot's share of the measured normal force (single support: 1; double support: each foot its
// share, so that the added damping is the same in both). The sign: a servo torque τ = k_p Δq acts as −a τ on
// the shank, opposing the shank's rotation along a.
#include "poise/common/fields.hpp"
#include "poise/common/types.hpp"

namespace poise {

struct VibrationDampingConfig {
  bool enabled{false};
  double gain_roll{0.0};   ///< g about the ankle roll axes [s]
  double gain_pitch{0.0};  ///< g about the ankle pitch axes [s]
  double cutoff{10.0};     ///< the rate's first-order low-pass [Hz]

  template <class V>
  static void fields(V& v) {
    using C = VibrationDampingConfig;
    v("enabled", &C::enabled, field::any(), "", "position drives: the ankles' servo references damp the body's sway");
    v("gain_roll", &C::gain_roll, field::in(0.0, 1.0, "in [0, 1] s"), "s",
      "ankle roll reference per rad/s of the base's roll rate (poise sim flexible-mode suggests it)");
    v("gain_pitch", &C::gain_pitch, field::in(0.0, 1.0, "in [0, 1] s"), "s",
      "ankle pitch reference per rad/s of the base's pitch rate (poise sim flexible-mode suggests it)");
    v("cutoff", &C::cutoff, field::in(0.1, 200.0, "in [0.1, 200] Hz"), "Hz", "the base rate's low-pass");
  }
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// The law above; a fixed-size state (the filtered rate). RT-safe after construction.
class AnkleVibrationDamping {
 public:
  /// dt: the tick [s]. Throws std::invalid_argument on a bad config.
  AnkleVibrationDamping(const VibrationDampingConfig& config, double dt);

  /// Forget the filtered rate (the next update starts the low-pass at its input).
  void reset();
  /// One tick's base angular velocity, world axes [rad/s]; a non-finite one is ignored. RT-safe.
  void update(const Vec3& omega_world);
  /// (Δq_roll, Δq_pitch) [rad] of a foot whose ankle axes are a_roll, a_pitch (world, unit) carrying the share
  /// `share` ∈ [0, 1] of the measured normal force. RT-safe.
  Vec2 offset(const Vec3& a_roll, const Vec3& a_pitch, double share) const;
  /// The low-passed rate the offsets use [rad/s], world.
  const Vec3& filteredRate() const { return omega_f_; }

 private:
  VibrationDampingConfig config_;
  double alpha_;  // the low-pass's weight on the new sample
  Vec3 omega_f_{Vec3::Zero()};
  bool started_{false};
};

}  // namespace poise
