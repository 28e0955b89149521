#pragma once
// The global state of Global Motion Control ("Global Motion Control and Support Base Planning", §II-A, §II-B):
// the whole-body angular velocity ω = I⁻¹ L (eq. 1), the angular excursion θ = ∫ ω dt (eq. 1, the rotational
// analogue of the CM position) and the principal angles — the orientation of the whole-body inertia's principal
// axes relative to the lab frame — which §II-B suggests as the measurable substitute for θ.
//
// All quantities about the CM, world axes: I [kg·m²], L [kg·m²/s], ω [rad/s], θ [rad].
#include "poise/common/types.hpp"

namespace poise::gmc {

/// ω = I⁻¹ L (eq. 1). False (ω untouched) when I is not symmetric positive definite or an input is not finite.
/// RT-safe.
bool wholeBodyAngularVelocity(const Mat3& inertia, const Vec3& spin, Vec3& omega);

/// θ(t) = θ(t₀) + ∫ ω dt, by the trapezoid rule over the ticks. The integration constant is the value at reset.
/// RT-safe.
class AngularExcursion {
 public:
  /// θ := theta0 [rad]; the next update starts the trapezoid afresh.
  void reset(const Vec3& theta0 = Vec3::Zero());
  /// One tick: ω [rad/s] (world), dt [s] > 0. A non-finite ω or a bad dt is ignored (returns false).
  bool update(const Vec3& omega, double dt);
  /// θ := toward + factor (θ − toward), factor in [0, 1] (a leak toward a target); ignored when not finite.
  void decay(const Vec3& toward, double factor);
  const Vec3& value() const { return theta_; }

 private:
  Vec3 theta_{Vec3::Zero()};
  Vec3 omega_prev_{Vec3::Zero()};
  bool started_{false};
};

/// The principal axes of the whole-body inertia I about the CM and the principal angles.
///
/// axes(): the columns are unit eigenvectors of I sorted by ascending eigenvalue, right-handed (col 2 = col 0 ×
/// col 1), each column's sign kept from the previous update (the one with a positive dot product), so the frame
/// does not flip between ticks. When two eigenvalues (nearly) coincide the axes in their plane are not defined
/// by I; they are then whatever the eigen-solver returns, and so are the principal angles about them.
/// angles(): the rotation vector [rad] (axis · angle, world) of R · R_refᵀ, R = axes(), R_ref the axes at reset.
/// RT-safe.
class PrincipalAxes {
 public:
  /// Captures the reference frame from I. False (and no reference) when I is not finite and symmetric.
  bool reset(const Mat3& inertia);
  /// One tick's I. False (the previous axes kept) when I is not finite, or before a successful reset.
  bool update(const Mat3& inertia);

  bool initialized() const { return initialized_; }
  /// R_principal (world ← principal), columns the axes.
  const Mat3& axes() const { return axes_; }
  /// The eigenvalues, ascending [kg·m²].
  const Vec3& moments() const { return moments_; }
  /// The rotation vector of R · R_refᵀ [rad], world axes.
  const Vec3& angles() const { return angles_; }

 private:
  bool decompose(const Mat3& inertia, Mat3& axes, Vec3& moments) const;

  Mat3 axes_{Mat3::Identity()};
  Mat3 reference_{Mat3::Identity()};
  Vec3 moments_{Vec3::Zero()};
  Vec3 angles_{Vec3::Zero()};
  bool initialized_{false};
};

}  // namespace poise::gmc
