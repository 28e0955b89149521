// Support polygon geometry, capture point and the energy fall indicator
// (checked against a simulated point-mass inverted pendulum).
#define BOOST_TEST_MODULE balance_indicators
#include <boost/test/unit_test.hpp>

#include <cmath>

#include "poise/control/balance/balance_indicators.hpp"

using namespace poise;

namespace {

ConvexPolygon twoFeet() {
  // pa45-like soles 0.22 × 0.10 m at y = ±0.09, ankle at x = 0 (toe 0.14, heel 0.08)
  const auto l = soleCorners(Vec3(0, 0.09, 0), Mat3::Identity(), 0.14, 0.08, 0.05);
  const auto r = soleCorners(Vec3(0, -0.09, 0), Mat3::Identity(), 0.14, 0.08, 0.05);
  Vec2 pts[8];
  for (int i = 0; i < 4; ++i) pts[i] = l[i], pts[4 + i] = r[i];
  ConvexPolygon p;
  p.build(pts, 8);
  return p;
}

/// Does a point-mass inverted pendulum on a pivot (planar, xz) starting at
/// angle θ0 (from vertical) with angular rate w pass over the apex?
bool pendulumPassesApex(double length, double theta0, double w) {
  const double g = 9.81, dt = 1e-5;
  double th = theta0, thd = w;
  for (int i = 0; i < 400000; ++i) {
    const double thdd = g / length * std::sin(th);
    thd += thdd * dt;
    th += thd * dt;
    if (th * theta0 <= 0.0) return true;      // crossed the vertical
    if (thd * w < 0.0 && std::abs(th) > std::abs(theta0)) return false;  // turned back
  }
  return false;
}

}  // namespace

BOOST_AUTO_TEST_CASE(hull_of_two_soles_is_their_convex_rectangle) {
  const ConvexPolygon p = twoFeet();
  BOOST_TEST(p.size() == 4);
  BOOST_TEST(p.signedDistance(Vec2(0.03, 0.0)) == 0.11, boost::test_tools::tolerance(1e-12));  // toe/heel 0.11 away
  BOOST_TEST(p.signedDistance(Vec2(0.0, 0.0)) == 0.08, boost::test_tools::tolerance(1e-12));   // heel edge
  BOOST_TEST(p.signedDistance(Vec2(0.24, 0.0)) == -0.10, boost::test_tools::tolerance(1e-12));
  const Vec2 exit = p.exitPoint(Vec2(0.02, 0.0), Vec2(1.0, 0.0));
  BOOST_TEST(exit.x() == 0.14, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(std::abs(exit.y()) < 1e-12);
  const Vec2 side = p.exitPoint(Vec2(0.02, 0.0), Vec2(0.0, -1.0));
  BOOST_TEST(side.y() == -0.14, boost::test_tools::tolerance(1e-12));
  // outside: nearest boundary point
  const Vec2 near = p.exitPoint(Vec2(0.30, 0.0), Vec2(1.0, 0.0));
  BOOST_TEST(near.x() == 0.14, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(the_hull_keeps_every_vertex_up_to_its_capacity) {
  // A regular 16-gon: every vertex is kept (the capacity is the input count, not a smaller hull size).
  Vec2 ring[ConvexPolygon::kMaxPoints];
  for (int i = 0; i < ConvexPolygon::kMaxPoints; ++i)
    ring[i] = 0.1 * Vec2(std::cos(2.0 * M_PI * i / ConvexPolygon::kMaxPoints), std::sin(2.0 * M_PI * i / ConvexPolygon::kMaxPoints));
  ConvexPolygon p;
  BOOST_TEST((p.build(ring, ConvexPolygon::kMaxPoints) == ConvexPolygonStatus::kOk));
  BOOST_TEST(p.size() == ConvexPolygon::kMaxPoints);
  BOOST_TEST(p.signedDistance(Vec2::Zero()) == 0.1 * std::cos(M_PI / ConvexPolygon::kMaxPoints),
             boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(without_a_support_the_indicators_stay_finite_or_flag_it) {
  // No foot in contact: an invalid polygon; the margin is −∞ (no support), the pivot the CoM's projection.
  const ConvexPolygon none;
  BOOST_TEST(!none.valid());
  BOOST_TEST((none.exitPoint(Vec2(0.1, 0.2), Vec2(1.0, 0.0)) - Vec2(0.1, 0.2)).norm() == 0.0);
  const BalanceIndicators b = computeBalanceIndicators(45.0, 9.81, Vec3(0.1, 0.2, 0.85), Vec3(0.3, 0, 0), none, 0.0);
  BOOST_TEST(std::isinf(b.capture_point_margin));
  BOOST_TEST(b.capture_point_margin < 0.0);
  BOOST_TEST(std::isfinite(b.energy));
}

BOOST_AUTO_TEST_CASE(capture_point_follows_the_lipm_definition) {
  const ConvexPolygon p = twoFeet();
  const Vec3 com(0.02, 0.0, 0.85), v(0.3, -0.1, 0.0);
  const BalanceIndicators b = computeBalanceIndicators(45.0, 9.81, com, v, p, 0.0);
  const double w = std::sqrt(9.81 / 0.85);
  BOOST_TEST(b.capture_point.x() == 0.02 + 0.3 / w, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(b.capture_point.y() == -0.1 / w, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(b.capture_point_margin == p.signedDistance(b.capture_point), boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(energy_indicator_predicts_the_pendulum_outcome) {
  const ConvexPolygon p = twoFeet();
  const double m = 45.0, g = 9.81, h = 0.85;
  // CoM at rest over the support: bounded energy, no fall
  BalanceIndicators rest = computeBalanceIndicators(m, g, Vec3(0.02, 0, h), Vec3::Zero(), p, 0.0);
  BOOST_TEST(rest.energy < 0.0);
  BOOST_TEST(!rest.fall_predicted);
  BOOST_TEST(rest.pivot.x() == -0.08, boost::test_tools::tolerance(1e-9));  // at rest: the nearest edge (heel, 0.10 away)
  // Moving forward: pivot on the toe edge; sweep the speed across the threshold
  // and compare with a simulated point-mass pendulum on that pivot.
  int agree = 0, cases = 0;
  for (double vx = 0.05; vx <= 0.8; vx += 0.05) {
    const Vec3 com(0.02, 0.0, h), v(vx, 0.0, 0.0);
    const BalanceIndicators b = computeBalanceIndicators(m, g, com, v, p, 0.0);
    BOOST_TEST(b.pivot.x() == 0.14, boost::test_tools::tolerance(1e-12));
    const Vec3 r = com - b.pivot;
    const double L = r.norm();
    const double theta0 = std::atan2(r.x(), r.z());          // negative: CoM behind the toe
    const double w = r.cross(v).y() / (L * L);               // pendulum rate about +y
    const bool passes = pendulumPassesApex(L, theta0, w);
    agree += passes == b.fall_predicted;
    ++cases;
  }
  BOOST_TEST(agree == cases);
  // the threshold lies inside the sweep (both outcomes occur)
  BOOST_TEST(computeBalanceIndicators(m, g, Vec3(0.02, 0, h), Vec3(0.05, 0, 0), p, 0.0).fall_predicted == false);
  BOOST_TEST(computeBalanceIndicators(m, g, Vec3(0.02, 0, h), Vec3(0.8, 0, 0), p, 0.0).fall_predicted == true);
}
