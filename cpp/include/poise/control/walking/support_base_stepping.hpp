#pragma once
// SupportBaseStepping — support-base planning while walking ("Global Motion Control and Support Base Planning",
// §IV-A, support_base_planner.hpp) composed with the LIPM MPC's footsteps: the MPC plans the walk; a swing whose
// MPC footstep cannot catch the robot lands where the planner puts it instead.
//
// Every single-support tick the planner predicts the capture point c + v/ω at the ZMP's switch (the touchdown plus
// half the double support: the LIPM's ZMP stays on the stance foot until then) from the estimated CoM, the CoP
// held at the stance sole's point nearest the capture point (less danger_margin). While that capture point lies
// at least capture_margin inside the support base the MPC's footstep gives (the hull of the stance sole and the
// swing sole at the MPC's target), the MPC's footstep stands. Once it does not (a push the MPC's reach, its
// blended state or its CoP at the sole's centre does not answer), the swing is re-planned every tick until the
// touchdown: its ZMP point at z_v − b (SupportBaseInput::dcm_offset: where the MPC's own anchoring puts the next
// foot relative to the DCM, b taken from the MPC's plan), within the planner's reach (max_step_length along the
// stance foot's heading, [min_step_width, max_step_width] across it on the swing foot's side) rather than the
// MPC's. The heading stays the MPC's footstep's. When (adapt_touchdown): a swing whose target is out of reach on
// schedule lands once the measured ZMP, at its filtered rate, is to enter the stance sole's dangerous zone (the
// planner's rule), never later than the gait planned and never sooner than planner.min_swing_duration after the
// lift-off; the prediction and the target then use that touchdown. One within reach keeps the schedule: a sooner
// touchdown also cuts the lateral sway short, and the next step lands off the gait's orbit. The caller then also holds the CoM reference at the estimate with
// the LIPM acceleration about that CoP, so that the CoM task follows the push the step catches instead of pulling
// the ZMP against it, and the MPC plans from the estimated state (its request's reference is the estimate): after
// the touchdown its footsteps start from where the robot stands.
//
// World frame, z up, SI. Constructed once (throws std::invalid_argument naming the field); activate() at the walk's
// activation (not RT-safe); update() RT-safe (no allocation, no exception, never NaN).
#include <optional>

#include "poise/common/fields.hpp"
#include "poise/control/balance/reference_source.hpp"
#include "poise/control/gmc/support_base_planner.hpp"
#include "poise/planning/gait_scheduler.hpp"

namespace poise {

struct SupportBaseSteppingConfig {
  bool enabled{false};
  /// The MPC's footstep stands while the predicted capture point lies at least this far inside the support base it
  /// gives [m], [-0.5, 0.5] (< 0: tolerated that far outside).
  double capture_margin{0.0};
  /// Where the re-planned swing lands (reach, dangerous zone) and its shortest swing (min_swing_duration; its
  /// max_swing_duration is unused: a swing is never made longer). Its zmp_offset_sole is replaced by the walk's
  /// (WalkingReferenceConfig::zmp_offset_sole).
  gmc::SupportBasePlannerConfig planner;
  /// A re-planned swing out of reach on schedule lands when the measured ZMP reaches the stance sole's dangerous
  /// zone (else: on schedule).
  bool adapt_touchdown{true};
  /// The virtual ZMP's PD law (GmcPdConfig). Translation damping 0.5 (at ω_tH = ω₀) makes the virtual ZMP the
  /// capture point, the DCM the MPC anchors its footsteps on.
  gmc::GmcPdConfig pd = gmc::capturePointPd();

