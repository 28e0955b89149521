// FootTiltRecovery — standing push recovery by active foot tilting (Active
// Control of Under-actuated Foot Tilting for Humanoid Push Recovery, §II–III):
// when a sagittal push would roll the robot over the front (back) edge of its
// flat feet, both feet pivot on their toe (heel) edge, under-actuated, while
// the CoM law stiffens toward that edge and virtual stoppers bound the tilt.
//
// Trigger (§II-A): the energy fall indicator (BalanceIndicators: E > 0) or the
// capture point's margin below cop_margin + trigger_margin (where a flat
// foot's CoP range ends: beyond it only a tilting foot holds the CoP on the
// edge), with the capture point beyond the soles' front (back) edges by more
// than beyond their outer sides: the toe (heel) is the pivot.
//
// While tilting (WbcReferences::tilt_edge on both feet), per foot on its tilt
// θ ≥ 0 toward the edge [rad] (the foot's pitch from level) and its rate θ̇
// (the estimated sole angular velocity about the sole's y axis):
// - The tilt law: α_ref = s (ω_t² (θ_d − θ) − 2 ω_t θ̇ + (τ_vs + τ_vd) / I), the
//   tilt task's acceleration (s: toe +1, heel −1). θ_d = target_tilt (default
//   θ_th / 2, the ~10° the seed's robot reached) until the CoM turns back from
//   the edge with its capture point inside the support, then 0; ω_t =
//   tilt_bandwidth (default 3 √(g / z), z the CoM's height over the edge).
// - Virtual stoppers (§III-B, eqs. 10–11): τ_vs = −K_p θ³, τ_vd = −θ K_d θ̇
//   while the tilt grows, else 0, over I = m r², r the CoM's distance from the
//   edge (the equivalent pendulum of eq. 1). K_p = m g (toe + heel) / θ_th³
//   unless configured: at θ_th the stopper takes back the torque that moves
//   the CoP across the whole sole; K_d critically damps the stopper's
//   linearisation at θ_th, 2 √(3 K_p θ_th² I) / θ_th. The stopper is also a
//   bound: the tilt acceleration keeps θ ≤ θ_th over stopper_horizon T at
//   constant acceleration, a_t ≤ 2 (θ_th − θ − θ̇ T) / T² (the WBC's bounds).
// - The body rises with the feet (§II-B, Fig. 2c: the virtual pendulum
//   elongated over the edge): the CoM height reference is the standing one
//   plus ℓ sin θ̄ (ℓ the edge's distance from the sole origin, θ̄ the feet's
//   mean tilt), its rate ℓ cos θ̄ θ̄̇; given back when the feet are flat.
// - Variable CoM impedance (§III-A, Fig. 4): along the heading the CoM law's
//   K_p and K_d grow linearly with the CoM's progress from the sole centre to
//   the edge, to stiffness_ratio and damping_ratio × their standing values
//   at the edge (the seed's 600 → 1000 N·m/rad and 125 → 155 N·m·s/rad over
//   its foot: ratios 1.67 and 1.24, dimensionless so that any robot's
//   standing gains set the scale).
// - Back to flat feet once the CoM has turned back (after min_tilt_time) and
//   the tilt is below release_tilt on both feet: on the edge the CoP cannot
//   move behind a CoM that returns, so the feet land as soon as they may.
//
// Model/Data: the config is validated once (the controller's constructor);
// update() and apply() are RT-safe.
#pragma once

#include "poise/common/fields.hpp"
#include "poise/control/balance/reference_source.hpp"
#include "poise/control/wbc/whole_body_qp.hpp"

namespace poise {

struct FootTiltConfig {
  bool enabled{false};
  double trigger_margin{0.0};      ///< engage also when the capture-point margin is below the WBC's cop_margin + this [m], [-1, 1]
  double tilt_threshold{0.3490658503988659};  ///< θ_th [rad] (20°), (0, π/4]
  double stopper_stiffness{0.0};   ///< K_p [N·m/rad³], ≥ 0; 0: m g (toe + heel) / θ_th³
  double stopper_damping{0.0};     ///< K_d [N·m·s/rad²], ≥ 0; 0: critical at θ_th
  double stiffness_ratio{1000.0 / 600.0};  ///< the CoM law's K_p at the edge over its standing value, [1, 10]
  double damping_ratio{155.0 / 125.0};     ///< the same for K_d, [1, 10]
  double release_tilt{0.05};       ///< flat again below this tilt on both feet once the CoM turned back [rad], (0, θ_th)
  double min_tilt_time{0.2};       ///< tilting at least this long [s], [0, 10]
  double stopper_horizon{0.1};     ///< T of the tilt bound [s], (0, 1]
  double target_tilt{0.0};         ///< θ_d the feet are driven to while the push lasts [rad], [0, θ_th); 0: θ_th / 2
  double tilt_bandwidth{0.0};      ///< ω_t of the tilt law [rad/s], ≥ 0; 0: 3 √(g / z_com)

