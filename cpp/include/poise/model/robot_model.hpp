// RobotModel — the immutable rigid-body description of a floating-base robot,
// built once at configure time from the control model's URDF (serial-equivalent
// ankle: the closed chain's crank/rod masses are lumped into the shank).
//
// Coordinates (Pinocchio's free flyer):
//   q = [p_base_world(3), quat_world_base (x, y, z, w)(4), q_joints(n_j)]   nq = 7 + n_j
//   v = [v_base_base(3) (linear, base frame), ω_base_base(3), q̇_joints]    nv = 6 + n_j
#pragma once

#include "poise/common/types.hpp"

#include <memory>
#include <string>
#include <vector>

#include <pinocchio/multibody/fwd.hpp>

namespace poise {

struct RobotModelOptions {
  /// Reflected rotor inertia per actuated joint [kg·m²], by joint name; added to
  /// the mass matrix diagonal (Pinocchio `armature`, MuJoCo `armature`).
  std::vector<std::pair<std::string, double>> armature;
  /// Frames used as foot contact frames (sole centre below the ankle), e.g.
  /// {"left_sole", "right_sole"}. Each must exist in the URDF.
  std::vector<std::string> contact_frames;
};

/// Immutable after construction. Cheap to share by const reference (objects
/// that keep a `const RobotModel&`, e.g. FloatingBaseDynamics, must not outlive it).
class RobotModel {
 public:
  /// Parses the URDF text with a free-flyer root (Pinocchio joint "root_joint"
  /// on the URDF's root link; links attached by fixed joints are merged into
  /// their parent body and remain available as frames). Every non-root joint
  /// must be a 1-DoF revolute/prismatic joint (no "continuous": its nq = 2
  /// would break the q[7+i] ↔ v[6+i] indexing).
  /// Throws std::invalid_argument naming the offending field and value
  /// (unparsable URDF, unsupported joint type, unknown / duplicated / negative /
  /// non-finite joint in `armature`, missing contact frame).
  static RobotModel fromUrdf(const std::string& urdf_xml, const RobotModelOptions& options);

  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  ~RobotModel();

  int nq() const;
  int nv() const;
  int numJoints() const { return nv() - 6; }   ///< actuated (non-root) DOFs
  double mass() const { return mass_; }        ///< total mass [kg]
  double gravity() const { return 9.81; }      ///< |g| [m/s²], along −z world

  /// Names of the non-root joints in configuration order (index i ↔ q[7+i], v[6+i]).
  const std::vector<std::string>& jointNames() const { return joint_names_; }
  /// Index into q_joints / v_joints of a joint, or throws std::invalid_argument.
  int jointIndex(const std::string& name) const;
  const std::vector<std::string>& contactFrames() const { return contact_frames_; }
  /// Pinocchio frame ids of the contact frames (same order as contactFrames()).
  const std::vector<std::size_t>& contactFrameIds() const { return contact_frame_ids_; }
  /// Pinocchio frame id of any frame (body or link) by name; throws if absent.
  std::size_t frameId(const std::string& name) const;

  /// Neutral configuration: base at the origin, identity orientation, joints 0.
  VecX neutralConfiguration() const;

  // --- per-joint data from the URDF / options (size numJoints(), joint order) ---
  /// URDF <limit lower/upper> [rad] (mandatory in the URDF for revolute joints).
  const VecX& jointLowerLimits() const { return q_lower_; }
  const VecX& jointUpperLimits() const { return q_upper_; }
  /// URDF <limit velocity> [rad/s] (0 when the URDF gives none).
  const VecX& jointVelocityLimits() const { return v_limit_; }
  /// URDF <limit effort> [N·m] (0 when the URDF gives none).
  const VecX& jointEffortLimits() const { return effort_limit_; }
  /// Armature per joint [kg·m²] as set from RobotModelOptions (0 if not given).
  const VecX& jointArmature() const { return armature_; }

  /// Number of Pinocchio frames (ids 0 .. numFrames()-1).
  int numFrames() const;
  /// Name of the Pinocchio frame `frame_id`; throws std::out_of_range if absent.
  const std::string& frameName(std::size_t frame_id) const;

  const pinocchio::Model& pin() const { return *model_; }

 private:
  RobotModel();
  std::unique_ptr<pinocchio::Model> model_;
  double mass_{0.0};
  std::vector<std::string> joint_names_;
  std::vector<std::string> contact_frames_;
  std::vector<std::size_t> contact_frame_ids_;
  VecX q_lower_, q_upper_, v_limit_, effort_limit_, armature_;
};

}  // namespace poise
