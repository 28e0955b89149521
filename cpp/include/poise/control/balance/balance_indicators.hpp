// Balance indicators computed every tick (logged; used by push recovery).
//
// Capture point (LIPM): ξ = p_com,xy + v_com,xy / ω,  ω = √(g / z_com) with
//   z_com the CoM height above the support plane; its margin is the signed
//   distance from ξ to the support polygon boundary (> 0 inside).
// Energy fall indicator (Foot Tilting §II, after Li et al. 2015): the robot as an
//   inverted pendulum on the pivot p — the support-polygon edge point it is
//   heading to (where the ray from the CoM projection along v_com,xy leaves the
//   polygon; the nearest edge point if the CoM is already outside):
//     r = p_com − p,  I = m diag(r_y²+r_z², r_x²+r_z², r_x²+r_y²)
//     ω = r × v_com / |r|²,  E_k = ½ ωᵀ I ω,  E_p = m g |r| (cos θ₀ − 1)
//   with θ₀ the angle of r from the vertical (E_p = 0 at the potential apex).
//   E = E_k + E_p > 0 predicts a fall over that edge; E < 0 the CoM turns back.
// The support polygon is a ConvexPolygon (poise_kinematics). All functions are RT-safe (no allocation).
#pragma once

#include "poise/common/types.hpp"
#include "poise/kinematics/convex_polygon.hpp"

#include <array>

namespace poise {

/// Corners of a rectangular sole (toe ahead of, heel behind the sole frame
/// origin, ±half_width) placed at p_sole_world with yaw from R_world_sole.
std::array<Vec2, 4> soleCorners(const Vec3& p_sole_world, const Mat3& R_world_sole, double toe, double heel,
                                double half_width);

/// The point of that sole, its edges moved inward by margin [m] (each extent kept ≥ 1 mm), nearest p (world xy
/// [m]): p itself when inside; where the CoP resists a fall toward p most. p not finite: the sole frame's origin. RT-safe.
Vec2 solePointNearest(const Vec3& p_sole_world, const Mat3& R_world_sole, double toe, double heel, double half_width,
                      double margin, const Vec2& p);

/// Signed distance [m] of p (world xy) to the convex hull of two such soles (> 0 inside): the support base a
/// foot at pose b gives with the one at pose a. RT-safe.
double twoSoleHullDistance(const Vec3& p_a, const Mat3& R_a, const Vec3& p_b, const Mat3& R_b, double toe, double heel,
                           double half_width, const Vec2& p);

struct BalanceIndicators {
  Vec2 capture_point{Vec2::Zero()};  ///< [m], world xy
  double capture_point_margin{0.0};  ///< signed distance to the support polygon [m] (> 0 inside)
  Vec3 pivot{Vec3::Zero()};          ///< edge point of the energy indicator [m]
  double kinetic_energy{0.0};        ///< E_k about the pivot [J]
  double potential_energy{0.0};      ///< E_p relative to the apex [J] (≤ 0)
  double energy{0.0};                ///< E = E_k + E_p [J]; > 0 predicts a fall
  bool fall_predicted{false};
};

/// Computes every indicator. ground_z: support plane height [m]. RT-safe.
BalanceIndicators computeBalanceIndicators(double mass, double gravity, const Vec3& p_com, const Vec3& v_com,
                                           const ConvexPolygon& support, double ground_z);

}  // namespace poise
