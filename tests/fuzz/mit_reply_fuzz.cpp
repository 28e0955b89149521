// MIT-mode reply decode (host side): any frame either fails with a status and
// leaves the output untouched, or decodes to finite values inside the motor's
// ranges whose re-encoding decodes to the very same values.
#include "fuzz_harness.hpp"
#include "mit_codecs.hpp"

#include <cmath>

#include "poise/drivers/can/mit_protocol.hpp"

using namespace poise::can;

using poise::fuzz::within;
namespace {
const MitMotorCodec& codec(int k) { return poise::fuzz::mitCodec(k); }
}  // namespace

namespace poise::fuzz {
std::size_t maxInputBytes() { return 14; }
std::vector<Bytes> fuzzSeeds() {
  std::vector<Bytes> s;
  for (int k = 0; k < 2; ++k) {
    for (bool status : {false, true}) {
      MitReply r;
      r.position = 1.0;
      r.velocity = -2.0;
      r.torque = 0.5;
      r.has_status = status;
      r.error_code = 2;
      CanFrame f;
      codec(k).encodeReply(r, f);
      Bytes b = bytesFromFrame(f);
      b.push_back(static_cast<std::uint8_t>(k));
      s.push_back(b);
    }
  }
  return s;
}
}  // namespace poise::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const CanFrame f = poise::fuzz::frameFromBytes(data, size);
  const MitMotorCodec& c = codec(size > 13 ? data[13] & 1 : 0);
  MitReply r;
  r.position = 123.0;
  const MitDecodeStatus st = c.decodeReply(f, r);
  if (st != MitDecodeStatus::kOk) {
    FUZZ_CHECK(r.position == 123.0);
    return 0;
  }
  const MitMotorLimits& L = c.limits();
  FUZZ_CHECK(f.valid() && !f.extended && !f.rtr && (f.dlc == 6 || f.dlc == 8));
  FUZZ_CHECK(r.motor_id == c.motorId());
  FUZZ_CHECK(within(r.position, L.p_min, L.p_max));
  FUZZ_CHECK(within(r.velocity, L.v_min, L.v_max));
  FUZZ_CHECK(within(r.torque, L.t_min, L.t_max));
  FUZZ_CHECK(r.has_status == (f.dlc == 8));
  CanFrame again;
  c.encodeReply(r, again, f.id);
  MitReply r2;
  FUZZ_CHECK(c.decodeReply(again, r2) == MitDecodeStatus::kOk);
  FUZZ_CHECK(r2.position == r.position && r2.velocity == r.velocity && r2.torque == r.torque);
  FUZZ_CHECK(again == f);  // codes survive the SI round trip bit-exactly
  return 0;
}
