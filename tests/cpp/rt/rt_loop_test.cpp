// RtLoop — poise_rt's tick — on pa45 in MuJoCo behind an in-process bus
// (SimBus: the ActuatorBus contract without sockets, with injectable faults):
// the lifecycle up to balancing and the clean shutdown, the watchdog (bus
// silence → damping within 2 ticks of the 5 ms timeout; a dead device after
// its own timeout), sensor / motor faults → damping at once, 10 % single-frame
// loss ridden through, no NaN or over-limit command ever, no allocation per tick.
#define BOOST_TEST_MODULE rt_loop
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <thread>

#include "support/read_file.hpp"
#include "support/allocation_counter.hpp"
#include "poise/rt/mpc_thread.hpp"
#include "poise/rt/rt_loop.hpp"
#include "poise/sim/mujoco_robot.hpp"

using namespace poise;
using namespace poise::rt;

using poise::test::readFile;

namespace {

/// The ActuatorBus contract over a MujocoRobot, one physics step per write().
class SimBus final : public bus::ActuatorBus {
 public:
  SimBus(sim::MujocoRobot& robot, std::vector<bus::ActuatorChannel> channels)
      : robot_(robot), channels_(std::move(channels)), rng_(7) {
    const int n = robot.numActuators();
    fresh_.resize(n);
    last_.resize(n);
    applied_.resize(n);
  }
  void open() override { open_ = true; }
  bool isOpen() const noexcept override { return open_; }
  void close() noexcept override { open_ = false; }
  int numActuators() const noexcept override { return static_cast<int>(channels_.size()); }
  const char* name() const noexcept override { return "sim"; }

  bus::BusReadStatus read(SensorFrame& frame) noexcept override {
    ++counters_.reads;
    frame.sequence = ++sequence_;
    if (silent_) {
      ++counters_.read_no_data;
      last_missing_ = 0xFFFFFFFFu;
      return bus::BusReadStatus::kNoData;
    }
    robot_.readSensors(fresh_);
    std::uint32_t missing = 0;
    const int n = numActuators();
    for (int i = 0; i < n; ++i) {
      const bool lost = (dead_actuator_ == i) || (loss_rate_ > 0.0 && uniform_(rng_) < loss_rate_);
      if (lost) {
        missing |= 1u << i;
        ++counters_.actuator_missing;
        continue;
      }
      last_.encoder_position[i] = fresh_.encoder_position[i];
      last_.encoder_velocity[i] = fresh_.encoder_velocity[i];
    }
    if (loss_rate_ > 0.0 && uniform_(rng_) < loss_rate_) {
      missing |= bus::fault_bits::kImu;
    } else {
      last_.imu = fresh_.imu;
    }
    for (int s = 0; s < 2; ++s) {
      if (loss_rate_ > 0.0 && uniform_(rng_) < loss_rate_) {
        missing |= s == 0 ? bus::fault_bits::kLeftFoot : bus::fault_bits::kRightFoot;
      } else {
        last_.foot[static_cast<std::size_t>(s)] = fresh_.foot[static_cast<std::size_t>(s)];
      }
    }
    if (nan_imu_) last_.imu.gyro.x() = std::numeric_limits<double>::quiet_NaN();
    if (bad_encoder_ >= 0) last_.encoder_position[bad_encoder_] = 10.0;  // beyond any joint or crank range
    frame.time = fresh_.time;
    frame.imu = last_.imu;
    frame.foot = last_.foot;
    frame.encoder_position = last_.encoder_position;
    frame.encoder_velocity = last_.encoder_velocity;
    frame.fault_bits = fault_bits_;
    last_missing_ = missing;
    if (missing) return bus::BusReadStatus::kPartial;
    ++counters_.read_ok;
    return bus::BusReadStatus::kOk;
  }

