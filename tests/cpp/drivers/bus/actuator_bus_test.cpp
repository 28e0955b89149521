// ActuatorChannel / set-point sanitizing shared by every bus: the motor ↔
// actuator mapping is an exact round trip, NaN anywhere → damping, torque
// clamped to ±limit in actuator space, negative gains → 0, and validation
// messages that name the field and the value.
#define BOOST_TEST_MODULE actuator_bus
#include <boost/test/unit_test.hpp>

#include "poise/drivers/bus/actuator_bus.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace poise;
using namespace poise::bus;

BOOST_AUTO_TEST_CASE(mapping_round_trip_and_sign) {
  ActuatorChannel ch;
  ch.direction = -1.0;
  ch.zero_offset = 0.4;
  for (double theta : {-2.0, -0.3, 0.0, 1.7}) {
    const double q = ch.toMotorPosition(theta);
    BOOST_TEST(q == -theta + 0.4, boost::test_tools::tolerance(1e-15));
    BOOST_TEST(ch.toActuatorPosition(q) == theta, boost::test_tools::tolerance(1e-15));
  }
  BOOST_TEST(ch.toActuatorVelocity(2.0) == -2.0);
  BOOST_TEST(ch.toActuatorTorque(3.0) == -3.0);
}

BOOST_AUTO_TEST_CASE(sanitize_setpoints) {
  ActuatorChannel ch;
  ch.direction = -1.0;
  ch.zero_offset = 0.1;
  ch.torque_limit = 5.0;
  ch.damping_kd = 1.5;
  ActuatorCommand c;
  c.resize(3);
  c.position << 0.5, 0.0, 0.0;
  c.velocity << 1.0, 0.0, 0.0;
  c.kp << 10.0, -2.0, 0.0;
  c.kd << 0.5, 0.5, std::numeric_limits<double>::quiet_NaN();
  c.torque << 2.0, -9.0, 1.0;
  Setpoint s;
  BOOST_TEST((motorSetpoint(ch, c, 0, s) == SetpointFix::kNone));
  BOOST_TEST(s.position == -0.5 + 0.1, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(s.velocity == -1.0);
  BOOST_TEST(s.kp == 10.0);
  BOOST_TEST(s.torque == -2.0);
  const Setpoint back = toActuatorSetpoint(ch, s);
  BOOST_TEST(back.position == 0.5, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(back.torque == 2.0);
  BOOST_TEST((motorSetpoint(ch, c, 1, s) == SetpointFix::kClamped));
  BOOST_TEST(s.torque == 5.0);  // −9 clamped to −5 in actuator space, mirrored
  BOOST_TEST(s.kp == 0.0);
  BOOST_TEST((motorSetpoint(ch, c, 2, s) == SetpointFix::kDamping));
  BOOST_TEST(s.kp == 0.0);
  BOOST_TEST(s.kd == 1.5);
  BOOST_TEST(s.velocity == 0.0);
  BOOST_TEST(s.torque == 0.0);
  for (double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    c.position[0] = bad;
    BOOST_TEST((motorSetpoint(ch, c, 0, s) == SetpointFix::kDamping));
    BOOST_TEST(std::isfinite(s.position));
  }
  BOOST_TEST(commandSized(c, 3));
  BOOST_TEST(!commandSized(c, 4));
  c.kd.resize(2);
  BOOST_TEST(!commandSized(c, 3));
}

BOOST_AUTO_TEST_CASE(validation_names_field_and_value) {
  auto expectMsg = [](const ActuatorChannel& ch, const std::string& needle) {
    try {
      ch.validate("Owner.ch");
      BOOST_ERROR("no throw: " << needle);
    } catch (const std::invalid_argument& e) {
      BOOST_TEST(std::string(e.what()).find(needle) != std::string::npos, needle << " not in " << e.what());
    }
  };
  ActuatorChannel ch;
  ch.validate("ok");
  ch.direction = 0.0;
  expectMsg(ch, "Owner.ch.direction = 0: expected +1 or −1");
  ch = ActuatorChannel{};
  ch.torque_limit = 0.0;
  expectMsg(ch, "Owner.ch.torque_limit = 0: expected a torque > 0 N·m");
  ch = ActuatorChannel{};
  ch.zero_offset = std::numeric_limits<double>::quiet_NaN();
  expectMsg(ch, "Owner.ch.zero_offset");
  ch = ActuatorChannel{};
  ch.damping_kd = -0.1;
  expectMsg(ch, "Owner.ch.damping_kd = -0.1: expected");
  BOOST_TEST(std::string(to_string(BusReadStatus::kPartial)) == "partial");
  BOOST_TEST(std::string(to_string(BusWriteStatus::kSanitized)) == "sanitized");
}
