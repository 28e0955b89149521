// BalanceController in closed loop with the simulated closed-chain pa45, all
// in C++: it stands on its own estimator, the whole tick allocates nothing,
// bad sensor input gives damping (never NaN), bad configuration is rejected;
// on position servos (the admittance) it stands through a push, allocation-free,
// and a fault holds the servos where they are.
#define BOOST_TEST_MODULE closed_loop
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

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

// pa45's settle hold (its robot.yaml: simulation.settle_kp / settle_kd), as poise.load_robot("pa45") sets it.
void holdPa45Stance(ClosedLoopSimulation& loop, const sim::MujocoRobot& robot) {
  const int n = robot.numActuators();
  loop.setSettleHold(VecX::Constant(n, 400.0), VecX::Constant(n, 10.0));
}

}  // namespace

BOOST_AUTO_TEST_CASE(stands_on_its_own_estimator) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), pa45Config(robot));
  ClosedLoopSimulation loop(robot, controller);
  holdPa45Stance(loop, robot);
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

BOOST_AUTO_TEST_CASE(identical_controllers_fed_the_same_frames_command_the_same_bits) {
  // Runs must repeat bit for bit (a sweep's arms differ only by what they configure). Three controllers, each
  // with its own heap blocks, activated on the same frame and fed the same frames; GMC on, so that its path
  // is covered too. With POISE_QP_AVX2 the QP's rounding depends on the blocks' addresses (CMakeLists.txt).
  sim::MujocoRobot robot = makeRobot();
  BalanceControllerConfig c = pa45Config(robot);
  c.gmc.enabled = true;
  BalanceController settle(pa45Model(), c);
  ClosedLoopSimulation loop(robot, settle);
  holdPa45Stance(loop, robot);
  loop.run(0.05, {});
  std::vector<BalanceController> controllers;
  controllers.reserve(3);
  for (int i = 0; i < 3; ++i) controllers.emplace_back(pa45Model(), c);
  SensorFrame frame;
  frame.resize(robot.numActuators());
  std::vector<ActuatorCommand> cmd(3);
  for (ActuatorCommand& k : cmd) k.resize(robot.numActuators());
  robot.readSensors(frame);
  for (BalanceController& k : controllers) BOOST_TEST_REQUIRE(k.activate(frame));
  double differs = 0.0;
  for (int tick = 0; tick < 200; ++tick) {
    robot.readSensors(frame);
    for (int i = 0; i < 3; ++i) controllers[static_cast<std::size_t>(i)].update(frame, cmd[static_cast<std::size_t>(i)]);
    for (int i = 1; i < 3; ++i)
      differs = std::max(differs, (cmd[static_cast<std::size_t>(i)].torque - cmd[0].torque).cwiseAbs().maxCoeff());
    robot.applyCommand(cmd[0]);
    robot.step();
  }
  BOOST_TEST_MESSAGE("largest torque difference between the controllers: " << differs << " N·m");
#if POISE_QP_AVX2
  BOOST_TEST(differs < 1e-9);
#else
  BOOST_TEST(differs == 0.0);
#endif
}

BOOST_AUTO_TEST_CASE(a_strong_push_is_reported_as_a_fall) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), pa45Config(robot));
  ClosedLoopSimulation loop(robot, controller);
  holdPa45Stance(loop, robot);
  const ClosedLoopSummary s = loop.run(3.0, {Push{Vec3(400.0, 0.0, 0.0), 0.5, 0.1}});  // 40 N·s ≫ any ankle strategy
  BOOST_TEST(s.fell);
  BOOST_TEST(!s.fall_reason.empty());
  BOOST_TEST(s.duration_s < 3.0);
}

BOOST_AUTO_TEST_CASE(the_whole_tick_does_not_allocate) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), pa45Config(robot));
  ClosedLoopSimulation loop(robot, controller);
  holdPa45Stance(loop, robot);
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

