#include "poise/sim/virtual_robot.hpp"

#include "poise/common/config_error.hpp"

#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "poise/drivers/bus/actuator_bus.hpp"
#include "poise/emulation/can_robot_emulator.hpp"
#include "poise/emulation/ethercat_robot_emulator.hpp"
#include "poise/drivers/can/can_udp_transport.hpp"
#include "poise/emulation/ethercat_fault_hook.hpp"
#include "poise/emulation/faulty_can_transport.hpp"
#include "poise/drivers/udp/udp_socket.hpp"

namespace poise {
namespace sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int busActuatorCount(const rt::BusSection& b) {
  return static_cast<int>(b.kind == rt::BusKind::kCanMit ? b.can.motors.size() : b.ethercat.drives.size());
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

/// Where a virtual robot sends: the controller's bind address, unless it binds all interfaces.
std::string controllerAddress(const std::string& a) { return a == "0.0.0.0" ? "127.0.0.1" : a; }

}  // namespace

const char* to_string(VirtualRobotMode m) noexcept {
  return m == VirtualRobotMode::kLockstep ? "lockstep" : "realtime";
}

const char* to_string(DeviceFaultKind k) noexcept {
  switch (k) {
    case DeviceFaultKind::kMotorFault: return "motor_fault";
    case DeviceFaultKind::kSensorStop: return "sensor_stop";
    case DeviceFaultKind::kSensorInvalid: return "sensor_invalid";
  }
  return "?";
}

// ---- options -------------------------------------------------------------------

void FaultOptions::validate(int num_actuators) const {
  to_robot.validate("FaultOptions.to_robot");
  to_controller.validate("FaultOptions.to_controller");
  for (std::size_t k = 0; k < device_faults.size(); ++k) {
    const DeviceFault& f = device_faults[k];
    const std::string name = "FaultOptions.device_faults[" + std::to_string(k) + "]";
    requireConfig(f.start >= 0.0, name, "start", f.start, "a time ≥ 0 s");
    if (!(f.duration > 0.0)) throwConfigError(name, "duration", f.duration, "> 0 s (inf: until the end)");
    if (f.kind == DeviceFaultKind::kMotorFault) {
      requireConfig(f.index >= 0 && f.index < num_actuators, name, "index", f.index,
                    "an actuator in [0, " + std::to_string(num_actuators - 1) + "]");
      requireConfig(f.code != 0, name, "code", f.code, "a non-zero error code");
    } else if (f.kind == DeviceFaultKind::kSensorInvalid) {
      requireConfig(f.index >= 0 && f.index <= 2, name, "index", f.index, "a sensor: 0 IMU, 1 left F/T, 2 right F/T");
    }
  }
}

void VirtualRobotOptions::validate() const {
  const std::string owner = "VirtualRobotOptions";
  if (robot.xml.empty()) throwConfigError(owner, "robot.xml", "''", "the MJCF text");
  if (bus.kind == rt::BusKind::kCanMit) {
    if (bus.transport != rt::CanTransportKind::kUdp)
      throwConfigError("bus", "transport", "socketcan", "udp (the virtual robot speaks CAN over UDP)");
    if (bus.can_udp.local_port == 0)
      throwConfigError("bus", "can_udp.local_port", "0", "the controller's fixed port (the virtual robot sends there)");
  } else if (bus.kind != rt::BusKind::kEthercat) {
    throwConfigError("bus", "kind", configValueText(static_cast<int>(bus.kind)), "can_mit or ethercat");
  }
  const int n = busActuatorCount(bus);
  requireConfig(actuator_names.empty() || static_cast<int>(actuator_names.size()) == n, owner, "actuator_names.size()",
                actuator_names.size(), std::to_string(n) + " (one per bus actuator) or none");
  requireConfig(duration >= 0.0, owner, "duration", duration, "≥ 0 s (0: until stop())");
  requireConfig(set_timeout_us >= 1 && set_timeout_us <= 100000, owner, "set_timeout_us", set_timeout_us, "1..100000 µs");
  requireConfig(poll_timeout_us >= 1 && poll_timeout_us <= 1000000, owner, "poll_timeout_us", poll_timeout_us,
                "1..1000000 µs");
  for (std::size_t k = 0; k < pushes.size(); ++k) {
    const Push& p = pushes[k];
    const std::string name = owner + ".pushes[" + std::to_string(k) + "]";
    requireConfig(p.force_world.allFinite(), name, "force_world", p.force_world.norm(), "a finite force [N]");
    requireConfig(std::isfinite(p.start), name, "start", p.start, "a finite time [s]");
    requireConfig(p.duration >= 0.0, name, "duration", p.duration, "≥ 0 s");
  }
  requireConfig(trajectory_period >= 0.001 && trajectory_period <= 10.0, owner, "trajectory_period", trajectory_period,
                "0.001..10 s");
  requireConfig(trajectory_capacity <= 10000000, owner, "trajectory_capacity", trajectory_capacity,
                "0..10000000 samples");
  faults.validate(n);
}

VirtualRobotOptions VirtualRobotOptions::fromConfig(const rt::RtConfig& config, VirtualRobotMode mode) {
  const std::string& path = config.robot.mjcf_path;
  if (path.empty())
    throwConfigError("robot", "mjcf", "''", "the MJCF file of the simulated robot (the virtual robot needs it)");
  std::ifstream f(path);
  if (!f) throwConfigError("robot", "mjcf", quoted(path), "a readable MJCF file");
  std::stringstream ss;
  ss << f.rdbuf();
  VirtualRobotOptions o;
  o.robot.xml = ss.str();
  o.bus = config.bus;
  o.actuator_names = config.robot.actuator_names;
  o.mode = mode;
  return o;
}

// ---- the bus end -----------------------------------------------------------------

/// One device-side bus end. Per-tick methods are RT-safe.
class VirtualRobot::Device {
 public:
  enum class Wait : std::uint8_t { kNothing = 0, kStep };
  virtual ~Device() = default;
  virtual std::uint16_t port() const = 0;
  /// Lockstep: take what arrives (up to timeout_us); kStep when a step is due.
  virtual Wait waitLockstep(std::uint32_t timeout_us) noexcept = 0;
  /// Lockstep: the deferred replies with the state just published.
  virtual void replyLockstep() noexcept = 0;
  /// Realtime: answer what arrives within timeout_us at once.
  virtual void pollRealtime(std::uint32_t timeout_us) noexcept = 0;
  /// The devices act on commands now (the robot's clock may start).
  virtual bool started() const noexcept = 0;
  virtual double appliedTorque(int i, double position, double velocity) const noexcept = 0;
  virtual void setActuatorState(int i, double position, double velocity, double torque) noexcept = 0;
  virtual void setImu(const ImuSample& s) noexcept = 0;
  virtual void setFootWrench(int side, const FootWrenchSample& w) noexcept = 0;
  /// Motor i faulted (code) or healthy (0), re-asserted every step while active.
  virtual void setMotorFault(int i, std::uint16_t code) noexcept = 0;
  virtual void setSensorsEnabled(bool on) noexcept = 0;
  /// One physics step passed (fault clock: delayed units).
  virtual void tick() noexcept = 0;
  /// Link faults on (from the first physics step; bring-up is fault-free).
  virtual void setLinkFaultsActive(bool on) noexcept = 0;
  virtual void fillCounters(VirtualRobotCounters& c) const noexcept = 0;
};

namespace {

using Wait = VirtualRobot::Device::Wait;

can::CanUdpConfig deviceCanUdp(const VirtualRobotOptions& o) {
  can::CanUdpConfig c;
  c.local_address = o.bind_address;
  c.local_port = o.bus.can_udp.remote_port;
  c.remote_address = controllerAddress(o.bus.can_udp.local_address);
  c.remote_port = o.bus.can_udp.local_port;
  c.receive_buffer_bytes = o.bus.can_udp.receive_buffer_bytes;
  c.send_buffer_bytes = o.bus.can_udp.send_buffer_bytes;
  return c;
}

class CanDevice final : public VirtualRobot::Device {
 public:
  explicit CanDevice(const VirtualRobotOptions& o)
      : udp_(deviceCanUdp(o)),
        link_(udp_, o.faults.to_robot, o.faults.to_controller, o.faults.seed),
        emu_(link_, o.bus.can),
        set_timeout_ns_(static_cast<std::int64_t>(o.set_timeout_us) * 1000) {
    udp_.open();
    if (o.faults.to_controller.corrupt > 0.0)
      link_.openCorruptionSocket(o.bind_address, udp_.config().remote_address, udp_.config().remote_port);
  }
  std::uint16_t port() const override { return udp_.localPort(); }

