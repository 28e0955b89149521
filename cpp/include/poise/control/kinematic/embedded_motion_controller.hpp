// EmbeddedMotionController — the kinematic whole-body controller of position-
// controlled robots (MAHRU-R §III–IV): each tick the WBC references become a
// velocity-level task resolved by the CoM Jacobian with embedded motion
// (embedded_motion_jacobian.hpp), and the joint position references are its
// integral. Beside the torque WBC (whole_body_qp.hpp, through the admittance on a
// position-drive robot), selected with `embedded_motion.enabled`.
//
// The task's laws (world axes, the estimated state of the tick):
//   CoM, horizontal (the CoM/ZMP controller of the resolved-momentum framework the
//   seed builds on: "Posture/Walking Control for Humanoid Robot Based on Kinematic
//   Resolution of CoM Jacobian With Embedded Motion", Choi et al., §IV, with a
//   velocity term added):
//     ċ = ċ_ref + k_c (c_ref − c) + k_v (ċ_ref − ċ) − k_z (p_ref − p),
//   p the ZMP measured by the F/T sensors, p_ref = c_ref − c̈_ref (c_ref,z − z_g)/g
//   the reference's own ZMP, c and ċ the estimate. A servo is a spring: the body is an
//   inverted pendulum (mass m, height h, ω² = g/h) on the ankle's stiffness K and
//   damping D, I φ̈ = (m g h − K) φ + K u + D (u̇ − φ̇), its command u following the law.
//   k_c = 3 ω, k_z = ω, k_v = 4 keep every pole of that loop left of −1.2 /s for any
//   K from 1.01 m g h (a soft servo in single support) up (300 m g h: −1.57 /s), with
//   D = K / 64 s⁻¹; the Choi et al. law alone (k_v = 0) needs
//   K ≫ m g h. A larger k_z (2 ω) is faster in that linear model but parks the CoP on
//   the toe, where the sole's edge bounds it (a soft-ankled robot standing).
//   ċ is low-passed (velocity_cutoff): on a robot whose CoM followed the command within
//   the tick, the velocity term alone would be w_k = −k_v w_{k−1}, unstable for k_v > 1;
//   through a first-order low-pass of pole a it is stable for k_v < (1 + a)/(1 − a)
//   (10 Hz at 1 kHz: 32).
//   CoM height: ċ_z = ċ_ref,z + k_c (c_ref,z − c_z) + k_v (ċ_ref,z − ċ_z).
//   Swing sole: ẋ = ẋ_ref + k_f [p_ref − p; log(R_ref Rᵀ)]; a sole in contact: 0.
//   Torso: the attitude law's ω_d (TorsoAttitude: §IV-C's body orientation control).
//   Posture joints (arms, waist, head): q̇ = q̇_ref + k_q (q_ref − q_cmd), on the
//   commanded angles (a motion relative to the body, embedded in the CoM task).
// The support leg is the base limb: the foot in contact, in double support the
// last one (a foot in contact does not move, so either serves).
//
// The joint references q_cmd integrate the solution, within the joint limits, from
// the measured angles at activate(). The rates go to the servos as their velocity
// references. Model/Data: sized at construction; update() RT-safe.
#pragma once

#include "poise/common/fields.hpp"
#include "poise/common/types.hpp"
#include "poise/control/kinematic/embedded_motion_jacobian.hpp"
#include "poise/control/wbc/whole_body_qp.hpp"
#include "poise/dynamics/floating_base_dynamics.hpp"
#include "poise/model/robot_model.hpp"

namespace poise {

struct EmbeddedMotionConfig {
  bool enabled{false};          ///< the kinematic controller instead of the torque WBC (position drives)
  double com_gain_scale{3.0};   ///< k_c / ω, ω = √(g / h) at activate() [-]
  double zmp_gain_scale{1.0};   ///< k_z / ω [-] (< com_gain_scale)
  double com_damping{4.0};      ///< k_v, on the CoM velocity error [-]
  double foot_gain{40.0};       ///< k_f [1/s]
  double posture_gain{10.0};    ///< k_q [1/s]
  double damping{0.05};         ///< λ_max of the singularity-robust inverse [-]
  double singular_value{0.02};  ///< ε: the singular value below which the damping starts [-]
  double zmp_cutoff{25.0};      ///< the measured ZMP's first-order low-pass [Hz]
  double velocity_cutoff{10.0}; ///< the estimated CoM velocity's low-pass [Hz]