namespace {
struct PushAllocations {
  long in_tick{0};             // heap allocations inside controller.update after the warm-up
  bool hip_strategy{false};    // momentum coordination's hip strategy was on at some tick
  double max_recovery_level{0.0};
  double min_capture_point_margin{1e9};  // [m]
  int gmc_ok_ticks{0};                   // Global Motion Control's tick status ok (gmc.enabled)
  int recovery_steps{0};                 // standing's recovery steps taken (recovery_step.enabled)
  bool swung{false};                     // a foot was out of contact (the step's swing)
  double max_gmc_rate_mismatch{0.0};     // max |l̇_ref − GMC's τ| over the ticks GMC fed [N·m]
  double com_error_end{0.0};             // horizontal |CoM − its reference| at the end [m]
  bool fell{false};
};

/// A forward push of force_x [N] for 0.1 s on the standing robot: 1500 ticks, allocations counted.
PushAllocations allocationsThroughAPush(const BalanceControllerConfig& config, double force_x) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), config);
  ClosedLoopSimulation loop(robot, controller);
  holdPa45Stance(loop, robot);
  loop.run(0.05, {});
  SensorFrame frame;
  frame.resize(robot.numActuators());
  ActuatorCommand cmd;
  cmd.resize(robot.numActuators());
  const int pelvis = robot.bodyId("pelvis");
  PushAllocations r;
  for (int i = 0; i < 1500; ++i) {
    robot.applyExternalForce(pelvis, Vec3(i >= 100 && i < 200 ? force_x : 0.0, 0.0, 0.0), Vec3::Zero());
    robot.readSensors(frame);
    const long before = poise::test::heapAllocations();
    controller.update(frame, cmd);
    if (i >= 20) r.in_tick += poise::test::heapAllocations() - before;  // (first ticks: warm-up)
    r.hip_strategy = r.hip_strategy || controller.telemetry().momentum.hip_strategy;
    r.max_recovery_level = std::max(r.max_recovery_level, controller.telemetry().push_recovery_level);
    r.min_capture_point_margin =
        std::min(r.min_capture_point_margin, controller.telemetry().indicators.capture_point_margin);
    const BalanceTelemetry& tel = controller.telemetry();
    if (config.gmc.enabled && tel.gmc.status != gmc::GmcStatus::kFallback) {
      r.gmc_ok_ticks += tel.gmc.status == gmc::GmcStatus::kOk ? 1 : 0;
      r.max_gmc_rate_mismatch =
          std::max(r.max_gmc_rate_mismatch, (tel.momentum.l_dot_ref - tel.gmc.forcing.head<3>()).norm());
    }
    r.recovery_steps = tel.recovery_step.steps;
    r.swung = r.swung || !tel.contact[0] || !tel.contact[1];
    r.fell = r.fell || robot.basePosition().z() < 0.5;
    robot.applyCommand(cmd);
    robot.step();
  }
  r.com_error_end = (controller.telemetry().p_com - controller.telemetry().p_com_ref).head<2>().norm();
  return r;
}
}  // namespace

BOOST_AUTO_TEST_CASE(the_whole_tick_does_not_allocate_through_a_push) {
  // The CoP saturates at the toe, the hip strategy engages and releases, WBC
  // inequalities enter and leave the active set.
  sim::MujocoRobot robot = makeRobot();
  const PushAllocations r = allocationsThroughAPush(pa45Config(robot), 90.0);  // 9 N·s
  BOOST_TEST(r.hip_strategy);  // the push did reach the saturated regime
  BOOST_TEST(r.in_tick == 0);
}

BOOST_AUTO_TEST_CASE(the_whole_tick_does_not_allocate_when_rows_enter_the_factor_together) {
  // At 15 N·s several rows enter ProxQP's LDLᵀ at once: ProxQP 0.8 allocated
  // an Eigen temporary there (6 of 1500 ticks) before poise/common/proxqp_dense.hpp.
  sim::MujocoRobot robot = makeRobot();
  const PushAllocations r = allocationsThroughAPush(pa45Config(robot), 150.0);  // 15 N·s
  BOOST_TEST(r.hip_strategy);
  BOOST_TEST(r.in_tick == 0);
}