  Wait waitLockstep(std::uint32_t timeout_us) noexcept override {
    std::uint32_t wait = timeout_us;
    if (set_start_ns_ >= 0) {
      const std::int64_t left = set_start_ns_ + set_timeout_ns_ - udp::monotonicNs();
      wait = left > 0 ? std::min<std::uint32_t>(timeout_us, static_cast<std::uint32_t>(left / 1000)) : 0;
    }
    switch (emu_.receiveCommands(wait)) {
      case bus::CommandSet::kComplete: ++complete_; return endSet();
      case bus::CommandSet::kRepeated: ++repeated_; return endSet();
      case bus::CommandSet::kIncomplete:
      case bus::CommandSet::kNone: break;
    }
    if (emu_.commandedMask() == 0) return Wait::kNothing;
    const std::int64_t now = udp::monotonicNs();
    if (set_start_ns_ < 0) set_start_ns_ = now;
    if (now - set_start_ns_ < set_timeout_ns_) return Wait::kNothing;
    ++timed_out_;
    return endSet();
  }
  void replyLockstep() noexcept override { emu_.publishReplies(); }
  void pollRealtime(std::uint32_t timeout_us) noexcept override { emu_.poll(timeout_us); }
  bool started() const noexcept override { return emu_.counters().commands > 0; }
  double appliedTorque(int i, double p, double v) const noexcept override { return emu_.appliedTorque(i, p, v); }
  void setActuatorState(int i, double p, double v, double t) noexcept override { emu_.setActuatorState(i, p, v, t); }
  void setImu(const ImuSample& s) noexcept override { emu_.setImu(s); }
  void setFootWrench(int side, const FootWrenchSample& w) noexcept override { emu_.setFootWrench(side, w); }
  void setMotorFault(int i, std::uint16_t code) noexcept override {
    // The MIT error byte: the code's low byte, never 0 for a fault.
    const auto low = static_cast<std::uint8_t>(code & 0xFFu);
    emu_.setMotorFault(i, code == 0 ? 0 : (low != 0 ? low : 1));
  }
  void setSensorsEnabled(bool on) noexcept override { emu_.setSensorsEnabled(on); }
  void tick() noexcept override { link_.tick(); }
  void setLinkFaultsActive(bool on) noexcept override { link_.setActive(on); }
  void fillCounters(VirtualRobotCounters& c) const noexcept override {
    const can::CanUdpCounters& u = udp_.udpCounters();
    const bus::CanRobotEmulatorCounters& e = emu_.counters();
    c.commands = e.commands;
    c.sets_complete = complete_;
    c.sets_repeated = repeated_;
    c.sets_timed_out = timed_out_;
    c.frames_received = e.frames;
    c.oversized = u.oversized;
    c.wrong_version = u.wrong_version;
    c.malformed = u.truncated + u.wrong_op_code + u.fd_frame + u.bad_length + u.bad_id + u.trailing_bytes + e.rejected;
    c.out_of_sequence = u.seq_duplicate + u.seq_reordered;
    c.lost = u.seq_lost;
    c.rejected = c.oversized + c.wrong_version + c.malformed + c.out_of_sequence;
    c.send_failed = e.send_failed;
    c.to_robot = link_.toRobot();
    c.to_controller = link_.toController();
  }

