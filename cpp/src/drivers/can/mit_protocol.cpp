#include "poise/drivers/can/mit_protocol.hpp"

#include "poise/common/config_error.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace poise {
namespace can {
namespace {

constexpr std::uint32_t fullScale(int bits) { return (std::uint32_t{1} << bits) - 1u; }

// max > min, and the span max − min finite (the fixed-point scale divides by it).
void checkSpan(const char* min_name, double lo, const char* max_name, double hi) {
  requireConfig(hi > lo, "MitMotorLimits", max_name, hi, std::string("> ") + min_name + " (" + configValueText(lo) + ")");
  requireConfig(std::isfinite(hi - lo), "MitMotorLimits", max_name, hi,
                std::string("a finite span ") + max_name + " − " + min_name);
}

bool isAllOnes(const CanFrame& f) {
  for (int i = 0; i < 8; ++i) {
    if (f.data[i] != 0xFF) return false;
  }
  return true;
}

inline bool allFinite(const MitCommand& c) {
  return std::isfinite(c.position) && std::isfinite(c.velocity) && std::isfinite(c.kp) &&
         std::isfinite(c.kd) && std::isfinite(c.torque);
}

}  // namespace

void MitMotorLimits::validate() const {
  checkRanges("MitMotorLimits", *this);
  checkSpan("p_min", p_min, "p_max", p_max);
  checkSpan("v_min", v_min, "v_max", v_max);
  checkSpan("t_min", t_min, "t_max", t_max);
}

std::uint32_t mitFloatToUint(double x, double lo, double hi, int bits, bool* clamped) noexcept {
  const std::uint32_t full = fullScale(bits);
  bool c = false;
  // NaN compares false with everything: map it to lo (callers never pass it).
  if (!(x >= lo)) {
    c = true;
    x = lo;
  } else if (x > hi) {
    c = true;
    x = hi;
  }
  if (clamped != nullptr && c) *clamped = true;
  double y = std::floor((x - lo) * static_cast<double>(full) / (hi - lo) + 0.5);
  if (!(y >= 0.0)) y = 0.0;
  if (y > static_cast<double>(full)) y = static_cast<double>(full);
  return static_cast<std::uint32_t>(y);
}

double mitUintToFloat(std::uint32_t u, double lo, double hi, int bits) noexcept {
  const std::uint32_t full = fullScale(bits);
  if (u > full) u = full;
  const double f = static_cast<double>(u) / static_cast<double>(full);
  return lo * (1.0 - f) + hi * f;
}

const char* to_string(MitEncodeStatus s) noexcept {
  switch (s) {
    case MitEncodeStatus::kOk: return "ok";
    case MitEncodeStatus::kClamped: return "clamped";
    case MitEncodeStatus::kNonFinite: return "non_finite";
  }
  return "unknown";
}

const char* to_string(MitDecodeStatus s) noexcept {
  switch (s) {
    case MitDecodeStatus::kOk: return "ok";
    case MitDecodeStatus::kWrongDlc: return "wrong_dlc";
    case MitDecodeStatus::kWrongId: return "wrong_id";
    case MitDecodeStatus::kExtendedFrame: return "extended_frame";
    case MitDecodeStatus::kRemoteFrame: return "remote_frame";
    case MitDecodeStatus::kSpecialFrame: return "special_frame";
    case MitDecodeStatus::kInvalidFrame: return "invalid_frame";
  }
  return "unknown";
}

const char* to_string(MitSpecial s) noexcept {
  switch (s) {
    case MitSpecial::kNone: return "none";
    case MitSpecial::kEnterMotorMode: return "enter_motor_mode";
    case MitSpecial::kExitMotorMode: return "exit_motor_mode";
    case MitSpecial::kSetZero: return "set_zero";
  }
  return "unknown";
}

MitMotorCodec::MitMotorCodec(std::uint8_t motor_id, const MitMotorLimits& limits)
    : motor_id_(motor_id), limits_(limits) {
  limits_.validate();
}

double MitMotorCodec::positionStep() const noexcept {
  return (limits_.p_max - limits_.p_min) / fullScale(kPositionBits);
}
double MitMotorCodec::velocityStep() const noexcept {
  return (limits_.v_max - limits_.v_min) / fullScale(kVelocityBits);
}
double MitMotorCodec::kpStep() const noexcept { return limits_.kp_max / fullScale(kGainBits); }
double MitMotorCodec::kdStep() const noexcept { return limits_.kd_max / fullScale(kGainBits); }
double MitMotorCodec::torqueStep() const noexcept {
  return (limits_.t_max - limits_.t_min) / fullScale(kTorqueBits);
}

MitEncodeStatus MitMotorCodec::encodeCommand(const MitCommand& cmd, CanFrame& out) const noexcept {
  const MitMotorLimits& L = limits_;
  MitEncodeStatus status = MitEncodeStatus::kOk;
  MitCommand c = cmd;
  if (!allFinite(c)) {
    c = MitCommand{};  // zero gains, zero torque; p, v = 0 (clamped below, not reported)
    status = MitEncodeStatus::kNonFinite;
  }
  bool clamped = false;
  const std::uint32_t p = mitFloatToUint(c.position, L.p_min, L.p_max, kPositionBits, &clamped);
  const std::uint32_t v = mitFloatToUint(c.velocity, L.v_min, L.v_max, kVelocityBits, &clamped);
  const std::uint32_t kp = mitFloatToUint(c.kp, 0.0, L.kp_max, kGainBits, &clamped);
  const std::uint32_t kd = mitFloatToUint(c.kd, 0.0, L.kd_max, kGainBits, &clamped);
  std::uint32_t t = mitFloatToUint(c.torque, L.t_min, L.t_max, kTorqueBits, &clamped);
  // Never alias the special frames FF FF FF FF FF FF FF FC..FF.
  if (p == 0xFFFFu && v == 0xFFFu && kp == 0xFFFu && kd == 0xFFFu && t >= 0xFFCu) {
    t = 0xFFBu;
    clamped = true;
  }
  if (clamped && status == MitEncodeStatus::kOk) status = MitEncodeStatus::kClamped;

  out = CanFrame{};
  out.id = motor_id_;
  out.dlc = 8;
  out.data[0] = static_cast<std::uint8_t>(p >> 8);
  out.data[1] = static_cast<std::uint8_t>(p & 0xFFu);
  out.data[2] = static_cast<std::uint8_t>(v >> 4);
  out.data[3] = static_cast<std::uint8_t>(((v & 0xFu) << 4) | (kp >> 8));
  out.data[4] = static_cast<std::uint8_t>(kp & 0xFFu);
  out.data[5] = static_cast<std::uint8_t>(kd >> 4);
  out.data[6] = static_cast<std::uint8_t>(((kd & 0xFu) << 4) | (t >> 8));
  out.data[7] = static_cast<std::uint8_t>(t & 0xFFu);
  return status;
}

MitDecodeStatus MitMotorCodec::decodeReply(const CanFrame& f, MitReply& out) const noexcept {
  if (!f.valid()) return MitDecodeStatus::kInvalidFrame;
  if (f.extended) return MitDecodeStatus::kExtendedFrame;
  if (f.rtr) return MitDecodeStatus::kRemoteFrame;
  if (f.dlc != 6 && f.dlc != 8) return MitDecodeStatus::kWrongDlc;
  if (f.data[0] != motor_id_) return MitDecodeStatus::kWrongId;
  const MitMotorLimits& L = limits_;
  const std::uint32_t p = (std::uint32_t{f.data[1]} << 8) | f.data[2];
  const std::uint32_t v = (std::uint32_t{f.data[3]} << 4) | (f.data[4] >> 4);
  const std::uint32_t t = ((std::uint32_t{f.data[4]} & 0xFu) << 8) | f.data[5];
  out.motor_id = f.data[0];
  out.position = mitUintToFloat(p, L.p_min, L.p_max, kPositionBits);
  out.velocity = mitUintToFloat(v, L.v_min, L.v_max, kVelocityBits);
  out.torque = mitUintToFloat(t, L.t_min, L.t_max, kTorqueBits);
  out.has_status = f.dlc == 8;
  out.temperature = out.has_status ? f.data[6] : 0;
  out.error_code = out.has_status ? f.data[7] : 0;
  return MitDecodeStatus::kOk;
}

MitDecodeStatus MitMotorCodec::decodeCommand(const CanFrame& f, MitCommand& out) const noexcept {
  if (!f.valid()) return MitDecodeStatus::kInvalidFrame;
  if (f.extended) return MitDecodeStatus::kExtendedFrame;
  if (f.rtr) return MitDecodeStatus::kRemoteFrame;
  if (f.dlc != 8) return MitDecodeStatus::kWrongDlc;
  if (f.id != motor_id_) return MitDecodeStatus::kWrongId;
  if (classifySpecial(f) != MitSpecial::kNone) return MitDecodeStatus::kSpecialFrame;
  // FF×8 is the one remaining pattern of the special-frame space (FF×7 then
  // ≥ FC) that encodeCommand never produces: reserved, not "everything at its
  // maximum" (found by tests/fuzz/mit_command_fuzz).
  if (isAllOnes(f)) return MitDecodeStatus::kSpecialFrame;
  const MitMotorLimits& L = limits_;
  const std::uint32_t p = (std::uint32_t{f.data[0]} << 8) | f.data[1];
  const std::uint32_t v = (std::uint32_t{f.data[2]} << 4) | (f.data[3] >> 4);
  const std::uint32_t kp = ((std::uint32_t{f.data[3]} & 0xFu) << 8) | f.data[4];
  const std::uint32_t kd = (std::uint32_t{f.data[5]} << 4) | (f.data[6] >> 4);
  const std::uint32_t t = ((std::uint32_t{f.data[6]} & 0xFu) << 8) | f.data[7];
  out.position = mitUintToFloat(p, L.p_min, L.p_max, kPositionBits);
  out.velocity = mitUintToFloat(v, L.v_min, L.v_max, kVelocityBits);
  out.kp = mitUintToFloat(kp, 0.0, L.kp_max, kGainBits);
  out.kd = mitUintToFloat(kd, 0.0, L.kd_max, kGainBits);
  out.torque = mitUintToFloat(t, L.t_min, L.t_max, kTorqueBits);
  return MitDecodeStatus::kOk;
}

MitEncodeStatus MitMotorCodec::encodeReply(const MitReply& r, CanFrame& out,
                                           std::uint32_t can_id) const noexcept {
  const MitMotorLimits& L = limits_;
  MitEncodeStatus status = MitEncodeStatus::kOk;
  double pos = r.position, vel = r.velocity, tau = r.torque;
  if (!std::isfinite(pos) || !std::isfinite(vel) || !std::isfinite(tau)) {
    pos = vel = tau = 0.0;
    status = MitEncodeStatus::kNonFinite;
  }
  bool clamped = false;
  const std::uint32_t p = mitFloatToUint(pos, L.p_min, L.p_max, kPositionBits, &clamped);
  const std::uint32_t v = mitFloatToUint(vel, L.v_min, L.v_max, kVelocityBits, &clamped);
  const std::uint32_t t = mitFloatToUint(tau, L.t_min, L.t_max, kTorqueBits, &clamped);
  if (clamped && status == MitEncodeStatus::kOk) status = MitEncodeStatus::kClamped;
  out = CanFrame{};
  out.id = can_id & CanFrame::kMaxStandardId;
  out.dlc = r.has_status ? 8 : 6;
  out.data[0] = motor_id_;
  out.data[1] = static_cast<std::uint8_t>(p >> 8);
  out.data[2] = static_cast<std::uint8_t>(p & 0xFFu);
  out.data[3] = static_cast<std::uint8_t>(v >> 4);
  out.data[4] = static_cast<std::uint8_t>(((v & 0xFu) << 4) | (t >> 8));
  out.data[5] = static_cast<std::uint8_t>(t & 0xFFu);
  if (r.has_status) {
    out.data[6] = r.temperature;
    out.data[7] = r.error_code;
  }
  return status;
}

MitSpecial MitMotorCodec::classifySpecial(const CanFrame& f) noexcept {
  if (f.extended || f.rtr || f.dlc != 8) return MitSpecial::kNone;
  for (int i = 0; i < 7; ++i) {
    if (f.data[i] != 0xFF) return MitSpecial::kNone;
  }
  switch (f.data[7]) {
    case 0xFC: return MitSpecial::kEnterMotorMode;
    case 0xFD: return MitSpecial::kExitMotorMode;
    case 0xFE: return MitSpecial::kSetZero;
    default: return MitSpecial::kNone;
  }
}

CanFrame MitMotorCodec::specialFrame(std::uint8_t last) const noexcept {
  CanFrame f;
  f.id = motor_id_;
  f.dlc = 8;
  for (int i = 0; i < 7; ++i) f.data[i] = 0xFF;
  f.data[7] = last;
  return f;
}

}  // namespace can
}  // namespace poise
