// Sensor slaves on the EtherCAT-style bus: the pelvis IMU and the two foot
// force/torque sensors, each its own slave with a TxPDO only (no outputs, so
// each adds 2 to the LRW working counter). Our own compact layout, in the
// style of a device profile (objects 0x6000 status, 0x6001 sample counter,
// 0x6010/0x6020 the two 3-vectors); the drive dictionary of pdo_mapping.hpp
// does not know these objects, so the slave's PdoMapping maps the block as
// one opaque 28-byte entry (sensorPdoMapping()) and these functions pack and
// unpack its content.
//
// TxPDO, 28 bytes, little-endian (as everything on EtherCAT):
//   offset  type  content
//   0       u16   status: bit 0 FAULT, bit 1 SATURATED (a component was clipped
//                 to the int32 range), bit 2 INVALID (no finite reading; the
//                 vectors are 0); bits 3–15 reserved, 0
//   2       u16   sample counter: +1 per new sample, wraps; the same value in
//                 two cycles means the sensor produced nothing new (stale)
//   4       i32×3 vector a: IMU angular rate [1e-6 rad/s]   | F/T force  [1e-3 N]
//   16      i32×3 vector b: IMU specific force [1e-6 m/s²] | F/T torque [1e-6 N·m]
// Ranges: ±2147.48 rad/s, ±2147.48 m/s², ±2.147e6 N, ±2147.48 N·m.
//
// Encode rounds to nearest, saturates at ±(2^31 − 1) (SATURATED); any
// non-finite component zeroes both vectors and sets INVALID. Decode rejects a
// status with reserved bits. RT-safe: no allocation, no exception.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "poise/drivers/ethercat/pdo_mapping.hpp"

namespace poise::ethercat {

enum class SensorKind : std::uint8_t { kImu = 0, kFootWrench = 1 };

constexpr std::size_t kSensorPdoBytes = 28;

namespace sensor_pdo_status {
constexpr std::uint16_t kFault = 1u << 0;
constexpr std::uint16_t kSaturated = 1u << 1;
constexpr std::uint16_t kInvalid = 1u << 2;
constexpr std::uint16_t kReservedMask = 0xFFF8u;
}  // namespace sensor_pdo_status

/// One sensor sample in SI (IMU: a = gyro [rad/s], b = accel [m/s²];
/// F/T: a = force [N], b = torque [N·m]).
struct SensorPdo {
  std::array<double, 3> a{};
  std::array<double, 3> b{};
  std::uint16_t counter{0};
  std::uint16_t status{0};  ///< sensor_pdo_status bits
};

/// LSB of vector a / b of a kind [SI unit per count].
double sensorPdoLsbA(SensorKind k);
double sensorPdoLsbB(SensorKind k);

/// A TxPDO-only mapping of one opaque kSensorPdoBytes block (padding entry).
PdoMapping sensorPdoMapping();

/// Writes kSensorPdoBytes into out; keeps the caller's FAULT bit, adds
/// SATURATED/INVALID as found; returns the status written. RT-safe.
std::uint16_t packSensorPdo(SensorKind k, const SensorPdo& in, std::uint8_t* out);
/// Reads kSensorPdoBytes; false (out unchanged) if a reserved status bit is
/// set. Output is finite. RT-safe.
bool unpackSensorPdo(SensorKind k, const std::uint8_t* in, SensorPdo& out);

}  // namespace poise::ethercat