BOOST_AUTO_TEST_CASE(the_whole_tick_does_not_allocate_through_a_push_recovery) {
  // Push recovery on, with pa45's held roll row; a 12 N·s push engages it through
  // a wide trigger margin (8 cm; at 9 N·s the capture point came within 8.1 cm).
  sim::MujocoRobot robot = makeRobot();
  BalanceControllerConfig c = pa45Config(robot);
  c.push_recovery.enabled = true;
  c.push_recovery.trigger_margin = 0.08;
  c.push_recovery.com_weight_scale = 5.0;
  c.push_recovery.com_kd_scale = 1.5;
  c.push_recovery.held_roll_momentum_weight_scale = 10.0;
  c.push_recovery.held_roll_momentum_damping = 2.0;
  const PushAllocations r = allocationsThroughAPush(c, 120.0);
  BOOST_TEST_MESSAGE("capture point margin min " << r.min_capture_point_margin << " m");
  BOOST_TEST(r.max_recovery_level == 1.0);  // the mode (and its held roll row) did act
  BOOST_TEST(r.in_tick == 0);
}

BOOST_AUTO_TEST_CASE(the_whole_tick_does_not_allocate_through_a_recovery_step) {
  // A 26 N·s push the flat feet cannot hold: the recovery step unloads a foot, swings it (re-planned every
  // tick), lands it and hands back; the swing task's and the contacts' rows enter and leave the QP.
  sim::MujocoRobot robot = makeRobot();
  BalanceControllerConfig c = pa45Config(robot);
  RecoveryStepConfig& rs = c.recovery_step;
  rs.enabled = true;
  rs.gait.start_shift_duration = rs.gait.unload_ramp_duration;  // unload at once
  rs.gait.full_normal_force = c.wbc.max_normal_force;
  rs.gait.min_touchdown_fraction = 1.0;
  rs.gait.contact.force_on = 30.0;
  rs.gait.contact.force_off = 15.0;
  rs.planner.zmp_offset_sole = Vec2(0.02, 0.0);
  rs.planner.danger_margin = c.wbc.cop_margin;
  rs.com_lowering = 0.07;
  const PushAllocations r = allocationsThroughAPush(c, 260.0);
  BOOST_TEST(r.recovery_steps >= 1);
  BOOST_TEST(r.swung);
  BOOST_TEST(r.in_tick == 0);
}

BOOST_AUTO_TEST_CASE(global_motion_control_stands_through_a_push_without_allocating) {
  // GMC's final forcing is the WBC's CoM acceleration (F / M) and angular-momentum rate (τ).
  sim::MujocoRobot robot = makeRobot();
  BalanceControllerConfig c = pa45Config(robot);
  c.gmc.enabled = true;
  const PushAllocations r = allocationsThroughAPush(c, 90.0);  // 9 N·s
  BOOST_TEST_MESSAGE("GMC ok ticks " << r.gmc_ok_ticks << " of 1500, |l_dot_ref - tau| max " << r.max_gmc_rate_mismatch
                                     << " N·m, CoM error at the end " << r.com_error_end << " m");
  BOOST_TEST(!r.fell);
  BOOST_TEST(r.in_tick == 0);
  BOOST_TEST(r.gmc_ok_ticks > 1400);
  BOOST_TEST(r.max_gmc_rate_mismatch < 1e-9);
  BOOST_TEST(r.com_error_end < 0.01);
}

BOOST_AUTO_TEST_CASE(global_motion_control_refuses_the_kinematic_controller) {
  sim::MujocoRobot robot = makeRobot();
  BalanceControllerConfig c = pa45Config(robot);
  c.gmc.enabled = true;
  c.embedded_motion.enabled = true;
  BOOST_CHECK_THROW(BalanceController(pa45Model(), c), std::invalid_argument);
  c.embedded_motion.enabled = false;
  c.gmc.potential.max_iterations = 0;
  try {
    BalanceController controller(pa45Model(), c);
    BOOST_FAIL("no error");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("GmcConfig.potential.max_iterations") != std::string::npos, e.what());
  }
}

BOOST_AUTO_TEST_CASE(bad_sensor_values_give_damping_never_nan) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), pa45Config(robot));
  ClosedLoopSimulation loop(robot, controller);
  holdPa45Stance(loop, robot);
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

