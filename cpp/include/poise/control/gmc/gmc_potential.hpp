#pragma once
// The GMC potential on the global forcing space and its minimum ("Global Motion Control and Support Base
// Planning", §II-D, §II-E, §III-D): V_GMC(f) = V_GS(f) + V_SB(f) + V_G(f), f = (τ, F) (forcing_zmp.hpp), and
// the final desired forcing f_final = argmin V_GMC.
//
//   V_GS(f) = (f − f_des)ᵀ W_GS (f − f_des)                            (eq. 5a; f_des from the GMC PD law)
//   V_SB(f) = w_SB Σᵢ [ (r_zmp(f) − r*) · nᵢ / σᵢ ]²                    (§III-D; r_zmp(f) eq. 12)
//           + w_edge [ max(0, m − d(r_zmp(f))) / m ]²                   (the soft bound; d the hull's distance)
//   V_G(f)  = (f − f_G)ᵀ W_G (f − f_G)                                  (§II-E, §III-E; W_G = 0 by default)
//
// V_SB. The paper writes V_SB = V_sb1((r_zmp − r*)·n₁) · V_sb2((r_zmp − r*)·n₂) with V_sbᵢ positive definite;
// read literally, a product of positive-definite functions vanishes on the whole line of either axis through
// r*, so it is not positive definite. Here it is the SUM of the two quadratic terms on the eigen-axes of the area matrix
// (support_base.hpp), each normalised by that axis's radius of gyration σᵢ: V_SB = w_SB · 1 when the ZMP is one
// σ from r* along an axis. It is zero only at r*. It is +∞ where eq. 12 has no ZMP (F_z + M g below
// kZmpMinLoadShare · M g) and identically 0 without a valid support base (flight: §IV-B, V_SB is undefined).
// The bias alone trades CM control for rotation everywhere: to accelerate the CM the ZMP must leave r*
// (a CM 5 cm behind its target at ω₀ moves it ≈ 5 cm), so w_SB is small by default and the second term, the
// soft bound, keeps the ZMP inside: zero where the ZMP is more than m = edge_margin · σ₁ (σ₁ the smaller
// radius) inside the hull's boundary, w_edge when it reaches the boundary, growing quadratically beyond.
//
// Weights. W_GS = diag(w_τ / (M g h)², w_F / (M g)²) with the configuration's dimensionless w (h the nominal CM
// height): a force error of M g or a moment error of M g h weighs as much as w. V_G's W_G (symmetric positive
// semi-definite, in the units of 1/(f fᵀ)) and f_G are per-tick inputs: the projection of the joint potential
// (§III-E) or a task's bias.
//
// The minimisation. For a fixed F_z the ZMP is affine in (τ_x, τ_y, F_x, F_y), so V_GMC is nearly quadratic.
// Freezing the denominator D = F_z + M g at the current iterate and solving the 6×6 normal equations has, as
// its fixed point, a forcing where ∂V/∂F_z misses V_SB's term through D (the ZMP's dependence on F_z), which is
// not a stationary point of V_GMC. So each iteration linearises the ZMP at the current iterate INCLUDING its
// F_z column (r_zmp(f + δ) ≈ r_zmp(f) + J δ, forcing_zmp.hpp) and solves the 6×6 system
//   (W_GS + W_G + w_SB (Jᵀ S J + C) + w_edge/m² Jᵀ ν νᵀ J) δ = −½ ∇V_GMC(f),   S = Σᵢ nᵢ nᵢᵀ / σᵢ² (= A X_SB⁻¹),
// by LDLT, with ν = ∂d/∂r_zmp (the bound's term only where it is active). C = −(u e_zᵀ + e_z uᵀ) / D,
// u = Jᵀ S (r_zmp − r*), is the ZMP's curvature in F_z (Newton); where that matrix is not positive definite C
// is dropped (Gauss–Newton). The step is halved until V_GMC does not increase. The fixed point is ∇V_GMC = 0.
// The start is the minimum of V_GS + V_G (f_des itself when W_G = 0), so with w_SB = w_edge = 0 the result is
// exactly that.
#include "poise/common/fields.hpp"
#include "poise/control/gmc/forcing_zmp.hpp"
#include "poise/control/gmc/support_base.hpp"

namespace poise::gmc {

struct GmcPotentialConfig {
  double torque_weight_x{1.0};  ///< w_τx: W_GS = w_τx / (M g h)²
  double torque_weight_y{1.0};
  double torque_weight_z{1.0};
  double force_weight_x{1.0};   ///< w_Fx: W_GS = w_Fx / (M g)²
  double force_weight_y{1.0};
  double force_weight_z{1.0};
  double support_weight{0.0};   ///< w_SB, the bias toward r* (off by default: see the header)
  double edge_weight{10.0};     ///< w_edge, the soft bound's value at the boundary
  double edge_margin{0.5};      ///< m / σ₁: where the soft bound starts, inside the boundary
  double tolerance{1e-10};      ///< stop when the step's W_GS-norm √(δᵀ W_GS δ) is below this
  int max_iterations{20};

