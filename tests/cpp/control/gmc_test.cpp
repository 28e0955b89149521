// Global Motion Control on the global forcing space ("Global Motion Control and Support Base Planning"):
// the support base's hull, area matrix and axes (eq. 14), eq. 12's ZMP of a global forcing, the GMC PD law
// (eqs. 2–4) with its split along a tilted effective gravity, the global state helpers (eq. 1, principal axes),
// the potentials V_GS, V_SB, V_G, their gradients and their minimum, the jerk-level solution (eqs. 9–11), no
// allocation per tick, and the configurations' ranges naming the field.
#define BOOST_TEST_MODULE gmc
#include <boost/test/unit_test.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "poise/control/gmc/forcing_zmp.hpp"
#include "poise/control/gmc/global_motion_control.hpp"
#include "poise/control/gmc/global_state.hpp"
#include "poise/control/gmc/gmc_pd_law.hpp"
#include "poise/control/gmc/gmc_potential.hpp"
#include "poise/control/gmc/jerk_level_solver.hpp"
#include "poise/control/gmc/jerk_solution.hpp"
#include "poise/control/gmc/support_base.hpp"
#include "support/allocation_counter.hpp"
#include "support/validation.hpp"

using namespace poise;
using namespace poise::gmc;

namespace poise::gmc {
std::ostream& operator<<(std::ostream& os, GmcStatus s) { return os << toString(s); }
}  // namespace poise::gmc

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The corners of an a × b sole centred at c, turned by yaw about c.
std::array<Vec2, 4> sole(const Vec2& c, double a, double b, double yaw = 0.0) {
  const Eigen::Rotation2Dd r(yaw);
  return {c + r * Vec2(-a / 2, -b / 2), c + r * Vec2(a / 2, -b / 2), c + r * Vec2(a / 2, b / 2),
          c + r * Vec2(-a / 2, b / 2)};
}

// An axis equal up to sign.
bool sameAxis(const Vec2& u, const Vec2& v, double tol) { return std::min((u - v).norm(), (u + v).norm()) < tol; }

// Shoelace area and midpoint-rule area matrix of a counter-clockwise convex polygon, computed here without
// SupportBase (an independent check of its closed forms).
double shoelace(const std::vector<Vec2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}
bool insideConvex(const std::vector<Vec2>& p, const Vec2& q) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 e = p[(i + 1) % p.size()] - p[i], d = q - p[i];
    if (e.x() * d.y() - e.y() * d.x() < 0.0) return false;
  }
  return true;
}
void gridMoments(const std::vector<Vec2>& p, int n, double& area, Vec2& centroid, Mat2& x) {
  Vec2 lo = p[0], hi = p[0];
  for (const Vec2& v : p) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Vec2 step = (hi - lo) / n;
  const double da = step.x() * step.y();
  area = 0.0;
  Vec2 s = Vec2::Zero();
  Mat2 m = Mat2::Zero();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec2 q = lo + Vec2((i + 0.5) * step.x(), (j + 0.5) * step.y());
      if (!insideConvex(p, q)) continue;
      area += da;
      s += da * q;
      m += da * q * q.transpose();
    }
  centroid = s / area;
  x = m - area * centroid * centroid.transpose();
}

// A 60 kg robot, CM 0.8 m above the ground at (0.02, -0.01, 0.8).
const GlobalBody kBody{60.0, 9.81};
constexpr double kCmHeight = 0.8;
const Vec3 kCm(0.02, -0.01, 0.8);

// Two 0.22 × 0.1 soles 0.2 m apart, the left one 0.06 m ahead: 8 corners.
SupportBase twoFeet() {
  std::array<Vec2, 8> pts;
  const auto right = sole(Vec2(0.0, -0.1), 0.22, 0.1), left = sole(Vec2(0.06, 0.1), 0.22, 0.1);
  for (int i = 0; i < 4; ++i) {
    pts[static_cast<std::size_t>(i)] = right[static_cast<std::size_t>(i)];
    pts[static_cast<std::size_t>(4 + i)] = left[static_cast<std::size_t>(i)];
  }
  SupportBase sb;
  sb.build(pts);
  return sb;
}

// f = (τ, F).
Vec6 forcing(const Vec3& tau, const Vec3& force) {
  Vec6 f;
  f << tau, force;
  return f;
}

Vec6 centralDifference(const std::function<double(const Vec6&)>& v, const Vec6& f) {
  Vec6 g;
  for (int i = 0; i < 6; ++i) {
    const double h = 1e-4 * (1.0 + std::abs(f[i]));
    Vec6 a = f, b = f;
    a[i] += h;
    b[i] -= h;
    g[i] = (v(a) - v(b)) / (2.0 * h);
  }
  return g;
}

// V_SB's bias alone unless edge_weight > 0 (the soft bound).
GmcPotential potentialWithFeet(double support_weight = 1.0, double edge_weight = 0.0) {
  GmcPotentialConfig c;
  c.support_weight = support_weight;
  c.edge_weight = edge_weight;
  GmcPotential v(c, kBody, kCmHeight);
  v.setState(kCm, 0.0);
  v.setSupportBase(twoFeet());
  // A desired forcing whose ZMP is off the centroid: pushing forward and rolling.
  v.setDesired(forcing(Vec3(4.0, -6.0, 1.5), Vec3(40.0, -25.0, 30.0)));
  return v;
}

}  // namespace

// ---------------------------------------------------------------------------------------------- support base

BOOST_AUTO_TEST_CASE(rectangle_area_matrix_is_a_squared_b_squared_over_twelve_along_its_sides) {
  const double a = 0.3, b = 0.1;
  const Vec2 c(1.0, -0.5);
  const auto corners = sole(c, a, b);
  // The corners, an interior point, a duplicate corner and a point on an edge: the hull is the 4 corners.
  const std::array<Vec2, 7> pts{corners[2], c, corners[0], corners[1], corners[0], Vec2(c.x(), c.y() - b / 2),
                                corners[3]};
  SupportBase sb;
  BOOST_TEST((sb.build(pts) == SupportBaseStatus::kOk));
  BOOST_TEST(sb.size() == 4);
  const double area = a * b;
  BOOST_TEST(std::abs(sb.area() - area) < 1e-15);
  BOOST_TEST((sb.innermost() - c).norm() < 1e-14);
  Mat2 expected = Mat2::Zero();
  expected(0, 0) = area * a * a / 12.0;
  expected(1, 1) = area * b * b / 12.0;
  BOOST_TEST((sb.areaMatrix() - expected).norm() < 1e-15);
  BOOST_TEST(sameAxis(sb.axis(0), Vec2::UnitX(), 1e-12));  // the longer side: the larger eigenvalue
  BOOST_TEST(sameAxis(sb.axis(1), Vec2::UnitY(), 1e-12));
  BOOST_TEST(std::abs(sb.radius(0) - a / std::sqrt(12.0)) < 1e-14);
  BOOST_TEST(std::abs(sb.radius(1) - b / std::sqrt(12.0)) < 1e-14);
  // Counter-clockwise vertices.
  std::vector<Vec2> hull;
  for (int i = 0; i < sb.size(); ++i) hull.push_back(sb.vertex(i));
  BOOST_TEST(shoelace(hull) > 0.0);
}

BOOST_AUTO_TEST_CASE(a_rotated_rectangles_axes_and_area_matrix_rotate_with_it) {
  const double a = 0.25, b = 0.12, yaw = 0.5236;  // 30°
  const Vec2 c(-0.2, 0.3);
  SupportBase sb;
  BOOST_TEST((sb.build(sole(c, a, b, yaw)) == SupportBaseStatus::kOk));
  const Mat2 r = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  Mat2 x0 = Mat2::Zero();
  x0(0, 0) = a * b * a * a / 12.0;
  x0(1, 1) = a * b * b * b / 12.0;
  BOOST_TEST((sb.areaMatrix() - r * x0 * r.transpose()).norm() < 1e-15);
  BOOST_TEST((sb.innermost() - c).norm() < 1e-14);
  BOOST_TEST(sameAxis(sb.axis(0), r.col(0), 1e-12));
  BOOST_TEST(sameAxis(sb.axis(1), r.col(1), 1e-12));
  BOOST_TEST(std::abs(sb.axis(0).dot(sb.axis(1))) < 1e-15);
  BOOST_TEST(sb.axis(0).x() * sb.axis(1).y() - sb.axis(0).y() * sb.axis(1).x() > 0.0);  // right-handed
  // Each axis is an eigenvector: X nᵢ = A σᵢ² nᵢ.
  for (int i = 0; i < 2; ++i)
    BOOST_TEST((sb.areaMatrix() * sb.axis(i) - sb.area() * sb.radius(i) * sb.radius(i) * sb.axis(i)).norm() < 1e-15);
}

