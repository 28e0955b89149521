// PdoMapping: standard layout and byte offsets, little-endian bytes on the
// wire, bit-exact pack/unpack round trips, custom layouts with padding and
// explicit offsets, per-drive SI scaling with saturation, configuration
// errors naming the entry, and zero allocation in pack/unpack/scaling.
#define BOOST_TEST_MODULE pdo_mapping
#include <boost/test/unit_test.hpp>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "poise/drivers/ethercat/pdo_mapping.hpp"

#include "support/allocation_counter.hpp"

using poise::test::heapAllocations;

using namespace poise::ethercat;

namespace {

// Expects construction to throw std::invalid_argument containing every needle.
void expectThrow(const std::vector<PdoEntry>& rx, const std::vector<PdoEntry>& tx,
                 std::initializer_list<const char*> needles) {
  try {
    PdoMapping m(rx, tx);
    BOOST_ERROR("no exception");
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const char* n : needles) BOOST_TEST(msg.find(n) != std::string::npos, "'" << n << "' not in: " << msg);
  }
}

RxPdo randomRx(std::mt19937& g) {
  std::uniform_int_distribution<std::uint32_t> u;
  RxPdo r;
  r.controlword = static_cast<std::uint16_t>(u(g));
  r.mode_of_operation = static_cast<std::int8_t>(u(g));
  r.target_torque = static_cast<std::int16_t>(u(g));
  r.target_position = static_cast<std::int32_t>(u(g));
  r.target_velocity = static_cast<std::int32_t>(u(g));
  r.torque_offset = static_cast<std::int16_t>(u(g));
  r.kp = static_cast<std::uint16_t>(u(g));
  r.kd = static_cast<std::uint16_t>(u(g));
  const std::uint32_t bits = u(g);
  std::memcpy(&r.target_torque_nm, &bits, 4);  // any bit pattern, NaNs included
  return r;
}

TxPdo randomTx(std::mt19937& g) {
  std::uniform_int_distribution<std::uint32_t> u;
  TxPdo t;
  t.statusword = static_cast<std::uint16_t>(u(g));
  t.mode_display = static_cast<std::int8_t>(u(g));
  t.position_actual = static_cast<std::int32_t>(u(g));
  t.velocity_actual = static_cast<std::int32_t>(u(g));
  t.torque_actual = static_cast<std::int16_t>(u(g));
  t.error_code = static_cast<std::uint16_t>(u(g));
  const std::uint32_t bits = u(g);
  std::memcpy(&t.torque_actual_nm, &bits, 4);
  return t;
}

std::uint32_t bitsOf(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

}  // namespace

BOOST_AUTO_TEST_CASE(standard_layout_offsets) {
  const PdoMapping m;
  BOOST_TEST(m.rxBytes() == 19u);
  BOOST_TEST(m.txBytes() == 15u);
  BOOST_TEST(m.offset(PdoObject::kControlword) == 0);
  BOOST_TEST(m.offset(PdoObject::kModesOfOperation) == 2);
  BOOST_TEST(m.offset(PdoObject::kTargetTorque) == 3);
  BOOST_TEST(m.offset(PdoObject::kTargetPosition) == 5);
  BOOST_TEST(m.offset(PdoObject::kTargetVelocity) == 9);
  BOOST_TEST(m.offset(PdoObject::kTorqueOffset) == 13);
  BOOST_TEST(m.offset(PdoObject::kPositionGain) == 15);
  BOOST_TEST(m.offset(PdoObject::kVelocityGain) == 17);
  BOOST_TEST(m.offset(PdoObject::kTargetTorqueReal) == -1);
  BOOST_TEST(m.offset(PdoObject::kStatusword) == 0);
  BOOST_TEST(m.offset(PdoObject::kModesOfOperationDisplay) == 2);
  BOOST_TEST(m.offset(PdoObject::kPositionActual) == 3);
  BOOST_TEST(m.offset(PdoObject::kVelocityActual) == 7);
  BOOST_TEST(m.offset(PdoObject::kTorqueActual) == 11);
  BOOST_TEST(m.offset(PdoObject::kErrorCode) == 13);
  BOOST_TEST(!m.mapped(PdoObject::kTorqueActualReal));
  PdoObject o;
  BOOST_TEST(findObject(0x6040, 0, o));
  BOOST_TEST((o == PdoObject::kControlword));
  BOOST_TEST(!findObject(0x6040, 1, o));
  BOOST_TEST(objectInfo(PdoObject::kPositionActual).index == 0x6064);
}

