#pragma once
// Ground-phase support-base planning ("Global Motion Control and Support Base Planning", §IV-A): where and when
// the swing foot lands.
//
// The virtual ZMP. §IV-A's simplification takes the net forcing of the GMC PD law (eq. 2) for the virtual
// potential's minimum and its ZMP (eq. 12) as the virtual ZMP. Here the law acts on the global state predicted
// for the touchdown, with the predicted CM itself and zero momentum as its targets (r_tar = r(T), p_tar = 0): the
// forcing is the law's momentum damping F = −d̃ p, the ZMP that would bring the CM to rest from there. The
// prediction is the LIPM's (√(g/h)) with the CoP held at a point of the stance sole until touchdown (the caller's
// stance_cop: the recovery step takes the sole's point nearest the capture point, where it resists the fall most).
// The spin is not predicted, so τ is left out of this virtual ZMP.
//
// Where. The virtual ZMP is to lie at the innermost point of the virtual support base, the hull of the stance sole
// and the swing sole at its target. For congruent soles with one heading that point (the hull's centroid) is the
// midpoint of their ZMP points, so the swing foot's ZMP point is 2 z_v − p_stance. It is then brought into the
// leg's reach in the stance foot's heading frame: along the heading within ±max_step_length, across it on the
// swing foot's own side between min_step_width and max_step_width (never a crossing step).
// Walking (SupportBaseInput::dcm_offset set), the support base travels: the landing foot's ZMP point goes where the
// walk's periodic gait has it relative to the DCM when the ZMP moves onto it, z_v − b, b the walk's DCM offset over
// its next footstep (the LIPM MPC's anchoring, lipm_mpc.hpp); standing's rule is the gait that comes to rest.
//
// When. The touchdown is to "coincide with the expected time of the ZMP entering the dangerous zone near the edge
// of the stance footprint", expected "from the measured ZMP position and velocity": the time the measured ZMP, at
// its measured velocity, takes to come within danger_margin of the stance sole's edge, within [min_swing_duration,
// max_swing_duration] (a ZMP already there: the shortest swing; one not moving toward the edge: the longest).
//
// World frame, z up, SI units. Constructed once (throws std::invalid_argument naming the field); plan() and
// touchdownTime() are RT-safe (no allocation, no exception, never NaN).
#include <limits>

#include "poise/common/fields.hpp"
#include "poise/control/gmc/gmc_pd_law.hpp"
#include "poise/kinematics/convex_polygon.hpp"

namespace poise::gmc {

/// The PD law (eq. 2) whose virtual ZMP is the capture point c + v/ω₀: translation damping ratio 0.5 at ω_tH = ω₀
/// (GMC's regulation damps critically; its virtual ZMP, c + 2v/ω₀, asks for steps twice as long).
inline GmcPdConfig capturePointPd() {
  GmcPdConfig c;
  c.translation_horizontal_damping = 0.5;
  return c;
}

struct SupportBasePlannerConfig {
  double min_swing_duration{0.25};  ///< [s], [0.1, 5]
  double max_swing_duration{0.45};  ///< [s], [min_swing_duration, 5]
  double danger_margin{0.01};       ///< the dangerous zone's width inside the stance sole's edge [m], [0, 0.5]
  double max_step_length{0.4};      ///< along the stance foot's heading, either way [m], (0, 5]
  double min_step_width{0.12};      ///< lateral distance of the feet's ZMP points [m], [0, max_step_width)
  double max_step_width{0.4};       ///< [m], (min_step_width, 5]
  Vec2 zmp_offset_sole{0.0, 0.0};   ///< a foot's ZMP point in its sole frame [m] (where the standing CoM sits)

