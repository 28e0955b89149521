// EmbeddedMotionJacobian — the CoM Jacobian with embedded motion (MAHRU-R §III,
// eqs. 1–13; "Balance Control in Whole Body Coordination Framework for Biped
// Humanoid Robot MAHRU-R", Chang, Oh, Kim, Hong): the velocity-level inverse
// kinematics of a floating-base robot resolved through its support leg.
//
// Limbs: the two legs (the joints between the base and each sole frame) and the
// remaining joints (arms, waist, head: "posture" joints, whose desired motion is
// given in joint space, relative to the base). Leg 1 (`base_leg`) is the base limb:
// its sole moves with a given twist ẋ₁ (zero in face contact), the other leg's sole
// with a desired twist ẋ₂ (its swing, or zero when it stands too), the posture joints
// at given rates q̇_p. In Pinocchio's coordinates (base twist v_b in the base frame)
// with B_f, J_f the base and joint columns of a frame's Jacobian (LOCAL_WORLD_ALIGNED):
//     ẋ₁ = B₁ v_b + J₁ q̇₁  ⇒  v_b = g₀ − G q̇₁,  G = B₁⁻¹ J₁, g₀ = B₁⁻¹ ẋ₁     (eq. 8)
//     q̇₂ = J₂⁺ (ẋ₂ − B₂ v_b)                                                 (eq. 5)
//     ċ = C_b v_b + C₁ q̇₁ + C₂ q̇₂ + C_p q̇_p                                 (eq. 7)
// and substituting, the CoM moves with the base limb's joints alone (eqs. 11–13):
//     ċ_emc = J_emc q̇₁,  J_emc = C₁ − C_b G + C₂ J₂⁺ B₂ G,
//     ċ_emc = ċ − C_b g₀ − C₂ J₂⁺ (ẋ₂ − B₂ g₀) − C_p q̇_p,
// the embedded limbs' effect on the CoM being taken up by the support leg. With the
// torso's angular velocity ω_t = T_b v_b + T_p q̇_p held at its desired value (the
// body orientation controller, §IV-C), [J_emc; −T_b G] q̇₁ = [ċ_emc; ω_t − T_b g₀ −
// T_p q̇_p] gives q̇₁ (six equations; a leg of six joints is square), solved by damped
// least squares about a bias q̇₁⁰ (the posture's rate: the null space of a longer leg).
// X_i1 = B_i B₁⁻¹ of eq. 6 is B₂ G's factor; J⁺ is the singularity-robust inverse
// Jᵀ (J Jᵀ + λ² I)⁻¹ with λ² = 0 while J's smallest singular value σ ≥ ε and
// λ_max² (1 − σ²/ε²) below it ("Inverse kinematic solutions with singularity
// robustness for robot manipulator control", Nakamura & Hanafusa, §3): exact away from
// a singularity, bounded at it (a leg's straight knee).
//
// Model/Data: the limb partition is fixed at construction (from the sole frames'
// Jacobians); solve() uses preallocated workspaces: RT-safe (no allocation, no throw).
#pragma once

#include "poise/common/types.hpp"
#include "poise/dynamics/floating_base_dynamics.hpp"
#include "poise/model/robot_model.hpp"

#include <array>
#include <vector>

namespace poise {

/// What the embedded-motion resolution is asked for one tick (world axes, SI).
struct EmbeddedMotionTask {
  int base_leg{0};                          ///< 0 left, 1 right: the support leg (base limb)
  std::array<Vec6, 2> sole_twist{{Vec6::Zero(), Vec6::Zero()}};  ///< [v; ω] of each sole frame [m/s, rad/s]
  Vec3 com_velocity{Vec3::Zero()};          ///< ċ desired [m/s]
  Vec3 torso_angular_velocity{Vec3::Zero()};  ///< ω_t desired [rad/s]
  /// Desired joint rates [rad/s], joint order (numJoints()): the posture joints' are
  /// their motion (embedded); the legs' are the damped solution's bias q̇⁰.
  VecX joint_velocity;
};

class EmbeddedMotionJacobian {
 public:
  /// torso_frame: the frame whose angular velocity the task holds (the torso; the
  /// base itself on a robot without a waist). damping: λ_max, singular_value: ε of the
  /// singularity-robust inverse [-] (both > 0; a leg Jacobian's σ is in metres, the
  /// sole's lever arm). Throws std::invalid_argument when a leg shares a joint with the
  /// other or has no joint, or when the torso frame depends on a leg joint.
  EmbeddedMotionJacobian(const RobotModel& model, std::size_t torso_frame_id, double damping, double singular_value);

  const RobotModel& model() const { return model_; }
  /// Each leg's joints (indices into the joint vector, base → sole order) and the rest.
  const std::vector<int>& legJoints(int side) const { return leg_[static_cast<std::size_t>(side)]; }
  const std::vector<int>& postureJoints() const { return posture_; }

  /// The generalized velocity v (nv: the base twist in the base frame, then the joint
  /// rates) that realizes `task` at the configuration of `dyn` (its update() or
  /// updateCentroidal() and the sole/torso Jacobians current). `v` must have size nv.
  /// The CoM and torso rows are met exactly unless the damped solution is bounded by λ,
  /// the soles' twists exactly (up to λ on the swing leg), the posture joints exactly.
  /// RT-safe. Returns false (v untouched) on a non-finite input or result.
  bool solve(const FloatingBaseDynamics& dyn, const EmbeddedMotionTask& task, VecX& v);

  /// The last solve's J_emc (3 × n₁, eq. 13) and ċ_emc (eq. 12), for tests and telemetry.
  const Mat3X& comJacobian() const { return J_emc_side_[static_cast<std::size_t>(last_base_)]; }
  const Vec3& comVelocity() const { return c_dot_emc_; }

 private:
  const RobotModel& model_;
  std::size_t torso_frame_id_;
  double lambda_sq_, epsilon_;
  std::array<std::vector<int>, 2> leg_;
  std::vector<int> posture_;
  // workspaces (sized at construction; [side] for the legs, which may differ in length)
  Mat6X J_torso_;                             // 6 × nv
  std::array<Mat6X, 2> J_leg_, G_;            // a sole's joint columns J_k; G = B⁻¹ J (6 × n_k)
  std::array<Mat3X, 2> C_leg_;                // the CoM Jacobian's columns of each leg
  Mat3X C_posture_, T_posture_;               // CoM / torso angular rows on the posture joints
  std::array<Mat3X, 2> J_emc_side_;           // J_emc with either leg as the base limb (3 × n_k)
  std::array<Mat6X, 2> A_;                    // [J_emc; −T_b G]
  std::array<MatX, 2> J_pinv_, P_;            // the swing leg's J⁺ (n × 6) and J⁺ B₂ G (n₂ × n₁)
  VecX q_dot_posture_;
  std::array<VecX, 2> q_dot_leg_, bias_leg_, r_leg_;
  int last_base_{0};
  Vec3 c_dot_emc_{Vec3::Zero()};
};

}  // namespace poise
