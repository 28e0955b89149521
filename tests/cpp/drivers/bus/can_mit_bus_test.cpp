// CanMitBus ↔ CanRobotEmulator over CAN-over-UDP on 127.0.0.1 (ephemeral
// ports): commands arrive decoded within the MIT quantization (through the
// per-actuator direction / zero offset), device state (encoders, IMU, F/T,
// fault bits) arrives in the SensorFrame, NaN becomes damping, torque is
// clamped to the limit, missing / stale / lost / malformed / foreign frames
// are counted, a device thread answers a real-time-style loop, and
// read()/write() (and the emulator's poll) allocate nothing.
#define BOOST_TEST_MODULE can_mit_bus
#include <boost/test/unit_test.hpp>

#include "poise/drivers/bus/can_mit_bus.hpp"
#include "poise/emulation/can_robot_emulator.hpp"
#include "poise/drivers/can/can_udp_transport.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "support/allocation_counter.hpp"

using namespace poise;
using namespace poise::bus;
using poise::can::CanFrame;
using poise::can::CanUdpConfig;
using poise::can::CanUdpTransport;

namespace {

constexpr int kMotors = 12;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

CanMitBusConfig robotConfig(int motors = kMotors) {
  CanMitBusConfig c;
  for (int i = 0; i < motors; ++i) {
    CanMotorConfig m;
    m.can_id = static_cast<std::uint8_t>(i + 1);
    m.limits.p_min = -12.5;
    m.limits.p_max = 12.5;
    m.limits.t_min = -40.0;
    m.limits.t_max = 40.0;
    m.limits.kd_max = 10.0;
    m.channel.direction = (i % 3 == 1) ? -1.0 : 1.0;
    m.channel.zero_offset = 0.1 * (i - 5);
    m.channel.torque_limit = 30.0;
    m.channel.damping_kd = 2.0;
    c.motors.push_back(m);
  }
  c.read_timeout_us = 20000;  // generous on a shared CI machine; a healthy tick returns at once
  return c;
}

/// Two transports wired to each other on loopback.
struct Link {
  CanUdpTransport host{hostConfig()};
  CanUdpTransport device{hostConfig()};
  Link() {
    host.open();
    device.open();
    host.setRemote("127.0.0.1", device.localPort());
    device.setRemote("127.0.0.1", host.localPort());
  }
  static CanUdpConfig hostConfig() {
    CanUdpConfig c;
    c.require_remote = false;
    return c;
  }
};

ActuatorCommand commandFor(int tick, int n = kMotors) {
  ActuatorCommand c;
  c.resize(n);
  for (int i = 0; i < n; ++i) {
    c.position[i] = 0.5 * std::sin(0.01 * tick + i);
    c.velocity[i] = 2.0 * std::cos(0.02 * tick + i);
    c.kp[i] = 20.0 + i;
    c.kd[i] = 0.5 + 0.1 * i;
    c.torque[i] = 5.0 * std::sin(0.03 * tick - i);
  }
  return c;
}

/// One lockstep tick: host writes, device answers, host reads.
BusReadStatus tick(CanMitBus& bus, CanRobotEmulator& emu, const ActuatorCommand& cmd, SensorFrame& frame) {
  bus.write(cmd);
  emu.poll(20000);
  return bus.read(frame);
}

/// Host bus + device emulator on one link, opened, the enter-motor-mode
/// replies consumed. `device_cfg` may differ from the host's (missing motors).
struct Rig {
  Link link;
  CanMitBusConfig cfg;
  CanMitBus bus;
  CanRobotEmulator emu;
  SensorFrame frame;
  explicit Rig(const CanMitBusConfig& host_cfg = robotConfig(), const CanMitBusConfig& device_cfg = robotConfig())
      : cfg(host_cfg), bus(link.host, host_cfg), emu(link.device, device_cfg) {
    bus.open();
    emu.poll(20000);
    frame.resize(host_cfg.motors.size());
    bus.read(frame);
  }
  BusReadStatus step(const ActuatorCommand& cmd) { return tick(bus, emu, cmd, frame); }
};

}  // namespace