BOOST_AUTO_TEST_CASE(the_hull_of_two_feet_is_their_convex_envelope) {
  const SupportBase sb = twoFeet();
  BOOST_TEST(sb.valid());
  // Right sole x ∈ [−0.11, 0.11], y ∈ [−0.15, −0.05]; left x ∈ [−0.05, 0.17], y ∈ [0.05, 0.15]. The inner corners
  // (0.11, −0.05) and (−0.05, 0.05) fall inside; the hull is the other six, counter-clockwise.
  const std::vector<Vec2> expected{Vec2(-0.11, -0.15), Vec2(0.11, -0.15), Vec2(0.17, 0.05),
                                   Vec2(0.17, 0.15),   Vec2(-0.05, 0.15), Vec2(-0.11, -0.05)};
  BOOST_TEST_REQUIRE(sb.size() == 6);
  int start = 0;
  for (int i = 0; i < 6; ++i)
    if ((sb.vertex(i) - expected[0]).norm() < 1e-12) start = i;
  for (int i = 0; i < 6; ++i) BOOST_TEST((sb.vertex((start + i) % 6) - expected[static_cast<std::size_t>(i)]).norm() < 1e-12);
  BOOST_TEST(std::abs(sb.area() - shoelace(expected)) < 1e-15);
  // The closed forms against a 1500 × 1500 midpoint rule.
  double area;
  Vec2 centroid;
  Mat2 x;
  gridMoments(expected, 1500, area, centroid, x);
  BOOST_TEST(std::abs(sb.area() - area) < 1e-3 * area);
  BOOST_TEST((sb.innermost() - centroid).norm() < 1e-4);
  BOOST_TEST((sb.areaMatrix() - x).norm() < 2e-3 * x.norm());
  // The signed distance: the centroid is inside, the inner corners are inside, a point beyond a corner is
  // its Euclidean distance outside.
  BOOST_TEST(sb.signedDistance(sb.innermost()) > 0.05);
  BOOST_TEST(sb.contains(Vec2(0.11, -0.05)));
  BOOST_TEST(std::abs(sb.signedDistance(Vec2(0.20, 0.19)) + std::hypot(0.03, 0.04)) < 1e-14);
  BOOST_TEST(std::abs(sb.signedDistance(Vec2(0.0, -0.16)) + 0.01) < 1e-14);   // below the right sole's edge
  BOOST_TEST(std::abs(sb.signedDistance(Vec2(0.0, -0.14)) - 0.01) < 1e-14);   // just inside it
}

BOOST_AUTO_TEST_CASE(the_hull_of_random_points_is_convex_holds_them_all_and_has_their_moments) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int k = 0; k < 30; ++k) {
    std::array<Vec2, SupportBase::kMaxPoints> pts;
    for (Vec2& p : pts) p = Vec2(u(rng), 0.5 * u(rng));
    SupportBase sb;
    BOOST_TEST_REQUIRE((sb.build(pts) == SupportBaseStatus::kOk));
    std::vector<Vec2> hull;
    for (int i = 0; i < sb.size(); ++i) hull.push_back(sb.vertex(i));
    for (std::size_t i = 0; i < hull.size(); ++i) {
      // Strictly convex, counter-clockwise: every turn is to the left.
      const Vec2 a = hull[i], b = hull[(i + 1) % hull.size()], c = hull[(i + 2) % hull.size()];
      BOOST_TEST((b - a).x() * (c - b).y() - (b - a).y() * (c - b).x() > 0.0);
      // Every vertex is an input point.
      bool found = false;
      for (const Vec2& p : pts) found = found || (p - a).norm() == 0.0;
      BOOST_TEST(found);
    }
    for (const Vec2& p : pts) BOOST_TEST(sb.signedDistance(p) > -1e-15);  // all inside or on the boundary
    double area;
    Vec2 centroid;
    Mat2 x;
    gridMoments(hull, 800, area, centroid, x);
    BOOST_TEST(std::abs(sb.area() - shoelace(hull)) < 1e-15);
    BOOST_TEST(std::abs(sb.area() - area) < 5e-3 * area);
    BOOST_TEST((sb.innermost() - centroid).norm() < 1e-3);
    BOOST_TEST((sb.areaMatrix() - x).norm() < 1e-2 * x.norm());
  }
}

BOOST_AUTO_TEST_CASE(a_degenerate_support_base_reports_a_status_and_no_nan) {
  SupportBase sb;
  const std::array<Vec2, 2> two{Vec2(0, 0), Vec2(1, 0)};
  BOOST_TEST((sb.build(two) == SupportBaseStatus::kTooFewPoints));
  const std::array<Vec2, 4> same{Vec2(0.1, 0.2), Vec2(0.1, 0.2), Vec2(0.3, 0.2), Vec2(0.3, 0.2)};
  BOOST_TEST((sb.build(same) == SupportBaseStatus::kTooFewPoints));
  const std::array<Vec2, 4> line{Vec2(0, 0), Vec2(0.1, 0.1), Vec2(0.3, 0.3), Vec2(0.2, 0.2)};
  BOOST_TEST((sb.build(line) == SupportBaseStatus::kZeroArea));
  const std::array<Vec2, 3> nan{Vec2(0, 0), Vec2(kNaN, 0.1), Vec2(0.3, 0)};
  BOOST_TEST((sb.build(nan) == SupportBaseStatus::kNonFinite));
  std::array<Vec2, SupportBase::kMaxPoints + 1> many;
  for (std::size_t i = 0; i < many.size(); ++i) many[i] = Vec2(std::cos(0.3 * i), std::sin(0.3 * i));
  BOOST_TEST((sb.build(many) == SupportBaseStatus::kTooManyPoints));
  BOOST_TEST(!sb.valid());
  BOOST_TEST(sb.size() == 0);
  BOOST_TEST(sb.area() == 0.0);
  BOOST_TEST(sb.innermost().allFinite());
  BOOST_TEST(sb.areaMatrix().allFinite());
  BOOST_TEST((sb.axis(0).allFinite() && sb.axis(1).allFinite()));
  BOOST_TEST(sb.radius(0) == 0.0);
  BOOST_TEST(!sb.contains(Vec2::Zero()));
}

// ------------------------------------------------------------------------------------------------- eq. 12

