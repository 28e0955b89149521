// MIT-mode protocol tests: the documented bit layout on hand-made vectors,
// fixed-point round trips over the full ranges (endpoints exact, error ≤ half a
// step), clamping, NaN/inf handling, special frames, decode status codes, limit
// validation, and a fixed-seed fuzz of ≥ 100k random commands and ≥ 200k random
// garbage frames into both decoders (never a crash, never a non-finite or
// out-of-range value). The file counts heap allocations (global operator new
// and glibc malloc) to assert that encode/decode never allocate.
#define BOOST_TEST_MODULE mit_protocol
#include <boost/test/unit_test.hpp>

#include "poise/drivers/can/mit_protocol.hpp"

#include <atomic>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <stdexcept>
#include <string>

#include "support/allocation_counter.hpp"

using poise::test::heapAllocations;


// Printers for Boost.Test diagnostics.
namespace poise {
namespace can {
std::ostream& operator<<(std::ostream& os, const CanFrame& f) {
  os << (f.extended ? "ext " : "std ") << std::hex << "0x" << f.id << (f.rtr ? " rtr" : "") << " ["
     << std::dec << int(f.dlc) << "]" << std::hex;
  for (int i = 0; i < f.dlc && i < 8; ++i) os << ' ' << int(f.data[i]);
  return os << std::dec;
}
std::ostream& operator<<(std::ostream& os, MitEncodeStatus s) { return os << to_string(s); }
std::ostream& operator<<(std::ostream& os, MitDecodeStatus s) { return os << to_string(s); }
std::ostream& operator<<(std::ostream& os, MitSpecial s) { return os << to_string(s); }
}  // namespace can
}  // namespace poise

using namespace poise::can;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Limits under which every code equals its value (lo = 0, hi = 2^bits − 1).
MitMotorLimits identityLimits() {
  MitMotorLimits L;
  L.p_min = 0.0;
  L.p_max = 65535.0;
  L.v_min = 0.0;
  L.v_max = 4095.0;
  L.kp_max = 4095.0;
  L.kd_max = 4095.0;
  L.t_min = 0.0;
  L.t_max = 4095.0;
  return L;
}

/// An asymmetric, realistic motor (AK80-9-like ranges shifted off-centre).
MitMotorLimits akLimits() {
  MitMotorLimits L;
  L.p_min = -12.5;
  L.p_max = 12.5;
  L.v_min = -50.0;
  L.v_max = 45.0;
  L.kp_max = 500.0;
  L.kd_max = 5.0;
  L.t_min = -18.0;
  L.t_max = 24.0;
  return L;
}

CanFrame frameOf(std::uint32_t id, std::initializer_list<int> bytes) {
  CanFrame f;
  f.id = id;
  std::uint8_t i = 0;
  for (int b : bytes) f.data[i++] = static_cast<std::uint8_t>(b);
  f.dlc = i;
  return f;
}

bool inClosed(double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; }

void requireThrowsNaming(const MitMotorLimits& L, const std::string& field) {
  try {
    L.validate();
    BOOST_ERROR("validate() did not throw for " << field);
  } catch (const std::invalid_argument& e) {
    BOOST_TEST_INFO("message: " << e.what());
    BOOST_TEST(std::string(e.what()).find("MitMotorLimits." + field) != std::string::npos);
  }
  BOOST_CHECK_THROW(MitMotorCodec(1, L), std::invalid_argument);
}

}  // namespace