namespace {
constexpr double kServoBandwidth = 2.0 * kPi * 20.0;  // [rad/s], as pa45-position's robot file

/// pa45 on position servos: each actuator's servo critically damped at 20 Hz on its joint inertia.
sim::MujocoRobot makeServoRobot() {
  sim::MujocoRobotOptions o;
  o.xml = slurp(POISE_PA45_CLOSED_MJCF);
  const VecX inertia = sim::MujocoRobot(o).actuatorJointInertia();
  o.drive = ActuatorDrive::kPosition;
  o.servo_kp = inertia * kServoBandwidth * kServoBandwidth;
  o.servo_kd = 2.0 * inertia * kServoBandwidth;
  return sim::MujocoRobot(o);
}

BalanceControllerConfig servoConfig(const sim::MujocoRobot& robot) {
  BalanceControllerConfig c = pa45Config(robot);
  c.drive = ActuatorDrive::kPosition;
  c.servo_kp = robot.options().servo_kp;
  c.servo_kd = robot.options().servo_kd;
  c.ft_sensor_height = 0.02;
  return c;
}

/// pa45 (plain or on servos) settled 50 ms in its stance under its controller, with a frame and a command sized
/// for it; tick() is one closed-loop tick.
struct SettledLoop {
  sim::MujocoRobot robot;
  BalanceController controller;
  ClosedLoopSimulation loop;
  SensorFrame frame;
  ActuatorCommand cmd;
  template <class Config>  // BalanceControllerConfig(const sim::MujocoRobot&)
  SettledLoop(sim::MujocoRobot (*make)(), const Config& config)
      : robot(make()), controller(pa45Model(), config(robot)), loop(robot, controller) {
    holdPa45Stance(loop, robot);
    loop.run(0.05, {});
    frame.resize(robot.numActuators());
    cmd.resize(robot.numActuators());
  }
  void tick() {
    robot.readSensors(frame);
    controller.update(frame, cmd);
    robot.applyCommand(cmd);
    robot.step();
  }
};
}  // namespace

BOOST_AUTO_TEST_CASE(on_position_servos_it_stands_through_a_push_without_allocating) {
  SettledLoop s(makeServoRobot, servoConfig);
  sim::MujocoRobot& robot = s.robot;
  BalanceController& controller = s.controller;
  SensorFrame& frame = s.frame;
  ActuatorCommand& cmd = s.cmd;
  const int pelvis = robot.bodyId("pelvis");
  long in_tick = 0;
  double max_error = 0.0, mean_error = 0.0;
  int crank = -1;  // an actuator whose torque the sole F/T measures
  for (int i = 0; i < robot.numActuators(); ++i)
    if (robot.actuatorNames()[i] == "left_ankle_crank_a") crank = i;
  BOOST_REQUIRE(crank >= 0);
  const int ticks = 2000;
  for (int i = 0; i < ticks; ++i) {
    robot.applyExternalForce(pelvis, Vec3(i >= 200 && i < 300 ? 60.0 : 0.0, 0.0, 0.0), Vec3::Zero());  // 6 N·s
    robot.readSensors(frame);
    const long before = poise::test::heapAllocations();
    const ControllerStatus st = controller.update(frame, cmd);
    if (i >= 20) in_tick += poise::test::heapAllocations() - before;
    BOOST_TEST_REQUIRE(st == ControllerStatus::kOk);
    BOOST_TEST_REQUIRE(cmd.position.allFinite());
    BOOST_TEST_REQUIRE(cmd.kp.cwiseAbs().maxCoeff() == 0.0);
    if (i >= 1500) {  // settled after the push: the ankle's F/T torque tracks the WBC's
      const double e = std::abs(controller.telemetry().actuator_torque_desired[crank] -
                                controller.telemetry().actuator_torque_measured[crank]);
      max_error = std::max(max_error, e);
      mean_error += e / (ticks - 1500);
    }
    robot.applyCommand(cmd);
    robot.step();
  }
  BOOST_TEST_MESSAGE("left crank a: torque error mean " << mean_error << " N·m, max " << max_error << " N·m");
  BOOST_TEST(in_tick == 0);
  BOOST_TEST(robot.basePosition().z() > 0.8);
  BOOST_TEST(mean_error < 1.0);
  BOOST_TEST(std::abs(controller.telemetry().actuator_torque_measured[crank]) > 0.5);  // the F/T's, not zero
}

namespace {
BalanceControllerConfig embeddedMotionConfig(const sim::MujocoRobot& robot) {
  BalanceControllerConfig c = servoConfig(robot);
  c.embedded_motion.enabled = true;
  return c;
}
}  // namespace

