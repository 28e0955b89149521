#pragma once
// RecoveryStep — standing, a step when a push exceeds what the feet can hold: the swing foot's target and
// touchdown time from ground-phase support-base planning (support_base_planner.hpp, "Global Motion Control and
// Support Base Planning" §IV-A), the phases, ramps, swing and touchdown detection from a GaitScheduler of its own.
//
// Trigger: the previous tick's capture point at least trigger_margin outside the support polygon and still
// leaving it (the margin falling), and (with
// require_fall_prediction) the energy indicator's verdict of a fall (Foot Tilting §II-A: the kinetic energy about
// the support's edge exceeds the potential barrier), so that what the ankles and the hip strategy still hold is
// held without a step. A step whose planned touchdown would leave the predicted capture point outside the support
// it reaches (the stance sole and the target's) swings in the shortest time instead, and is not taken if that does
// not catch it either (RecoveryStepState::refused counts those ticks): unloading a foot then only takes the CoP
// off it. The swing foot is the one on the side the capture point leaves
// toward, across the feet's heading (a sideways push steps outward, never across); a capture point leaving over
// the front or back within a sole's half width of the midline swings the less loaded foot.
//
// Phases (GaitScheduler: kStarting → kSingleSupport → kDoubleSupport → kStopping → kStanding):
//   unload     the swing foot's normal-force bound ramps to zero over gait.unload_ramp_duration (the start's
//              weight shift is that ramp: gait.start_shift_duration = gait.unload_ramp_duration is the fastest);
//   swing      the target re-planned every tick until the swing freezes it (swing.min_retarget_time before the
//              touchdown); the touchdown time is planned once, at the trigger (the scheduler latches T_ss);
//   landing    the landed foot loads over gait.load_ramp_duration; then both feet stand where they are.
// The CoM reference: during the unload and the swing, the estimated CoM with the LIPM's acceleration
// ω² (c − p_cop), p_cop the point of the stance sole (less the WBC's CoP margin, the planner's danger_margin)
// nearest the capture point, where the CoP resists the fall most: the CoM task follows the fall the step
// catches instead of pulling the ZMP against it, and the planner predicts the touchdown's state about the same
// point. The CoM height comes down to com_lowering below the standing one over the step (a quintic to the
// touchdown): a leg that stands
// nearly straight reaches no farther than it stands. From the touchdown on, the standing CoM over the new feet's ZMP points' midpoint,
// at rest, for the CoM law to bring the CoM there. The posture task weighs posture_weight_scale during the step and
// after it (the standing posture's joint angles hold feet side by side, not where the step put them).
// The step hands back to standing once both feet stand and the CoM is slower than settle_speed; the feet's and
// the CoM's references stay where the step left them (the new standing references), and a further push can
// trigger another step.
//
// World frame, z up, SI. Constructed once (throws std::invalid_argument naming the field); activate() at the
// controller's activation; update() RT-safe (no allocation, no exception).
#include <optional>

#include "poise/common/fields.hpp"
#include "poise/control/balance/reference_source.hpp"
#include "poise/control/gmc/support_base_planner.hpp"
#include "poise/planning/gait_scheduler.hpp"

namespace poise {

struct RecoveryStepConfig {
  bool enabled{false};
  /// The capture point at least this far outside the support polygon starts a step [m], [0, 1].
  double trigger_margin{0.0};
  /// ... and only when the energy indicator predicts a fall (E > 0 over its pivot edge): a capture point a little
  /// outside is still held by the ankles and the hip strategy.
  bool require_fall_prediction{true};
  /// The step's gait: ramps, swing shape, touchdown detection; its single_support_duration is replaced by the
  /// planner's touchdown time.
  GaitSchedulerConfig gait;
  gmc::SupportBasePlannerConfig planner;  ///< where and when the swing foot lands
  /// The virtual ZMP's PD law. Its default translation damping ratio 0.5 (at ω_tH = ω₀) makes the virtual ZMP
  /// the capture point c + v/ω₀: the new support base is centred on the capture point. (GMC's regulation, gmc.pd,
  /// damps critically; its virtual ZMP c + 2v/ω₀ asks for steps twice as long.)
  gmc::GmcPdConfig pd = gmc::capturePointPd();
  /// The swing target this far below the stance sole's plane [m], [0, 0.05]: the foot lands firmly.
  double swing_target_depth{0.0};
  /// The step hands the references back to standing (the hip strategy, the foot tilt, a next step) once the landed
  /// feet stand and the CoM's horizontal speed is below this [m/s], (0, 10].
  double settle_speed{0.1};
  /// The CoM lowered by this over the step [m], [0, 0.3] (kept after it: the feet stand apart).
  double com_lowering{0.0};
  /// Factor on the WBC's w_posture during the step and after it, (0, 1]: the standing posture would hold the swing
  /// leg, and pitch the pelvis to bring apart feet's hips back to its angles.
  double posture_weight_scale{0.01};