  template <class V>
  static void fields(V& v) {
    using C = FootTiltConfig;
    using field::in;
    v("enabled", &C::enabled, field::any(), "", "standing: recover from sagittal pushes by tilting both feet onto an edge");
    v("trigger_margin", &C::trigger_margin, in(-1.0, 1.0), "m",
      "engage also when the capture point's margin is below the WBC's cop_margin plus this (where a flat foot's "
      "CoP range ends), besides the energy indicator");
    v("tilt_threshold", &C::tilt_threshold, field::inOpenLow(0.0, 0.7853981633974483), "rad", "θ_th of the virtual stoppers");
    v("stopper_stiffness", &C::stopper_stiffness, field::nonNegative(), "N·m/rad³",
      "K_p of τ_vs = −K_p θ³; 0: m g (toe + heel) / θ_th³");
    v("stopper_damping", &C::stopper_damping, field::nonNegative(), "N·m·s/rad²",
      "K_d of τ_vd = −θ K_d θ̇; 0: critical damping of the stopper at θ_th");
    v("stiffness_ratio", &C::stiffness_ratio, in(1.0, 10.0), "", "the CoM law's K_p at the pivot edge over its standing value");
    v("damping_ratio", &C::damping_ratio, in(1.0, 10.0), "", "the CoM law's K_d at the pivot edge over its standing value");
    v("release_tilt", &C::release_tilt, field::positive(), "rad", "flat again below this tilt on both feet; < tilt_threshold");
    v("min_tilt_time", &C::min_tilt_time, in(0.0, 10.0), "s", "tilting at least this long");
    v("stopper_horizon", &C::stopper_horizon, field::inOpenLow(0.0, 1.0), "s",
      "the tilt acceleration keeps the tilt below tilt_threshold over this look-ahead");
    v("target_tilt", &C::target_tilt, in(0.0, 0.7853981633974483), "rad",
      "the tilt the feet are driven to until the CoM turns back; < tilt_threshold; 0: tilt_threshold / 2");
    v("tilt_bandwidth", &C::tilt_bandwidth, field::nonNegative(), "rad/s",
      "ω_t of the tilt law α = ω_t² (θ_d − θ) − 2 ω_t θ̇; 0: 3 √(g / z_com)");
  }

  void validate() const;  ///< throws std::invalid_argument naming the field
};

class FootTiltRecovery {
 public:
  /// `mass` [kg], `gravity` [m/s²] and the sole derive the stoppers' defaults; `cop_margin` [m] is where
  /// the WBC ends a flat foot's CoP range inside the sole (WbcConfig::cop_margin). Not RT-safe.
  FootTiltRecovery(const FootTiltConfig& config, const WbcSole& sole, double cop_margin, double mass, double gravity);

  /// Back to flat feet. RT-safe.
  void reset() noexcept;
  /// One tick: the trigger, the tilt and its rate from the soles' estimated
  /// rotations and angular velocities, the tilt law with its stoppers, the
  /// release, the body's rise and the impedance schedule. RT-safe.
  void update(const ReferenceContext& ctx) noexcept;
  /// Writes tilt_edge, the tilt acceleration's reference and bounds, the CoM
  /// height reference raised with the ankles (given back once flat) and the
  /// CoM gain factors (multiplying those already there) into `ref`. RT-safe.
  void apply(WbcReferences& ref) noexcept;

  SoleEdge edge() const { return edge_; }            ///< kNone: flat feet
  double tilt(int k) const { return theta_[k]; }     ///< foot k's tilt toward the edge [rad]
  double stopperStiffness() const { return kp_; }     ///< K_p in use [N·m/rad³]
  double stopperDamping() const { return kd_; }       ///< K_d in use [N·m·s/rad²] (at the current I)

  /// Foot tilt about the sole's y axis from level [rad] (positive: toe down, heel up). RT-safe.
  static double pitchFromLevel(const Mat3& R_world_sole);

 private:
  FootTiltConfig config_;
  WbcSole sole_;
  double cop_margin_, mass_, gravity_;
  double kp_{0.0}, kd_{0.0};
  SoleEdge edge_{SoleEdge::kNone};
  double time_in_tilt_{0.0};
  std::array<double, 2> theta_{{0.0, 0.0}}, theta_dot_{{0.0, 0.0}};
  std::array<double, 2> alpha_ref_{{0.0, 0.0}}, alpha_min_{{0.0, 0.0}}, alpha_max_{{0.0, 0.0}};
  Vec2 heading_{1.0, 0.0};
  double progress_{0.0};  // the CoM's progress from the sole centre to the edge, [0, 1]
  bool returning_{false};  // the CoM turned back: the feet are driven flat
  double rise_{0.0}, rise_rate_{0.0};  // the ankles' rise over the edge, ℓ sin θ̄ [m] and its rate [m/s]
  double z_stand_{0.0}, vz_stand_{0.0};  // the CoM height reference (and rate) before the tilt [m, m/s]
  bool raised_{false};
};

}  // namespace poise
