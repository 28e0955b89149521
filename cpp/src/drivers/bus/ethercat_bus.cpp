#include "poise/drivers/bus/ethercat_bus.hpp"

#include <stdexcept>
#include <utility>

#include "poise/common/config_error.hpp"
#include "poise/drivers/udp/udp_socket.hpp"  // monotonicNs

namespace poise {
namespace bus {
namespace {

using ethercat::BusStatus;
using ethercat::Cia402State;
using ethercat::PdoObject;

constexpr std::uint32_t kSensorBits[3] = {fault_bits::kImu, fault_bits::kLeftFoot, fault_bits::kRightFoot};
constexpr ethercat::SensorKind kSensorKinds[3] = {ethercat::SensorKind::kImu, ethercat::SensorKind::kFootWrench,
                                                  ethercat::SensorKind::kFootWrench};

ethercat::EthercatUdpMasterConfig masterConfig(const EthercatBusConfig& c) {
  c.validate();
  ethercat::EthercatUdpMasterConfig m;
  m.bind_address = c.bind_address;
  m.bind_port = c.bind_port;
  m.slave_address = c.slave_address;
  m.slave_port = c.slave_port;
  m.logical_address = c.logical_address;
  m.slaves = c.slaves();
  return m;
}

int popcount(std::uint32_t x) { return __builtin_popcount(x); }

}  // namespace

void EthercatBusConfig::validate() const {
  const std::string owner = "EthercatBusConfig";
  requireConfig(!drives.empty() && drives.size() <= static_cast<std::size_t>(kMaxActuators), owner, "drives.size()",
                drives.size(), "1.." + std::to_string(kMaxActuators) + " drives");
  checkRanges(owner, *this);
  requireConfig(ethercat::isSupportedMode(static_cast<std::int8_t>(mode)), owner, "mode", static_cast<int>(mode),
                "8 (csp), 9 (csv) or 10 (cst)");
  checkRanges(owner + ".cia402", cia402);
  static const PdoObject kNeeded[] = {PdoObject::kControlword,    PdoObject::kModesOfOperation,
                                      PdoObject::kStatusword,     PdoObject::kModesOfOperationDisplay,
                                      PdoObject::kPositionActual, PdoObject::kVelocityActual};
  for (std::size_t i = 0; i < drives.size(); ++i) {
    const std::string name = "EthercatBusConfig.drives[" + std::to_string(i) + "]";
    const ethercat::PdoMapping& m = drives[i].mapping;
    for (PdoObject o : kNeeded) {
      if (!m.mapped(o))
        throw std::invalid_argument(name + ".mapping: " + ethercat::objectInfo(o).name +
                                    " is not mapped; the bus needs it every cycle");
    }
    if (!m.mapped(PdoObject::kTargetTorque) && !m.mapped(PdoObject::kTargetTorqueReal))
      throw std::invalid_argument(name + ".mapping: no target torque (0x6071 or 0x2011) is mapped");
    drives[i].scaling.validate((name + ".scaling").c_str());
    drives[i].channel.validate(name + ".channel");
  }
}

std::vector<ethercat::EthercatSlaveConfig> EthercatBusConfig::slaves() const {
  std::vector<ethercat::EthercatSlaveConfig> s;
  for (const EthercatDriveConfig& d : drives) s.push_back({d.mapping, d.scaling});
  for (int k = 0; k < sensorSlaveCount(); ++k) s.push_back({ethercat::sensorPdoMapping(), {}});
  return s;
}

EthercatBus::EthercatBus(EthercatBusConfig config)
    : config_(std::move(config)),
      master_(masterConfig(config_)),
      cia_(config_.drives.size(), ethercat::Cia402Master(config_.cia402)),
      statusword_(config_.drives.size(), 0),
      mode_display_(config_.drives.size(), 0),
      torque_(config_.drives.size(), 0.0) {
  int next = numActuators();
  if (config_.imu) sensor_slave_[0] = next++;
  if (config_.foot_ft) {
    sensor_slave_[1] = next++;
    sensor_slave_[2] = next++;
  }
}

EthercatBus::~EthercatBus() { close(); }

void EthercatBus::open() {
  master_.open();
  if (config_.open_check_timeout_us > 0) {
    const int n = master_.countSlaves(config_.open_check_timeout_us);
    const int expected = static_cast<int>(master_.slaveCount());
    if (n != expected) {
      master_.close();
      throw std::runtime_error("EthercatBus::open: " + std::to_string(n < 0 ? 0 : n) + " of " +
                               std::to_string(expected) + " slaves answered at " + config_.slave_address + ":" +
                               std::to_string(config_.slave_port) +
                               " (EthercatBusConfig.slave_address/slave_port, drives + sensor slaves)");
    }
  }
  for (ethercat::Cia402Master& c : cia_) {
    c = ethercat::Cia402Master(config_.cia402);
    c.setMode(config_.mode);
    c.setTarget(ethercat::Cia402Target::kEnabled);
  }
  for (std::size_t i = 0; i < cia_.size(); ++i) {
    statusword_[i] = 0;
    mode_display_[i] = 0;
    torque_[i] = 0.0;
    // Until the first write(): controlword 0 (disable voltage), no torque.
    ethercat::DriveCommand idle;
    idle.mode_of_operation = static_cast<std::int8_t>(config_.mode);
    master_.setCommand(i, idle);
  }
  sensors_ = {};
  counters_ = BusCounters{};
  fault_bits_ = 0;
  sequence_ = 0;
  last_missing_ = 0;
  in_flight_ = false;
  t0_ns_ = udp::monotonicNs();
}

void EthercatBus::close() noexcept {
  if (!master_.isOpen()) return;
  for (std::size_t i = 0; i < cia_.size(); ++i) {
    ethercat::DriveCommand off;
    off.controlword = ethercat::controlword::kDisableVoltage;
    off.mode_of_operation = static_cast<std::int8_t>(config_.mode);
    master_.setCommand(i, off);
  }
  master_.send();
  master_.close();
  in_flight_ = false;
}

bool EthercatBus::allEnabled() const noexcept {
  for (const ethercat::Cia402Master& c : cia_)
    if (!c.enabled()) return false;
  return true;
}

Cia402State EthercatBus::driveState(int i) const noexcept {
  return i >= 0 && i < numActuators() ? ethercat::decodeStatusword(statusword_[static_cast<std::size_t>(i)])
                                      : Cia402State::kUnknown;
}

std::uint32_t EthercatBus::faultResets(int i) const noexcept {
  return i >= 0 && i < numActuators() ? cia_[static_cast<std::size_t>(i)].faultResetsSent() : 0;
}

double EthercatBus::measuredTorque(int i) const noexcept {
  return i >= 0 && i < numActuators() ? torque_[static_cast<std::size_t>(i)] : 0.0;
}

BusWriteStatus EthercatBus::write(const ActuatorCommand& cmd) noexcept {
  if (!master_.isOpen()) return BusWriteStatus::kNotOpen;
  ++counters_.writes;
  const int n = numActuators();
  const bool sized = commandSized(cmd, n);
  bool sanitized = false;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const ActuatorChannel& ch = config_.drives[k].channel;
    Setpoint s;
    if (safeSetpoint(ch, cmd, sized, i, s) != SetpointFix::kNone && sized) sanitized = true;
    ethercat::DriveCommand d;
    d.controlword = cia_[k].update(statusword_[k], mode_display_[k]);
    d.mode_of_operation = static_cast<std::int8_t>(config_.mode);
    d.torque = s.torque;
    d.position = s.position;
    d.velocity = s.velocity;
    d.kp = s.kp;
    d.kd = s.kd;
    master_.setCommand(k, d);
  }
  // A reply still in flight is abandoned: this frame supersedes it.
  if (master_.send() != BusStatus::kOk) {
    in_flight_ = false;
    ++counters_.send_failed;
    return BusWriteStatus::kSendFailed;
  }
  in_flight_ = true;
  if (!sized) return BusWriteStatus::kSizeMismatch;
  return sanitized ? BusWriteStatus::kSanitized : BusWriteStatus::kOk;
}

void EthercatBus::unpackSensor(int k, SensorFrame& frame) noexcept {
  const int slave = sensor_slave_[static_cast<std::size_t>(k)];
  if (slave < 0) return;
  const std::uint32_t bit = kSensorBits[k];
  ethercat::SensorPdo p;
  if (!ethercat::unpackSensorPdo(kSensorKinds[k], master_.txBytes(static_cast<std::size_t>(slave)), p)) {
    ++counters_.malformed;
    last_missing_ |= bit;
    return;
  }
  SensorState& st = sensors_[static_cast<std::size_t>(k)];
  if (st.synced) {
    const std::uint16_t d = static_cast<std::uint16_t>(p.counter - st.last);
    if (d == 0 || d >= 0x8000u) {
      ++counters_.stale;
      last_missing_ |= bit;
      return;
    }
    counters_.lost += d - 1u;
  }
  st.synced = true;
  st.last = p.counter;
  const bool bad = (p.status & (ethercat::sensor_pdo_status::kFault | ethercat::sensor_pdo_status::kInvalid)) != 0;
  fault_bits_ = bad ? (fault_bits_ | bit) : (fault_bits_ & ~bit);
  if (p.status & ethercat::sensor_pdo_status::kInvalid) return;
  const Vec3 a(p.a[0], p.a[1], p.a[2]), b(p.b[0], p.b[1], p.b[2]);
  if (k == 0) {
    frame.imu.gyro = a;
    frame.imu.accel = b;
  } else {
    frame.foot[static_cast<std::size_t>(k - 1)].force = a;
    frame.foot[static_cast<std::size_t>(k - 1)].torque = b;
  }
}

void EthercatBus::unpack(SensorFrame& frame) noexcept {
  for (int i = 0; i < numActuators(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const ethercat::DriveFeedback fb = master_.feedback(k);
    const ActuatorChannel& ch = config_.drives[k].channel;
    frame.encoder_position[i] = ch.toActuatorPosition(fb.position);
    frame.encoder_velocity[i] = ch.toActuatorVelocity(fb.velocity);
    torque_[k] = ch.toActuatorTorque(fb.torque);
    statusword_[k] = fb.statusword;
    mode_display_[k] = fb.mode_display;
    const Cia402State s = ethercat::decodeStatusword(fb.statusword);
    const bool fault = s == Cia402State::kFault || s == Cia402State::kFaultReactionActive || fb.error_code != 0;
    fault_bits_ = fault ? (fault_bits_ | fault_bits::actuator(i)) : (fault_bits_ & ~fault_bits::actuator(i));
  }
  for (int k = 0; k < 3; ++k) unpackSensor(k, frame);
}

BusReadStatus EthercatBus::read(SensorFrame& frame) noexcept {
  if (!master_.isOpen()) return BusReadStatus::kNotOpen;
  const int n = numActuators();
  if (frame.encoder_position.size() != n || frame.encoder_velocity.size() != n) return BusReadStatus::kSizeMismatch;
  ++counters_.reads;
  if (!in_flight_) {
    // Nothing sent since the last read (first tick, or a failed write): send
    // the current outputs so there is a reply to wait for.
    if (master_.send() != BusStatus::kOk) ++counters_.send_failed;
  }
  in_flight_ = false;
  const BusStatus s = master_.receive(config_.read_timeout_us);
  last_missing_ = 0;
  bool got = false;
  switch (s) {
    case BusStatus::kOk:
      unpack(frame);
      got = true;
      break;
    case BusStatus::kWrongWkc: ++counters_.wrong_wkc; break;
    case BusStatus::kMalformed: ++counters_.malformed; break;
    case BusStatus::kStaleIndex: ++counters_.stale; break;
    default: break;
  }
  const std::uint32_t all_sensors = (config_.imu ? fault_bits::kImu : 0u) |
                                    (config_.foot_ft ? (fault_bits::kLeftFoot | fault_bits::kRightFoot) : 0u);
  if (!got) last_missing_ = (fault_bits::kActuatorMask >> (kMaxActuators - n)) | all_sensors;
  counters_.actuator_missing += static_cast<std::uint64_t>(popcount(last_missing_ & fault_bits::kActuatorMask));
  counters_.sensor_missing += static_cast<std::uint64_t>(popcount(last_missing_ & ~fault_bits::kActuatorMask));
  frame.sequence = ++sequence_;
  frame.time = static_cast<double>(udp::monotonicNs() - t0_ns_) * 1e-9;
  frame.fault_bits = fault_bits_;
  counters_.fault_reports += static_cast<std::uint64_t>(popcount(fault_bits_));
  if (!got) {
    ++counters_.read_no_data;
    return BusReadStatus::kNoData;
  }
  if (last_missing_ != 0) return BusReadStatus::kPartial;
  ++counters_.read_ok;
  return BusReadStatus::kOk;
}

}  // namespace bus
}  // namespace poise