BOOST_AUTO_TEST_CASE(commands_and_state_cross_the_bus) {
  Link link;
  const CanMitBusConfig cfg = robotConfig();
  CanMitBus bus(link.host, cfg);
  CanRobotEmulator emu(link.device, cfg);
  bus.open();  // enter motor mode to all
  BOOST_TEST(emu.poll(20000) == kMotors);
  for (int i = 0; i < kMotors; ++i) BOOST_TEST(emu.motor(i).motorMode());

  SensorFrame frame;
  frame.resize(kMotors);
  // The enter-motor-mode replies are this tick's motor answers; no sensor sample yet.
  BOOST_TEST((bus.read(frame) == BusReadStatus::kPartial));

  for (int i = 0; i < kMotors; ++i) emu.setActuatorState(i, 0.2 * i - 1.0, 0.3 * i - 2.0, 0.5 * i - 3.0);
  ImuSample imu;
  imu.gyro = Vec3(0.1, -0.2, 0.3);
  imu.accel = Vec3(0.5, -0.25, 9.81);
  emu.setImu(imu);
  FootWrenchSample left, right;
  left.force = Vec3(5, -3, 220.5);
  left.torque = Vec3(1.5, -2.25, 0.1);
  right.force = Vec3(-4, 2, 180.2);
  right.torque = Vec3(-0.5, 3.0, -0.2);
  emu.setFootWrench(0, left);
  emu.setFootWrench(1, right);

  const ActuatorCommand cmd = commandFor(7);
  BOOST_TEST((bus.write(cmd) == BusWriteStatus::kOk));
  BOOST_TEST(emu.poll(20000) == kMotors);
  BOOST_REQUIRE((bus.read(frame) == BusReadStatus::kOk));
  BOOST_TEST(bus.lastMissing() == 0u);

  for (int i = 0; i < kMotors; ++i) {
    const can::MitMotorCodec& codec = emu.motor(i).codec();
    const Setpoint got = emu.command(i);
    BOOST_TEST(std::abs(got.position - cmd.position[i]) <= codec.positionStep() / 2 + 1e-12);
    BOOST_TEST(std::abs(got.velocity - cmd.velocity[i]) <= codec.velocityStep() / 2 + 1e-12);
    BOOST_TEST(std::abs(got.kp - cmd.kp[i]) <= codec.kpStep() / 2 + 1e-12);
    BOOST_TEST(std::abs(got.kd - cmd.kd[i]) <= codec.kdStep() / 2 + 1e-12);
    BOOST_TEST(std::abs(got.torque - cmd.torque[i]) <= codec.torqueStep() / 2 + 1e-12);
    // State back through the motor's own coordinates.
    BOOST_TEST(std::abs(frame.encoder_position[i] - (0.2 * i - 1.0)) <= codec.positionStep() / 2 + 1e-12);
    BOOST_TEST(std::abs(frame.encoder_velocity[i] - (0.3 * i - 2.0)) <= codec.velocityStep() / 2 + 1e-12);
    BOOST_TEST(std::abs(bus.measuredTorque(i) - (0.5 * i - 3.0)) <= codec.torqueStep() / 2 + 1e-12);
  }
  // A direction −1 motor really reports the mirrored angle on the wire.
  BOOST_TEST(emu.motor(1).reportedPosition() == -(0.2 - 1.0) + cfg.motors[1].channel.zero_offset,
             boost::test_tools::tolerance(1e-12));
  for (int k = 0; k < 3; ++k) {
    BOOST_TEST(std::abs(frame.imu.gyro[k] - imu.gyro[k]) <= 0.0005 + 1e-12);
    BOOST_TEST(std::abs(frame.imu.accel[k] - imu.accel[k]) <= 0.002 + 1e-12);
    BOOST_TEST(std::abs(frame.foot[0].force[k] - left.force[k]) <= 0.05 + 1e-9);
    BOOST_TEST(std::abs(frame.foot[0].torque[k] - left.torque[k]) <= 0.0025 + 1e-12);
    BOOST_TEST(std::abs(frame.foot[1].force[k] - right.force[k]) <= 0.05 + 1e-9);
    BOOST_TEST(std::abs(frame.foot[1].torque[k] - right.torque[k]) <= 0.0025 + 1e-12);
  }
  BOOST_TEST(frame.fault_bits == 0u);
  BOOST_TEST(frame.sequence == 2u);
  BOOST_TEST(frame.time > 0.0);
  BOOST_TEST(bus.counters().lost == 0u);
  BOOST_TEST(bus.counters().stale == 0u);
  BOOST_TEST(bus.counters().malformed == 0u);
  BOOST_TEST(bus.counters().foreign == 0u);

  // The emulated motor's torque law in actuator space: kp(p − θ) + kd(v − θ̇) + t.
  const Setpoint s = emu.command(4);
  const double expect = s.kp * (s.position - 0.1) + s.kd * (s.velocity - 0.2) + s.torque;
  BOOST_TEST(emu.appliedTorque(4, 0.1, 0.2) == expect, boost::test_tools::tolerance(1e-9));
}

