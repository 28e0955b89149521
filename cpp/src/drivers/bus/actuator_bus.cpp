#include "poise/drivers/bus/actuator_bus.hpp"

#include "poise/common/config_error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace poise {
namespace bus {
const char* to_string(BusReadStatus s) noexcept {
  switch (s) {
    case BusReadStatus::kOk: return "ok";
    case BusReadStatus::kPartial: return "partial";
    case BusReadStatus::kNoData: return "no_data";
    case BusReadStatus::kSizeMismatch: return "size_mismatch";
    case BusReadStatus::kNotOpen: return "not_open";
  }
  return "unknown";
}

const char* to_string(BusWriteStatus s) noexcept {
  switch (s) {
    case BusWriteStatus::kOk: return "ok";
    case BusWriteStatus::kSanitized: return "sanitized";
    case BusWriteStatus::kSizeMismatch: return "size_mismatch";
    case BusWriteStatus::kSendFailed: return "send_failed";
    case BusWriteStatus::kNotOpen: return "not_open";
  }
  return "unknown";
}

void ActuatorChannel::validate(const std::string& owner) const {
  requireConfig(direction == 1.0 || direction == -1.0, owner, "direction", direction, "+1 or −1");
  checkRanges(owner, *this);
}

Setpoint dampingSetpoint(const ActuatorChannel& ch) noexcept {
  Setpoint s;
  s.kd = ch.damping_kd;
  return s;
}

SetpointFix motorSetpoint(const ActuatorChannel& ch, const ActuatorCommand& cmd, int i, Setpoint& out) noexcept {
  const double p = cmd.position[i], v = cmd.velocity[i], kp = cmd.kp[i], kd = cmd.kd[i], t = cmd.torque[i];
  if (!std::isfinite(p) || !std::isfinite(v) || !std::isfinite(kp) || !std::isfinite(kd) || !std::isfinite(t)) {
    out = dampingSetpoint(ch);
    return SetpointFix::kDamping;
  }
  SetpointFix fix = SetpointFix::kNone;
  const double tc = std::clamp(t, -ch.torque_limit, ch.torque_limit);
  if (tc != t || kp < 0.0 || kd < 0.0) fix = SetpointFix::kClamped;
  out.position = ch.toMotorPosition(p);
  out.velocity = ch.direction * v;
  out.kp = std::max(kp, 0.0);
  out.kd = std::max(kd, 0.0);
  out.torque = ch.direction * tc;
  return fix;
}

Setpoint toActuatorSetpoint(const ActuatorChannel& ch, const Setpoint& m) noexcept {
  Setpoint a;
  a.position = ch.toActuatorPosition(m.position);
  a.velocity = ch.toActuatorVelocity(m.velocity);
  a.kp = m.kp;
  a.kd = m.kd;
  a.torque = ch.toActuatorTorque(m.torque);
  return a;
}

bool commandSized(const ActuatorCommand& c, int n) noexcept {
  return c.torque.size() == n && c.position.size() == n && c.velocity.size() == n && c.kp.size() == n &&
         c.kd.size() == n;
}

SetpointFix ActuatorBus::safeSetpoint(const ActuatorChannel& ch, const ActuatorCommand& cmd, bool sized, int i,
                                      Setpoint& out) noexcept {
  if (!sized) {
    out = dampingSetpoint(ch);
    return SetpointFix::kDamping;
  }
  const SetpointFix fix = motorSetpoint(ch, cmd, i, out);
  if (fix == SetpointFix::kDamping) ++counters_.nan_commands;
  if (fix == SetpointFix::kClamped) ++counters_.clamped_commands;
  return fix;
}

}  // namespace bus
}  // namespace poise
