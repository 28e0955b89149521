// ZMP / CoP from contact wrenches (Parallel Ankle Kinematics and Momentum Coordination §3.2).
//   Each foot wrench w_k = [f_k; τ_k] acts at point p_k (world coordinates).
//   The net wrench about the world origin is f = Σ f_k, τ_O = Σ (p_k × f_k + τ_k).
//   The ZMP on the ground plane z = z0 is the point where the horizontal
//   moment vanishes:  p_x = (z0 f_x − τ_O,y)/f_z,  p_y = (z0 f_y + τ_O,x)/f_z.
//   Moment of the ground reaction about the CoM through the ZMP:
//   τ_c = (p_zmp − p_com) × f_v   (f_v the resultant ground force).
// All functions are RT-safe (no allocation, no exception).
#pragma once

#include "poise/common/types.hpp"

#include <Eigen/Geometry>  // cross()

namespace poise {

struct ContactWrench {
  Vec3 p_world{Vec3::Zero()};   ///< application point [m]
  Vec3 force_world{Vec3::Zero()};   ///< [N]
  Vec3 torque_world{Vec3::Zero()};  ///< about p_world [N·m]
};

/// Below this total normal force [N] the ZMP is undefined (robot in the air).
constexpr double kZmpMinNormalForce = 1.0;

/// ZMP on the plane z = z0 from n wrenches. Returns false (and leaves p_zmp
/// untouched) when Σ f_z < kZmpMinNormalForce.
bool zmpFromWrenches(const ContactWrench* wrenches, int n, double z0, Vec3& p_zmp_world);

/// CoP of one foot in its own sole frame from a wrench measured at the F/T
/// sensor: sensor origin at p_sensor_sole (sole frame, z up, sole plane z = 0),
/// force/torque expressed in the sole frame. False if f_z < kZmpMinNormalForce.
bool copFromSensorWrench(const Vec3& p_sensor_sole, const Vec3& force_sole,
                         const Vec3& torque_sole, Vec2& cop_sole);

/// τ_c = (p_zmp − p_com) × f_v.
inline Vec3 momentAboutCom(const Vec3& p_zmp_world, const Vec3& p_com_world, const Vec3& f_v_world) {
  return (p_zmp_world - p_com_world).cross(f_v_world);
}

}  // namespace poise
