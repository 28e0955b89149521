// SwingTrajectory — the swing foot's reference from lift-off to touchdown, the
// 1 kHz piece between MPC updates.
//
// Conventions. World frame (z up). p_foot_world is the sole frame's origin
// (the point the WBC's swing task and contact use), yaw_foot its heading about
// world z (the swing foot is kept flat: R_world_foot = Rz(yaw_foot), angular
// velocity (0, 0, yaw_rate), angular acceleration (0, 0, yaw_acceleration)).
// t is the time since lift-off [s]; T the swing duration [s]. SI units.
//
// Shape (every axis a quintic Hermite segment: position, velocity and
// acceleration matched at both ends, so the reference is C² inside the swing):
//   x, y, yaw:  one quintic over [0, T_h], T_h = horizontal_finish_phase · T,
//               from the lift-off pose at rest to the target at rest (zero
//               velocity and acceleration at both ends: the touchdown velocity
//               tangent to the ground is zero), then held. The yaw goes the
//               short way round (target unwrapped to within ±π of the start);
//               the output yaw is continuous, not wrapped. T_h < T puts the
//               foot over its target before it can meet the ground: the
//               descent reaches the ground plane before T (the target sits
//               below it, and it lands moving), and a foot that lands while
//               the quintic still moves stops short of its target (which the
//               MPC repays with a faster gait).
//   z:          two quintics joined at the apex t_a = apex_phase · T, where
//               z = z_apex = max(z_start, z_target) + apex_height with zero
//               velocity and acceleration: lift-off at rest → apex → target with
//               vertical velocity −touchdown_descent_speed (0 by default) and
//               zero acceleration.
//   t > T (late touchdown): x, y, yaw hold the target; z keeps descending
//               below the target with a bounded-acceleration speed profile
//               (speed from touchdown_descent_speed to late_descent_speed at
//               ±late_descent_acceleration, cruise, then decelerate to rest
//               exactly max_late_descent below the target, and hold there).
//               C¹ at T (the acceleration steps by at most
//               late_descent_acceleration).
//
// Re-targeting (the MPC moves the footstep every 10–20 ms): retarget(t, …)
// re-fits each axis from the reference's current (p, v, a) at t to the new
// target at T_h (x, y, yaw) and T (z), so the reference stays C² through the
// change (same T: the step timing is the scheduler's). z is re-fitted only if the target height
// changed: before the apex, lift segment to the new apex then descent; after
// it (or within min_retarget_time of it), the descent from the current state.
// A retarget closer than min_retarget_time to T_h (or after it) is refused: the
// quintic's acceleration grows as Δp / (T − t)², and a footstep that moves in
// the last few ms cannot be followed anyway.
// Acceleration bound: a rest-to-rest quintic over h peaks at 5.77 Δ/h²
// (|Δ| the distance); the defaults (apex 0.06 m at T/2 = 0.15 s) give 15 m/s²
// vertically.
//
// Model/Data: SwingTrajectoryConfig is validated once (constructor; throws
// std::invalid_argument naming the field, its value and the valid range).
// start(), retarget() and sample() are RT-safe: no allocation, no exception;
// invalid inputs are refused with a false return and the previous trajectory
// kept.
#pragma once

#include "poise/common/fields.hpp"

#include "poise/common/types.hpp"

#include <array>

namespace poise {

/// One scalar quintic on [t0, t0 + h] matching (p, v, a) at both ends (the
/// unique quintic Hermite interpolant). Evaluation clamps t into the interval.
struct QuinticSegment {
  double t0{0.0};                   ///< start time [s]
  double duration{0.0};             ///< h [s] (> 0 once fitted)
  std::array<double, 6> c{};        ///< coefficients in τ = t − t0, c[0] + c[1] τ + … + c[5] τ⁵

  /// Fits the segment; h > 0 (not checked: callers guarantee it). RT-safe.
  void fit(double t_start, double h, double p0, double v0, double a0, double p1, double v1, double a1);
  /// Position, velocity, acceleration at t (τ clamped to [0, h]). RT-safe.
  void eval(double t, double& p, double& v, double& a) const;
};

/// The swing reference at one instant (world frame, see the header comment).
struct SwingSample {
  Vec3 p_foot_world{Vec3::Zero()};  ///< sole-frame origin [m]
  Vec3 v_foot_world{Vec3::Zero()};  ///< [m/s]
  Vec3 a_foot_world{Vec3::Zero()};  ///< [m/s²]
  double yaw_foot{0.0};             ///< heading about world z [rad], unwrapped
  double yaw_rate_foot{0.0};        ///< [rad/s]
  double yaw_acceleration_foot{0.0};  ///< [rad/s²]
};

struct SwingTrajectoryConfig {
  double apex_height{0.06};             ///< apex above max(z_start, z_target) [m], (0, 0.5]
  double apex_phase{0.5};               ///< t_a / T, [0.2, 0.8]
  /// T_h / T: when x, y and yaw reach the target, [0.5, 1] (and T_h − t_a ≥ 0:
  /// not before the apex).
  double horizontal_finish_phase{1.0};
  /// Vertical speed at T, downward [m/s], [0, 1]: > 0 meets the ground moving
  /// (an early touchdown is then detected sooner; a late one keeps moving).
  double touchdown_descent_speed{0.0};
  double late_descent_speed{0.1};       ///< cruise speed of the descent after T [m/s], (0, 1]
  double late_descent_acceleration{3.0};  ///< its acceleration bound [m/s²], (0, 100]
  /// How far below the target the late descent goes before holding [m],
  /// [touchdown_descent_speed² / (2 late_descent_acceleration), 0.2] (and > 0).
  double max_late_descent{0.04};
  double min_retarget_time{0.05};       ///< retargets within this of T are refused [s], [0.001, 1]