  template <class V>
  static void fields(V& v) {
    using C = RecoveryStepConfig;
    v("enabled", &C::enabled, field::any(), "", "standing: a recovery step when the capture point leaves the support polygon");
    v("trigger_margin", &C::trigger_margin, field::in(0.0, 1.0, "in [0, 1] m"), "m",
      "the capture point at least this far outside the support polygon starts a step");
    v("require_fall_prediction", &C::require_fall_prediction, field::any(), "",
      "step only when the energy indicator also predicts a fall");
    v("gait", &C::gait, field::any(), "",
      "the step's ramps, swing and touchdown detection (GaitSchedulerConfig; T_ss from the planner)");
    v("planner", &C::planner, field::any(), "", "where and when the swing foot lands (SupportBasePlannerConfig)");
    v("pd", &C::pd, field::any(), "",
      "the virtual ZMP's PD law (GmcPdConfig; translation damping 0.5: the virtual ZMP is the capture point)");
    v("swing_target_depth", &C::swing_target_depth, field::in(0.0, 0.05, "in [0, 0.05] m"), "m",
      "the swing target sits this far below the stance sole's plane");
    v("settle_speed", &C::settle_speed, field::inOpenLow(0.0, 10.0, "in (0, 10] m/s"), "m/s",
      "the step hands back to standing once the landed feet stand and the CoM is slower than this");
    v("com_lowering", &C::com_lowering, field::in(0.0, 0.3, "in [0, 0.3] m"), "m",
      "the CoM lowered by this over the step (kept after it)");
    v("posture_weight_scale", &C::posture_weight_scale, field::inOpenLow(0.0, 1.0, "in (0, 1]"), "",
      "factor on the WBC's w_posture during the step and after it");
  }
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// What the step did this tick (telemetry).
struct RecoveryStepState {
  bool active{false};                   ///< a step is in progress
  GaitPhase phase{GaitPhase::kStanding};
  FootSide swing_side{FootSide::kLeft};
  double touchdown_time{0.0};           ///< the planned swing [s]
  gmc::SupportBasePlan plan;            ///< this tick's target
  int steps{0};                         ///< steps taken since activate()
  int refused{0};                       ///< ticks since activate() a step was wanted but could not catch the fall
};

class RecoveryStep {
 public:
  /// body: M, g; ft_sensor_height: the F/T origin above the sole [m] (the measured ZMP). The soles' rectangle is
  /// the tick's (ReferenceContext::sole). Throws std::invalid_argument on a bad configuration. Not RT-safe.
  RecoveryStep(const RecoveryStepConfig& config, const gmc::GlobalBody& body, double ft_sensor_height);

  /// At the controller's activation, from the standing references (the CoM height above the soles). Not RT-safe.
  void activate(const ReferenceContext& ctx, const WbcReferences& ref);
  /// One tick: may start a step; while stepping, writes the contacts, ramps, swing foot and CoM references.
  /// RT-safe.
  void update(const ReferenceContext& ctx, WbcReferences& ref) noexcept;

  bool enabled() const { return config_.enabled; }
  bool active() const { return state_.active; }
  const RecoveryStepState& state() const { return state_; }
  const RecoveryStepConfig& config() const { return config_; }

 private:
  bool trigger(const ReferenceContext& ctx, const WbcReferences& ref) noexcept;
  void replan(const ReferenceContext& ctx, const Vec2& cop) noexcept;
  // the plan for a touchdown in time_to_touchdown [s], the CoP held at cop [m] on the stance sole
  gmc::SupportBasePlan planFor(const ReferenceContext& ctx, const Vec2& cop, double time_to_touchdown) const noexcept;
  // the predicted capture point at a touchdown after a swing of t_ss lies in the support the step reaches
  bool catches(const ReferenceContext& ctx, int stance, const Vec2& cop, double t_ss) const noexcept;
  Vec2 stanceCop(const ReferenceContext& ctx, int stance) const noexcept;

  RecoveryStepConfig config_;
  gmc::GlobalBody body_;
  double ft_sensor_height_{0.0};
  std::optional<gmc::SupportBasePlanner> planner_;  // at activate(): needs the CoM height
  GaitScheduler scheduler_;
  GaitOutput gait_;
  RecoveryStepState state_;
  double omega_{0.0};
  Vec3 p_com_stand_{Vec3::Zero()};  // the standing CoM reference when the step started
  double z_stand_{0.0};             // the CoM height reference at activate() [m]
  QuinticSegment lowering_{};       // the CoM height over the step [m], from its start to z_stand_ − com_lowering
  double t_step_{0.0};              // since the trigger [s]
  double yaw_step_{0.0};            // the feet's mean heading at the trigger [rad]: the step's reach frame
  MeasuredZmpRate zmp_;  // the measured ZMP and its filtered rate
  double last_margin_{0.0};  // the capture point's margin a tick before [m]
  bool landed_{false};
};

}  // namespace poise
