// SO(3) helpers: Exp against Eigen's AngleAxis, Log∘Exp round trip up to π,
// small-angle behaviour, skew/vee and the right Jacobian by finite differences.
#define BOOST_TEST_MODULE so3
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>

#include "poise/estimation/so3.hpp"

using namespace poise;

BOOST_AUTO_TEST_CASE(skew_is_cross_product_and_vee_inverts_it) {
  const Vec3 a(0.3, -1.2, 2.0), b(-0.7, 0.4, 0.9);
  BOOST_TEST((so3::skew(a) * b - a.cross(b)).norm() < 1e-15);
  BOOST_TEST((so3::vee(so3::skew(a)) - a).norm() < 1e-15);
  BOOST_TEST((so3::skew(a) + so3::skew(a).transpose()).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(exp_matches_angle_axis_and_log_round_trips) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> angle(0.0, M_PI - 1e-6);
  double worst_exp = 0.0, worst_log = 0.0;
  for (int k = 0; k < 2000; ++k) {
    Vec3 axis(u(rng), u(rng), u(rng));
    axis.normalize();
    const double t = (k % 4 == 0) ? 1e-6 * angle(rng) : angle(rng);
    const Vec3 phi = t * axis;
    const Mat3 R = so3::exp(phi);
    const Mat3 R_ref = Eigen::AngleAxisd(t, axis).toRotationMatrix();
    worst_exp = std::max(worst_exp, (R - R_ref).cwiseAbs().maxCoeff());
    BOOST_TEST((R.transpose() * R - Mat3::Identity()).norm() < 1e-14);
    BOOST_TEST(R.determinant() == 1.0, boost::test_tools::tolerance(1e-12));
    worst_log = std::max(worst_log, (so3::log(R) - phi).norm());
  }
  BOOST_TEST(worst_exp < 1e-14);
  BOOST_TEST(worst_log < 1e-9);  // near π the rotation itself is only that well conditioned
}

BOOST_AUTO_TEST_CASE(small_angles_are_exact_to_round_off) {
  for (double t : {0.0, 1e-15, 1e-12, 1e-9, 1e-6, 1e-4, 9.9e-5, 1.01e-4}) {
    const Vec3 phi = t * Vec3(0.6, -0.8, 0.0);
    const Mat3 R = so3::exp(phi);
    BOOST_TEST(R.allFinite());
    // Second-order expansion I + [φ]× + ½[φ]×², remainder O(t³).
    const Mat3 S = so3::skew(phi);
    BOOST_TEST((R - Mat3::Identity() - S - 0.5 * S * S).norm() <= t * t * t + 1e-16);
    BOOST_TEST((R - Eigen::AngleAxisd(t, Vec3(0.6, -0.8, 0.0)).toRotationMatrix()).norm() < 1e-15);
    BOOST_TEST((so3::log(R) - phi).norm() <= 1e-15 + 1e-12 * t);
    BOOST_TEST(so3::rightJacobian(phi).allFinite());
  }
  // log of the identity is exactly zero; log near π keeps |φ| = π.
  BOOST_TEST(so3::log(Mat3::Identity()).norm() == 0.0);
  const Vec3 half_turn = M_PI * Vec3(0.0, 0.0, 1.0);
  BOOST_TEST(std::fabs(so3::log(so3::exp(half_turn)).norm() - M_PI) < 1e-12);
}

BOOST_AUTO_TEST_CASE(right_jacobian_matches_finite_differences) {
  const Vec3 phi(0.4, -0.9, 0.3);
  const Mat3 Jr = so3::rightJacobian(phi);
  const double h = 1e-6;
  Mat3 J_fd;
  for (int k = 0; k < 3; ++k) {
    const Vec3 d = h * Vec3::Unit(k);
    // Exp(φ + δ) = Exp(φ) Exp(Jr δ)  ⇒  Jr δ = Log(Exp(φ)ᵀ Exp(φ + δ)).
    const Vec3 plus = so3::log(so3::exp(phi).transpose() * so3::exp(phi + d));
    const Vec3 minus = so3::log(so3::exp(phi).transpose() * so3::exp(phi - d));
    J_fd.col(k) = (plus - minus) / (2.0 * h);
  }
  BOOST_TEST((Jr - J_fd).cwiseAbs().maxCoeff() < 1e-8);
  BOOST_TEST((so3::rightJacobian(Vec3::Zero()) - Mat3::Identity()).norm() == 0.0);
}
