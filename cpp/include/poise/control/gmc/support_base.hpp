#pragma once
// The support base of Global Motion Control ("Global Motion Control and Support Base Planning", §III-D): the
// convex hull of the feet's ground contact points in the ground plane (world x, y [m]), its area, its innermost
// point r* and its area matrix (eq. 14) with the eigen-axes n₁ ⊥ n₂ the support potential V_SB is written on.
//
// The innermost point. The paper names it without defining it; here r* is the AREA CENTROID of the polygon:
// unique, continuous in the feet (a moving corner moves it continuously, unlike the Chebyshev centre of a
// rectangle, which jumps between a segment's points), and the point about which the area matrix is taken, so
// that X_SB is the polygon's central second moment and its axes are the polygon's principal axes.
//
// The radii σᵢ = √(λᵢ / A) (λᵢ the eigenvalues of X_SB) are the polygon's radii of gyration along nᵢ
// (an a × b rectangle: σ = a/√12, b/√12), the lengths V_SB normalises the ZMP's excursion by.
//
// Fixed capacity (kMaxPoints input points, the hull has at most as many vertices): building allocates nothing.
#include <array>

#include "poise/common/types.hpp"

namespace poise::gmc {

enum class SupportBaseStatus {
  kOk,
  kTooFewPoints,   ///< fewer than 3 distinct points
  kTooManyPoints,  ///< more than SupportBase::kMaxPoints
  kZeroArea,       ///< all points (nearly) on one line
  kNonFinite,      ///< a NaN or infinite coordinate
};
const char* toString(SupportBaseStatus s);

/// A convex polygon in the ground plane and its area properties. Built once per tick from the contact points
/// (e.g. the two soles' 8 corners); RT-safe. An invalid base (any status but kOk) has no vertices, zero area,
/// zero moments and x/y axes: nothing it returns is NaN.
class SupportBase {
 public:
  static constexpr int kMaxPoints = 16;

  /// The convex hull (Andrew's monotone chain, counter-clockwise, collinear points dropped) of `count` points
  /// (world x, y [m]) and its area properties. RT-safe (no allocation).
  SupportBaseStatus build(const Vec2* points, int count);
  template <std::size_t N>
  SupportBaseStatus build(const std::array<Vec2, N>& points) {
    return build(points.data(), static_cast<int>(N));
  }

  SupportBaseStatus status() const { return status_; }
  bool valid() const { return status_ == SupportBaseStatus::kOk; }

  /// Hull vertices, counter-clockwise [m].
  int size() const { return size_; }
  const Vec2& vertex(int i) const { return vertices_[static_cast<std::size_t>(i)]; }

  /// Area A [m²].
  double area() const { return area_; }
  /// The innermost point r*: the area centroid [m] (see the header comment).
  const Vec2& innermost() const { return centroid_; }
  /// X_SB = ∫ (r − r*)(r − r*)ᵀ dA over the polygon (eq. 14) [m⁴], in closed form.
  const Mat2& areaMatrix() const { return area_matrix_; }
  /// Unit eigenvector nᵢ of X_SB (i = 0: the larger eigenvalue); n₀ ⊥ n₁, (n₀, n₁) right-handed.
  const Vec2& axis(int i) const { return axes_[static_cast<std::size_t>(i)]; }
  /// σᵢ = √(λᵢ / A) [m], the radius of gyration along axis(i); σ₀ ≥ σ₁.
  double radius(int i) const { return radii_[static_cast<std::size_t>(i)]; }

  /// Distance of p to the polygon's boundary [m], > 0 inside, < 0 outside; −∞ for an invalid base. RT-safe.
  double signedDistance(const Vec2& p) const;
  bool contains(const Vec2& p) const { return signedDistance(p) >= 0.0; }

 private:
  void clear(SupportBaseStatus status);

  std::array<Vec2, kMaxPoints> vertices_{};
  int size_{0};
  SupportBaseStatus status_{SupportBaseStatus::kTooFewPoints};
  double area_{0.0};
  Vec2 centroid_{Vec2::Zero()};
  Mat2 area_matrix_{Mat2::Zero()};
  std::array<Vec2, 2> axes_{Vec2::UnitX(), Vec2::UnitY()};
  std::array<double, 2> radii_{0.0, 0.0};
};

}  // namespace poise::gmc
