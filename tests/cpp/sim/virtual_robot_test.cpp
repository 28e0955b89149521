// VirtualRobot on pa45 against the REAL masters in one process: a thread runs
// the robot (lockstep unless said otherwise), the test thread is a joint PD
// controller holding the first frame's encoder pose through CanMitBus over
// CanUdpTransport or EthercatBus. Standing, lockstep determinism, 10 % frame
// loss, motor fault → fault bit, sensor stop → missing, NaN sensor → fault
// bit, corrupted frames → malformed at the receiver, never a NaN torque, no
// allocation per tick, realtime pacing, option validation. The lockstep
// steps/s is printed.
#define BOOST_TEST_MODULE virtual_robot
#include <boost/test/unit_test.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "support/read_file.hpp"
#include "poise/drivers/bus/can_mit_bus.hpp"
#include "poise/drivers/bus/ethercat_bus.hpp"
#include "poise/drivers/can/can_udp_transport.hpp"
#include "poise/sim/virtual_robot.hpp"
#include "support/allocation_counter.hpp"

using namespace poise;
using namespace poise::sim;
using poise::bus::ActuatorBus;
using poise::bus::BusReadStatus;

using poise::test::readFile;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::string& closedXml() {
  static const std::string xml = readFile(POISE_PA45_CLOSED_MJCF);
  return xml;
}

int pa45Actuators() {
  static const int n = [] {
    MujocoRobotOptions o;
    o.xml = closedXml();
    return MujocoRobot(o).numActuators();
  }();
  return n;
}

bus::CanMitBusConfig canConfig(int n) {
  bus::CanMitBusConfig c;
  for (int i = 0; i < n; ++i) {
    bus::CanMotorConfig m;
    m.can_id = static_cast<std::uint8_t>(i + 1);
    m.limits.t_min = -160.0;
    m.limits.t_max = 160.0;
    m.limits.kd_max = 20.0;
    m.channel.direction = (i % 3 == 1) ? -1.0 : 1.0;  // the devices' own coordinates differ
    m.channel.zero_offset = 0.05 * (i - 4);
    m.channel.torque_limit = 150.0;
    c.motors.push_back(m);
  }
  c.read_timeout_us = 200000;  // a healthy lockstep tick returns at once; a loaded CI machine may starve the robot thread for tens of ms
  return c;
}

bus::EthercatBusConfig ethercatConfig(int n) {
  bus::EthercatBusConfig c;
  for (int i = 0; i < n; ++i) {
    bus::EthercatDriveConfig d;
    d.scaling.rated_torque = 100.0;
    d.channel.direction = (i % 4 == 3) ? -1.0 : 1.0;
    d.channel.zero_offset = 0.03 * i;
    d.channel.torque_limit = 150.0;
    c.drives.push_back(d);
  }
  c.slave_port = 0;  // the robot binds an ephemeral port
  c.read_timeout_us = 200000;
  return c;
}

VirtualRobotOptions options(rt::BusKind kind, double duration) {
  VirtualRobotOptions o;
  o.robot.xml = closedXml();
  o.bus.kind = kind;
  o.bus.can = canConfig(pa45Actuators());
  o.bus.ethercat = ethercatConfig(pa45Actuators());
  o.mode = VirtualRobotMode::kLockstep;
  o.duration = duration;
  return o;
}

/// What the controller saw, per tick.
struct Trace {
  std::vector<std::uint32_t> fault_bits, missing;
  std::vector<BusReadStatus> status;
  std::vector<double> velocity0;  // actuator 0's encoder velocity [rad/s]
  bus::BusCounters bus;
  VirtualRobotSummary summary;
  long allocations_mid_run{-1};  // heap allocations between ticks 100 and 600 (both threads)
};

/// Per-tick hook on the command about to be written (tick, command).
using Tweak = std::function<void(int, ActuatorCommand&)>;

