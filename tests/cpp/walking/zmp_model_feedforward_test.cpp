// The feedforward ZMP compensator (MAHRU-R §IV-B): the effective pendulum meets the segment's end points, the
// model's ZMP a x − b ẍ stays on the plan's ZMP along it, the LIPM's own model (a = 1, b = 1/ω²) adds nothing,
// the heading frame's axes, and an axis with b = 0 is left alone.
#define BOOST_TEST_MODULE zmp_model_feedforward
#include <boost/test/unit_test.hpp>

#include <cmath>

#include "poise/control/walking/zmp_model_feedforward.hpp"

using namespace poise;

namespace {
/// A LIPM segment of ZMP p from x_s to x_e over T (the plan's own reference), at t.
void lipm(double omega, double p, double x_s, double x_e, double t, double T, double& x, double& v, double& a) {
  BOOST_REQUIRE(effectivePendulum(omega, p, x_s, x_e, t, T, x, v, a));
}
}  // namespace

BOOST_AUTO_TEST_CASE(the_effective_pendulum_meets_the_end_points_and_keeps_the_models_zmp_on_the_plan) {
  const double a = 1.068, b = 0.0759, lambda = std::sqrt(a / b), p = 0.12, x_s = 0.07, x_e = 0.19, T = 0.4;
  double x = 0, v = 0, acc = 0;
  BOOST_REQUIRE(effectivePendulum(lambda, p, x_s, x_e, 0.0, T, x, v, acc));
  BOOST_TEST(std::abs(x - x_s) < 1e-12);
  BOOST_REQUIRE(effectivePendulum(lambda, p, x_s, x_e, T, T, x, v, acc));
  BOOST_TEST(std::abs(x - x_e) < 1e-12);
  for (double t = 0.0; t <= T; t += 0.05) {
    BOOST_REQUIRE(effectivePendulum(lambda, p, x_s, x_e, t, T, x, v, acc));
    BOOST_TEST(std::abs(a * (x - p) - b * acc) < 1e-12);  // the model's ZMP, about p, is p
    double xp = 0, vp = 0, ap = 0, xm = 0, vm = 0, am = 0;
    const double h = 1e-6;
    effectivePendulum(lambda, p, x_s, x_e, t + h, T, xp, vp, ap);
    effectivePendulum(lambda, p, x_s, x_e, t - h, T, xm, vm, am);
    BOOST_TEST(std::abs((xp - xm) / (2 * h) - v) < 1e-6);
    BOOST_TEST(std::abs((vp - vm) / (2 * h) - acc) < 1e-5);
  }
  BOOST_TEST(!effectivePendulum(lambda, p, x_s, x_e, 0.1, 0.0, x, v, acc));
  BOOST_TEST(!effectivePendulum(0.0, p, x_s, x_e, 0.1, T, x, v, acc));
}

BOOST_AUTO_TEST_CASE(the_compensation_is_the_difference_to_the_lipm_in_the_heading_frame) {
  const double omega = 3.48, T = 0.4, t = 0.13;
  const Vec2 p(1.0, 2.0), cs(0.95, 2.06), ce(1.09, 2.04);
  // the plan's own reference (the LIPM through the same points)
  Vec2 c, v, acc;
  for (int i = 0; i < 2; ++i) lipm(omega, p[i], cs[i], ce[i], t, T, c[i], v[i], acc[i]);
  Vec2 dp, dv, da;
  ZmpModel lipm_model{1.0, 1.0, 1.0 / (omega * omega), 1.0 / (omega * omega)};
  zmpModelCompensation(lipm_model, 0.0, p, cs, ce, t, T, c, v, acc, dp, dv, da);
  BOOST_TEST(dp.norm() < 1e-12);  // the LIPM's own model: nothing to compensate
  BOOST_TEST(dv.norm() < 1e-12);
  const ZmpModel flexible{1.068, 1.028, 0.0759, 0.0821};
  zmpModelCompensation(flexible, 0.0, p, cs, ce, t, T, c, v, acc, dp, dv, da);
  for (int i = 0; i < 2; ++i) {
    const double a = i == 0 ? flexible.a_sagittal : flexible.a_lateral, b = i == 0 ? flexible.b_sagittal : flexible.b_lateral;
    const double x = c[i] + dp[i], xa = acc[i] + da[i];
    BOOST_TEST(std::abs(a * (x - p[i]) - b * xa) < 1e-12);  // the compensated reference's model ZMP is the plan's
  }
  BOOST_TEST(dp.norm() > 1e-4);
  // walking along +y (heading π/2): the sagittal model acts on world y
  ZmpModel sagittal_only = flexible;
  sagittal_only.b_lateral = 0.0;
  Vec2 dq, dw, db;
  zmpModelCompensation(sagittal_only, M_PI / 2, p, cs, ce, t, T, c, v, acc, dq, dw, db);
  BOOST_TEST(std::abs(dq.x()) < 1e-12);
  const double lambda = std::sqrt(flexible.a_sagittal / flexible.b_sagittal);
  double x = 0, xv = 0, xa = 0;
  effectivePendulum(lambda, p.y(), cs.y(), ce.y(), t, T, x, xv, xa);
  BOOST_TEST(std::abs(dq.y() - (x - c.y())) < 1e-12);
}
