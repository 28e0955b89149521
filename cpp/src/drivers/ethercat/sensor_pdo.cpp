#include "poise/drivers/ethercat/sensor_pdo.hpp"

#include <cmath>

#include "poise/drivers/ethercat/little_endian.hpp"
#include "poise/drivers/fixed_point.hpp"

namespace poise::ethercat {
namespace {

constexpr double kMaxRaw = 2147483647.0;

std::int32_t toRaw(double x, double lsb, bool& saturated) {
  return static_cast<std::int32_t>(drivers::roundSaturate(x, lsb, kMaxRaw, saturated));
}

bool finite3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

}  // namespace

double sensorPdoLsbA(SensorKind k) { return k == SensorKind::kImu ? 1e-6 : 1e-3; }
double sensorPdoLsbB(SensorKind) { return 1e-6; }

PdoMapping sensorPdoMapping() {
  return PdoMapping({}, {PdoEntry{0x0000, 0, static_cast<std::uint8_t>(8 * kSensorPdoBytes), -1}});
}

std::uint16_t packSensorPdo(SensorKind k, const SensorPdo& in, std::uint8_t* out) {
  std::uint16_t status = in.status & sensor_pdo_status::kFault;
  std::int32_t raw[6] = {0, 0, 0, 0, 0, 0};
  if (!finite3(in.a) || !finite3(in.b)) {
    status |= sensor_pdo_status::kInvalid;
  } else {
    bool saturated = false;
    for (int i = 0; i < 3; ++i) {
      raw[i] = toRaw(in.a[i], sensorPdoLsbA(k), saturated);
      raw[3 + i] = toRaw(in.b[i], sensorPdoLsbB(k), saturated);
    }
    if (saturated) status |= sensor_pdo_status::kSaturated;
  }
  le::putU16(out, status);
  le::putU16(out + 2, in.counter);
  for (int i = 0; i < 6; ++i) le::putI32(out + 4 + 4 * i, raw[i]);
  return status;
}

bool unpackSensorPdo(SensorKind k, const std::uint8_t* in, SensorPdo& out) {
  const std::uint16_t status = le::getU16(in);
  if (status & sensor_pdo_status::kReservedMask) return false;
  out.status = status;
  out.counter = le::getU16(in + 2);
  for (int i = 0; i < 3; ++i) {
    out.a[i] = le::getI32(in + 4 + 4 * i) * sensorPdoLsbA(k);
    out.b[i] = le::getI32(in + 16 + 4 * i) * sensorPdoLsbB(k);
  }
  return true;
}

}  // namespace poise::ethercat