BOOST_AUTO_TEST_CASE(nan_becomes_damping_and_torque_is_clamped) {
  Rig rig;
  CanMitBus& bus = rig.bus;
  CanRobotEmulator& emu = rig.emu;
  SensorFrame& frame = rig.frame;

  ActuatorCommand cmd = commandFor(1);
  cmd.torque[2] = kNaN;
  cmd.kp[5] = std::numeric_limits<double>::infinity();
  cmd.torque[0] = 100.0;  // limit 30 N·m
  cmd.torque[1] = -100.0; // direction −1 motor
  cmd.kd[3] = -1.0;       // negative gain → 0
  BOOST_TEST((bus.write(cmd) == BusWriteStatus::kSanitized));
  emu.poll(20000);
  bus.read(frame);
  for (int i : {2, 5}) {
    const Setpoint d = emu.command(i);
    BOOST_TEST(d.kp == 0.0);
    BOOST_TEST(std::abs(d.kd - 2.0) <= emu.motor(i).codec().kdStep() / 2 + 1e-12);
    BOOST_TEST(std::abs(d.velocity) <= emu.motor(i).codec().velocityStep() / 2 + 1e-12);
    BOOST_TEST(std::abs(d.torque) <= emu.motor(i).codec().torqueStep() / 2 + 1e-12);
  }
  BOOST_TEST(std::abs(emu.command(0).torque - 30.0) <= emu.motor(0).codec().torqueStep() / 2 + 1e-12);
  BOOST_TEST(std::abs(emu.command(1).torque + 30.0) <= emu.motor(1).codec().torqueStep() / 2 + 1e-12);
  BOOST_TEST(emu.command(3).kd == 0.0);
  BOOST_TEST(bus.counters().nan_commands == 2u);
  BOOST_TEST(bus.counters().clamped_commands == 3u);

  // A command of the wrong size: damping to every motor.
  ActuatorCommand small;
  small.resize(3);
  BOOST_TEST((bus.write(small) == BusWriteStatus::kSizeMismatch));
  emu.poll(20000);
  bus.read(frame);
  for (int i = 0; i < kMotors; ++i) {
    BOOST_TEST(emu.command(i).kp == 0.0);
    BOOST_TEST(std::abs(emu.command(i).kd - 2.0) <= emu.motor(i).codec().kdStep() / 2 + 1e-12);
  }
  SensorFrame wrong;
  wrong.resize(5);
  BOOST_TEST((bus.read(wrong) == BusReadStatus::kSizeMismatch));
}

BOOST_AUTO_TEST_CASE(faults_reach_the_frame_and_clear) {
  Rig rig;
  CanMitBus& bus = rig.bus;
  CanRobotEmulator& emu = rig.emu;
  SensorFrame& frame = rig.frame;
  emu.setMotorFault(3, 2);  // over-current
  emu.setSensorFault(2, true);
  BOOST_REQUIRE((tick(bus, emu, commandFor(0), frame) == BusReadStatus::kOk));
  BOOST_TEST(frame.fault_bits == (fault_bits::actuator(3) | fault_bits::kRightFoot));
  BOOST_TEST(bus.motorErrorCode(3) == 2);
  // The faulted motor applies no torque.
  BOOST_TEST(emu.appliedTorque(3, 0.0, 0.0) == 0.0);
  // A non-finite IMU reading: INVALID on the wire, the last value is kept, the IMU is faulted.
  const Vec3 last_accel = frame.imu.accel;
  ImuSample nan_imu;
  nan_imu.accel = Vec3(kNaN, 0, 0);
  emu.setImu(nan_imu);
  emu.setMotorFault(3, 0);
  emu.setSensorFault(2, false);
  BOOST_REQUIRE((tick(bus, emu, commandFor(1), frame) == BusReadStatus::kOk));
  BOOST_TEST(frame.fault_bits == fault_bits::kImu);
  BOOST_TEST(frame.imu.accel.isApprox(last_accel));
  BOOST_TEST(std::isfinite(frame.imu.accel.x()));
  emu.setImu(ImuSample{});
  BOOST_REQUIRE((tick(bus, emu, commandFor(2), frame) == BusReadStatus::kOk));
  BOOST_TEST(frame.fault_bits == 0u);
}

