// AdmittanceTorqueTracking (Foot Tilting §II-D, eq. 9): eq. 9 alone against a spring measured one
// tick late, the step and the sinusoid responses equal the loop's discrete transfer function
// (admittance_torque_tracking.hpp); the default gains do not overshoot and K_s = K rings; with the
// feed-forward, a servo that matches its model tracks from the next tick and a mismatched one
// (softer, with an offset) is corrected to no steady error; behind a spring the inverse adds the
// spring's deflection; the first tick places the reference at the servo's inverse; the reference does
// not wind up past what the servo can produce; non-finite inputs hold it; bad configuration; no allocation.
#define BOOST_TEST_MODULE admittance_torque_tracking
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/control/actuation/admittance_torque_tracking.hpp"
#include "support/allocation_counter.hpp"
#include "support/validation.hpp"

using namespace poise;

namespace {
constexpr double kDt = 0.001;
constexpr double kPi = 3.14159265358979323846;

VecX one(double x) { return VecX::Constant(1, x); }

struct Loop {  // one actuator against a spring of stiffness K: τ(i) = K θ_d(i−1)
  AdmittanceTorqueTracking adm;
  double K;
  double theta_d{0.0};
  VecX pos{VecX::Zero(1)};
  Loop(const AdmittanceConfig& c, double kp, double K_env)
      : adm(c, one(kp), one(0.0), one(1e6), kDt), K(K_env) {
    adm.update(one(0.0), one(0.0), one(0.0), one(0.0), pos);  // primes at θ_d = 0
  }
  double tick(double tau_d) {  // → the torque measured this tick
    const double tau = K * theta_d;
    adm.update(one(tau_d), one(tau), one(0.0), one(0.0), pos);
    theta_d = pos[0];
    return tau;
  }
};

// The loop's difference equation, written from the header's transfer function.
std::vector<double> transferFunction(const AdmittanceConfig& c, double kp, double K, const std::vector<double>& tau_d) {
  const double Ks = c.stiffness_scale * kp, Kd = c.desired_scale * kp, Bd = c.damping_time * Kd;
  const double a = kDt / (Kd * kDt + Bd), cc = Bd / (Ks * (Kd * kDt + Bd));
  std::vector<double> x(tau_d.size() + 1, 0.0);
  for (std::size_t i = 0; i < tau_d.size(); ++i) {
    const double prev = i > 0 ? x[i - 1] : 0.0;
    x[i + 1] = (1.0 - K * a + K * cc) * x[i] - K * cc * prev + K * a * tau_d[i];
  }
  x.pop_back();
  return x;
}

AdmittanceConfig eq9Alone() {
  AdmittanceConfig c;
  c.feedforward = false;
  return c;
}
}  // namespace

BOOST_AUTO_TEST_CASE(step_response_is_the_discrete_transfer_function) {
  for (const double scale : {1.5, 1.2, 3.0}) {
    AdmittanceConfig c = eq9Alone();
    c.stiffness_scale = scale;
    Loop loop(c, 1000.0, 1000.0);
    const std::vector<double> step(400, 10.0);
    const std::vector<double> expected = transferFunction(c, 1000.0, 1000.0, step);
    for (std::size_t i = 0; i < step.size(); ++i) BOOST_TEST(loop.tick(step[i]) == expected[i], boost::test_tools::tolerance(1e-9));
  }
}

BOOST_AUTO_TEST_CASE(defaults_track_a_step_without_overshoot_and_equal_stiffness_rings) {
  AdmittanceConfig c = eq9Alone();  // K_s = 1.5 k_p, K_d = k_p, B_d = 0.06 s K_d; the spring is the servo's k_p
  Loop loop(c, 1500.0, 1500.0);
  double peak = 0.0, last = 0.0;
  for (int i = 0; i < 500; ++i) peak = std::max(peak, last = loop.tick(1.0));
  BOOST_TEST(peak <= 1.0 + 1e-6);
  BOOST_TEST(std::abs(last - 1.0) < 1e-3);
  c.stiffness_scale = 1.0;
  Loop ringing(c, 1500.0, 1500.0);
  peak = 0.0;
  for (int i = 0; i < 500; ++i) peak = std::max(peak, ringing.tick(1.0));
  BOOST_TEST(peak > 1.2);
}