BOOST_AUTO_TEST_CASE(the_zmp_of_a_global_forcing_is_eq_12) {
  const GlobalBody body{50.0, 9.81};
  const Vec3 r_cm(0.1, -0.2, 0.9);
  const double ground = 0.1;  // h = 0.8
  const Vec6 f = forcing(Vec3(3.0, -4.0, 1.0), Vec3(20.0, -10.0, 30.0));
  const ForcingZmp z = forcingZmp(body, r_cm, ground, f);
  BOOST_TEST_REQUIRE(z.valid);
  const double d = 30.0 + 50.0 * 9.81;  // 520.5 N
  BOOST_TEST(std::abs(z.load - d) < 1e-12);
  BOOST_TEST(std::abs(z.zmp.x() - (0.1 - 20.0 * 0.8 / d + 4.0 / d)) < 1e-15);
  BOOST_TEST(std::abs(z.zmp.y() - (-0.2 + 10.0 * 0.8 / d + 3.0 / d)) < 1e-15);
  // Physically: a ground reaction R = F + M g e_z through the ZMP on the ground, with a free moment about the
  // vertical only, has the moment τ about the CM in x and y.
  const Vec3 p(z.zmp.x(), z.zmp.y(), ground);
  const Vec3 reaction = f.segment<3>(kForce) + body.mass * body.gravity * Vec3::UnitZ();
  const Vec3 moment = (p - r_cm).cross(reaction);
  BOOST_TEST(std::abs(moment.x() - f[kTorque + 0]) < 1e-12);
  BOOST_TEST(std::abs(moment.y() - f[kTorque + 1]) < 1e-12);
  // The Jacobian against central differences.
  for (int i = 0; i < 6; ++i) {
    Vec6 a = f, b = f;
    a[i] += 1e-3;
    b[i] -= 1e-3;
    const Vec2 fd = (forcingZmp(body, r_cm, ground, a).zmp - forcingZmp(body, r_cm, ground, b).zmp) / 2e-3;
    BOOST_TEST((fd - z.jacobian.col(i)).norm() < 1e-9);
  }
  // No ground reaction: no ZMP, the CM's projection, nothing NaN.
  Vec6 lifted = f;
  lifted[kForce + 2] = -body.mass * body.gravity;
  const ForcingZmp none = forcingZmp(body, r_cm, ground, lifted);
  BOOST_TEST(!none.valid);
  BOOST_TEST((none.zmp - r_cm.head<2>()).norm() == 0.0);
  lifted[kForce + 2] = -2.0 * body.mass * body.gravity;
  BOOST_TEST(!forcingZmp(body, r_cm, ground, lifted).valid);
  Vec6 bad = f;
  bad[0] = kNaN;
  BOOST_TEST(!forcingZmp(body, r_cm, ground, bad).valid);
  BOOST_TEST(forcingZmp(body, r_cm, ground, bad).zmp.allFinite());
}

// ---------------------------------------------------------------------------------------------- GMC PD law

namespace {
GmcPdConfig distinctGains() {
  GmcPdConfig c;
  c.rotation_horizontal_frequency = 1.5;
  c.rotation_horizontal_damping = 0.7;
  c.rotation_vertical_frequency = 0.5;
  c.rotation_vertical_damping = 1.2;
  c.translation_horizontal_frequency = 1.0;
  c.translation_horizontal_damping = 0.9;
  c.translation_vertical_frequency = 3.0;
  c.translation_vertical_damping = 0.6;
  return c;
}
}  // namespace

BOOST_AUTO_TEST_CASE(the_pd_law_upright_is_eqs_2b_3_4_by_hand) {
  const GmcPdConfig c = distinctGains();
  const GmcPdLaw law(c, kBody, kCmHeight);
  const double w0 = std::sqrt(9.81 / 0.8);
  BOOST_TEST(std::abs(law.pendulumFrequency() - w0) < 1e-15);
  GlobalState s;
  s.cm = Vec3(0.05, -0.02, 0.78);
  s.momentum = Vec3(3.0, 1.0, -0.5);
  s.spin = Vec3(0.4, -0.3, 0.2);
  s.excursion = Vec3(0.02, 0.01, -0.05);
  s.inertia = Vec3(8.0, 7.0, 2.0).asDiagonal();
  GlobalTargets t;
  t.cm = Vec3(0.0, 0.0, 0.8);
  t.momentum = Vec3(2.0, 0.0, 0.0);
  t.momentum_rate = Vec3::Zero();
  t.excursion = Vec3(0.3, -0.3, 0.01);  // the horizontal part is ignored (eq. 4)
  t.spin = Vec3(5.0, 5.0, 0.1);         // the horizontal part is ignored (eq. 4)
  t.spin_rate = Vec3(9.0, 9.0, 0.3);    // the horizontal part is ignored (eq. 4)
  const GmcPdOutput out = law.compute(s, t);
  BOOST_TEST((out.status == GmcPdStatus::kOk));
  BOOST_TEST((out.vertical - Vec3::UnitZ()).norm() < 1e-15);
  const double wrh = 1.5 * w0, wrv = 0.5 * w0, wth = 1.0 * w0, wtv = 3.0 * w0;
  const Vec3 tau = out.forcing.segment<3>(kTorque), force = out.forcing.segment<3>(kForce);
  BOOST_TEST(std::abs(tau.x() - (-wrh * wrh * 8.0 * 0.02 - 2 * 0.7 * wrh * 0.4)) < 1e-12);
  BOOST_TEST(std::abs(tau.y() - (-wrh * wrh * 7.0 * 0.01 - 2 * 0.7 * wrh * -0.3)) < 1e-12);
  BOOST_TEST(std::abs(tau.z() - (0.3 - wrv * wrv * 2.0 * (-0.05 - 0.01) - 2 * 1.2 * wrv * (0.2 - 0.1))) < 1e-12);
  BOOST_TEST(std::abs(force.x() - (-60.0 * wth * wth * 0.05 - 2 * 0.9 * wth * (3.0 - 2.0))) < 1e-12);
  BOOST_TEST(std::abs(force.y() - (-60.0 * wth * wth * -0.02 - 2 * 0.9 * wth * 1.0)) < 1e-12);
  BOOST_TEST(std::abs(force.z() - (-60.0 * wtv * wtv * -0.02 - 2 * 0.6 * wtv * -0.5)) < 1e-12);

  // The defaults from the robot: c = M g / h, d = 2 √(g / h); a = I g / h, b = 2 √(g / h).
  const GmcPdLaw defaults(GmcPdConfig{}, kBody, kCmHeight);
  GlobalState d;
  d.cm = Vec3(0.01, 0.0, 0.8);
  d.momentum = Vec3(0.0, 0.6, 0.0);
  d.excursion = Vec3(0.0, 0.02, 0.0);
  d.inertia = Vec3(8.0, 7.0, 2.0).asDiagonal();
  const Vec6 fd = defaults.compute(d, GlobalTargets{}).forcing;
  BOOST_TEST(std::abs(fd[kForce + 0] - (-60.0 * 9.81 / 0.8 * 0.01)) < 1e-12);
  BOOST_TEST(std::abs(fd[kForce + 1] - (-2.0 * w0 * 0.6)) < 1e-12);
  BOOST_TEST(std::abs(fd[kTorque + 1] - (-7.0 * 9.81 / 0.8 * 0.02)) < 1e-12);
}

BOOST_AUTO_TEST_CASE(the_pd_law_splits_along_a_tilted_effective_gravity) {
  const GmcPdConfig c = distinctGains();
  const GmcPdLaw law(c, kBody, kCmHeight);
  const double w0 = law.pendulumFrequency(), m = kBody.mass, g = kBody.gravity;
  GlobalState s;
  s.cm = Vec3(0.1, 0.0, 0.8);
  s.excursion = Vec3(0.1, 0.0, 0.0);
  s.inertia = 5.0 * Mat3::Identity();
  GlobalTargets t;
  t.cm = Vec3(0.0, 0.0, 0.8);
  t.momentum_rate = Vec3(m * g, 0.0, 0.0);  // accelerate forward at g: g_eff = (−g, 0, −g)
  const GmcPdOutput out = law.compute(s, t);
  BOOST_TEST((out.status == GmcPdStatus::kOk));
  const Vec3 up = Vec3(1.0, 0.0, 1.0) / std::sqrt(2.0);
  BOOST_TEST((out.vertical - up).norm() < 1e-15);
  // θ = (0.1, 0, 0): vertical part (0.05, 0, 0.05), horizontal part (0.05, 0, −0.05); the same for Δr.
  const Vec3 ver(0.05, 0.0, 0.05), hor(0.05, 0.0, -0.05);
  const double wrh = 1.5 * w0, wrv = 0.5 * w0, wth = 1.0 * w0, wtv = 3.0 * w0;
  const Vec3 tau = -5.0 * (wrh * wrh * hor + wrv * wrv * ver);
  const Vec3 force = t.momentum_rate - m * (wth * wth * hor + wtv * wtv * ver);
  BOOST_TEST((out.forcing.segment<3>(kTorque) - tau).norm() < 1e-12);
  BOOST_TEST((out.forcing.segment<3>(kForce) - force).norm() < 1e-11);
  // Upright the same excursion would be all horizontal: the split matters.
  GlobalTargets upright = t;
  upright.momentum_rate.setZero();
  BOOST_TEST((law.compute(s, upright).forcing.segment<3>(kTorque) - tau).norm() > 1.0);
  // A steady wind pushing forward with M g tilts the effective gravity the same way (Fig. 1b).
  const GmcPdOutput wind = law.compute(s, upright, Vec3(m * g, 0.0, 0.0));
  BOOST_TEST((wind.vertical - up).norm() < 1e-15);
  BOOST_TEST((wind.forcing.segment<3>(kTorque) - tau).norm() < 1e-12);
  // A free-fall target has no effective gravity: the world vertical, a status, nothing NaN.
  GlobalTargets fall = upright;
  fall.momentum_rate = Vec3(0.0, 0.0, -m * g);
  const GmcPdOutput falling = law.compute(s, fall);
  BOOST_TEST((falling.status == GmcPdStatus::kNoEffectiveGravity));
  BOOST_TEST((falling.vertical - Vec3::UnitZ()).norm() == 0.0);
  BOOST_TEST(falling.forcing.allFinite());
  // A non-finite input: zero forcing and a status.
  GlobalState broken = s;
  broken.spin.x() = kNaN;
  const GmcPdOutput none = law.compute(broken, t);
  BOOST_TEST((none.status == GmcPdStatus::kNonFinite));
  BOOST_TEST(none.forcing.isZero(0.0));
}

