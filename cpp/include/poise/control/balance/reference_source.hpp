// ReferenceSource — the hook through which a behaviour writes the
// BalanceController's WBC references each tick: standing (StandingReference,
// the controller's own, used when nothing else is attached) or walking.
//
// The controller calls activate() once at its own activate() (after it has
// captured the standing references) and update() every tick after the
// estimator and the dynamics, before momentum coordination and the WBC. While
// a source is attached the controller no longer touches the contact flags
// (in_contact, normal_force_scale), the CoM, feet or posture references: the
// source owns them. The torso attitude law stays the controller's; it runs
// in the source's heading frame (heading()).
#pragma once

#include "poise/common/types.hpp"
#include "poise/control/wbc/whole_body_qp.hpp"
#include "poise/dynamics/zmp.hpp"

#include <array>

namespace poise {

/// What a reference source sees of the tick (estimated state, world frame, SI).
struct ReferenceContext {
  double dt{0.001};                                   ///< tick [s]
  std::array<double, 2> normal_force{{0.0, 0.0}};     ///< measured F/T normal force, left/right [N]
  /// The measured F/T wrenches (sensor frame = sole axes, torque about the sensor origin) [N, N·m]
  std::array<Vec3, 2> ft_force_sole{{Vec3::Zero(), Vec3::Zero()}};
  std::array<Vec3, 2> ft_torque_sole{{Vec3::Zero(), Vec3::Zero()}};
  std::array<Vec3, 2> p_sole_world{{Vec3::Zero(), Vec3::Zero()}};  ///< estimated sole-frame origins [m]
  std::array<Mat3, 2> R_sole_world{{Mat3::Identity(), Mat3::Identity()}};
  std::array<Vec3, 2> omega_sole_world{{Vec3::Zero(), Vec3::Zero()}};  ///< estimated sole angular velocities, world [rad/s]
  Vec3 p_com_world{Vec3::Zero()};                     ///< estimated CoM [m]
  Vec3 v_com_world{Vec3::Zero()};                     ///< [m/s]
  /// The WBC's centroidal angular-momentum rate of the previous tick, about the
  /// CoM, world axes (A_G,ang v̇ + Ȧ_G,ang v) [N·m]; zero after a fallback tick
  Vec3 l_dot_com_world{Vec3::Zero()};
  double mass{0.0};                                   ///< robot mass [kg]
  WbcSole sole;                                       ///< the soles' rectangle (the WBC's) [m]
  std::array<bool, 2> contact_detected{{true, true}};  ///< the estimator's contact detection, left/right
  /// The previous tick's balance indicators (BalanceTelemetry): invalid before the first tick.
  struct Previous {
    bool valid{false};
    double capture_point_margin{0.0};  ///< signed distance of the capture point inside the support polygon [m]
    Vec2 v_com_xy{Vec2::Zero()};       ///< CoM velocity, world x/y [m/s]
    bool fall_predicted{false};        ///< the energy indicator's verdict (E > 0 over its pivot edge)
    Vec2 capture_point{Vec2::Zero()};  ///< world x/y [m]
  } previous;
};

/// The ZMP of the measured F/T wrenches at the estimated soles on the plane z = z_ground [m], world: feet
/// carrying more than min_force [N] only (a swing foot's sole plate reads a few N of inertia); the sensor origin
/// ft_sensor_height [m] above its sole along the sole's z. False (zmp untouched) when none carries load. RT-safe.
inline bool measuredZmp(const ReferenceContext& ctx, double ft_sensor_height, double min_force, double z_ground,
                        Vec3& zmp) noexcept {
  ContactWrench w[2];
  int n = 0;
  for (int k = 0; k < 2; ++k) {
    if (!(ctx.normal_force[k] > min_force)) continue;
    const Mat3& R = ctx.R_sole_world[k];
    w[n].p_world = ctx.p_sole_world[k] + R.col(2) * ft_sensor_height;
    w[n].force_world = R * ctx.ft_force_sole[k];
    w[n].torque_world = R * ctx.ft_torque_sole[k];
    ++n;
  }
  Vec3 z;
  if (n == 0 || !zmpFromWrenches(w, n, z_ground, z) || !z.allFinite()) return false;
  zmp = z;
  return true;
}

/// The measured ZMP (measuredZmp, on the mean sole height) and its rate through a first-order filter of
/// time_constant [s] (F/T noise), world xy [m, m/s]; held while no foot carries min_force [N]. RT-safe.
struct MeasuredZmpRate {
  Vec2 zmp{Vec2::Zero()};
  Vec2 velocity{Vec2::Zero()};
  bool valid{false};

  void reset() noexcept { *this = MeasuredZmpRate{}; }
  void update(const ReferenceContext& ctx, double ft_sensor_height, double min_force, double time_constant) noexcept {
    Vec3 z;
    const double z_ground = 0.5 * (ctx.p_sole_world[0].z() + ctx.p_sole_world[1].z());
    if (!measuredZmp(ctx, ft_sensor_height, min_force, z_ground, z)) return;
    const Vec2 p = z.head<2>();
    if (valid && ctx.dt > 0.0 && time_constant > 0.0) {
      const double a = ctx.dt / (ctx.dt + time_constant);
      velocity += a * ((p - zmp) / ctx.dt - velocity);
    }
    zmp = p;
    valid = true;
  }
};

class ReferenceSource {
 public:
  virtual ~ReferenceSource() = default;
  /// At the controller's activate(): `ref` holds the standing references just
  /// captured. Not RT-safe (called once, at start-up).
  virtual void activate(const ReferenceContext& ctx, WbcReferences& ref) = 0;
  /// Every tick: write this tick's references. RT-safe (no allocation, no exception).
  virtual void update(const ReferenceContext& ctx, WbcReferences& ref) noexcept = 0;
  /// The heading the torso attitude law should hold, relative to the one at
  /// activate(): yaw [rad] and its rate [rad/s] about world z (turning walks
  /// rotate the upper body with the feet). Default: no change. RT-safe.
  virtual void heading(double& yaw, double& yaw_rate) const noexcept {
    yaw = 0.0;
    yaw_rate = 0.0;
  }
};

}  // namespace poise
