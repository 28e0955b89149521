// CanRobotEmulator — the DEVICE side of a CanMitBus: every motor of the motor
// map as a can::MitMotorEmulator and the sensor node producing the six sensor
// frames, behind one can::CanTransport (the virtual robot's end of CAN over
// UDP). It reads the same CanMitBusConfig as the master, so the motors report
// in their own coordinates (direction, zero offset) exactly as hardware would.
//
// poll(): takes every frame that arrived (waiting up to a timeout for the
// first), lets the addressed motor answer, and — once every motor has
// received a command since the last publication (one control tick) — appends
// the six sensor frames (one new sample, sequence +1). All answers of one
// poll() go out as one batch. Everything except the constructor is RT-safe.
//
// Deferred replies (the lockstep virtual robot, which answers with the state
// AFTER its physics step): receiveCommands() stores each motor's command
// without answering it and stops at the end of a control tick's command set;
// publishReplies() then answers every motor commanded since, with its present
// state, plus one sensor sample, in one batch. Use either poll() or the
// deferred pair on one instance.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "poise/common/robot_io.hpp"
#include "poise/drivers/bus/actuator_bus.hpp"
#include "poise/drivers/bus/can_mit_bus.hpp"
#include "poise/emulation/mit_motor_emulator.hpp"

namespace poise {
namespace bus {

struct CanRobotEmulatorCounters {
  std::uint64_t frames{0};          ///< frames taken from the transport
  std::uint64_t commands{0};        ///< regular MIT commands decoded
  std::uint64_t special{0};         ///< enter/exit motor mode, set zero
  std::uint64_t rejected{0};        ///< addressed to a motor but not decodable
  std::uint64_t unknown{0};         ///< for no motor
  std::uint64_t sensor_samples{0};  ///< sensor publications
  std::uint64_t send_failed{0};
};

/// What receiveCommands() ended on.
enum class CommandSet : std::uint8_t {
  kNone = 0,    ///< no command arrived (special frames may have been answered)
  kIncomplete,  ///< some motors commanded since the last publishReplies(), nothing more pending
  kComplete,    ///< every motor commanded since the last publishReplies()
  kRepeated,    ///< a motor's second command arrived before the set was complete
                ///< (a frame of this set was lost); it is kept for the next set
};

class CanRobotEmulator {
 public:
  /// Validates `config` (as CanMitBus). The transport must outlive this object.
  CanRobotEmulator(can::CanTransport& transport, const CanMitBusConfig& config);

  /// Handles the frames that arrived, waiting up to timeout_us [µs] for the
  /// first. Returns the number of frames handled. RT-safe.
  int poll(std::uint32_t timeout_us) noexcept;
  /// Sends one sensor sample now (six frames, or fewer if disabled). RT-safe.
  bool publishSensors() noexcept;

  /// Deferred mode: takes frames (waiting up to timeout_us [µs] for the
  /// first, then only what is pending) and stores each MIT command without
  /// answering; special frames are answered at once (one batch). Stops at a
  /// complete set, or before a command to a motor commanded by an EARLIER
  /// call (held, and handled first by the next call: the controller moved on,
  /// a frame of this set was lost); a second command within one call's burst
  /// of queued frames is a duplicate and replaces the first. RT-safe.
  CommandSet receiveCommands(std::uint32_t timeout_us) noexcept;
  /// Deferred mode: one reply per motor commanded since the last call (its
  /// present state, as set by setActuatorState), then one sensor sample, in
  /// one batch; clears the set. Returns the number of motor replies. RT-safe.
  int publishReplies() noexcept;
  /// Motors (bit i) commanded since the last complete set / publishReplies(). RT-safe.
  std::uint32_t commandedMask() const noexcept { return commanded_; }

  /// Actuator-space state of actuator i (θ [rad], θ̇ [rad/s], τ [N·m]); the
  /// motor reports it through its channel. RT-safe.
  void setActuatorState(int i, double position, double velocity, double torque) noexcept;
  /// MIT error byte of motor i (0 = no fault). RT-safe.
  void setMotorFault(int i, std::uint8_t error_code) noexcept;
  void setImu(const ImuSample& imu) noexcept { imu_ = imu; }
  void setFootWrench(int side, const FootWrenchSample& w) noexcept;
  /// FAULT bit on sensor frames: 0 IMU, 1 left F/T, 2 right F/T. RT-safe.
  void setSensorFault(int sensor, bool fault) noexcept;
  /// Stop / resume the sensor frames (a sensor stream that stops). RT-safe.
  void setSensorsEnabled(bool on) noexcept { sensors_enabled_ = on; }

  /// Last command of actuator i, in actuator space (quantized). RT-safe.
  Setpoint command(int i) const noexcept;
  /// Torque motor i applies at actuator state (θ, θ̇), actuator space. RT-safe.
  double appliedTorque(int i, double position, double velocity) const noexcept;
  const can::MitMotorEmulator& motor(int i) const { return motors_[static_cast<std::size_t>(i)]; }
  int numActuators() const noexcept { return static_cast<int>(motors_.size()); }
  const CanRobotEmulatorCounters& counters() const noexcept { return counters_; }

 private:
  void appendSensors() noexcept;
  bool flush() noexcept;
  /// Deferred mode: one frame → stored command / answered special. False if
  /// it commands a motor of `earlier` (commanded by an earlier call) again
  /// (not handled: it opens the next set).
  bool takeDeferred(const can::CanFrame& f, std::uint32_t earlier) noexcept;

  can::CanTransport& transport_;
  CanMitBusConfig config_;
  std::vector<can::MitMotorEmulator> motors_;
  std::array<std::int16_t, 256> motor_of_id_{};
  std::vector<can::CanFrame> out_;  // capacity motors + 6, fixed
  std::size_t out_count_{0};
  std::uint32_t commanded_{0};
  std::uint32_t all_motors_{0};
  ImuSample imu_{};
  std::array<FootWrenchSample, 2> foot_{};
  std::array<bool, 3> sensor_fault_{};
  bool sensors_enabled_{true};
  std::uint8_t sensor_seq_{0};
  can::CanFrame held_{};  // deferred mode: a next-set command taken too early
  bool has_held_{false};
  CanRobotEmulatorCounters counters_;
};

}  // namespace bus
}  // namespace poise