BOOST_AUTO_TEST_CASE(little_endian_bytes_on_the_wire) {
  const PdoMapping m;
  RxPdo r;
  r.controlword = 0x000F;
  r.mode_of_operation = 10;
  r.target_torque = -2;                  // 0xFFFE
  r.target_position = 0x12345678;
  r.target_velocity = -1;
  r.torque_offset = 0x0102;
  r.kp = 0xA0B0;
  r.kd = 0x0001;
  std::array<std::uint8_t, 19> b{};
  m.packRx(r, b.data());
  const std::array<std::uint8_t, 19> expected = {0x0F, 0x00, 0x0A, 0xFE, 0xFF, 0x78, 0x56, 0x34, 0x12, 0xFF,
                                                 0xFF, 0xFF, 0xFF, 0x02, 0x01, 0xB0, 0xA0, 0x01, 0x00};
  BOOST_TEST(b == expected);
}

BOOST_AUTO_TEST_CASE(pack_unpack_round_trip_bit_exact) {
  std::mt19937 g(42);
  // Standard mapping and one with every object (floats included).
  const PdoMapping standard;
  const PdoMapping full({{0x6040, 0, 16}, {0x6060, 0, 8}, {0x6071, 0, 16}, {0x607A, 0, 32}, {0x60FF, 0, 32},
                         {0x60B2, 0, 16}, {0x2010, 1, 16}, {0x2010, 2, 16}, {0x2011, 0, 32}},
                        {{0x6041, 0, 16}, {0x6061, 0, 8}, {0x6064, 0, 32}, {0x606C, 0, 32}, {0x6077, 0, 16},
                         {0x603F, 0, 16}, {0x2012, 0, 32}});
  BOOST_TEST(full.rxBytes() == 23u);
  BOOST_TEST(full.txBytes() == 19u);
  for (int i = 0; i < 2000; ++i) {
    const RxPdo r = randomRx(g);
    const TxPdo t = randomTx(g);
    std::array<std::uint8_t, PdoMapping::kMaxPdoBytes> rb{}, tb{};
    full.packRx(r, rb.data());
    full.packTx(t, tb.data());
    RxPdo r2;
    TxPdo t2;
    full.unpackRx(rb.data(), r2);
    full.unpackTx(tb.data(), t2);
    BOOST_REQUIRE(r2.controlword == r.controlword);
    BOOST_REQUIRE(r2.mode_of_operation == r.mode_of_operation);
    BOOST_REQUIRE(r2.target_torque == r.target_torque);
    BOOST_REQUIRE(r2.target_position == r.target_position);
    BOOST_REQUIRE(r2.target_velocity == r.target_velocity);
    BOOST_REQUIRE(r2.torque_offset == r.torque_offset);
    BOOST_REQUIRE(r2.kp == r.kp);
    BOOST_REQUIRE(r2.kd == r.kd);
    BOOST_REQUIRE(bitsOf(r2.target_torque_nm) == bitsOf(r.target_torque_nm));
    BOOST_REQUIRE(t2.statusword == t.statusword);
    BOOST_REQUIRE(t2.mode_display == t.mode_display);
    BOOST_REQUIRE(t2.position_actual == t.position_actual);
    BOOST_REQUIRE(t2.velocity_actual == t.velocity_actual);
    BOOST_REQUIRE(t2.torque_actual == t.torque_actual);
    BOOST_REQUIRE(t2.error_code == t.error_code);
    BOOST_REQUIRE(bitsOf(t2.torque_actual_nm) == bitsOf(t.torque_actual_nm));
    // The standard mapping writes exactly its bytes, nothing past rxBytes().
    std::array<std::uint8_t, PdoMapping::kMaxPdoBytes> sb;
    sb.fill(0xCC);
    standard.packRx(r, sb.data());
    for (std::size_t k = standard.rxBytes(); k < sb.size(); ++k) BOOST_REQUIRE(sb[k] == 0xCC);
  }
}