  template <class V>
  static void fields(V& v) {
    using C = SupportBasePlannerConfig;
    v("min_swing_duration", &C::min_swing_duration, field::in(0.1, 5.0, "in [0.1, 5] s"), "s",
      "the shortest swing: the touchdown time when the ZMP is already in the dangerous zone");
    v("max_swing_duration", &C::max_swing_duration, field::in(0.1, 5.0, "in [min_swing_duration, 5] s"), "s",
      "the longest swing: the touchdown time when the ZMP does not move toward the edge");
    v("danger_margin", &C::danger_margin, field::in(0.0, 0.5, "in [0, 0.5] m"), "m",
      "the dangerous zone's width inside the stance sole's edge");
    v("max_step_length", &C::max_step_length, field::inOpenLow(0.0, 5.0, "in (0, 5] m"), "m",
      "the swing target's reach along the stance foot's heading, either way");
    v("min_step_width", &C::min_step_width, field::in(0.0, 5.0, "in [0, max_step_width) m"), "m",
      "the least lateral distance of the feet's ZMP points (no crossing step)");
    v("max_step_width", &C::max_step_width, field::inOpenLow(0.0, 5.0, "in (min_step_width, 5] m"), "m",
      "the largest lateral distance of the feet's ZMP points");
    v("zmp_offset_sole", &C::zmp_offset_sole, field::any(), "m",
      "a foot's ZMP point in its sole frame (where the standing CoM sits over the sole), each in [-0.5, 0.5]");
  }
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// What the planner needs of the tick (world frame).
struct SupportBaseInput {
  Vec3 cm{Vec3::Zero()};           ///< estimated CM [m]
  Vec3 cm_velocity{Vec3::Zero()};  ///< [m/s]
  Vec3 stance_sole{Vec3::Zero()};  ///< the stance sole frame's origin [m]
  double stance_yaw{0.0};          ///< its heading [rad]
  /// Where the CoP is held on the stance sole until touchdown [m]; not finite: the stance foot's ZMP point.
  Vec2 stance_cop{Vec2::Constant(std::numeric_limits<double>::quiet_NaN())};
  double ground_z{0.0};            ///< the support plane's height [m]
  double swing_side{1.0};          ///< +1: the swing foot is left of the stance foot, −1: right
  double time_to_touchdown{0.0};   ///< [s], ≥ 0
  /// Walking: b, the periodic gait's DCM offset over the landing foot's ZMP point (world [m]); the target ZMP point
  /// is z_v − b. Not finite: standing's innermost point, 2 z_v − p_stance.
  Vec2 dcm_offset{Vec2::Constant(std::numeric_limits<double>::quiet_NaN())};
};

struct SupportBasePlan {
  bool valid{false};                  ///< false: a non-finite input (the target is the stance foot's side step)
  Vec2 virtual_zmp{Vec2::Zero()};     ///< z_v at the touchdown [m]
  Vec2 cm_touchdown{Vec2::Zero()};    ///< the predicted CM at the touchdown [m]
  Vec2 capture_point_touchdown{Vec2::Zero()};  ///< the predicted capture point c + v/ω₀ at the touchdown [m]
  Vec2 target_zmp_point{Vec2::Zero()};  ///< the swing foot's ZMP point, within reach [m]
  Vec3 target_sole{Vec3::Zero()};     ///< the swing sole frame's origin (stance heading; z = ground_z) [m]
  bool reach_limited{false};          ///< 2 z_v − p_stance was out of reach
};

class SupportBasePlanner {
 public:
  /// body: M, g; cm_height: the nominal CM height above the ground h [m] (ω₀ = √(g/h), the LIPM's and the PD
  /// law's). Throws std::invalid_argument on a bad configuration, body or height. Not RT-safe.
  SupportBasePlanner(const SupportBasePlannerConfig& config, const GmcPdConfig& pd, const GlobalBody& body,
                     double cm_height);

  /// The swing target for a touchdown in.time_to_touchdown from now. RT-safe.
  SupportBasePlan plan(const SupportBaseInput& in) const noexcept;

  /// When the measured ZMP (world [m]) moving at zmp_velocity [m/s] comes within danger_margin of the stance
  /// sole's edge (its polygon), within the swing duration's bounds [s]. RT-safe.
  double touchdownTime(const ConvexPolygon& stance_sole, const Vec2& zmp, const Vec2& zmp_velocity) const noexcept;
  /// The same time from now, unclamped: 0 if the ZMP is there already (or not finite), `horizon` [s] if it does
  /// not get there within it. RT-safe.
  double dangerTime(const ConvexPolygon& stance_sole, const Vec2& zmp, const Vec2& zmp_velocity,
                    double horizon) const noexcept;

  /// A foot's ZMP point (world [m]) from its sole pose.
  Vec2 zmpPoint(const Vec3& p_sole, double yaw) const noexcept;

  const SupportBasePlannerConfig& config() const { return config_; }
  double pendulumFrequency() const { return law_.pendulumFrequency(); }

 private:
  SupportBasePlannerConfig config_;
  GlobalBody body_;
  GmcPdLaw law_;
};

}  // namespace poise::gmc
