#pragma once
// A GaitScheduler between the tick and the WBC (walking's reference, standing's recovery step): its input from the
// tick's measurements and estimates, and its output as the WBC's contact, force-ramp and swing-foot references.
// World frame, SI. RT-safe (no allocation, no exception).
#include <algorithm>
#include <cmath>

#include "poise/control/balance/reference_source.hpp"
#include "poise/planning/gait_scheduler.hpp"

namespace poise {

/// The heading of R about world z [rad].
inline double yawOf(const Mat3& R) { return std::atan2(R(1, 0), R(0, 0)); }
/// The rotation by yaw [rad] about world z.
inline Mat3 rotZ(double yaw) { return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix(); }

/// The gait's input: the measured F/T normal forces and the estimated sole poses.
inline GaitInput gaitInput(const ReferenceContext& ctx) {
  GaitInput in;
  in.dt = ctx.dt;
  in.normal_force = ctx.normal_force;
  for (int k = 0; k < 2; ++k) {
    in.p_foot_world[k] = ctx.p_sole_world[k];
    in.yaw_foot[k] = yawOf(ctx.R_sole_world[k]);
  }
  in.foot_pose_valid = true;
  return in;
}

/// Per foot: in_contact, normal_force_scale = normal_force_max / max_normal_force (the WBC's [N]) in [0, 1], and
/// the swing sample (or the held support pose) as p_foot, R_foot = Rz(yaw), v_foot, a_foot.
inline void gaitReferences(const GaitOutput& gait, double max_normal_force, WbcReferences& ref) {
  for (int k = 0; k < 2; ++k) {
    const FootGaitState& f = gait.feet[k];
    ref.in_contact[k] = f.in_contact;
    ref.normal_force_scale[k] = std::clamp(f.normal_force_max / max_normal_force, 0.0, 1.0);
    const SwingSample& s = f.reference;
    ref.p_foot[k] = s.p_foot_world;
    ref.R_foot[k] = rotZ(s.yaw_foot);
    ref.v_foot[k].head<3>() = s.v_foot_world;
    ref.v_foot[k].tail<3>() = Vec3(0.0, 0.0, s.yaw_rate_foot);
    ref.a_foot[k].head<3>() = s.a_foot_world;
    ref.a_foot[k].tail<3>() = Vec3(0.0, 0.0, s.yaw_acceleration_foot);
  }
}

}  // namespace poise
