// SO(3) helpers for the error-state EKF: skew, exponential and logarithm maps.
//
// Conventions: a rotation vector φ = θ·axis [rad]; Exp(φ) is the rotation by θ
// about the axis (Rodrigues), Log = Exp⁻¹ with |Log(R)| ∈ [0, π].
//   skew(a) b = a × b,   vee(skew(a)) = a.
// Small angles use Taylor expansions so both maps are exact to round-off at
// θ → 0 (no 0/0). All functions are header-only, RT-safe (fixed-size Eigen, no
// allocation, no exception).
#pragma once

#include <cmath>

#include "poise/common/types.hpp"

namespace poise {
namespace so3 {

/// [a]×, the cross-product matrix: skew(a) * b == a.cross(b).
inline Mat3 skew(const Vec3& a) {
  Mat3 S;
  S << 0.0, -a.z(), a.y(),
       a.z(), 0.0, -a.x(),
       -a.y(), a.x(), 0.0;
  return S;
}

/// Inverse of skew for the antisymmetric part of M: vee(M) = ½ (M − Mᵀ)∨.
inline Vec3 vee(const Mat3& M) {
  return 0.5 * Vec3(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

/// Exp(φ) = I + sinθ/θ [φ]× + (1 − cosθ)/θ² [φ]×²  (Taylor below θ² < 1e-8).
inline Mat3 exp(const Vec3& phi) {
  const double t2 = phi.squaredNorm();
  double a, b;  // sinθ/θ, (1 − cosθ)/θ²
  if (t2 < 1e-8) {
    a = 1.0 - t2 / 6.0;
    b = 0.5 - t2 / 24.0;
  } else {
    const double t = std::sqrt(t2);
    a = std::sin(t) / t;
    b = (1.0 - std::cos(t)) / t2;
  }
  const Mat3 S = skew(phi);
  return Mat3::Identity() + a * S + b * (S * S);
}

/// Log(R) ∈ so(3) as a rotation vector, |φ| ≤ π. Goes through the unit
/// quaternion (w ≥ 0), φ = 2 atan2(|v|, w) v/|v|, which stays well conditioned
/// near both θ = 0 and θ = π. R must be a rotation (orthonormal, det +1).
inline Vec3 log(const Mat3& R) {
  Eigen::Quaterniond q(R);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double n = v.norm();
  if (n < 1e-8) {
    // 2 atan2(n, w)/n → 2/w (1 − n²/(3w²)) for small n.
    const double w = q.w();
    return (2.0 / w) * (1.0 - n * n / (3.0 * w * w)) * v;
  }
  return (2.0 * std::atan2(n, q.w()) / n) * v;
}

/// Right Jacobian of SO(3): Exp(φ + δ) ≈ Exp(φ) Exp(Jr(φ) δ).
///   Jr(φ) = I − (1 − cosθ)/θ² [φ]× + (θ − sinθ)/θ³ [φ]×².
inline Mat3 rightJacobian(const Vec3& phi) {
  const double t2 = phi.squaredNorm();
  double a, b;  // (1 − cosθ)/θ², (θ − sinθ)/θ³
  if (t2 < 1e-8) {
    a = 0.5 - t2 / 24.0;
    b = 1.0 / 6.0 - t2 / 120.0;
  } else {
    const double t = std::sqrt(t2);
    a = (1.0 - std::cos(t)) / t2;
    b = (t - std::sin(t)) / (t2 * t);
  }
  const Mat3 S = skew(phi);
  return Mat3::Identity() - a * S + b * (S * S);
}

/// Re-orthonormalizes a rotation matrix that drifted by round-off (through the
/// normalized quaternion).
inline Mat3 normalize(const Mat3& R) {
  return Eigen::Quaterniond(R).normalized().toRotationMatrix();
}

}  // namespace so3
}  // namespace poise