  bus::BusWriteStatus write(const ActuatorCommand& cmd) noexcept override {
    ++counters_.writes;
    const bool sized = bus::commandSized(cmd, numActuators());
    bool fixed = false;
    for (int i = 0; i < numActuators(); ++i) {
      bus::Setpoint sp;
      fixed |= safeSetpoint(channels_[static_cast<std::size_t>(i)], cmd, sized, i, sp) != bus::SetpointFix::kNone;
      applied_.torque[i] = sp.torque;
      applied_.position[i] = sp.position;
      applied_.velocity[i] = sp.velocity;
      applied_.kp[i] = sp.kp;
      applied_.kd[i] = sp.kd;
      // what reaches the motor: never NaN, never beyond its limit
      if (!std::isfinite(sp.torque) || !std::isfinite(sp.position) || !std::isfinite(sp.kp) || !std::isfinite(sp.kd))
        ++bad_commands;
      if (std::abs(sp.torque) > channels_[static_cast<std::size_t>(i)].torque_limit + 1e-12) ++bad_commands;
      if (!std::isfinite(cmd.torque[i])) ++nan_from_loop;
    }
    robot_.applyCommand(applied_);
    robot_.step();
    if (write_delay_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(write_delay_ms_));  // a slow transport
    return fixed ? bus::BusWriteStatus::kSanitized : bus::BusWriteStatus::kOk;
  }

  bool silent_{false};
  bool nan_imu_{false};
  int write_delay_ms_{0};
  int dead_actuator_{-1};
  int bad_encoder_{-1};
  double loss_rate_{0.0};
  std::uint32_t fault_bits_{0};
  long bad_commands{0};
  long nan_from_loop{0};

 private:
  sim::MujocoRobot& robot_;
  std::vector<bus::ActuatorChannel> channels_;
  SensorFrame fresh_, last_;
  ActuatorCommand applied_;
  std::uint64_t sequence_{0};
  bool open_{false};
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

/// pa45 + its generated lockstep CAN configuration, with a quick stand-up.
struct Rig {
  RtConfig config;
  std::unique_ptr<RobotModel> model;
  std::unique_ptr<sim::MujocoRobot> robot;
  std::unique_ptr<SimBus> bus;
  std::unique_ptr<RtLoop> loop;
  std::uint64_t k{0};

  explicit Rig(LogRing* ring = nullptr) {
    config = loadRtConfig(POISE_RT_CAN_YAML);
    config.loop.calibrate = 0.02;
    config.loop.stand_up = 0.2;
    config.loop.stand_hold = 0.2;
    config.loop.damping_time = 0.1;
    model = std::make_unique<RobotModel>(RobotModel::fromUrdf(readFile(config.robot.urdf_path), config.robot.modelOptions()));
    sim::MujocoRobotOptions o;
    o.xml = readFile(config.robot.mjcf_path);
    robot = std::make_unique<sim::MujocoRobot>(o);
    BOOST_REQUIRE((robot->actuatorNames() == config.robot.actuator_names));
    std::vector<bus::ActuatorChannel> channels;
    for (const auto& m : config.bus.can.motors) channels.push_back(m.channel);
    bus = std::make_unique<SimBus>(*robot, channels);
    bus->open();
    loop = std::make_unique<RtLoop>(config, *model, *bus, ring);
  }
  void run(int ticks) {
    for (int i = 0; i < ticks && !loop->finished(); ++i) loop->tick(k++, 0);
  }
  /// Ticks until `s` (at most max_ticks); returns whether it was reached.
  bool runUntil(RtState s, int max_ticks = 3000) {
    for (int i = 0; i < max_ticks; ++i) {
      if (loop->state() == s) return true;
      loop->tick(k++, 0);
    }
    return loop->state() == s;
  }
  bool standing() const { return robot->basePosition().z() > 0.6 && robot->baseRotation()(2, 2) > std::cos(0.3); }
};

}  // namespace

BOOST_AUTO_TEST_CASE(lifecycle_reaches_balancing_stands_and_shuts_down_cleanly) {
  Rig rig;
  BOOST_TEST((rig.loop->state() == RtState::kEnabling));
  BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 1000));
  const auto& c = rig.loop->counters();
  // states entered in order, each once
  for (int s = 1; s <= static_cast<int>(RtState::kBalancing); ++s)
    BOOST_TEST(c.state_entry_tick[static_cast<std::size_t>(s)] > c.state_entry_tick[static_cast<std::size_t>(s - 1)]);
  rig.run(2000);
  BOOST_TEST((rig.loop->state() == RtState::kBalancing));
  BOOST_TEST(rig.loop->faults() == 0u);
  BOOST_TEST(rig.standing());
  BOOST_TEST(rig.loop->counters().controller_fallbacks == 0u);
  rig.loop->requestStop();
  rig.run(1);
  BOOST_TEST((rig.loop->state() == RtState::kDamping));
  BOOST_TEST(rig.loop->command().kp.maxCoeff() == 0.0);
  BOOST_TEST(rig.loop->command().torque.cwiseAbs().maxCoeff() == 0.0);
  rig.run(200);
  BOOST_TEST(rig.loop->finished());
  BOOST_TEST(rig.loop->faults() == 0u);  // a requested stop is not a fault
  BOOST_TEST(rig.bus->bad_commands == 0);
  BOOST_TEST(rig.bus->nan_from_loop == 0);
}