BOOST_AUTO_TEST_CASE(missing_stale_lost_malformed_foreign_are_counted) {
  Rig rig(robotConfig(), robotConfig(kMotors - 1));  // the device lacks motor 12
  CanMitBus& bus = rig.bus;
  CanRobotEmulator& emu = rig.emu;
  SensorFrame& frame = rig.frame;
  Link& link = rig.link;
  const CanMitBusConfig& cfg = rig.cfg;
  const std::uint64_t missing0 = bus.counters().actuator_missing;
  for (int t = 0; t < 3; ++t) BOOST_TEST((tick(bus, emu, commandFor(t), frame) == BusReadStatus::kPartial));
  BOOST_TEST(bus.lastMissing() == fault_bits::actuator(11));
  BOOST_TEST(bus.counters().actuator_missing == missing0 + 3);

  // Hand-made frames from the device side.
  CanMitBus bus2(link.host, robotConfig(2));
  bus2.open();
  CanFrame drained;
  while (link.device.receive(drained) == can::CanStatus::kOk) {
  }
  SensorFrame f2;
  f2.resize(2);
  CanFrame s;
  const double xyz[3] = {0.1, 0.2, 0.3};
  can::encodeSensorFrame(can::SensorStream::kImuGyro, xyz, 10, 0, s);
  link.device.send(s);
  link.device.send(s);  // duplicate sequence → stale
  can::encodeSensorFrame(can::SensorStream::kImuGyro, xyz, 14, 0, s);
  link.device.send(s);  // 11, 12, 13 lost
  CanFrame bad = s;
  bad.dlc = 5;
  link.device.send(bad);  // sensor id, wrong dlc → malformed
  const std::uint8_t payload[8] = {0x55, 2, 3, 4, 5, 6, 7, 8};
  const CanFrame foreign = CanFrame::standard(0x7F0, payload, 8);  // reply shape, but byte 0 names no motor
  link.device.send(foreign);
  can::MitMotorCodec codec(2, cfg.motors[1].limits);
  CanFrame reply;
  codec.encodeReply(can::MitReply{}, reply);
  reply.dlc = 7;  // byte 0 names motor 2 but the length is wrong → foreign (not a reply shape)
  link.device.send(reply);
  bus2.read(f2);
  BOOST_TEST(bus2.counters().stale == 1u);
  BOOST_TEST(bus2.counters().lost == 3u);
  BOOST_TEST(bus2.counters().malformed == 1u);
  BOOST_TEST(bus2.counters().foreign == 2u);
  BOOST_TEST(f2.imu.gyro.x() == 0.1, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(bus2.counters().read_ok == 0u);
}

BOOST_AUTO_TEST_CASE(silence_is_no_data_within_the_timeout) {
  Link link;
  CanMitBusConfig cfg = robotConfig();
  cfg.read_timeout_us = 3000;
  cfg.enter_motor_mode_on_open = false;
  CanMitBus bus(link.host, cfg);
  bus.open();
  SensorFrame frame;
  frame.resize(kMotors);
  frame.encoder_position[0] = 0.75;
  const auto t0 = std::chrono::steady_clock::now();
  BOOST_TEST((bus.read(frame) == BusReadStatus::kNoData));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BOOST_TEST(waited >= 0.003);
  BOOST_TEST(waited < 0.2);
  BOOST_TEST(frame.encoder_position[0] == 0.75);  // last values kept
  BOOST_TEST(bus.counters().read_no_data == 1u);
  BOOST_TEST(bus.counters().actuator_missing == static_cast<std::uint64_t>(kMotors));
  BOOST_TEST(bus.counters().sensor_missing == 6u);
  BOOST_TEST((bus.lastMissing() & fault_bits::kImu) != 0u);
}

BOOST_AUTO_TEST_CASE(a_flood_of_frames_does_not_stretch_the_tick) {
  Link link;
  CanMitBusConfig cfg = robotConfig();
  cfg.read_timeout_us = 3000;
  cfg.enter_motor_mode_on_open = false;
  CanMitBus bus(link.host, cfg);
  bus.open();
  std::atomic<bool> stop{false};
  std::thread rogue([&] {  // foreign frames as fast as the socket takes them
    std::array<CanFrame, 100> batch;
    for (CanFrame& f : batch) f = CanFrame::standard(0x7F0, nullptr, 0);
    while (!stop.load()) link.device.sendBatch(batch.data(), batch.size());
  });
  SensorFrame frame;
  frame.resize(kMotors);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto t0 = std::chrono::steady_clock::now();
  const BusReadStatus st = bus.read(frame);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stop = true;
  rogue.join();
  BOOST_TEST((st == BusReadStatus::kNoData));
  BOOST_TEST(took >= 0.003);
  BOOST_TEST(took < 0.025, "read() took " << took << " s with a 3 ms timeout");
  BOOST_TEST(bus.counters().foreign > 0u);
}

BOOST_AUTO_TEST_CASE(device_thread_answers_a_loop) {
  Link link;
  const CanMitBusConfig cfg = robotConfig();
  CanMitBus bus(link.host, cfg);
  CanRobotEmulator emu(link.device, cfg);
  for (int i = 0; i < kMotors; ++i) emu.setActuatorState(i, 0.05 * i, -0.1 * i, 0.0);
  std::atomic<bool> stop{false};
  std::thread device([&] {
    while (!stop.load()) emu.poll(2000);
  });
  bus.open();
  SensorFrame frame;
  frame.resize(kMotors);
  int ok = 0;
  ActuatorCommand cmd;
  for (int t = 0; t < 300; ++t) {
    bus.read(frame) == BusReadStatus::kOk ? ++ok : 0;
    cmd = commandFor(t);
    bus.write(cmd);
  }
  bus.read(frame);
  stop = true;
  device.join();
  BOOST_TEST(ok >= 290);
  for (int i = 0; i < kMotors; ++i) {
    BOOST_TEST(std::abs(emu.command(i).torque - cmd.torque[i]) <= emu.motor(i).codec().torqueStep() / 2 + 1e-12);
    BOOST_TEST(std::abs(frame.encoder_position[i] - 0.05 * i) <= emu.motor(i).codec().positionStep() / 2 + 1e-12);
  }
  BOOST_TEST(emu.counters().commands == 300u * kMotors);
  BOOST_TEST(bus.counters().lost == 0u);
}

BOOST_AUTO_TEST_CASE(read_write_and_poll_allocate_nothing) {
  Rig rig;
  CanMitBus& bus = rig.bus;
  CanRobotEmulator& emu = rig.emu;
  SensorFrame& frame = rig.frame;
  ActuatorCommand cmd = commandFor(0);
  tick(bus, emu, cmd, frame);  // warm-up
  const long before = poise::test::heapAllocations();
  int ok = 0;
  for (int t = 0; t < 200; ++t) {
    cmd.torque[t % kMotors] = (t % 7 == 0) ? kNaN : 1.0;
    ok += tick(bus, emu, cmd, frame) == BusReadStatus::kOk;
  }
  BOOST_TEST(poise::test::heapAllocations() == before);
  BOOST_TEST(ok == 200);
}

BOOST_AUTO_TEST_CASE(configuration_errors_name_the_field) {
  auto expectMsg = [](CanMitBusConfig c, const std::string& needle) {
    try {
      c.validate();
      BOOST_ERROR("no exception for " << needle);
    } catch (const std::invalid_argument& e) {
      BOOST_TEST(std::string(e.what()).find(needle) != std::string::npos, needle << " not in: " << e.what());
    }
  };
  CanMitBusConfig c = robotConfig();
  c.motors[4].can_id = 3;
  expectMsg(c, "CanMitBusConfig.motors[4].can_id = 3: expected an id no other motor uses");
  c = robotConfig();
  c.motors[0].can_id = 0;
  expectMsg(c, "CanMitBusConfig.motors[0].can_id = 0: expected 1..255");
  c = robotConfig();
  c.sensor_base_id = 0x00A;  // ids 10..15 collide with motors 10..12
  expectMsg(c, "CanMitBusConfig.motors[9].can_id = 10: expected an id outside the sensor ids");
  c = robotConfig();
  c.motors[2].channel.direction = 0.5;
  expectMsg(c, "CanMitBusConfig.motors[2].channel.direction = 0.5");
  c = robotConfig();
  c.motors[2].channel.torque_limit = 50.0;  // MIT range ±40
  expectMsg(c, "CanMitBusConfig.motors[2].channel.torque_limit = 50");
  c = robotConfig();
  c.motors[1].limits.kd_max = -1;
  expectMsg(c, "CanMitBusConfig.motors[1].limits: MitMotorLimits.kd_max");
  c = robotConfig();
  c.motors.clear();
  expectMsg(c, "CanMitBusConfig.motors.size() = 0");
  c = robotConfig();
  c.sensor_base_id = 0x7FC;
  expectMsg(c, "CanMitBusConfig.sensor_base_id");
  // open() needs an open transport.
  CanUdpTransport closed{Link::hostConfig()};
  CanMitBus bus(closed, robotConfig());
  BOOST_CHECK_THROW(bus.open(), std::runtime_error);
  SensorFrame frame;
  frame.resize(kMotors);
  BOOST_TEST((bus.read(frame) == BusReadStatus::kNotOpen));
  BOOST_TEST((bus.write(commandFor(0)) == BusWriteStatus::kNotOpen));
}
