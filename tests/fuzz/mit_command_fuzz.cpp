// MIT-mode command decode (motor side, the virtual robot): any frame either
// fails with a status, or decodes to finite values inside the ranges whose
// re-encoding gives back the same frame; special frames are never commands.
#include "fuzz_harness.hpp"
#include "mit_codecs.hpp"

#include <cmath>

#include "poise/emulation/mit_motor_emulator.hpp"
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
    CanFrame f;
    codec(k).encodeCommand(MitCommand{0.1, -1.0, 50.0, 1.0, 2.0}, f);
    Bytes b = bytesFromFrame(f);
    b.push_back(static_cast<std::uint8_t>(k));
    s.push_back(b);
    b = bytesFromFrame(codec(k).enterMotorModeFrame());
    b.push_back(static_cast<std::uint8_t>(k));
    s.push_back(b);
  }
  return s;
}
}  // namespace poise::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const CanFrame f = poise::fuzz::frameFromBytes(data, size);
  const int k = size > 13 ? data[13] & 1 : 0;
  const MitMotorCodec& c = codec(k);
  MitCommand cmd;
  cmd.kp = -7.0;
  const MitDecodeStatus st = c.decodeCommand(f, cmd);
  if (st == MitDecodeStatus::kOk) {
    const MitMotorLimits& L = c.limits();
    FUZZ_CHECK(f.valid() && f.id == c.motorId() && f.dlc == 8 && !f.rtr && !f.extended);
    FUZZ_CHECK(MitMotorCodec::classifySpecial(f) == MitSpecial::kNone);
    FUZZ_CHECK(within(cmd.position, L.p_min, L.p_max));
    FUZZ_CHECK(within(cmd.velocity, L.v_min, L.v_max));
    FUZZ_CHECK(within(cmd.kp, 0.0, L.kp_max));
    FUZZ_CHECK(within(cmd.kd, 0.0, L.kd_max));
    FUZZ_CHECK(within(cmd.torque, L.t_min, L.t_max));
    CanFrame again;
    FUZZ_CHECK(c.encodeCommand(cmd, again) != MitEncodeStatus::kNonFinite);
    FUZZ_CHECK(again == f);
  } else {
    FUZZ_CHECK(cmd.kp == -7.0);
  }
  // The emulated motor on the same frame: answers exactly the accepted frames.
  static MitMotorEmulator motor[2] = {MitMotorEmulator(codec(0).motorId(), codec(0).limits()), MitMotorEmulator(codec(1).motorId(), codec(1).limits())};
  CanFrame reply;
  const MitEmulatorEvent e = motor[k].handle(f, reply);
  if (st == MitDecodeStatus::kOk) FUZZ_CHECK(e == MitEmulatorEvent::kCommand);
  if (e != MitEmulatorEvent::kIgnored && e != MitEmulatorEvent::kRejected) {
    FUZZ_CHECK(reply.valid() && reply.dlc == 8 && reply.data[0] == c.motorId());
    FUZZ_CHECK(std::isfinite(motor[k].appliedTorque(0.0, 0.0)));
  }
  return 0;
}
