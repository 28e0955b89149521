#pragma once
// A convex polygon in the ground plane (world x, y [m]) built as the convex hull of contact points (the soles'
// corners), with its area properties: the support polygon of the balance indicators and the support base of
// Global Motion Control ("Global Motion Control and Support Base Planning", §III-D, eq. 14).
//
// The area centroid is the polygon's "innermost point" r* of GMC: unique and continuous in the feet (a moving
// corner moves it continuously, unlike the Chebyshev centre of a rectangle), and the point the area matrix is
// taken about, so that X = ∫ (r − r*)(r − r*)ᵀ dA is the central second moment and its eigen-axes are the
// polygon's principal axes. The radii σᵢ = √(λᵢ / A) are the radii of gyration along them (an a × b
// rectangle: a/√12, b/√12).
//
// Fixed capacity (kMaxPoints input points; the hull has at most as many vertices): building allocates nothing.
// Tolerances (duplicates, collinearity, zero area) are relative to the points' extent.
#include <array>

#include "poise/common/types.hpp"

namespace poise {

enum class ConvexPolygonStatus {
  kOk,
  kTooFewPoints,   ///< fewer than 3 distinct points
  kTooManyPoints,  ///< more than ConvexPolygon::kMaxPoints
  kZeroArea,       ///< all points (nearly) on one line
  kNonFinite,      ///< a NaN or infinite coordinate
};
const char* toString(ConvexPolygonStatus s);

/// A convex polygon in the ground plane and its area properties; RT-safe. An invalid polygon (any status but
/// kOk) has no vertices, zero area, zero moments and x/y axes, and contains no point: nothing it returns is NaN.
class ConvexPolygon {
 public:
  static constexpr int kMaxPoints = 16;

  /// The convex hull (Andrew's monotone chain, counter-clockwise, collinear points dropped) of `count` points
  /// (world x, y [m]) and its area properties. RT-safe (no allocation).
  ConvexPolygonStatus build(const Vec2* points, int count);
  template <std::size_t N>
  ConvexPolygonStatus build(const std::array<Vec2, N>& points) {
    return build(points.data(), static_cast<int>(N));
  }

  ConvexPolygonStatus status() const { return status_; }
  bool valid() const { return status_ == ConvexPolygonStatus::kOk; }

  /// Hull vertices, counter-clockwise [m].
  int size() const { return size_; }
  const Vec2& vertex(int i) const { return vertices_[static_cast<std::size_t>(i)]; }

  /// Area A [m²].
  double area() const { return area_; }
  /// The area centroid r* [m] (GMC's innermost point, see the header comment).
  const Vec2& innermost() const { return centroid_; }
  /// X = ∫ (r − r*)(r − r*)ᵀ dA over the polygon (GMC eq. 14) [m⁴], in closed form.
  const Mat2& areaMatrix() const { return area_matrix_; }
  /// Unit eigenvector nᵢ of X (i = 0: the larger eigenvalue); n₀ ⊥ n₁, (n₀, n₁) right-handed.
  const Vec2& axis(int i) const { return axes_[static_cast<std::size_t>(i)]; }
  /// σᵢ = √(λᵢ / A) [m], the radius of gyration along axis(i); σ₀ ≥ σ₁.
  double radius(int i) const { return radii_[static_cast<std::size_t>(i)]; }

  /// Distance of p to the polygon's boundary [m], > 0 inside, < 0 outside; −∞ for an invalid polygon. RT-safe.
  double signedDistance(const Vec2& p) const;
  /// The same, with its gradient ∂d/∂p (unit; inside: the nearest edge's inward normal; outside: toward the
  /// nearest boundary point; zero for an invalid polygon). RT-safe.
  double signedDistance(const Vec2& p, Vec2& gradient) const;
  bool contains(const Vec2& p) const { return signedDistance(p) >= 0.0; }
  /// The point where the ray p + t·d (t ≥ 0) leaves the polygon when p is inside; otherwise (p outside, d = 0)
  /// the boundary point nearest to p; p itself for an invalid polygon [m]. RT-safe.
  Vec2 exitPoint(const Vec2& p, const Vec2& d) const;

 private:
  void clear(ConvexPolygonStatus status);

  std::array<Vec2, kMaxPoints> vertices_{};
  int size_{0};
  ConvexPolygonStatus status_{ConvexPolygonStatus::kTooFewPoints};
  double area_{0.0};
  Vec2 centroid_{Vec2::Zero()};
  Mat2 area_matrix_{Mat2::Zero()};
  std::array<Vec2, 2> axes_{Vec2::UnitX(), Vec2::UnitY()};
  std::array<double, 2> radii_{0.0, 0.0};
};

}  // namespace poise
