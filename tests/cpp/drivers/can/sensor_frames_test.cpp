// IMU / foot F/T CAN frames: exact wire bytes, round trips over the full
// range of every stream within LSB/2, saturation beyond it (flagged), the
// INVALID path for non-finite input, and rejection of malformed frames.
#define BOOST_TEST_MODULE sensor_frames
#include <boost/test/unit_test.hpp>

#include "poise/drivers/can/sensor_frames.hpp"

#include <cmath>
#include <limits>
#include <random>

using namespace poise::can;

namespace {
constexpr SensorStream kAll[] = {SensorStream::kImuGyro,    SensorStream::kImuAccel,   SensorStream::kLeftForce,
                                 SensorStream::kLeftTorque, SensorStream::kRightForce, SensorStream::kRightTorque};
}

BOOST_AUTO_TEST_CASE(wire_bytes_and_ids) {
  CanFrame f;
  const double xyz[3] = {1.0, -0.002, 32.767};  // gyro: 1000, -2, 32767 counts
  const std::uint8_t st = encodeSensorFrame(SensorStream::kImuGyro, xyz, 0xAB, sensor_status::kFault, f);
  BOOST_TEST(st == sensor_status::kFault);
  BOOST_TEST(f.id == 0x300u);
  BOOST_TEST(!f.extended);
  BOOST_TEST(f.dlc == 8);
  const std::uint8_t expected[8] = {0x03, 0xE8, 0xFF, 0xFE, 0x7F, 0xFF, 0xAB, 0x01};
  for (int i = 0; i < 8; ++i) BOOST_TEST(f.data[i] == expected[i]);
  encodeSensorFrame(SensorStream::kRightTorque, xyz, 0, 0, f, 0x123);
  BOOST_TEST(f.id == 0x128u);
  BOOST_TEST(sensorLsb(SensorStream::kLeftForce) == 0.1);
}

BOOST_AUTO_TEST_CASE(round_trip_full_range_every_stream) {
  std::mt19937 rng(7);
  for (SensorStream s : kAll) {
    const double lsb = sensorLsb(s);
    const double max = 32767 * lsb;
    std::uniform_real_distribution<double> u(-max, max);
    for (int n = 0; n < 2000; ++n) {
      double xyz[3] = {u(rng), u(rng), u(rng)};
      if (n == 0) xyz[0] = max, xyz[1] = -max, xyz[2] = 0.0;  // the range ends exactly
      CanFrame f;
      const auto seq = static_cast<std::uint8_t>(n);
      BOOST_REQUIRE(encodeSensorFrame(s, xyz, seq, 0, f) == 0);
      SensorStream got{};
      SensorVector v;
      BOOST_REQUIRE(decodeSensorFrame(f, got, v) == SensorDecodeStatus::kOk);
      BOOST_REQUIRE(got == s);
      BOOST_REQUIRE(v.sequence == seq);
      BOOST_REQUIRE(v.status == 0);
      for (int k = 0; k < 3; ++k) BOOST_REQUIRE(std::abs(v.value[k] - xyz[k]) <= lsb / 2 + 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(saturation_and_invalid) {
  for (SensorStream s : kAll) {
    const double max = 32767 * sensorLsb(s);
    const double xyz[3] = {2 * max, -5 * max, 0.5 * max};
    CanFrame f;
    const std::uint8_t st = encodeSensorFrame(s, xyz, 1, 0, f);
    BOOST_TEST(st == sensor_status::kSaturated);
    SensorStream got{};
    SensorVector v;
    BOOST_REQUIRE(decodeSensorFrame(f, got, v) == SensorDecodeStatus::kOk);
    BOOST_TEST(v.value[0] == max, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(v.value[1] == -max, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(std::abs(v.value[2] - 0.5 * max) <= sensorLsb(s) / 2 + 1e-12);
    BOOST_TEST(v.status == sensor_status::kSaturated);

    const double bad[3] = {1.0, std::numeric_limits<double>::quiet_NaN(), 1.0};
    BOOST_TEST(encodeSensorFrame(s, bad, 2, sensor_status::kFault, f) ==
               (sensor_status::kInvalid | sensor_status::kFault));
    BOOST_REQUIRE(decodeSensorFrame(f, got, v) == SensorDecodeStatus::kOk);
    BOOST_TEST(v.value[0] == 0.0);
    BOOST_TEST(v.value[1] == 0.0);
    const double inf[3] = {std::numeric_limits<double>::infinity(), 0, 0};
    BOOST_TEST((encodeSensorFrame(s, inf, 2, 0, f) & sensor_status::kInvalid) != 0);
  }
  // Caller bits outside FAULT are not passed through (no stale SATURATED, no reserved bits).
  CanFrame f;
  const double zero[3] = {0, 0, 0};
  BOOST_TEST(encodeSensorFrame(SensorStream::kImuAccel, zero, 0, 0xFF, f) == sensor_status::kFault);
}

BOOST_AUTO_TEST_CASE(malformed_frames_rejected_output_untouched) {
  CanFrame good;
  const double xyz[3] = {1, 2, 3};
  encodeSensorFrame(SensorStream::kLeftForce, xyz, 9, 0, good);
  SensorStream s = SensorStream::kImuGyro;
  SensorVector v;
  v.value = {42, 42, 42};
  CanFrame f = good;
  f.dlc = 7;
  BOOST_TEST((decodeSensorFrame(f, s, v) == SensorDecodeStatus::kWrongDlc));
  f = good;
  f.rtr = true;
  BOOST_TEST((decodeSensorFrame(f, s, v) == SensorDecodeStatus::kRemoteFrame));
  f = good;
  f.extended = true;
  BOOST_TEST((decodeSensorFrame(f, s, v) == SensorDecodeStatus::kExtendedFrame));
  f = good;
  f.data[7] = 0x08;
  BOOST_TEST((decodeSensorFrame(f, s, v) == SensorDecodeStatus::kReservedBits));
  f = good;
  f.id = 0x306;
  BOOST_TEST((decodeSensorFrame(f, s, v) == SensorDecodeStatus::kNotSensorId));
  f.id = 0x2FF;
  BOOST_TEST((decodeSensorFrame(f, s, v) == SensorDecodeStatus::kNotSensorId));
  f = good;
  f.dlc = 9;
  BOOST_TEST((decodeSensorFrame(f, s, v) == SensorDecodeStatus::kInvalidFrame));
  BOOST_TEST((s == SensorStream::kImuGyro));
  BOOST_TEST(v.value[0] == 42.0);
  // Raw −32768 (never sent) still decodes to a finite value.
  f = good;
  f.data[0] = 0x80;
  f.data[1] = 0x00;
  BOOST_REQUIRE((decodeSensorFrame(f, s, v) == SensorDecodeStatus::kOk));
  BOOST_TEST(v.value[0] == -3276.8, boost::test_tools::tolerance(1e-9));
}
