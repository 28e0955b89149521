// IMU / foot F/T CAN frame decode: any frame either fails with a status
// (output untouched) or decodes to finite values within the stream's range
// that survive a re-encoding within one LSB.
#include "fuzz_harness.hpp"

#include <cmath>

#include "poise/drivers/can/sensor_frames.hpp"

using namespace poise::can;

namespace poise::fuzz {
std::size_t maxInputBytes() { return 15; }
std::vector<Bytes> fuzzSeeds() {
  std::vector<Bytes> s;
  for (int k = 0; k < kSensorStreamCount; ++k) {
    const double xyz[3] = {0.5, -1.0, 9.0};
    CanFrame f;
    encodeSensorFrame(static_cast<SensorStream>(k), xyz, static_cast<std::uint8_t>(k * 40), 0, f);
    Bytes b = bytesFromFrame(f);
    b.push_back(0x03);
    b.push_back(0x00);  // base id 0x300
    s.push_back(b);
  }
  return s;
}
}  // namespace poise::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const CanFrame f = poise::fuzz::frameFromBytes(data, size);
  // Bytes 13–14: the base id (any value, also ones whose range passes 0x7FF).
  const std::uint32_t base = size > 14 ? ((std::uint32_t{data[13]} << 8) | data[14]) : kDefaultSensorBaseId;
  SensorStream s = SensorStream::kImuGyro;
  SensorVector v;
  v.sequence = 0xAA;
  const SensorDecodeStatus st = decodeSensorFrame(f, s, v, base);
  if (st != SensorDecodeStatus::kOk) {
    FUZZ_CHECK(v.sequence == 0xAA && s == SensorStream::kImuGyro);
    return 0;
  }
  FUZZ_CHECK(isSensorId(f.id, base) && f.dlc == 8 && !f.extended && !f.rtr);
  FUZZ_CHECK(static_cast<unsigned>(s) < static_cast<unsigned>(kSensorStreamCount));
  FUZZ_CHECK((v.status & sensor_status::kReservedMask) == 0);
  const double lsb = sensorLsb(s);
  for (double x : v.value) FUZZ_CHECK(std::isfinite(x) && std::abs(x) <= 32768 * lsb * (1 + 1e-12));
  CanFrame again;
  encodeSensorFrame(s, v.value.data(), v.sequence, v.status & sensor_status::kFault, again, base);
  SensorStream s2;
  SensorVector v2;
  FUZZ_CHECK(decodeSensorFrame(again, s2, v2, base) == SensorDecodeStatus::kOk);
  FUZZ_CHECK(s2 == s && v2.sequence == v.sequence);
  for (int k = 0; k < 3; ++k) FUZZ_CHECK(std::abs(v2.value[k] - v.value[k]) <= lsb * (1 + 1e-9));
  return 0;
}
