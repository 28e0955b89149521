// CanUdpTransport tests on loopback (127.0.0.1, ephemeral ports): bit-exact
// round trips of every frame kind, batches, would_block, the exact cannelloni
// wire bytes, malformed datagrams from a raw UDP socket rejected and counted
// per reason, sequence gaps / duplicates / reordering / resync, configuration
// errors, and zero heap allocation in send/sendBatch/receive after open().
#define BOOST_TEST_MODULE can_udp_transport
#include <boost/test/unit_test.hpp>

#include "poise/drivers/can/can_udp_transport.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <ostream>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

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
std::ostream& operator<<(std::ostream& os, CanStatus s) { return os << to_string(s); }
}  // namespace can
}  // namespace poise

using namespace poise::can;
using Bytes = std::vector<std::uint8_t>;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// A plain UDP socket on 127.0.0.1 (ephemeral port) to inject/inspect datagrams.
class RawUdp {
 public:
  RawUdp() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    BOOST_REQUIRE(fd_ >= 0);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    BOOST_REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&sa), sizeof(sa)) == 0);
    socklen_t len = sizeof(sa);
    BOOST_REQUIRE(::getsockname(fd_, reinterpret_cast<sockaddr*>(&sa), &len) == 0);
    port_ = ntohs(sa.sin_port);
  }
  ~RawUdp() { ::close(fd_); }
  std::uint16_t port() const { return port_; }
  void sendTo(std::uint16_t port, const Bytes& b) const {
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    sa.sin_port = htons(port);
    const ssize_t w = ::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&sa), sizeof(sa));
    BOOST_REQUIRE(w == static_cast<ssize_t>(b.size()));
  }
  /// Next datagram (empty if none; loopback delivery is synchronous).
  Bytes recv() const {
    Bytes b(4096);
    const ssize_t r = ::recv(fd_, b.data(), b.size(), MSG_DONTWAIT);
    b.resize(r > 0 ? static_cast<std::size_t>(r) : 0);
    return b;
  }

 private:
  int fd_{-1};
  std::uint16_t port_{0};
};

/// A transport that only receives (no remote), on an ephemeral port.
CanUdpTransport makeReceiver() {
  CanUdpConfig c;
  c.require_remote = false;
  return CanUdpTransport(c);
}

/// Two transports wired to each other on loopback.
struct Pair {
  CanUdpTransport a = makeReceiver();
  CanUdpTransport b = makeReceiver();
  Pair() {
    a.open();
    b.open();
    a.setRemote("127.0.0.1", b.localPort());
    b.setRemote("127.0.0.1", a.localPort());
  }
};

/// Datagram builder: header + frames in the cannelloni v2 layout.
Bytes header(std::uint8_t seq, std::uint16_t count, std::uint8_t version = 2, std::uint8_t op = 0) {
  return {version, op, seq, static_cast<std::uint8_t>(count >> 8), static_cast<std::uint8_t>(count & 0xFF)};
}
void addFrame(Bytes& b, std::uint32_t can_id, std::uint8_t len, const Bytes& data) {
  b.push_back(static_cast<std::uint8_t>(can_id >> 24));
  b.push_back(static_cast<std::uint8_t>(can_id >> 16));
  b.push_back(static_cast<std::uint8_t>(can_id >> 8));
  b.push_back(static_cast<std::uint8_t>(can_id));
  b.push_back(len);
  b.insert(b.end(), data.begin(), data.end());
}
Bytes oneFrame(std::uint8_t seq, std::uint32_t can_id = 0x123, Bytes data = {1, 2, 3}) {
  Bytes b = header(seq, 1);
  addFrame(b, can_id, static_cast<std::uint8_t>(data.size()), data);
  return b;
}

std::vector<CanFrame> drain(CanUdpTransport& t) {
  std::vector<CanFrame> out;
  CanFrame f;
  for (int i = 0; i < 100000; ++i) {
    const CanStatus s = t.receive(f);
    if (s == CanStatus::kOk) {
      out.push_back(f);
    } else if (s != CanStatus::kMalformed) {
      BOOST_TEST((s == CanStatus::kWouldBlock));
      break;
    }
  }
  return out;
}

CanFrame randomFrame(std::mt19937& rng) {
  CanFrame f;
  f.extended = (rng() & 1u) != 0;
  f.rtr = (rng() % 8u) == 0;
  f.id = static_cast<std::uint32_t>(rng()) & (f.extended ? CanFrame::kMaxExtendedId : CanFrame::kMaxStandardId);
  f.dlc = static_cast<std::uint8_t>(rng() % 9u);
  if (!f.rtr) {
    for (std::uint8_t i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(rng());
  }
  return f;
}

}  // namespace