  template <class V>
  static void fields(V& v) {
    using C = SwingTrajectoryConfig;
    using field::in;
    v("apex_height", &C::apex_height, in(1e-6, 0.5, "in (0, 0.5] m"), "m", "apex above max(z_start, z_target)");
    v("apex_phase", &C::apex_phase, in(0.2, 0.8), "", "apex time / swing duration");
    v("horizontal_finish_phase", &C::horizontal_finish_phase, field::any(), "",
      "time x, y, yaw reach the target / swing duration, in [max(0.5, apex_phase), 1]");
    v("touchdown_descent_speed", &C::touchdown_descent_speed, in(0.0, 1.0, "in [0, 1] m/s"), "m/s",
      "downward vertical speed at the planned touchdown (0: at rest)");
    v("late_descent_speed", &C::late_descent_speed, in(1e-6, 1.0, "in (0, 1] m/s"), "m/s",
      "cruise speed of the descent after the planned touchdown");
    v("late_descent_acceleration", &C::late_descent_acceleration, in(1e-6, 100.0, "in (0, 100] m/s²"), "m/s²",
      "the late descent's acceleration bound");
    v("max_late_descent", &C::max_late_descent, field::any(), "m",
      "how far below the target the late descent goes, in [touchdown_descent_speed² / (2 late_descent_acceleration), 0.2], > 0");
    v("min_retarget_time", &C::min_retarget_time, in(0.001, 1.0, "in [0.001, 1] s"), "s",
      "retargets closer than this to touchdown are refused");
  }

  /// Throws std::invalid_argument "<prefix>.<field> = <value>: expected <range>". Not RT-safe.
  void validate(const char* prefix = "SwingTrajectoryConfig") const;
};

class SwingTrajectory {
 public:
  /// Validates the config (throws std::invalid_argument). Starts inactive
  /// (sample() returns a foot at rest at the origin until start()).
  explicit SwingTrajectory(const SwingTrajectoryConfig& config = SwingTrajectoryConfig{});

  /// Plans a swing of duration T [s] ∈ [2 min_retarget_time, 10] from the
  /// lift-off pose (at rest) to the target pose [m, rad], world frame. Returns
  /// false (and keeps the previous trajectory) on a non-finite input or T out
  /// of range. RT-safe.
  bool start(const Vec3& p_start_world, double yaw_start, const Vec3& p_target_world, double yaw_target,
             double duration);

  /// Moves the target at time t [s] since lift-off, keeping the reference C²
  /// at t (re-fits from the current p, v, a). Returns false (trajectory
  /// unchanged) if inactive, non-finite, t < 0 or T_h − t < min_retarget_time.
  /// The yaw target is unwrapped to within ±π of the current yaw. RT-safe.
  bool retarget(double t, const Vec3& p_target_world, double yaw_target);

  /// A new swing duration T' [s] at time t [s] since lift-off, the target kept: the apex and T_h move to their
  /// phases of T', each axis re-fitted from the reference's (p, v, a) at t (C² at t; the lift to the apex only if
  /// it is still min_retarget_time ahead, else the descent from where the foot is). Returns false (trajectory
  /// unchanged) if inactive, non-finite, t < 0, T' > 10 s or T'_h − t < min_retarget_time. RT-safe.
  bool retime(double t, double duration);

  /// The reference at t [s] since lift-off (t < 0 is taken as 0; t > T is the
  /// late descent). After a retarget at t_r, times before t_r return the
  /// state at t_r (the history is not kept). RT-safe.
  void sample(double t, SwingSample& out) const;

  /// The late descent's offset below the target at τ = t − T ≥ 0: dz [m]
  /// (≤ 0), its velocity [m/s] and acceleration [m/s²]. RT-safe.
  void lateDescent(double tau, double& dz, double& vz, double& az) const;

  bool active() const { return active_; }
  double duration() const { return duration_; }        ///< T [s]
  double horizontalDuration() const { return t_horizontal_; }  ///< T_h [s]
  double apexTime() const { return t_apex_; }          ///< t_a [s]
  double apexHeight() const { return z_apex_; }        ///< z_apex, world [m]
  const Vec3& targetWorld() const { return p_target_world_; }
  double targetYaw() const { return yaw_target_; }     ///< unwrapped [rad]
  const SwingTrajectoryConfig& config() const { return config_; }

 private:
  void fitVertical(double t, double z, double vz, double az);

  SwingTrajectoryConfig config_;
  // Late-descent speed profile (from the config): speed u0 → u_peak in t1,
  // cruise t2, → 0 in t3; a1 the signed acceleration of the first part.
  double late_u0_{0.0}, late_peak_{0.0}, late_a1_{0.0}, late_t1_{0.0}, late_t2_{0.0}, late_t3_{0.0};
  bool active_{false};
  double duration_{0.0}, t_horizontal_{0.0}, t_apex_{0.0}, z_apex_{0.0}, z_start_{0.0};
  Vec3 p_target_world_{Vec3::Zero()};
  double yaw_target_{0.0};
  QuinticSegment x_, y_, yaw_, z_lift_, z_descent_;
  bool z_has_lift_{false};  // false once a retarget re-fitted z after (or near) the apex
};

}  // namespace poise
