#include "poise/emulation/mit_motor_emulator.hpp"

#include <algorithm>
#include <cmath>

namespace poise {
namespace can {

const char* to_string(MitEmulatorEvent e) noexcept {
  switch (e) {
    case MitEmulatorEvent::kIgnored: return "ignored";
    case MitEmulatorEvent::kRejected: return "rejected";
    case MitEmulatorEvent::kCommand: return "command";
    case MitEmulatorEvent::kEnterMotorMode: return "enter_motor_mode";
    case MitEmulatorEvent::kExitMotorMode: return "exit_motor_mode";
    case MitEmulatorEvent::kSetZero: return "set_zero";
  }
  return "unknown";
}

MitMotorEmulator::MitMotorEmulator(std::uint8_t motor_id, const MitMotorLimits& limits, std::uint32_t reply_can_id)
    : codec_(motor_id, limits), reply_can_id_(reply_can_id & CanFrame::kMaxStandardId) {}

void MitMotorEmulator::setState(double position, double velocity, double torque) noexcept {
  position_ = position;
  velocity_ = velocity;
  torque_ = torque;
}

void MitMotorEmulator::makeReply(CanFrame& reply) const noexcept {
  MitReply r;
  r.position = reportedPosition();
  r.velocity = velocity_;
  r.torque = torque_;
  r.has_status = true;
  r.temperature = temperature_;
  r.error_code = error_code_;
  codec_.encodeReply(r, reply, reply_can_id_);
}

MitEmulatorEvent MitMotorEmulator::handle(const CanFrame& frame, CanFrame& reply) noexcept {
  if (frame.id != codec_.motorId() || frame.extended) {
    if (frame.extended && frame.id == codec_.motorId()) {
      ++rejected_;
      return MitEmulatorEvent::kRejected;
    }
    return MitEmulatorEvent::kIgnored;
  }
  MitEmulatorEvent event = MitEmulatorEvent::kCommand;
  switch (MitMotorCodec::classifySpecial(frame)) {
    case MitSpecial::kEnterMotorMode:
      motor_mode_ = true;
      event = MitEmulatorEvent::kEnterMotorMode;
      break;
    case MitSpecial::kExitMotorMode:
      motor_mode_ = false;
      event = MitEmulatorEvent::kExitMotorMode;
      break;
    case MitSpecial::kSetZero:
      zero_offset_ = position_;
      event = MitEmulatorEvent::kSetZero;
      break;
    case MitSpecial::kNone: {
      MitCommand c;
      if (codec_.decodeCommand(frame, c) != MitDecodeStatus::kOk) {
        ++rejected_;
        return MitEmulatorEvent::kRejected;
      }
      command_ = c;
      ++commands_;
      break;
    }
  }
  makeReply(reply);
  return event;
}

double MitMotorEmulator::appliedTorque(double q, double qd) const noexcept {
  if (!motor_mode_ || error_code_ != 0) return 0.0;
  const MitCommand& c = command_;
  const double tau = c.kp * (c.position - q) + c.kd * (c.velocity - qd) + c.torque;
  if (!std::isfinite(tau)) return 0.0;
  const MitMotorLimits& L = codec_.limits();
  return std::clamp(tau, L.t_min, L.t_max);
}

}  // namespace can
}  // namespace poise
