// TorsoAttitude (Foot Tilting §III-C eq. 13 with the MAHRU-R paper's integral term): one
// step against the closed form, the integrating action while the torso is
// held tilted, convergence with a lagging torso, the rate bound, the
// anti-windup clamp, switched off, bad input, bad configuration, zero
// allocations per update.
#define BOOST_TEST_MODULE torso_attitude
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "poise/control/balance/torso_attitude.hpp"
#include "poise/estimation/so3.hpp"
#include "support/allocation_counter.hpp"
#include "support/validation.hpp"

using namespace poise;

namespace {
constexpr double kDt = 0.001;
constexpr double kPi = 3.14159265358979323846;
Mat3 pitch(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }
Mat3 roll(double a) { return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(); }

}  // namespace

BOOST_AUTO_TEST_CASE(one_step_matches_the_closed_form) {
  TorsoAttitudeConfig c;  // 004's gains: kp 2, kd 0.2
  TorsoAttitude law(c);
  law.reset(Mat3::Identity());
  const Vec3 omega_t(0.05, 0.3, 0.0);
  BOOST_TEST(law.update(pitch(0.1) * roll(0.02), omega_t, kDt));
  const Vec3 e = so3::log((pitch(0.1) * roll(0.02)).transpose());
  const Vec3 w = 2.0 * e - 0.2 * omega_t;
  BOOST_TEST((law.error() - e).norm() < 1e-12);
  BOOST_TEST((law.desiredRate() - w).norm() < 1e-12);
  BOOST_TEST((law.desired() - so3::exp(w * kDt)).norm() < 1e-12);
  // pitched forward (+y) and pitching further: the reference rate is backward
  BOOST_TEST(law.desiredRate().y() < 0.0);
}

BOOST_AUTO_TEST_CASE(euler_rate_map_and_angles_agree_with_the_rotation) {
  const Vec3 rpy(0.2, -0.3, 2.5);
  const Mat3 R = Eigen::AngleAxisd(rpy[2], Vec3::UnitZ()).toRotationMatrix() * pitch(rpy[1]) * roll(rpy[0]);
  BOOST_TEST((rollPitchYaw(R) - rpy).norm() < 1e-12);
  // ω_world = T(φ) φ̇: the rotation over a small step of the angles, against finite differences
  const Vec3 rate(0.3, -0.7, 1.1);
  const double h = 1e-6;
  const Vec3 rpy2 = rpy + h * rate;
  const Mat3 R2 = Eigen::AngleAxisd(rpy2[2], Vec3::UnitZ()).toRotationMatrix() * pitch(rpy2[1]) * roll(rpy2[0]);
  const Vec3 omega_fd = so3::log(R2 * R.transpose()) / h;
  BOOST_TEST((eulerRateMap(rpy) * rate - omega_fd).norm() < 1e-5);
  BOOST_TEST(std::abs(wrapAngles(Vec3(3.5, -3.5, 0.1))[0] - (3.5 - 2.0 * kPi)) < 1e-12);
}

BOOST_AUTO_TEST_CASE(euler_rates_form_is_maharus_law) {
  TorsoAttitudeConfig c;
  c.euler_rates = true;
  c.ki = 1.0;
  TorsoAttitude law(c);
  const Mat3 R_ref = Eigen::AngleAxisd(0.4, Vec3::UnitZ()).toRotationMatrix();  // a yawed posture
  law.reset(R_ref);
  const Mat3 R_t = R_ref * pitch(0.1) * roll(-0.05);
  const Vec3 omega_t(0.05, 0.3, -0.1);
  BOOST_TEST(law.update(R_t, omega_t, kDt));
  const Vec3 phi = rollPitchYaw(R_t);
  const Vec3 e = wrapAngles(rollPitchYaw(R_ref) - phi);
  const Vec3 w = eulerRateMap(phi) * (2.0 * e + 1.0 * e * kDt) - 0.2 * omega_t;
  BOOST_TEST((law.desiredRate() - w).norm() < 1e-12);
  // for small errors it is the rotation-vector law's rate, to first order
  TorsoAttitude rv{TorsoAttitudeConfig{}};
  rv.reset(R_ref);
  rv.update(R_t, omega_t, kDt);
  BOOST_TEST((law.desiredRate() - rv.desiredRate()).norm() < 0.02);
}