/// Runs the robot on a thread and a joint PD on `bus` holding the first
/// frame's pose, until the robot's run() returns (duration, fall) or
/// max_ticks (then stop()). `pace`: one tick per millisecond (realtime robot).
Trace holdPose(ActuatorBus& bus, VirtualRobot& vr, const Tweak& tweak = {}, int max_ticks = 20000, bool pace = false) {
  Trace tr;
  std::atomic<bool> done{false};
  std::thread robot([&] {
    tr.summary = vr.run();
    done = true;
  });
  bus.open();
  const int n = bus.numActuators();
  SensorFrame frame;
  frame.resize(n);
  ActuatorCommand cmd, sent;  // the hold command; what goes out this tick (tweaked)
  cmd.resize(n);
  sent.resize(n);
  tr.fault_bits.reserve(static_cast<std::size_t>(max_ticks) + 1);
  tr.missing.reserve(static_cast<std::size_t>(max_ticks) + 1);
  tr.status.reserve(static_cast<std::size_t>(max_ticks) + 1);
  tr.velocity0.reserve(static_cast<std::size_t>(max_ticks) + 1);
  bool have_pose = false;
  long alloc0 = 0;
  auto next = std::chrono::steady_clock::now();
  for (int k = 0; !done; ++k) {
    if (k == 100) alloc0 = test::heapAllocations();
    if (k == 600) tr.allocations_mid_run = test::heapAllocations() - alloc0;
    const bus::BusCounters before = bus.counters();
    const BusReadStatus s = bus.read(frame);
    if (done && s != BusReadStatus::kOk) {  // the read after the robot's last reply: not a tick
      tr.bus = before;
      break;
    }
    tr.bus = bus.counters();
    tr.status.push_back(s);
    tr.fault_bits.push_back(frame.fault_bits);
    tr.missing.push_back(bus.lastMissing());
    tr.velocity0.push_back(frame.encoder_velocity[0]);
    if (!have_pose && (s == BusReadStatus::kOk || s == BusReadStatus::kPartial) && frame.encoder_position.allFinite() &&
        frame.encoder_position.cwiseAbs().sum() > 0.0) {
      cmd.position = frame.encoder_position;  // the nominal stance the robot waits in
      cmd.kp.setConstant(400.0);
      cmd.kd.setConstant(10.0);
      have_pose = true;
    }
    sent = cmd;  // same sizes: no allocation
    if (tweak) tweak(k, sent);
    bus.write(sent);
    if (k >= max_ticks) vr.stop();
    if (pace) std::this_thread::sleep_until(next += std::chrono::milliseconds(1));
  }
  robot.join();
  bus.close();
  return tr;
}

/// The controller's CAN end, bound first (the robot needs its port), and the bus over it.
struct CanController {
  can::CanUdpTransport host;
  std::unique_ptr<VirtualRobot> vr;
  std::unique_ptr<bus::CanMitBus> bus;
  explicit CanController(VirtualRobotOptions o) : host(hostConfig()) {
    host.open();
    o.bus.can_udp.local_port = host.localPort();
    o.bus.can_udp.remote_port = 0;
    vr = std::make_unique<VirtualRobot>(o);
    host.setRemote("127.0.0.1", vr->port());
    bus = std::make_unique<bus::CanMitBus>(host, o.bus.can);
  }
  static can::CanUdpConfig hostConfig() {
    can::CanUdpConfig c;
    c.require_remote = false;
    return c;
  }
};

struct EthercatController {
  std::unique_ptr<VirtualRobot> vr;
  std::unique_ptr<bus::EthercatBus> bus;
  explicit EthercatController(VirtualRobotOptions o) {
    o.bus.kind = rt::BusKind::kEthercat;
    vr = std::make_unique<VirtualRobot>(o);
    bus::EthercatBusConfig c = o.bus.ethercat;
    c.slave_port = vr->port();
    bus = std::make_unique<bus::EthercatBus>(c);
  }
};

void expectStanding(const Trace& tr, const VirtualRobot& vr, double duration) {
  BOOST_TEST(!tr.summary.fell, tr.summary.fall_reason);
  BOOST_TEST(tr.summary.steps == static_cast<std::uint64_t>(std::lround(duration / vr.robot().timestep())));
  BOOST_TEST(vr.robot().basePosition().z() > 0.6);
  BOOST_TEST(tr.summary.counters.non_finite_torques == 0u);
  BOOST_TEST(vr.robot().counters().non_finite_components == 0u);
}

}  // namespace