  template <class V>
  static void fields(V& v) {
    using C = GmcPotentialConfig;
    const auto w = field::in(1e-6, 1e6, "in [1e-6, 1e6]");
    v("torque_weight_x", &C::torque_weight_x, w, "", "V_GS weight of tau_x about the CM, per (M g h)^-2 (eq. 5a)");
    v("torque_weight_y", &C::torque_weight_y, w, "", "V_GS weight of tau_y about the CM, per (M g h)^-2 (eq. 5a)");
    v("torque_weight_z", &C::torque_weight_z, w, "", "V_GS weight of tau_z about the CM, per (M g h)^-2 (eq. 5a)");
    v("force_weight_x", &C::force_weight_x, w, "", "V_GS weight of F_x, per (M g)^-2 (eq. 5a)");
    v("force_weight_y", &C::force_weight_y, w, "", "V_GS weight of F_y, per (M g)^-2 (eq. 5a)");
    v("force_weight_z", &C::force_weight_z, w, "", "V_GS weight of F_z, per (M g)^-2 (eq. 5a)");
    v("support_weight", &C::support_weight, field::in(0.0, 1e6, "in [0, 1e6]"), "",
      "V_SB per squared ZMP excursion from the support base's centroid in radii of gyration (§III-D)");
    v("edge_weight", &C::edge_weight, field::in(0.0, 1e6, "in [0, 1e6]"), "",
      "the soft bound's V_SB with the ZMP on the support base's boundary (0 inside the margin)");
    v("edge_margin", &C::edge_margin, field::in(1e-3, 10.0, "in [1e-3, 10]"), "",
      "the soft bound's margin inside the boundary, in the support base's smaller radius of gyration");
    v("tolerance", &C::tolerance, field::in(1e-15, 1e-2, "in [1e-15, 1e-2]"), "",
      "the minimisation stops when a step's weighted norm is below this");
    v("max_iterations", &C::max_iterations, field::in(1, 1000, "in [1, 1000]"), "",
      "cap on the minimisation's Newton iterations");
  }
  void validate() const;  ///< throws std::invalid_argument naming the field
};

enum class GmcSolveStatus {
  kConverged,
  kMaxIterations,     ///< the cap was reached: the last (descending) iterate is returned
  kNoSupportBase,     ///< no valid support base: the minimum of V_GS + V_G (no ZMP term)
  kNoGroundReaction,  ///< the start has no ZMP (F_z + M g too small): the start is returned
  kNonFinite,         ///< a non-finite input: f_des is returned if finite, else zero
};
const char* toString(GmcSolveStatus s);

struct GmcSolution {
  GmcSolveStatus status{GmcSolveStatus::kNonFinite};
  Vec6 forcing{Vec6::Zero()};  ///< f_final = (τ, F) [N·m, N]
  ForcingZmp zmp;              ///< its ZMP (eq. 12)
  double value{0.0};           ///< V_GMC(f_final)
  int iterations{0};
};

/// V_GS, V_SB, V_G for one robot; the per-tick inputs are set, then evaluated or minimised. RT-safe after
/// construction: nothing allocates, nothing throws.
class GmcPotential {
 public:
  /// body: M [kg], g [m/s²]; cm_height: nominal CM height above the ground h [m] (the torque weights' scale).
  /// Throws std::invalid_argument on a bad config or body.
  GmcPotential(const GmcPotentialConfig& config, const GlobalBody& body, double cm_height);

  /// The CM (world [m]) and the ground's height [m] under it (eq. 12).
  void setState(const Vec3& r_cm, double ground_z);
  /// f_des, V_GS's minimum (the GMC PD law's output).
  void setDesired(const Vec6& f_des);
  /// The support base (its innermost point, axes and radii are kept); an invalid one switches V_SB off.
  void setSupportBase(const SupportBase& base);
  /// V_G's centre f_G and weight W_G (symmetrised; positive semi-definite by the caller's construction).
  void setGrand(const Vec6& f_grand, const Mat6& w_grand);

  double globalState(const Vec6& f) const;   ///< V_GS(f)
  double supportBase(const Vec6& f) const;   ///< V_SB(f) (+∞ without a ZMP, 0 without a support base)
  double grand(const Vec6& f) const;         ///< V_G(f)
  double total(const Vec6& f) const { return globalState(f) + supportBase(f) + grand(f); }
  Vec6 globalStateGradient(const Vec6& f) const;  ///< ∂V_GS/∂f
  Vec6 supportBaseGradient(const Vec6& f) const;  ///< ∂V_SB/∂f (zero without a ZMP or a support base)
  Vec6 grandGradient(const Vec6& f) const;        ///< ∂V_G/∂f
  Vec6 totalGradient(const Vec6& f) const { return globalStateGradient(f) + supportBaseGradient(f) + grandGradient(f); }

  /// argmin V_GMC (see the header comment). RT-safe.
  GmcSolution minimize() const;

  /// The ZMP of f for the current state (eq. 12).
  ForcingZmp zmp(const Vec6& f) const { return forcingZmp(body_, r_cm_, ground_z_, f); }
  /// diag(W_GS) [1/(N·m)², 1/N²].
  const Vec6& globalStateWeights() const { return w_gs_; }
  /// S = Σᵢ nᵢ nᵢᵀ / σᵢ² [1/m²] (zero without a support base).
  const Mat2& supportMetric() const { return metric_; }
  /// The soft bound's margin m [m] (zero without a support base).
  double edgeMargin() const { return margin_; }
  const GmcPotentialConfig& config() const { return config_; }

 private:
  GmcPotentialConfig config_;
  GlobalBody body_;
  Vec6 w_gs_;
  Vec3 r_cm_{Vec3::Zero()};
  double ground_z_{0.0};
  Vec6 f_des_{Vec6::Zero()};
  Vec6 f_grand_{Vec6::Zero()};
  Mat6 w_grand_{Mat6::Zero()};
  bool has_support_{false};
  Vec2 innermost_{Vec2::Zero()};
  Mat2 metric_{Mat2::Zero()};
  SupportBase base_;
  double margin_{0.0};

  bool supportActive() const { return has_support_ && (config_.support_weight > 0.0 || config_.edge_weight > 0.0); }
  /// The soft bound's g = max(0, m − d) / m at a ZMP and ν = ∂d/∂r.
  double edgeShortfall(const Vec2& zmp, Vec2& nu) const;
};

}  // namespace poise::gmc