BOOST_AUTO_TEST_CASE(custom_layout_padding_explicit_offsets_and_unmapped_fields) {
  // Tx: statusword, 8 bits padding, position; Rx: torque at byte 4, controlword at byte 0.
  const PdoMapping m({{0x6071, 0, 16, 32}, {0x6040, 0, 16, 0}},
                     {{0x6041, 0, 16}, {0x0000, 0, 8}, {0x6064, 0, 32}});
  BOOST_TEST(m.rxBytes() == 6u);
  BOOST_TEST(m.offset(PdoObject::kTargetTorque) == 4);
  BOOST_TEST(m.offset(PdoObject::kControlword) == 0);
  BOOST_TEST(m.txBytes() == 7u);
  BOOST_TEST(m.offset(PdoObject::kPositionActual) == 3);
  BOOST_TEST(!m.mapped(PdoObject::kVelocityActual));

  std::array<std::uint8_t, 8> b;
  b.fill(0xAA);
  TxPdo t;
  t.statusword = 0x1237;
  t.position_actual = -123456;
  t.velocity_actual = 99;  // not mapped: not written
  m.packTx(t, b.data());
  BOOST_TEST(b[2] == 0xAA);  // padding byte untouched
  BOOST_TEST(b[7] == 0xAA);
  TxPdo out;
  out.velocity_actual = 7;  // unmapped fields are left as they are
  m.unpackTx(b.data(), out);
  BOOST_TEST(out.statusword == 0x1237);
  BOOST_TEST(out.position_actual == -123456);
  BOOST_TEST(out.velocity_actual == 7);

  std::array<std::uint8_t, 8> rb;
  rb.fill(0x55);
  RxPdo r;
  r.controlword = 0x0006;
  r.target_torque = 321;
  m.packRx(r, rb.data());
  BOOST_TEST(rb[2] == 0x55);  // the gap between controlword and torque
  BOOST_TEST(rb[3] == 0x55);
  RxPdo r2;
  m.unpackRx(rb.data(), r2);
  BOOST_TEST(r2.controlword == 0x0006);
  BOOST_TEST(r2.target_torque == 321);
}

BOOST_AUTO_TEST_CASE(scaling_si_to_wire_and_back) {
  DriveScaling s;
  s.counts_per_rad = 1000.0;
  s.velocity_counts_per_rad_s = 100.0;
  s.rated_torque = 20.0;
  s.kp_scale = 10.0;
  s.kd_scale = 100.0;
  DriveCommand c;
  c.controlword = 0x0F;
  c.mode_of_operation = 10;
  c.torque = 5.0;           // 250 ‰ of 20 N·m
  c.position = -1.2345;     // −1234.5 → −1234 (round half to even)
  c.velocity = 3.21;        // 321 counts/s
  c.torque_offset = -0.01;  // −0.5 ‰ → 0 (half to even)
  c.kp = 123.45;            // 1234.5 → 1234
  c.kd = 2.5;               // 250
  const RxPdo r = s.toRx(c);
  BOOST_TEST(r.controlword == 0x0F);
  BOOST_TEST(r.mode_of_operation == 10);
  BOOST_TEST(r.target_torque == 250);
  BOOST_TEST(r.target_position == -1234);
  BOOST_TEST(r.target_velocity == 321);
  BOOST_TEST(r.torque_offset == 0);
  BOOST_TEST(r.kp == 1234);
  BOOST_TEST(r.kd == 250);
  BOOST_TEST(r.target_torque_nm == 5.0f);

  // Saturation and non-finite inputs.
  c.torque = 1e9;
  c.position = -1e12;
  c.kp = -5.0;
  c.kd = 1e9;
  c.velocity = std::numeric_limits<double>::quiet_NaN();
  RxPdo sat = s.toRx(c);
  BOOST_TEST(sat.target_torque == 32767);
  BOOST_TEST(sat.target_position == std::numeric_limits<std::int32_t>::min());
  BOOST_TEST(sat.kp == 0);
  BOOST_TEST(sat.kd == 65535);
  BOOST_TEST(sat.target_velocity == 0);
  c.torque = std::numeric_limits<double>::infinity();
  sat = s.toRx(c);
  BOOST_TEST(sat.target_torque == 0);  // never an infinite torque to a motor
  BOOST_TEST(sat.target_torque_nm == 0.0f);

  // Feedback.
  TxPdo t;
  t.statusword = 0x0237;
  t.position_actual = 3142;
  t.velocity_actual = -50;
  t.torque_actual = -1000;
  t.error_code = 0x2310;
  t.torque_actual_nm = 1.5f;
  const PdoMapping standard;
  DriveFeedback f = s.fromTx(t, standard);
  BOOST_TEST(f.position == 3.142, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.velocity == -0.5, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.torque == -20.0);  // per mille (0x2012 not mapped)
  BOOST_TEST(f.error_code == 0x2310);
  const PdoMapping with_float({{0x6040, 0, 16}}, {{0x6041, 0, 16}, {0x2012, 0, 32}});
  BOOST_TEST(s.fromTx(t, with_float).torque == 1.5);

  // Emulator direction and the round trip within one count / one per mille.
  DriveFeedback fb;
  fb.position = 0.123456;
  fb.velocity = -2.0;
  fb.torque = 7.7;  // 385 ‰
  const TxPdo t2 = s.toTx(fb);
  BOOST_TEST(t2.position_actual == 123);
  BOOST_TEST(t2.velocity_actual == -200);
  BOOST_TEST(t2.torque_actual == 385);
  const DriveFeedback f2 = s.fromTx(t2, standard);
  BOOST_TEST(std::abs(f2.position - fb.position) <= 0.5 / s.counts_per_rad + 1e-15);
  BOOST_TEST(std::abs(f2.torque - fb.torque) <= 0.5e-3 * s.rated_torque + 1e-12);

  RxPdo rr = s.toRx(DriveCommand{0x0F, 8, 2.0, 0.5, 0.0, 0.0, 10.0, 1.0});
  rr.target_torque_nm = std::numeric_limits<float>::quiet_NaN();
  const PdoMapping rx_float({{0x6040, 0, 16}, {0x2011, 0, 32}}, {{0x6041, 0, 16}});
  BOOST_TEST(s.fromRx(rr, rx_float).torque == 0.0);  // a NaN on the wire never reaches the emulated motor
  BOOST_TEST(s.fromRx(rr, standard).torque == 2.0);
  BOOST_TEST(s.fromRx(rr, standard).position == 0.5);
  BOOST_TEST(s.fromRx(rr, standard).kp == 10.0);
}