BOOST_AUTO_TEST_CASE(can_lockstep_stands_deterministically) {
  constexpr double kDuration = 1.5;
  VecX q_first;
  for (int run = 0; run < 2; ++run) {
    CanController c(options(rt::BusKind::kCanMit, kDuration));
    const Trace tr = holdPose(*c.bus, *c.vr);
    expectStanding(tr, *c.vr, kDuration);
    const VirtualRobotCounters& k = tr.summary.counters;
    // Every tick's set arrived whole: one step per complete set, nothing rejected.
    BOOST_TEST(k.sets_complete == k.steps);
    BOOST_TEST(k.sets_repeated + k.sets_timed_out == 0u);
    BOOST_TEST(k.rejected == 0u);
    BOOST_TEST(k.faultsInjected() == 0u);
    // The controller got every reply and sample of every tick after the first.
    BOOST_TEST(tr.bus.actuator_missing == 0u);
    BOOST_TEST(tr.bus.malformed == 0u);
    BOOST_TEST(tr.bus.lost == 0u);
    BOOST_TEST(tr.allocations_mid_run == 0);
    std::printf("virtual robot, CAN lockstep: %llu steps in %.3f s wall = %.0f steps/s\n",
                static_cast<unsigned long long>(k.steps), tr.summary.wall_time, k.steps / tr.summary.wall_time);
    if (run == 0) {
      q_first = c.vr->robot().qpos();
    } else {
      BOOST_TEST((c.vr->robot().qpos() == q_first));  // bit-identical
    }
  }
}

BOOST_AUTO_TEST_CASE(ethercat_lockstep_stands_deterministically) {
  constexpr double kDuration = 1.5;
  VecX q_first;
  for (int run = 0; run < 2; ++run) {
    EthercatController c(options(rt::BusKind::kEthercat, kDuration));
    const Trace tr = holdPose(*c.bus, *c.vr);
    expectStanding(tr, *c.vr, kDuration);
    const VirtualRobotCounters& k = tr.summary.counters;
    BOOST_TEST(k.sets_complete == k.steps);  // one LRW frame, one step
    BOOST_TEST(k.rejected == 0u);
    BOOST_TEST(tr.bus.wrong_wkc == 0u);
    BOOST_TEST(tr.bus.read_no_data == 0u);
    BOOST_TEST(tr.allocations_mid_run == 0);
    std::printf("virtual robot, EtherCAT lockstep: %llu steps in %.3f s wall = %.0f steps/s\n",
                static_cast<unsigned long long>(k.steps), tr.summary.wall_time, k.steps / tr.summary.wall_time);
    if (run == 0) {
      q_first = c.vr->robot().qpos();
    } else {
      BOOST_TEST((c.vr->robot().qpos() == q_first));
    }
  }
}

BOOST_AUTO_TEST_CASE(lockstep_reply_carries_the_post_step_state) {
  // One tick's extra feed-forward torque on actuator 0: with deferred replies
  // the very next read already shows its velocity change (the step ran before
  // the reply); a pre-step reply would show it one tick later.
  constexpr int kKick = 300;
  for (rt::BusKind kind : {rt::BusKind::kEthercat, rt::BusKind::kCanMit}) {
    VirtualRobotOptions o = options(kind, 0.4);
    std::unique_ptr<CanController> can;
    std::unique_ptr<EthercatController> ecat;
    ActuatorBus* bus = nullptr;
    VirtualRobot* vr = nullptr;
    if (kind == rt::BusKind::kCanMit) {
      can = std::make_unique<CanController>(o);
      bus = can->bus.get();
      vr = can->vr.get();
    } else {
      ecat = std::make_unique<EthercatController>(o);
      bus = ecat->bus.get();
      vr = ecat->vr.get();
    }
    const Trace tr = holdPose(*bus, *vr, [](int k, ActuatorCommand& cmd) {
      if (k == kKick) cmd.torque[0] = 100.0;
    });
    const auto dv = [&](int k) { return tr.velocity0[static_cast<std::size_t>(k + 1)] - tr.velocity0[static_cast<std::size_t>(k)]; };
    BOOST_TEST_INFO("bus " << static_cast<int>(kind));
    BOOST_TEST(std::abs(dv(kKick - 1)) < 0.05);  // before: standing still
    BOOST_TEST(dv(kKick) > 0.1);                 // the read right after the kicked command
  }
}

