// PostureWave: nothing before its start, the ramp into offset + amplitude sin, its rate against the finite
// difference of its position, unknown joints and mismatched lists refused naming the field.
#define BOOST_TEST_MODULE posture_wave
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/control/balance/posture_wave.hpp"
#include "support/pa45_model.hpp"
#include "support/validation.hpp"

using namespace poise;
using poise::test::pa45Model;

namespace {
PostureWaveConfig greeting() {
  PostureWaveConfig c;
  c.joints = {"left_shoulder_roll", "left_elbow"};
  c.offset = Vec2(1.2, -1.0);
  c.amplitude = Vec2(0.3, 0.4);
  c.frequency = 1.0;
  c.start = 1.0;
  c.ramp = 0.5;
  return c;
}
}  // namespace

BOOST_AUTO_TEST_CASE(ramps_into_its_wave_with_the_rate_of_its_position) {
  const RobotModel& model = pa45Model();
  const PostureWave wave(model, greeting());
  const int nj = model.numJoints();
  const int roll = model.jointIndex("left_shoulder_roll"), elbow = model.jointIndex("left_elbow");
  auto at = [&](double t, VecX& q, VecX& v) {
    q.setZero(nj);
    v.setZero(nj);
    wave.apply(t, q, v);
  };
  VecX q, v, qp, vp, qm, vm;
  at(0.9, q, v);
  BOOST_TEST(q.norm() == 0.0);
  BOOST_TEST(v.norm() == 0.0);
  at(3.0, q, v);  // ramped: offset + amplitude sin(2π · 2)
  BOOST_TEST(std::abs(q[roll] - 1.2) < 1e-12);
  BOOST_TEST(std::abs(q[elbow] + 1.0) < 1e-12);
  BOOST_TEST(std::abs(v[elbow] - 0.4 * 2.0 * M_PI) < 1e-9);
  q[roll] = q[elbow] = 0.0;
  BOOST_TEST(q.norm() == 0.0);  // no other joint moves
  for (double t : {1.1, 1.3, 1.45, 2.2, 3.7}) {
    const double h = 1e-6;
    at(t, q, v);
    at(t + h, qp, vp);
    at(t - h, qm, vm);
    BOOST_TEST(((qp - qm) / (2.0 * h) - v).norm() < 1e-6, "t = " << t);
  }
}

BOOST_AUTO_TEST_CASE(refuses_an_unknown_joint_and_mismatched_lists) {
  const RobotModel& model = pa45Model();
  PostureWaveConfig c = greeting();
  c.joints[1] = "left_wing";
  BOOST_CHECK_EXCEPTION(PostureWave(model, c), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("left_wing") != std::string::npos;
  });
  c = greeting();
  c.offset = VecX::Zero(3);
  BOOST_TEST(poise::test::validateThrowsNaming(c, "PostureWaveConfig.offset has 3 values"));
  c = greeting();
  c.amplitude[1] = 4.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "amplitude[left_elbow]"));
  c = greeting();
  c.frequency = 9.0;
  BOOST_TEST(poise::test::validateThrowsNaming(c, "frequency"));
}
