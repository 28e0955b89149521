// BalanceController in closed loop with the simulated closed-chain pa45, all
// in C++: it stands on its own estimator, the whole tick allocates nothing,
// bad sensor input gives damping (never NaN), bad configuration is rejected.
#define BOOST_TEST_MODULE closed_loop
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "poise/control/balance/balance_controller.hpp"
#include "poise/sim/closed_loop.hpp"
#include "support/allocation_counter.hpp"

using namespace poise;

namespace poise {
std::ostream& operator<<(std::ostream& os, ControllerStatus s) { return os << to_string(s); }
}  // namespace poise

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string slurp(const char* path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

const RobotModel& pa45Model() {
  static const RobotModel model = [] {
    RobotModelOptions opt;
    opt.contact_frames = {"left_sole", "right_sole"};
    return RobotModel::fromUrdf(slurp(POISE_PA45_URDF), opt);
  }();
  return model;
}

/// Parses `poise export-robot --ankle-geometry` output.
std::array<AnkleGeometry, 2> pa45Ankles() {
  std::array<AnkleGeometry, 2> g;
  std::istringstream in(slurp(POISE_PA45_ANKLES));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string side, what;
    ls >> side >> what;
    AnkleGeometry& a = g[side == "left" ? 0 : 1];
    if (what == "limits") {
      ls >> a.roll_min >> a.roll_max >> a.pitch_min >> a.pitch_max >> a.crank_min >> a.crank_max;
      continue;
    }
    AnkleChain& c = what == "a" ? a.chain_a : a.chain_b;
    for (int i = 0; i < 3; ++i) ls >> c.axis_point_shank[i];
    for (int i = 0; i < 3; ++i) ls >> c.axis_dir_shank[i];
    for (int i = 0; i < 3; ++i) ls >> c.crank_zero_dir_shank[i];
    ls >> c.crank_radius >> c.rod_length;
    for (int i = 0; i < 3; ++i) ls >> c.ball_point_foot[i];
  }
  return g;
}

BalanceControllerConfig pa45Config(const sim::MujocoRobot& robot) {
  BalanceControllerConfig c;
  c.actuator_names = robot.actuatorNames();
  c.ankle_geometry = pa45Ankles();
  c.wbc.ankles[0] = {"left_ankle_roll", "left_ankle_pitch", 60.0};
  c.wbc.ankles[1] = {"right_ankle_roll", "right_ankle_pitch", 60.0};
  c.wbc.knees = {{"left_knee", 0.36, 0.36, 30.0 * kPi / 180.0}, {"right_knee", 0.36, 0.36, 30.0 * kPi / 180.0}};
  return c;
}

sim::MujocoRobot makeRobot() {
  sim::MujocoRobotOptions o;
  o.xml = slurp(POISE_PA45_CLOSED_MJCF);
  return sim::MujocoRobot(o);
}

}  // namespace

BOOST_AUTO_TEST_CASE(stands_on_its_own_estimator) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), pa45Config(robot));
  ClosedLoopSimulation loop(robot, controller);
  const ClosedLoopSummary s = loop.run(1.5, {});
  BOOST_TEST_MESSAGE("stand 1.5 s: vel rmse " << s.estimator_velocity_rmse_mps << " m/s, orientation rmse "
                                              << s.estimator_orientation_rmse_deg << " deg, drift " << s.com_drift_mm
                                              << " mm, tick median " << s.tick_us_median << " us");
  BOOST_TEST(!s.fell);
  BOOST_TEST(s.qp_failures == 0);
  BOOST_TEST(s.damping_ticks == 0);
  BOOST_TEST(s.com_drift_mm < 5.0);
  BOOST_TEST(s.estimator_velocity_rmse_mps < 0.03);
  BOOST_TEST(s.estimator_orientation_rmse_deg < 0.5);
}

BOOST_AUTO_TEST_CASE(a_strong_push_is_reported_as_a_fall) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), pa45Config(robot));
  ClosedLoopSimulation loop(robot, controller);
  const ClosedLoopSummary s = loop.run(3.0, {Push{Vec3(400.0, 0.0, 0.0), 0.5, 0.1}});  // 40 N·s ≫ any ankle strategy
  BOOST_TEST(s.fell);
  BOOST_TEST(!s.fall_reason.empty());
  BOOST_TEST(s.duration_s < 3.0);
}

BOOST_AUTO_TEST_CASE(the_whole_tick_does_not_allocate) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), pa45Config(robot));
  ClosedLoopSimulation loop(robot, controller);
  loop.run(0.05, {});  // settles, activates, warms the QP up
  SensorFrame frame;
  frame.resize(robot.numActuators());
  ActuatorCommand cmd;
  cmd.resize(robot.numActuators());
  for (int i = 0; i < 20; ++i) {
    robot.readSensors(frame);
    controller.update(frame, cmd);
    robot.applyCommand(cmd);
    robot.step();
  }
  long in_tick = 0;
  for (int i = 0; i < 300; ++i) {
    robot.readSensors(frame);
    const long before = poise::test::heapAllocations();
    controller.update(frame, cmd);
    in_tick += poise::test::heapAllocations() - before;
    robot.applyCommand(cmd);
    robot.step();
  }
  BOOST_TEST(in_tick == 0);
}

BOOST_AUTO_TEST_CASE(bad_sensor_values_give_damping_never_nan) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), pa45Config(robot));
  ClosedLoopSimulation loop(robot, controller);
  loop.run(0.05, {});
  SensorFrame frame;
  frame.resize(robot.numActuators());
  ActuatorCommand cmd;
  cmd.resize(robot.numActuators());
  robot.readSensors(frame);
  frame.encoder_position[3] = std::numeric_limits<double>::quiet_NaN();
  BOOST_TEST(controller.update(frame, cmd) == ControllerStatus::kInputFault);
  BOOST_TEST(cmd.torque.allFinite());
  for (int i = 0; i < robot.numActuators(); ++i) {
    BOOST_TEST(std::abs(cmd.torque[i]) <= robot.ctrlUpper()[i] + 1e-12);
    BOOST_TEST(cmd.torque[i] == std::clamp(-controller.config().damping_kd * frame.encoder_velocity[i],
                                           robot.ctrlLower()[i], robot.ctrlUpper()[i]),
               boost::test_tools::tolerance(1e-12));
  }
  frame.encoder_position[3] = 0.0;
  frame.imu.accel.x() = std::numeric_limits<double>::infinity();
  BOOST_TEST(controller.update(frame, cmd) == ControllerStatus::kInputFault);
  BOOST_TEST(cmd.torque.allFinite());
}

BOOST_AUTO_TEST_CASE(configuration_errors_name_the_field) {
  sim::MujocoRobot robot = makeRobot();
  BalanceControllerConfig c = pa45Config(robot);
  c.actuator_names.erase(std::find(c.actuator_names.begin(), c.actuator_names.end(), "left_hip_yaw"));
  BOOST_CHECK_EXCEPTION(BalanceController(pa45Model(), c), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("left_hip_yaw") != std::string::npos;
  });
  c = pa45Config(robot);
  c.dt = 0.5;
  BOOST_CHECK_EXCEPTION(BalanceController(pa45Model(), c), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("BalanceControllerConfig.dt") != std::string::npos;
  });
}