// ---------------------------------------------------------------------------
BOOST_AUTO_TEST_CASE(limits_validation_names_the_field) {
  BOOST_CHECK_NO_THROW(MitMotorLimits{}.validate());
  BOOST_CHECK_NO_THROW(akLimits().validate());
  MitMotorLimits L;
  L = {}; L.p_max = L.p_min;       requireThrowsNaming(L, "p_max");
  L = {}; L.p_min = kNaN;          requireThrowsNaming(L, "p_min");
  L = {}; L.v_max = kInf;          requireThrowsNaming(L, "v_max");
  L = {}; L.v_min = 100.0;         requireThrowsNaming(L, "v_max");
  L = {}; L.kp_max = 0.0;          requireThrowsNaming(L, "kp_max");
  L = {}; L.kp_max = kNaN;         requireThrowsNaming(L, "kp_max");
  L = {}; L.kd_max = -1.0;         requireThrowsNaming(L, "kd_max");
  L = {}; L.t_min = -kInf;         requireThrowsNaming(L, "t_min");
  L = {}; L.t_max = -20.0;         requireThrowsNaming(L, "t_max");
  L = {}; L.t_min = -1.7e308; L.t_max = 1.7e308; requireThrowsNaming(L, "t_max");  // span overflows
}

BOOST_AUTO_TEST_CASE(command_bit_layout_matches_the_documentation) {
  const MitMotorCodec codec(0x2A, identityLimits());
  CanFrame f;
  const MitCommand cmd{0x1234, 0x567, 0x89A, 0xBCD, 0xEF0};
  BOOST_TEST(codec.encodeCommand(cmd, f) == MitEncodeStatus::kOk);
  BOOST_TEST(f.id == 0x2Au);
  BOOST_TEST(!f.extended);
  BOOST_TEST(!f.rtr);
  BOOST_TEST(f.dlc == 8);
  const std::uint8_t expected[8] = {0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0};
  for (int i = 0; i < 8; ++i) BOOST_TEST(f.data[i] == expected[i], "byte " << i);

  MitCommand back;
  BOOST_TEST(codec.decodeCommand(f, back) == MitDecodeStatus::kOk);
  BOOST_TEST(back.position == 0x1234);
  BOOST_TEST(back.velocity == 0x567);
  BOOST_TEST(back.kp == 0x89A);
  BOOST_TEST(back.kd == 0xBCD);
  BOOST_TEST(back.torque == 0xEF0);
}

BOOST_AUTO_TEST_CASE(reply_bit_layout_matches_the_documentation) {
  const MitMotorCodec codec(0x05, identityLimits());
  MitReply r;
  // 8-byte reply: id, p 0x1234, v 0x567, t 0x89A, temperature 0x3C, error 0x01
  BOOST_TEST(codec.decodeReply(frameOf(0x000, {0x05, 0x12, 0x34, 0x56, 0x78, 0x9A, 0x3C, 0x01}), r) ==
             MitDecodeStatus::kOk);
  BOOST_TEST(r.motor_id == 0x05);
  BOOST_TEST(r.position == 0x1234);
  BOOST_TEST(r.velocity == 0x567);
  BOOST_TEST(r.torque == 0x89A);
  BOOST_TEST(r.has_status);
  BOOST_TEST(r.temperature == 0x3C);
  BOOST_TEST(r.error_code == 0x01);

  // 6-byte reply (mini-cheetah): no status bytes
  MitReply r6;
  BOOST_TEST(codec.decodeReply(frameOf(0x7FF, {0x05, 0xFF, 0xFF, 0x00, 0x0F, 0xFF}), r6) ==
             MitDecodeStatus::kOk);
  BOOST_TEST(r6.position == 65535.0);
  BOOST_TEST(r6.velocity == 0.0);
  BOOST_TEST(r6.torque == 4095.0);
  BOOST_TEST(!r6.has_status);

  // encodeReply reproduces the same bytes
  MitReply src;
  src.position = 0x1234;
  src.velocity = 0x567;
  src.torque = 0x89A;
  src.has_status = true;
  src.temperature = 0x3C;
  src.error_code = 0x01;
  CanFrame f;
  BOOST_TEST(codec.encodeReply(src, f, 0x123) == MitEncodeStatus::kOk);
  BOOST_TEST(f == frameOf(0x123, {0x05, 0x12, 0x34, 0x56, 0x78, 0x9A, 0x3C, 0x01}));
  src.has_status = false;
  BOOST_TEST(codec.encodeReply(src, f) == MitEncodeStatus::kOk);
  BOOST_TEST(f.dlc == 6);
}