BOOST_AUTO_TEST_CASE(can_ten_percent_frame_loss_still_stands) {
  constexpr double kDuration = 1.0;
  VirtualRobotOptions o = options(rt::BusKind::kCanMit, kDuration);
  o.bus.can.read_timeout_us = 2000;  // a lost reply costs the controller this much
  o.faults.seed = 7;
  o.faults.to_robot.loss = 0.10;       // per CAN frame
  o.faults.to_controller.loss = 0.10;  // per datagram (a tick's replies + sample)
  CanController c(o);
  const Trace tr = holdPose(*c.bus, *c.vr);
  expectStanding(tr, *c.vr, kDuration);
  const VirtualRobotCounters& k = tr.summary.counters;
  const double to_robot_rate = static_cast<double>(k.to_robot.dropped) / static_cast<double>(k.to_robot.units);
  const double to_controller_rate = static_cast<double>(k.to_controller.dropped) / static_cast<double>(k.to_controller.units);
  BOOST_TEST(to_robot_rate > 0.07);
  BOOST_TEST(to_robot_rate < 0.13);
  BOOST_TEST(to_controller_rate > 0.06);
  BOOST_TEST(to_controller_rate < 0.14);
  // Incomplete sets were stepped (repeat or timeout), every step counted once.
  BOOST_TEST(k.sets_repeated + k.sets_timed_out > 0u);
  BOOST_TEST(k.sets_complete + k.sets_repeated + k.sets_timed_out == k.steps);
  // The controller saw the losses frame by frame (CAN loses frames one at a
  // time): motors without a reply and sensor samples missing, ≈ 10 % of each —
  // while a tick with nothing at all (27 frames lost together) never happens.
  const double replies = static_cast<double>(tr.bus.reads) * c.vr->numActuators();
  BOOST_TEST(static_cast<double>(tr.bus.actuator_missing) / replies > 0.05);
  BOOST_TEST(static_cast<double>(tr.bus.actuator_missing) / replies < 0.3);
  BOOST_TEST(tr.bus.sensor_missing > 0u);
  // At most the first read (before any command), plus reads starved of CPU
  // past their 2 ms timeout on a loaded machine (seen: 1.6 %); per-datagram
  // loss (the bug this guards against) empties ~10 % of the reads.
  BOOST_TEST(static_cast<double>(tr.bus.read_no_data) <= 1.0 + 0.05 * static_cast<double>(tr.bus.reads));
  BOOST_TEST(tr.summary.counters.faultsInjected() == k.to_robot.dropped + k.to_controller.dropped);
  BOOST_TEST(tr.allocations_mid_run == 0);  // the fault paths allocate nothing either
}

BOOST_AUTO_TEST_CASE(ethercat_ten_percent_frame_loss_still_stands) {
  constexpr double kDuration = 1.0;
  VirtualRobotOptions o = options(rt::BusKind::kEthercat, kDuration);
  o.bus.ethercat.read_timeout_us = 2000;
  o.faults.seed = 11;
  o.faults.to_robot.loss = 0.10;
  o.faults.to_controller.loss = 0.10;
  EthercatController c(o);
  const Trace tr = holdPose(*c.bus, *c.vr);
  expectStanding(tr, *c.vr, kDuration);
  const VirtualRobotCounters& k = tr.summary.counters;
  BOOST_TEST(k.to_robot.dropped > 0u);
  BOOST_TEST(k.to_controller.dropped > 0u);
  // Every lost frame (either way) is a tick without a reply for the master.
  BOOST_TEST(c.bus->master().counters().no_reply >= k.to_robot.dropped + k.to_controller.dropped);
  BOOST_TEST(tr.bus.read_no_data > 0u);
}

namespace {

/// Motor 3 faulted over [0.2, 0.3) s, the IMU sends NaN over [0.4, 0.5) s,
/// the sensor streams stop over [0.6, 0.63) s (short: over CAN each of those
/// ticks costs the controller its full read timeout).
VirtualRobotOptions deviceFaultOptions(rt::BusKind kind) {
  VirtualRobotOptions o = options(kind, 0.8);
  o.stop_on_fall = false;
  o.faults.device_faults = {{DeviceFaultKind::kMotorFault, 3, 0.2, 0.1, 0x2310},
                            {DeviceFaultKind::kSensorInvalid, 0, 0.4, 0.1},
                            {DeviceFaultKind::kSensorStop, 0, 0.6, 0.03}};
  return o;
}

/// Ticks of [first, last) with (bits & mask) ≠ 0.
int ticksWith(const std::vector<std::uint32_t>& bits, std::uint32_t mask, int first, int last) {
  int n = 0;
  for (int k = first; k < last && k < static_cast<int>(bits.size()); ++k) n += (bits[static_cast<std::size_t>(k)] & mask) ? 1 : 0;
  return n;
}

}  // namespace

