#include "poise/control/balance/balance_indicators.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace poise {

std::array<Vec2, 4> soleCorners(const Vec3& p_sole_world, const Mat3& R_world_sole, double toe, double heel,
                                double half_width) {
  const Vec2 x = R_world_sole.col(0).head<2>().normalized();
  const Vec2 y(-x.y(), x.x());
  const Vec2 o = p_sole_world.head<2>();
  return {o + toe * x + half_width * y, o - heel * x + half_width * y, o - heel * x - half_width * y,
          o + toe * x - half_width * y};
}

Vec2 solePointNearest(const Vec3& p_sole_world, const Mat3& R_world_sole, double toe, double heel, double half_width,
                      double margin, const Vec2& p) {
  ConvexPolygon sole;
  sole.build(soleCorners(p_sole_world, R_world_sole, std::max(1e-3, toe - margin), std::max(1e-3, heel - margin),
                         std::max(1e-3, half_width - margin)));
  if (!sole.valid() || !p.allFinite()) return p_sole_world.head<2>();
  return sole.contains(p) ? p : sole.exitPoint(p, Vec2::Zero());
}

double twoSoleHullDistance(const Vec3& p_a, const Mat3& R_a, const Vec3& p_b, const Mat3& R_b, double toe, double heel,
                           double half_width, const Vec2& p) {
  std::array<Vec2, 8> corners;
  const auto a = soleCorners(p_a, R_a, toe, heel, half_width);
  const auto b = soleCorners(p_b, R_b, toe, heel, half_width);
  std::copy(a.begin(), a.end(), corners.begin());
  std::copy(b.begin(), b.end(), corners.begin() + 4);
  ConvexPolygon hull;
  hull.build(corners);
  return hull.signedDistance(p);
}

BalanceIndicators computeBalanceIndicators(double mass, double gravity, const Vec3& p_com, const Vec3& v_com,
                                           const ConvexPolygon& support, double ground_z) {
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