BOOST_AUTO_TEST_CASE(sinusoid_tracks_with_the_transfer_functions_gain_and_phase) {
  AdmittanceConfig c = eq9Alone();
  const double kp = 1000.0, K = 700.0;  // a softer path than the servo (contact in series)
  const double Ks = c.stiffness_scale * kp, Kd = c.desired_scale * kp, Bd = c.damping_time * Kd;
  const double a = kDt / (Kd * kDt + Bd), cc = Bd / (Ks * (Kd * kDt + Bd));
  for (const double f : {0.5, 1.0, 1.5}) {
    const double w = 2.0 * kPi * f;
    const std::complex<double> zi = std::polar(1.0, -w * kDt);  // z⁻¹
    const std::complex<double> H = K * a * zi / (1.0 - (1.0 - K * a + K * cc) * zi + K * cc * zi * zi);
    Loop loop(c, kp, K);
    const int n = static_cast<int>(std::lround(20.0 / f / kDt));  // 20 periods; the last 10 are measured
    std::complex<double> in{0.0}, out{0.0};
    for (int i = 0; i < n; ++i) {
      const double t = i * kDt, ref = 15.0 * std::sin(w * t);
      const double tau = loop.tick(ref);
      if (i >= n / 2) {
        in += ref * std::polar(1.0, -w * t);
        out += tau * std::polar(1.0, -w * t);
      }
    }
    const std::complex<double> measured = out / in;
    BOOST_TEST(std::abs(measured) == std::abs(H), boost::test_tools::tolerance(1e-3));
    BOOST_TEST(std::arg(measured) == std::arg(H), boost::test_tools::tolerance(1e-2));
    BOOST_TEST(std::abs(measured) > 0.8);  // issue 24's goal at the seed's frequencies: 0.8–1.2, lag < 30°
    BOOST_TEST(std::arg(measured) > -30.0 * kPi / 180.0);
  }
}

BOOST_AUTO_TEST_CASE(feedforward_tracks_a_matching_servo_at_once_and_corrects_a_mismatched_one) {
  AdmittanceConfig c;  // feedforward on
  Loop exact(c, 1000.0, 1000.0);
  std::vector<double> ref(300);
  for (std::size_t i = 0; i < ref.size(); ++i) ref[i] = 15.0 * std::sin(2.0 * kPi * 1.5 * static_cast<double>(i) * kDt);
  double previous = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double tau = exact.tick(ref[i]);
    if (i > 0) BOOST_TEST(tau == previous, boost::test_tools::tolerance(1e-9));  // one tick late, exact
    previous = ref[i];
  }
  Loop soft(c, 1000.0, 800.0);  // the servo is 20 % softer than its model says
  double tau = 0.0;
  for (int i = 0; i < 1000; ++i) tau = soft.tick(10.0);
  BOOST_TEST(std::abs(tau - 10.0) < 0.05);
  Loop first(c, 1000.0, 800.0);
  BOOST_TEST(std::abs(first.tick(10.0) - 0.0) < 1e-12);
  BOOST_TEST(std::abs(first.tick(10.0) - 8.0) < 1e-9);  // the model's error, before any correction
}

namespace {
// A servo on a light rotor behind a spring k to a held link (θ_l = 0): within a tick the rotor settles where
// the servo's torque equals the spring's, θ_r = k_p θ_d / (k_p + k); the encoder reads θ_r, the F/T k θ_r.
struct SeriesSpring {
  AdmittanceTorqueTracking adm;
  double kp, k, theta_r{0.0};
  VecX pos{VecX::Zero(1)};
  SeriesSpring(const AdmittanceConfig& c, double kp_, double k_, bool told)
      : adm(c, one(kp_), one(0.0), one(1e6), kDt, told ? one(k_) : VecX()), kp(kp_), k(k_) {}
  double tick(double tau_d) {  // → the spring's torque this tick
    const double tau = k * theta_r;
    adm.update(one(tau_d), one(tau), one(theta_r), one(0.0), pos);
    theta_r = kp * pos[0] / (kp + k);
    return tau;
  }
};
}  // namespace

