#include "poise/kinematics/convex_polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace poise {

namespace {
double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

const char* toString(ConvexPolygonStatus s) {
  switch (s) {
    case ConvexPolygonStatus::kOk: return "ok";
    case ConvexPolygonStatus::kTooFewPoints: return "fewer than 3 distinct points";
    case ConvexPolygonStatus::kTooManyPoints: return "more points than ConvexPolygon::kMaxPoints";
    case ConvexPolygonStatus::kZeroArea: return "the points are collinear (zero area)";
    case ConvexPolygonStatus::kNonFinite: return "a non-finite point";
  }
  return "?";
}

void ConvexPolygon::clear(ConvexPolygonStatus status) {
  status_ = status;
  size_ = 0;
  area_ = 0.0;
  centroid_.setZero();
  area_matrix_.setZero();
  axes_ = {Vec2::UnitX(), Vec2::UnitY()};
  radii_ = {0.0, 0.0};
}

ConvexPolygonStatus ConvexPolygon::build(const Vec2* points, int count) {
  if (count > kMaxPoints) {
    clear(ConvexPolygonStatus::kTooManyPoints);
    return status_;
  }
  if (count < 3 || points == nullptr) {
    clear(ConvexPolygonStatus::kTooFewPoints);
    return status_;
  }
  std::array<Vec2, kMaxPoints> p;
  for (int i = 0; i < count; ++i) {
    if (!points[i].allFinite()) {
      clear(ConvexPolygonStatus::kNonFinite);
      return status_;
    }
    p[static_cast<std::size_t>(i)] = points[i];
  }
  // The scale of the input: tolerances for duplicates, collinearity and zero area are relative to it.
  Vec2 lo = p[0], hi = p[0];
  for (int i = 1; i < count; ++i) {
    lo = lo.cwiseMin(p[static_cast<std::size_t>(i)]);
    hi = hi.cwiseMax(p[static_cast<std::size_t>(i)]);
  }
  const double extent = (hi - lo).maxCoeff();
  if (!(extent > 0.0)) {
    clear(ConvexPolygonStatus::kTooFewPoints);
    return status_;
  }
  const double eps_len = 1e-12 * extent, eps_area = 1e-12 * extent * extent;

  std::sort(p.begin(), p.begin() + count,
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  // Andrew's monotone chain: lower hull left to right, upper hull right to left; a turn that is not strictly
  // counter-clockwise (collinear, duplicate) pops the middle point.
  std::array<Vec2, 2 * kMaxPoints> h;
  int k = 0;
  for (int i = 0; i < count; ++i) {
    const Vec2& q = p[static_cast<std::size_t>(i)];
    while (k >= 2 && cross(h[k - 1] - h[k - 2], q - h[k - 2]) <= eps_area) --k;
    h[static_cast<std::size_t>(k++)] = q;
  }
  for (int i = count - 2, t = k + 1; i >= 0; --i) {
    const Vec2& q = p[static_cast<std::size_t>(i)];
    while (k >= t && cross(h[k - 1] - h[k - 2], q - h[k - 2]) <= eps_area) --k;
    h[static_cast<std::size_t>(k++)] = q;
  }
  const int n = k - 1;  // the last point repeats the first
  if (n < 3) {
    // Distinct points all on one line, or fewer than three distinct points.
    int distinct = 1;
    for (int i = 1; i < count; ++i)
      if ((p[static_cast<std::size_t>(i)] - p[static_cast<std::size_t>(i - 1)]).norm() > eps_len) ++distinct;
    clear(distinct >= 3 ? ConvexPolygonStatus::kZeroArea : ConvexPolygonStatus::kTooFewPoints);
    return status_;
  }

  // Area moments in closed form (the signed triangles (o, vᵢ, vᵢ₊₁) about the first vertex o):
  //   2A = Σ aᵢ, aᵢ = vᵢ × vᵢ₊₁;  ∫x = Σ aᵢ (xᵢ + xᵢ₊₁) / 6;  ∫x² = Σ aᵢ (xᵢ² + xᵢxᵢ₊₁ + xᵢ₊₁²) / 12;
  //   ∫xy = Σ aᵢ (xᵢyᵢ₊₁ + 2xᵢyᵢ + 2xᵢ₊₁yᵢ₊₁ + xᵢ₊₁yᵢ) / 24.
  const Vec2 o = h[0];
  double a2 = 0.0, sx = 0.0, sy = 0.0, ixx = 0.0, iyy = 0.0, ixy = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vec2 u = h[static_cast<std::size_t>(i)] - o, v = h[static_cast<std::size_t>(i + 1)] - o;
    const double a = cross(u, v);
    a2 += a;
    sx += a * (u.x() + v.x());
    sy += a * (u.y() + v.y());
    ixx += a * (u.x() * u.x() + u.x() * v.x() + v.x() * v.x());
    iyy += a * (u.y() * u.y() + u.y() * v.y() + v.y() * v.y());
    ixy += a * (u.x() * v.y() + 2.0 * u.x() * u.y() + 2.0 * v.x() * v.y() + v.x() * u.y());
  }
  const double area = 0.5 * a2;
  if (!(area > eps_area)) {
    clear(ConvexPolygonStatus::kZeroArea);
    return status_;
  }
  const Vec2 c(sx / (3.0 * a2), sy / (3.0 * a2));  // centroid relative to o
  Mat2 x;
  x(0, 0) = ixx / 12.0 - area * c.x() * c.x();
  x(1, 1) = iyy / 12.0 - area * c.y() * c.y();
  x(0, 1) = x(1, 0) = ixy / 24.0 - area * c.x() * c.y();

  status_ = ConvexPolygonStatus::kOk;
  size_ = n;
  for (int i = 0; i < n; ++i) vertices_[static_cast<std::size_t>(i)] = h[static_cast<std::size_t>(i)];
  area_ = area;
  centroid_ = o + c;
  area_matrix_ = x;
  // Eigen-decomposition of the symmetric 2×2 in closed form: λ = m ± r, n₀ at the angle ½ atan2(2 X_xy, X_xx − X_yy).
  const double m = 0.5 * (x(0, 0) + x(1, 1)), r = std::hypot(0.5 * (x(0, 0) - x(1, 1)), x(0, 1));
  const double phi = 0.5 * std::atan2(2.0 * x(0, 1), x(0, 0) - x(1, 1));
  axes_[0] = Vec2(std::cos(phi), std::sin(phi));
  axes_[1] = Vec2(-std::sin(phi), std::cos(phi));
  radii_[0] = std::sqrt(std::max(m + r, 0.0) / area);
  radii_[1] = std::sqrt(std::max(m - r, 0.0) / area);
  return status_;
}

double ConvexPolygon::signedDistance(const Vec2& p) const {
  Vec2 gradient;
  return signedDistance(p, gradient);
}

double ConvexPolygon::signedDistance(const Vec2& p, Vec2& gradient) const {
  gradient.setZero();
  if (!valid() || !p.allFinite()) return -std::numeric_limits<double>::infinity();
  // Inside a convex polygon the distance to the boundary is the least distance to an edge's line; outside, the
  // least distance to an edge segment.
  double inside = std::numeric_limits<double>::infinity(), outside = std::numeric_limits<double>::infinity();
  Vec2 inward = Vec2::Zero(), nearest = p;
  bool is_inside = true;
  for (int i = 0; i < size_; ++i) {
    const Vec2& a = vertices_[static_cast<std::size_t>(i)];
    const Vec2& b = vertices_[static_cast<std::size_t>((i + 1) % size_)];
    const Vec2 e = b - a;
    const double len = e.norm();
    const double d = cross(e, p - a) / len;  // > 0 left of the edge: inside a counter-clockwise polygon
    if (d < 0.0) is_inside = false;
    if (d < inside) {
      inside = d;
      inward = Vec2(-e.y(), e.x()) / len;
    }
    const double t = std::clamp(e.dot(p - a) / (len * len), 0.0, 1.0);
    const Vec2 q = a + t * e;
    const double dist = (q - p).norm();
    if (dist < outside) {
      outside = dist;
      nearest = q;
    }
  }
  if (is_inside) {
    gradient = inward;
    return inside;
  }
  if (outside > 0.0) gradient = (nearest - p) / outside;
  return -outside;
}

Vec2 ConvexPolygon::exitPoint(const Vec2& p, const Vec2& d) const {
  if (!valid() || !p.allFinite()) return p;
  // The boundary point nearest to p is p − dist · ∂dist/∂p, inside (the nearest edge's projection) and outside.
  Vec2 gradient;
  const double dist = signedDistance(p, gradient);
  const Vec2 nearest = p - dist * gradient;
  if (!d.allFinite() || d.squaredNorm() < 1e-18 || dist < 0.0) return nearest;
  // p inside: the ray leaves through the edge with the smallest non-negative t.
  double t_exit = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size_; ++i) {
    const Vec2& a = vertices_[static_cast<std::size_t>(i)];
    const Vec2 e = vertices_[static_cast<std::size_t>((i + 1) % size_)] - a;
    const double den = cross(d, e);
    if (std::abs(den) < 1e-15) continue;
    const double t = cross(a - p, e) / den;  // along the ray
    const double s = cross(a - p, d) / den;  // along the edge
    if (t >= 0.0 && s >= -1e-12 && s <= 1.0 + 1e-12) t_exit = std::min(t_exit, t);
  }
  return std::isfinite(t_exit) ? Vec2(p + t_exit * d) : nearest;
}

}  // namespace poise