// The compute time is the tick's own work: a slow bus write shows in the write's histogram and its log
// column, never in the compute time (read_wait_us and write_us carry the bus I/O).
BOOST_AUTO_TEST_CASE(the_compute_time_leaves_out_the_bus_io) {
  LogRing ring(RtLoop::logColumns(loadRtConfig(POISE_RT_CAN_YAML)), 1024);
  Rig rig(&ring);
  BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 1000));
  rig.bus->write_delay_ms_ = 30;
  rig.run(5);
  const RtLoop& l = *rig.loop;
  BOOST_TEST(l.writeTime().maxNs() >= 30'000'000);
  BOOST_TEST(l.computeTime().maxNs() < 30'000'000);
  BOOST_TEST(l.computeTime().count() == l.counters().ticks);
  BOOST_TEST(l.readTime().count() == l.counters().ticks);
  BOOST_TEST(l.writeTime().count() == l.counters().ticks);
  const auto names = RtLoop::logColumns(rig.config);
  const auto col = [&](const char* n) { return 1 + (std::find(names.begin(), names.end(), n) - names.begin()); };
  std::vector<double> rec(static_cast<std::size_t>(ring.numColumns()));
  int delayed = 0;
  while (ring.drain(rec.data(), 1) == 1) {
    if (rec[static_cast<std::size_t>(col("write_us"))] < 30'000.0) continue;
    ++delayed;
    BOOST_TEST(rec[static_cast<std::size_t>(col("compute_us"))] < 30'000.0);
    BOOST_TEST(rec[static_cast<std::size_t>(col("compute_us"))] >= rec[static_cast<std::size_t>(col("controller_us"))]);
  }
  BOOST_TEST(delayed == 5);
}

BOOST_AUTO_TEST_CASE(duration_ends_the_run_through_damping) {
  Rig rig;
  rig.config.loop.duration = 1.0;
  rig.loop = std::make_unique<RtLoop>(rig.config, *rig.model, *rig.bus);
  rig.run(5000);
  BOOST_TEST(rig.loop->finished());
  const auto& c = rig.loop->counters();
  BOOST_TEST(c.state_entry_tick[static_cast<std::size_t>(RtState::kDamping)] == 1001u);  // tick 1000 = 1.0 s
  BOOST_TEST(c.state_entry_tick[static_cast<std::size_t>(RtState::kDisabled)] == 1101u);  // + damping_time 0.1 s
}

BOOST_AUTO_TEST_CASE(bus_silence_goes_to_damping_within_two_ticks_of_the_timeout) {
  Rig rig;
  BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 1000));
  rig.run(300);
  const std::uint64_t last_heard = rig.k - 1;
  rig.bus->silent_ = true;
  const int timeout_ticks = static_cast<int>(std::lround(rig.config.safety.watchdog_timeout / rig.config.loop.period));
  rig.run(timeout_ticks - 1);  // 4 ms of silence: not yet
  BOOST_TEST((rig.loop->state() == RtState::kBalancing));
  rig.run(2);
  BOOST_TEST((rig.loop->state() == RtState::kDamping));
  BOOST_TEST((rig.loop->faults() & rt_fault::kWatchdog) != 0u);
  const std::uint64_t trip = rig.loop->counters().fault_tick[0] - 1;
  BOOST_TEST(trip - last_heard >= static_cast<std::uint64_t>(timeout_ticks));
  BOOST_TEST(trip - last_heard <= static_cast<std::uint64_t>(timeout_ticks) + 2u);
  // damping: no stiffness, no feed-forward, damping gain
  BOOST_TEST(rig.loop->command().kp.maxCoeff() == 0.0);
  BOOST_TEST(rig.loop->command().torque.cwiseAbs().maxCoeff() == 0.0);
  BOOST_TEST(rig.loop->command().kd.minCoeff() == rig.config.controller.damping_kd);
  // latched: the bus coming back does not re-arm the controller
  rig.bus->silent_ = false;
  rig.run(50);
  BOOST_TEST((rig.loop->state() == RtState::kDamping));
  BOOST_TEST(rig.bus->bad_commands == 0);
}

