// MIT-mode actuator protocol ("MIT Cheetah / mini-cheetah" motor protocol, also
// spoken by CubeMars/T-Motor AK actuators in MIT mode and many humanoid QDD
// actuators). Pure byte packing: no socket, no allocation, no exception after
// construction.
//
// Fixed point (unsigned, per-motor range [lo, hi], b bits, full = 2^b − 1):
//   encode  u = round((clamp(x, lo, hi) − lo) · full / (hi − lo))
//   decode  x = lo·(1 − u/full) + hi·(u/full)      (exact at u = 0 and u = full)
// so |decode(encode(x)) − clamp(x)| ≤ step/2, step = (hi − lo)/full.
//
// Command frame (host → motor), standard CAN id = motor id, dlc 8, big-endian
// bit fields (p 16 bit, v 12, kp 12, kd 12, t 12 — 64 bits in total):
//   byte 0  p[15:8]
//   byte 1  p[7:0]
//   byte 2  v[11:4]
//   byte 3  v[3:0]  << 4 | kp[11:8]
//   byte 4  kp[7:0]
//   byte 5  kd[11:4]
//   byte 6  kd[3:0] << 4 | t[11:8]
//   byte 7  t[7:0]
// The motor applies τ = kp·(p − q) + kd·(v − q̇) + t.
//
// Reply frame (motor → host), dlc 6 (mini-cheetah) or 8 (CubeMars AK style);
// the reply's CAN id is firmware-specific (often the host/master id) and is not
// checked — the motor id is byte 0:
//   byte 0  motor id
//   byte 1  p[15:8]
//   byte 2  p[7:0]
//   byte 3  v[11:4]
//   byte 4  v[3:0] << 4 | t[11:8]      (t = torque, scaled over [t_min, t_max])
//   byte 5  t[7:0]
//   byte 6  temperature (raw byte, firmware-defined; CubeMars: °C)   — dlc 8 only
//   byte 7  error/status code (raw byte; CubeMars: 0 none, 1 over-temperature,
//           2 over-current, 3 over-voltage, 4 under-voltage, 5 encoder fault,
//           6 MOSFET over-temperature, 7 motor locked)               — dlc 8 only
//
// Special frames (dlc 8, CAN id = motor id):
//   enter motor mode  FF FF FF FF FF FF FF FC
//   exit motor mode   FF FF FF FF FF FF FF FD
//   set zero position FF FF FF FF FF FF FF FE
// A regular command whose bytes 0..6 are all FF (p, v, kp, kd at their maxima)
// and whose t code is ≥ 0xFFC would alias a special frame (or the all-FF
// pattern); encodeCommand lowers t to 0xFFB in that case (≤ 4 steps) and
// reports kClamped, so a command can never be mistaken for a mode change;
// decodeCommand accordingly rejects FF×8 (kSpecialFrame, reserved) instead of
// reading it as every field at its maximum.
#pragma once

#include <cstdint>

#include "poise/common/fields.hpp"
#include "poise/drivers/can/can_frame.hpp"

namespace poise {
namespace can {

/// Per-motor ranges of the fixed-point fields. Validated at configure time.
/// Defaults: the mini-cheetah motor's (12.5 rad, 65 rad/s, kp 500, kd 5, 18 N·m).
struct MitMotorLimits {
  double p_min{-12.5}, p_max{12.5};  ///< position range [rad]
  double v_min{-65.0}, v_max{65.0};  ///< velocity range [rad/s]
  double kp_max{500.0};              ///< stiffness range [0, kp_max] [N·m/rad]
  double kd_max{5.0};                ///< damping range [0, kd_max] [N·m·s/rad]
  double t_min{-18.0}, t_max{18.0};  ///< feed-forward and measured torque range [N·m]

  /// Throws std::invalid_argument "MitMotorLimits.<field> = <value>: expected …"
  /// unless every value is finite, each max > its min (kp_max, kd_max > 0) and
  /// each span max − min is finite. Not RT-safe (configure time).
  void validate() const;

