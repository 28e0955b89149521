// EthercatBus — ActuatorBus over the EtherCAT-style EthercatUdpMaster: one
// CiA 402 drive per actuator (cia402.hpp, PDO mapping of pdo_mapping.hpp),
// then the sensor slaves (sensor_pdo.hpp): IMU, left foot F/T, right foot F/T.
//
// Slave order on the bus: drives 0..n−1 (actuator order), then the IMU, the
// left and the right F/T sensor (those enabled). The process image is
// exchanged once per tick in one LRW frame; the working counter must equal
// 3 per drive + 2 per sensor slave.
//
// Per tick: read() waits (read_timeout_us at most) for the reply to the frame
// sent by the previous write() (or sends the current outputs first if none is
// in flight, e.g. on the first tick), then unpacks drive feedback and sensor
// samples. write() runs each drive's Cia402Master on its latest statusword —
// the enable sequence (shutdown → switch on → enable operation) and, on a
// fault, a fault reset as a rising edge of bit 7 — packs the sanitized
// set-point (safety contract of actuator_bus.hpp) and sends the frame.
// Sensor samples whose counter did not advance are stale (counted); a counter
// jump of d > 1 counts d − 1 lost samples.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "poise/drivers/bus/actuator_bus.hpp"
#include "poise/drivers/ethercat/cia402.hpp"
#include "poise/drivers/ethercat/ethercat_udp.hpp"
#include "poise/drivers/ethercat/pdo_mapping.hpp"
#include "poise/drivers/ethercat/sensor_pdo.hpp"

namespace poise {
namespace bus {

struct EthercatDriveConfig {
  ethercat::DriveScaling scaling{};
  ethercat::PdoMapping mapping{};  ///< the standard cyclic mapping by default
  ActuatorChannel channel{};

  /// The configurable fields (the PDO mapping is the standard one, or the caller's).
  template <class V>
  static void fields(V& v) {
    using C = EthercatDriveConfig;
    v("scaling", &C::scaling, field::any(), "", "the drive's SI ↔ wire-unit factors");
    v("channel", &C::channel, field::any(), "", "direction, zero offset, torque limit, damping");
  }
};

struct EthercatBusConfig {
  std::string bind_address{"127.0.0.1"};
  std::uint16_t bind_port{0};  ///< 0 = ephemeral
  std::string slave_address{"127.0.0.1"};
  std::uint16_t slave_port{ethercat::kEthercatUdpPort};
  std::uint32_t logical_address{0x00010000};
  std::vector<EthercatDriveConfig> drives;  ///< 1..kMaxActuators, actuator order
  bool imu{true};
  bool foot_ft{true};
  std::uint32_t read_timeout_us{500};  ///< [µs]
  ethercat::OperationMode mode{ethercat::OperationMode::kCyclicSyncTorque};
  ethercat::Cia402MasterConfig cia402{};
  /// > 0: open() counts the slaves with a BRD (waiting this long [µs]) and
  /// throws unless every configured slave answers.
  std::uint32_t open_check_timeout_us{0};

  /// Throws std::invalid_argument naming the field ("EthercatBusConfig.drives[2].mapping:
  /// ... not mapped") for an empty or too long drive list, a mapping without
  /// the objects the bus needs (controlword, mode, a target torque, statusword,
  /// mode display, position and velocity actual), bad scaling/channel, an
  /// unsupported mode or a timeout above 1 s. Not RT-safe.
  void validate() const;
  /// The slave list in bus order (see the file comment). Not RT-safe.
  std::vector<ethercat::EthercatSlaveConfig> slaves() const;
  int sensorSlaveCount() const { return (imu ? 1 : 0) + (foot_ft ? 2 : 0); }

  template <class V>
  static void fields(V& v) {
    using C = EthercatBusConfig;
    v("bind_address", &C::bind_address, field::any(), "", "the master's address, a dotted quad");
    v("bind_port", &C::bind_port, field::any(), "", "the master's port; 0: ephemeral");
    v("slave_address", &C::slave_address, field::any(), "", "the slaves' (the robot's) address");
    v("slave_port", &C::slave_port, field::any(), "", "their port (the EtherCAT-over-UDP port 0x88A4 by default)");
    v("logical_address", &C::logical_address, field::any(), "", "the first logical address of the process image");
    v("drives", &C::drives, field::any(), "", "one per actuator, in actuator (bus) order");
    v("imu", &C::imu, field::any(), "", "an IMU slave after the drives");
    v("foot_ft", &C::foot_ft, field::any(), "", "two F/T slaves (left, right) after it");
    v("read_timeout_us", &C::read_timeout_us, field::in(0, 1000000, "≤ 1000000 µs"), "µs", "read() waits at most this long");
    v("mode", &C::mode, field::any(), "", "the drives' cyclic mode (torque, position or velocity)");
    v("cia402", &C::cia402, field::any(), "", "the CiA 402 state machine's master side");
    v("open_check_timeout_us", &C::open_check_timeout_us, field::any(), "µs",
      "> 0: open() counts the slaves (a BRD waiting this long) and fails unless all answer");
  }
};

class EthercatBus final : public ActuatorBus {
 public:
  /// Validates `config` and builds the master. Not RT-safe.
  explicit EthercatBus(EthercatBusConfig config);
  ~EthercatBus() override;

  /// Opens the master's socket (std::invalid_argument / std::runtime_error
  /// naming EthercatUdpMasterConfig fields), optionally checks the slave
  /// count, and targets Operation enabled on every drive.
  void open() override;
  BusReadStatus read(SensorFrame& frame) noexcept override;
  BusWriteStatus write(const ActuatorCommand& command) noexcept override;
  /// Sends one frame with "disable voltage" and zero set-points, then closes the socket.
  void close() noexcept override;
  bool isOpen() const noexcept override { return master_.isOpen(); }
  int numActuators() const noexcept override { return static_cast<int>(config_.drives.size()); }
  const char* name() const noexcept override { return "ethercat"; }

  /// Every drive in Operation enabled and in the configured mode. RT-safe.
  bool allEnabled() const noexcept;
  bool devicesEnabled() const noexcept override { return allEnabled(); }
  /// CiA 402 state of drive i from its last statusword. RT-safe.
  ethercat::Cia402State driveState(int i) const noexcept;
  /// Fault resets sent to drive i so far. RT-safe.
  std::uint32_t faultResets(int i) const noexcept;
  double measuredTorque(int i) const noexcept;
  const ethercat::EthercatUdpMaster& master() const noexcept { return master_; }
  const EthercatBusConfig& config() const noexcept { return config_; }

 private:
  struct SensorState {
    bool synced{false};
    std::uint16_t last{0};
  };
  void unpack(SensorFrame& frame) noexcept;
  void unpackSensor(int k, SensorFrame& frame) noexcept;

  EthercatBusConfig config_;
  ethercat::EthercatUdpMaster master_;
  std::vector<ethercat::Cia402Master> cia_;
  std::vector<std::uint16_t> statusword_;
  std::vector<std::int8_t> mode_display_;
  std::vector<double> torque_;
  std::array<SensorState, 3> sensors_{};
  std::array<int, 3> sensor_slave_{{-1, -1, -1}};  // IMU, left, right → slave index
  std::uint32_t fault_bits_{0};
  std::uint64_t sequence_{0};
  std::int64_t t0_ns_{0};
  bool in_flight_{false};
};

}  // namespace bus
}  // namespace poise
