// ZMP / CoP from contact wrenches (Parallel Ankle Kinematics and Momentum Coordination §3.2). RT-safe: no allocation.
#include "poise/dynamics/zmp.hpp"

namespace poise {

bool zmpFromWrenches(const ContactWrench* wrenches, int n, double z0, Vec3& p_zmp_world) {
  Vec3 f = Vec3::Zero();
  Vec3 tau_o = Vec3::Zero();  // net moment about the world origin
  for (int k = 0; k < n; ++k) {
    const ContactWrench& w = wrenches[k];
    f += w.force_world;
    tau_o += w.p_world.cross(w.force_world) + w.torque_world;
  }
  if (!(f.z() >= kZmpMinNormalForce)) return false;  // also rejects NaN
  p_zmp_world.x() = (z0 * f.x() - tau_o.y()) / f.z();
  p_zmp_world.y() = (z0 * f.y() + tau_o.x()) / f.z();
  p_zmp_world.z() = z0;
  return true;
}

bool copFromSensorWrench(const Vec3& p_sensor_sole, const Vec3& force_sole, const Vec3& torque_sole,
                         Vec2& cop_sole) {
  if (!(force_sole.z() >= kZmpMinNormalForce)) return false;
  // Moment about the sole origin, then the point of the plane z = 0 where the
  // horizontal moment vanishes.
  const Vec3 tau_0 = torque_sole + p_sensor_sole.cross(force_sole);
  cop_sole.x() = -tau_0.y() / force_sole.z();
  cop_sole.y() = tau_0.x() / force_sole.z();
  return true;
}

}  // namespace poise