BOOST_AUTO_TEST_CASE(can_device_faults_reach_the_controller) {
  CanController c(deviceFaultOptions(rt::BusKind::kCanMit));
  const Trace tr = holdPose(*c.bus, *c.vr);
  // Lockstep: the read of tick k carries the state after step k (t = k ms);
  // the first read answers the enter-motor-mode frames, before any step.
  const std::uint32_t motor3 = bus::fault_bits::actuator(3);
  BOOST_TEST(ticksWith(tr.fault_bits, motor3, 0, 195) == 0);
  BOOST_TEST(ticksWith(tr.fault_bits, motor3, 205, 295) == 90);  // ticks 201..300 (5-tick margins)
  BOOST_TEST(ticksWith(tr.fault_bits, motor3, 305, 800) == 0);
  BOOST_TEST(c.bus->motorErrorCode(3) == 0u);  // healthy again
  BOOST_TEST(tr.summary.counters.motor_fault_ticks >= 99u);  // 100 steps of 1 ms, ±1 for the float clock
  BOOST_TEST(tr.summary.counters.motor_fault_ticks <= 101u);
  // NaN IMU → INVALID on the wire → the IMU fault bit, and no NaN in the frame.
  BOOST_TEST(ticksWith(tr.fault_bits, bus::fault_bits::kImu, 0, 395) == 0);
  BOOST_TEST(ticksWith(tr.fault_bits, bus::fault_bits::kImu, 405, 495) == 90);
  BOOST_TEST(tr.summary.counters.sensor_invalid_ticks >= 99u);  // 100 steps of 1 ms, ±1 for the float clock
  BOOST_TEST(tr.summary.counters.sensor_invalid_ticks <= 101u);
  // Sensor stop → the motors still answer; every sensor stream missing.
  BOOST_TEST(ticksWith(tr.missing, bus::fault_bits::kImu | bus::fault_bits::kLeftFoot, 605, 625) == 20);
  BOOST_TEST(ticksWith(tr.missing, bus::fault_bits::kImu, 2, 595) == 0);
  BOOST_TEST(ticksWith(tr.missing, bus::fault_bits::kImu, 640, 800) == 0);  // streams back
  BOOST_TEST(tr.bus.sensor_missing >= 20u * 6u);
  BOOST_TEST((tr.status[615] == BusReadStatus::kPartial));
  BOOST_TEST(tr.summary.counters.sensor_stop_ticks >= 29u);  // 30 steps of 1 ms, ±1 for the float clock
  BOOST_TEST(tr.summary.counters.sensor_stop_ticks <= 31u);
  BOOST_TEST(tr.summary.counters.device_faults_started == 3u);
  BOOST_TEST(tr.summary.counters.non_finite_torques == 0u);
  BOOST_TEST(tr.allocations_mid_run == 0);
}

BOOST_AUTO_TEST_CASE(ethercat_device_faults_reach_the_controller) {
  EthercatController c(deviceFaultOptions(rt::BusKind::kEthercat));
  const Trace tr = holdPose(*c.bus, *c.vr);
  // Tick indices: the first frames enable the drives (clock frozen); find
  // the offset from the first tick the robot stepped on (read = state after
  // step k − offset).
  const std::uint32_t motor3 = bus::fault_bits::actuator(3);
  int first_fault = -1;
  for (std::size_t k = 0; k < tr.fault_bits.size(); ++k)
    if (tr.fault_bits[k] & motor3) {
      first_fault = static_cast<int>(k);
      break;
    }
  BOOST_TEST_REQUIRE(first_fault > 0);
  const int offset = first_fault - 200;  // the fault starts at step 200
  BOOST_TEST(offset >= 0);
  BOOST_TEST(offset < 20);
  // The master resets the fault; the injected fault persists, so the bit
  // stays for most of the window, then clears for good.
  BOOST_TEST(ticksWith(tr.fault_bits, motor3, offset + 200, offset + 300) > 50);
  BOOST_TEST(ticksWith(tr.fault_bits, motor3, offset + 310, offset + 800) == 0);
  BOOST_TEST(c.bus->faultResets(3) > 0u);
  BOOST_TEST(ticksWith(tr.fault_bits, bus::fault_bits::kImu, offset + 405, offset + 495) == 90);
  BOOST_TEST(ticksWith(tr.fault_bits, bus::fault_bits::kImu, 0, offset + 395) == 0);
  // Sensor stop: the counters freeze, the master counts stale samples and missing sensors.
  BOOST_TEST(ticksWith(tr.missing, bus::fault_bits::kImu, offset + 605, offset + 625) == 20);
  BOOST_TEST(ticksWith(tr.missing, bus::fault_bits::kImu, offset + 640, offset + 800) == 0);
  BOOST_TEST(tr.bus.stale >= 20u * 3u);
  BOOST_TEST(tr.summary.counters.non_finite_torques == 0u);
}

