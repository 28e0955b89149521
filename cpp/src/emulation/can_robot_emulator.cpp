#include "poise/emulation/can_robot_emulator.hpp"

namespace poise {
namespace bus {
namespace {
constexpr std::size_t kBatchFrames = 64;  // answers per poll(): ≤ CanUdpTransport::kMaxFramesPerDatagram
}  // namespace

using can::CanFrame;
using can::MitEmulatorEvent;

CanRobotEmulator::CanRobotEmulator(can::CanTransport& transport, const CanMitBusConfig& config)
    : transport_(transport), config_(config) {
  config_.validate();
  motor_of_id_.fill(-1);
  motors_.reserve(config_.motors.size());
  for (std::size_t i = 0; i < config_.motors.size(); ++i) {
    motors_.emplace_back(config_.motors[i].can_id, config_.motors[i].limits, 0);
    motor_of_id_[config_.motors[i].can_id] = static_cast<std::int16_t>(i);
  }
  // A poll() answers at most one frame per frame taken; bound it to one batch.
  out_.resize(kBatchFrames);
  all_motors_ = static_cast<std::uint32_t>((1ull << motors_.size()) - 1ull);
}

void CanRobotEmulator::setActuatorState(int i, double position, double velocity, double torque) noexcept {
  if (i < 0 || i >= numActuators()) return;
  const ActuatorChannel& ch = config_.motors[static_cast<std::size_t>(i)].channel;
  // The channel is an involution for direction = ±1: motor = direction·θ + zero.
  motors_[static_cast<std::size_t>(i)].setState(ch.toMotorPosition(position), ch.direction * velocity,
                                                 ch.direction * torque);
}

void CanRobotEmulator::setMotorFault(int i, std::uint8_t error_code) noexcept {
  if (i >= 0 && i < numActuators()) motors_[static_cast<std::size_t>(i)].setFault(error_code);
}

void CanRobotEmulator::setFootWrench(int side, const FootWrenchSample& w) noexcept {
  if (side == 0 || side == 1) foot_[static_cast<std::size_t>(side)] = w;
}

void CanRobotEmulator::setSensorFault(int sensor, bool fault) noexcept {
  if (sensor >= 0 && sensor < 3) sensor_fault_[static_cast<std::size_t>(sensor)] = fault;
}

Setpoint CanRobotEmulator::command(int i) const noexcept {
  if (i < 0 || i >= numActuators()) return Setpoint{};
  const can::MitCommand& c = motors_[static_cast<std::size_t>(i)].command();
  return toActuatorSetpoint(config_.motors[static_cast<std::size_t>(i)].channel,
                            Setpoint{c.position, c.velocity, c.kp, c.kd, c.torque});
}

double CanRobotEmulator::appliedTorque(int i, double position, double velocity) const noexcept {
  if (i < 0 || i >= numActuators()) return 0.0;
  const auto k = static_cast<std::size_t>(i);
  const ActuatorChannel& ch = config_.motors[k].channel;
  const can::MitMotorEmulator& m = motors_[k];
  // The motor sees its reported position (after set-zero) and its velocity.
  const double q = ch.toMotorPosition(position) - m.zeroOffset();
  return ch.direction * m.appliedTorque(q, ch.direction * velocity);
}

void CanRobotEmulator::appendSensors() noexcept {
  if (!sensors_enabled_ || out_count_ + can::kSensorStreamCount > out_.size()) return;
  ++sensor_seq_;
  ++counters_.sensor_samples;
  const std::uint32_t base = config_.sensor_base_id;
  auto put = [&](can::SensorStream s, const Vec3& v, bool fault) {
    const double xyz[3] = {v.x(), v.y(), v.z()};
    can::encodeSensorFrame(s, xyz, sensor_seq_, fault ? can::sensor_status::kFault : 0, out_[out_count_++], base);
  };
  if (config_.imu) {
    put(can::SensorStream::kImuGyro, imu_.gyro, sensor_fault_[0]);
    put(can::SensorStream::kImuAccel, imu_.accel, sensor_fault_[0]);
  }
  if (config_.foot_ft) {
    put(can::SensorStream::kLeftForce, foot_[0].force, sensor_fault_[1]);
    put(can::SensorStream::kLeftTorque, foot_[0].torque, sensor_fault_[1]);
    put(can::SensorStream::kRightForce, foot_[1].force, sensor_fault_[2]);
    put(can::SensorStream::kRightTorque, foot_[1].torque, sensor_fault_[2]);
  }
}

bool CanRobotEmulator::flush() noexcept {
  if (out_count_ == 0) return true;
  const bool ok = transport_.sendBatch(out_.data(), out_count_) == can::CanStatus::kOk;
  if (!ok) ++counters_.send_failed;
  out_count_ = 0;
  return ok;
}

bool CanRobotEmulator::publishSensors() noexcept {
  appendSensors();
  return flush();
}

int CanRobotEmulator::poll(std::uint32_t timeout_us) noexcept {
  if (!transport_.waitReadable(timeout_us)) return 0;
  int handled = 0;
  CanFrame f;
  // Reserve room for one sensor sample in the batch.
  while (out_count_ + can::kSensorStreamCount < out_.size() && transport_.receive(f) == can::CanStatus::kOk) {
    ++handled;
    ++counters_.frames;
    const int m = f.extended ? -1 : motor_of_id_[f.id & 0xFFu];
    if (m < 0 || f.id > 0xFFu) {
      ++counters_.unknown;
      continue;
    }
    const MitEmulatorEvent e = motors_[static_cast<std::size_t>(m)].handle(f, out_[out_count_]);
    switch (e) {
      case MitEmulatorEvent::kCommand:
        ++counters_.commands;
        commanded_ |= 1u << m;
        ++out_count_;
        break;
      case MitEmulatorEvent::kEnterMotorMode:
      case MitEmulatorEvent::kExitMotorMode:
      case MitEmulatorEvent::kSetZero:
        ++counters_.special;
        ++out_count_;
        break;
      case MitEmulatorEvent::kRejected: ++counters_.rejected; break;
      case MitEmulatorEvent::kIgnored: ++counters_.unknown; break;
    }
    if (commanded_ == all_motors_) {
      appendSensors();
      commanded_ = 0;
    }
  }
  flush();
  return handled;
}

bool CanRobotEmulator::takeDeferred(const CanFrame& f, std::uint32_t earlier) noexcept {
  const int m = f.extended ? -1 : motor_of_id_[f.id & 0xFFu];
  if (m < 0 || f.id > 0xFFu) {
    ++counters_.frames;
    ++counters_.unknown;
    return true;
  }
  // A regular command to a motor commanded by an EARLIER call belongs to the
  // next set (the controller moved on after waiting): leave it untouched (not
  // counted yet) for the next call. Within one call's burst of queued frames
  // a second command is a duplicate frame: it replaces the first.
  if ((earlier & (1u << m)) != 0 && can::MitMotorCodec::classifySpecial(f) == can::MitSpecial::kNone) return false;
  ++counters_.frames;
  CanFrame scratch;
  switch (motors_[static_cast<std::size_t>(m)].handle(f, scratch)) {
    case MitEmulatorEvent::kCommand:
      ++counters_.commands;
      commanded_ |= 1u << m;
      break;
    case MitEmulatorEvent::kEnterMotorMode:
    case MitEmulatorEvent::kExitMotorMode:
    case MitEmulatorEvent::kSetZero:
      ++counters_.special;
      if (out_count_ < out_.size()) out_[out_count_++] = scratch;
      break;
    case MitEmulatorEvent::kRejected: ++counters_.rejected; break;
    case MitEmulatorEvent::kIgnored: ++counters_.unknown; break;
  }
  return true;
}

CommandSet CanRobotEmulator::receiveCommands(std::uint32_t timeout_us) noexcept {
  const std::uint32_t before = commanded_;  // motors commanded by earlier calls
  bool repeated = false;
  const bool took_held = has_held_;
  if (has_held_) {
    has_held_ = false;
    if (!takeDeferred(held_, before)) {  // only if publishReplies() was skipped: still the next set's
      has_held_ = true;
      repeated = true;
    }
  }
  // After a held frame the rest of its set is already queued (or lost): do not block.
  if (!repeated && commanded_ != all_motors_ && transport_.waitReadable(took_held ? 0 : timeout_us)) {
    CanFrame f;
    // Room for the specials' answers plus one sample of sensor frames.
    while (out_count_ + can::kSensorStreamCount < out_.size() && transport_.receive(f) == can::CanStatus::kOk) {
      if (!takeDeferred(f, before)) {
        held_ = f;
        has_held_ = true;
        repeated = true;
        break;
      }
      if (commanded_ == all_motors_) break;
    }
  }
  flush();  // answers to special frames
  if (repeated) return CommandSet::kRepeated;
  if (commanded_ == all_motors_) return CommandSet::kComplete;
  if (commanded_ != 0) return CommandSet::kIncomplete;
  return before != 0 ? CommandSet::kIncomplete : CommandSet::kNone;
}

int CanRobotEmulator::publishReplies() noexcept {
  int replies = 0;
  for (std::size_t m = 0; m < motors_.size() && out_count_ < out_.size(); ++m) {
    if ((commanded_ & (1u << m)) == 0) continue;
    motors_[m].reply(out_[out_count_++]);
    ++replies;
  }
  commanded_ = 0;
  appendSensors();
  flush();
  return replies;
}

}  // namespace bus
}  // namespace poise
