#include "poise/drivers/bus/can_mit_bus.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "poise/common/config_error.hpp"
#include "poise/drivers/udp/udp_socket.hpp"  // monotonicNs

namespace poise {
namespace bus {
namespace {

using can::CanFrame;
using can::CanStatus;
using can::SensorStream;

std::string motorName(std::size_t i) { return "CanMitBusConfig.motors[" + std::to_string(i) + "]"; }


// The fault bit of the sensor a stream belongs to.
std::uint32_t sensorBit(SensorStream s) {
  switch (s) {
    case SensorStream::kImuGyro:
    case SensorStream::kImuAccel: return fault_bits::kImu;
    case SensorStream::kLeftForce:
    case SensorStream::kLeftTorque: return fault_bits::kLeftFoot;
    case SensorStream::kRightForce:
    case SensorStream::kRightTorque: return fault_bits::kRightFoot;
  }
  return 0;
}

int popcount(std::uint32_t x) { return __builtin_popcount(x); }

}  // namespace

void CanMitBusConfig::validate() const {
  const std::string owner = "CanMitBusConfig";
  requireConfig(!motors.empty() && motors.size() <= static_cast<std::size_t>(kMaxActuators), owner, "motors.size()",
                motors.size(), "1.." + std::to_string(kMaxActuators) + " motors");
  static_assert(0x7FA + can::kSensorStreamCount - 1 == CanFrame::kMaxStandardId, "sensor_base_id's declared range");
  checkRanges(owner, *this);
  std::array<bool, 256> used{};
  for (std::size_t i = 0; i < motors.size(); ++i) {
    const CanMotorConfig& m = motors[i];
    const std::string name = motorName(i);
    checkRanges(name, m);
    requireConfig(!used[m.can_id], name, "can_id", m.can_id, "an id no other motor uses (duplicate)");
    used[m.can_id] = true;
    requireConfig(!((imu || foot_ft) && can::isSensorId(m.can_id, sensor_base_id)), name, "can_id", m.can_id,
                  "an id outside the sensor ids " + std::to_string(sensor_base_id) + ".." +
                      std::to_string(sensor_base_id + 5) + " (CanMitBusConfig.sensor_base_id)");
    try {
      m.limits.validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(name + ".limits: " + e.what());
    }
    m.channel.validate(name + ".channel");
    const double mit_torque = std::max(-m.limits.t_min, m.limits.t_max);
    requireConfig(m.channel.torque_limit <= mit_torque, name, "channel.torque_limit", m.channel.torque_limit,
                  "≤ the MIT torque range max(|t_min|, t_max) = " + configValueText(mit_torque));
    requireConfig(m.channel.damping_kd <= m.limits.kd_max, name, "channel.damping_kd", m.channel.damping_kd,
                  "≤ limits.kd_max (" + configValueText(m.limits.kd_max) + ")");
  }
}

CanMitBus::CanMitBus(can::CanTransport& transport, CanMitBusConfig config)
    : transport_(transport), config_(std::move(config)) {
  config_.validate();
  motor_of_id_.fill(-1);
  codecs_.reserve(config_.motors.size());
  for (std::size_t i = 0; i < config_.motors.size(); ++i) {
    codecs_.emplace_back(config_.motors[i].can_id, config_.motors[i].limits);
    motor_of_id_[config_.motors[i].can_id] = static_cast<std::int16_t>(i);
  }
  tx_frames_.resize(codecs_.size());
  torque_.assign(codecs_.size(), 0.0);
  error_code_.assign(codecs_.size(), 0);
  expected_motors_ = static_cast<std::uint32_t>((1ull << codecs_.size()) - 1ull);
  expected_streams_ = (config_.imu ? 0x03u : 0u) | (config_.foot_ft ? 0x3Cu : 0u);
}

CanMitBus::~CanMitBus() { close(); }

void CanMitBus::open() {
  if (!transport_.isOpen())
    throw std::runtime_error("CanMitBus::open: the CAN transport is not open (open it before the bus)");
  counters_ = BusCounters{};
  streams_ = {};
  fault_bits_ = 0;
  sequence_ = 0;
  last_missing_ = 0;
  t0_ns_ = udp::monotonicNs();
  for (double& t : torque_) t = 0.0;
  for (std::uint8_t& e : error_code_) e = 0;
  open_ = true;
  if (config_.enter_motor_mode_on_open) sendSpecialToAll(true);
}

void CanMitBus::sendSpecialToAll(bool enter) noexcept {
  for (std::size_t i = 0; i < codecs_.size(); ++i)
    tx_frames_[i] = enter ? codecs_[i].enterMotorModeFrame() : codecs_[i].exitMotorModeFrame();
  if (transport_.sendBatch(tx_frames_.data(), tx_frames_.size()) != CanStatus::kOk) ++counters_.send_failed;
}

void CanMitBus::close() noexcept {
  if (!open_) return;
  if (transport_.isOpen()) {
    for (std::size_t i = 0; i < codecs_.size(); ++i) {
      const Setpoint d = dampingSetpoint(config_.motors[i].channel);
      codecs_[i].encodeCommand(can::MitCommand{d.position, d.velocity, d.kp, d.kd, d.torque}, tx_frames_[i]);
    }
    transport_.sendBatch(tx_frames_.data(), tx_frames_.size());
    sendSpecialToAll(false);
  }
  open_ = false;
}

double CanMitBus::measuredTorque(int i) const noexcept {
  return i >= 0 && i < numActuators() ? torque_[static_cast<std::size_t>(i)] : 0.0;
}

std::uint8_t CanMitBus::motorErrorCode(int i) const noexcept {
  return i >= 0 && i < numActuators() ? error_code_[static_cast<std::size_t>(i)] : 0;
}

BusWriteStatus CanMitBus::write(const ActuatorCommand& cmd) noexcept {
  if (!open_) return BusWriteStatus::kNotOpen;
  ++counters_.writes;
  const int n = numActuators();
  const bool sized = commandSized(cmd, n);
  bool sanitized = false;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const ActuatorChannel& ch = config_.motors[k].channel;
    Setpoint s;
    const SetpointFix fix = safeSetpoint(ch, cmd, sized, i, s);
    const can::MitEncodeStatus es =
        codecs_[k].encodeCommand(can::MitCommand{s.position, s.velocity, s.kp, s.kd, s.torque}, tx_frames_[k]);
    // A value outside the motor's MIT range is clamped by the codec: counted once per actuator.
    if (sized && fix == SetpointFix::kNone && es != can::MitEncodeStatus::kOk) ++counters_.clamped_commands;
    if (sized && (fix != SetpointFix::kNone || es != can::MitEncodeStatus::kOk)) sanitized = true;
  }
  if (transport_.sendBatch(tx_frames_.data(), tx_frames_.size()) != CanStatus::kOk) {
    ++counters_.send_failed;
    return BusWriteStatus::kSendFailed;
  }
  if (!sized) return BusWriteStatus::kSizeMismatch;
  return sanitized ? BusWriteStatus::kSanitized : BusWriteStatus::kOk;
}

bool CanMitBus::acceptSequence(StreamState& st, std::uint8_t seq) noexcept {
  if (st.synced) {
    const std::uint8_t d = static_cast<std::uint8_t>(seq - st.last);
    if (d == 0 || d >= 128) {
      if (++st.stale_run < 8) {
        ++counters_.stale;
        return false;
      }
    } else if (d > 1) {
      counters_.lost += d - 1u;
    }
  }
  st.synced = true;
  st.last = seq;
  st.stale_run = 0;
  return true;
}

void CanMitBus::onSensor(SensorStream s, const can::SensorVector& v, SensorFrame& frame) noexcept {
  const auto k = static_cast<unsigned>(s);
  if (!acceptSequence(streams_[k], v.sequence)) return;
  got_streams_ |= 1u << k;
  const std::uint32_t bit = sensorBit(s);
  // Both streams of a sensor share its fault bit: the gyro frame clears it,
  // the accel frame may set it again, so one bad half marks the sensor.
  const bool first_half = (k % 2u) == 0u;
  const bool bad = (v.status & (can::sensor_status::kFault | can::sensor_status::kInvalid)) != 0;
  if (first_half) fault_bits_ &= ~bit;
  if (bad) fault_bits_ |= bit;
  if (v.status & can::sensor_status::kInvalid) return;  // no finite reading: keep the last value
  const Vec3 x(v.value[0], v.value[1], v.value[2]);
  switch (s) {
    case SensorStream::kImuGyro: frame.imu.gyro = x; break;
    case SensorStream::kImuAccel: frame.imu.accel = x; break;
    case SensorStream::kLeftForce: frame.foot[0].force = x; break;
    case SensorStream::kLeftTorque: frame.foot[0].torque = x; break;
    case SensorStream::kRightForce: frame.foot[1].force = x; break;
    case SensorStream::kRightTorque: frame.foot[1].torque = x; break;
  }
}

void CanMitBus::onReply(int motor, const CanFrame& f, SensorFrame& frame) noexcept {
  const auto i = static_cast<std::size_t>(motor);
  can::MitReply r;
  if (codecs_[i].decodeReply(f, r) != can::MitDecodeStatus::kOk) {
    ++counters_.malformed;
    return;
  }
  if (got_motors_ & (1u << motor)) ++counters_.duplicate;
  got_motors_ |= 1u << motor;
  const ActuatorChannel& ch = config_.motors[i].channel;
  frame.encoder_position[motor] = ch.toActuatorPosition(r.position);
  frame.encoder_velocity[motor] = ch.toActuatorVelocity(r.velocity);
  torque_[i] = ch.toActuatorTorque(r.torque);
  error_code_[i] = r.error_code;
  if (r.error_code != 0) {
    fault_bits_ |= fault_bits::actuator(motor);
  } else {
    fault_bits_ &= ~fault_bits::actuator(motor);
  }
}

void CanMitBus::dispatch(const CanFrame& f, SensorFrame& frame) noexcept {
  SensorStream s;
  can::SensorVector v;
  switch (can::decodeSensorFrame(f, s, v, config_.sensor_base_id)) {
    case can::SensorDecodeStatus::kOk:
      if (expected_streams_ & (1u << static_cast<unsigned>(s))) {
        onSensor(s, v, frame);
      } else {
        ++counters_.foreign;
      }
      return;
    case can::SensorDecodeStatus::kNotSensorId: break;
    default:
      ++counters_.malformed;
      return;
  }
  // A motor reply: 6 or 8 bytes, motor id in byte 0.
  if (!f.extended && !f.rtr && (f.dlc == 6 || f.dlc == 8)) {
    const int motor = motor_of_id_[f.data[0]];
    if (motor >= 0) {
      onReply(motor, f, frame);
      return;
    }
  }
  ++counters_.foreign;
}

BusReadStatus CanMitBus::read(SensorFrame& frame) noexcept {
  if (!open_) return BusReadStatus::kNotOpen;
  const int n = numActuators();
  if (frame.encoder_position.size() != n || frame.encoder_velocity.size() != n) return BusReadStatus::kSizeMismatch;
  ++counters_.reads;
  got_motors_ = 0;
  got_streams_ = 0;
  const std::int64_t deadline = udp::monotonicNs() + static_cast<std::int64_t>(config_.read_timeout_us) * 1000;
  for (;;) {
    CanFrame f;
    const CanStatus st = transport_.receive(f);
    if (st == CanStatus::kOk) dispatch(f, frame);
    if (got_motors_ == expected_motors_ && got_streams_ == expected_streams_) break;
    if (st != CanStatus::kOk && st != CanStatus::kMalformed && st != CanStatus::kWouldBlock) break;  // OS error
    // The deadline bounds the tick even under a flood of frames.
    const std::int64_t remaining_ns = deadline - udp::monotonicNs();
    if (remaining_ns <= 0) break;
    if (st != CanStatus::kWouldBlock) continue;  // more may be queued (kMalformed: counted by the transport)
    if (!transport_.waitReadable(static_cast<std::uint32_t>((remaining_ns + 999) / 1000))) break;
  }
  const std::uint32_t missing_motors = expected_motors_ & ~got_motors_;
  const std::uint32_t missing_streams = expected_streams_ & ~got_streams_;
  counters_.actuator_missing += static_cast<std::uint64_t>(popcount(missing_motors));
  counters_.sensor_missing += static_cast<std::uint64_t>(popcount(missing_streams));
  last_missing_ = missing_motors;
  for (unsigned k = 0; k < static_cast<unsigned>(can::kSensorStreamCount); ++k)
    if (missing_streams & (1u << k)) last_missing_ |= sensorBit(static_cast<SensorStream>(k));
  frame.sequence = ++sequence_;
  frame.time = static_cast<double>(udp::monotonicNs() - t0_ns_) * 1e-9;
  frame.fault_bits = fault_bits_;
  counters_.fault_reports += static_cast<std::uint64_t>(popcount(fault_bits_));
  if (missing_motors == 0 && missing_streams == 0) {
    ++counters_.read_ok;
    return BusReadStatus::kOk;
  }
  if (got_motors_ == 0 && got_streams_ == 0) {
    ++counters_.read_no_data;
    return BusReadStatus::kNoData;
  }
  return BusReadStatus::kPartial;
}

}  // namespace bus
}  // namespace poise