// ---------------------------------------------------------------------------
BOOST_AUTO_TEST_CASE(empty_socket_would_block) {
  Pair p;
  CanFrame f;
  f.id = 0x42;
  BOOST_TEST((p.a.receive(f) == CanStatus::kWouldBlock));
  BOOST_TEST((p.b.receive(f) == CanStatus::kWouldBlock));
  BOOST_TEST(f.id == 0x42u);  // untouched
  BOOST_TEST(p.a.localPort() != 0);
  BOOST_TEST(p.b.localPort() != p.a.localPort());
}

BOOST_AUTO_TEST_CASE(frames_round_trip_bit_exact) {
  Pair p;
  std::vector<CanFrame> sent;
  const std::uint8_t bytes[8] = {0x00, 0xFF, 0x80, 0x7F, 0x01, 0xFE, 0x55, 0xAA};
  for (std::uint8_t len = 0; len <= 8; ++len) {
    sent.push_back(CanFrame::standard(len == 8 ? CanFrame::kMaxStandardId : len, bytes, len));
    sent.push_back(CanFrame::extendedFrame(len == 8 ? CanFrame::kMaxExtendedId : 0x1000 + len, bytes, len));
  }
  CanFrame rtr = CanFrame::standard(0x321, nullptr, 0);
  rtr.rtr = true;
  rtr.dlc = 5;  // an RTR frame has a dlc but no data on the wire
  sent.push_back(rtr);
  rtr.extended = true;
  rtr.id = 0x1ABCDEF0;
  sent.push_back(rtr);
  std::mt19937 rng(7);
  for (int i = 0; i < 500; ++i) sent.push_back(randomFrame(rng));

  for (const CanFrame& f : sent) {
    BOOST_REQUIRE((p.a.send(f) == CanStatus::kOk));
    CanFrame got;
    BOOST_REQUIRE((p.b.receive(got) == CanStatus::kOk));
    BOOST_REQUIRE(got == f);
    BOOST_REQUIRE(got.id == f.id);
    BOOST_REQUIRE(got.extended == f.extended);
    BOOST_REQUIRE(got.rtr == f.rtr);
    BOOST_REQUIRE(got.dlc == f.dlc);
    BOOST_TEST((p.b.receive(got) == CanStatus::kWouldBlock));
    // and back the other way
    BOOST_REQUIRE((p.b.send(f) == CanStatus::kOk));
    BOOST_REQUIRE((p.a.receive(got) == CanStatus::kOk));
    BOOST_REQUIRE(got == f);
  }
  BOOST_TEST(p.a.counters().sent == sent.size());
  BOOST_TEST(p.b.counters().received == sent.size());
  BOOST_TEST(p.b.counters().rx_malformed == 0u);
  BOOST_TEST(p.b.counters().rx_lost == 0u);
  BOOST_TEST(p.b.udpCounters().datagrams_received == sent.size());
}

BOOST_AUTO_TEST_CASE(batches_arrive_in_order_one_frame_at_a_time) {
  Pair p;
  std::mt19937 rng(11);
  std::uint64_t total = 0;
  for (std::size_t n : {std::size_t{1}, std::size_t{2}, std::size_t{7}, std::size_t{50},
                        CanUdpTransport::kMaxFramesPerDatagram}) {
    std::vector<CanFrame> batch;
    for (std::size_t i = 0; i < n; ++i) {
      CanFrame f = randomFrame(rng);
      f.rtr = false;
      f.dlc = 8;  // worst-case datagram size for the maximal batch
      for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
      batch.push_back(f);
    }
    BOOST_REQUIRE((p.a.sendBatch(batch.data(), batch.size()) == CanStatus::kOk));
    const std::vector<CanFrame> got = drain(p.b);
    BOOST_REQUIRE(got.size() == n);
    for (std::size_t i = 0; i < n; ++i) BOOST_REQUIRE(got[i] == batch[i]);
    total += n;
  }
  BOOST_TEST(p.a.udpCounters().datagrams_sent == 5u);
  BOOST_TEST(p.b.udpCounters().datagrams_received == 5u);
  BOOST_TEST(p.b.counters().received == total);

  // one frame too many, or an invalid frame: nothing is sent
  std::vector<CanFrame> big(CanUdpTransport::kMaxFramesPerDatagram + 1, CanFrame::standard(1, nullptr, 0));
  BOOST_TEST((p.a.sendBatch(big.data(), big.size()) == CanStatus::kInvalidFrame));
  BOOST_TEST((p.a.sendBatch(big.data(), 0) == CanStatus::kInvalidFrame));
  big[3].dlc = 9;
  BOOST_TEST((p.a.sendBatch(big.data(), 5) == CanStatus::kInvalidFrame));
  CanFrame bad_id = CanFrame::standard(0x800, nullptr, 0);
  BOOST_TEST((p.a.send(bad_id) == CanStatus::kInvalidFrame));
  BOOST_TEST(p.a.counters().tx_invalid > 0u);
  CanFrame f;
  BOOST_TEST((p.b.receive(f) == CanStatus::kWouldBlock));
  BOOST_TEST(p.a.udpCounters().datagrams_sent == 5u);
}

