// EthercatBus ↔ EthercatRobotEmulator over EtherCAT-over-UDP on 127.0.0.1
// (ephemeral ports): the CiA 402 enable sequence, set-points decoded within
// the PDO scaling (through direction / zero offset), feedback, IMU and F/T
// from the sensor slaves, a drive fault → fault bit → automatic fault reset
// → re-enabled, stale sensors, wrong working counter, timeouts, NaN →
// damping, a device thread, and zero allocations per read/write/poll.
#define BOOST_TEST_MODULE ethercat_bus
#include <boost/test/unit_test.hpp>

#include "poise/drivers/bus/ethercat_bus.hpp"
#include "poise/emulation/ethercat_robot_emulator.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "support/allocation_counter.hpp"

using namespace poise;
using namespace poise::bus;
using poise::ethercat::Cia402State;

namespace {

constexpr int kDrives = 12;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

EthercatBusConfig robotConfig() {
  EthercatBusConfig c;
  for (int i = 0; i < kDrives; ++i) {
    EthercatDriveConfig d;
    d.scaling.rated_torque = 20.0;  // 0.02 N·m per mille
    d.channel.direction = (i % 4 == 3) ? -1.0 : 1.0;
    d.channel.zero_offset = 0.05 * i;
    d.channel.torque_limit = 25.0;
    d.channel.damping_kd = 1.5;
    c.drives.push_back(d);
  }
  c.read_timeout_us = 20000;
  return c;
}

struct Pair {
  EthercatRobotEmulator emu;
  EthercatBus bus;
  explicit Pair(EthercatBusConfig c = robotConfig()) : emu(c), bus(withPort(c, emu)) { bus.open(); }
  static EthercatBusConfig withPort(EthercatBusConfig c, EthercatRobotEmulator& emu) {
    emu.open();
    c.slave_port = emu.port();
    return c;
  }
};

ActuatorCommand commandFor(int tick) {
  ActuatorCommand c;
  c.resize(kDrives);
  for (int i = 0; i < kDrives; ++i) {
    c.position[i] = 0.4 * std::sin(0.01 * tick + i);
    c.velocity[i] = 1.5 * std::cos(0.02 * tick + i);
    c.kp[i] = 30.0 + i;
    c.kd[i] = 0.8 + 0.05 * i;
    c.torque[i] = 4.0 * std::sin(0.03 * tick - i);
  }
  return c;
}

BusReadStatus tick(Pair& p, const ActuatorCommand& cmd, SensorFrame& frame) {
  p.bus.write(cmd);
  p.emu.poll(20000);
  return p.bus.read(frame);
}

int enable(Pair& p, SensorFrame& frame) {
  for (int t = 0; t < 50; ++t) {
    tick(p, commandFor(t), frame);
    if (p.bus.allEnabled()) return t + 1;
  }
  return -1;
}

}  // namespace