 private:
  Wait endSet() noexcept {
    set_start_ns_ = -1;
    return Wait::kStep;
  }

  can::CanUdpTransport udp_;
  faults::FaultyCanTransport link_;
  bus::CanRobotEmulator emu_;
  std::int64_t set_timeout_ns_;
  std::int64_t set_start_ns_{-1};  // first command of the open set (monotonic ns), −1 = none
  std::uint64_t complete_{0}, repeated_{0}, timed_out_{0};
};

class EthercatDevice final : public VirtualRobot::Device {
 public:
  explicit EthercatDevice(const VirtualRobotOptions& o)
      : emu_(o.bus.ethercat, o.bus.ethercat.slave_port, o.bind_address),
        hook_(emu_.segment(), o.faults.to_robot, o.faults.to_controller, o.faults.seed),
        n_(static_cast<int>(o.bus.ethercat.drives.size())),
        fault_code_(o.bus.ethercat.drives.size(), 0) {
    emu_.segment().setHook(&hook_);
    emu_.open();
  }
  ~EthercatDevice() override { emu_.segment().setHook(nullptr); }
  std::uint16_t port() const override { return emu_.port(); }

  Wait waitLockstep(std::uint32_t timeout_us) noexcept override {
    std::size_t bytes = 0;
    const ethercat::SegmentStatus s =
        hook_.takeDelivery(held_.data(), bytes) ? emu_.receiveFrame(held_.data(), bytes) : emu_.receive(timeout_us);
    if (s != ethercat::SegmentStatus::kOk) return Wait::kNothing;
    reassertFaults();
    if (!latchStarted()) {
      emu_.publish();  // answered, clock still frozen: the drives are being enabled
      return Wait::kNothing;
    }
    ++complete_;
    return Wait::kStep;
  }
  void replyLockstep() noexcept override { emu_.publish(); }
  void pollRealtime(std::uint32_t timeout_us) noexcept override {
    std::size_t bytes = 0;
    if (hook_.takeDelivery(held_.data(), bytes)) {
      if (emu_.receiveFrame(held_.data(), bytes) == ethercat::SegmentStatus::kOk) emu_.publish();
    } else {
      emu_.poll(timeout_us);
    }
    reassertFaults();
    latchStarted();
  }
  bool started() const noexcept override { return started_; }
  double appliedTorque(int i, double p, double v) const noexcept override { return emu_.appliedTorque(i, p, v); }
  void setActuatorState(int i, double p, double v, double t) noexcept override { emu_.setActuatorState(i, p, v, t); }
  void setImu(const ImuSample& s) noexcept override { emu_.setImu(s); }
  void setFootWrench(int side, const FootWrenchSample& w) noexcept override { emu_.setFootWrench(side, w); }
  void setMotorFault(int i, std::uint16_t code) noexcept override {
    if (i < 0 || i >= n_) return;
    fault_code_[static_cast<std::size_t>(i)] = code;
    if (code != 0 && emu_.drive(i).state() != ethercat::Cia402State::kFault) emu_.raiseFault(i, code);
  }
  void setSensorsEnabled(bool on) noexcept override { emu_.setSensorsEnabled(on); }
  void tick() noexcept override { hook_.tick(); }
  void setLinkFaultsActive(bool on) noexcept override { hook_.setActive(on); }
  void fillCounters(VirtualRobotCounters& c) const noexcept override {
    const ethercat::EthercatUdpSlaveCounters& s = emu_.segment().counters();
    c.commands = s.frames_ok;
    c.sets_complete = complete_;
    c.frames_received = s.frames_ok + s.rejected();
    c.malformed = s.malformed + s.wrong_type;
    c.oversized = s.oversized;
    c.out_of_sequence = s.out_of_sequence;
    c.rejected = s.rejected();
    c.send_failed = s.send_failed;
    c.to_robot = hook_.toRobot();
    c.to_controller = hook_.toController();
  }