BOOST_AUTO_TEST_CASE(wire_bytes_follow_cannelloni_v2) {
  RawUdp peer;
  CanUdpConfig c;
  c.remote_port = peer.port();
  CanUdpTransport t(c);
  t.open();
  const std::uint8_t d[3] = {0xDE, 0xAD, 0xBE};
  CanFrame batch[3];
  batch[0] = CanFrame::standard(0x123, d, 3);
  batch[1] = CanFrame::extendedFrame(0x1ABCDEF, d, 2);
  batch[2] = CanFrame::standard(0x7FF, nullptr, 0);
  batch[2].rtr = true;
  batch[2].dlc = 4;
  BOOST_REQUIRE((t.sendBatch(batch, 3) == CanStatus::kOk));
  const Bytes expected = {
      2, 0, 0, 0x00, 0x03,                            // version 2, DATA, seq 0, count 3
      0x00, 0x00, 0x01, 0x23, 3, 0xDE, 0xAD, 0xBE,    // standard 0x123, len 3
      0x81, 0xAB, 0xCD, 0xEF, 2, 0xDE, 0xAD,          // EFF | 0x1ABCDEF, len 2
      0x40, 0x00, 0x07, 0xFF, 4};                     // RTR | 0x7FF, len 4, no data
  BOOST_TEST(peer.recv() == expected, boost::test_tools::per_element());
  BOOST_REQUIRE((t.send(batch[0]) == CanStatus::kOk));
  const Bytes second = peer.recv();
  BOOST_REQUIRE(second.size() == 5u + 8u);
  BOOST_TEST(second[2] == 1);  // the sequence number advanced
  BOOST_TEST(second[4] == 1);
}