namespace {
struct PushedStand {
  long in_tick{0};        // heap allocations inside the ticks (after the first 20)
  double sway_rms{0.0};   // the pelvis's pitch rate RMS over the 2.7 s after the push [rad/s]
  double com_error{0.0};  // horizontal CoM − its reference at the end [m]
  double height{0.0};     // the base's height at the end [m]
  bool wbc_ok{false};
};

// 3 s standing on the kinematic controller through a 6 N·s pelvis push (the ankles' vibration damping on
// with a gain > 0), position references only in every tick.
PushedStand pushedStand(double gain_roll, double gain_pitch) {
  SettledLoop s(makeServoRobot, [&](const sim::MujocoRobot& robot) {
    BalanceControllerConfig c = embeddedMotionConfig(robot);
    c.vibration_damping.enabled = gain_roll > 0.0 || gain_pitch > 0.0;
    c.vibration_damping.gain_roll = gain_roll;
    c.vibration_damping.gain_pitch = gain_pitch;
    return c;
  });
  sim::MujocoRobot& robot = s.robot;
  const int pelvis = robot.bodyId("pelvis");
  const Vec3 com_ref = s.controller.telemetry().p_com_ref;
  PushedStand out;
  double sum = 0.0;
  for (int i = 0; i < 3000; ++i) {
    robot.applyExternalForce(pelvis, Vec3(i >= 200 && i < 300 ? 60.0 : 0.0, 0.0, 0.0), Vec3::Zero());
    robot.readSensors(s.frame);
    const long before = poise::test::heapAllocations();
    const ControllerStatus st = s.controller.update(s.frame, s.cmd);
    if (i >= 20) out.in_tick += poise::test::heapAllocations() - before;
    BOOST_TEST_REQUIRE(st == ControllerStatus::kOk);
    BOOST_TEST_REQUIRE(s.cmd.position.allFinite());
    BOOST_TEST_REQUIRE(s.cmd.velocity.allFinite());
    BOOST_TEST_REQUIRE(s.cmd.torque.cwiseAbs().maxCoeff() == 0.0);  // position references only
    robot.applyCommand(s.cmd);
    robot.step();
    if (i >= 300) sum += std::pow(robot.baseAngularVelocityWorld().y(), 2);
  }
  out.sway_rms = std::sqrt(sum / 2700.0);
  out.com_error = (s.controller.telemetry().p_com - com_ref).head<2>().norm();
  out.height = robot.basePosition().z();
  out.wbc_ok = s.controller.telemetry().wbc_status == WbcStatus::kOk;
  return out;
}
}  // namespace

BOOST_AUTO_TEST_CASE(the_embedded_motion_controller_stands_through_a_push_without_allocating) {
  const PushedStand r = pushedStand(0.0, 0.0);
  BOOST_TEST(r.in_tick == 0);
  BOOST_TEST(r.height > 0.8);
  BOOST_TEST(r.com_error < 0.01);  // back on the reference after the push: the CoM/ZMP law's integral
  BOOST_TEST(r.wbc_ok);
}

BOOST_AUTO_TEST_CASE(the_ankles_vibration_damping_stands_through_a_push_without_allocating) {
  const PushedStand off = pushedStand(0.0, 0.0);
  const PushedStand on = pushedStand(0.25, 0.58);  // poise sim flexible-mode's gains for pa45-position
  BOOST_TEST_MESSAGE("pelvis pitch rate RMS after the push: " << off.sway_rms << " rad/s without, " << on.sway_rms
                                                              << " with");
  BOOST_TEST(on.in_tick == 0);
  BOOST_TEST(on.height > 0.8);
  BOOST_TEST(on.com_error < 0.01);
  // standing, each foot carries half the damping, and the recovery is mostly the CoM law's (measured: −10 %);
  // single support is where it acts (test_vibration_damping.py)
  BOOST_TEST(on.sway_rms < 0.95 * off.sway_rms);
}