BOOST_AUTO_TEST_CASE(fixed_point_endpoints_are_exact) {
  const MitMotorLimits L = akLimits();
  const struct { double lo, hi; int bits; } fields[] = {
      {L.p_min, L.p_max, 16}, {L.v_min, L.v_max, 12}, {0.0, L.kp_max, 12},
      {0.0, L.kd_max, 12},    {L.t_min, L.t_max, 12}, {-0.1, 0.3, 12}, {1e-6, 3e-6, 16}};
  for (const auto& fl : fields) {
    const std::uint32_t full = (1u << fl.bits) - 1u;
    bool clamped = false;
    BOOST_TEST(mitFloatToUint(fl.lo, fl.lo, fl.hi, fl.bits, &clamped) == 0u);
    BOOST_TEST(mitFloatToUint(fl.hi, fl.lo, fl.hi, fl.bits, &clamped) == full);
    BOOST_TEST(!clamped);
    BOOST_TEST(mitUintToFloat(0, fl.lo, fl.hi, fl.bits) == fl.lo);
    BOOST_TEST(mitUintToFloat(full, fl.lo, fl.hi, fl.bits) == fl.hi);
    // every code round-trips exactly: encode(decode(u)) == u
    for (std::uint32_t u = 0; u <= full; ++u) {
      const double x = mitUintToFloat(u, fl.lo, fl.hi, fl.bits);
      if (mitFloatToUint(x, fl.lo, fl.hi, fl.bits) != u) {
        BOOST_ERROR("code " << u << " of " << fl.bits << " bits over [" << fl.lo << ", " << fl.hi
                            << "] does not round-trip");
        break;
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(round_trip_within_half_a_step_over_the_full_ranges) {
  const MitMotorCodec codec(7, akLimits());
  const MitMotorLimits& L = codec.limits();
  const double tol = 0.5 * (1.0 + 1e-9);
  constexpr int kN = 20001;
  double worst[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < kN; ++i) {
    const double s = static_cast<double>(i) / (kN - 1);
    // different phases per field so the combinations vary
    auto lerp = [](double lo, double hi, double f) { return lo + (hi - lo) * f; };
    const double f2 = std::fmod(s * 7.0, 1.0), f3 = std::fmod(s * 13.0, 1.0), f4 = std::fmod(s * 3.0, 1.0),
                 f5 = std::fmod(s * 11.0, 1.0);
    const MitCommand cmd{lerp(L.p_min, L.p_max, s), lerp(L.v_min, L.v_max, f2), lerp(0, L.kp_max, f3),
                         lerp(0, L.kd_max, f4), lerp(L.t_min, L.t_max, f5)};
    CanFrame f;
    const MitEncodeStatus st = codec.encodeCommand(cmd, f);
    // the only permitted adjustment: the special-frame guard (never hit here)
    BOOST_REQUIRE(st == MitEncodeStatus::kOk);
    MitCommand back;
    BOOST_REQUIRE(codec.decodeCommand(f, back) == MitDecodeStatus::kOk);
    worst[0] = std::max(worst[0], std::abs(back.position - cmd.position) / codec.positionStep());
    worst[1] = std::max(worst[1], std::abs(back.velocity - cmd.velocity) / codec.velocityStep());
    worst[2] = std::max(worst[2], std::abs(back.kp - cmd.kp) / codec.kpStep());
    worst[3] = std::max(worst[3], std::abs(back.kd - cmd.kd) / codec.kdStep());
    worst[4] = std::max(worst[4], std::abs(back.torque - cmd.torque) / codec.torqueStep());

    // reply path over the same values
    MitReply rep;
    rep.position = cmd.position;
    rep.velocity = cmd.velocity;
    rep.torque = cmd.torque;
    rep.has_status = (i % 2) == 0;
    BOOST_REQUIRE(codec.encodeReply(rep, f) == MitEncodeStatus::kOk);
    MitReply rb;
    BOOST_REQUIRE(codec.decodeReply(f, rb) == MitDecodeStatus::kOk);
    BOOST_REQUIRE(std::abs(rb.position - rep.position) <= tol * codec.positionStep());
    BOOST_REQUIRE(std::abs(rb.velocity - rep.velocity) <= tol * codec.velocityStep());
    BOOST_REQUIRE(std::abs(rb.torque - rep.torque) <= tol * codec.torqueStep());
  }
  for (double w : worst) BOOST_TEST(w <= tol);
  BOOST_TEST(worst[0] > 0.4);  // the sweep actually probes between codes

  // endpoints exact through the whole codec
  CanFrame f;
  MitCommand back;
  BOOST_TEST(codec.encodeCommand({L.p_min, L.v_min, 0.0, 0.0, L.t_min}, f) == MitEncodeStatus::kOk);
  BOOST_TEST(codec.decodeCommand(f, back) == MitDecodeStatus::kOk);
  BOOST_TEST(back.position == L.p_min);
  BOOST_TEST(back.velocity == L.v_min);
  BOOST_TEST(back.kp == 0.0);
  BOOST_TEST(back.kd == 0.0);
  BOOST_TEST(back.torque == L.t_min);
  BOOST_TEST(codec.encodeCommand({L.p_max, L.v_max, L.kp_max, L.kd_max, 0.0}, f) == MitEncodeStatus::kOk);
  BOOST_TEST(codec.decodeCommand(f, back) == MitDecodeStatus::kOk);
  BOOST_TEST(back.position == L.p_max);
  BOOST_TEST(back.velocity == L.v_max);
  BOOST_TEST(back.kp == L.kp_max);
  BOOST_TEST(back.kd == L.kd_max);
  BOOST_TEST(codec.encodeCommand({0.0, 0.0, 0.0, 0.0, L.t_max}, f) == MitEncodeStatus::kOk);
  BOOST_TEST(codec.decodeCommand(f, back) == MitDecodeStatus::kOk);
  BOOST_TEST(back.torque == L.t_max);
}

BOOST_AUTO_TEST_CASE(out_of_range_values_clamp) {
  const MitMotorCodec codec(3, akLimits());
  const MitMotorLimits& L = codec.limits();
  CanFrame f;
  MitCommand back;
  BOOST_TEST(codec.encodeCommand({100.0, -1e9, 1e6, -3.0, 1e300}, f) == MitEncodeStatus::kClamped);
  BOOST_TEST(codec.decodeCommand(f, back) == MitDecodeStatus::kOk);
  BOOST_TEST(back.position == L.p_max);
  BOOST_TEST(back.velocity == L.v_min);
  BOOST_TEST(back.kp == L.kp_max);
  BOOST_TEST(back.kd == 0.0);
  BOOST_TEST(back.torque == L.t_max);
  BOOST_TEST(codec.encodeCommand({-100.0, 1e9, -1.0, 1e6, -1e300}, f) == MitEncodeStatus::kClamped);
  BOOST_TEST(codec.decodeCommand(f, back) == MitDecodeStatus::kOk);
  BOOST_TEST(back.position == L.p_min);
  BOOST_TEST(back.velocity == L.v_max);
  BOOST_TEST(back.kp == 0.0);
  BOOST_TEST(back.kd == L.kd_max);
  BOOST_TEST(back.torque == L.t_min);
  // just beyond an endpoint
  BOOST_TEST(codec.encodeCommand({std::nextafter(L.p_max, 1e9), 0, 0, 0, 0}, f) == MitEncodeStatus::kClamped);
  BOOST_TEST(codec.encodeCommand({L.p_max, 0, 0, 0, 0}, f) == MitEncodeStatus::kOk);
}

BOOST_AUTO_TEST_CASE(non_finite_inputs_encode_the_safe_command) {
  const MitMotorCodec codec(9, akLimits());
  const double bad[] = {kNaN, kInf, -kInf};
  for (int field = 0; field < 5; ++field) {
    for (double b : bad) {
      MitCommand cmd{1.0, 2.0, 30.0, 1.0, 5.0};
      double* slots[5] = {&cmd.position, &cmd.velocity, &cmd.kp, &cmd.kd, &cmd.torque};
      *slots[field] = b;
      CanFrame f;
      BOOST_TEST(codec.encodeCommand(cmd, f) == MitEncodeStatus::kNonFinite);
      BOOST_TEST(f.valid());
      BOOST_TEST(f.dlc == 8);
      BOOST_TEST(f.id == 9u);
      BOOST_TEST(MitMotorCodec::classifySpecial(f) == MitSpecial::kNone);
      MitCommand back;
      BOOST_REQUIRE(codec.decodeCommand(f, back) == MitDecodeStatus::kOk);
      BOOST_TEST(back.kp == 0.0);
      BOOST_TEST(back.kd == 0.0);
      BOOST_TEST(std::abs(back.torque) <= 0.5 * codec.torqueStep() + 1e-12);  // nearest code to 0 N·m
      BOOST_TEST(std::abs(back.position) <= 0.5 * codec.positionStep() + 1e-12);
      BOOST_TEST(std::abs(back.velocity) <= 0.5 * codec.velocityStep() + 1e-12);
    }
  }
  // a range that excludes 0: p, v clamp to the nearest endpoint, still non_finite
  MitMotorLimits L = akLimits();
  L.p_min = 1.0;
  L.p_max = 2.0;
  L.t_min = 0.5;
  const MitMotorCodec shifted(9, L);
  CanFrame f;
  BOOST_TEST(shifted.encodeCommand({kNaN, 0, 0, 0, 0}, f) == MitEncodeStatus::kNonFinite);
  MitCommand back;
  BOOST_TEST(shifted.decodeCommand(f, back) == MitDecodeStatus::kOk);
  BOOST_TEST(back.position == 1.0);
  BOOST_TEST(back.torque == 0.5);
  BOOST_TEST(back.kp == 0.0);
  // reply encoder: non-finite → zeros, flagged
  MitReply r;
  r.velocity = kNaN;
  BOOST_TEST(codec.encodeReply(r, f) == MitEncodeStatus::kNonFinite);
}

BOOST_AUTO_TEST_CASE(special_frames) {
  const MitMotorCodec codec(0x11, MitMotorLimits{});
  const CanFrame enter = codec.enterMotorModeFrame();
  const CanFrame exit = codec.exitMotorModeFrame();
  const CanFrame zero = codec.setZeroFrame();
  BOOST_TEST(enter == frameOf(0x11, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC}));
  BOOST_TEST(exit == frameOf(0x11, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD}));
  BOOST_TEST(zero == frameOf(0x11, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE}));
  BOOST_TEST(MitMotorCodec::classifySpecial(enter) == MitSpecial::kEnterMotorMode);
  BOOST_TEST(MitMotorCodec::classifySpecial(exit) == MitSpecial::kExitMotorMode);
  BOOST_TEST(MitMotorCodec::classifySpecial(zero) == MitSpecial::kSetZero);
  BOOST_TEST(MitMotorCodec::classifySpecial(frameOf(0x11, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFB})) ==
             MitSpecial::kNone);
  BOOST_TEST(MitMotorCodec::classifySpecial(frameOf(0x11, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC})) ==
             MitSpecial::kNone);  // dlc 7
  CanFrame ext = enter;
  ext.extended = true;
  BOOST_TEST(MitMotorCodec::classifySpecial(ext) == MitSpecial::kNone);
  MitCommand c;
  BOOST_TEST(codec.decodeCommand(enter, c) == MitDecodeStatus::kSpecialFrame);
  BOOST_TEST(codec.decodeCommand(zero, c) == MitDecodeStatus::kSpecialFrame);
  BOOST_TEST(std::string(to_string(MitSpecial::kSetZero)) == "set_zero");

  // A command at every maximum would alias FF…FF FC..FF: the encoder steps t down.
  const MitMotorLimits& L = codec.limits();
  for (double t : {L.t_max, L.t_max - 1.0 * codec.torqueStep(), L.t_max - 2.0 * codec.torqueStep(),
                   L.t_max - 3.0 * codec.torqueStep()}) {
    CanFrame f;
    BOOST_TEST(codec.encodeCommand({L.p_max, L.v_max, L.kp_max, L.kd_max, t}, f) == MitEncodeStatus::kClamped);
    BOOST_TEST(MitMotorCodec::classifySpecial(f) == MitSpecial::kNone);
    BOOST_TEST(f.data[7] == 0xFB);
    BOOST_TEST(codec.decodeCommand(f, c) == MitDecodeStatus::kOk);
    BOOST_TEST(c.torque >= L.t_max - 4.0 * codec.torqueStep() - 1e-12);
  }
  CanFrame f;
  BOOST_TEST(codec.encodeCommand({L.p_max, L.v_max, L.kp_max, L.kd_max, L.t_max - 4.0 * codec.torqueStep()}, f) ==
             MitEncodeStatus::kOk);
  BOOST_TEST(f.data[7] == 0xFB);
}