BOOST_AUTO_TEST_CASE(malformed_datagrams_are_rejected_and_counted_per_reason) {
  RawUdp raw;
  CanUdpTransport rx = makeReceiver();
  rx.open();
  const std::uint16_t port = rx.localPort();
  CanFrame f;

  struct Case {
    const char* name;
    Bytes datagram;
    std::uint64_t CanUdpCounters::*counter;
  };
  Bytes trunc_frame = header(0, 2);  // declares 2 frames, carries 1
  addFrame(trunc_frame, 0x10, 2, {1, 2});
  Bytes trunc_data = header(0, 1);   // len 8, 3 data bytes
  addFrame(trunc_data, 0x10, 8, {1, 2, 3});
  Bytes trunc_id = header(0, 1);
  trunc_id.insert(trunc_id.end(), {0x00, 0x00, 0x01});
  Bytes bad_len = header(0, 1);
  addFrame(bad_len, 0x10, 9, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  Bytes fd = header(0, 1);
  fd.insert(fd.end(), {0x00, 0x00, 0x00, 0x10, 0x88, 0x00});  // len 8 | CANFD_FRAME, flags byte
  fd.insert(fd.end(), 8, 0xAB);
  Bytes bad_id = header(0, 1);
  addFrame(bad_id, 0x800, 1, {7});  // 12-bit id without the EFF flag
  Bytes trailing = oneFrame(0);
  trailing.push_back(0x00);
  Bytes second_bad = header(0, 2);  // first frame fine, second len > 8
  addFrame(second_bad, 0x10, 1, {1});
  addFrame(second_bad, 0x11, 12, Bytes(12, 0));
  Bytes oversized = header(0, 1);
  addFrame(oversized, 0x10, 8, Bytes(8, 0));
  oversized.resize(CanUdpTransport::kMaxDatagramBytes + 1, 0);
  Bytes fd_small = header(0, 1);
  addFrame(fd_small, 0x10, 0x80 | 2, {0, 1, 2});

  const Case cases[] = {
      {"empty", {}, &CanUdpCounters::truncated},
      {"short header", {2, 0, 0}, &CanUdpCounters::truncated},
      {"truncated frame count", trunc_frame, &CanUdpCounters::truncated},
      {"truncated data", trunc_data, &CanUdpCounters::truncated},
      {"truncated can_id", trunc_id, &CanUdpCounters::truncated},
      {"version 1", [] { Bytes b = oneFrame(0); b[0] = 1; return b; }(), &CanUdpCounters::wrong_version},
      {"version 3", [] { Bytes b = oneFrame(0); b[0] = 3; return b; }(), &CanUdpCounters::wrong_version},
      {"op ACK", [] { Bytes b = oneFrame(0); b[1] = 1; return b; }(), &CanUdpCounters::wrong_op_code},
      {"len 9", bad_len, &CanUdpCounters::bad_length},
      {"second frame len 12", second_bad, &CanUdpCounters::bad_length},
      {"CAN FD", fd, &CanUdpCounters::fd_frame},
      {"CAN FD small", fd_small, &CanUdpCounters::fd_frame},
      {"standard id > 0x7FF", bad_id, &CanUdpCounters::bad_id},
      {"trailing byte", trailing, &CanUdpCounters::trailing_bytes},
      {"oversized", oversized, &CanUdpCounters::oversized},
  };
  std::uint64_t malformed = 0;
  for (const Case& c : cases) {
    BOOST_TEST_CONTEXT(c.name) {
      const std::uint64_t before = rx.udpCounters().*c.counter;
      raw.sendTo(port, c.datagram);
      BOOST_TEST((rx.receive(f) == CanStatus::kMalformed));
      BOOST_TEST((rx.receive(f) == CanStatus::kWouldBlock));
      const std::uint64_t now = rx.udpCounters().*c.counter;
      BOOST_TEST(now == before + 1);
      BOOST_TEST(rx.counters().rx_malformed == ++malformed);
      BOOST_TEST(rx.counters().received == 0u);
    }
  }
  const CanUdpCounters& u = rx.udpCounters();
  BOOST_TEST(u.truncated == 5u);
  BOOST_TEST(u.wrong_version == 2u);
  BOOST_TEST(u.wrong_op_code == 1u);
  BOOST_TEST(u.bad_length == 2u);
  BOOST_TEST(u.fd_frame == 2u);
  BOOST_TEST(u.bad_id == 1u);
  BOOST_TEST(u.trailing_bytes == 1u);
  BOOST_TEST(u.oversized == 1u);
  BOOST_TEST(u.datagrams_received == 0u);

  // a malformed datagram queued before a good one: receive() skips it
  raw.sendTo(port, bad_len);
  raw.sendTo(port, oneFrame(0, 0x155, {9, 8}));
  BOOST_REQUIRE((rx.receive(f) == CanStatus::kOk));
  BOOST_TEST(f == CanFrame::standard(0x155, Bytes{9, 8}.data(), 2));
  BOOST_TEST(rx.counters().rx_malformed == malformed + 1);

  // an error frame is well-formed but not delivered; its neighbours are
  Bytes with_err = header(1, 3);
  addFrame(with_err, 0x001, 1, {1});
  addFrame(with_err, CanUdpTransport::kErrFlag | 0x004, 8, Bytes(8, 0));
  addFrame(with_err, 0x003, 1, {3});
  raw.sendTo(port, with_err);
  const std::vector<CanFrame> got = drain(rx);
  BOOST_REQUIRE(got.size() == 2u);
  BOOST_TEST(got[0].id == 1u);
  BOOST_TEST(got[1].id == 3u);
  BOOST_TEST(rx.udpCounters().error_frames == 1u);
  BOOST_TEST(rx.counters().rx_dropped == 1u);

  // a count-0 DATA datagram is valid and yields nothing
  raw.sendTo(port, header(2, 0));
  BOOST_TEST((rx.receive(f) == CanStatus::kWouldBlock));
  BOOST_TEST(rx.udpCounters().datagrams_received == 3u);
}

BOOST_AUTO_TEST_CASE(sequence_gaps_duplicates_reordering_and_resync) {
  RawUdp raw;
  CanUdpTransport rx = makeReceiver();
  rx.open();
  const std::uint16_t port = rx.localPort();
  auto deliver = [&](std::uint8_t seq) {
    raw.sendTo(port, oneFrame(seq, seq));  // can id = seq, to see which arrived
    return drain(rx);
  };
  // the first datagram synchronises, whatever its number
  BOOST_TEST(deliver(250).size() == 1u);
  BOOST_TEST(deliver(251).size() == 1u);
  BOOST_TEST(rx.counters().rx_lost == 0u);
  // wrap 255 → 0 is in order
  BOOST_TEST(deliver(252).size() == 1u);
  BOOST_TEST(deliver(253).size() == 1u);
  BOOST_TEST(deliver(254).size() == 1u);
  BOOST_TEST(deliver(255).size() == 1u);
  BOOST_TEST(deliver(0).size() == 1u);
  BOOST_TEST(rx.counters().rx_lost == 0u);
  // gap: 1, 2 missing → 2 lost, the datagram is accepted
  BOOST_TEST(deliver(3).size() == 1u);
  BOOST_TEST(rx.udpCounters().seq_lost == 2u);
  BOOST_TEST(rx.counters().rx_lost == 2u);
  // duplicate of 3 → dropped
  BOOST_TEST(deliver(3).empty());
  BOOST_TEST(rx.udpCounters().seq_duplicate == 1u);
  // late 2 (reordered) → dropped
  BOOST_TEST(deliver(2).empty());
  BOOST_TEST(rx.udpCounters().seq_reordered == 1u);
  BOOST_TEST(rx.counters().rx_dropped == 2u);
  // back in order
  const std::vector<CanFrame> four = deliver(4);
  BOOST_REQUIRE(four.size() == 1u);
  BOOST_TEST(four[0].id == 4u);
  BOOST_TEST(rx.udpCounters().seq_lost == 2u);
  // gap across the wrap: 4 → 130 is 125 lost
  BOOST_TEST(deliver(130).size() == 1u);
  BOOST_TEST(rx.udpCounters().seq_lost == 2u + 125u);
  // a sender that jumped back (restart; 131 expected, 100.. arrive): stale for
  // kResyncAfterStale − 1 datagrams, then the receiver re-synchronises
  const std::uint64_t reordered_before = rx.udpCounters().seq_reordered;
  int accepted_at = -1;
  for (int i = 0; i < CanUdpTransport::kResyncAfterStale + 2 && accepted_at < 0; ++i) {
    if (!deliver(static_cast<std::uint8_t>(100 + i)).empty()) accepted_at = i;
  }
  BOOST_TEST(accepted_at == CanUdpTransport::kResyncAfterStale - 1);
  BOOST_TEST(rx.udpCounters().seq_resync == 1u);
  BOOST_TEST(rx.udpCounters().seq_reordered == reordered_before + CanUdpTransport::kResyncAfterStale - 1);
  BOOST_TEST(deliver(static_cast<std::uint8_t>(100 + accepted_at + 1)).size() == 1u);
  BOOST_TEST(rx.udpCounters().seq_lost == 2u + 125u);
  BOOST_TEST(rx.counters().rx_malformed == 0u);
}

BOOST_AUTO_TEST_CASE(sender_sequence_is_gapless_between_two_transports) {
  Pair p;
  std::mt19937 rng(3);
  CanFrame batch[16];
  for (int round = 0; round < 600; ++round) {  // > 2 sequence wraps
    const std::size_t n = 1 + rng() % 16;
    for (std::size_t i = 0; i < n; ++i) batch[i] = randomFrame(rng);
    BOOST_REQUIRE((p.a.sendBatch(batch, n) == CanStatus::kOk));
    const std::vector<CanFrame> got = drain(p.b);
    BOOST_REQUIRE(got.size() == n);
    for (std::size_t i = 0; i < n; ++i) BOOST_REQUIRE(got[i] == batch[i]);
  }
  BOOST_TEST(p.b.counters().rx_lost == 0u);
  BOOST_TEST(p.b.udpCounters().seq_duplicate + p.b.udpCounters().seq_reordered == 0u);
  BOOST_TEST(p.b.udpCounters().datagrams_received == 600u);
}

BOOST_AUTO_TEST_CASE(configuration_errors_name_the_field) {
  auto expectInvalid = [](CanUdpConfig c, const std::string& field) {
    CanUdpTransport t(c);
    try {
      t.open();
      BOOST_ERROR("open() did not throw for " << field);
    } catch (const std::invalid_argument& e) {
      BOOST_TEST_MESSAGE(e.what());
      BOOST_TEST(contains(e.what(), "CanUdpConfig." + field));
    }
    BOOST_TEST(!t.isOpen());
  };
  CanUdpConfig c;
  c.remote_port = 9;
  c.local_address = "300.0.0.1";
  expectInvalid(c, "local_address");
  c.local_address = "localhost";  // names are not resolved (no DNS at open time)
  expectInvalid(c, "local_address");
  c = CanUdpConfig{};
  c.remote_port = 9;
  c.remote_address = "1.2.3";
  expectInvalid(c, "remote_address");
  c = CanUdpConfig{};  // remote_port 0 with require_remote
  expectInvalid(c, "remote_port");

  CanUdpTransport ok = makeReceiver();
  ok.open();
  BOOST_CHECK_THROW(ok.setRemote("127.0.0.1", 0), std::invalid_argument);
  BOOST_CHECK_THROW(ok.setRemote("not-an-ip", 1234), std::invalid_argument);

  // bind failures: the port is taken, or the address is not local
  c = CanUdpConfig{};
  c.require_remote = false;
  c.local_port = ok.localPort();
  CanUdpTransport clash(c);
  try {
    clash.open();
    BOOST_ERROR("binding a taken port did not throw");
  } catch (const std::runtime_error& e) {
    BOOST_TEST_MESSAGE(e.what());
    BOOST_TEST(contains(e.what(), "bind"));
    BOOST_TEST(contains(e.what(), "local_port"));
    BOOST_TEST(contains(e.what(), std::strerror(EADDRINUSE)));
  }
  c.local_port = 0;
  c.local_address = "192.0.2.1";  // TEST-NET-1, never a local address
  CanUdpTransport foreign(c);
  try {
    foreign.open();
    BOOST_ERROR("binding a non-local address did not throw");
  } catch (const std::runtime_error& e) {
    BOOST_TEST_MESSAGE(e.what());
    BOOST_TEST(contains(e.what(), "192.0.2.1"));
    BOOST_TEST(contains(e.what(), std::strerror(EADDRNOTAVAIL)));
  }
}

BOOST_AUTO_TEST_CASE(not_open_and_no_remote) {
  CanUdpTransport t = makeReceiver();
  CanFrame f = CanFrame::standard(1, nullptr, 0);
  BOOST_TEST((t.send(f) == CanStatus::kNotOpen));
  BOOST_TEST((t.receive(f) == CanStatus::kNotOpen));
  t.open();
  BOOST_TEST((t.send(f) == CanStatus::kNotOpen));  // receive-only until setRemote
  BOOST_TEST((t.receive(f) == CanStatus::kWouldBlock));
  t.close();
  t.close();
  BOOST_TEST(!t.isOpen());
  BOOST_TEST((t.receive(f) == CanStatus::kNotOpen));
}

BOOST_AUTO_TEST_CASE(send_and_receive_do_not_allocate) {
  Pair p;
  RawUdp raw;
  std::mt19937 rng(99);
  CanFrame batch[CanUdpTransport::kMaxFramesPerDatagram];
  for (auto& f : batch) f = randomFrame(rng);
  Bytes garbage = oneFrame(0);
  garbage[0] = 9;
  CanFrame got;
  std::uint64_t received = 0;
  const long before = heapAllocations();
  for (int i = 0; i < 2000; ++i) {
    const std::size_t n = 1 + static_cast<std::size_t>(i) % CanUdpTransport::kMaxFramesPerDatagram;
    if (p.a.send(batch[i % 16]) != CanStatus::kOk) BOOST_ERROR("send failed");
    if (p.a.sendBatch(batch, n) != CanStatus::kOk) BOOST_ERROR("sendBatch failed");
    (void)p.a.send(CanFrame::standard(0x900, nullptr, 0));  // invalid, refused
    for (;;) {
      const CanStatus s = p.b.receive(got);
      if (s == CanStatus::kOk) {
        ++received;
      } else if (s != CanStatus::kMalformed) {
        break;
      }
    }
  }
  const long after = heapAllocations();
  BOOST_TEST(after == before);
  BOOST_TEST(received == p.a.counters().sent);
  // the counter is live: a real allocation is seen
  {
    volatile int* probe = new int(1);
    delete probe;
  }
  BOOST_TEST(heapAllocations() > after);
  // malformed input on the receive path does not allocate either
  for (int i = 0; i < 50; ++i) raw.sendTo(p.b.localPort(), garbage);
  const long before_rx = heapAllocations();
  while (p.b.receive(got) != CanStatus::kWouldBlock) {
  }
  BOOST_TEST(heapAllocations() == before_rx);
  BOOST_TEST(p.b.udpCounters().wrong_version == 50u);
}
