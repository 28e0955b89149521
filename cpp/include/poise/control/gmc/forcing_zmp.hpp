#pragma once
// The ZMP of a global forcing ("Global Motion Control and Support Base Planning", §III-D, eq. 12).
//
// The global forcing. f = (τ, F) ∈ ℝ⁶ [N·m, N], world axes: τ the net moment about the CM (= L̇), F = M a_CM
// the net force without gravity. This ordering is the paper's (eq. 5a), NOT the repository's wrench order
// [force; torque]: kTorque / kForce name the blocks. With g > 0 along −z and h = z_CM − z_ground,
//   x_zmp = x_CM − F_x h / (F_z + M g) − τ_y / (F_z + M g),
//   y_zmp = y_CM − F_y h / (F_z + M g) + τ_x / (F_z + M g).
// The ground reaction's vertical part is F_z + M g; without it (≤ 0) there is no ZMP.
#include "poise/common/types.hpp"

namespace poise::gmc {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat26 = Eigen::Matrix<double, 2, 6>;

/// Block offsets of f = (τ, F).
constexpr int kTorque = 0;
constexpr int kForce = 3;

/// The body the forcing acts on.
struct GlobalBody {
  double mass{0.0};     ///< M [kg], > 0
  double gravity{0.0};  ///< g [m/s²], > 0, along world −z
};

/// The least vertical ground reaction F_z + M g [N] a ZMP is computed for, as a share of M g (a smaller one
/// divides by nearly zero: the ZMP leaves for infinity as the feet unload).
constexpr double kZmpMinLoadShare = 1e-3;

/// r_zmp = c + N(f) / D(f) with the pieces of eq. 12: c the CM's ground projection, N = J f, D = F_z + M g.
struct ForcingZmp {
  bool valid{false};              ///< D ≥ kZmpMinLoadShare · M g and the inputs finite
  Vec2 zmp{Vec2::Zero()};         ///< [m], world x, y (the CM's projection when not valid)
  double load{0.0};               ///< D = F_z + M g [N]
  Mat26 jacobian{Mat26::Zero()};  ///< ∂r_zmp/∂f [m/(N·m), m/N] at f (zero when not valid)
};

/// Eq. 12 at the forcing f for the CM at r_cm (world [m]) above a ground at height ground_z [m], and its
/// Jacobian in f. RT-safe, never NaN.
inline ForcingZmp forcingZmp(const GlobalBody& body, const Vec3& r_cm, double ground_z, const Vec6& f) {
  ForcingZmp out;
  if (!r_cm.allFinite() || !f.allFinite() || !(ground_z - ground_z == 0.0) || !(body.mass > 0.0) ||
      !(body.gravity > 0.0)) {
    if (r_cm.allFinite()) out.zmp = r_cm.head<2>();
    return out;
  }
  out.zmp = r_cm.head<2>();
  const double weight = body.mass * body.gravity;
  const double d = f[kForce + 2] + weight;
  out.load = d;
  if (!(d >= kZmpMinLoadShare * weight)) return out;
  const double h = r_cm.z() - ground_z;
  // N = J f: x ← −h F_x − τ_y, y ← −h F_y + τ_x.
  Mat26 j = Mat26::Zero();
  j(0, kTorque + 1) = -1.0;
  j(0, kForce + 0) = -h;
  j(1, kTorque + 0) = 1.0;
  j(1, kForce + 1) = -h;
  const Vec2 offset = j * f / d;
  out.valid = true;
  out.zmp = r_cm.head<2>() + offset;
  // ∂(N/D)/∂f = (J − (N/D) e_Fzᵀ) / D.
  out.jacobian = j / d;
  out.jacobian.col(kForce + 2) -= offset / d;
  return out;
}

}  // namespace poise::gmc
