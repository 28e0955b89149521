#include "poise/emulation/ethercat_robot_emulator.hpp"

#include <cmath>

#include "poise/drivers/ethercat/sensor_pdo.hpp"

namespace poise {
namespace bus {
namespace {

ethercat::EthercatUdpSlaveConfig segmentConfig(const EthercatBusConfig& c, std::uint16_t port,
                                               const std::string& address) {
  c.validate();
  ethercat::EthercatUdpSlaveConfig s;
  s.bind_address = address;
  s.bind_port = port;
  s.logical_address = c.logical_address;
  s.slaves = c.slaves();
  return s;
}

}  // namespace

EthercatRobotEmulator::EthercatRobotEmulator(const EthercatBusConfig& config, std::uint16_t bind_port,
                                             const std::string& bind_address,
                                             const ethercat::Cia402DriveConfig& drive)
    : config_(config),
      segment_(segmentConfig(config, bind_port, bind_address)),
      drives_(config.drives.size(), ethercat::Cia402Drive(drive)),
      state_(config.drives.size()),
      command_(config.drives.size()) {}

void EthercatRobotEmulator::open() {
  segment_.open();
  refreshTx();
}

void EthercatRobotEmulator::setActuatorState(int i, double position, double velocity, double torque) {
  if (i < 0 || i >= numActuators()) return;
  const ActuatorChannel& ch = config_.drives[static_cast<std::size_t>(i)].channel;
  state_[static_cast<std::size_t>(i)] = {ch.toMotorPosition(position), ch.direction * velocity, ch.direction * torque};
}

void EthercatRobotEmulator::raiseFault(int i, std::uint16_t code) {
  if (i >= 0 && i < numActuators()) drives_[static_cast<std::size_t>(i)].raiseFault(code);
}

void EthercatRobotEmulator::setFootWrench(int side, const FootWrenchSample& w) {
  if (side == 0 || side == 1) foot_[static_cast<std::size_t>(side)] = w;
}

void EthercatRobotEmulator::setSensorFault(int sensor, bool fault) {
  if (sensor >= 0 && sensor < 3) sensor_fault_[static_cast<std::size_t>(sensor)] = fault;
}

void EthercatRobotEmulator::refreshTx() {
  for (std::size_t i = 0; i < drives_.size(); ++i) {
    ethercat::DriveFeedback f;
    f.statusword = drives_[i].statusword();
    f.mode_display = drives_[i].modeDisplay();
    f.position = state_[i].position;
    f.velocity = state_[i].velocity;
    f.torque = state_[i].torque;
    f.error_code = drives_[i].errorCode();
    segment_.setTx(i, config_.drives[i].scaling.toTx(f));
  }
  std::size_t slave = drives_.size();
  auto put = [&](int k, ethercat::SensorKind kind, const Vec3& a, const Vec3& b) {
    ethercat::SensorPdo p;
    p.a = {a.x(), a.y(), a.z()};
    p.b = {b.x(), b.y(), b.z()};
    p.counter = counter_[static_cast<std::size_t>(k)];
    p.status = sensor_fault_[static_cast<std::size_t>(k)] ? ethercat::sensor_pdo_status::kFault : 0;
    std::uint8_t bytes[ethercat::kSensorPdoBytes];
    ethercat::packSensorPdo(kind, p, bytes);
    segment_.setTxBytes(slave++, bytes, sizeof bytes);
  };
  if (config_.imu) put(0, ethercat::SensorKind::kImu, imu_.gyro, imu_.accel);
  if (config_.foot_ft) {
    put(1, ethercat::SensorKind::kFootWrench, foot_[0].force, foot_[0].torque);
    put(2, ethercat::SensorKind::kFootWrench, foot_[1].force, foot_[1].torque);
  }
}

void EthercatRobotEmulator::takeOutputs() {
  for (std::size_t i = 0; i < drives_.size(); ++i) {
    const ethercat::RxPdo& rx = segment_.rx(i);
    drives_[i].update(rx.controlword, rx.mode_of_operation);
    command_[i] = config_.drives[i].scaling.fromRx(rx, config_.drives[i].mapping);
  }
}

ethercat::SegmentStatus EthercatRobotEmulator::poll(std::uint32_t timeout_us) {
  refreshTx();
  const ethercat::SegmentStatus s = segment_.poll(timeout_us);
  if (s != ethercat::SegmentStatus::kOk) return s;
  takeOutputs();
  if (sensors_enabled_)
    for (std::uint16_t& c : counter_) ++c;
  return s;
}

ethercat::SegmentStatus EthercatRobotEmulator::receive(std::uint32_t timeout_us) {
  const ethercat::SegmentStatus s = segment_.receive(timeout_us);
  if (s == ethercat::SegmentStatus::kOk) takeOutputs();
  return s;
}

ethercat::SegmentStatus EthercatRobotEmulator::receiveFrame(const std::uint8_t* data, std::size_t bytes) {
  const ethercat::SegmentStatus s = segment_.receiveFrame(data, bytes);
  if (s == ethercat::SegmentStatus::kOk) takeOutputs();
  return s;
}

ethercat::SegmentStatus EthercatRobotEmulator::publish() {
  if (!segment_.replyPending()) return ethercat::SegmentStatus::kNoFrame;
  if (sensors_enabled_)
    for (std::uint16_t& c : counter_) ++c;
  refreshTx();
  return segment_.reply();
}

bool EthercatRobotEmulator::allFollowSetpoints() const {
  for (const ethercat::Cia402Drive& d : drives_)
    if (!d.followsSetpoints()) return false;
  return true;
}

Setpoint EthercatRobotEmulator::command(int i) const {
  if (i < 0 || i >= numActuators()) return Setpoint{};
  const auto k = static_cast<std::size_t>(i);
  const ethercat::DriveCommand& c = command_[k];
  return toActuatorSetpoint(config_.drives[k].channel,
                            Setpoint{c.position, c.velocity, c.kp, c.kd, c.torque + c.torque_offset});
}

double EthercatRobotEmulator::appliedTorque(int i, double position, double velocity) const {
  if (i < 0 || i >= numActuators()) return 0.0;
  const auto k = static_cast<std::size_t>(i);
  if (!drives_[k].followsSetpoints()) return 0.0;
  const ActuatorChannel& ch = config_.drives[k].channel;
  const ethercat::DriveCommand& c = command_[k];
  const double q = ch.toMotorPosition(position), qd = ch.direction * velocity;
  const double tau = c.kp * (c.position - q) + c.kd * (c.velocity - qd) + c.torque + c.torque_offset;
  return std::isfinite(tau) ? ch.direction * tau : 0.0;
}

}  // namespace bus
}  // namespace poise