 private:
  bool latchStarted() noexcept {
    if (!started_ && emu_.allFollowSetpoints()) started_ = true;
    return started_;
  }
  /// A faulted drive is reset by the master (fault reset); while the injected
  /// fault lasts it faults again at once, as a persisting hardware fault does.
  void reassertFaults() noexcept {
    for (int i = 0; i < n_; ++i) {
      const std::uint16_t code = fault_code_[static_cast<std::size_t>(i)];
      if (code != 0 && emu_.drive(i).state() != ethercat::Cia402State::kFault) emu_.raiseFault(i, code);
    }
  }

  bus::EthercatRobotEmulator emu_;
  faults::EthercatFaultHook hook_;
  int n_;
  std::vector<std::uint16_t> fault_code_;
  std::array<std::uint8_t, ethercat::kMaxFrameBytes> held_{};
  bool started_{false};
  std::uint64_t complete_{0};
};

std::unique_ptr<VirtualRobot::Device> makeDevice(const VirtualRobotOptions& o) {
  if (o.bus.kind == rt::BusKind::kCanMit) return std::make_unique<CanDevice>(o);
  return std::make_unique<EthercatDevice>(o);
}

std::vector<int> actuatorMap(const MujocoRobot& robot, const VirtualRobotOptions& o, int n) {
  if (n != robot.numActuators())
    throwConfigError("bus", o.bus.kind == rt::BusKind::kCanMit ? "can.motors.size()" : "ethercat.drives.size()",
                     configValueText(n), std::to_string(robot.numActuators()) + ", the MJCF's actuators");
  std::vector<int> map(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    if (o.actuator_names.empty()) {
      map[static_cast<std::size_t>(i)] = i;
      continue;
    }
    const std::string& name = o.actuator_names[static_cast<std::size_t>(i)];
    const auto& names = robot.actuatorNames();
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end())
      throwConfigError("VirtualRobotOptions", "actuator_names[" + std::to_string(i) + "]", quoted(name),
                       "an MJCF actuator");
    map[static_cast<std::size_t>(i)] = static_cast<int>(it - names.begin());
  }
  return map;
}

}  // namespace