BOOST_AUTO_TEST_CASE(can_corrupted_frames_counted_malformed_by_the_receiver) {
  VirtualRobotOptions o = options(rt::BusKind::kCanMit, 0.5);
  o.bus.can.read_timeout_us = 2000;
  o.stop_on_fall = false;
  o.faults.seed = 3;
  o.faults.to_robot.corrupt = 0.02;       // a CAN frame with a DLC one short
  o.faults.to_controller.corrupt = 0.05;  // a malformed CAN-over-UDP datagram
  CanController c(o);
  const Trace tr = holdPose(*c.bus, *c.vr);
  const VirtualRobotCounters& k = tr.summary.counters;
  BOOST_TEST(k.to_robot.corrupted > 0u);
  BOOST_TEST(k.to_controller.corrupted > 0u);
  // The robot's MIT decoders rejected exactly the corrupted frames ...
  BOOST_TEST(k.malformed == k.to_robot.corrupted);
  // ... and the controller's transport the corrupted datagrams, by reason: never
  // more than were corrupted, and all but the few a real-time run can miss (the
  // loop stops with datagrams in flight, or loopback drops some under load: a
  // fresh-clone CI run counted 681 of 683, the others all of them).
  const can::CanUdpCounters& u = c.host.udpCounters();
  BOOST_TEST(c.host.counters().rx_malformed <= k.to_controller.corrupted);
  BOOST_TEST(c.host.counters().rx_malformed + 5u >= k.to_controller.corrupted);
  BOOST_TEST(u.wrong_version > 0u);
  BOOST_TEST(u.truncated > 0u);
  BOOST_TEST(u.trailing_bytes > 0u);
  BOOST_TEST(!tr.summary.fell);
}

BOOST_AUTO_TEST_CASE(ethercat_corrupted_frames_counted_malformed_by_the_receiver) {
  VirtualRobotOptions o = options(rt::BusKind::kEthercat, 0.5);
  o.bus.ethercat.read_timeout_us = 2000;
  o.stop_on_fall = false;
  o.faults.seed = 5;
  o.faults.to_robot.corrupt = 0.05;
  o.faults.to_controller.corrupt = 0.05;
  EthercatController c(o);
  const Trace tr = holdPose(*c.bus, *c.vr);
  const VirtualRobotCounters& k = tr.summary.counters;
  BOOST_TEST(k.to_robot.corrupted > 0u);
  BOOST_TEST(k.to_controller.corrupted > 0u);
  BOOST_TEST(k.malformed == k.to_robot.corrupted);  // segment: malformed + wrong type
  BOOST_TEST(c.bus->master().counters().malformed == k.to_controller.corrupted);
  BOOST_TEST(!tr.summary.fell);
}

BOOST_AUTO_TEST_CASE(duplicated_and_delayed_frames_are_counted) {
  VirtualRobotOptions o = options(rt::BusKind::kCanMit, 0.5);
  o.bus.can.read_timeout_us = 2000;
  o.faults.seed = 9;
  o.faults.to_controller.duplicate = 0.05;
  o.faults.to_controller.delay = 0.05;
  o.faults.to_controller.delay_ticks = 2;
  CanController c(o);
  const Trace tr = holdPose(*c.bus, *c.vr);
  expectStanding(tr, *c.vr, 0.5);
  const VirtualRobotCounters& k = tr.summary.counters;
  BOOST_TEST(k.to_controller.duplicated > 0u);
  BOOST_TEST(k.to_controller.delayed > 0u);
  // A repeated batch: the second motor replies are duplicates, the repeated samples stale.
  BOOST_TEST(tr.bus.duplicate + tr.bus.stale > 0u);
}

