// Pushes and the "did it fall?" test on MuJoCo ground truth, shared by every
// loop that steps a MujocoRobot (ClosedLoopSimulation, VirtualRobot) so that
// all of them judge a fall alike. Evaluation only: never fed to a controller.
#pragma once

#include "poise/common/types.hpp"

#include <vector>

namespace poise {
namespace sim {
class MujocoRobot;
}

struct Push {
  Vec3 force_world{Vec3::Zero()};  ///< [N]
  double start{0.0};               ///< [s]
  double duration{0.1};            ///< [s]
};

/// "Fell" criteria, evaluated every tick on ground truth.
struct FallCriteria {
  double min_base_height{0.55};    ///< pelvis origin below this [m] → fell
  double max_tilt{0.7};            ///< pelvis tilt from vertical above this [rad] → fell
  bool non_foot_contact{true};     ///< any non-sole geom touching the floor → fell
};

/// Sum of the pushes active at time t [s] (start ≤ t < start + duration),
/// world frame [N]. RT-safe.
Vec3 pushForceAt(const std::vector<Push>& pushes, double t) noexcept;

/// Why the robot counts as fallen now (a static string), or nullptr if it
/// stands: pelvis height, then tilt, then a non-foot floor contact. RT-safe.
const char* fallReason(const sim::MujocoRobot& robot, const FallCriteria& fall) noexcept;

}  // namespace poise