BOOST_AUTO_TEST_CASE(decode_status_codes) {
  const MitMotorCodec codec(0x21, MitMotorLimits{});
  MitReply r;
  r.position = 123.0;  // sentinel: untouched on failure
  CanFrame f = frameOf(0, {0x21, 1, 2, 3, 4, 5, 6, 7});
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    f.dlc = dlc;
    const MitDecodeStatus s = codec.decodeReply(f, r);
    BOOST_TEST((s == ((dlc == 6 || dlc == 8) ? MitDecodeStatus::kOk : MitDecodeStatus::kWrongDlc)),
               "dlc " << int(dlc) << " -> " << to_string(s));
  }
  r.position = 123.0;
  f.dlc = 9;
  BOOST_TEST(codec.decodeReply(f, r) == MitDecodeStatus::kInvalidFrame);
  f.dlc = 8;
  f.data[0] = 0x22;
  BOOST_TEST(codec.decodeReply(f, r) == MitDecodeStatus::kWrongId);
  f.data[0] = 0x21;
  f.extended = true;
  BOOST_TEST(codec.decodeReply(f, r) == MitDecodeStatus::kExtendedFrame);
  f.extended = false;
  f.rtr = true;
  BOOST_TEST(codec.decodeReply(f, r) == MitDecodeStatus::kRemoteFrame);
  f.rtr = false;
  f.id = 0x800;  // not a valid 11-bit id
  BOOST_TEST(codec.decodeReply(f, r) == MitDecodeStatus::kInvalidFrame);
  BOOST_TEST(r.position == 123.0);

  MitCommand c;
  c.kp = 77.0;
  CanFrame cmd;
  codec.encodeCommand(MitCommand{}, cmd);
  cmd.id = 0x22;
  BOOST_TEST(codec.decodeCommand(cmd, c) == MitDecodeStatus::kWrongId);
  cmd.id = 0x21;
  cmd.dlc = 6;
  BOOST_TEST(codec.decodeCommand(cmd, c) == MitDecodeStatus::kWrongDlc);
  BOOST_TEST(c.kp == 77.0);
  BOOST_TEST(std::string(to_string(MitDecodeStatus::kWrongDlc)) == "wrong_dlc");
  BOOST_TEST(std::string(to_string(MitEncodeStatus::kNonFinite)) == "non_finite");
}