// ---- the robot -------------------------------------------------------------------

VirtualRobot::VirtualRobot(VirtualRobotOptions options) : options_(std::move(options)) {
  options_.validate();
  robot_ = std::make_unique<MujocoRobot>(options_.robot);
  n_ = busActuatorCount(options_.bus);
  mj_index_ = actuatorMap(*robot_, options_, n_);
  pelvis_ = robot_->baseBodyId();
  frame_.resize(robot_->numActuators());
  command_.resize(robot_->numActuators());
  fault_active_.assign(options_.faults.device_faults.size(), 0);
  trajectory_.reserve(options_.trajectory_capacity);
  device_ = makeDevice(options_);
  robot_->reset();
  robot_->readSensors(frame_);
  publishState();
}

VirtualRobot::~VirtualRobot() = default;

std::uint16_t VirtualRobot::port() const { return device_->port(); }

VirtualRobotCounters VirtualRobot::counters() const {
  VirtualRobotCounters c = counters_;
  device_->fillCounters(c);
  c.steps = steps_.load(std::memory_order_relaxed);
  return c;
}

void VirtualRobot::applyDeviceFaults(double t) noexcept {
  std::uint32_t motor_faults = 0, invalid = 0;
  bool stopped = false;
  const auto& list = options_.faults.device_faults;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const DeviceFault& f = list[k];
    const bool active = t >= f.start && t - f.start < f.duration;
    if (active && !fault_active_[k]) ++counters_.device_faults_started;
    fault_active_[k] = active ? 1 : 0;
    if (!active) continue;
    switch (f.kind) {
      case DeviceFaultKind::kMotorFault: motor_faults |= 1u << f.index; break;
      case DeviceFaultKind::kSensorStop: stopped = true; break;
      case DeviceFaultKind::kSensorInvalid: invalid |= 1u << f.index; break;
    }
  }
  for (int i = 0; i < n_; ++i) {
    std::uint16_t code = 0;
    if (motor_faults & (1u << i)) {
      for (const DeviceFault& f : list)
        if (f.kind == DeviceFaultKind::kMotorFault && f.index == i) code = f.code;
      ++counters_.motor_fault_ticks;
    }
    if (!list.empty()) device_->setMotorFault(i, code);
  }
  device_->setSensorsEnabled(!stopped);
  if (stopped) ++counters_.sensor_stop_ticks;
  invalid_sensors_ = invalid;
  counters_.sensor_invalid_ticks += static_cast<std::uint64_t>(__builtin_popcount(invalid));
}

void VirtualRobot::publishState() noexcept {
  const auto tau = robot_->appliedControl();
  for (int i = 0; i < n_; ++i) {
    const int j = mj_index_[static_cast<std::size_t>(i)];
    device_->setActuatorState(i, frame_.encoder_position[j], frame_.encoder_velocity[j], tau[j]);
  }
  ImuSample imu = frame_.imu;
  if (invalid_sensors_ & 1u) imu.gyro.x() = kNaN;
  device_->setImu(imu);
  for (int side = 0; side < 2; ++side) {
    FootWrenchSample w = frame_.foot[static_cast<std::size_t>(side)];
    if (invalid_sensors_ & (2u << side)) w.force.z() = kNaN;
    device_->setFootWrench(side, w);
  }
}