BOOST_AUTO_TEST_CASE(behind_a_spring_the_inverse_adds_the_springs_deflection) {
  AdmittanceConfig c;  // feedforward on
  SeriesSpring told(c, 2000.0, 1000.0, true), rigid(c, 2000.0, 1000.0, false);
  told.tick(10.0);
  rigid.tick(10.0);
  told.tick(10.0);
  rigid.tick(10.0);
  for (int i = 0; i < 2; ++i) {
    BOOST_TEST(std::abs(told.tick(10.0) - 10.0) < 0.2);  // on τ_d from the next tick (ε's first-tick share left)
    BOOST_TEST(std::abs(rigid.tick(10.0) - 10.0) > 1.5);  // a rigid inverse blends τ_d with τ_now, 1 : 2
  }
  double tau = 0.0;
  for (int i = 0; i < 2000; ++i) tau = told.tick(10.0);
  BOOST_TEST(std::abs(tau - 10.0) < 1e-3);
  BOOST_CHECK_THROW(AdmittanceTorqueTracking(c, one(1.0), one(0.0), one(1.0), kDt, VecX::Ones(2)),
                    std::invalid_argument);
  BOOST_CHECK_THROW(AdmittanceTorqueTracking(c, one(1.0), one(0.0), one(1.0), kDt, one(-5.0)), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(first_tick_is_the_servo_inverse_and_the_servo_torque_follows) {
  AdmittanceConfig c;
  AdmittanceTorqueTracking adm(c, one(800.0), one(20.0), one(50.0), kDt);
  VecX pos(1), tau(1);
  adm.servoTorque(one(0.3), one(0.5), tau);
  BOOST_TEST(tau[0] == 0.0);  // not primed: a servo that was never given a reference applies nothing
  adm.update(one(12.0), one(3.0), one(0.3), one(0.5), pos);
  BOOST_TEST(pos[0] == 0.3 + (12.0 + 20.0 * 0.5) / 800.0, boost::test_tools::tolerance(1e-12));
  adm.servoTorque(one(0.3), one(0.5), tau);
  BOOST_TEST(tau[0] == 12.0, boost::test_tools::tolerance(1e-9));  // k_p (θ_d − θ) − k_d θ̇
  adm.reset();
  BOOST_TEST(!adm.primed());
}

BOOST_AUTO_TEST_CASE(the_reference_does_not_wind_up_and_non_finite_inputs_hold_it) {
  for (const bool ff : {false, true}) {
    AdmittanceConfig c;
    c.feedforward = ff;
    AdmittanceTorqueTracking adm(c, one(500.0), one(5.0), one(40.0), kDt);
    VecX pos(1), tau(1);
    for (int i = 0; i < 5000; ++i) adm.update(one(1000.0), one(0.0), one(0.1), one(-2.0), pos);
    BOOST_TEST(pos[0] <= 0.1 + (40.0 + 5.0 * 2.0) / 500.0 + 1e-12);
    adm.servoTorque(one(0.1), one(-2.0), tau);
    BOOST_TEST(tau[0] == 40.0);  // the servo's limit
    const double held = pos[0];
    const double nan = std::numeric_limits<double>::quiet_NaN();
    adm.update(one(nan), one(0.0), one(0.1), one(0.0), pos);
    BOOST_TEST(pos[0] == held);
    adm.update(one(1.0), one(std::numeric_limits<double>::infinity()), one(0.1), one(0.0), pos);
    BOOST_TEST(pos[0] == held);
  }
}

BOOST_AUTO_TEST_CASE(bad_configuration_names_the_field) {
  AdmittanceConfig c;
  c.stiffness_scale = 0.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "stiffness_scale"));
  c = AdmittanceConfig{};
  c.damping_time = std::numeric_limits<double>::quiet_NaN();
  BOOST_TEST(poise::test::validateThrowsNaming(c, "damping_time"));
  BOOST_CHECK_THROW(AdmittanceTorqueTracking(AdmittanceConfig{}, one(0.0), one(0.0), one(1.0), kDt), std::invalid_argument);
  BOOST_CHECK_THROW(AdmittanceTorqueTracking(AdmittanceConfig{}, VecX::Ones(2), one(0.0), one(1.0), kDt),
                    std::invalid_argument);
  BOOST_CHECK_THROW(AdmittanceTorqueTracking(AdmittanceConfig{}, one(1.0), one(0.0), one(1.0), 0.0), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(update_does_not_allocate) {
  AdmittanceTorqueTracking adm(AdmittanceConfig{}, VecX::Constant(12, 900.0), VecX::Constant(12, 10.0),
                               VecX::Constant(12, 80.0), kDt);
  VecX tau_d = VecX::Zero(12), tau = VecX::Zero(12), q = VecX::Zero(12), qd = VecX::Zero(12), pos(12);
  const long before = poise::test::heapAllocations();
  for (int k = 0; k < 1000; ++k) {
    tau_d.setConstant(std::sin(0.01 * k));
    adm.servoTorque(q, qd, tau);
    adm.update(tau_d, tau, q, qd, pos);
  }
  BOOST_TEST(poise::test::heapAllocations() - before == 0);
}