BOOST_AUTO_TEST_CASE(ethercat_duplicated_and_delayed_frames_are_rejected_as_old) {
  VirtualRobotOptions o = options(rt::BusKind::kEthercat, 0.6);
  o.bus.ethercat.read_timeout_us = 2000;
  o.faults.seed = 13;
  o.faults.to_robot.duplicate = 0.03;  // the copy repeats the frame index
  o.faults.to_robot.delay = 0.03;      // by then the master has moved on
  o.faults.to_robot.delay_ticks = 2;
  o.faults.to_controller.delay = 0.05;  // a late reply: stale for the master
  o.faults.to_controller.delay_ticks = 2;
  EthercatController c(o);
  const Trace tr = holdPose(*c.bus, *c.vr);
  expectStanding(tr, *c.vr, 0.6);
  const VirtualRobotCounters& k = tr.summary.counters;
  BOOST_TEST(k.to_robot.duplicated > 0u);
  BOOST_TEST(k.to_robot.delayed > 0u);
  BOOST_TEST(k.to_controller.delayed > 0u);
  // Every copy and every late frame is out of sequence at the robot (a few
  // late ones may still be held when the run ends).
  BOOST_TEST(k.out_of_sequence <= k.to_robot.duplicated + k.to_robot.delayed);
  BOOST_TEST(k.out_of_sequence + 3u >= k.to_robot.duplicated + k.to_robot.delayed);
  // Every late reply that went out is stale at the master.
  BOOST_TEST(c.bus->master().counters().stale + 3u >= k.to_controller.delayed);
  BOOST_TEST(c.bus->master().counters().stale > 0u);
}

BOOST_AUTO_TEST_CASE(never_a_nan_torque_on_the_robot) {
  VirtualRobotOptions o = options(rt::BusKind::kCanMit, 0.4);
  CanController c(o);
  // Every 7th tick one actuator's command is NaN, every 11th tick all torques:
  // the bus sends damping instead; the robot never applies a non-finite torque.
  const Trace tr = holdPose(*c.bus, *c.vr, [](int k, ActuatorCommand& cmd) {
    if (k % 7 == 0) cmd.kp[k % cmd.kp.size()] = kNaN;
    if (k % 11 == 0) cmd.torque.setConstant(kNaN);
  });
  BOOST_TEST(tr.bus.nan_commands > 0u);
  BOOST_TEST(tr.summary.counters.non_finite_torques == 0u);
  BOOST_TEST(c.vr->robot().counters().non_finite_components == 0u);
  BOOST_TEST(std::isfinite(tr.summary.max_abs_torque));
  BOOST_TEST(tr.summary.max_abs_torque <= 160.0);
}

BOOST_AUTO_TEST_CASE(realtime_mode_steps_at_one_kilohertz) {
  for (rt::BusKind kind : {rt::BusKind::kCanMit, rt::BusKind::kEthercat}) {
    VirtualRobotOptions o = options(kind, 0.4);
    o.mode = VirtualRobotMode::kRealtime;
    std::unique_ptr<CanController> can;
    std::unique_ptr<EthercatController> ecat;
    Trace tr;
    if (kind == rt::BusKind::kCanMit) {
      can = std::make_unique<CanController>(o);
      tr = holdPose(*can->bus, *can->vr, {}, 20000, /*pace=*/true);
    } else {
      ecat = std::make_unique<EthercatController>(o);
      tr = holdPose(*ecat->bus, *ecat->vr, {}, 20000, /*pace=*/true);
    }
    BOOST_TEST_INFO("bus " << static_cast<int>(kind));
    BOOST_TEST(!tr.summary.fell, tr.summary.fall_reason);
    BOOST_TEST(tr.summary.steps == 400u);
    BOOST_TEST(tr.summary.wall_time > 0.39);  // paced by the clock, not by the controller
    BOOST_TEST(tr.summary.wall_time < 2.0);  // sanity only: a loaded CI machine overruns
    std::printf("virtual robot, %s realtime: %llu steps in %.3f s wall, %llu overruns\n",
                kind == rt::BusKind::kCanMit ? "CAN" : "EtherCAT", static_cast<unsigned long long>(tr.summary.steps),
                tr.summary.wall_time, static_cast<unsigned long long>(tr.summary.counters.overruns));
  }
}