void VirtualRobot::stepPhysics() noexcept {
  if (steps_.load(std::memory_order_relaxed) == 0) device_->setLinkFaultsActive(true);
  const double t = robot_->time();
  applyDeviceFaults(t);
  // Each device's law on the present (pre-step) encoder state — what the drive
  // computes from its own encoder — held over the step as MuJoCo torque.
  for (int i = 0; i < n_; ++i) {
    const int j = mj_index_[static_cast<std::size_t>(i)];
    double tau = device_->appliedTorque(i, frame_.encoder_position[j], frame_.encoder_velocity[j]);
    if (!std::isfinite(tau)) {
      ++counters_.non_finite_torques;
      tau = 0.0;
    }
    command_.torque[j] = tau;
  }
  robot_->applyExternalForce(pelvis_, pushForceAt(options_.pushes, t), Vec3::Zero());
  robot_->applyCommand(command_);
  robot_->step();
  robot_->readSensors(frame_);
  const auto applied = robot_->appliedControl();
  for (Eigen::Index j = 0; j < applied.size(); ++j) max_abs_torque_ = std::max(max_abs_torque_, std::abs(applied[j]));
  publishState();
  device_->tick();
  steps_.fetch_add(1, std::memory_order_relaxed);
  if (robot_->time() >= next_sample_ - 0.5 * robot_->timestep() && trajectory_.size() < trajectory_.capacity()) {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    trajectory_.push_back({robot_->time(), static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec),
                           robot_->comPosition()});
    next_sample_ += options_.trajectory_period;
  }
  if (!fall_reason_) {
    fall_reason_ = fallReason(*robot_, options_.fall);
    if (fall_reason_) {
      fall_time_ = robot_->time();
      timespec ts{};
      clock_gettime(CLOCK_MONOTONIC, &ts);
      fall_monotonic_ = static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    }
  }
}

bool VirtualRobot::finished() const noexcept {
  if (fall_reason_ && options_.stop_on_fall) return true;
  return options_.duration > 0.0 && robot_->time() >= options_.duration - 0.5 * robot_->timestep();
}

void VirtualRobot::runLockstep() noexcept {
  while (!stop_.load(std::memory_order_relaxed) && !finished()) {
    if (device_->waitLockstep(options_.poll_timeout_us) != Device::Wait::kStep) continue;
    stepPhysics();
    device_->replyLockstep();
  }
}

void VirtualRobot::runRealtime() noexcept {
  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(robot_->timestep() * 1e9));
  std::int64_t next = 0;
  bool clock_running = false;
  while (!stop_.load(std::memory_order_relaxed) && !finished()) {
    if (!clock_running) {
      device_->pollRealtime(options_.poll_timeout_us);
      if (device_->started()) {
        clock_running = true;
        next = udp::monotonicNs() + period_ns;
      }
      continue;
    }
    // Serve the bus until the deadline, then land on it exactly.
    for (;;) {
      const std::int64_t left = next - udp::monotonicNs();
      if (left <= 0) break;
      const std::int64_t left_us = left / 1000;
      if (left_us == 0) {
        timespec ts{static_cast<time_t>(next / 1000000000), static_cast<long>(next % 1000000000)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
        break;
      }
      device_->pollRealtime(static_cast<std::uint32_t>(std::min<std::int64_t>(left_us, options_.poll_timeout_us)));
    }
    stepPhysics();
    next += period_ns;
    const std::int64_t now = udp::monotonicNs();
    if (now > next + period_ns) {  // more than a period late: count it and restart the grid
      ++counters_.overruns;
      next = now + period_ns;
    }
  }
}

VirtualRobotSummary VirtualRobot::run() {
  running_.store(true, std::memory_order_relaxed);
  const auto wall0 = std::chrono::steady_clock::now();
  if (options_.mode == VirtualRobotMode::kLockstep) runLockstep();
  else runRealtime();
  VirtualRobotSummary s;
  s.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  s.stopped = stop_.exchange(false, std::memory_order_relaxed);
  s.fell = fall_reason_ != nullptr;
  if (fall_reason_) s.fall_reason = fall_reason_;
  s.fall_time = fall_reason_ ? fall_time_ : -1.0;
  s.fall_monotonic = fall_reason_ ? fall_monotonic_ : -1.0;
  s.counters = counters();
  s.steps = s.counters.steps;
  s.sim_time = robot_->time();
  s.max_abs_torque = max_abs_torque_;
  s.com_trajectory = trajectory_;
  running_.store(false, std::memory_order_relaxed);
  return s;
}

}  // namespace sim
}  // namespace poise
