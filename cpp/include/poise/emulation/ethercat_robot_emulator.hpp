// EthercatRobotEmulator — the DEVICE side of an EthercatBus: an
// EthercatUdpSlaveSegment with one emulated CiA 402 drive (Cia402Drive) per
// actuator and the IMU / F/T sensor slaves (sensor_pdo.hpp), built from the
// same EthercatBusConfig as the master (same slave order and PDO layout).
//
// poll(): writes the present state into the TxPDOs, processes one frame
// (waiting up to a timeout), then steps every drive's state machine with the
// controlword it just received and stores its set-point. Statuswords thus
// reach the master one frame after the controlword that caused them, like a
// drive latching its inputs. A sensor's sample counter advances once per
// processed frame while its stream is enabled.
// Deferred reply (the lockstep virtual robot): receive() processes a frame
// (drives step their state machines and store their set-points) but keeps the
// reply; publish() advances the sensor counters, writes the present state
// (set after the physics step) and sends it — the statusword then answers the
// controlword of the same frame. Use either poll() or the deferred pair.
// Everything except the constructor and open() is RT-safe.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "poise/common/robot_io.hpp"
#include "poise/drivers/bus/actuator_bus.hpp"
#include "poise/drivers/bus/ethercat_bus.hpp"
#include "poise/drivers/ethercat/cia402.hpp"
#include "poise/drivers/ethercat/ethercat_udp.hpp"

namespace poise {
namespace bus {

class EthercatRobotEmulator {
 public:
  /// Validates `config` (as EthercatBus); the segment binds bind_address:bind_port
  /// (0 = ephemeral, see port()).
  EthercatRobotEmulator(const EthercatBusConfig& config, std::uint16_t bind_port = 0,
                        const std::string& bind_address = "127.0.0.1",
                        const ethercat::Cia402DriveConfig& drive = {});

  /// Binds the segment's socket (throws as EthercatUdpSlaveSegment::open). Not RT-safe.
  void open();
  void close() { segment_.close(); }
  std::uint16_t port() const { return segment_.localPort(); }

  /// Processes at most one frame, waiting up to timeout_us [µs]. RT-safe.
  ethercat::SegmentStatus poll(std::uint32_t timeout_us);
  /// Deferred reply: takes at most one frame (waiting up to timeout_us [µs]);
  /// on kOk the drives have taken its controlwords and set-points and a
  /// publish() is due. RT-safe.
  ethercat::SegmentStatus receive(std::uint32_t timeout_us);
  /// Deferred reply, from memory (a frame a fault hook delivers late). RT-safe.
  ethercat::SegmentStatus receiveFrame(const std::uint8_t* data, std::size_t bytes);
  /// Deferred reply: new sensor sample (if enabled), present state into the
  /// TxPDOs, the kept frame sent back. RT-safe.
  ethercat::SegmentStatus publish();
  /// Every drive in Operation enabled (following its set-points). RT-safe.
  bool allFollowSetpoints() const;

  void setActuatorState(int i, double position, double velocity, double torque);
  /// Drive i faults (CiA 402 transition 13) with error code `code` (0x603F). RT-safe.
  void raiseFault(int i, std::uint16_t code);
  void setImu(const ImuSample& imu) { imu_ = imu; }
  void setFootWrench(int side, const FootWrenchSample& w);
  /// FAULT bit of sensor 0 IMU, 1 left F/T, 2 right F/T. RT-safe.
  void setSensorFault(int sensor, bool fault);
  /// Freeze (false) or resume the sample counters: a sensor stream that stops.
  void setSensorsEnabled(bool on) { sensors_enabled_ = on; }

  /// Last set-point received by drive i, actuator space. RT-safe.
  Setpoint command(int i) const;
  /// Torque drive i applies at actuator state (θ, θ̇) [N·m], actuator space:
  /// the PD + feed-forward law while Operation enabled, else 0. RT-safe.
  double appliedTorque(int i, double position, double velocity) const;
  const ethercat::Cia402Drive& drive(int i) const { return drives_[static_cast<std::size_t>(i)]; }
  const ethercat::EthercatUdpSlaveSegment& segment() const { return segment_; }
  ethercat::EthercatUdpSlaveSegment& segment() { return segment_; }
  int numActuators() const { return static_cast<int>(drives_.size()); }

 private:
  struct MotorState {
    double position{0.0}, velocity{0.0}, torque{0.0};  // motor coordinates
  };
  void refreshTx();
  void takeOutputs();  // drives: controlword → state machine, RxPDO → set-point

  EthercatBusConfig config_;
  ethercat::EthercatUdpSlaveSegment segment_;
  std::vector<ethercat::Cia402Drive> drives_;
  std::vector<MotorState> state_;
  std::vector<ethercat::DriveCommand> command_;
  ImuSample imu_{};
  std::array<FootWrenchSample, 2> foot_{};
  std::array<bool, 3> sensor_fault_{};
  std::array<std::uint16_t, 3> counter_{};
  bool sensors_enabled_{true};
};

}  // namespace bus
}  // namespace poise