  template <class V>
  static void fields(V& v) {
    using C = SupportBaseSteppingConfig;
    v("enabled", &C::enabled, field::any(), "", "walking: re-plan a swing whose MPC footstep cannot catch the robot");
    v("capture_margin", &C::capture_margin, field::in(-0.5, 0.5, "in [-0.5, 0.5] m"), "m",
      "the MPC's footstep stands while the predicted capture point is at least this far inside its support base");
    v("planner", &C::planner, field::any(), "",
      "where the re-planned swing lands and its shortest swing (SupportBasePlannerConfig)");
    v("adapt_touchdown", &C::adapt_touchdown, field::any(), "",
      "a re-planned swing lands when the measured ZMP reaches the stance sole's dangerous zone");
    v("pd", &C::pd, field::any(), "",
      "the virtual ZMP's PD law (GmcPdConfig; translation damping 0.5: the virtual ZMP is the capture point)");
  }
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// What support-base planning did this tick (telemetry).
struct SupportBaseSteppingState {
  bool active{false};          ///< this swing lands where the planner puts it
  int steps{0};                ///< swings re-planned since activate()
  /// Signed distance of the predicted capture point to the MPC's support base [m] (> 0 inside; 0 off single support)
  double capture_distance{0.0};
  double swing_duration{0.0};  ///< the re-planned swing's duration [s] (0 while the MPC's footstep stands)
  Vec2 cop{Vec2::Zero()};      ///< the stance sole's point the prediction (and the CoM reference) pivots on [m]
  gmc::SupportBasePlan plan;   ///< this tick's plan
};

/// One single-support tick's inputs (world frame).
struct SupportBaseSteppingInput {
  FootSide stance_side{FootSide::kRight};
  double time_in_phase{0.0};           ///< since the lift-off [s]
  double swing_duration{0.0};          ///< the swing's planned duration T_ss [s]
  double switch_delay{0.0};            ///< from the touchdown to the LIPM's ZMP switch (half the double support) [s]
  Vec3 mpc_target_sole{Vec3::Zero()};  ///< the swing sole's target from the MPC's footstep [m]
  double target_yaw{0.0};              ///< its heading [rad]
  Vec2 dcm_offset{Vec2::Zero()};       ///< b of the MPC's plan: its DCM at the switch minus its nominal footstep [m]
};

struct SupportBaseSteppingOutput {
  Vec3 target_sole{Vec3::Zero()};  ///< the swing sole's target [m] (z: the stance sole's)
  double swing_duration{0.0};      ///< the swing's duration since its lift-off [s]
};

class SupportBaseStepping {
 public:
  /// zmp_offset_sole: the walk's ZMP point in the sole frame [m]; ft_sensor_height [m] and min_force [N]: the
  /// measured ZMP's (measuredZmp). Throws std::invalid_argument. Not RT-safe.
  SupportBaseStepping(const SupportBaseSteppingConfig& config, const Vec2& zmp_offset_sole, double ft_sensor_height,
                      double min_force);

  /// mass [kg], gravity [m/s²], cm_height: the LIPM's CoM height [m] (the MPC's). Not RT-safe.
  void activate(double mass, double gravity, double cm_height);

  /// One single-support tick: false while the MPC's footstep stands; true while this swing is re-planned, with its
  /// sole target (x, y; z the stance sole's) [m] and its duration [s] (≤ in.swing_duration) in `out`. RT-safe.
  bool update(const ReferenceContext& ctx, const SupportBaseSteppingInput& in, SupportBaseSteppingOutput& out) noexcept;
  /// Every tick (single support or not): the measured ZMP and its rate. RT-safe.
  void measure(const ReferenceContext& ctx) noexcept;
  /// Off single support: the swing (re-planned or not) is over. RT-safe.
  void endSwing() noexcept;

  bool enabled() const { return config_.enabled && planner_.has_value(); }
  bool active() const { return state_.active; }
  const SupportBaseSteppingState& state() const { return state_; }
  const SupportBaseSteppingConfig& config() const { return config_; }

 private:
  gmc::SupportBasePlan planFor(const ReferenceContext& ctx, const SupportBaseSteppingInput& in,
                               double time_to_switch) const noexcept;

  SupportBaseSteppingConfig config_;
  double ft_sensor_height_{0.0}, min_force_{0.0};
  std::optional<gmc::SupportBasePlanner> planner_;
  SupportBaseSteppingState state_;
  MeasuredZmpRate zmp_;
};

}  // namespace poise