BOOST_AUTO_TEST_CASE(enable_then_commands_and_state_cross_the_bus) {
  Pair p;
  SensorFrame frame;
  frame.resize(kDrives);
  const int ticks = enable(p, frame);
  BOOST_TEST_MESSAGE("enabled after " << ticks << " ticks");
  BOOST_REQUIRE(ticks > 0);
  BOOST_TEST(ticks <= 10);
  for (int i = 0; i < kDrives; ++i) {
    BOOST_TEST((p.bus.driveState(i) == Cia402State::kOperationEnabled));
    BOOST_TEST(p.emu.drive(i).followsSetpoints());
  }

  for (int i = 0; i < kDrives; ++i) p.emu.setActuatorState(i, 0.1 * i - 0.6, 0.2 * i - 1.0, 0.25 * i - 1.5);
  ImuSample imu;
  imu.gyro = Vec3(0.01, -0.02, 0.5);
  imu.accel = Vec3(-0.3, 0.2, 9.79);
  p.emu.setImu(imu);
  FootWrenchSample l, r;
  l.force = Vec3(3.25, -1.5, 210.0);
  l.torque = Vec3(0.75, -4.5, 0.125);
  r.force = Vec3(-2.0, 1.0, 190.5);
  r.torque = Vec3(-1.25, 2.5, -0.5);
  p.emu.setFootWrench(0, l);
  p.emu.setFootWrench(1, r);
  const ActuatorCommand cmd = commandFor(100);
  BOOST_TEST((p.bus.write(cmd) == BusWriteStatus::kOk));
  BOOST_REQUIRE((p.emu.poll(20000) == ethercat::SegmentStatus::kOk));
  BOOST_REQUIRE((p.bus.read(frame) == BusReadStatus::kOk));
  const ethercat::DriveScaling sc = robotConfig().drives[0].scaling;
  const double pos_q = 0.5 / sc.counts_per_rad + 1e-12, vel_q = 0.5 / sc.velocity_counts_per_rad_s + 1e-12;
  const double tau_q = 0.5 * sc.rated_torque / 1000.0 + 1e-12;
  for (int i = 0; i < kDrives; ++i) {
    const Setpoint s = p.emu.command(i);
    BOOST_TEST(std::abs(s.position - cmd.position[i]) <= pos_q);
    BOOST_TEST(std::abs(s.velocity - cmd.velocity[i]) <= vel_q);
    BOOST_TEST(std::abs(s.kp - cmd.kp[i]) <= 0.5 / sc.kp_scale + 1e-12);
    BOOST_TEST(std::abs(s.kd - cmd.kd[i]) <= 0.5 / sc.kd_scale + 1e-12);
    BOOST_TEST(std::abs(s.torque - cmd.torque[i]) <= tau_q);
    BOOST_TEST(std::abs(frame.encoder_position[i] - (0.1 * i - 0.6)) <= pos_q);
    BOOST_TEST(std::abs(frame.encoder_velocity[i] - (0.2 * i - 1.0)) <= vel_q);
    BOOST_TEST(std::abs(p.bus.measuredTorque(i) - (0.25 * i - 1.5)) <= tau_q);
  }
  for (int k = 0; k < 3; ++k) {
    BOOST_TEST(std::abs(frame.imu.gyro[k] - imu.gyro[k]) <= 0.5e-6 + 1e-12);
    BOOST_TEST(std::abs(frame.imu.accel[k] - imu.accel[k]) <= 0.5e-6 + 1e-12);
    BOOST_TEST(std::abs(frame.foot[0].force[k] - l.force[k]) <= 0.5e-3 + 1e-12);
    BOOST_TEST(std::abs(frame.foot[0].torque[k] - l.torque[k]) <= 0.5e-6 + 1e-12);
    BOOST_TEST(std::abs(frame.foot[1].force[k] - r.force[k]) <= 0.5e-3 + 1e-12);
    BOOST_TEST(std::abs(frame.foot[1].torque[k] - r.torque[k]) <= 0.5e-6 + 1e-12);
  }
  BOOST_TEST(frame.fault_bits == 0u);
  BOOST_TEST(p.bus.counters().stale == 0u);
  BOOST_TEST(p.bus.counters().lost == 0u);
  BOOST_TEST(p.bus.master().lastWkc() == 3 * kDrives + 2 * 3);
  // The emulated drive's torque law in actuator space.
  const Setpoint s = p.emu.command(3);  // a direction −1 drive
  BOOST_TEST(p.emu.appliedTorque(3, 0.1, -0.2) == s.kp * (s.position - 0.1) + s.kd * (s.velocity + 0.2) + s.torque,
             boost::test_tools::tolerance(1e-9));
}

BOOST_AUTO_TEST_CASE(drive_fault_is_reported_reset_and_reenabled) {
  Pair p;
  SensorFrame frame;
  frame.resize(kDrives);
  BOOST_REQUIRE(enable(p, frame) > 0);
  p.emu.raiseFault(5, 0x2310);
  bool saw_fault = false;
  int t = 0;
  for (; t < 60; ++t) {
    tick(p, commandFor(t), frame);
    if (frame.fault_bits & fault_bits::actuator(5)) saw_fault = true;
    if (saw_fault && p.bus.allEnabled() && frame.fault_bits == 0u) break;
  }
  BOOST_TEST(saw_fault);
  BOOST_TEST(t < 60);
  BOOST_TEST(p.bus.faultResets(5) >= 1u);
  BOOST_TEST(p.bus.faultResets(4) == 0u);
  BOOST_TEST(p.emu.drive(5).errorCode() == 0u);
  BOOST_TEST((p.bus.driveState(5) == Cia402State::kOperationEnabled));
}