// ---------------------------------------------------------------------------------------------- global state

BOOST_AUTO_TEST_CASE(angular_velocity_and_excursion_are_eq_1) {
  Mat3 inertia;
  inertia << 8.0, 0.5, -0.2, 0.5, 7.0, 0.1, -0.2, 0.1, 2.0;
  const Vec3 omega_true(0.3, -0.2, 1.1);
  Vec3 omega = Vec3::Zero();
  BOOST_TEST(wholeBodyAngularVelocity(inertia, inertia * omega_true, omega));
  BOOST_TEST((omega - omega_true).norm() < 1e-14);
  Mat3 singular = inertia;
  singular.row(2).setZero();
  singular.col(2).setZero();
  Vec3 kept(1.0, 2.0, 3.0);
  BOOST_TEST(!wholeBodyAngularVelocity(singular, Vec3::Ones(), kept));
  BOOST_TEST((kept - Vec3(1.0, 2.0, 3.0)).norm() == 0.0);

  // ω = a t: the trapezoid integrates it exactly, θ = a t² / 2 (+ the constant at reset).
  AngularExcursion ex;
  const Vec3 theta0(0.01, 0.0, -0.02), a(0.5, -1.0, 2.0);
  ex.reset(theta0);
  const double dt = 0.001;
  for (int k = 0; k <= 1000; ++k) ex.update(a * (k * dt), dt);
  // The first tick after reset takes its own rate (zero here), then 1000 trapezoids up to t = 1 s.
  BOOST_TEST((ex.value() - (theta0 + 0.5 * a)).norm() < 1e-12);
  const Vec3 before = ex.value();
  BOOST_TEST(!ex.update(Vec3(kNaN, 0, 0), dt));
  BOOST_TEST(!ex.update(Vec3::Ones(), 0.0));
  BOOST_TEST((ex.value() - before).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(principal_axes_follow_a_rotating_inertia_without_flipping) {
  const Mat3 i0 = Vec3(2.0, 5.0, 9.0).asDiagonal();
  const Vec3 axis = Vec3(1.0, 2.0, 3.0).normalized();
  PrincipalAxes pa;
  BOOST_TEST_REQUIRE(pa.reset(i0));
  Mat3 prev = pa.axes();
  Mat3 raw_prev = Eigen::SelfAdjointEigenSolver<Mat3>(i0).eigenvectors();
  int raw_flips = 0;
  const int steps = 500;
  const double total = 2.6;  // < π: the rotation vector does not wrap
  for (int k = 1; k <= steps; ++k) {
    const Eigen::AngleAxisd rot(total * k / steps, axis);
    const Mat3 r = rot.toRotationMatrix();
    const Mat3 inertia = r * i0 * r.transpose();
    BOOST_TEST_REQUIRE(pa.update(inertia));
    const Mat3& e = pa.axes();
    for (int c = 0; c < 3; ++c) BOOST_TEST(e.col(c).dot(prev.col(c)) > 0.99);
    BOOST_TEST(std::abs(e.determinant() - 1.0) < 1e-12);
    // The axes rotate with the body: R_principal R_refᵀ = R, so the principal angles are its rotation vector.
    BOOST_TEST((pa.angles() - rot.angle() * rot.axis()).norm() < 1e-9);
    BOOST_TEST((pa.moments() - Vec3(2.0, 5.0, 9.0)).norm() < 1e-12);
    const Mat3 raw = Eigen::SelfAdjointEigenSolver<Mat3>(inertia).eigenvectors();
    for (int c = 0; c < 3; ++c)
      if (raw.col(c).dot(raw_prev.col(c)) < 0.0) ++raw_flips;
    raw_prev = raw;
    prev = e;
  }
  // The eigen-solver's own signs do flip along the way: the continuity above is the class's doing.
  BOOST_TEST(raw_flips > 0);
  Mat3 bad = i0;
  bad(0, 1) = kNaN;
  BOOST_TEST(!pa.update(bad));
  BOOST_TEST(pa.angles().allFinite());
}

// --------------------------------------------------------------------------------------------- potentials

BOOST_AUTO_TEST_CASE(the_support_potential_is_zero_only_at_the_innermost_point) {
  GmcPotential v = potentialWithFeet(2.0);
  const SupportBase sb = twoFeet();
  const double weight = kBody.mass * kBody.gravity, h = kCm.z();
  // F_x, F_y that put the ZMP at r*: x_zmp = x_CM − F_x h / D ⇒ F_x = (x_CM − x*) D / h (τ_x = τ_y = 0).
  const double fz = 25.0, d = fz + weight;
  const Vec2 star = sb.innermost();
  const Vec6 at_star = forcing(Vec3(0.0, 0.0, 3.0), Vec3((kCm.x() - star.x()) * d / h, (kCm.y() - star.y()) * d / h, fz));
  BOOST_TEST((v.zmp(at_star).zmp - star).norm() < 1e-15);
  BOOST_TEST(v.supportBase(at_star) < 1e-28);
  BOOST_TEST(v.supportBaseGradient(at_star).norm() < 1e-12);
  // One radius of gyration along an axis: V_SB = w_SB. (A moment τ_x moves y_zmp by τ_x / D.)
  for (int i = 0; i < 2; ++i) {
    const Vec2 shift = sb.radius(i) * sb.axis(i);
    Vec6 f = at_star;
    f[kTorque + 0] += shift.y() * d;
    f[kTorque + 1] -= shift.x() * d;
    BOOST_TEST((v.zmp(f).zmp - (star + shift)).norm() < 1e-14);
    BOOST_TEST(std::abs(v.supportBase(f) - 2.0) < 1e-12);
  }
  // Positive elsewhere; a gradient step decreases it.
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const Vec6 f = at_star + forcing(Vec3(n(rng), n(rng), n(rng)) * 5.0, Vec3(n(rng), n(rng), n(rng)) * 40.0);
    const double value = v.supportBase(f);
    BOOST_TEST(value > 0.0);
    const Vec6 g = v.supportBaseGradient(f);
    const Vec6 stepped = f - 1e-3 * value / g.squaredNorm() * g;
    BOOST_TEST(v.supportBase(stepped) < value);
  }
  // No ZMP: +∞ (no ground reaction), and no support base: 0.
  BOOST_TEST(std::isinf(v.supportBase(forcing(Vec3::Zero(), Vec3(0.0, 0.0, -weight)))));
  v.setSupportBase(SupportBase{});
  BOOST_TEST(v.supportBase(forcing(Vec3(1, 2, 3), Vec3(4, 5, 6))) == 0.0);
}

BOOST_AUTO_TEST_CASE(a_descent_step_of_the_support_potential_moves_the_zmp_toward_the_centre) {
  // On a square support base S is isotropic, so the ZMP's first-order motion −η G Gᵀ S e has a positive
  // component toward r*.
  GmcPotentialConfig c;
  c.support_weight = 1.0;  // the bias alone
  c.edge_weight = 0.0;
  GmcPotential v(c, kBody, kCmHeight);
  v.setState(kCm, 0.0);
  SupportBase square;
  square.build(sole(Vec2(0.05, 0.0), 0.3, 0.3));
  v.setSupportBase(square);
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const Vec6 f = forcing(Vec3(n(rng), n(rng), n(rng)) * 10.0, Vec3(n(rng), n(rng), n(rng)) * 60.0);
    const Vec2 zmp = v.zmp(f).zmp, to_centre = square.innermost() - zmp;
    const Vec6 g = v.supportBaseGradient(f);
    const Vec2 moved = v.zmp(f - 1e-4 * v.supportBase(f) / g.squaredNorm() * g).zmp;
    BOOST_TEST((moved - zmp).dot(to_centre) > 0.0);
    BOOST_TEST((moved - square.innermost()).norm() < to_centre.norm());
  }
}