BOOST_AUTO_TEST_CASE(randomized_commands_and_garbage_frames) {
  std::mt19937_64 rng(0x5EEDC0DEULL);
  const MitMotorCodec codec(0x03, akLimits());
  const MitMotorLimits& L = codec.limits();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> byte(0, 255);
  auto randomValue = [&](double lo, double hi) {
    const double u = unit(rng);
    if (u < 0.02) return kNaN;
    if (u < 0.03) return unit(rng) < 0.5 ? kInf : -kInf;
    if (u < 0.10) return (unit(rng) - 0.5) * 1e12;               // far out of range
    if (u < 0.15) return unit(rng) < 0.5 ? lo : hi;              // endpoints
    return lo - 0.1 * (hi - lo) + 1.2 * (hi - lo) * unit(rng);   // in and slightly beyond
  };

  // 1) ≥ 100k random commands: the frame is always decodable and in range;
  //    finite in-range inputs round-trip within half a step.
  constexpr int kCommands = 150000;
  int n_ok = 0, n_clamped = 0, n_nonfinite = 0;
  for (int i = 0; i < kCommands; ++i) {
    const MitCommand cmd{randomValue(L.p_min, L.p_max), randomValue(L.v_min, L.v_max), randomValue(0, L.kp_max),
                         randomValue(0, L.kd_max), randomValue(L.t_min, L.t_max)};
    CanFrame f;
    const MitEncodeStatus st = codec.encodeCommand(cmd, f);
    BOOST_REQUIRE(f.valid());
    BOOST_REQUIRE(MitMotorCodec::classifySpecial(f) == MitSpecial::kNone);
    MitCommand back;
    BOOST_REQUIRE(codec.decodeCommand(f, back) == MitDecodeStatus::kOk);
    BOOST_REQUIRE(inClosed(back.position, L.p_min, L.p_max));
    BOOST_REQUIRE(inClosed(back.velocity, L.v_min, L.v_max));
    BOOST_REQUIRE(inClosed(back.kp, 0.0, L.kp_max));
    BOOST_REQUIRE(inClosed(back.kd, 0.0, L.kd_max));
    BOOST_REQUIRE(inClosed(back.torque, L.t_min, L.t_max));
    if (st == MitEncodeStatus::kNonFinite) {
      ++n_nonfinite;
      BOOST_REQUIRE(back.kp == 0.0 && back.kd == 0.0);
      BOOST_REQUIRE(std::abs(back.torque) <= 0.5 * codec.torqueStep() + 1e-12);
    } else if (st == MitEncodeStatus::kClamped) {
      ++n_clamped;
    } else {
      ++n_ok;
      const double tol = 0.5 * (1.0 + 1e-9);
      BOOST_REQUIRE(std::abs(back.position - cmd.position) <= tol * codec.positionStep());
      BOOST_REQUIRE(std::abs(back.velocity - cmd.velocity) <= tol * codec.velocityStep());
      BOOST_REQUIRE(std::abs(back.kp - cmd.kp) <= tol * codec.kpStep());
      BOOST_REQUIRE(std::abs(back.kd - cmd.kd) <= tol * codec.kdStep());
      BOOST_REQUIRE(std::abs(back.torque - cmd.torque) <= tol * codec.torqueStep());
    }
  }
  BOOST_TEST_MESSAGE("random commands: ok " << n_ok << ", clamped " << n_clamped << ", non_finite " << n_nonfinite);
  BOOST_TEST(n_ok > 1000);
  BOOST_TEST(n_clamped > 1000);
  BOOST_TEST(n_nonfinite > 1000);

  // 2) ≥ 200k garbage frames (random id/flags/dlc 0..15/bytes, ~1/4 addressed
  //    to this motor) into both decoders: never a crash, NaN or out-of-range.
  constexpr int kGarbage = 250000;
  int reply_ok = 0, command_ok = 0;
  for (int i = 0; i < kGarbage; ++i) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(rng());
    if (unit(rng) < 0.25) f.id = 0x03;
    else if (unit(rng) < 0.5) f.id &= CanFrame::kMaxStandardId;
    f.extended = unit(rng) < 0.1;
    f.rtr = unit(rng) < 0.05;
    f.dlc = static_cast<std::uint8_t>(unit(rng) < 0.5 ? 8 : (rng() % 16));
    for (auto& b : f.data) b = static_cast<std::uint8_t>(byte(rng));
    if (unit(rng) < 0.3) f.data[0] = 0x03;
    MitReply r;
    if (codec.decodeReply(f, r) == MitDecodeStatus::kOk) {
      ++reply_ok;
      BOOST_REQUIRE(inClosed(r.position, L.p_min, L.p_max));
      BOOST_REQUIRE(inClosed(r.velocity, L.v_min, L.v_max));
      BOOST_REQUIRE(inClosed(r.torque, L.t_min, L.t_max));
      BOOST_REQUIRE(r.motor_id == 0x03);
    }
    MitCommand c;
    const MitDecodeStatus cs = codec.decodeCommand(f, c);
    if (cs == MitDecodeStatus::kOk) {
      ++command_ok;
      BOOST_REQUIRE(inClosed(c.position, L.p_min, L.p_max));
      BOOST_REQUIRE(inClosed(c.velocity, L.v_min, L.v_max));
      BOOST_REQUIRE(inClosed(c.kp, 0.0, L.kp_max));
      BOOST_REQUIRE(inClosed(c.kd, 0.0, L.kd_max));
      BOOST_REQUIRE(inClosed(c.torque, L.t_min, L.t_max));
      // re-encoding a decoded command reproduces the frame bit-exactly
      CanFrame again;
      codec.encodeCommand(c, again);
      BOOST_REQUIRE(again == f);
    }
    (void)MitMotorCodec::classifySpecial(f);
  }
  BOOST_TEST_MESSAGE("garbage frames: reply ok " << reply_ok << ", command ok " << command_ok);
  BOOST_TEST(reply_ok > 1000);
  BOOST_TEST(command_ok > 1000);
}