BOOST_AUTO_TEST_CASE(a_dead_motor_trips_the_device_timeout) {
  Rig rig;
  BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 1000));
  rig.bus->dead_actuator_ = 4;
  const int device_ticks = static_cast<int>(std::lround(rig.config.safety.device_timeout / rig.config.loop.period));
  rig.run(device_ticks - 1);
  BOOST_TEST((rig.loop->state() == RtState::kBalancing));
  rig.run(2);
  BOOST_TEST((rig.loop->state() == RtState::kDamping));
  BOOST_TEST((rig.loop->faults() & rt_fault::kWatchdog) != 0u);
}

BOOST_AUTO_TEST_CASE(nan_sensor_and_motor_fault_go_to_damping_at_once) {
  {
    Rig rig;
    BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 1000));
    rig.run(100);
    rig.bus->nan_imu_ = true;
    rig.run(1);
    BOOST_TEST((rig.loop->state() == RtState::kDamping));
    BOOST_TEST((rig.loop->faults() & rt_fault::kSensorFault) != 0u);
    const ActuatorCommand& cmd = rig.loop->command();
    BOOST_TEST((cmd.torque.allFinite() && cmd.position.allFinite() && cmd.kp.allFinite() && cmd.kd.allFinite()));
    rig.run(100);
    BOOST_TEST(rig.bus->nan_from_loop == 0);
    BOOST_TEST(rig.bus->bad_commands == 0);
  }
  {
    Rig rig;
    BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 1000));
    rig.bus->fault_bits_ = bus::fault_bits::actuator(7);
    rig.run(1);
    BOOST_TEST((rig.loop->state() == RtState::kDamping));
    BOOST_TEST((rig.loop->faults() & rt_fault::kMotorFault) != 0u);
  }
  {  // an encoder beyond its range before the stand-up: never ramps
    Rig rig;
    BOOST_REQUIRE(rig.runUntil(RtState::kCalibrating, 100));
    rig.bus->bad_encoder_ = 3;
    rig.run(2);
    BOOST_TEST((rig.loop->state() == RtState::kDamping));
    BOOST_TEST((rig.loop->faults() & rt_fault::kEncoderRange) != 0u);
    BOOST_TEST(rig.loop->counters().state_entry_tick[static_cast<std::size_t>(RtState::kStandingUp)] == 0u);
  }
}

