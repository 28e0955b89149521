// MitMotorEmulator — the MOTOR side of the MIT-mode protocol (mit_protocol.hpp),
// for the virtual robot and loopback tests: decodes the host's command and
// special frames addressed to one motor, answers each with a reply frame
// built from the motor state the simulator sets, and reports its fault code
// in the reply's error byte (dlc 8, CubeMars AK style).
//
// Behaviour modelled on common firmware: the motor starts in rest mode
// (applies no torque); "enter motor mode" enables it, "exit motor mode"
// disables it, "set zero" makes the present position the new zero. Every
// accepted frame (command or special) is answered, also in rest mode. While
// the fault code is non-zero the motor applies no torque.
//
// Everything except the constructor is RT-safe (no allocation, no exception).
#pragma once

#include <cstdint>

#include "poise/drivers/can/can_frame.hpp"
#include "poise/drivers/can/mit_protocol.hpp"

namespace poise {
namespace can {

enum class MitEmulatorEvent : std::uint8_t {
  kIgnored = 0,     ///< not addressed to this motor (CAN id ≠ motor id): no reply
  kRejected,        ///< addressed to it but not decodable (dlc, RTR, extended): no reply, counted
  kCommand,         ///< a regular command, stored; replied
  kEnterMotorMode,  ///< replied
  kExitMotorMode,   ///< replied
  kSetZero,         ///< replied
};
const char* to_string(MitEmulatorEvent e) noexcept;

class MitMotorEmulator {
 public:
  /// `reply_can_id`: the CAN id of the replies (the host id, often 0).
  /// Throws std::invalid_argument for bad limits (MitMotorLimits::validate).
  MitMotorEmulator(std::uint8_t motor_id, const MitMotorLimits& limits, std::uint32_t reply_can_id = 0);

  /// Handles one frame from the host; writes `reply` when the event is
  /// answered (kCommand and the three special frames). RT-safe.
  MitEmulatorEvent handle(const CanFrame& frame, CanFrame& reply) noexcept;

  /// The motor's true state in ITS coordinates (before the set-zero offset):
  /// position [rad], velocity [rad/s], torque [N·m]. RT-safe.
  void setState(double position, double velocity, double torque) noexcept;
  /// Error byte of the replies (0 = none; CubeMars codes 1–7). RT-safe.
  void setFault(std::uint8_t error_code) noexcept { error_code_ = error_code; }
  void setTemperature(std::uint8_t celsius) noexcept { temperature_ = celsius; }

  std::uint8_t motorId() const noexcept { return codec_.motorId(); }
  const MitMotorCodec& codec() const noexcept { return codec_; }
  bool motorMode() const noexcept { return motor_mode_; }
  std::uint8_t fault() const noexcept { return error_code_; }
  /// The last decoded command (quantized, SI); zero before the first.
  const MitCommand& command() const noexcept { return command_; }
  /// Position reported to the host: state position − zero offset [rad].
  double reportedPosition() const noexcept { return position_ - zero_offset_; }
  /// State position at the last "set zero" [rad] (0 before). RT-safe.
  double zeroOffset() const noexcept { return zero_offset_; }
  std::uint64_t commandCount() const noexcept { return commands_; }
  std::uint64_t rejectedCount() const noexcept { return rejected_; }

  /// A reply frame with the present state (what handle() answers), for
  /// callers that answer later than handle() (the lockstep virtual robot
  /// replies after its physics step). RT-safe.
  void reply(CanFrame& out) const noexcept { makeReply(out); }

  /// The torque the motor applies at its (reported) position q [rad] and
  /// velocity qd [rad/s]: kp·(p − q) + kd·(v − qd) + t of the last command,
  /// clamped to [t_min, t_max]; 0 in rest mode or while faulted. RT-safe.
  double appliedTorque(double q, double qd) const noexcept;

 private:
  void makeReply(CanFrame& reply) const noexcept;

  MitMotorCodec codec_;
  std::uint32_t reply_can_id_;
  MitCommand command_{};
  double position_{0.0}, velocity_{0.0}, torque_{0.0};
  double zero_offset_{0.0};
  std::uint8_t error_code_{0};
  std::uint8_t temperature_{25};
  bool motor_mode_{false};
  std::uint64_t commands_{0};
  std::uint64_t rejected_{0};
};

}  // namespace can
}  // namespace poise