BOOST_AUTO_TEST_CASE(the_potentials_gradients_match_central_differences) {
  GmcPotential v = potentialWithFeet(3.0, 20.0);
  Mat6 a = Mat6::Random();
  v.setGrand(forcing(Vec3(1.0, 2.0, -1.0), Vec3(-10.0, 5.0, 20.0)), 1e-5 * a * a.transpose());
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const Vec6 f = forcing(Vec3(n(rng), n(rng), n(rng)) * 8.0, Vec3(n(rng), n(rng), n(rng)) * 80.0);
    const Vec6 gs = centralDifference([&](const Vec6& x) { return v.globalState(x); }, f);
    const Vec6 sb = centralDifference([&](const Vec6& x) { return v.supportBase(x); }, f);
    const Vec6 gr = centralDifference([&](const Vec6& x) { return v.grand(x); }, f);
    BOOST_TEST((gs - v.globalStateGradient(f)).norm() < 1e-7 * v.globalStateGradient(f).norm());
    BOOST_TEST((sb - v.supportBaseGradient(f)).norm() < 1e-6 * v.supportBaseGradient(f).norm());
    BOOST_TEST((gr - v.grandGradient(f)).norm() < 1e-7 * v.grandGradient(f).norm());
    BOOST_TEST((v.totalGradient(f) - (gs + sb + gr)).norm() < 1e-6 * v.totalGradient(f).norm());
  }
}

BOOST_AUTO_TEST_CASE(the_minimum_has_zero_gradient_and_beats_its_neighbours) {
  for (const bool with_grand : {false, true}) {
    GmcPotential v = potentialWithFeet(5.0);
    if (with_grand) {
      Mat6 a = Mat6::Random();
      v.setGrand(forcing(Vec3(-2.0, 3.0, 0.0), Vec3(10.0, 15.0, -40.0)), 1e-5 * a * a.transpose());
    }
    const GmcSolution s = v.minimize();
    BOOST_TEST((s.status == GmcSolveStatus::kConverged));
    BOOST_TEST(s.iterations >= 1);
    BOOST_TEST(s.iterations <= 10);
    BOOST_TEST(s.zmp.valid);
    BOOST_TEST(std::abs(s.value - v.total(s.forcing)) < 1e-15);
    BOOST_TEST((s.zmp.zmp - v.zmp(s.forcing).zmp).norm() < 1e-15);
    // ∇V_GMC = 0, relative to the gradient at the start (f_des).
    const double scale = v.supportBaseGradient(s.forcing).norm() + v.globalStateGradient(s.forcing).norm();
    BOOST_TEST(scale > 0.0);
    BOOST_TEST(v.totalGradient(s.forcing).norm() < 1e-8 * scale);
    // Below every random neighbour.
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int k = 0; k < 200; ++k) {
      const double r = std::pow(10.0, -3.0 + 3.0 * (k % 4) / 3.0);  // 1e-3 … 1 N·m / 10 N
      const Vec6 f = s.forcing + forcing(Vec3(n(rng), n(rng), n(rng)) * r, Vec3(n(rng), n(rng), n(rng)) * 10.0 * r);
      BOOST_TEST(v.total(f) >= s.value);
    }
    // The ZMP moved from f_des's toward the centroid, and V fell.
    const Vec6 f_des = forcing(Vec3(4.0, -6.0, 1.5), Vec3(40.0, -25.0, 30.0));
    const Vec2 star = twoFeet().innermost();
    if (!with_grand) BOOST_TEST((s.zmp.zmp - star).norm() < (v.zmp(f_des).zmp - star).norm());
    BOOST_TEST(s.value < v.total(f_des));
  }
}

BOOST_AUTO_TEST_CASE(the_minimisation_converges_from_far_off_desired_forcings) {
  // Desired forcings whose ZMPs lie up to a metre outside the feet, weights of V_SB's bias from 0.1 to 1e4 (with
  // its soft bound off or from 1 to 1000), starts
  // from half to twice the weight: the minimum is reached (zero gradient) within a few iterations (5 to 9 for
  // most of these, 11 at worst).
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> load(-0.5, 1.0);
  const double weight = kBody.mass * kBody.gravity;
  int worst = 0;
  for (int k = 0; k < 200; ++k) {
    GmcPotentialConfig c;
    c.support_weight = std::pow(10.0, -1.0 + k % 6);
    c.edge_weight = k % 2 == 0 ? 0.0 : std::pow(10.0, (k / 2) % 4);  // the soft bound off, 1, 10, 100, 1000
    GmcPotential v(c, kBody, kCmHeight);
    v.setState(kCm + Vec3(0.1 * n(rng), 0.1 * n(rng), 0.1 * n(rng)), 0.0);
    v.setSupportBase(twoFeet());
    const Vec6 f_des = forcing(Vec3(n(rng), n(rng), n(rng)) * 30.0, Vec3(150.0 * n(rng), 150.0 * n(rng), load(rng) * weight));
    v.setDesired(f_des);
    const GmcSolution s = v.minimize();
    BOOST_TEST((s.status == GmcSolveStatus::kConverged), "case " << k << ": " << toString(s.status));
    const double scale = v.totalGradient(f_des).norm();
    BOOST_TEST(v.totalGradient(s.forcing).norm() < 1e-8 * scale, "case " << k);
    BOOST_TEST(s.value <= v.total(f_des));
    worst = std::max(worst, s.iterations);
  }
  BOOST_TEST_MESSAGE("most iterations: " << worst);
  BOOST_TEST(worst <= 12);
}

BOOST_AUTO_TEST_CASE(the_soft_bound_is_zero_inside_its_margin_and_keeps_the_zmp_in) {
  GmcPotential v = potentialWithFeet(0.0, 10.0);
  const SupportBase sb = twoFeet();
  const double weight = kBody.mass * kBody.gravity, h = kCm.z(), m = v.edgeMargin();
  BOOST_TEST(m == 0.5 * sb.radius(1));  // the default edge_margin, in the smaller radius
  // A forcing whose ZMP is at a point q: F_x = (x_CM − q_x) D / h (τ = 0, F_z = 0).
  const auto at = [&](const Vec2& q) {
    return forcing(Vec3::Zero(), Vec3((kCm.x() - q.x()) * weight / h, (kCm.y() - q.y()) * weight / h, 0.0));
  };
  BOOST_TEST(v.supportBase(at(sb.innermost())) == 0.0);
  BOOST_TEST(v.supportBaseGradient(at(sb.innermost())).isZero());
  // The right sole's back edge is the hull's at x = −0.11 (y = −0.1): m inside, on the edge, m outside.
  const Vec2 edge(-0.11, -0.1);
  BOOST_TEST(std::abs(sb.signedDistance(edge)) < 1e-12);
  BOOST_TEST(v.supportBase(at(edge + Vec2(1.01 * m, 0.0))) == 0.0);
  BOOST_TEST(std::abs(v.supportBase(at(edge + Vec2(0.5 * m, 0.0))) - 10.0 * 0.25) < 1e-9);
  BOOST_TEST(std::abs(v.supportBase(at(edge)) - 10.0) < 1e-9);
  BOOST_TEST(std::abs(v.supportBase(at(edge - Vec2(m, 0.0))) - 40.0) < 1e-9);
  // Inside the margin the minimum is f_des itself; from a ZMP 10 cm behind the heel it comes back to the bound.
  v.setDesired(at(sb.innermost() + Vec2(0.03, 0.02)));
  GmcSolution s = v.minimize();
  BOOST_TEST((s.forcing - at(sb.innermost() + Vec2(0.03, 0.02))).norm() < 1e-9);
  v.setDesired(at(edge - Vec2(0.1, 0.0)));
  s = v.minimize();
  BOOST_TEST((s.status == GmcSolveStatus::kConverged), toString(s.status));
  BOOST_TEST(sb.signedDistance(s.zmp.zmp) > -m);
  BOOST_TEST(sb.signedDistance(s.zmp.zmp) < m);
  BOOST_TEST(s.value < v.total(at(edge - Vec2(0.1, 0.0))));
}