BOOST_AUTO_TEST_CASE(ten_percent_single_frame_loss_is_ridden_through) {
  Rig rig;
  BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 1000));
  rig.bus->loss_rate_ = 0.10;
  rig.run(3000);
  BOOST_TEST((rig.loop->state() == RtState::kBalancing));
  BOOST_TEST(rig.loop->faults() == 0u);
  BOOST_TEST(rig.standing());
  BOOST_TEST(rig.bus->counters().actuator_missing > 3000u);  // ≈ 0.1 × 21 × 3000
  BOOST_TEST(rig.loop->counters().frames_partial > 2500u);
  BOOST_TEST(rig.bus->bad_commands == 0);
}

BOOST_AUTO_TEST_CASE(no_allocation_per_tick_and_every_tick_logged) {
  RtConfig cfg = loadRtConfig(POISE_RT_CAN_YAML);
  LogRing ring(RtLoop::logColumns(cfg), 1024);
  Rig rig(&ring);
  BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 1000));
  std::vector<double> sink(static_cast<std::size_t>(ring.capacity() * ring.numColumns()));
  ring.drain(sink.data(), ring.capacity());
  rig.run(50);  // warm up the balancing path
  const long before = poise::test::heapAllocations();
  rig.run(500);
  rig.bus->silent_ = true;  // through the watchdog trip and damping, too
  rig.run(20);
  const long after = poise::test::heapAllocations();
  BOOST_TEST(after - before == 0);
  BOOST_TEST((rig.loop->state() == RtState::kDamping));
  // the ring holds 1024 records: the 570 ticks since the drain fit but the
  // earlier ones (before the drain) were drained; nothing dropped
  BOOST_TEST(ring.dropped() == 0u);
  BOOST_TEST(ring.offered() == rig.k);
  const int n = ring.drain(sink.data(), ring.capacity());
  BOOST_TEST(n == 570);
  // columns: seq, t, state ...; the last record is in damping at the last tick's time
  const auto& cols = ring.columns();
  const std::size_t w = cols.size();
  BOOST_TEST(cols[1] == "t");
  BOOST_TEST(sink[(static_cast<std::size_t>(n) - 1) * w + 1] == static_cast<double>(rig.k - 1) * cfg.loop.period);
  BOOST_TEST(sink[(static_cast<std::size_t>(n) - 1) * w + 2] == static_cast<double>(RtState::kDamping));
}

BOOST_AUTO_TEST_CASE(a_robot_that_never_answers_is_an_enable_timeout_not_a_watchdog_trip) {
  Rig rig;
  rig.bus->silent_ = true;
  const int enable_ticks = static_cast<int>(std::lround(rig.config.loop.enable_timeout / rig.config.loop.period));
  rig.run(enable_ticks - 1);
  BOOST_TEST((rig.loop->state() == RtState::kEnabling));
  rig.run(2);
  BOOST_TEST((rig.loop->state() == RtState::kDamping));
  BOOST_TEST(rig.loop->faults() == rt_fault::kEnableTimeout);  // the watchdog was never armed
  rig.loop->requestStop();
  rig.run(200);
  BOOST_TEST(rig.loop->finished());
  BOOST_TEST(rig.loop->faults() == rt_fault::kEnableTimeout);
}

