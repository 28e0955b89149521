// MujocoRobot on pa45 (closed-chain and serial MJCF generated from the Python
// description): the F/T sign convention, IMU at rest, encoders, command
// sanitising and clamping, the position drive's servo law, latency, deterministic noise, fall detection,
// zero allocations per tick, and the stepping speed (printed).
#define BOOST_TEST_MODULE mujoco_robot
#include <boost/test/unit_test.hpp>

#include <mujoco/mujoco.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "support/read_file.hpp"
#include "poise/sim/mujoco_robot.hpp"
#include "support/allocation_counter.hpp"

using namespace poise;
using poise::sim::MujocoRobot;
using poise::sim::MujocoRobotOptions;

using poise::test::readFile;

namespace {

constexpr double kG = 9.81;

const std::string& closedXml() {
  static const std::string xml = readFile(POISE_PA45_CLOSED_MJCF);
  return xml;
}
const std::string& serialXml() {
  static const std::string xml = readFile(POISE_PA45_SERIAL_MJCF);
  return xml;
}

MujocoRobotOptions closedOptions() {
  MujocoRobotOptions o;
  o.xml = closedXml();
  return o;
}

int actuatorIndex(const MujocoRobot& r, const std::string& name) {
  for (int i = 0; i < r.numActuators(); ++i)
    if (r.actuatorNames()[i] == name) return i;
  throw std::runtime_error("no actuator " + name);
}

int jointQposAdr(const MujocoRobot& r, const std::string& joint) {
  const int j = mj_name2id(r.model(), mjOBJ_JOINT, joint.c_str());
  BOOST_REQUIRE(j >= 0);
  return r.model()->jnt_qposadr[j];
}

/// Joint PD around the nominal (qpos0) actuator positions: pa45 stands.
ActuatorCommand holdCommand(const MujocoRobot& r, double kp = 800.0, double kd = 20.0) {
  ActuatorCommand c;
  c.resize(r.numActuators());
  for (int i = 0; i < r.numActuators(); ++i) {
    const int j = r.model()->actuator_trnid[2 * i];
    c.position[i] = r.model()->qpos0[r.model()->jnt_qposadr[j]];
    c.kp[i] = kp;
    c.kd[i] = kd;
  }
  return c;
}

template <class F>
void expectThrowsContaining(F&& f, const std::string& needle) {
  try {
    f();
    BOOST_ERROR("expected an exception containing '" + needle + "'");
  } catch (const std::exception& e) {
    BOOST_TEST_INFO("message: " << e.what());
    BOOST_TEST(std::string(e.what()).find(needle) != std::string::npos);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(loads_closed_pa45_and_resolves_names) {
  MujocoRobot r(closedOptions());
  BOOST_TEST(r.numActuators() == 21);
  BOOST_TEST(r.timestep() == 0.001);
  BOOST_TEST(r.totalMass() == 45.0, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(r.actuatorNames().at(actuatorIndex(r, "left_ankle_crank_a")) == "left_ankle_crank_a");
  BOOST_TEST(r.ctrlUpper()[actuatorIndex(r, "left_ankle_crank_b")] == 60.0);
  BOOST_TEST(r.ctrlLower()[actuatorIndex(r, "left_knee")] == -150.0);
  // nominal configuration: the pelvis upright above the origin, soles on the floor, CoM at 0.85 m
  BOOST_TEST(r.basePosition().head<2>().norm() < 1e-12);
  BOOST_TEST((r.baseQuaternion() - Eigen::Vector4d(1, 0, 0, 0)).norm() < 1e-12);
  BOOST_TEST((r.baseRotation() - Mat3::Identity()).norm() < 1e-12);
  BOOST_TEST(r.comPosition().z() == 0.85, boost::test_tools::tolerance(1e-3));
  BOOST_TEST(r.ankleAngles(0).norm() < 1e-12);
  BOOST_TEST(r.time() == 0.0);
  const auto c = r.contacts();
  BOOST_TEST(!c.non_foot_floor_contact);

  MujocoRobotOptions serial;
  serial.xml = serialXml();
  MujocoRobot s(serial);
  BOOST_TEST(s.numActuators() == 21);
  BOOST_TEST(s.nv() < r.nv());  // no linkage
}

BOOST_AUTO_TEST_CASE(configuration_errors_name_field_value_and_range) {
  auto o = closedOptions();
  o.latency_ticks = -1;
  expectThrowsContaining([&] { MujocoRobot r(o); }, "latency_ticks = -1");
  o = closedOptions();
  o.gyro_noise = -0.1;
  expectThrowsContaining([&] { MujocoRobot r(o); }, "gyro_noise");
  o = closedOptions();
  o.timestep = 0.5;
  expectThrowsContaining([&] { MujocoRobot r(o); }, "(0, 0.1]");
  o = closedOptions();
  o.foot_friction = 0.0;
  expectThrowsContaining([&] { MujocoRobot r(o); }, "foot_friction");
  o = MujocoRobotOptions{};
  expectThrowsContaining([&] { MujocoRobot r(o); }, "xml is empty");
  o.xml = "<mujoco><worldbody><body><geom type='sphere' size='-1'/></body></worldbody></mujoco>";
  expectThrowsContaining([&] { MujocoRobot r(o); }, "MujocoRobot: cannot");
  o.xml = "<mujoco><worldbody><bogus/></worldbody></mujoco>";
  expectThrowsContaining([&] { MujocoRobot r(o); }, "bogus");
  // a missing sensor is named
  o.xml = closedXml();
  const auto pos = o.xml.find("name=\"imu_gyro\"");
  BOOST_REQUIRE(pos != std::string::npos);
  o.xml.replace(pos, 15, "name=\"imu_gyrX\"");
  expectThrowsContaining([&] { MujocoRobot r(o); }, "'imu_gyro'");
}

BOOST_AUTO_TEST_CASE(standing_ft_sum_is_weight_above_the_sensors_in_poise_convention) {
  for (const std::string* xml : {&closedXml(), &serialXml()}) {
    MujocoRobotOptions o;
    o.xml = *xml;
    MujocoRobot r(o);
    const auto hold = holdCommand(r);
    SensorFrame f;
    f.resize(r.numActuators());
    for (int k = 0; k < 1000; ++k) {  // settle: 1 s
      r.readSensors(f);
      r.applyCommand(hold);
      r.step();
    }
    Vec3 sum_force = Vec3::Zero(), accel = Vec3::Zero();
    double left_z = 0.0, right_z = 0.0;
    const int n = 200;
    for (int k = 0; k < n; ++k) {
      r.readSensors(f);
      sum_force += f.foot[0].force + f.foot[1].force;
      left_z += f.foot[0].force.z();
      right_z += f.foot[1].force.z();
      accel += f.imu.accel;
      r.applyCommand(hold);
      r.step();
    }
    sum_force /= n;
    accel /= n;
    const double expected = (r.totalMass() - r.soleMass()) * kG;
    BOOST_TEST_MESSAGE("standing F/T Σforce = " << sum_force.transpose() << " N, expected z " << expected
                                                << " (m=" << r.totalMass() << ", soles " << r.soleMass() << ")");
    BOOST_TEST(sum_force.z() > 0.0);  // the ground pushes the robot UP
    BOOST_TEST(std::abs(sum_force.z() - expected) < 0.01 * expected);
    BOOST_TEST(left_z > 0.0);
    BOOST_TEST(right_z > 0.0);
    BOOST_TEST(std::abs(left_z - right_z) / n < 0.02 * expected);  // symmetric robot
    BOOST_TEST(std::abs(sum_force.y()) < 0.01 * expected);
    // the accelerometer reads the specific force: +g along z at rest
    BOOST_TEST(std::abs(accel.z() - kG) < 0.05);
    BOOST_TEST(std::abs(accel.norm() - kG) < 0.05);
    BOOST_TEST(!r.contacts().non_foot_floor_contact);
    BOOST_TEST(r.contacts().left_sole_on_floor);
    BOOST_TEST(r.contacts().right_sole_on_floor);
  }
}

BOOST_AUTO_TEST_CASE(encoders_equal_the_crank_joint_positions_and_velocities) {
  MujocoRobot r(closedOptions());
  ActuatorCommand cmd;
  cmd.resize(r.numActuators());
  cmd.torque[actuatorIndex(r, "left_ankle_crank_a")] = 3.0;
  cmd.torque[actuatorIndex(r, "right_ankle_crank_b")] = -2.0;
  SensorFrame f;
  f.resize(r.numActuators());
  for (int k = 0; k < 20; ++k) {
    r.applyCommand(cmd);
    r.step();
  }
  r.readSensors(f);
  for (const char* name : {"left_ankle_crank_a", "left_ankle_crank_b", "right_ankle_crank_a", "right_ankle_crank_b", "left_knee"}) {
    const int i = actuatorIndex(r, name);
    const int qa = jointQposAdr(r, name);
    const int da = r.model()->jnt_dofadr[mj_name2id(r.model(), mjOBJ_JOINT, name)];
    BOOST_TEST_INFO(name);
    BOOST_TEST(f.encoder_position[i] == r.qpos()[qa]);
    BOOST_TEST(f.encoder_velocity[i] == r.qvel()[da]);
  }
  BOOST_TEST(std::abs(f.encoder_position[actuatorIndex(r, "left_ankle_crank_a")]) > 1e-6);  // it moved
  BOOST_TEST(f.sequence == 1u);
  BOOST_TEST(f.time == 0.020, boost::test_tools::tolerance(1e-9));
  r.readSensors(f);
  BOOST_TEST(f.sequence == 2u);
}

BOOST_AUTO_TEST_CASE(apply_command_clamps_to_ctrlrange_and_zeroes_non_finite) {
  MujocoRobot r(closedOptions());
  const int knee = actuatorIndex(r, "left_knee"), crank = actuatorIndex(r, "left_ankle_crank_a");
  const int waist = actuatorIndex(r, "waist_yaw"), hip = actuatorIndex(r, "right_hip_pitch");
  ActuatorCommand cmd;
  cmd.resize(r.numActuators());
  cmd.torque[knee] = 1000.0;
  cmd.torque[crank] = -1000.0;
  cmd.torque[waist] = std::numeric_limits<double>::quiet_NaN();
  cmd.kp[hip] = std::numeric_limits<double>::infinity();
  cmd.position[hip] = 0.1;
  r.applyCommand(cmd);
  const auto u = r.appliedControl();
  BOOST_TEST(u[knee] == 150.0);
  BOOST_TEST(u[crank] == -60.0);
  BOOST_TEST(u[waist] == 0.0);
  BOOST_TEST(u[hip] == 0.0);
  BOOST_TEST(r.counters().non_finite_components == 2u);
  BOOST_TEST(r.counters().clamped_components == 2u);
  for (int i = 0; i < r.numActuators(); ++i) BOOST_TEST(std::isfinite(u[i]));
  // PD at rest in the nominal pose (q = 0, v = 0): τ = torque + kp (q_des − q) + kd (v_des − v)
  cmd.resize(r.numActuators());
  cmd.torque[knee] = 1.0;
  cmd.kp[knee] = 100.0;
  cmd.position[knee] = 0.2;
  cmd.kd[knee] = 5.0;
  cmd.velocity[knee] = -1.0;
  r.applyCommand(cmd);
  BOOST_TEST(r.appliedControl()[knee] == 1.0 + 100.0 * 0.2 - 5.0, boost::test_tools::tolerance(1e-12));
  // a wrong-sized command is refused as a whole: zero torque
  ActuatorCommand bad;
  bad.resize(3);
  bad.torque.setConstant(5.0);
  r.applyCommand(bad);
  BOOST_TEST(r.appliedControl().cwiseAbs().maxCoeff() == 0.0);
}

BOOST_AUTO_TEST_CASE(position_drive_applies_the_servo_law_and_ignores_torque_and_gains) {
  MujocoRobotOptions o = closedOptions();
  o.drive = ActuatorDrive::kPosition;
  {
    MujocoRobot probe(closedOptions());
    o.servo_kp = VecX::Constant(probe.numActuators(), 300.0);
    o.servo_kd = VecX::Constant(probe.numActuators(), 4.0);
  }
  MujocoRobot r(o);
  BOOST_TEST(r.appliedControl().cwiseAbs().maxCoeff() == 0.0);  // before any command the servos are off
  const int knee = actuatorIndex(r, "left_knee"), hip = actuatorIndex(r, "right_hip_pitch");
  const double q_knee = r.qpos()[jointQposAdr(r, "left_knee")], q_hip = r.qpos()[jointQposAdr(r, "right_hip_pitch")];
  ActuatorCommand cmd;
  cmd.resize(r.numActuators());
  for (int i = 0; i < r.numActuators(); ++i) cmd.position[i] = r.qpos()[r.model()->jnt_qposadr[r.model()->actuator_trnid[2 * i]]];
  cmd.position[knee] = q_knee + 0.1;
  cmd.velocity[knee] = 0.5;
  cmd.torque[knee] = 1000.0;  // not a servo's input
  cmd.kp[knee] = 5000.0;
  cmd.position[hip] = std::numeric_limits<double>::quiet_NaN();  // holds where it is
  r.applyCommand(cmd);
  BOOST_TEST(r.appliedControl()[knee] == 300.0 * 0.1 + 4.0 * 0.5, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(r.appliedControl()[hip] == 0.0, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(r.counters().non_finite_components == 1u);
  cmd.position[hip] = q_hip - 1.0;  // far: the servo stays within ctrlrange
  r.applyCommand(cmd);
  BOOST_TEST(r.appliedControl()[hip] == r.ctrlLower()[hip]);
  // a wrong-sized command leaves the servos off
  ActuatorCommand bad;
  bad.resize(3);
  r.applyCommand(bad);
  BOOST_TEST(r.appliedControl().cwiseAbs().maxCoeff() == 0.0);
  // gains for every actuator, finite and >= 0
  MujocoRobotOptions short_gains = o;
  short_gains.servo_kd = VecX::Constant(3, 1.0);
  expectThrowsContaining([&] { MujocoRobot x(short_gains); }, "servo_kd has 3 values");
  MujocoRobotOptions negative = o;
  negative.servo_kp[knee] = -1.0;
  expectThrowsContaining([&] { MujocoRobot x(negative); }, "servo_kp[left_knee]");
}

BOOST_AUTO_TEST_CASE(substeps_from_the_mjcf_make_one_tick_several_physics_steps) {
  const auto withSubsteps = [](const std::string& data) {
    std::string xml = closedXml();
    xml.insert(xml.rfind("</mujoco>"), "<custom><numeric name=\"poise_substeps\" data=\"" + data + "\"/></custom>");
    MujocoRobotOptions o = closedOptions();
    o.xml = xml;
    return o;
  };
  MujocoRobot plain(closedOptions());
  MujocoRobot r(withSubsteps("4"));
  BOOST_TEST(plain.substeps() == 1);
  BOOST_TEST(r.substeps() == 4);
  BOOST_TEST(r.timestep() == 4.0 * r.model()->opt.timestep, boost::test_tools::tolerance(1e-15));
  const double t0 = r.time();
  r.step(3);
  BOOST_TEST(r.time() - t0 == 3.0 * r.timestep(), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(r.counters().steps == 3u);  // ticks
  expectThrowsContaining([&] { MujocoRobot x(withSubsteps("2.5")); }, "poise_substeps = 2.5");
  expectThrowsContaining([&] { MujocoRobot x(withSubsteps("0")); }, "expected one integer in [1, 100]");
}

BOOST_AUTO_TEST_CASE(latency_of_three_ticks_delays_a_step_command_by_exactly_three_ticks) {
  auto o = closedOptions();
  o.latency_ticks = 3;
  MujocoRobot r(o);
  BOOST_TEST(r.counters().latency_buffer_slots == 4);
  const int knee = actuatorIndex(r, "left_knee");
  ActuatorCommand cmd;
  cmd.resize(r.numActuators());
  const int k_step = 2;
  for (int k = 0; k < 12; ++k) {
    cmd.torque[knee] = k >= k_step ? 5.0 : 0.0;
    cmd.sequence = static_cast<std::uint64_t>(k);
    r.applyCommand(cmd);
    BOOST_TEST_INFO("tick " << k);
    BOOST_TEST(r.appliedControl()[knee] == (k >= k_step + 3 ? 5.0 : 0.0));
    r.step();
  }
  BOOST_TEST(r.counters().latency_buffer_filled == 4);
  BOOST_TEST(r.counters().command_due);
  // zero-order hold: without new commands the last one keeps acting
  r.step(5);
  BOOST_TEST(r.appliedControl()[knee] == 5.0);
  // reset clears the buffer
  r.reset();
  BOOST_TEST(r.counters().commands == 0u);
  cmd.torque[knee] = 7.0;
  r.applyCommand(cmd);
  BOOST_TEST(r.appliedControl()[knee] == 0.0);
  BOOST_TEST(!r.counters().command_due);
  r.step(3);
  BOOST_TEST(r.counters().command_due);
  BOOST_TEST(r.appliedControl()[knee] == 7.0);

  // latency 0: immediate
  MujocoRobot r0(closedOptions());
  r0.applyCommand(cmd);
  BOOST_TEST(r0.appliedControl()[knee] == 7.0);
}

BOOST_AUTO_TEST_CASE(noise_is_deterministic_with_a_seed_and_has_the_configured_std_dev) {
  auto o = closedOptions();
  o.gyro_noise = 0.01;
  o.accel_noise = 0.05;
  o.encoder_position_noise = 1e-4;
  o.encoder_velocity_noise = 2e-3;
  o.ft_force_noise = 1.5;
  o.ft_torque_noise = 0.1;
  o.seed = 42;
  MujocoRobot a(o), b(o), clean(closedOptions());
  o.seed = 43;
  MujocoRobot c(o);
  SensorFrame fa, fb, fc, f0;
  clean.readSensors(f0);
  const int n = 20000;
  double sg = 0, sa = 0, sp = 0, sv = 0, sf = 0, st = 0, mean_f = 0;
  bool identical = true, differs = false;
  for (int k = 0; k < n; ++k) {
    a.readSensors(fa);
    b.readSensors(fb);
    c.readSensors(fc);
    identical = identical && fa.imu.gyro == fb.imu.gyro && fa.encoder_position == fb.encoder_position &&
                fa.foot[1].torque == fb.foot[1].torque;
    differs = differs || fa.imu.accel != fc.imu.accel;
    const int i = k % a.numActuators();
    const int axis = k % 3;
    sg += std::pow(fa.imu.gyro[axis] - f0.imu.gyro[axis], 2);
    sa += std::pow(fa.imu.accel[axis] - f0.imu.accel[axis], 2);
    sp += std::pow(fa.encoder_position[i] - f0.encoder_position[i], 2);
    sv += std::pow(fa.encoder_velocity[i] - f0.encoder_velocity[i], 2);
    sf += std::pow(fa.foot[k % 2].force[axis] - f0.foot[k % 2].force[axis], 2);
    st += std::pow(fa.foot[k % 2].torque[axis] - f0.foot[k % 2].torque[axis], 2);
    mean_f += fa.foot[0].force.z() - f0.foot[0].force.z();
  }
  BOOST_TEST(identical);
  BOOST_TEST(differs);
  const auto tol = boost::test_tools::tolerance(0.05);
  BOOST_TEST(std::sqrt(sg / n) == 0.01, tol);
  BOOST_TEST(std::sqrt(sa / n) == 0.05, tol);
  BOOST_TEST(std::sqrt(sp / n) == 1e-4, tol);
  BOOST_TEST(std::sqrt(sv / n) == 2e-3, tol);
  BOOST_TEST(std::sqrt(sf / n) == 1.5, tol);
  BOOST_TEST(std::sqrt(st / n) == 0.1, tol);
  BOOST_TEST(std::abs(mean_f / n) < 4 * 1.5 / std::sqrt(double(n)));
  // reset re-seeds: the same sequence again
  SensorFrame first;
  a.reset();
  a.readSensors(first);
  MujocoRobot fresh([&] { auto p = o; p.seed = 42; return p; }());
  fresh.readSensors(fa);
  BOOST_TEST(first.imu.gyro == fa.imu.gyro);
  BOOST_TEST(first.foot[0].force == fa.foot[0].force);
}

BOOST_AUTO_TEST_CASE(falling_with_zero_torque_is_detected_as_a_non_foot_floor_contact) {
  MujocoRobot r(closedOptions());
  ActuatorCommand zero;
  zero.resize(r.numActuators());
  bool touched = false;
  double t_touch = -1.0;
  for (int k = 0; k < 2000 && !touched; ++k) {
    r.applyCommand(zero);
    r.step();
    const auto c = r.contacts();
    if (c.non_foot_floor_contact) {
      touched = true;
      t_touch = r.time();
      const char* g = mj_id2name(r.model(), mjOBJ_GEOM, c.first_non_foot_geom);
      const int body = r.model()->geom_bodyid[c.first_non_foot_geom];
      BOOST_TEST_MESSAGE("fell: geom " << (g ? g : "(unnamed)") << " of body "
                                       << mj_id2name(r.model(), mjOBJ_BODY, body) << " touched the floor at t = "
                                       << t_touch << " s, CoM z " << r.comPosition().z());
    }
  }
  BOOST_TEST(touched);
  BOOST_TEST(t_touch > 0.01);  // not at the start
}

BOOST_AUTO_TEST_CASE(external_push_on_the_pelvis_accelerates_the_base) {
  MujocoRobot r(closedOptions());
  const auto hold = holdCommand(r);
  r.applyExternalForce("pelvis", Vec3(200.0, 0.0, 0.0), Vec3::Zero());
  for (int k = 0; k < 50; ++k) {
    r.applyCommand(hold);
    r.step();
  }
  BOOST_TEST(r.baseLinearVelocity().x() > 0.05);
  BOOST_TEST(r.comVelocity().x() > 0.05);
  r.applyExternalForce(r.bodyId("pelvis"), Vec3::Zero(), Vec3::Zero());
  expectThrowsContaining([&] { r.applyExternalForce("nobody", Vec3::Zero(), Vec3::Zero()); }, "'nobody'");
  // ground truth angular velocities agree: ω_world = R ω_body
  BOOST_TEST((r.baseRotation() * r.baseAngularVelocityBody() - r.baseAngularVelocityWorld()).norm() < 1e-12);
}

BOOST_AUTO_TEST_CASE(reset_to_a_given_configuration_and_foot_friction_override) {
  auto o = closedOptions();
  o.foot_friction = 0.4;
  MujocoRobot r(o);
  const int g = mj_name2id(r.model(), mjOBJ_GEOM, "left_sole_geom");
  BOOST_TEST(r.model()->geom_friction[3 * g] == 0.4);
  VecX q = r.qpos();
  q[2] += 0.1;
  r.reset(&q);
  BOOST_TEST(r.basePosition().z() == q[2], boost::test_tools::tolerance(1e-12));
  BOOST_TEST(!r.contacts().left_sole_on_floor);
  VecX wrong(3);
  expectThrowsContaining([&] { r.reset(&wrong); }, "nq");
}

BOOST_AUTO_TEST_CASE(read_apply_step_make_no_heap_allocation) {
  auto o = closedOptions();
  o.latency_ticks = 3;
  o.gyro_noise = 0.01;
  o.ft_force_noise = 1.0;
  MujocoRobot r(o);
  const auto hold = holdCommand(r);
  SensorFrame f;
  f.resize(r.numActuators());
  for (int k = 0; k < 10; ++k) {  // warm-up
    r.readSensors(f);
    r.applyCommand(hold);
    r.step();
  }
  const long before = poise::test::heapAllocations();
  for (int k = 0; k < 200; ++k) {
    r.readSensors(f);
    r.applyCommand(hold);
    r.step();
    (void)r.contacts();
    (void)r.counters();
  }
  r.step(10);
  r.applyExternalForce(1, Vec3(1, 2, 3), Vec3::Zero());
  const long after = poise::test::heapAllocations();
  BOOST_TEST(after - before == 0);
}

BOOST_AUTO_TEST_CASE(stepping_speed_is_printed) {
  for (const std::string* xml : {&closedXml(), &serialXml()}) {
    MujocoRobotOptions o;
    o.xml = *xml;
    MujocoRobot r(o);
    const auto hold = holdCommand(r);
    r.runOpenLoop(200, hold);  // warm-up
    r.reset();
    const int ticks = 5000;
    const double s = r.runOpenLoop(ticks, hold);
    const double us = 1e6 * s / ticks;
    const double rtf = r.timestep() * ticks / s;
    std::printf("[mujoco_robot] %s pa45: %.1f us per tick (read + command + mj_step), %.1fx real time at %.0f Hz\n",
                xml == &closedXml() ? "closed" : "serial", us, rtf, 1.0 / r.timestep());
    BOOST_TEST(r.counters().steps == static_cast<std::uint64_t>(ticks));
    BOOST_TEST(!r.contacts().non_foot_floor_contact);  // it stood through the run
  }
}
