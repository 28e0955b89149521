// loadRtConfig / parseRtConfig: the files `poise rt-config` writes load and
// round-trip into the C++ structs; every kind of bad input is rejected at
// load time with the file, the dotted field, the value and what was expected.
#define BOOST_TEST_MODULE rt_config
#include <boost/test/unit_test.hpp>

#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>

#include "poise/config/rt_config.hpp"

using namespace poise;
using namespace poise::rt;

namespace {

YAML::Node base() { return YAML::LoadFile(POISE_RT_CAN_YAML); }

/// The message of the std::invalid_argument that parsing `root` throws ("" if none).
std::string errorOf(const YAML::Node& root) {
  try {
    parseRtConfig(YAML::Dump(root), POISE_RT_CAN_YAML);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

void expectError(const std::function<void(YAML::Node&)>& edit, std::initializer_list<const char*> parts) {
  YAML::Node root = base();
  edit(root);
  const std::string msg = errorOf(root);
  BOOST_TEST_INFO("message: " << msg);
  BOOST_TEST(!msg.empty());
  BOOST_TEST(contains(msg, "rt.yaml: "));
  for (const char* p : parts) {
    BOOST_TEST_INFO("expected part: " << p << " in: " << msg);
    BOOST_TEST(contains(msg, p));
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(generated_files_load_with_their_values) {
  const RtConfig can = loadRtConfig(POISE_RT_CAN_YAML);
  BOOST_TEST(can.robot.actuator_names.size() == 21u);
  BOOST_TEST((can.bus.kind == BusKind::kCanMit));
  BOOST_TEST(can.bus.numActuators() == 21);
  BOOST_TEST(can.bus.can.motors[3].can_id == 4);
  BOOST_TEST((can.loop.clock == LoopClock::kBus));
  BOOST_TEST((can.controller.actuator_names == can.robot.actuator_names));
  BOOST_TEST(can.controller.momentum.joints.size() == 9u);
  BOOST_TEST(can.controller.wbc.knees.size() == 2u);
  BOOST_TEST(can.robot.armature.size() > 0u);
  BOOST_TEST(can.loop.stand_pose.size() == 21u);
  BOOST_TEST(contains(can.robot.urdf_path, "/rt_can_mit/pa45.urdf"));  // resolved against the file's directory

  const RtConfig ecat = loadRtConfig(POISE_RT_ECAT_YAML);
  BOOST_TEST((ecat.bus.kind == BusKind::kEthercat));
  BOOST_TEST(ecat.bus.ethercat.drives.size() == 21u);
  BOOST_TEST((ecat.bus.ethercat.mode == ethercat::OperationMode::kCyclicSyncTorque));
}

BOOST_AUTO_TEST_CASE(a_value_given_in_the_file_reaches_the_struct) {
  YAML::Node root = base();
  root["controller"]["wbc"]["kp_com"] = 123.5;
  root["controller"]["momentum"]["enabled"] = false;
  root["safety"]["watchdog_timeout"] = 0.004;
  root["bus"]["can"]["motors"][2]["channel"]["torque_limit"] = 7.25;
  const RtConfig c = parseRtConfig(YAML::Dump(root), POISE_RT_CAN_YAML);
  BOOST_TEST(c.controller.wbc.kp_com == 123.5);
  BOOST_TEST(!c.controller.momentum.enabled);
  BOOST_TEST(c.safety.watchdog_timeout == 0.004);
  BOOST_TEST(c.bus.can.motors[2].channel.torque_limit == 7.25);
}

BOOST_AUTO_TEST_CASE(unknown_keys_name_the_path_and_the_closest_key) {
  expectError([](YAML::Node& r) { r["controller"]["wbc"]["kp_comm"] = 1.0; },
              {"controller.wbc.kp_comm", "unknown key", "did you mean 'kp_com'"});
  expectError([](YAML::Node& r) { r["loop"]["priorty"] = 10; }, {"loop.priorty", "did you mean 'priority'"});
  expectError([](YAML::Node& r) { r["extra_section"] = 1; }, {"extra_section", "unknown key"});
}

BOOST_AUTO_TEST_CASE(wrong_types_and_ranges_name_field_value_and_expectation) {
  expectError([](YAML::Node& r) { r["controller"]["wbc"]["kp_com"] = "stiff"; },
              {"controller.wbc.kp_com = stiff", "expected a number"});
  expectError([](YAML::Node& r) { r["bus"]["can"]["motors"][3]["can_id"] = 300; },
              {"bus.can.motors[3].can_id = 300", "an integer in [0, 255]"});
  expectError([](YAML::Node& r) { r["loop"]["priority"] = 120; }, {"loop.priority", "1..99"});
  expectError([](YAML::Node& r) { r["loop"]["log_capacity"] = 1000; }, {"loop.log_capacity", "power of two"});
  expectError([](YAML::Node& r) { r["loop"]["busy_wait"] = 0.001; }, {"loop.busy_wait = 0.001", "[0, loop.period)"});
  expectError([](YAML::Node& r) { r["loop"]["busy_wait"] = -1e-4; }, {"loop.busy_wait", "[0, period)"});
  expectError([](YAML::Node& r) { r["loop"]["clock"] = "wallclock"; }, {"loop.clock = wallclock", "realtime bus"});
  expectError([](YAML::Node& r) { r["bus"]["kind"] = "profibus"; }, {"bus.kind = profibus", "can_mit ethercat"});
  expectError([](YAML::Node& r) { r["safety"]["watchdog_timeout"] = 0.0; }, {"safety.watchdog_timeout", "(0, 1]"});
  expectError([](YAML::Node& r) { r["loop"]["lock_memory"] = "maybe"; }, {"loop.lock_memory = maybe", "a bool"});
  expectError([](YAML::Node& r) { r["robot"]["ankle_geometry"][1]["chain_a"]["rod_length"] = -0.3; },
              {"robot.ankle_geometry[1]"});
}

BOOST_AUTO_TEST_CASE(cross_section_checks) {
  // one motor too few for the 21 actuators
  expectError([](YAML::Node& r) { r["bus"]["can"]["motors"].remove(r["bus"]["can"]["motors"].size() - 1); },
              {"bus.can.motors", "20 entries", "one per robot.actuator_names (21)"});
  expectError([](YAML::Node& r) { r["loop"]["period"] = 0.002; }, {"loop.period", "controller.dt"});
  expectError([](YAML::Node& r) { r["loop"]["stand_pose"]["left_tail"] = 0.1; },
              {"loop.stand_pose.left_tail", "robot.actuator_names"});
  expectError([](YAML::Node& r) { r["robot"]["urdf"] = "missing.urdf"; }, {"robot.urdf", "missing.urdf", "an existing file"});
  expectError([](YAML::Node& r) { r["controller"]["actuator_names"] = YAML::Load("[a, b]"); },
              {"controller.actuator_names", "robot.actuator_names"});
  expectError([](YAML::Node& r) { r["bus"]["can_udp"]["local_port"] = 0; }, {"bus.can_udp.local_port"});
  // the nested C++ validate() messages come back with their YAML path
  expectError([](YAML::Node& r) { r["bus"]["can"]["motors"][5]["can_id"] = 2; }, {"bus.can: ", "can_id"});
  expectError([](YAML::Node& r) { r["controller"]["wbc"]["friction"] = -1.0; }, {"controller.wbc.friction"});
}

BOOST_AUTO_TEST_CASE(unreadable_or_invalid_yaml_is_rejected) {
  BOOST_CHECK_THROW(loadRtConfig("/nonexistent/rt.yaml"), std::invalid_argument);
  BOOST_CHECK_THROW(parseRtConfig("robot: [unclosed", "x.yaml"), std::invalid_argument);
  BOOST_CHECK_THROW(parseRtConfig("- a\n- b\n", "x.yaml"), std::invalid_argument);
}