BOOST_AUTO_TEST_CASE(without_the_support_potential_the_minimum_is_the_desired_forcing) {
  const Vec6 f_des = forcing(Vec3(4.0, -6.0, 1.5), Vec3(40.0, -25.0, 30.0));
  GmcPotential v = potentialWithFeet(0.0);
  const GmcSolution s = v.minimize();
  BOOST_TEST((s.status == GmcSolveStatus::kConverged));
  BOOST_TEST((s.forcing.array() == f_des.array()).all());  // exactly
  BOOST_TEST(s.iterations == 0);
  // With V_G: the minimum of the two quadratics, (W_GS + W_G) f = W_GS f_des + W_G f_G.
  const Vec6 f_g = forcing(Vec3(-2.0, 3.0, 0.0), Vec3(10.0, 15.0, -40.0));
  Mat6 a = Mat6::Random();
  const Mat6 w_g = 1e-5 * a * a.transpose();
  v.setGrand(f_g, w_g);
  const Mat6 w_gs = v.globalStateWeights().asDiagonal();
  const Vec6 expected = (w_gs + w_g).fullPivLu().solve(w_gs * f_des + w_g * f_g);
  BOOST_TEST((v.minimize().forcing - expected).norm() < 1e-9 * expected.norm());
  // No support base (flight, §IV-B): V_SB is off and the status says so.
  GmcPotential flight = potentialWithFeet(1.0);
  flight.setSupportBase(SupportBase{});
  const GmcSolution fs = flight.minimize();
  BOOST_TEST((fs.status == GmcSolveStatus::kNoSupportBase));
  BOOST_TEST((fs.forcing.array() == f_des.array()).all());
  // A start without a ground reaction, and a non-finite input: a status, nothing NaN.
  GmcPotential lifted = potentialWithFeet(1.0);
  lifted.setDesired(forcing(Vec3::Zero(), Vec3(0.0, 0.0, -2.0 * kBody.mass * kBody.gravity)));
  const GmcSolution ls = lifted.minimize();
  BOOST_TEST((ls.status == GmcSolveStatus::kNoGroundReaction));
  BOOST_TEST(ls.forcing.allFinite());
  lifted.setState(Vec3(kNaN, 0.0, 0.8), 0.0);
  const GmcSolution ns = lifted.minimize();
  BOOST_TEST((ns.status == GmcSolveStatus::kNonFinite));
  BOOST_TEST(ns.forcing.allFinite());
  BOOST_TEST(ns.zmp.zmp.allFinite());
}

// ---------------------------------------------------------------------------------------- jerk-level solution

namespace {
// The least-squares (least-norm) solution of the rows scaled by √w, by an SVD: independent of JerkSolution.
VecX leastSquares(const MatX& rows, const VecX& k, const VecX& w) {
  const MatX a = w.cwiseSqrt().asDiagonal() * rows;
  const VecX b = w.cwiseSqrt().cwiseProduct(k);
  return Eigen::JacobiSVD<MatX>(a, Eigen::ComputeThinU | Eigen::ComputeThinV).solve(b);
}
}  // namespace

BOOST_AUTO_TEST_CASE(the_jerk_solution_is_the_weighted_least_squares_solution) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(0.1, 2.0);
  const int n = 7;
  for (const int m : {12, 4}) {  // over-determined, then rank-deficient (fewer rows than unknowns)
    const MatX rows = MatX::Random(m, n);
    const VecX k = VecX::Random(m);
    VecX w(m);
    for (int j = 0; j < m; ++j) w[j] = u(rng);
    JerkSolution js(n);
    for (int j = 0; j < m; ++j) BOOST_TEST(js.addRow(w[j], k[j], rows.row(j).transpose()));
    BOOST_TEST(js.rows() == m);
    BOOST_TEST_REQUIRE(js.solve());
    const VecX expected = leastSquares(rows, k, w);
    BOOST_TEST((js.solution() - expected).norm() < 1e-6 * expected.norm(), "m = " << m);
    // K and L are eqs. 10, 11.
    const MatX l_full = rows.transpose() * w.asDiagonal() * rows;
    BOOST_TEST((js.normalVector() - rows.transpose() * w.cwiseProduct(k)).norm() < 1e-12);
    BOOST_TEST((MatX(js.normalMatrix().triangularView<Eigen::Lower>()) - MatX(l_full.triangularView<Eigen::Lower>())).norm() <
               1e-12);
  }
  JerkSolution js(3);
  BOOST_TEST(!js.solve());  // no row yet
  BOOST_TEST(!js.addRow(1.0, 1.0, VecX::Ones(4)));
  BOOST_TEST(!js.addRow(-1.0, 1.0, VecX::Ones(3)));
  BOOST_TEST(!js.addRow(1.0, kNaN, VecX::Ones(3)));
  BOOST_CHECK_THROW(JerkSolution(0), std::invalid_argument);
  BOOST_CHECK_THROW(JerkSolution(3, -1.0), std::invalid_argument);
}

namespace {
// The jerk-level solve's cost, ½ zᵀHz + gᵀz + ε Σ Hₖₖ (zₖ − z_prev,k)² + Σᵢ ρᵢ excessᵢ², minimised by plain
// gradient descent (independent of JerkLevelSolver's Newton passes).
VecX descend(const RowMatX& H, const VecX& g, const RowMatX& C, const VecX& l, const VecX& u, const VecX& z_prev,
             const VecX& scale, const JerkLevelConfig& c) {
  const double s = H.diagonal().mean();
  VecX z = z_prev;
  double lipschitz = Eigen::SelfAdjointEigenSolver<MatX>(MatX(H)).eigenvalues().maxCoeff() + 2.0 * c.smoothing * H.diagonal().maxCoeff();
  for (int i = 0; i < C.rows(); ++i) lipschitz += 2.0 * c.limit_weight * s / (scale[i] * scale[i]) * C.row(i).squaredNorm();
  for (int it = 0; it < 400000; ++it) {
    VecX grad = H * z + g;
    for (int k = 0; k < z.size(); ++k) grad[k] += 2.0 * c.smoothing * H(k, k) * (z[k] - z_prev[k]);
    for (int i = 0; i < C.rows(); ++i) {
      const double cz = C.row(i).dot(z);
      const double e = cz > u[i] ? cz - u[i] : cz < l[i] ? cz - l[i] : 0.0;
      grad += 2.0 * c.limit_weight * s / (scale[i] * scale[i]) * e * C.row(i).transpose();
    }
    z -= grad / lipschitz;
  }
  return z;
}
}  // namespace