BOOST_AUTO_TEST_CASE(the_vibration_damping_needs_the_kinematic_controller_and_a_gain) {
  sim::MujocoRobot robot = makeServoRobot();
  BalanceControllerConfig c = servoConfig(robot);
  c.vibration_damping.enabled = true;
  c.vibration_damping.gain_pitch = 0.5;
  BOOST_CHECK_EXCEPTION(BalanceController(pa45Model(), c), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("vibration_damping.enabled") != std::string::npos &&
           std::string(e.what()).find("embedded_motion.enabled") != std::string::npos;
  });
  c.embedded_motion.enabled = true;
  c.vibration_damping.gain_pitch = 0.0;
  BOOST_CHECK_EXCEPTION(BalanceController(pa45Model(), c), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("vibration_damping.gain_roll") != std::string::npos;
  });
}

BOOST_AUTO_TEST_CASE(the_embedded_motion_controller_needs_position_drives) {
  sim::MujocoRobot robot = makeRobot();
  BalanceControllerConfig c = pa45Config(robot);
  c.embedded_motion.enabled = true;
  BOOST_CHECK_EXCEPTION(BalanceController(pa45Model(), c), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("embedded_motion.enabled") != std::string::npos;
  });
}

BOOST_AUTO_TEST_CASE(on_position_servos_a_fault_holds_the_servos_where_they_are) {
  SettledLoop s(makeServoRobot, servoConfig);
  sim::MujocoRobot& robot = s.robot;
  BalanceController& controller = s.controller;
  SensorFrame& frame = s.frame;
  ActuatorCommand& cmd = s.cmd;
  robot.readSensors(frame);
  frame.imu.gyro.x() = std::numeric_limits<double>::quiet_NaN();
  BOOST_TEST(controller.update(frame, cmd) == ControllerStatus::kInputFault);
  for (int i = 0; i < robot.numActuators(); ++i) {
    BOOST_TEST(cmd.position[i] == frame.encoder_position[i]);
    BOOST_TEST(cmd.velocity[i] == 0.0);
  }
  BalanceControllerConfig c = servoConfig(robot);
  c.servo_kp.resize(3);
  BOOST_CHECK_EXCEPTION(BalanceController(pa45Model(), c), std::invalid_argument, [](const std::invalid_argument& e) {
    return std::string(e.what()).find("servo_kp has 3 values") != std::string::npos;
  });
  c = servoConfig(robot);
  c.servo_kd[0] = -1.0;
  const std::string field = "servo_kd[" + robot.actuatorNames()[0] + "]";
  BOOST_CHECK_EXCEPTION(BalanceController(pa45Model(), c), std::invalid_argument,
                        [&field](const std::invalid_argument& e) { return std::string(e.what()).find(field) != std::string::npos; });
}

