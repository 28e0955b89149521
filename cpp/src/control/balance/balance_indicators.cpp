#include "poise/control/balance/balance_indicators.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace poise {

namespace {

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Nearest point to p on segment [a, b].
Vec2 nearestOnSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

}  // namespace

SupportPolygon SupportPolygon::hull(const Vec2* points, int n) {
  SupportPolygon out;
  n = std::min(n, kMaxVertices);
  std::array<Vec2, kMaxVertices> p{};
  for (int i = 0; i < n; ++i) p[i] = points[i];
  // insertion sort by (x, y): n ≤ 8
  for (int i = 1; i < n; ++i) {
    const Vec2 key = p[i];
    int j = i - 1;
    while (j >= 0 && (p[j].x() > key.x() || (p[j].x() == key.x() && p[j].y() > key.y()))) {
      p[j + 1] = p[j];
      --j;
    }
    p[j + 1] = key;
  }
  if (n < 3) {
    for (int i = 0; i < n; ++i) out.vertex[i] = p[i];
    out.size = n;
    return out;
  }
  std::array<Vec2, 2 * kMaxVertices> h{};
  int k = 0;
  for (int i = 0; i < n; ++i) {  // lower hull
    while (k >= 2 && cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = p[i];
  }
  for (int i = n - 2, lo = k + 1; i >= 0; --i) {  // upper hull
    while (k >= lo && cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = p[i];
  }
  out.size = std::min(k - 1, kMaxVertices);
  for (int i = 0; i < out.size; ++i) out.vertex[i] = h[i];
  return out;
}

double SupportPolygon::signedDistance(const Vec2& p) const {
  if (size == 0) return -std::numeric_limits<double>::infinity();
  double nearest = std::numeric_limits<double>::infinity();
  bool inside = size >= 3;
  for (int i = 0; i < size; ++i) {
    const Vec2& a = vertex[i];
    const Vec2& b = vertex[(i + 1) % size];
    nearest = std::min(nearest, (p - nearestOnSegment(p, a, b)).norm());
    if (size >= 3 && cross2(b - a, p - a) < 0.0) inside = false;  // right of a CCW edge
  }
  return inside ? nearest : -nearest;
}

Vec2 SupportPolygon::exitPoint(const Vec2& p, const Vec2& d) const {
  Vec2 nearest = size > 0 ? vertex[0] : p;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size; ++i) {
    const Vec2 q = nearestOnSegment(p, vertex[i], vertex[(i + 1) % size]);
    const double dist = (p - q).norm();
    if (dist < best) {
      best = dist;
      nearest = q;
    }
  }
  if (size < 3 || d.squaredNorm() < 1e-18 || signedDistance(p) < 0.0) return nearest;
  // p inside: the ray leaves through the edge with the smallest positive t.
  double t_exit = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size; ++i) {
    const Vec2& a = vertex[i];
    const Vec2 e = vertex[(i + 1) % size] - a;
    const double den = cross2(d, e);
    if (std::abs(den) < 1e-15) continue;
    const double t = cross2(a - p, e) / den;   // along the ray
    const double s = cross2(a - p, d) / den;   // along the edge
    if (t >= 0.0 && s >= -1e-12 && s <= 1.0 + 1e-12) t_exit = std::min(t_exit, t);
  }
  return std::isfinite(t_exit) ? Vec2(p + t_exit * d) : nearest;
}

std::array<Vec2, 4> soleCorners(const Vec3& p_sole_world, const Mat3& R_world_sole, double toe, double heel,
                                double half_width) {
  const Vec2 x = R_world_sole.col(0).head<2>().normalized();
  const Vec2 y(-x.y(), x.x());
  const Vec2 o = p_sole_world.head<2>();
  return {o + toe * x + half_width * y, o - heel * x + half_width * y, o - heel * x - half_width * y,
          o + toe * x - half_width * y};
}

BalanceIndicators computeBalanceIndicators(double mass, double gravity, const Vec3& p_com, const Vec3& v_com,
                                           const SupportPolygon& support, double ground_z) {
  BalanceIndicators out;
  const double height = std::max(p_com.z() - ground_z, 1e-3);
  const double omega = std::sqrt(gravity / height);
  out.capture_point = p_com.head<2>() + v_com.head<2>() / omega;
  out.capture_point_margin = support.signedDistance(out.capture_point);

  const Vec2 pivot_xy = support.exitPoint(p_com.head<2>(), v_com.head<2>());
  out.pivot = Vec3(pivot_xy.x(), pivot_xy.y(), ground_z);
  const Vec3 r = p_com - out.pivot;
  const double r2 = r.squaredNorm();
  if (r2 < 1e-12) return out;
  const Vec3 w = r.cross(v_com) / r2;
  const Vec3 I(r.y() * r.y() + r.z() * r.z(), r.x() * r.x() + r.z() * r.z(), r.x() * r.x() + r.y() * r.y());
  out.kinetic_energy = 0.5 * mass * (w.array() * w.array() * I.array()).sum();
  const double norm_r = std::sqrt(r2);
  const double cos_theta0 = r.z() / norm_r;
  out.potential_energy = mass * gravity * norm_r * (cos_theta0 - 1.0);
  out.energy = out.kinetic_energy + out.potential_energy;
  out.fall_predicted = out.energy > 0.0;
  return out;
}

}  // namespace poise
