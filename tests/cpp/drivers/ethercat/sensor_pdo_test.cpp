// Sensor slave TxPDO (sensor_pdo.hpp): exact bytes, round trips over the full
// range within LSB/2, saturation, INVALID, reserved bits, and the opaque
// mapping's size in a process image.
#define BOOST_TEST_MODULE sensor_pdo
#include <boost/test/unit_test.hpp>

#include "poise/drivers/ethercat/sensor_pdo.hpp"

#include <cmath>
#include <limits>
#include <random>

using namespace poise::ethercat;

BOOST_AUTO_TEST_CASE(layout_bytes) {
  SensorPdo p;
  p.a = {1e-6, -2e-6, 0.0};
  p.b = {1.0, 0.0, 0.0};
  p.counter = 0x1234;
  p.status = sensor_pdo_status::kFault;
  std::uint8_t b[kSensorPdoBytes];
  BOOST_TEST(packSensorPdo(SensorKind::kImu, p, b) == sensor_pdo_status::kFault);
  const std::uint8_t head[] = {0x01, 0x00, 0x34, 0x12, 0x01, 0x00, 0x00, 0x00, 0xFE, 0xFF, 0xFF, 0xFF};
  for (int i = 0; i < 12; ++i) BOOST_TEST(b[i] == head[i]);
  // b.x = 1.0 m/s² = 1 000 000 µm/s² = 0x000F4240 at offset 16
  BOOST_TEST(b[16] == 0x40);
  BOOST_TEST(b[17] == 0x42);
  BOOST_TEST(b[18] == 0x0F);
  BOOST_TEST(b[19] == 0x00);
  const PdoMapping m = sensorPdoMapping();
  BOOST_TEST(m.rxBytes() == 0u);
  BOOST_TEST(m.txBytes() == kSensorPdoBytes);
}

BOOST_AUTO_TEST_CASE(round_trip_full_range_and_saturation) {
  std::mt19937 rng(3);
  for (SensorKind k : {SensorKind::kImu, SensorKind::kFootWrench}) {
    const double la = sensorPdoLsbA(k), lb = sensorPdoLsbB(k);
    std::uniform_real_distribution<double> ua(-2147483647 * la, 2147483647 * la), ub(-2147483647 * lb, 2147483647 * lb);
    for (int n = 0; n < 2000; ++n) {
      SensorPdo p;
      for (int i = 0; i < 3; ++i) p.a[i] = ua(rng), p.b[i] = ub(rng);
      p.counter = static_cast<std::uint16_t>(n * 37);
      std::uint8_t b[kSensorPdoBytes];
      BOOST_REQUIRE(packSensorPdo(k, p, b) == 0);
      SensorPdo q;
      BOOST_REQUIRE(unpackSensorPdo(k, b, q));
      BOOST_REQUIRE(q.counter == p.counter);
      for (int i = 0; i < 3; ++i) {
        BOOST_REQUIRE(std::abs(q.a[i] - p.a[i]) <= la / 2 * (1 + 1e-9) + std::abs(p.a[i]) * 1e-15);
        BOOST_REQUIRE(std::abs(q.b[i] - p.b[i]) <= lb / 2 * (1 + 1e-9) + std::abs(p.b[i]) * 1e-15);
      }
    }
    SensorPdo big;
    big.a = {1e12, -1e12, 0.0};
    std::uint8_t b[kSensorPdoBytes];
    BOOST_TEST(packSensorPdo(k, big, b) == sensor_pdo_status::kSaturated);
    SensorPdo q;
    BOOST_REQUIRE(unpackSensorPdo(k, b, q));
    BOOST_TEST(q.a[0] == 2147483647 * la, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(q.a[1] == -2147483647 * la, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(q.status == sensor_pdo_status::kSaturated);
  }
}

BOOST_AUTO_TEST_CASE(invalid_and_reserved) {
  SensorPdo p;
  p.a = {1.0, 2.0, 3.0};
  p.b = {std::numeric_limits<double>::quiet_NaN(), 0, 0};
  std::uint8_t b[kSensorPdoBytes];
  BOOST_TEST(packSensorPdo(SensorKind::kFootWrench, p, b) == sensor_pdo_status::kInvalid);
  SensorPdo q;
  BOOST_REQUIRE(unpackSensorPdo(SensorKind::kFootWrench, b, q));
  BOOST_TEST(q.a[0] == 0.0);  // both vectors zeroed
  BOOST_TEST(q.status == sensor_pdo_status::kInvalid);
  b[1] = 0x80;  // reserved status bit 15
  q.counter = 77;
  BOOST_TEST(!unpackSensorPdo(SensorKind::kFootWrench, b, q));
  BOOST_TEST(q.counter == 77);
}