BOOST_AUTO_TEST_CASE(sensor_faults_stale_and_lost_samples) {
  Pair p;
  SensorFrame frame;
  frame.resize(kDrives);
  BOOST_REQUIRE(enable(p, frame) > 0);
  p.emu.setSensorFault(1, true);
  BOOST_REQUIRE((tick(p, commandFor(0), frame) == BusReadStatus::kOk));
  BOOST_TEST(frame.fault_bits == fault_bits::kLeftFoot);
  p.emu.setSensorFault(1, false);
  ImuSample bad;
  bad.gyro = Vec3(kNaN, 0, 0);
  const Vec3 last_gyro = frame.imu.gyro;
  p.emu.setImu(bad);
  BOOST_REQUIRE((tick(p, commandFor(1), frame) == BusReadStatus::kOk));
  BOOST_TEST(frame.fault_bits == fault_bits::kImu);
  BOOST_TEST(frame.imu.gyro.isApprox(last_gyro));
  p.emu.setImu(ImuSample{});

  // A sensor stream that stops: the counter freezes → stale, partial.
  const std::uint64_t stale0 = p.bus.counters().stale;
  p.emu.setSensorsEnabled(false);
  tick(p, commandFor(2), frame);  // the last fresh sample is still in flight
  BOOST_TEST((tick(p, commandFor(3), frame) == BusReadStatus::kPartial));
  BOOST_TEST((tick(p, commandFor(4), frame) == BusReadStatus::kPartial));
  BOOST_TEST(p.bus.counters().stale >= stale0 + 3 * 2);
  BOOST_TEST(p.bus.lastMissing() == (fault_bits::kImu | fault_bits::kLeftFoot | fault_bits::kRightFoot));
  p.emu.setSensorsEnabled(true);
  tick(p, commandFor(5), frame);
  BOOST_TEST((tick(p, commandFor(6), frame) == BusReadStatus::kOk));

  // Frames the bus never saw (the device processed a frame nobody read) are lost samples.
  const std::uint64_t lost0 = p.bus.counters().lost;
  p.emu.poll(0);  // nothing pending: no sample consumed
  p.bus.write(commandFor(7));
  p.emu.poll(20000);
  p.bus.write(commandFor(8));  // supersedes the unread reply
  p.emu.poll(20000);
  p.bus.read(frame);  // takes the second reply (the first is stale), sensors skipped one sample
  BOOST_TEST(p.bus.counters().lost == lost0 + 3);
}

BOOST_AUTO_TEST_CASE(wrong_wkc_and_timeout_are_no_data) {
  Pair p;
  SensorFrame frame;
  frame.resize(kDrives);
  BOOST_REQUIRE(enable(p, frame) > 0);
  frame.encoder_position[0] = 9.0;
  p.emu.segment().setPresent(kDrives + 1, false);  // the left F/T slave unplugged
  BOOST_TEST((tick(p, commandFor(0), frame) == BusReadStatus::kNoData));
  BOOST_TEST(p.bus.counters().wrong_wkc == 1u);
  BOOST_TEST(frame.encoder_position[0] == 9.0);
  p.emu.segment().setPresent(kDrives + 1, true);
  BOOST_TEST((tick(p, commandFor(1), frame) == BusReadStatus::kOk));

  // The device stops answering: no data after the timeout.
  EthercatBusConfig c = robotConfig();
  c.read_timeout_us = 3000;
  EthercatRobotEmulator silent(c);
  silent.open();
  c.slave_port = silent.port();
  EthercatBus bus(c);
  bus.open();
  const auto t0 = std::chrono::steady_clock::now();
  BOOST_TEST((bus.read(frame) == BusReadStatus::kNoData));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BOOST_TEST(waited >= 0.003);
  BOOST_TEST(waited < 0.2);
  BOOST_TEST(bus.counters().read_no_data == 1u);
  BOOST_TEST(bus.counters().actuator_missing == static_cast<std::uint64_t>(kDrives));
  BOOST_TEST(bus.counters().sensor_missing == 3u);
}

