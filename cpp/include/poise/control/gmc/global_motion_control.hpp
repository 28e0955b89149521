#pragma once
// Global Motion Control for one robot, per tick ("Global Motion Control and Support Base Planning", §II–III):
// the global state (CM, its momentum, the spin L about the CM, the whole-body inertia I, the angular excursion
// θ = ∫ I⁻¹ L dt) → the GMC PD law's f_des (eqs. 2–4) → the minimum of V_GS + V_SB over the support base of the
// feet in contact (§II-D, §III-D) → the final global forcing f = (τ, F).
//
// How the balance controller uses it (BalanceController, controller.gmc.enabled): f is the source of the
// whole-body QP's momentum references, the CoM task's acceleration a_com = F / M (the CoM law's own feedback
// off: GMC's eq. 2b is the feedback) and the angular-momentum task's rate l̇_com = τ, which momentum
// coordination's stage 3 also distributes over its joints. Both tasks then weigh more than the QP's others
// (wbc_com_weight; the angular one per (M h)², so that the ratio means the same on any robot): the whole
// body's global motion first, the torso, the swing foot and the posture in what remains — the soft-coded
// priorities of §III-C in the QP's weights (docs/concepts/gmc.md has what they do to a walk). V_SB keeps the forcing's ZMP toward the support
// base's centroid, so the QP's CoP constraints bind less often. The targets come from the reference source:
// r_tar, p_tar = M v_ref, ṗ_tar = M a_ref (the LIPM plan's, walking), the heading and its rate (θ_tar and L_tar
// about the vertical; eq. 4 holds the horizontal ones at zero).
//
// The excursion leaks. θ = ∫ I⁻¹ L dt is not an orientation: a steady gait's L has a small mean about the
// horizontal (and an estimate's L a bias), so the plain integral drifts without bound and eq. 3's stiffness
// ã_H θ_H then asks for a steady spin rate the feet cannot give, until the robot falls (docs/concepts/gmc.md).
// θ̇ = ω − λ (θ − θ_tar) keeps what happens within a few gait cycles (λ = 0.1 ω₀ by default: a few seconds)
// and forgets the drift.
//
// Model/Data: constructed once (throws on a bad configuration); reset() at activation; update() RT-safe.
#include "poise/common/fields.hpp"
#include "poise/control/gmc/global_state.hpp"
#include "poise/control/gmc/gmc_pd_law.hpp"
#include "poise/control/gmc/gmc_potential.hpp"
#include "poise/control/gmc/support_base.hpp"

namespace poise::gmc {

struct GmcConfig {
  bool enabled{false};
  GmcPdConfig pd;                ///< the PD law's gains (multiples of √(g/h))
  GmcPotentialConfig potential;  ///< V_GS's weights, V_SB's weight, the minimisation
  /// The excursion's leak toward its target, as a rate / ω₀: θ̇ = ω − λ (θ − θ_tar), λ = excursion_leak · ω₀.
  double excursion_leak{0.1};
  /// The whole-body QP's CoM task weight (x, y; the vertical row keeps wbc.com_height_weight_ratio) while GMC
  /// feeds it, replacing WbcConfig::w_com: the global motion above the QP's other tasks.
  double wbc_com_weight{1e4};
  /// The angular-momentum task's weight relative to the CoM task's, per (M h)²: an L̇ error of M h·x N·m weighs
  /// as much as a CoM acceleration error of x m/s² at 1 (w_angular_momentum = wbc_com_weight · this / (M h)²).
  double wbc_angular_momentum_weight{1.0};

  template <class V>
  static void fields(V& v) {
    using C = GmcConfig;
    v("enabled", &C::enabled, field::any(), "",
      "Global Motion Control: the final global forcing becomes the WBC's CoM and angular-momentum references");
    v("pd", &C::pd, field::any(), "", "the GMC PD law on the global state (GmcPdConfig, eqs. 2-4)");
    v("potential", &C::potential, field::any(), "", "the control potentials V_GS + V_SB and their minimum (GmcPotentialConfig)");
    v("excursion_leak", &C::excursion_leak, field::in(0.0, 10.0, "in [0, 10] (multiples of sqrt(g/h))"), "",
      "the angular excursion's leak toward its target, as a rate / sqrt(g/h) (0: the plain integral of eq. 1)");
    v("wbc_com_weight", &C::wbc_com_weight, field::in(0.0, 1e8, "in [0, 1e8]"), "",
      "the WBC's CoM task weight (x, y) while GMC feeds its acceleration (replaces wbc.w_com)");
    v("wbc_angular_momentum_weight", &C::wbc_angular_momentum_weight, field::in(0.0, 1e6, "in [0, 1e6]"), "",
      "the WBC's angular-momentum task weight while GMC feeds its rate, relative to wbc_com_weight per (M h)^2");
  }
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// One tick's measured global inputs (world axes, about the CM).
struct GmcMeasurement {
  Vec3 cm{Vec3::Zero()};           ///< r_CM [m]
  Vec3 cm_velocity{Vec3::Zero()};  ///< v_CM [m/s]
  Vec3 spin{Vec3::Zero()};         ///< L [kg·m²/s]
  Mat3 inertia{Mat3::Identity()};  ///< I, the locked whole-body inertia [kg·m²]
  double ground_z{0.0};            ///< the support plane's height [m]
};

enum class GmcStatus {
  kOk,
  kNoSupportBase,  ///< no foot in contact: V_SB off, f = argmin V_GS
  kDegraded,       ///< the PD law split along the world vertical, or the minimisation hit its cap
  kFallback,       ///< a non-finite input or solution: no forcing (the caller keeps its own references)
};
const char* toString(GmcStatus s);

/// What a tick computed (read after update()).
struct GmcTick {
  GmcStatus status{GmcStatus::kFallback};
  Vec6 desired{Vec6::Zero()};  ///< f_des = (τ, F) from the PD law [N·m, N]
  Vec6 forcing{Vec6::Zero()};  ///< f = argmin V_GMC [N·m, N]
  Vec2 zmp{Vec2::Zero()};      ///< f's ZMP (eq. 12) [m], world
  Vec3 excursion{Vec3::Zero()};  ///< θ [rad], world
  Vec3 omega{Vec3::Zero()};      ///< ω = I⁻¹ L [rad/s], world
  int iterations{0};
};

class GlobalMotionControl {
 public:
  /// body: M [kg], g [m/s²]; cm_height: nominal CM height above the ground h [m] (ω₀ = √(g/h)); dt: tick [s].
  /// Throws std::invalid_argument on a bad configuration or body.
  GlobalMotionControl(const GmcConfig& config, const GlobalBody& body, double cm_height, double dt);

  /// At activation: θ := 0 and the pendulum frequency from the CM height h [m] above the ground the robot
  /// stands at (false, and the previous h kept, when h is not a finite value > 0). Not RT (once per start).
  bool reset(double cm_height);

  /// One tick: the excursion integrated, f_des, f over `base` (an invalid base: V_SB off). RT-safe.
  const GmcTick& update(const GmcMeasurement& m, const GlobalTargets& target, const SupportBase& base);

  const GmcTick& tick() const { return tick_; }
  const GmcConfig& config() const { return config_; }
  double cmHeight() const { return cm_height_; }

 private:
  GmcConfig config_;
  GlobalBody body_;
  double cm_height_;
  double dt_;
  GmcPdLaw law_;
  GmcPotential potential_;
  AngularExcursion excursion_;
  GmcTick tick_;
};

}  // namespace poise::gmc