BOOST_AUTO_TEST_CASE(the_jerk_level_solve_minimises_the_penalised_cost) {
  const int n = 4, m = 3;
  MatX a = MatX::Random(n, n);
  const RowMatX H = a * a.transpose() + 0.5 * MatX::Identity(n, n);
  const VecX g = 3.0 * VecX::Random(n);
  const VecX z_free = -MatX(H).llt().solve(g);  // the tasks' own minimum
  RowMatX C = RowMatX::Random(m, n);
  VecX l(m), u(m), scale(m);
  // bounds that cut the free minimum: row 0 from above, row 1 from below, row 2 never (it holds there)
  const VecX cz = C * z_free;
  l << -1e20, cz[1] + 0.8, cz[2] - 5.0;
  u << cz[0] - 0.5, 1e20, cz[2] + 5.0;
  scale << 1.0, 2.0, 0.5;
  for (const double weight : {1.0, 100.0}) {
    JerkLevelConfig c;
    c.limit_weight = weight;
    c.max_passes = 20;
    c.smoothing = 1e-3;
    JerkLevelSolver solver(n, m, c);
    const VecX z_prev = VecX::Random(n);
    BOOST_REQUIRE(solver.solve(H, g, C, l, u, z_prev, scale));
    const VecX expected = descend(H, g, C, l, u, z_prev, scale, c);
    BOOST_TEST((solver.solution() - expected).norm() < 1e-6 * (1.0 + expected.norm()), "weight " << weight);
    BOOST_TEST(solver.violatedRows() == 2);  // rows 0 and 1, only a little outside
    BOOST_TEST(solver.passes() <= c.max_passes);
  }
  // the limits bind harder as their weight grows; with no limit the solve is the free minimum (one pass)
  double excess_prev = 1e300;
  for (const double weight : {1.0, 1e2, 1e4, 1e6}) {
    JerkLevelConfig c;
    c.limit_weight = weight;
    c.smoothing = 0.0;
    c.max_passes = 20;
    JerkLevelSolver solver(n, m, c);
    BOOST_REQUIRE(solver.solve(H, g, C, l, u, z_free, scale));
    BOOST_TEST(solver.maxViolation() < excess_prev);
    excess_prev = solver.maxViolation();
  }
  BOOST_TEST(excess_prev < 1e-4);
  JerkLevelSolver free(n, m, JerkLevelConfig{});
  const VecX wide_l = VecX::Constant(m, -1e20), wide_u = VecX::Constant(m, 1e20);
  BOOST_REQUIRE(free.solve(H, g, C, wide_l, wide_u, VecX::Zero(n), scale));
  BOOST_TEST((free.solution() - z_free).norm() < 1e-6 * z_free.norm());
  BOOST_TEST(free.passes() == 1);
  BOOST_TEST(free.violatedRows() == 0);
  // bad input: false and the solution kept; bad configuration: named
  const VecX kept = free.solution();
  BOOST_TEST(!free.solve(H, g, C, wide_l, wide_u, VecX::Zero(n + 1), scale));
  VecX bad_g = g;
  bad_g[0] = kNaN;
  BOOST_TEST(!free.solve(H, bad_g, C, wide_l, wide_u, VecX::Zero(n), scale));
  BOOST_TEST((free.solution() - kept).norm() == 0.0);
  JerkLevelConfig bad;
  bad.limit_weight = 0.0;
  BOOST_CHECK_THROW(JerkLevelSolver(n, m, bad), std::invalid_argument);
  bad = JerkLevelConfig{};
  bad.max_passes = 0;
  BOOST_CHECK_THROW(JerkLevelSolver(n, m, bad), std::invalid_argument);
  BOOST_CHECK_THROW(JerkLevelSolver(0, m), std::invalid_argument);
  }

// --------------------------------------------------------------------------------------- RT-safety, config

BOOST_AUTO_TEST_CASE(the_per_tick_calls_allocate_nothing) {
  const GmcPdLaw law(GmcPdConfig{}, kBody, kCmHeight);
  GmcPotential v = potentialWithFeet(1.0);
  PrincipalAxes pa;
  pa.reset(Vec3(2.0, 5.0, 9.0).asDiagonal());
  AngularExcursion ex;
  JerkSolution js(12);
  const MatX rows = MatX::Random(20, 12);
  JerkLevelSolver jerk(12, 6);
  const RowMatX jerk_h = rows.transpose() * rows + MatX::Identity(12, 12);
  const RowMatX jerk_c = RowMatX::Random(6, 12);
  const VecX jerk_g = VecX::Random(12), jerk_prev = VecX::Zero(12), jerk_scale = VecX::Ones(6);
  const VecX jerk_l = VecX::Constant(6, -0.1), jerk_u = VecX::Constant(6, 0.1);
  const VecX k = VecX::Random(20);
  std::array<Vec2, 8> pts;
  const auto right = sole(Vec2(0.0, -0.1), 0.22, 0.1), left = sole(Vec2(0.06, 0.1), 0.22, 0.1, 0.2);
  for (int i = 0; i < 4; ++i) {
    pts[static_cast<std::size_t>(i)] = right[static_cast<std::size_t>(i)];
    pts[static_cast<std::size_t>(4 + i)] = left[static_cast<std::size_t>(i)];
  }
  GlobalState s;
  s.cm = kCm;
  s.momentum = Vec3(3.0, 1.0, 0.0);
  s.spin = Vec3(0.2, -0.1, 0.3);
  s.inertia = Vec3(8.0, 7.0, 2.0).asDiagonal();
  GlobalTargets t;
  t.cm = Vec3(0.0, 0.0, 0.8);
  t.momentum_rate = Vec3(10.0, 0.0, 0.0);
  Vec3 omega;
  double sink = 0.0;
  const long before = poise::test::heapAllocations();
  for (int tick = 0; tick < 100; ++tick) {
    SupportBase sb;
    sb.build(pts);
    wholeBodyAngularVelocity(s.inertia, s.spin, omega);
    ex.update(omega, 0.001);
    pa.update(s.inertia);
    s.excursion = pa.angles();
    const GmcPdOutput pd = law.compute(s, t);
    v.setState(s.cm, 0.0);
    v.setSupportBase(sb);
    v.setDesired(pd.forcing);
    const GmcSolution sol = v.minimize();
    sink += sol.forcing.sum() + v.totalGradient(sol.forcing).sum() + sb.signedDistance(sol.zmp.zmp);
    js.clear();
    for (int j = 0; j < 20; ++j) js.addRow(1.0, k[j], rows.row(j).transpose());
    js.solve();
    js.addDiagonal(0, 0.1);
    jerk.solve(jerk_h, jerk_g, jerk_c, jerk_l, jerk_u, jerk_prev, jerk_scale);
    sink += js.solution().sum();
  }
  BOOST_TEST(poise::test::heapAllocations() == before);
  BOOST_TEST(std::isfinite(sink));
}

BOOST_AUTO_TEST_CASE(refuses_out_of_range_fields_naming_them) {
  GmcPdConfig pd;
  pd.rotation_vertical_damping = -0.1;
  BOOST_TEST(poise::test::validateThrowsNaming(pd, "GmcPdConfig.rotation_vertical_damping = -0.1"));
  pd = GmcPdConfig{};
  pd.translation_horizontal_frequency = kNaN;
  BOOST_TEST(poise::test::validateThrowsNaming(pd, "GmcPdConfig.translation_horizontal_frequency"));
  GmcPotentialConfig pot;
  pot.force_weight_z = 0.0;
  BOOST_TEST(poise::test::validateThrowsNaming(pot, "GmcPotentialConfig.force_weight_z = 0: expected in [1e-6, 1e6]"));
  pot = GmcPotentialConfig{};
  pot.max_iterations = 0;
  BOOST_TEST(poise::test::validateThrowsNaming(pot, "GmcPotentialConfig.max_iterations"));
  BOOST_TEST(poise::test::validateThrowsNaming(GmcPdConfig{}, "") == false);  // the defaults are valid
  BOOST_CHECK_THROW(GmcPdLaw(pd, GlobalBody{0.0, 9.81}, 0.8), std::invalid_argument);
  BOOST_CHECK_THROW(GmcPdLaw(GmcPdConfig{}, kBody, 0.0), std::invalid_argument);
  BOOST_CHECK_THROW(GmcPotential(GmcPotentialConfig{}, GlobalBody{60.0, -9.81}, 0.8), std::invalid_argument);
  BOOST_CHECK_THROW(GmcPotential(pot, kBody, 0.8), std::invalid_argument);
}

