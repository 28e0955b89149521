#include "poise/sim/fall_detection.hpp"

#include <algorithm>
#include <cmath>

#include "poise/sim/mujoco_robot.hpp"

namespace poise {

Vec3 pushForceAt(const std::vector<Push>& pushes, double t) noexcept {
  Vec3 f = Vec3::Zero();
  for (const Push& p : pushes)
    if (t >= p.start && t < p.start + p.duration) f += p.force_world;
  return f;
}

const char* fallReason(const sim::MujocoRobot& robot, const FallCriteria& fall) noexcept {
  const Vec3 z_axis = robot.baseRotation().col(2);
  const double tilt = std::acos(std::clamp(z_axis.z(), -1.0, 1.0));
  if (robot.basePosition().z() < fall.min_base_height) return "pelvis below min_base_height";
  if (tilt > fall.max_tilt) return "pelvis tilt above max_tilt";
  if (fall.non_foot_contact && robot.contacts().non_foot_floor_contact) return "non-foot body touched the floor";
  return nullptr;
}

}  // namespace poise
