// CAN-over-UDP (cannelloni v2) datagram parse: validateDatagram() either
// rejects the bytes or accepts exactly `count` frames that decodeFrameAt()
// walks without reading past the end, ending at the last byte, each a
// valid() classic frame.
#include "fuzz_harness.hpp"

#include "poise/drivers/can/can_udp_transport.hpp"

using namespace poise::can;

namespace poise::fuzz {
std::size_t maxInputBytes() { return 96; }
std::vector<Bytes> fuzzSeeds() {
  // Header v2 DATA seq 7 count 3: a standard frame, an extended RTR, an error frame.
  return {Bytes{2, 0, 7, 0, 3,                              //
                0x00, 0x00, 0x01, 0x23, 3, 0xAA, 0xBB, 0xCC,  // std 0x123, 3 bytes
                0xC1, 0x23, 0x45, 0x67, 4,                    // EFF | RTR, dlc 4, no data
                0x20, 0x00, 0x00, 0x01, 8, 1, 2, 3, 4, 5, 6, 7, 8},
          Bytes{2, 0, 0, 0, 0},
          Bytes{2, 0, 255, 0, 1, 0x80, 0x00, 0x00, 0x10, 8, 1, 2, 3, 4, 5, 6, 7, 8}};
}
}  // namespace poise::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::uint16_t count = 0;
  const CanUdpTransport::Verdict v = CanUdpTransport::validateDatagram(data, size, count);
  if (v != CanUdpTransport::Verdict::kOk) return 0;
  FUZZ_CHECK(size >= CanUdpTransport::kHeaderBytes && size <= CanUdpTransport::kMaxDatagramBytes);
  std::size_t pos = CanUdpTransport::kHeaderBytes;
  for (std::uint32_t i = 0; i < count; ++i) {
    FUZZ_CHECK(pos + 5 <= size);
    CanFrame f;
    if (CanUdpTransport::decodeFrameAt(data, pos, f)) FUZZ_CHECK(f.valid());
    FUZZ_CHECK(pos <= size);
  }
  FUZZ_CHECK(pos == size);
  return 0;
}