BOOST_AUTO_TEST_CASE(a_com_excitation_shifts_the_reference_without_accumulating) {
  SettledLoop s(makeRobot, pa45Config);
  BalanceController& controller = s.controller;
  const auto tick = [&s] { s.tick(); };
  tick();
  const Vec3 base = controller.telemetry().p_com_ref;
  BOOST_TEST(controller.setComExcitation(Vec3(0.01, -0.005, 0.0), Vec3::Zero(), Vec3::Zero()));
  for (int i = 0; i < 5; ++i) tick();
  BOOST_TEST((controller.telemetry().p_com_ref - base - Vec3(0.01, -0.005, 0.0)).norm() < 1e-12);
  BOOST_TEST(controller.setComExcitation(Vec3::Zero(), Vec3::Zero(), Vec3::Zero()));
  tick();
  BOOST_TEST((controller.telemetry().p_com_ref - base).norm() < 1e-12);
  BOOST_TEST(!controller.setComExcitation(Vec3(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0), Vec3::Zero(),
                                          Vec3::Zero()));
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

BOOST_AUTO_TEST_CASE(the_log_fills_every_column) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), pa45Config(robot));
  ClosedLoopSimulation loop(robot, controller);
  holdPa45Stance(loop, robot);
  ClosedLoopLog log;
  const double duration = 1.0;
  const ClosedLoopSummary s = loop.run(duration, {Push{Vec3(30.0, 0.0, 0.0), 0.5, 0.1}}, &log);
  BOOST_TEST(!s.fell);
  const int n = log.size;
  BOOST_TEST(n == 1000);
  const double g = 9.81, m = robot.totalMass();
  // standing still before the push: both F/T cells carry the robot above them
  // (sole bodies below the sensors), the contact flags are set
  for (int k = 100; k < 500; k += 50) {
    const double fz = log.ft_wrench(2, k) + log.ft_wrench(8, k);
    BOOST_TEST(fz == (m - robot.soleMass()) * g, boost::test_tools::tolerance(0.03));
    BOOST_TEST(log.ft_wrench(2, k) > 0.3 * fz);
    BOOST_TEST(log.ft_wrench(8, k) > 0.3 * fz);
    BOOST_TEST(log.contact(0, k) == 1.0);
    BOOST_TEST(log.contact(1, k) == 1.0);
    BOOST_TEST(log.wbc_wrench(2, k) + log.wbc_wrench(8, k) == m * g, boost::test_tools::tolerance(0.05));
  }
  BOOST_TEST(log.push_force(0, 499) == 0.0);
  BOOST_TEST(log.push_force(0, 500) == 30.0);
  BOOST_TEST(log.push_force(0, 599) == 30.0);
  BOOST_TEST(log.push_force(0, 600) == 0.0);
  BOOST_TEST(log.qp_failures.head(n).maxCoeff() == 0.0);
  BOOST_TEST(log.wbc_status.head(n).maxCoeff() == 0.0);
  BOOST_TEST(log.joint_torque.leftCols(n).allFinite());
  BOOST_TEST(log.joint_torque.leftCols(n).cwiseAbs().maxCoeff() > 1.0);
  // motors' rows are the command; the ankles' are J_a⁻ᵀ τ_θ (differ from the crank torques)
  const auto& names = controller.config().actuator_names;
  for (int i = 0; i < robot.numActuators(); ++i) {
    const bool crank = names[static_cast<std::size_t>(i)].find("crank") != std::string::npos;
    const double d = (log.joint_torque.row(i).head(n) - log.command.row(i).head(n)).cwiseAbs().maxCoeff();
    if (crank) BOOST_TEST(d > 1e-6, names[static_cast<std::size_t>(i)]);
    else BOOST_TEST(d == 0.0, names[static_cast<std::size_t>(i)]);
  }
  // estimated vs true CoM velocity, the references held standing
  const double v_err = (log.com_velocity_est.leftCols(n) - log.com_velocity_true.leftCols(n)).cwiseAbs().maxCoeff();
  BOOST_TEST(v_err < 0.1);
  BOOST_TEST(log.com_velocity_ref.leftCols(n).cwiseAbs().maxCoeff() == 0.0);
  BOOST_TEST((log.com_est.leftCols(n) - log.com_true.leftCols(n)).cwiseAbs().maxCoeff() < 0.02);
  BOOST_TEST((log.base_quat_true.col(10) - log.base_quat_est.col(10)).norm() < 0.02);
  // ground-truth qpos at 30 frames per simulated second
  BOOST_TEST(log.num_frames == 30);
  BOOST_TEST(log.qpos_frames.rows() == robot.nq());
  BOOST_TEST(log.qpos_frame_tick[0] == 0);
  BOOST_TEST(log.qpos_frame_tick[1] == 34);
  BOOST_TEST(log.qpos_frame_tick[29] == 967);
  BOOST_TEST(log.qpos_frames(2, 0) > 0.6);  // free joint z of the pelvis
}

BOOST_AUTO_TEST_CASE(the_logged_loop_does_not_allocate_after_resize) {
  sim::MujocoRobot robot = makeRobot();
  BalanceController controller(pa45Model(), pa45Config(robot));
  ClosedLoopSimulation loop(robot, controller);
  holdPa45Stance(loop, robot);
  ClosedLoopLog log;
  loop.run(0.2, {}, &log);  // warm-up: QP, FK warm starts
  // run() itself allocates only before the loop (resize, tick-time buffer):
  // the count does not grow with the number of ticks
  long before = poise::test::heapAllocations();
  loop.run(0.1, {}, &log);
  const long short_run = poise::test::heapAllocations() - before;
  before = poise::test::heapAllocations();
  loop.run(0.4, {}, &log);
  const long long_run = poise::test::heapAllocations() - before;
  BOOST_TEST_MESSAGE("allocations: 0.1 s run " << short_run << ", 0.4 s run " << long_run);
  BOOST_TEST(long_run == short_run);
}
