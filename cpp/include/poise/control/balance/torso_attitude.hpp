// TorsoAttitude — the upper-body attitude law that drives the WBC's torso
// orientation task (Foot Tilting §III-C eq. 13, with the integral term of MAHRU-R
// §IV-C's body orientation PI law).
//
//   ω_d(i) = K_p e(i) − K_d ω_t(i) + K_i Σ e·T,      e = log(R_ref R_tᵀ)
//   R_d(i) = exp(ω_d(i) T) R_d(i−1)
//
// R_t, ω_t: the measured torso orientation and angular velocity (from the
// estimate); R_ref: the desired posture (the standing torso orientation,
// upright). R_d and ω_d become the WBC torso task's reference (R_torso,
// omega_torso): the torso is not pulled back to R_ref at once after a push
// but at the rate of the law, which leaves the hips room to produce the
// reaction torque (004: "realized indirectly by controlling the rate of change
// of the orientation of the body").
//
// Choices where the papers are specific to their robots: 004 writes the law
// for the pitch angle and 002 in roll-pitch-yaw angles with the Euler-rate map
// T(φ). By default the error is the rotation vector in world axes, all three
// axes, which needs no T(φ) and has no Euler singularity. With `euler_rates`,
// 002's form:
//   ω_d = T(φ) [K_p (φ_ref − φ) + K_i Σ (φ_ref − φ)·T] − K_d ω_t,
//   φ = (roll, pitch, yaw) of R = R_z(yaw) R_y(pitch) R_x(roll),
//   T(φ) = [cψ cθ, −sψ, 0; sψ cθ, cψ, 0; −sθ, 0, 1]  (ω_world = T(φ) φ̇),
// the angle errors wrapped to (−π, π]. |ω_d| is bounded (max_rate) and the
// integral is clamped per axis (anti-windup).
//
// Frames: world (MuJoCo's = the estimator's), angular quantities in world axes.
#pragma once

#include "poise/common/fields.hpp"
#include "poise/common/types.hpp"

namespace poise {

struct TorsoAttitudeConfig {
  bool enabled{true};          ///< off: the torso task holds the standing orientation (R_d = R_ref, ω_d = 0)
  double kp{2.0};              ///< K_p [1/s] (004's experiments: 2.0)
  double kd{0.2};              ///< K_d [-] on the measured torso rate (004: 0.2)
  double ki{-1.0};             ///< K_i [1/s²] (002's integral term; 0: 004's law); < 0: the controller's default (effectiveKi)
  double integral_limit{0.2};  ///< |Σ e·T| bound per axis [rad·s]
  double max_rate{1.0};        ///< |ω_d| bound [rad/s]
  bool euler_rates{false};     ///< 002's form: the error in roll-pitch-yaw angles through T(φ)

  template <class V>
  static void fields(V& v) {
    using C = TorsoAttitudeConfig;
    v("enabled", &C::enabled, field::any(), "", "off: the torso task holds the standing orientation");
    v("kp", &C::kp, field::nonNegative(), "1/s", "K_p of the attitude law");
    v("kd", &C::kd, field::nonNegative(), "", "K_d on the measured torso rate");
    v("ki", &C::ki, field::finite(), "1/s²",
      "K_i, the integral term (0: none; < 0: K_p²/(4 (1 + K_d)) with the kinematic controller without the vibration damping, else 0)");
    v("integral_limit", &C::integral_limit, field::nonNegative(), "rad·s", "|Σ e·T| bound per axis");
    v("max_rate", &C::max_rate, field::positive(), "rad/s", "|ω_d| bound");
    v("euler_rates", &C::euler_rates, field::any(), "",
      "MAHRU-R's form: the error in roll-pitch-yaw angles mapped by T(φ) (false: the rotation vector)");
  }

  void validate() const;  ///< throws std::invalid_argument naming the field, value and range

  /// K_i in effect [1/s²]: ki, or for ki < 0 the default of the controller the law serves. Under the
  /// kinematic controller the torso follows ω_d as commanded, φ̇ = ω_d, so with ω_t = φ̇ the law closes
  /// (1 + K_d) s² + K_p s + K_i: K_p²/(4 (1 + K_d)) is its critically damped K_i, and it removes the
  /// steady lean the servos' compliance leaves. Not with the ankles' vibration damping, which reads the
  /// pelvis's rate as the legs' sway: the integral's turn of the pelvis then feeds it. Under the torque
  /// WBC the torso task's own PD tracks R_d and an integral did not help: 0. (Measured:
  /// docs/concepts/momentum.md, "Torso attitude".)
  double effectiveKi(bool kinematic_controller, bool vibration_damping = false) const {
    return ki >= 0.0 ? ki : (kinematic_controller && !vibration_damping ? kp * kp / (4.0 * (1.0 + kd)) : 0.0);
  }
};

/// (roll, pitch, yaw) [rad] of R = R_z(yaw) R_y(pitch) R_x(roll). RT-safe.
Vec3 rollPitchYaw(const Mat3& R);
/// T(φ): ω_world = T(φ) φ̇ for those angles. RT-safe.
Mat3 eulerRateMap(const Vec3& rpy);
/// Each angle wrapped to [−π, π] [rad]. RT-safe.
Vec3 wrapAngles(const Vec3& angles);

class TorsoAttitude {
 public:
  /// kinematic_controller (the torso's rate is commanded: EmbeddedMotionController) and
  /// vibration_damping (AnkleVibrationDamping on) set the default K_i (TorsoAttitudeConfig::effectiveKi);
  /// config() holds the K_i in effect.
  TorsoAttitude(const TorsoAttitudeConfig& config, bool kinematic_controller = false, bool vibration_damping = false);

  const TorsoAttitudeConfig& config() const { return config_; }

  /// Sets the desired posture and starts R_d there (zero rate, zero integral).
  /// RT-safe.
  void reset(const Mat3& R_world_torso_ref);

  /// One tick of the law from the measured torso orientation / angular
  /// velocity (world axes) over dt [s]; R_d, ω_d are then desired() /
  /// desiredRate(). Non-finite input or dt ≤ 0 leaves R_d unchanged with
  /// ω_d = 0 (and returns false). RT-safe, no allocation.
  bool update(const Mat3& R_world_torso, const Vec3& omega_torso_world, double dt);

  const Mat3& desired() const { return R_d_; }            ///< R_d, world
  const Vec3& desiredRate() const { return omega_d_; }    ///< ω_d [rad/s], world
  const Vec3& error() const { return error_; }            ///< e = log(R_ref R_tᵀ) [rad], world
  const Mat3& reference() const { return R_ref_; }        ///< R_ref, world

 private:
  TorsoAttitudeConfig config_;
  Mat3 R_ref_{Mat3::Identity()};
  Mat3 R_d_{Mat3::Identity()};
  Vec3 omega_d_{Vec3::Zero()};
  Vec3 error_{Vec3::Zero()};
  Vec3 integral_{Vec3::Zero()};
};

}  // namespace poise
