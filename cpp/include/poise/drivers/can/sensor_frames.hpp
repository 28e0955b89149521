// Sensor frames on a CAN bus: the pelvis IMU and the two foot force/torque
// sensors, each 3-vector in its own classic CAN frame (our compact format;
// MIT-mode motors share the bus, so the ids are chosen apart from theirs).
//
// Six streams, standard (11-bit) ids base_id + stream, dlc 8:
//
//   stream  id          quantity                 LSB (scale)       range (int16 ±32767)
//   0       base + 0    IMU angular rate  [rad/s]  0.001 rad/s       ±32.767 rad/s
//   1       base + 1    IMU specific force [m/s²]  0.004 m/s²        ±131.068 m/s² (13.4 g)
//   2       base + 2    left  foot force   [N]     0.1 N             ±3276.7 N
//   3       base + 3    left  foot torque  [N·m]   0.005 N·m         ±163.835 N·m
//   4       base + 4    right foot force   [N]     0.1 N             ±3276.7 N
//   5       base + 5    right foot torque  [N·m]   0.005 N·m         ±163.835 N·m
//
// Payload (big-endian, like the MIT-mode frames on the same bus):
//   bytes 0–1  x  int16 (two's complement), value = raw · LSB
//   bytes 2–3  y  int16
//   bytes 4–5  z  int16
//   byte  6    sequence: the sensor's sample counter, +1 per sample, wraps
//              255 → 0; both frames of one sample (gyro + accel, force +
//              torque) carry the same number
//   byte  7    status flags: bit 0 FAULT (the device reports a fault),
//              bit 1 SATURATED (a component was clipped to ±32767 by the
//              sender), bit 2 INVALID (the device had no finite reading; x, y,
//              z are 0); bits 3–7 reserved, sent as 0
// Frames in the IMU/F-T id range that are extended, RTR, dlc ≠ 8 or have a
// reserved status bit set are malformed. Raw −32768 decodes as −32.768 etc.
// (the sender never produces it; it is still finite).
//
// Encode rounds to nearest and saturates at ±32767 (flagging SATURATED); a
// non-finite component makes the whole vector 0 with INVALID set. All
// functions are RT-safe (no allocation, no exception).
#pragma once

#include <array>
#include <cstdint>

#include "poise/drivers/can/can_frame.hpp"

namespace poise {
namespace can {

enum class SensorStream : std::uint8_t {
  kImuGyro = 0,
  kImuAccel = 1,
  kLeftForce = 2,
  kLeftTorque = 3,
  kRightForce = 4,
  kRightTorque = 5,
};
constexpr int kSensorStreamCount = 6;
constexpr std::uint32_t kDefaultSensorBaseId = 0x300;

namespace sensor_status {
constexpr std::uint8_t kFault = 1u << 0;
constexpr std::uint8_t kSaturated = 1u << 1;
constexpr std::uint8_t kInvalid = 1u << 2;
constexpr std::uint8_t kReservedMask = 0xF8u;
}  // namespace sensor_status

/// LSB of a stream [SI unit per count] (table above).
double sensorLsb(SensorStream s) noexcept;
const char* to_string(SensorStream s) noexcept;

/// One decoded sensor frame.
struct SensorVector {
  std::array<double, 3> value{};  ///< x, y, z in the stream's SI unit
  std::uint8_t sequence{0};
  std::uint8_t status{0};         ///< sensor_status bits
};

enum class SensorDecodeStatus : std::uint8_t {
  kOk = 0,
  kNotSensorId,    ///< id outside [base_id, base_id + 5] (not an error: another device's frame)
  kExtendedFrame,
  kRemoteFrame,
  kWrongDlc,       ///< dlc ≠ 8
  kReservedBits,   ///< a reserved status bit is set
  kInvalidFrame,   ///< !frame.valid()
};
const char* to_string(SensorDecodeStatus s) noexcept;

/// Packs `xyz` [SI] of stream `s` with `sequence` and `status` (caller's
/// FAULT bit kept; SATURATED / INVALID added as found) into a standard frame
/// with id base_id + s. Returns the status byte written.
std::uint8_t encodeSensorFrame(SensorStream s, const double* xyz, std::uint8_t sequence, std::uint8_t status,
                               CanFrame& out, std::uint32_t base_id = kDefaultSensorBaseId) noexcept;

/// Unpacks a frame of any of the six streams; `stream` tells which. `out` and
/// `stream` are unchanged unless kOk. Output is finite.
SensorDecodeStatus decodeSensorFrame(const CanFrame& frame, SensorStream& stream, SensorVector& out,
                                     std::uint32_t base_id = kDefaultSensorBaseId) noexcept;

/// True if `id` (standard) is one of the six sensor ids for `base_id`.
inline bool isSensorId(std::uint32_t id, std::uint32_t base_id = kDefaultSensorBaseId) noexcept {
  return id >= base_id && id < base_id + kSensorStreamCount;
}

}  // namespace can
}  // namespace poise
