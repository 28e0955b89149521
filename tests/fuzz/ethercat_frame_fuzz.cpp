// EtherCAT frame / datagram parse and the emulated slave segment's in-place
// processing: FrameParser either rejects the frame or returns datagrams that
// lie inside it and account for every byte; the segment (12 CiA 402 drives +
// 3 sensor slaves) processes any frame without reading or writing outside it
// and, on kOk, leaves the frame's structure (headers) unchanged.
#include "fuzz_harness.hpp"

#include <cstring>
#include <vector>

#include "poise/drivers/ethercat/ethercat_frame.hpp"
#include "poise/drivers/ethercat/ethercat_udp.hpp"
#include "poise/drivers/ethercat/sensor_pdo.hpp"

using namespace poise::ethercat;

namespace {
std::vector<EthercatSlaveConfig> slaves() {
  std::vector<EthercatSlaveConfig> s(12, EthercatSlaveConfig{});
  for (int k = 0; k < 3; ++k) s.push_back({sensorPdoMapping(), {}});
  return s;
}
EthercatUdpSlaveSegment& segment() {
  static EthercatUdpSlaveSegment seg([] {
    EthercatUdpSlaveConfig c;
    c.bind_port = 0;
    c.slaves = slaves();
    return c;
  }());
  return seg;
}
}  // namespace

namespace poise::fuzz {
std::size_t maxInputBytes() { return kMaxFrameBytes; }
std::vector<Bytes> fuzzSeeds() {
  std::vector<Bytes> s;
  const ProcessImageLayout layout(slaves(), 0x00010000, "fuzz");
  {
    Bytes b(kMaxFrameBytes);
    FrameBuilder fb(b.data(), b.size());
    fb.add(EcatCommand::kLrw, 1, layout.logicalAddress(), static_cast<std::uint16_t>(layout.imageBytes()));
    b.resize(fb.finish());
    s.push_back(b);
  }
  {
    Bytes b(256);
    FrameBuilder fb(b.data(), b.size());
    fb.add(EcatCommand::kBrd, 2, 0, 2);
    fb.add(EcatCommand::kLrd, 3, layout.logicalAddress() + 10, 40);
    fb.add(EcatCommand::kNop, 4, 0, 0);
    b.resize(fb.finish());
    s.push_back(b);
  }
  return s;
}
}  // namespace poise::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> buf(data, data + size);  // exact size: over-reads are caught
  FrameParser parser;
  const FrameError e = parser.parse(buf.data(), buf.size());
  if (e == FrameError::kOk) {
    FUZZ_CHECK(parser.count() >= 1 && parser.count() <= FrameParser::kMaxDatagrams);
    std::size_t used = kFrameHeaderBytes;
    const std::uint8_t* end = buf.data() + buf.size();
    for (std::size_t i = 0; i < parser.count(); ++i) {
      const DatagramView& v = parser[i];
      FUZZ_CHECK(v.data >= buf.data() && v.data + v.length <= end);
      FUZZ_CHECK(v.wkc_ptr == v.data + v.length && v.wkc_ptr + kWkcBytes <= end);
      FUZZ_CHECK(v.more_follows == (i + 1 < parser.count()));
      used += kDatagramHeaderBytes + v.length + kWkcBytes;
    }
    FUZZ_CHECK(used == size);
  }
  // The segment on the same bytes (no socket): its verdict agrees with the parser's.
  std::vector<std::uint8_t> frame(data, data + size);
  const SegmentStatus st = segment().process(frame.data(), frame.size());
  if (e != FrameError::kOk) FUZZ_CHECK(st != SegmentStatus::kOk);
  if (st == SegmentStatus::kOk) {
    FUZZ_CHECK(e == FrameError::kOk);
    FUZZ_CHECK(std::memcmp(frame.data(), data, kFrameHeaderBytes) == 0);
  }
  segment().resetSequence();  // every input is judged on its own
  return 0;
}