// ------------------------------------------------------------------------------- GlobalMotionControl (per tick)

namespace {
GmcMeasurement atRest() {
  GmcMeasurement m;
  const Vec2 c = twoFeet().innermost();  // V_SB is zero there: at rest the minimum is f = 0
  m.cm = Vec3(c.x(), c.y(), kCmHeight);
  m.inertia = Vec3(8.0, 7.0, 2.0).asDiagonal();
  return m;
}
GlobalTargets holding(const Vec3& cm) {
  GlobalTargets t;
  t.cm = cm;
  return t;
}
}  // namespace

BOOST_AUTO_TEST_CASE(gmc_at_rest_over_its_feet_asks_for_no_forcing) {
  GlobalMotionControl gmc(GmcConfig{}, kBody, kCmHeight, 0.001);
  const GmcMeasurement m = atRest();
  const SupportBase base = twoFeet();
  const GmcTick& t = gmc.update(m, holding(m.cm), base);
  BOOST_TEST(t.status == GmcStatus::kOk, toString(t.status));
  BOOST_TEST(t.forcing.norm() < 1e-6);
  BOOST_TEST(t.excursion.norm() == 0.0);
  // The forcing's ZMP is the CM's ground projection.
  BOOST_TEST((t.zmp - m.cm.head<2>()).norm() < 1e-9);
}

BOOST_AUTO_TEST_CASE(gmc_integrates_the_excursion_and_opposes_it_and_the_spin) {
  GmcConfig no_leak;
  no_leak.excursion_leak = 0.0;  // eq. 1's plain integral
  GlobalMotionControl gmc(no_leak, kBody, kCmHeight, 0.001);
  GmcMeasurement m = atRest();
  m.spin = Vec3(0.8, -0.35, 0.2);  // ω = I⁻¹ L = (0.1, -0.05, 0.1) rad/s
  const SupportBase base = twoFeet();
  for (int k = 0; k < 200; ++k) gmc.update(m, holding(m.cm), base);
  const GmcTick& t = gmc.tick();
  BOOST_TEST((t.omega - Vec3(0.1, -0.05, 0.1)).norm() < 1e-12);
  BOOST_TEST((t.excursion - 0.2 * Vec3(0.1, -0.05, 0.1)).norm() < 1e-9);
  // With V_SB's pull on the ZMP the final τ differs from τ_des, but each component still opposes the spin.
  for (int i = 0; i < 3; ++i) BOOST_TEST(t.desired[i] * m.spin[i] < 0.0);
  BOOST_TEST(t.forcing.head<3>().dot(m.spin) < 0.0);
  // reset() forgets the excursion and takes the new CM height.
  BOOST_TEST(gmc.reset(0.7));
  BOOST_TEST(gmc.cmHeight() == 0.7);
  BOOST_TEST(gmc.update(m, holding(m.cm), base).excursion.norm() < 1e-3);
  BOOST_TEST(!gmc.reset(kNaN));
  BOOST_TEST(gmc.cmHeight() == 0.7);
}

BOOST_AUTO_TEST_CASE(gmc_excursion_leaks_toward_its_target_instead_of_drifting) {
  // A steady spin: the plain integral grows as ω t; with the leak λ it settles at θ_tar + ω / λ.
  GmcConfig c;
  c.excursion_leak = 0.5;
  GlobalMotionControl gmc(c, kBody, kCmHeight, 0.001);
  const double lambda = 0.5 * std::sqrt(kBody.gravity / kCmHeight);
  GmcMeasurement m = atRest();
  m.spin = Vec3(0.16, 0.0, 0.0);  // ω_x = 0.02 rad/s
  GlobalTargets t = holding(m.cm);
  t.excursion = Vec3(0.0, 0.0, 0.3);  // a heading of 0.3 rad: θ_z leaks toward it
  const SupportBase base = twoFeet();
  for (int k = 0; k < 20000; ++k) gmc.update(m, t, base);  // 20 s ≫ 1 / λ
  BOOST_TEST(gmc.tick().excursion.x() == 0.02 / lambda, boost::test_tools::tolerance(1e-3));
  BOOST_TEST(std::abs(gmc.tick().excursion.y()) < 1e-12);
  BOOST_TEST(gmc.tick().excursion.z() == 0.3, boost::test_tools::tolerance(1e-3));
}

BOOST_AUTO_TEST_CASE(gmc_pushes_the_cm_back_to_its_target_and_keeps_the_zmp_inside) {
  GlobalMotionControl gmc(GmcConfig{}, kBody, kCmHeight, 0.001);
  GmcMeasurement m = atRest();
  const SupportBase base = twoFeet();
  const GmcTick& t = gmc.update(m, holding(m.cm + Vec3(-0.04, 0.02, 0.0)), base);
  BOOST_TEST(t.status == GmcStatus::kOk, toString(t.status));
  BOOST_TEST(t.forcing[3] < 0.0);  // toward the target: −x, +y
  BOOST_TEST(t.forcing[4] > 0.0);
  BOOST_TEST(base.contains(t.zmp));
  // Without feet V_SB is off and the forcing is the PD law's.
  const GmcTick& u = gmc.update(m, holding(m.cm + Vec3(-0.04, 0.02, 0.0)), SupportBase{});
  BOOST_TEST(u.status == GmcStatus::kNoSupportBase, toString(u.status));
  BOOST_TEST((u.forcing - u.desired).norm() < 1e-6 * (1.0 + u.desired.norm()));
}

BOOST_AUTO_TEST_CASE(gmc_falls_back_to_no_forcing_on_a_non_finite_input) {
  GlobalMotionControl gmc(GmcConfig{}, kBody, kCmHeight, 0.001);
  GmcMeasurement m = atRest();
  const SupportBase base = twoFeet();
  m.cm_velocity.x() = kNaN;
  const GmcTick& t = gmc.update(m, holding(atRest().cm), base);
  BOOST_TEST(t.status == GmcStatus::kFallback, toString(t.status));
  BOOST_TEST(t.forcing.isZero());
  BOOST_TEST(t.zmp.allFinite());
  m = atRest();
  m.inertia(0, 0) = kNaN;  // a bad inertia keeps the last ω: the excursion stays finite
  gmc.update(m, holding(m.cm), base);
  BOOST_TEST(gmc.tick().excursion.allFinite());
  m = atRest();
  m.ground_z = kNaN;
  BOOST_TEST(gmc.update(m, holding(m.cm), base).status == GmcStatus::kFallback);
  // And it recovers on the next good tick.
  BOOST_TEST(gmc.update(atRest(), holding(atRest().cm), base).status == GmcStatus::kOk);
}

BOOST_AUTO_TEST_CASE(gmc_update_allocates_nothing) {
  GlobalMotionControl gmc(GmcConfig{}, kBody, kCmHeight, 0.001);
  GmcMeasurement m = atRest();
  m.spin = Vec3(0.3, 0.1, -0.2);
  m.cm_velocity = Vec3(0.2, -0.1, 0.0);
  const SupportBase base = twoFeet();
  double sink = 0.0;
  const long before = poise::test::heapAllocations();
  for (int k = 0; k < 100; ++k) sink += gmc.update(m, holding(atRest().cm), base).forcing.sum();
  BOOST_TEST(poise::test::heapAllocations() == before);
  BOOST_TEST(std::isfinite(sink));
}

BOOST_AUTO_TEST_CASE(gmc_config_errors_name_the_nested_field) {
  GmcConfig c;
  c.pd.translation_vertical_damping = -1.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "GmcConfig.pd.translation_vertical_damping = -1"));
  c = GmcConfig{};
  c.potential.max_iterations = 0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "GmcConfig.potential.max_iterations"));
  c = GmcConfig{};
  c.wbc_angular_momentum_weight = -2.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "GmcConfig.wbc_angular_momentum_weight = -2"));
  BOOST_CHECK_THROW(GlobalMotionControl(GmcConfig{}, kBody, kCmHeight, 0.0), std::invalid_argument);
  BOOST_CHECK_THROW(GlobalMotionControl(GmcConfig{}, kBody, -1.0, 0.001), std::invalid_argument);
}