BOOST_AUTO_TEST_CASE(encode_and_decode_do_not_allocate) {
  const MitMotorCodec codec(0x03, akLimits());
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  // pre-generate inputs outside the counted region
  MitCommand cmds[256];
  CanFrame garbage[256];
  for (int i = 0; i < 256; ++i) {
    cmds[i] = {u(rng), u(rng), u(rng) * 20, u(rng), i % 17 == 0 ? kNaN : u(rng)};
    garbage[i].id = rng() & 0x7FF;
    garbage[i].dlc = static_cast<std::uint8_t>(rng() % 10);
    for (auto& b : garbage[i].data) b = static_cast<std::uint8_t>(rng());
  }
  double sink = 0.0;
  const long before = heapAllocations();
  for (int rep = 0; rep < 40; ++rep) {
    for (int i = 0; i < 256; ++i) {
      CanFrame f;
      codec.encodeCommand(cmds[i], f);
      MitCommand c;
      if (codec.decodeCommand(f, c) == MitDecodeStatus::kOk) sink += c.torque;
      MitReply r;
      if (codec.decodeReply(garbage[i], r) == MitDecodeStatus::kOk) sink += r.position;
      r.has_status = true;
      codec.encodeReply(r, f);
      sink += static_cast<double>(MitMotorCodec::classifySpecial(f));
      const CanFrame e = codec.enterMotorModeFrame();
      sink += e.data[7];
    }
  }
  const long after = heapAllocations();
  BOOST_TEST(after == before);
  BOOST_TEST(std::isfinite(sink));
  // the counter is live: a real allocation is seen
  {
    volatile int* probe = new int(1);
    delete probe;
  }
  BOOST_TEST(heapAllocations() > after);
}

BOOST_AUTO_TEST_CASE(all_ones_command_is_reserved_not_maximum) {
  // encodeCommand never sends FF×8 (it lowers t); the motor side must not read
  // it as "p, v, kp, kd, t all at their maxima" (regression from mit_command_fuzz).
  const MitMotorCodec codec(3, MitMotorLimits{});
  CanFrame f;
  f.id = 3;
  f.dlc = 8;
  for (auto& b : f.data) b = 0xFF;
  MitCommand c;
  c.kp = -1.0;
  BOOST_TEST((codec.decodeCommand(f, c) == MitDecodeStatus::kSpecialFrame));
  BOOST_TEST(c.kp == -1.0);
  BOOST_TEST((MitMotorCodec::classifySpecial(f) == MitSpecial::kNone));
  // The largest command the encoder produces still decodes.
  CanFrame top;
  BOOST_TEST((codec.encodeCommand(MitCommand{1e9, 1e9, 1e9, 1e9, 1e9}, top) == MitEncodeStatus::kClamped));
  BOOST_TEST((codec.decodeCommand(top, c) == MitDecodeStatus::kOk));
  BOOST_TEST(c.kp == 500.0);
}
