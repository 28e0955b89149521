#pragma once
// The GMC PD law ("Global Motion Control and Support Base Planning", §II-B eqs. 2a, 2b; §II-C eqs. 3, 4): the
// desired global forcing f_des = (τ_des, F_des) from the global state's errors, split along the effective
// gravity.
//
// Effective gravity (§II-C, Fig. 1). g_eff = g_vec − ṗ_tar / M − f_ext / M, g_vec = (0, 0, −g) and f_ext a
// constant or slowly varying non-ground external force (wind; default 0). ĝ = g_eff / |g_eff|; any vector x
// splits into x_V = ĝ ĝᵀ x ("effective vertical") and x_H = x − x_V ("effective horizontal").
//
// The law, with eq. 4 (the horizontal targets of θ and L are zero):
//   τ_des = (L̇_tar)_V − ã_H θ_H − a_V (Δθ)_V − b_H L_H − b_V (ΔL)_V                          (eq. 3)
//   F_des = ṗ_tar − c̃ Δr − d̃ Δp                                                               (eq. 2b)
// Δx = x − x_tar. The paper leaves the gain matrices to the designer; here they come from a natural frequency ω
// and a damping ratio ζ per part:
//   ã_H = ω_rH² P_H I P_H (I the whole-body inertia about the CM restricted to the effective-horizontal plane),
//   a_V = ω_rV² ĝᵀ I ĝ (the inertia about the effective vertical), b_H = 2 ζ_rH ω_rH, b_V = 2 ζ_rV ω_rV,
//   c̃ = M (ω_tH² P_H + ω_tV² P_V),  d̃ = 2 (ζ_tH ω_tH P_H + ζ_tV ω_tV P_V),
// so with L = I θ̇, p = M ṙ (and ĝ a principal axis of I) each part reads I (θ̈ + 2ζω θ̇ + ω² θ) = 0 and
// M (r̈ + 2ζω ṙ + ω² r) = 0 about its target. The horizontal part of L̇_tar is dropped: eq. 4 holds L_tar's
// horizontal part at zero, so its rate is zero too. The frequencies are multiples of the robot's pendulum
// frequency ω₀ = √(g / h) (h the nominal CM height above the ground), so that one configuration fits robots of
// any size; the defaults are ω = ω₀ and ζ = 1 (critical damping) for every part.
#include "poise/common/fields.hpp"
#include "poise/control/gmc/forcing_zmp.hpp"

namespace poise::gmc {

struct GmcPdConfig {
  double rotation_horizontal_frequency{1.0};    ///< ω_rH / ω₀
  double rotation_horizontal_damping{1.0};      ///< ζ_rH
  double rotation_vertical_frequency{1.0};      ///< ω_rV / ω₀
  double rotation_vertical_damping{1.0};        ///< ζ_rV
  double translation_horizontal_frequency{1.0}; ///< ω_tH / ω₀
  double translation_horizontal_damping{1.0};   ///< ζ_tH
  double translation_vertical_frequency{1.0};   ///< ω_tV / ω₀
  double translation_vertical_damping{1.0};     ///< ζ_tV

  template <class V>
  static void fields(V& v) {
    using C = GmcPdConfig;
    const auto freq = field::in(0.0, 100.0, "in [0, 100] (multiples of sqrt(g/h))");
    const auto damp = field::in(0.0, 10.0, "in [0, 10]");
    v("rotation_horizontal_frequency", &C::rotation_horizontal_frequency, freq, "",
      "angular excursion stiffness orthogonal to the effective gravity, as a frequency / sqrt(g/h) (eq. 3)");
    v("rotation_horizontal_damping", &C::rotation_horizontal_damping, damp, "",
      "damping ratio of the spin angular momentum orthogonal to the effective gravity (eq. 3)");
    v("rotation_vertical_frequency", &C::rotation_vertical_frequency, freq, "",
      "angular excursion stiffness about the effective gravity, as a frequency / sqrt(g/h) (eq. 3)");
    v("rotation_vertical_damping", &C::rotation_vertical_damping, damp, "",
      "damping ratio of the spin angular momentum about the effective gravity (eq. 3)");
    v("translation_horizontal_frequency", &C::translation_horizontal_frequency, freq, "",
      "CM position stiffness orthogonal to the effective gravity, as a frequency / sqrt(g/h) (eq. 2b)");
    v("translation_horizontal_damping", &C::translation_horizontal_damping, damp, "",
      "damping ratio of the CM momentum orthogonal to the effective gravity (eq. 2b)");
    v("translation_vertical_frequency", &C::translation_vertical_frequency, freq, "",
      "CM position stiffness along the effective gravity, as a frequency / sqrt(g/h) (eq. 2b)");
    v("translation_vertical_damping", &C::translation_vertical_damping, damp, "",
      "damping ratio of the CM momentum along the effective gravity (eq. 2b)");
  }
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// The global state (about the CM, world axes).
struct GlobalState {
  Vec3 cm{Vec3::Zero()};        ///< r_CM [m]
  Vec3 momentum{Vec3::Zero()};  ///< p = M v_CM [kg·m/s]
  Vec3 spin{Vec3::Zero()};      ///< L about the CM [kg·m²/s]
  Vec3 excursion{Vec3::Zero()}; ///< θ [rad] (AngularExcursion, or the principal angles)
  Mat3 inertia{Mat3::Identity()};  ///< I about the CM [kg·m²]
};

/// The targets of eqs. 2–4 (world). Only the effective-vertical parts of excursion and spin are used (eq. 4).
struct GlobalTargets {
  Vec3 cm{Vec3::Zero()};            ///< r_tar [m]
  Vec3 momentum{Vec3::Zero()};      ///< p_tar [kg·m/s]
  Vec3 momentum_rate{Vec3::Zero()}; ///< ṗ_tar [N]
  Vec3 excursion{Vec3::Zero()};     ///< θ_tar [rad]
  Vec3 spin{Vec3::Zero()};          ///< L_tar [kg·m²/s]
  Vec3 spin_rate{Vec3::Zero()};     ///< L̇_tar [N·m]
};

enum class GmcPdStatus {
  kOk,
  kNoEffectiveGravity,  ///< |g_eff| < 1e-6 g (a free-fall target): split along the world vertical instead
  kNonFinite,           ///< a non-finite input: the forcing is zero
};

struct GmcPdOutput {
  GmcPdStatus status{GmcPdStatus::kNonFinite};
  Vec6 forcing{Vec6::Zero()};          ///< f_des = (τ_des, F_des) [N·m, N]
  Vec3 vertical{Vec3::UnitZ()};        ///< −ĝ, the unit effective "up" the split used
};

/// The law above for one robot (M, g, h). Stateless per tick; RT-safe.
class GmcPdLaw {
 public:
  /// body: M [kg], g [m/s²]; cm_height: the nominal CM height above the ground h [m] for ω₀ = √(g/h).
  /// Throws std::invalid_argument on a bad config or body.
  GmcPdLaw(const GmcPdConfig& config, const GlobalBody& body, double cm_height);

  /// f_des from the state, the targets and the non-ground external force f_ext [N] (world). RT-safe.
  GmcPdOutput compute(const GlobalState& state, const GlobalTargets& target,
                      const Vec3& external_force = Vec3::Zero()) const;

  double pendulumFrequency() const { return omega0_; }  ///< ω₀ = √(g/h) [rad/s]
  const GlobalBody& body() const { return body_; }

 private:
  GmcPdConfig config_;
  GlobalBody body_;
  double omega0_;
};

}  // namespace poise::gmc