BOOST_AUTO_TEST_CASE(a_torso_held_tilted_drives_the_reference_past_upright) {
  // R_d integrates ω_d: while the torso stays tilted, the reference keeps
  // moving to the other side, so the torso task pulls ever harder (the law's
  // integrating action on the torso error).
  TorsoAttitude law(TorsoAttitudeConfig{});
  law.reset(Mat3::Identity());
  for (int k = 0; k < 500; ++k) law.update(pitch(0.05), Vec3::Zero(), kDt);
  const double pitch_d = so3::log(law.desired()).y();
  BOOST_TEST(pitch_d == -2.0 * 0.05 * 0.5, boost::test_tools::tolerance(1e-9));  // −kp·e·t
}

BOOST_AUTO_TEST_CASE(a_lagging_torso_converges_to_the_reference) {
  // The torso follows R_d through a first-order lag (time constant 50 ms), the
  // way the WBC's torso task tracks it; from 0.2 rad it settles upright.
  TorsoAttitude law(TorsoAttitudeConfig{});
  law.reset(Mat3::Identity());
  Mat3 R_t = pitch(0.2);
  Vec3 omega = Vec3::Zero();
  double worst_late = 0.0;
  for (int k = 0; k < 8000; ++k) {
    BOOST_TEST_REQUIRE(law.update(R_t, omega, kDt));
    omega = 20.0 * so3::log(law.desired() * R_t.transpose());
    R_t = so3::exp(omega * kDt) * R_t;
    if (k >= 6000) worst_late = std::max(worst_late, so3::log(R_t).norm());
  }
  BOOST_TEST(worst_late < 1e-3);
}