BOOST_AUTO_TEST_CASE(config_errors_name_the_entry) {
  const std::vector<PdoEntry> tx = PdoMapping::standardTx();
  const std::vector<PdoEntry> rx = PdoMapping::standardRx();
  expectThrow({{0x6040, 0, 16}, {0x6099, 0, 16}}, tx, {"PdoMapping.rx[1]", "0x6099:00", "unknown object", "0x6040:00"});
  expectThrow({{0x6040, 0, 16}, {0x6041, 0, 16}}, tx, {"PdoMapping.rx[1]", "statusword", "TxPDO object"});
  expectThrow(rx, {{0x6064, 0, 16}}, {"PdoMapping.tx[0]", "0x6064:00", "bit_length must be 32"});
  expectThrow({{0x6040, 0, 16}, {0x6040, 0, 16}}, tx, {"PdoMapping.rx[1]", "mapped twice"});
  expectThrow({{0x6040, 0, 16}, {0x607A, 0, 32, 8}}, tx, {"PdoMapping.rx[1]", "byte 1 overlaps", "PdoMapping.rx[0]"});
  expectThrow({{0x6040, 0, 16, 126 * 8}, {0x6071, 0, 16}}, tx, {"PdoMapping.rx[1]", "oversized", "128"});
  expectThrow({{0x6040, 0, 16, 4}}, tx, {"PdoMapping.rx[0]", "bit_offset = 4", "multiple of 8"});
  expectThrow({{0x6040, 0, 16, -5}}, tx, {"PdoMapping.rx[0]", "bit_offset = -5"});
  expectThrow(rx, {{0x0000, 0, 4}}, {"PdoMapping.tx[0]", "padding"});
  expectThrow(rx, {{0x0000, 1, 8}}, {"PdoMapping.tx[0]", "padding"});
  // 33 × 32-bit padding overflows 128 bytes.
  std::vector<PdoEntry> big(33, PdoEntry{0x0000, 0, 32});
  expectThrow(rx, big, {"PdoMapping.tx[32]", "oversized"});

  DriveScaling s;
  s.rated_torque = 0.0;
  try {
    s.validate("slaves[3].scaling");
    BOOST_ERROR("no throw");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("slaves[3].scaling.rated_torque") != std::string::npos);
  }
  s = DriveScaling{};
  s.counts_per_rad = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(s.validate("x"), std::invalid_argument);
  BOOST_CHECK_NO_THROW(DriveScaling{}.validate("x"));
}

BOOST_AUTO_TEST_CASE(no_allocation_in_pack_unpack_and_scaling) {
  const PdoMapping m;
  const DriveScaling s;
  std::mt19937 g(7);
  std::array<std::uint8_t, PdoMapping::kMaxPdoBytes> rb{}, tb{};
  std::vector<RxPdo> rxs;
  for (int i = 0; i < 100; ++i) rxs.push_back(randomRx(g));
  double sink = 0.0;
  const long before = heapAllocations();
  for (int i = 0; i < 10000; ++i) {
    const RxPdo& r = rxs[static_cast<std::size_t>(i) % rxs.size()];
    m.packRx(r, rb.data());
    RxPdo r2;
    m.unpackRx(rb.data(), r2);
    const DriveCommand c = s.fromRx(r2, m);
    const RxPdo r3 = s.toRx(c);
    TxPdo t;
    t.position_actual = r3.target_position;
    m.packTx(t, tb.data());
    TxPdo t2;
    m.unpackTx(tb.data(), t2);
    sink += s.fromTx(t2, m).position + s.toTx(DriveFeedback{}).position_actual;
  }
  BOOST_TEST(heapAllocations() == before);
  BOOST_TEST(std::isfinite(sink));
}