BOOST_AUTO_TEST_CASE(nan_is_damping_and_torque_clamped) {
  Pair p;
  SensorFrame frame;
  frame.resize(kDrives);
  BOOST_REQUIRE(enable(p, frame) > 0);
  ActuatorCommand cmd = commandFor(0);
  cmd.velocity[1] = kNaN;
  cmd.torque[2] = 80.0;  // limit 25
  cmd.torque[3] = 80.0;  // direction −1
  BOOST_TEST((p.bus.write(cmd) == BusWriteStatus::kSanitized));
  p.emu.poll(20000);
  p.bus.read(frame);
  const Setpoint d = p.emu.command(1);
  BOOST_TEST(d.kp == 0.0);
  BOOST_TEST(d.kd == 1.5, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(d.torque == 0.0);
  BOOST_TEST(d.velocity == 0.0);
  BOOST_TEST(std::abs(p.emu.command(2).torque - 25.0) <= 0.01 + 1e-12);
  BOOST_TEST(std::abs(p.emu.command(3).torque - 25.0) <= 0.01 + 1e-12);
  BOOST_TEST(p.bus.counters().nan_commands == 1u);
  BOOST_TEST(p.bus.counters().clamped_commands == 2u);
}

BOOST_AUTO_TEST_CASE(device_thread_and_open_check) {
  EthercatBusConfig c = robotConfig();
  EthercatRobotEmulator emu(c);
  emu.open();
  for (int i = 0; i < kDrives; ++i) emu.setActuatorState(i, -0.03 * i, 0.0, 0.0);
  std::atomic<bool> stop{false};
  std::thread device([&] {
    while (!stop.load()) emu.poll(2000);
  });
  c.slave_port = emu.port();
  c.open_check_timeout_us = 100000;
  EthercatBus bus(c);
  bus.open();  // BRD counts all 15 slaves
  SensorFrame frame;
  frame.resize(kDrives);
  int ok = 0;
  ActuatorCommand cmd;
  for (int t = 0; t < 300; ++t) {
    ok += bus.read(frame) == BusReadStatus::kOk;
    cmd = commandFor(t);
    bus.write(cmd);
  }
  bus.read(frame);
  stop = true;
  device.join();
  BOOST_TEST(ok >= 290);
  BOOST_TEST(bus.allEnabled());
  for (int i = 0; i < kDrives; ++i) {
    BOOST_TEST(std::abs(emu.command(i).torque - cmd.torque[i]) <= 0.01 + 1e-12);
    BOOST_TEST(std::abs(frame.encoder_position[i] + 0.03 * i) <= 1e-4);
  }
  // open() refuses a segment that lacks slaves.
  EthercatBusConfig more = c;
  more.drives.push_back(more.drives[0]);
  EthercatRobotEmulator small(c);
  small.open();
  more.slave_port = small.port();
  std::atomic<bool> stop2{false};
  std::thread device2([&] {
    while (!stop2.load()) small.poll(2000);
  });
  EthercatBus big(more);
  try {
    big.open();
    BOOST_ERROR("open() accepted 15 of 16 slaves");
  } catch (const std::runtime_error& e) {
    BOOST_TEST(std::string(e.what()).find("15 of 16 slaves") != std::string::npos, e.what());
  }
  stop2 = true;
  device2.join();
  BOOST_TEST(!big.isOpen());
}

BOOST_AUTO_TEST_CASE(read_write_and_poll_allocate_nothing) {
  Pair p;
  SensorFrame frame;
  frame.resize(kDrives);
  BOOST_REQUIRE(enable(p, frame) > 0);
  ActuatorCommand cmd = commandFor(0);
  const long before = poise::test::heapAllocations();
  int ok = 0;
  for (int t = 0; t < 200; ++t) {
    cmd.kd[t % kDrives] = (t % 5 == 0) ? kNaN : 1.0;
    ok += tick(p, cmd, frame) == BusReadStatus::kOk;
  }
  BOOST_TEST(poise::test::heapAllocations() == before);
  BOOST_TEST(ok == 200);
}

BOOST_AUTO_TEST_CASE(configuration_errors_name_the_field) {
  auto expectMsg = [](const EthercatBusConfig& c, const std::string& needle) {
    try {
      EthercatBus b(c);
      BOOST_ERROR("no exception for " << needle);
    } catch (const std::invalid_argument& e) {
      BOOST_TEST(std::string(e.what()).find(needle) != std::string::npos, needle << " not in: " << e.what());
    }
  };
  EthercatBusConfig c = robotConfig();
  c.drives[7].mapping = ethercat::PdoMapping(
      {{0x6040, 0, 16, -1}, {0x6060, 0, 8, -1}, {0x6071, 0, 16, -1}},
      {{0x6041, 0, 16, -1}, {0x6061, 0, 8, -1}, {0x6064, 0, 32, -1}});
  expectMsg(c, "EthercatBusConfig.drives[7].mapping: velocity");
  c = robotConfig();
  c.drives[2].channel.torque_limit = -1.0;
  expectMsg(c, "EthercatBusConfig.drives[2].channel.torque_limit = -1");
  c = robotConfig();
  c.drives[4].scaling.counts_per_rad = 0.0;
  expectMsg(c, "EthercatBusConfig.drives[4].scaling.counts_per_rad");
  c = robotConfig();
  c.drives.clear();
  expectMsg(c, "EthercatBusConfig.drives.size() = 0");
  c = robotConfig();
  c.mode = static_cast<ethercat::OperationMode>(3);
  expectMsg(c, "EthercatBusConfig.mode = 3");
  c = robotConfig();
  c.slave_address = "not.an.ip";
  EthercatBus b(c);
  try {
    b.open();
    BOOST_ERROR("open() accepted a bad address");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("EthercatUdpMasterConfig.slave_address = 'not.an.ip'") != std::string::npos,
               e.what());
  }
  SensorFrame frame;
  frame.resize(kDrives);
  BOOST_TEST((b.read(frame) == BusReadStatus::kNotOpen));
}