BOOST_AUTO_TEST_CASE(the_rate_reference_is_bounded) {
  TorsoAttitudeConfig c;
  c.max_rate = 0.5;
  TorsoAttitude law(c);
  law.reset(Mat3::Identity());
  law.update(pitch(1.0), Vec3(0.0, 2.0, 0.0), kDt);  // unbounded: |2·(−1) − 0.2·2| = 2.4
  BOOST_TEST(law.desiredRate().norm() == 0.5, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(law.desiredRate().y() < 0.0);
}

BOOST_AUTO_TEST_CASE(the_integral_term_winds_up_only_to_its_limit) {
  TorsoAttitudeConfig c;
  c.kp = 0.0;
  c.kd = 0.0;
  c.ki = 3.0;
  c.integral_limit = 0.01;
  TorsoAttitude law(c);
  law.reset(Mat3::Identity());
  law.update(roll(0.1), Vec3::Zero(), kDt);
  BOOST_TEST(law.desiredRate().x() == -3.0 * 0.1 * kDt, boost::test_tools::tolerance(1e-9));
  for (int k = 0; k < 2000; ++k) law.update(roll(0.1), Vec3::Zero(), kDt);  // ∫e would reach −0.2
  BOOST_TEST(law.desiredRate().x() == -3.0 * 0.01, boost::test_tools::tolerance(1e-9));
}

BOOST_AUTO_TEST_CASE(switched_off_it_holds_the_standing_orientation) {
  TorsoAttitudeConfig c;
  c.enabled = false;
  TorsoAttitude law(c);
  const Mat3 R_ref = roll(0.03);
  law.reset(R_ref);
  law.update(pitch(0.2), Vec3(0.0, 1.0, 0.0), kDt);
  BOOST_TEST((law.desired() - R_ref).norm() < 1e-15);
  BOOST_TEST(law.desiredRate().norm() == 0.0);
  BOOST_TEST(law.error().norm() > 0.19);  // still reported
}

BOOST_AUTO_TEST_CASE(non_finite_input_keeps_the_reference_and_stops_its_rate) {
  TorsoAttitude law(TorsoAttitudeConfig{});
  law.reset(Mat3::Identity());
  law.update(pitch(0.1), Vec3::Zero(), kDt);
  const Mat3 R_d = law.desired();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  BOOST_TEST(!law.update(pitch(0.1), Vec3(nan, 0.0, 0.0), kDt));
  BOOST_TEST(!law.update(pitch(nan), Vec3::Zero(), kDt));
  BOOST_TEST(!law.update(pitch(0.1), Vec3::Zero(), 0.0));
  BOOST_TEST((law.desired() - R_d).norm() == 0.0);
  BOOST_TEST(law.desiredRate().norm() == 0.0);
  BOOST_TEST(law.desired().allFinite());
}

BOOST_AUTO_TEST_CASE(the_default_integral_gain_follows_the_controller) {
  TorsoAttitudeConfig c;  // ki < 0: the controller's default
  c.kp = 3.0;
  c.kd = 0.25;
  const double ki = 9.0 / 5.0;  // K_p²/(4 (1 + K_d)): (1 + K_d) s² + K_p s + K_i critically damped
  BOOST_TEST(c.effectiveKi(false) == 0.0);
  BOOST_TEST(c.effectiveKi(true) == ki, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(TorsoAttitude(c, true).config().ki == ki, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(TorsoAttitude(c).config().ki == 0.0);
  // with the ankles' vibration damping, which reads the pelvis's rate as sway: no integral
  BOOST_TEST(c.effectiveKi(true, true) == 0.0);
  BOOST_TEST(TorsoAttitude(c, true, true).config().ki == 0.0);
  // the kinematic default integrates: a torso held tilted drives the rate reference on
  TorsoAttitude kin(c, true), wbc(c, false);
  kin.reset(Mat3::Identity());
  wbc.reset(Mat3::Identity());
  for (int i = 0; i < 1000; ++i) {
    kin.update(pitch(0.05), Vec3::Zero(), kDt);
    wbc.update(pitch(0.05), Vec3::Zero(), kDt);
  }
  BOOST_TEST(std::abs(kin.desiredRate().y() - (-3.0 * 0.05 - ki * 0.05 * 1.0)) < 1e-9);
  BOOST_TEST(std::abs(wbc.desiredRate().y() - (-3.0 * 0.05)) < 1e-12);
  c.ki = 0.5;  // given: kept under either controller
  BOOST_TEST(c.effectiveKi(true) == 0.5);
  BOOST_TEST(c.effectiveKi(false) == 0.5);
  c.ki = 0.0;
  BOOST_TEST(c.effectiveKi(true) == 0.0);
}

BOOST_AUTO_TEST_CASE(bad_configuration_names_the_field) {
  TorsoAttitudeConfig c;
  c.kp = -1.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "TorsoAttitudeConfig.kp = -1: expected a finite value >= 0"));
  c = TorsoAttitudeConfig{};
  c.max_rate = 0.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "TorsoAttitudeConfig.max_rate = 0: expected a finite value > 0"));
  c = TorsoAttitudeConfig{};
  c.kd = std::numeric_limits<double>::infinity();
  BOOST_TEST(poise::test::validateThrowsNaming(c, "TorsoAttitudeConfig.kd"));
  BOOST_CHECK_THROW(TorsoAttitude{c}, std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(update_does_not_allocate) {
  TorsoAttitudeConfig c;
  c.ki = 1.0;
  TorsoAttitude law(c);
  law.reset(Mat3::Identity());
  const long before = poise::test::heapAllocations();
  for (int k = 0; k < 1000; ++k) law.update(pitch(0.1 * std::sin(0.01 * k)), Vec3(0.0, 0.1, 0.0), kDt);
  BOOST_TEST(poise::test::heapAllocations() - before == 0);
}