// Walking: the MPC thread beside the tick (in-process, its script), balancing → walking → balancing on
// the scripted commands, no plan ever older than max_plan_age, and no allocation per tick while walking
// (counted on the tick's thread: the MPC thread is not real-time; its count is reported).
BOOST_AUTO_TEST_CASE(walks_on_the_mpc_thread_and_stops_into_balancing) {
  Rig rig;
  BOOST_REQUIRE(rig.config.walking.enabled);
  rig.config.commands.port = 0;
  // in-process ticks run faster than real time: 50 ms of the loop's clock can be 10 ms of a loaded machine's
  rig.config.walking.max_plan_age = 0.3;
  rig.config.commands.schedule = {ScheduledCommand{1.0, true, 0.3, 0.0, 0.0},
                                  ScheduledCommand{3.5, false}};
  rig.loop = std::make_unique<RtLoop>(rig.config, *rig.model, *rig.bus);
  MpcThread mpc(rig.config, *rig.loop);
  mpc.start();
  BOOST_REQUIRE(rig.runUntil(RtState::kWalking, 3000));
  BOOST_TEST(std::abs(rig.loop->time() - 1.0) < 0.025);  // the script's start, on the MPC's 10 ms grid (+ its wake-up)
  rig.run(1000);                                          // into steady walking
  const long before = poise::test::threadHeapAllocations(), before_all = poise::test::heapAllocations();
  rig.run(1000);
  const long allocations = poise::test::threadHeapAllocations() - before;
  BOOST_TEST_MESSAGE("allocations in 1000 walking ticks: tick thread " << allocations << ", process "
                     << poise::test::heapAllocations() - before_all);
  BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 4000));
  rig.run(500);
  mpc.stop();
  const auto& c = rig.loop->counters();
  BOOST_TEST(allocations == 0);
  BOOST_TEST(rig.loop->faults() == 0u);
  BOOST_TEST(c.walks == 1u);
  BOOST_TEST(c.walks_ended == 1u);
  BOOST_TEST(c.plan_timeouts == 0u);
  BOOST_TEST(c.max_plan_age < rig.config.walking.max_plan_age);
  BOOST_TEST(rig.loop->walking()->telemetry().step_index >= 4);
  BOOST_TEST(mpc.scheduler().counters().not_converged == 0u);
  BOOST_TEST(mpc.counters().script_commands == 2u);
  BOOST_REQUIRE(mpc.events().size() == 2u);
  BOOST_TEST((mpc.events()[0].kind == WalkEvent::Kind::kStart));
  BOOST_TEST((mpc.events()[1].kind == WalkEvent::Kind::kStopCommanded));
  BOOST_TEST(rig.standing());
  BOOST_TEST(rig.bus->bad_commands == 0);
}

// A walk whose plans never come (no MPC thread): the tick starts it, keeps the references it has,
// and past max_plan_age asks the gait for its stop — back in balancing, standing.
BOOST_AUTO_TEST_CASE(a_missing_plan_stops_the_walk_safely) {
  Rig rig;
  BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 1000));
  // a start before min_balancing is refused
  GaitCommand start;
  start.kind = GaitCommand::Kind::kStart;
  start.v_start_heading = Vec2(0.2, 0.0);
  rig.loop->gaitCommands().publish(start);
  rig.run(1);
  BOOST_TEST(rig.loop->counters().starts_refused == 1u);
  BOOST_TEST((rig.loop->state() == RtState::kBalancing));
  rig.run(static_cast<int>(rig.config.walking.min_balancing / rig.config.loop.period));
  rig.loop->gaitCommands().publish(start);
  BOOST_REQUIRE(rig.runUntil(RtState::kWalking, 5));
  BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 5000));
  rig.run(1000);
  const auto& c = rig.loop->counters();
  BOOST_TEST(c.plan_timeouts == 1u);
  BOOST_TEST(c.plans_fetched == 0u);
  BOOST_TEST(rig.loop->faults() == 0u);
  BOOST_TEST((rig.loop->state() == RtState::kBalancing));
  BOOST_TEST(rig.standing());
}