  template <class V>
  static void fields(V& v) {
    using C = MitMotorLimits;
    v("p_min", &C::p_min, field::finite(), "rad", "the position range's lower end (the motor's fixed-point scale)");
    v("p_max", &C::p_max, field::finite(), "rad", "its upper end; > p_min");
    v("v_min", &C::v_min, field::finite(), "rad/s", "the velocity range's lower end");
    v("v_max", &C::v_max, field::finite(), "rad/s", "its upper end; > v_min");
    v("kp_max", &C::kp_max, field::positive(), "N·m/rad", "the stiffness range is [0, kp_max]");
    v("kd_max", &C::kd_max, field::positive(), "N·m·s/rad", "the damping range is [0, kd_max]");
    v("t_min", &C::t_min, field::finite(), "N·m", "the feed-forward and measured torque range's lower end");
    v("t_max", &C::t_max, field::finite(), "N·m", "its upper end; > t_min");
  }
};

/// A command in SI units (before quantization).
struct MitCommand {
  double position{0.0};  ///< p_des [rad]
  double velocity{0.0};  ///< v_des [rad/s]
  double kp{0.0};        ///< [N·m/rad]
  double kd{0.0};        ///< [N·m·s/rad]
  double torque{0.0};    ///< feed-forward t_ff [N·m]
};

/// A decoded reply in SI units. Always finite after a successful decode.
struct MitReply {
  std::uint8_t motor_id{0};
  double position{0.0};  ///< [rad]
  double velocity{0.0};  ///< [rad/s]
  double torque{0.0};    ///< [N·m] (or current, if the firmware scales it so)
  bool has_status{false};       ///< true for an 8-byte reply (the next two fields are valid)
  std::uint8_t temperature{0};  ///< raw byte 6
  std::uint8_t error_code{0};   ///< raw byte 7
};

/// Outcome of an encode. Never thrown.
enum class MitEncodeStatus : std::uint8_t {
  kOk = 0,
  kClamped,    ///< a field was outside its range and was clamped (or t lowered to
               ///< avoid the special-frame pattern); the frame is valid
  kNonFinite,  ///< a field was NaN/±inf: the safe command was encoded instead
               ///< (kp = kd = 0, t = 0, p and v = 0 clamped to their ranges)
};

/// Outcome of a decode. Never thrown; the output is unchanged unless kOk.
enum class MitDecodeStatus : std::uint8_t {
  kOk = 0,
  kWrongDlc,       ///< reply: dlc not 6 or 8; command: dlc not 8
  kWrongId,        ///< reply: byte 0 ≠ motor id; command: CAN id ≠ motor id
  kExtendedFrame,  ///< the protocol uses 11-bit ids only
  kRemoteFrame,    ///< RTR frame (no payload)
  kSpecialFrame,   ///< command decode: the frame is enter/exit motor mode or set zero
  kInvalidFrame,   ///< the CanFrame itself is not valid() (dlc > 8, id out of range)
};

/// The special (mode) frames.
enum class MitSpecial : std::uint8_t { kNone = 0, kEnterMotorMode, kExitMotorMode, kSetZero };

const char* to_string(MitEncodeStatus s) noexcept;
const char* to_string(MitDecodeStatus s) noexcept;
const char* to_string(MitSpecial s) noexcept;

/// Encoder/decoder for one motor. Immutable after construction; every member
/// function except the constructor is RT-safe (no allocation, no exception).
class MitMotorCodec {
 public:
  static constexpr int kPositionBits = 16;
  static constexpr int kVelocityBits = 12;
  static constexpr int kGainBits = 12;    ///< kp and kd
  static constexpr int kTorqueBits = 12;

  /// Validates `limits` (MitMotorLimits::validate; throws std::invalid_argument).
  /// Any 8-bit motor id is accepted (it is both the command's CAN id and the
  /// reply's byte 0). Not RT-safe (configure time).
  MitMotorCodec(std::uint8_t motor_id, const MitMotorLimits& limits);

  std::uint8_t motorId() const noexcept { return motor_id_; }
  const MitMotorLimits& limits() const noexcept { return limits_; }

  /// Quantization steps (range / (2^bits − 1)) in the field's unit.
  double positionStep() const noexcept;
  double velocityStep() const noexcept;
  double kpStep() const noexcept;
  double kdStep() const noexcept;
  double torqueStep() const noexcept;

  /// Packs `cmd` into an 8-byte standard frame with CAN id = motor id. Always
  /// writes a valid frame; see MitEncodeStatus for what was adjusted.
  MitEncodeStatus encodeCommand(const MitCommand& cmd, CanFrame& out) const noexcept;

  /// Unpacks a reply (layout in the file comment). Checks: valid(), standard
  /// id, not RTR, dlc 6 or 8, byte 0 == motor id. Output is finite.
  MitDecodeStatus decodeReply(const CanFrame& frame, MitReply& out) const noexcept;

  /// Motor side (emulators, tests): unpacks a command frame addressed to this
  /// motor (CAN id == motor id, dlc 8); kSpecialFrame for mode frames and the
  /// reserved FF×8 pattern.
  MitDecodeStatus decodeCommand(const CanFrame& frame, MitCommand& out) const noexcept;

  /// Motor side: packs a reply; dlc 8 if reply.has_status, else 6; byte 0 is
  /// this codec's motor id (reply.motor_id is ignored). NaN/inf fields encode
  /// as 0 clamped to range (kNonFinite); CAN id = `can_id` (11-bit, masked).
  MitEncodeStatus encodeReply(const MitReply& reply, CanFrame& out,
                              std::uint32_t can_id = 0) const noexcept;

  /// The special frames for this motor (CAN id = motor id, dlc 8).
  CanFrame enterMotorModeFrame() const noexcept { return specialFrame(0xFC); }
  CanFrame exitMotorModeFrame() const noexcept { return specialFrame(0xFD); }
  CanFrame setZeroFrame() const noexcept { return specialFrame(0xFE); }

  /// Which special frame `frame` is (by payload only: dlc 8, standard, not
  /// RTR, FF×7 then FC/FD/FE), regardless of its CAN id. RT-safe.
  static MitSpecial classifySpecial(const CanFrame& frame) noexcept;

 private:
  CanFrame specialFrame(std::uint8_t last) const noexcept;

  std::uint8_t motor_id_;
  MitMotorLimits limits_;
};

/// Fixed-point helpers (exposed for tests). RT-safe. `x` must be finite;
/// values outside [lo, hi] clamp (and set *clamped when given).
std::uint32_t mitFloatToUint(double x, double lo, double hi, int bits, bool* clamped = nullptr) noexcept;
double mitUintToFloat(std::uint32_t u, double lo, double hi, int bits) noexcept;

}  // namespace can
}  // namespace poise