  template <class V>
  static void fields(V& v) {
    using C = EmbeddedMotionConfig;
    v("enabled", &C::enabled, field::any(), "",
      "the kinematic controller with the embedded-motion CoM Jacobian instead of the torque WBC (position drives)");
    v("com_gain_scale", &C::com_gain_scale, field::positive("> 0"), "", "k_c over the LIPM's ω = sqrt(g/h)");
    v("zmp_gain_scale", &C::zmp_gain_scale, field::nonNegative(">= 0"), "",
      "k_z over ω (the measured ZMP's feedback; below com_gain_scale)");
    v("com_damping", &C::com_damping, field::nonNegative(">= 0"), "", "k_v: the CoM velocity error's gain");
    v("foot_gain", &C::foot_gain, field::positive("> 0"), "1/s", "the swing sole's pose feedback");
    v("posture_gain", &C::posture_gain, field::nonNegative(">= 0"), "1/s", "the posture joints' feedback on their references");
    v("damping", &C::damping, field::positive("> 0"), "", "λ_max of the singularity-robust inverse");
    v("singular_value", &C::singular_value, field::positive("> 0"), "",
      "ε: below this smallest singular value the damping starts");
    v("zmp_cutoff", &C::zmp_cutoff, field::positive("> 0"), "Hz", "the measured ZMP's low-pass");
    v("velocity_cutoff", &C::velocity_cutoff, field::positive("> 0"), "Hz",
      "the estimated CoM velocity's low-pass (k_v's loop: stable for k_v < (1 + a)/(1 − a), a its pole)");
  }
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// The measured state the controller closes its loops on (one tick).
struct EmbeddedMotionInput {
  Vec3 p_com{Vec3::Zero()};          ///< estimated CoM [m], world
  Vec3 v_com{Vec3::Zero()};          ///< its velocity [m/s]
  Vec3 zmp{Vec3::Zero()};            ///< measured ZMP [m], world (valid: zmp_valid)
  bool zmp_valid{false};
  double ground_z{0.0};              ///< the support's height [m]
};

class EmbeddedMotionController {
 public:
  /// Throws std::invalid_argument on a bad config (naming the field) or a robot the
  /// Jacobian cannot partition (EmbeddedMotionJacobian).
  EmbeddedMotionController(const RobotModel& model, const EmbeddedMotionConfig& config, std::size_t torso_frame_id,
                           double dt);

  const EmbeddedMotionConfig& config() const { return config_; }
  const EmbeddedMotionJacobian& jacobian() const { return jacobian_; }

  /// Starts the references at the measured joint angles; com_height: the CoM above the
  /// soles [m] (ω for the CoM/ZMP gains). Not RT-safe in intent (once, at activation).
  void activate(const VecX& q_joints, double com_height);
  bool active() const { return active_; }
  /// Starts the references over at the measured joint angles (after a tick the servos
  /// held), keeping the gains. RT-safe.
  void restart(const VecX& q_joints);

  /// One tick at the configuration of `dyn` (updated at the estimate): the references
  /// `ref` (in_contact, CoM, feet, torso rate, posture) → the joint position and rate
  /// references (joint order) [rad], [rad/s]. False (outputs untouched, the references
  /// kept) when no foot is in contact, on a non-finite input or before activate().
  /// RT-safe.
  bool update(const FloatingBaseDynamics& dyn, const WbcReferences& ref, const EmbeddedMotionInput& in);

  const VecX& jointPosition() const { return q_cmd_; }   ///< q_cmd [rad]
  const VecX& jointVelocity() const { return q_dot_; }   ///< this tick's rates [rad/s]
  const VecX& velocity() const { return v_; }            ///< the full solution v (nv)
  int baseLeg() const { return base_leg_; }
  double comGain() const { return k_c_; }  ///< k_c [1/s]
  double zmpGain() const { return k_z_; }  ///< k_z [1/s]
  const Vec3& filteredZmp() const { return zmp_filtered_; }
  /// Replace a joint's reference (an actuator limit clamped it: no wind-up). RT-safe.
  void setJointPosition(int joint, double q) { q_cmd_[joint] = q; }

 private:
  const RobotModel& model_;
  EmbeddedMotionConfig config_;
  EmbeddedMotionJacobian jacobian_;
  double dt_;
  double k_c_{0.0}, k_z_{0.0}, zmp_alpha_{1.0};
  EmbeddedMotionTask task_;
  VecX q_cmd_, q_dot_, v_;
  Vec3 zmp_filtered_{Vec3::Zero()}, v_com_filtered_{Vec3::Zero()};
  bool have_zmp_{false}, have_velocity_{false};
  double velocity_alpha_{1.0};
  int base_leg_{0};
  bool active_{false};
};

}  // namespace poise
