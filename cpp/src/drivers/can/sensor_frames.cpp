#include "poise/drivers/can/sensor_frames.hpp"

#include <cmath>

#include "poise/drivers/fixed_point.hpp"

namespace poise {
namespace can {
namespace {

constexpr double kLsb[kSensorStreamCount] = {0.001, 0.004, 0.1, 0.005, 0.1, 0.005};
constexpr double kMaxRaw = 32767.0;

std::int16_t toRaw(double x, double lsb, bool& saturated) noexcept {
  return static_cast<std::int16_t>(drivers::roundSaturate(x, lsb, kMaxRaw, saturated));
}

}  // namespace

double sensorLsb(SensorStream s) noexcept {
  const auto i = static_cast<unsigned>(s);
  return i < kSensorStreamCount ? kLsb[i] : 0.0;
}

const char* to_string(SensorStream s) noexcept {
  switch (s) {
    case SensorStream::kImuGyro: return "imu_gyro";
    case SensorStream::kImuAccel: return "imu_accel";
    case SensorStream::kLeftForce: return "left_force";
    case SensorStream::kLeftTorque: return "left_torque";
    case SensorStream::kRightForce: return "right_force";
    case SensorStream::kRightTorque: return "right_torque";
  }
  return "unknown";
}

const char* to_string(SensorDecodeStatus s) noexcept {
  switch (s) {
    case SensorDecodeStatus::kOk: return "ok";
    case SensorDecodeStatus::kNotSensorId: return "not_sensor_id";
    case SensorDecodeStatus::kExtendedFrame: return "extended_frame";
    case SensorDecodeStatus::kRemoteFrame: return "remote_frame";
    case SensorDecodeStatus::kWrongDlc: return "wrong_dlc";
    case SensorDecodeStatus::kReservedBits: return "reserved_bits";
    case SensorDecodeStatus::kInvalidFrame: return "invalid_frame";
  }
  return "unknown";
}

std::uint8_t encodeSensorFrame(SensorStream s, const double* xyz, std::uint8_t sequence, std::uint8_t status,
                               CanFrame& out, std::uint32_t base_id) noexcept {
  const double lsb = sensorLsb(s);
  status &= static_cast<std::uint8_t>(~sensor_status::kReservedMask);
  status &= static_cast<std::uint8_t>(~(sensor_status::kSaturated | sensor_status::kInvalid));
  std::int16_t raw[3] = {0, 0, 0};
  if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) {
    status |= sensor_status::kInvalid;
  } else {
    bool saturated = false;
    for (int k = 0; k < 3; ++k) raw[k] = toRaw(xyz[k], lsb, saturated);
    if (saturated) status |= sensor_status::kSaturated;
  }
  out = CanFrame{};
  out.id = (base_id + static_cast<std::uint32_t>(s)) & CanFrame::kMaxStandardId;
  out.dlc = 8;
  for (int k = 0; k < 3; ++k) {
    const auto u = static_cast<std::uint16_t>(raw[k]);
    out.data[2 * k] = static_cast<std::uint8_t>(u >> 8);
    out.data[2 * k + 1] = static_cast<std::uint8_t>(u & 0xFFu);
  }
  out.data[6] = sequence;
  out.data[7] = status;
  return status;
}

SensorDecodeStatus decodeSensorFrame(const CanFrame& f, SensorStream& stream, SensorVector& out,
                                     std::uint32_t base_id) noexcept {
  if (!f.valid()) return SensorDecodeStatus::kInvalidFrame;
  if (f.extended) return isSensorId(f.id, base_id) ? SensorDecodeStatus::kExtendedFrame
                                                   : SensorDecodeStatus::kNotSensorId;
  if (!isSensorId(f.id, base_id)) return SensorDecodeStatus::kNotSensorId;
  if (f.rtr) return SensorDecodeStatus::kRemoteFrame;
  if (f.dlc != 8) return SensorDecodeStatus::kWrongDlc;
  if (f.data[7] & sensor_status::kReservedMask) return SensorDecodeStatus::kReservedBits;
  const auto s = static_cast<SensorStream>(f.id - base_id);
  const double lsb = sensorLsb(s);
  for (int k = 0; k < 3; ++k) {
    const auto u = static_cast<std::uint16_t>((std::uint16_t{f.data[2 * k]} << 8) | f.data[2 * k + 1]);
    out.value[k] = static_cast<std::int16_t>(u) * lsb;
  }
  out.sequence = f.data[6];
  out.status = f.data[7];
  stream = s;
  return SensorDecodeStatus::kOk;
}

}  // namespace can
}  // namespace poise