BOOST_AUTO_TEST_CASE(a_push_topples_the_robot_and_ends_the_run) {
  VirtualRobotOptions o = options(rt::BusKind::kCanMit, 3.0);
  o.pushes = {Push{Vec3(600.0, 0.0, 0.0), 0.2, 0.3}};  // 180 N·s on the pelvis: no joint PD holds that
  CanController c(o);
  const Trace tr = holdPose(*c.bus, *c.vr);
  BOOST_TEST(tr.summary.fell);
  BOOST_TEST(!tr.summary.fall_reason.empty());
  BOOST_TEST(tr.summary.steps < 3000u);  // stop_on_fall: run() returned at the fall
  BOOST_TEST(tr.summary.sim_time > 0.2);
  BOOST_TEST(c.vr->robot().basePosition().x() > 0.05);  // pushed along +x
}

BOOST_AUTO_TEST_CASE(stop_ends_a_waiting_robot) {
  CanController c(options(rt::BusKind::kCanMit, 0.0));
  VirtualRobotSummary s;
  std::thread t([&] { s = c.vr->run(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  BOOST_TEST(c.vr->running());
  c.vr->stop();
  t.join();
  BOOST_TEST(s.stopped);
  BOOST_TEST(s.steps == 0u);  // no command: time stayed frozen
  BOOST_TEST(s.sim_time == 0.0);
}

namespace {
void expectInvalid(const VirtualRobotOptions& o, const std::string& needle) {
  try {
    VirtualRobot vr(o);
    BOOST_ERROR("no exception; expected one naming " << needle);
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find(needle) != std::string::npos, e.what());
  }
}
}  // namespace

BOOST_AUTO_TEST_CASE(bad_options_name_the_field) {
  VirtualRobotOptions o = options(rt::BusKind::kCanMit, 1.0);
  o.bus.can_udp.local_port = 0;
  expectInvalid(o, "bus.can_udp.local_port = 0: expected");
  o.bus.can_udp.local_port = 40000;
  o.bus.transport = rt::CanTransportKind::kSocketCan;
  expectInvalid(o, "bus.transport");
  o.bus.transport = rt::CanTransportKind::kUdp;
  o.faults.to_robot.loss = 1.5;
  expectInvalid(o, "FaultOptions.to_robot.loss = 1.5: expected a probability");
  o.faults.to_robot.loss = 0.0;
  o.faults.to_controller.delay_ticks = 0;
  expectInvalid(o, "FaultOptions.to_controller.delay_ticks = 0: expected");
  o.faults.to_controller.delay_ticks = 1;
  o.faults.device_faults = {{DeviceFaultKind::kMotorFault, 99, 0.0}};
  expectInvalid(o, "FaultOptions.device_faults[0].index = 99: expected");
  o.faults.device_faults.clear();
  o.bus.can.motors.pop_back();
  expectInvalid(o, "bus.can.motors.size()");
  o = options(rt::BusKind::kCanMit, 1.0);
  o.bus.can_udp.local_port = 40000;
  o.actuator_names.assign(o.bus.can.motors.size(), "no_such_joint");
  expectInvalid(o, "VirtualRobotOptions.actuator_names[0] = 'no_such_joint': expected");
  o.actuator_names.clear();
  o.duration = -1.0;
  expectInvalid(o, "VirtualRobotOptions.duration");

  rt::RtConfig cfg;
  cfg.robot.mjcf_path = "/nonexistent/pa45.xml";
  try {
    VirtualRobotOptions::fromConfig(cfg);
    BOOST_ERROR("fromConfig accepted a missing MJCF");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("robot.mjcf = '/nonexistent/pa45.xml': expected") != std::string::npos, e.what());
  }
  cfg.robot.mjcf_path = POISE_PA45_CLOSED_MJCF;
  cfg.bus.kind = rt::BusKind::kEthercat;
  cfg.robot.actuator_names = {"a", "b"};
  const VirtualRobotOptions from = VirtualRobotOptions::fromConfig(cfg, VirtualRobotMode::kLockstep);
  BOOST_TEST(from.robot.xml == closedXml());
  BOOST_TEST((from.bus.kind == rt::BusKind::kEthercat));
  BOOST_TEST(from.actuator_names.size() == 2u);
  BOOST_TEST((from.mode == VirtualRobotMode::kLockstep));
  BOOST_TEST(from.bind_address == "127.0.0.1");
}
