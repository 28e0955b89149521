// PushRecoveryMode — standing push recovery beyond the ankles: while the
// capture point is at (or beyond) the support polygon's edge, the WBC lets the
// upper body go (hip strategy), and it takes its standing stiffness back after.
//
// Standing, the torso task (w_torso, following the attitude law) and the
// posture task hold the upper body, and the angular-momentum task asks for the
// momentum coordination's l̇_ref. Once a push has sent the capture point ξ to
// within trigger_margin of the support polygon's edge (the ankles' CoP alone
// can no longer bring it back), the mode engages and blends in, over
// engage_time, factors on those three weights (WbcReferences::
// torso_weight_scale, posture_weight_scale, angular_momentum_weight_scale), and
// on the CoM task's weight and gains (com_weight_scale, com_kp_scale,
// com_kd_scale): the CoM task then takes what it needs from the upper body's
// rotation, whose rate of angular momentum moves the CMP beyond the CoP. The mode stays on
// while the margin is below trigger_margin and for hold_time after, then
// blends back out over release_time. A robot's values: its BalanceControllerConfig
// (Python: poise.robots.<robot>().balance_controller_config()).
//
// A sagittal push (the CoM's velocity when the mode engages within 45° of the
// stance's heading) keeps one axis of the angular-momentum task: the roll axis
// (the push's horizontal direction, latched), weighted
// held_roll_momentum_weight_scale × and with the target l̇_ref −
// held_roll_momentum_damping · L (WbcReferences::angular_momentum_held_axis).
// Why: with the whole task off, the QP may shift a forward push's load from
// foot to foot (the summed pitch moment at the toes is the same either way) and
// nothing holds the roll momentum that makes: the robot rocks onto one foot and
// the torso rolls. A sideways push is left alone: there one foot unloads anyway,
// and held pitch or yaw momentum takes from the hip strategy the recovery needs.
//
// level ∈ [0, 1] (0: off, the standing weights; 1: the recovery factors),
// linear in time while blending; the factors are 1 + level (k − 1), the
// damping level · k.
//
// Model/Data: the config is validated once (the controller's constructor);
// update() and apply() are RT-safe (no allocation, no exception).
#pragma once

#include "poise/control/wbc/whole_body_qp.hpp"

namespace poise {

struct PushRecoveryConfig {
  bool enabled{false};
  double trigger_margin{0.03};   ///< engage when the capture-point margin is below this [m], [-1, 1]
  double hold_time{1.0};         ///< stay on this long after the margin recovered [s], [0, 10]
  double engage_time{0.02};      ///< blend in over this [s], (0, 1]
  /// blend back out over this [s], (0, 10]: the upright torso's stiffness comes
  /// back slowly, or the attitude law's pull on a still-leaning torso pushes the
  /// CoM out again
  double release_time{1.0};
  double torso_weight_scale{0.01};             ///< factor on w_torso at level 1, [0, 1]
  double posture_weight_scale{0.1};            ///< factor on w_posture at level 1, [0, 1]
  double angular_momentum_weight_scale{0.0};   ///< factor on the angular-momentum task (but a sagittal push's held roll row) at level 1, [0, 1]
  /// factor on the angular-momentum task's roll row (sagittal pushes) at level
  /// 1, [0, 100]: = angular_momentum_weight_scale with no damping is the task
  /// scaled as one
  double held_roll_momentum_weight_scale{0.0};
  double held_roll_momentum_damping{0.0};      ///< its target l̇_ref − this · L_roll at level 1 [1/s], [0, 100]
  double com_weight_scale{1.0};                ///< factor on w_com at level 1, [0.1, 10]
  double com_kp_scale{1.0};                    ///< factor on the CoM law's kp (all axes) at level 1, [0.1, 4]
  double com_kd_scale{1.0};                    ///< factor on the CoM law's kd (all axes) at level 1, [0.1, 4]

  template <class V>
  static void fields(V& v) {
    using C = PushRecoveryConfig;
    using field::in;
    v("enabled", &C::enabled, field::any(), "", "standing: the hip strategy's weights at the support polygon's edge");
    v("trigger_margin", &C::trigger_margin, in(-1.0, 1.0), "m", "engage when the capture-point margin is below this");
    v("hold_time", &C::hold_time, in(0.0, 10.0), "s", "stay on this long after the margin recovered");
    v("engage_time", &C::engage_time, field::inOpenLow(0.0, 1.0), "s", "blend in over this");
    v("release_time", &C::release_time, field::inOpenLow(0.0, 10.0), "s", "blend back out over this");
    v("torso_weight_scale", &C::torso_weight_scale, in(0.0, 1.0), "", "factor on w_torso at level 1");
    v("posture_weight_scale", &C::posture_weight_scale, in(0.0, 1.0), "", "factor on w_posture at level 1");
    v("angular_momentum_weight_scale", &C::angular_momentum_weight_scale, in(0.0, 1.0), "",
      "factor on the angular-momentum task (but a sagittal push's held roll row) at level 1");
    v("held_roll_momentum_weight_scale", &C::held_roll_momentum_weight_scale, in(0.0, 100.0), "",
      "factor on the angular-momentum task's roll row (sagittal pushes) at level 1");
    v("held_roll_momentum_damping", &C::held_roll_momentum_damping, in(0.0, 100.0), "1/s",
      "the roll row's target l̇_ref − this · L_roll at level 1");
    v("com_weight_scale", &C::com_weight_scale, in(0.1, 10.0), "", "factor on w_com at level 1");
    v("com_kp_scale", &C::com_kp_scale, in(0.1, 4.0), "", "factor on the CoM law's kp (all axes) at level 1");
    v("com_kd_scale", &C::com_kd_scale, in(0.1, 4.0), "", "factor on the CoM law's kd (all axes) at level 1");
  }

  void validate() const;  ///< throws std::invalid_argument naming the field, value and range
};

class PushRecoveryMode {
 public:
  explicit PushRecoveryMode(const PushRecoveryConfig& config);

  /// Back to off. RT-safe.
  void reset();
  /// One tick: the capture point's margin to the support polygon [m] (> 0
  /// inside) and dt [s]. A non-finite margin counts as the edge reached (the
  /// recovery stays engaged); dt ≤ 0 or non-finite changes nothing. Returns
  /// the level. RT-safe.
  double update(double capture_point_margin, double dt);
  /// The same, with the CoM's horizontal velocity v_com_xy [m/s] and the
  /// stance's heading x_heading_xy (world, any length): engaging latches the
  /// roll axis v̂ if v is within 45° of the heading (either way) and |v| ≥ 1 mm/s,
  /// else none. RT-safe.
  double update(double capture_point_margin, const Vec2& v_com_xy, const Vec2& x_heading_xy, double dt);
  /// Writes the level's weight factors into ref (1 at level 0). RT-safe.
  void apply(WbcReferences& ref) const;

  double level() const { return level_; }
  bool engaged() const { return engaged_; }
  long engagements() const { return engagements_; }  ///< off → on transitions since construction
  /// The roll axis latched at the last engagement (world, unit; zero: none).
  const Vec3& heldAxis() const { return held_axis_; }
  const PushRecoveryConfig& config() const { return config_; }

 private:
  PushRecoveryConfig config_;
  double level_{0.0};
  double since_recovered_{0.0};  // time with the margin above trigger_margin while engaged [s]
  bool engaged_{false};
  Vec3 held_axis_{Vec3::Zero()};
  long engagements_{0};
};

}  // namespace poise