// A shutdown while walking: the MPC thread's stop sequence first (the gait back to standing, the loop into
// balancing), then damping the tick after — never a walk cut off in single support. The walk commands that
// keep coming after it (an operator's, a planner's) are not obeyed.
BOOST_AUTO_TEST_CASE(a_shutdown_while_walking_stops_the_walk_into_balancing_then_damps) {
  Rig rig;
  rig.config.commands.port = 0;
  rig.config.walking.max_plan_age = 0.3;  // in-process ticks run faster than real time (see above)
  rig.config.commands.schedule = {ScheduledCommand{1.0, true, 0.3, 0.0, 0.0}};
  for (double t = 2.6; t < 5.0; t += 0.2) rig.config.commands.schedule.push_back(ScheduledCommand{t, true, 0.3, 0.0, 0.0});
  rig.loop = std::make_unique<RtLoop>(rig.config, *rig.model, *rig.bus);
  MpcThread mpc(rig.config, *rig.loop);
  mpc.start();
  BOOST_REQUIRE(rig.runUntil(RtState::kWalking, 3000));
  rig.run(static_cast<int>(std::lround(2.5 / rig.config.loop.period)) - static_cast<int>(rig.k));
  BOOST_REQUIRE((rig.loop->state() == RtState::kWalking));
  const double stop_t = rig.loop->time();
  rig.loop->requestStop();
  BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 6000));
  const double end_t = rig.loop->time();
  BOOST_TEST((rig.loop->walking()->gait().phase == GaitPhase::kStanding));
  BOOST_TEST(rig.standing());
  rig.run(1);
  BOOST_TEST((rig.loop->state() == RtState::kDamping));
  BOOST_REQUIRE(rig.runUntil(RtState::kDisabled, 1000));
  mpc.stop();
  const auto& c = rig.loop->counters();
  BOOST_TEST(rig.loop->faults() == 0u);
  BOOST_TEST(c.walks_ended == 1u);
  BOOST_TEST(c.shutdown_walk_stops == 1u);
  BOOST_TEST(c.shutdown_walk_timeouts == 0u);
  BOOST_TEST(end_t - stop_t > 0.2);  // a stop sequence, not a cut
  BOOST_TEST(end_t - stop_t < rig.config.loop.walk_stop_timeout);
  BOOST_REQUIRE(mpc.events().size() == 2u);
  BOOST_TEST((mpc.events()[0].kind == WalkEvent::Kind::kStart));
  BOOST_TEST((mpc.events()[1].kind == WalkEvent::Kind::kStopShutdown));
  // on the MPC's 10 ms grid, + the thread's wake-up on a loaded machine (the in-process tick races ahead)
  BOOST_TEST(std::abs(mpc.events()[1].t - stop_t) < 0.05);
  BOOST_TEST(rig.bus->bad_commands == 0);
}

// The stop of a shutdown is bounded: a walk still going at loop.walk_stop_timeout (here nobody stops the
// gait: no MPC thread) is damped then, and a start asked meanwhile is refused; walk_stop_timeout 0 damps at once.
BOOST_AUTO_TEST_CASE(a_walk_still_going_at_the_walk_stop_timeout_is_damped_and_no_start_is_obeyed_meanwhile) {
  for (const double timeout : {0.05, 0.0}) {
    Rig rig;
    rig.config.loop.walk_stop_timeout = timeout;
    rig.config.walking.max_plan_age = 1.0;  // no stop for the missing plans within this test
    rig.loop = std::make_unique<RtLoop>(rig.config, *rig.model, *rig.bus);
    BOOST_REQUIRE(rig.runUntil(RtState::kBalancing, 1000));
    rig.run(static_cast<int>(rig.config.walking.min_balancing / rig.config.loop.period) + 1);
    GaitCommand start;
    start.kind = GaitCommand::Kind::kStart;
    start.v_start_heading = Vec2(0.2, 0.0);
    rig.loop->gaitCommands().publish(start);
    BOOST_REQUIRE(rig.runUntil(RtState::kWalking, 5));
    rig.run(20);  // in the start's weight shift
    rig.loop->requestStop();
    rig.loop->gaitCommands().publish(start);  // refused while shutting down
    rig.run(static_cast<int>(std::lround(timeout / rig.config.loop.period)));
    BOOST_TEST((rig.loop->state() == RtState::kWalking));  // the request's tick and `timeout` after it
    rig.run(1);
    BOOST_TEST((rig.loop->state() == RtState::kDamping));
    const auto& c = rig.loop->counters();
    BOOST_TEST(c.shutdown_walk_timeouts == (timeout > 0.0 ? 1u : 0u));
    BOOST_TEST(c.shutdown_walk_stops == 0u);
    BOOST_TEST(c.starts_refused == (timeout > 0.0 ? 1u : 0u));  // damping at once never reads it
    BOOST_TEST(c.gait_starts == 1u);
    BOOST_TEST(rig.loop->faults() == 0u);
  }
}
