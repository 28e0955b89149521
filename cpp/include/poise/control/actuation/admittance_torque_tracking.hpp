// AdmittanceTorqueTracking — a torque command through a position servo (Foot Tilting
// §II-D, eqs. 6–9): the servo's position reference is moved, every tick, by the
// error between the desired torque τ_d and the measured torque τ, so that the
// torque the servo ends up applying is τ_d.
//
// The admittance (eq. 6, 7) with its equilibrium q₀ offset by eq. 8,
//     B_d θ̇_d + K_d (θ_d − q₀) = (K_d − K_s)/K_s · τ + B_d/K_s · τ̇,
//     q₀(i) = θ_d(i−1) − τ(i)/K_s + τ_d(i)/K_d,
// discretised with the backward difference at the tick T, is eq. 9:
//     θ_d(i) = θ_d(i−1) + [τ_d(i) − τ(i) + (B_d/K_s) τ̇(i)] / (K_d + B_d/T),
//     τ̇(i) = (τ(i) − τ(i−1)) / T.
// K_s is the stiffness of the path from the reference to the measured torque
// (servo, transmission, contact in series), taken from above: against a spring
// of stiffness K < K_s measured one tick late, the loop
//     τ(z)/τ_d(z) = K a z⁻¹ / (1 − (1 − K a + K c) z⁻¹ + K c z⁻²),
//     a = T / (K_d T + B_d),  c = B_d / (K_s (K_d T + B_d)),
// is stable; K_s = 1.5 K with K_d = K, B_d = 0.06 s · K_d (the seed's
// 1500 / 1000 / 60) leaves no overshoot in a step; K_s = K rings.
//
// With `feedforward` (the default) the reference is the servo's law solved for τ_d
// plus a correction that eq. 9's integral gain accumulates from the error of the last
// command (the torque measured now is that command's outcome):
//     θ_d(i) = θ(i) + (τ_d(i) + k_d θ̇(i)) / k_p + ε(i),
//     ε(i) = ε(i−1) + (τ_d(i−1) − τ(i)) / (K_d + B_d/T),
// so a servo that matches its model tracks at once and the admittance only takes up
// what the model misses (friction, the sole's dynamics). Eq. 9 alone (feedforward off,
// the seed's) tracks within its loop's bandwidth, B_d (1 − K/K_s) / K: standing, not a
// swing leg.
//
// Behind a flexible transmission (a spring k between the servo's rotor, where the encoder is, and
// the link) the servo's torque reaches τ_d only once the spring has deflected by τ_d / k: the
// rotor must travel (τ_d − τ_now) / k farther, τ_now the servo's law on the last reference at the
// measured state (≈ the spring's torque: the rotor is light). With `feedforward` the inverse adds
// that travel,
//     θ_d(i) = θ(i) + (τ_d(i) + k_d θ̇(i)) / k_p + (τ_d(i) − τ_now(i)) / k + ε(i),
// the quasi-static inverse of the servo and the spring in series; without it each tick would only
// blend τ_d with τ_now in the ratio k : k_p.
//
// The servo is given the reference alone (zero reference rate): its damping acts on the
// joint's own velocity. A reference rate θ̇_d would return each tick's step through
// k_d / T into the measured torque, which makes the loop unstable at servo gains.
//
// Per actuator; every quantity in actuator space [rad], [N·m]. Model/Data: the
// gains are fixed at construction; update() is RT-safe (no allocation, no throw).
#pragma once

#include "poise/common/fields.hpp"
#include "poise/common/types.hpp"

namespace poise {

/// The admittance's gains as multiples of each actuator's servo stiffness k_p
/// (so that one configuration serves every joint and every robot).
struct AdmittanceConfig {
  double stiffness_scale{1.5};   ///< K_s / k_p (> 1: K_s bounds the torque path's stiffness from above)
  double desired_scale{1.0};     ///< K_d / k_p (seed: K_d / K_s = 1000 / 1500)
  double damping_time{0.06};     ///< B_d / K_d [s] (seed: 60 / 1000)
  bool feedforward{true};        ///< the servo's inverse ahead of the admittance (false: eq. 9 alone)

  template <class V>
  static void fields(V& v) {
    using C = AdmittanceConfig;
    v("stiffness_scale", &C::stiffness_scale, field::positive("> 0"), "", "K_s over the servo's stiffness");
    v("desired_scale", &C::desired_scale, field::positive("> 0"), "", "K_d over the servo's stiffness");
    v("damping_time", &C::damping_time, field::positive("> 0"), "s", "B_d over K_d");
    v("feedforward", &C::feedforward, field::any(), "",
      "the servo's law solved for the torque ahead of the admittance (false: eq. 9 alone, the seed's)");
  }
  void validate() const;  ///< throws std::invalid_argument naming the field
};

class AdmittanceTorqueTracking {
 public:
  /// servo_kp, servo_kd: each actuator's servo gains [N·m/rad], [N·m·s/rad] (kp > 0);
  /// effort_limit: the servo's torque bound [N·m] (the reference is kept where the
  /// servo can still produce it); dt: the tick [s]; transmission_stiffness: each actuator's
  /// spring between its servo and its link [N·m/rad], 0 where rigid (empty: all rigid).
  /// Throws on bad sizes or values.
  AdmittanceTorqueTracking(const AdmittanceConfig& config, const VecX& servo_kp, const VecX& servo_kd,
                           const VecX& effort_limit, double dt, const VecX& transmission_stiffness = VecX());

  int size() const { return static_cast<int>(kp_.size()); }
  double stiffness(int i) const { return ks_[i]; }        ///< K_s [N·m/rad]
  double desiredStiffness(int i) const { return kd_adm_[i]; }  ///< K_d [N·m/rad]
  double damping(int i) const { return bd_[i]; }          ///< B_d [N·m·s/rad]

  /// Forget the state: the next update() starts from the servo's inverse. RT-safe.
  void reset() { primed_ = false; }
  bool primed() const { return primed_; }

  /// The torque each servo applies for the last reference at the measured state,
  /// k_p (θ_d − θ) − k_d θ̇, within the effort limit: the joint torque
  /// estimate of a servo that reports none. Before the first update: zero. RT-safe.
  void servoTorque(const VecX& theta, const VecX& theta_dot, VecX& tau) const;

  /// One tick per actuator: τ_d desired and τ measured [N·m] → the position
  /// reference θ_d [rad] for the servo (its rate reference is zero): the feed-forward
  /// law above, or eq. 9 alone. The first tick after reset() places θ_d at the servo's
  /// inverse, θ + (τ_d + k_d θ̇)/k_p, so the servo starts at the desired torque. θ_d stays within θ ± (limit + k_d|θ̇|)/k_p
  /// (no wind-up while the servo saturates). RT-safe; non-finite inputs hold θ_d.
  void update(const VecX& tau_desired, const VecX& tau_measured, const VecX& theta, const VecX& theta_dot,
              VecX& position);

  const VecX& position() const { return theta_d_; }  ///< θ_d [rad]

 private:
  VecX kp_, kdv_, limit_, ks_, kd_adm_, bd_;
  VecX compliance_;  // 1 / k of each actuator's transmission [rad/(N·m)], 0 rigid
  double servoLaw(int i, double theta, double theta_dot) const;  // k_p (θ_d − θ) − k_d θ̇ within the limit
  double dt_;
  bool feedforward_{true};
  VecX theta_d_, tau_prev_, desired_prev_, correction_;  // correction_: ε [rad]
  bool primed_{false};
};

}  // namespace poise
