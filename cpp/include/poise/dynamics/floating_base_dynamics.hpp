// FloatingBaseDynamics — the per-tick rigid-body quantities of Parallel Ankle Kinematics and Momentum Coordination §3.1–3.2
// over Pinocchio:
//   M(q) q̈ + C(q, q̇) q̇ + g(q) = B τ + J_cᵀ f_c          (floating base)
//   h_G = A_G(q) v,  ḣ_G = A_G v̇ + Ȧ_G v                  (centroidal momentum,
//        h_G = [linear; angular] about the CoM, expressed in world axes)
//
// Model/Data split: `RobotModel` is immutable; this object owns the Pinocchio
// Data and every output buffer, sized once in the constructor. `update()` and
// every accessor are RT-safe: no heap allocation, no exception.
#pragma once

#include "poise/common/types.hpp"
#include "poise/model/robot_model.hpp"

#include <memory>
#include <vector>

namespace poise {

class FloatingBaseDynamics {
 public:
  explicit FloatingBaseDynamics(const RobotModel& model);
  FloatingBaseDynamics(FloatingBaseDynamics&&) noexcept;
  ~FloatingBaseDynamics();

  const RobotModel& model() const { return model_; }

  /// Frame placements only (forward kinematics at q, no dynamics): afterwards
  /// framePosition()/frameRotation() are valid, everything else keeps its
  /// last update() value. ~1/10 of update(); used for leg kinematics. RT-safe.
  void updateKinematics(const VecX& q);

  /// Computes everything below at (q, v). Sizes must be nq, nv (checked with
  /// assert only); the quaternion must be normalised. RT-safe.
  void update(const VecX& q, const VecX& v);

  /// Computes only the centre-of-mass and centroidal-momentum quantities
  /// (comPosition/Velocity/Jacobian, A_G, h_G, Ȧ_G v) at (q, v) — the subset
  /// of update()'s, equal to rounding (update() takes them from its crba and
  /// RNEA passes, this from the centroidal map and its time variation). The
  /// other outputs keep their previous values. RT-safe.
  void updateCentroidal(const VecX& q, const VecX& v);

  // --- joint-space dynamics (nv × nv, nv) ---
  const MatX& massMatrix() const { return M_; }              ///< M(q), symmetric, armature included
  const VecX& nonlinearEffects() const { return nle_; }      ///< C(q, q̇) q̇ + g(q)
  const VecX& gravityTorque() const { return g_; }           ///< g(q)

  // --- centre of mass ---
  const Vec3& comPosition() const { return p_com_world_; }   ///< [m], world
  const Vec3& comVelocity() const { return v_com_world_; }   ///< [m/s], world
  /// 3 × nv, ṗ_com = J v (world axes). Equal to the linear rows of A_G / mass.
  const Mat3X& comJacobian() const { return J_com_world_; }

  // --- centroidal momentum ---
  const Mat6X& centroidalMomentumMatrix() const { return A_g_; }  ///< 6 × nv
  const Vec6& centroidalMomentum() const { return h_g_; }         ///< [p (kg·m/s); l (kg·m²/s)]
  const Vec6& centroidalMomentumBias() const { return hdot_bias_; }  ///< Ȧ_G v: ḣ_G = A_G v̇ + Ȧ_G v

  // --- contact frames (index k into RobotModel::contactFrames()) ---
  /// 6 × nv Jacobian of frame k, LOCAL_WORLD_ALIGNED (origin of the frame,
  /// world axes): [v_lin; ω] = J v.
  const Mat6X& contactJacobian(int k) const { return J_contact_[k]; }
  /// Classical acceleration drift J̇ v of frame k (same frame convention).
  const Vec6& contactDrift(int k) const { return drift_contact_[k]; }
  /// Placement of contact frame k in world: position and rotation.
  const Vec3& contactPosition(int k) const { return p_contact_world_[k]; }
  const Mat3& contactRotation(int k) const { return R_world_contact_[k]; }

  // --- any frame (valid after update() or updateKinematics(); frame_id from
  // RobotModel::frameId). Each call places its frame (one SE3 product) from the
  // last update's joint placements; the reference stays valid until the next
  // call for the same frame or the next update. RT-safe. ---
  /// Origin of Pinocchio frame `frame_id` in world [m] (assert-checked id).
  const Vec3& framePosition(std::size_t frame_id) const;
  /// R_world_frame of Pinocchio frame `frame_id`.
  const Mat3& frameRotation(std::size_t frame_id) const;
  /// 6 × nv Jacobian of any frame, LOCAL_WORLD_ALIGNED, written into J (which
  /// must be 6 × nv). RT-safe (no allocation).
  void frameJacobian(std::size_t frame_id, Mat6X& J) const;
  /// Classical acceleration drift J̇ v of any frame (LOCAL_WORLD_ALIGNED).
  Vec6 frameDrift(std::size_t frame_id) const;
  /// Angular velocity of any frame, world axes [rad/s] (= the angular rows of
  /// frameJacobian() times v), read from update()'s forward pass without
  /// forming the Jacobian. RT-safe.
  Vec3 frameAngularVelocity(std::size_t frame_id) const;

 private:
  const RobotModel& model_;
  std::unique_ptr<pinocchio::Data> data_;
  MatX M_;
  VecX nle_, g_, zero_v_;
  Vec3 p_com_world_, v_com_world_;
  Mat3X J_com_world_;
  Mat6X A_g_;
  Vec6 h_g_, hdot_bias_;
  std::vector<Mat6X> J_contact_;
  std::vector<Vec6> drift_contact_;
  std::vector<Vec3> p_contact_world_;
  std::vector<Mat3> R_world_contact_;
};

}  // namespace poise
