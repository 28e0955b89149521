// EtherCAT-style master + emulated slave segment on loopback, in one process:
// 12 CiA 402 drives brought to Operation enabled through the PDO exchange,
// bit-exact torque / position exchange, working counter with a missing slave,
// no-reply timeout and stale index, malformed / truncated / garbage frames
// rejected and counted by both sides, a fixed-seed fuzz loop (≥ 20k datagrams
// per side), frame layout bytes, configuration errors, and zero heap
// allocation in the per-tick paths after open().
#define BOOST_TEST_MODULE ethercat_udp
#include <boost/test/unit_test.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <new>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "poise/drivers/ethercat/cia402.hpp"
#include "poise/drivers/ethercat/ethercat_frame.hpp"
#include "poise/drivers/ethercat/ethercat_udp.hpp"
#include "poise/drivers/ethercat/little_endian.hpp"

#include "support/allocation_counter.hpp"

using poise::test::heapAllocations;

namespace poise::ethercat {
std::ostream& operator<<(std::ostream& os, BusStatus s) { return os << to_string(s); }
std::ostream& operator<<(std::ostream& os, SegmentStatus s) { return os << to_string(s); }
std::ostream& operator<<(std::ostream& os, Cia402State s) { return os << to_string(s); }
std::ostream& operator<<(std::ostream& os, FrameError s) { return os << to_string(s); }
}  // namespace poise::ethercat

using namespace poise::ethercat;

namespace {

constexpr std::size_t kDrives = 12;
constexpr std::uint32_t kTimeoutUs = 200000;  // generous: CI machines are noisy; replies come in µs

std::vector<EthercatSlaveConfig> slaves(std::size_t n) {
  std::vector<EthercatSlaveConfig> s(n);
  for (std::size_t i = 0; i < n; ++i) {
    s[i].scaling.counts_per_rad = 10000.0 + 1000.0 * static_cast<double>(i);
    s[i].scaling.rated_torque = 20.0 + static_cast<double>(i);
  }
  return s;
}

// A raw UDP socket on 127.0.0.1 (ephemeral port) for rogue peers.
struct RawSocket {
  int fd{-1};
  std::uint16_t port{0};
  RawSocket() {
    fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa);
    socklen_t len = sizeof sa;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
    port = ntohs(sa.sin_port);
  }
  ~RawSocket() { ::close(fd); }
  void sendTo(std::uint16_t to_port, const std::uint8_t* data, std::size_t n) const {
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    sa.sin_port = htons(to_port);
    ::sendto(fd, data, n, 0, reinterpret_cast<sockaddr*>(&sa), sizeof sa);
  }
  // Receives one datagram within timeout_ms; −1 on timeout.
  long recv(std::uint8_t* buf, std::size_t cap, int timeout_ms) const {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return -1;
    return ::recv(fd, buf, cap, MSG_DONTWAIT);
  }
  int drain() const {
    std::array<std::uint8_t, 2048> b;
    int n = 0;
    while (::recv(fd, b.data(), b.size(), MSG_DONTWAIT) >= 0) ++n;
    return n;
  }
};

// The virtual robot: a slave segment + 12 CiA 402 drives. Each drive echoes
// its target torque and reports a deterministic 32-bit position pattern.
struct VirtualRobot {
  EthercatUdpSlaveSegment seg;
  std::vector<Cia402Drive> drives;
  std::uint32_t cycle{0};

  explicit VirtualRobot(std::size_t n) : seg(makeConfig(n)), drives(n) {}
  static EthercatUdpSlaveConfig makeConfig(std::size_t n) {
    EthercatUdpSlaveConfig c;
    c.bind_port = 0;
    c.slaves = slaves(n);
    return c;
  }
  static std::int32_t position(std::size_t i, std::uint32_t cycle) {
    return static_cast<std::int32_t>(0x9E3779B9u * (cycle * 16u + static_cast<std::uint32_t>(i) + 1u));
  }
  // After a processed frame: step the drives with the new RxPDOs, latch the
  // TxPDOs for the next frame.
  void step() {
    for (std::size_t i = 0; i < drives.size(); ++i) {
      const RxPdo& rx = seg.rx(i);
      drives[i].update(rx.controlword, rx.mode_of_operation);
      TxPdo tx;
      tx.statusword = drives[i].statusword();
      tx.mode_display = drives[i].modeDisplay();
      tx.position_actual = position(i, cycle);
      tx.velocity_actual = rx.target_velocity;
      tx.torque_actual = drives[i].followsSetpoints() ? rx.target_torque : 0;
      tx.error_code = drives[i].errorCode();
      seg.setTx(i, tx);
    }
    ++cycle;
  }
  SegmentStatus serve() {
    const SegmentStatus s = seg.poll(kTimeoutUs);
    if (s == SegmentStatus::kOk) step();
    return s;
  }
};

EthercatUdpMasterConfig masterConfig(std::uint16_t slave_port, std::size_t n = kDrives) {
  EthercatUdpMasterConfig c;
  c.slave_port = slave_port;
  c.slaves = slaves(n);
  return c;
}

std::int16_t torquePattern(std::size_t i, int k) {
  return static_cast<std::int16_t>((k * 37 + static_cast<int>(i) * 1001) % 30000 - 15000);
}

// One synchronous cycle in a single thread.
BusStatus cycle(EthercatUdpMaster& m, VirtualRobot& robot) {
  if (m.send() != BusStatus::kOk) return BusStatus::kSendFailed;
  robot.serve();
  return m.receive(kTimeoutUs);
}

}  // namespace

BOOST_AUTO_TEST_CASE(frame_layout_bytes) {
  std::array<std::uint8_t, 64> buf{};
  FrameBuilder b(buf.data(), buf.size());
  std::uint8_t* d1 = b.add(EcatCommand::kLrw, 0x5A, 0x00010000u, 4);
  std::uint8_t* d2 = b.add(EcatCommand::kBrd, 0x5B, 0x01300000u, 2);
  BOOST_REQUIRE(d1 && d2);
  d1[0] = 0xDE;
  const std::size_t n = b.finish();
  BOOST_TEST(n == 2u + (10 + 4 + 2) + (10 + 2 + 2));
  // Header: length 30 (0x01E), type 1 in bits 12–15.
  BOOST_TEST(le::getU16(buf.data()) == (0x1000 | 30));
  BOOST_TEST(buf[2] == 12);                             // cmd LRW
  BOOST_TEST(buf[3] == 0x5A);                           // idx
  BOOST_TEST(le::getU32(buf.data() + 4) == 0x00010000u);  // logical address
  BOOST_TEST(le::getU16(buf.data() + 8) == (0x8000 | 4));  // len 4, more-follows
  BOOST_TEST(le::getU16(buf.data() + 10) == 0);         // irq
  BOOST_TEST(buf[12] == 0xDE);                          // data
  BOOST_TEST(le::getU16(buf.data() + 16) == 0);         // wkc
  BOOST_TEST(buf[18] == 7);                             // second datagram: BRD
  BOOST_TEST(le::getU16(buf.data() + 24) == 2);         // last: M clear

  FrameParser p;
  BOOST_TEST(p.parse(buf.data(), n) == FrameError::kOk);
  BOOST_TEST(p.count() == 2u);
  BOOST_TEST(p[0].more_follows);
  BOOST_TEST(!p[1].more_follows);
  BOOST_TEST(p[1].address == 0x01300000u);
  BOOST_TEST(p[0].data[0] == 0xDE);
  // Parser rejections.
  BOOST_TEST(p.parse(buf.data(), n - 1) == FrameError::kLengthMismatch);
  BOOST_TEST(p.parse(buf.data(), 5) == FrameError::kTooShort);
  BOOST_TEST(p.parse(buf.data(), 2000) == FrameError::kOversized);
  std::array<std::uint8_t, 64> c = buf;
  le::putU16(c.data(), 0x2000 | 30);
  BOOST_TEST(p.parse(c.data(), n) == FrameError::kWrongType);
  c = buf;
  le::putU16(c.data() + 8, 4);  // clear M on the first: the second datagram becomes trailing bytes
  BOOST_TEST(p.parse(c.data(), n) == FrameError::kTrailingBytes);
  c = buf;
  le::putU16(c.data() + 24, 0x8000 | 2);  // M on the last
  BOOST_TEST(p.parse(c.data(), n) == FrameError::kTruncatedDatagram);
  c = buf;
  le::putU16(c.data() + 8, 0x8000 | 200);  // datagram longer than the frame
  BOOST_TEST(p.parse(c.data(), n) == FrameError::kTruncatedDatagram);
  // Builder limits.
  std::array<std::uint8_t, 1600> big{};
  FrameBuilder bb(big.data(), big.size());
  BOOST_TEST(bb.add(EcatCommand::kLrw, 0, 0, static_cast<std::uint16_t>(kMaxDatagramDataBytes + 1)) == nullptr);
  BOOST_TEST(bb.add(EcatCommand::kLrw, 0, 0, static_cast<std::uint16_t>(kMaxDatagramDataBytes)) != nullptr);
  BOOST_TEST(bb.finish() == kMaxFrameBytes);
}

BOOST_AUTO_TEST_CASE(twelve_drives_enable_and_exchange_bit_exactly) {
  VirtualRobot robot(kDrives);
  robot.seg.open();
  EthercatUdpMaster m(masterConfig(robot.seg.localPort()));
  m.open();
  BOOST_TEST(m.localPort() != 0);
  BOOST_TEST(m.layout().imageBytes() == kDrives * (19u + 15u));
  BOOST_TEST(m.layout().expectedWkc() == 3u * kDrives);
  BOOST_TEST(m.layout().area(1).rx_offset == 19u);
  BOOST_TEST(m.layout().area(0).tx_offset == kDrives * 19u);

  // countSlaves() while nobody serves: no reply (−1); the late BRD reply is
  // stale for the next LRW.
  BOOST_TEST(m.countSlaves(2000) == -1);
  BOOST_TEST(robot.seg.poll(kTimeoutUs) == SegmentStatus::kOk);
  std::vector<Cia402Master> masters(kDrives);
  int k = 0;
  bool all_enabled = false;
  for (; k < 60 && !all_enabled; ++k) {
    for (std::size_t i = 0; i < kDrives; ++i) {
      RxPdo rx;
      rx.controlword = masters[i].update(m.tx(i).statusword, m.tx(i).mode_display);
      rx.mode_of_operation = static_cast<std::int8_t>(masters[i].mode());
      m.setRx(i, rx);
    }
    const BusStatus s = cycle(m, robot);
    BOOST_REQUIRE(s == BusStatus::kOk);
    all_enabled = true;
    for (std::size_t i = 0; i < kDrives; ++i) all_enabled = all_enabled && masters[i].enabled();
  }
  BOOST_TEST(all_enabled);
  BOOST_TEST(k <= 12);  // 1 self-test + 3 commands + 1 frame of latency each way
  for (std::size_t i = 0; i < kDrives; ++i) BOOST_TEST(robot.drives[i].state() == Cia402State::kOperationEnabled);
  BOOST_TEST(m.counters().stale == 1u);  // the BRD reply

  // Torque commands out, positions in, bit-exact, one frame of latency.
  const long allocs_before = heapAllocations();
  int mismatches = 0;
  const std::uint32_t c0 = robot.cycle;
  for (int t = 0; t < 500; ++t) {
    for (std::size_t i = 0; i < kDrives; ++i) {
      RxPdo rx;
      rx.controlword = masters[i].update(m.tx(i).statusword, m.tx(i).mode_display);
      rx.mode_of_operation = static_cast<std::int8_t>(masters[i].mode());
      rx.target_torque = torquePattern(i, t);
      rx.target_velocity = -t * 1000 - static_cast<int>(i);
      m.setRx(i, rx);
    }
    if (cycle(m, robot) != BusStatus::kOk) ++mismatches;
    for (std::size_t i = 0; i < kDrives; ++i) {
      // The drive saw this cycle's command…
      if (robot.seg.rx(i).target_torque != torquePattern(i, t)) ++mismatches;
      // …and the master reads what the drive latched in the previous cycle.
      if (t > 0 && m.tx(i).torque_actual != torquePattern(i, t - 1)) ++mismatches;
      if (m.tx(i).position_actual != VirtualRobot::position(i, c0 + static_cast<std::uint32_t>(t) - 1)) ++mismatches;
      if (t > 0 && m.tx(i).velocity_actual != -(t - 1) * 1000 - static_cast<int>(i)) ++mismatches;
    }
    if (m.lastWkc() != 36) ++mismatches;
  }
  BOOST_TEST(heapAllocations() == allocs_before);  // send / poll / receive / pack / unpack
  BOOST_TEST(mismatches == 0);
  BOOST_TEST(m.counters().replies_ok == m.counters().frames_sent - 1);  // minus the unanswered BRD
  BOOST_TEST(m.counters().malformed == 0u);
  BOOST_TEST(robot.seg.counters().rejected() == 0u);
  BOOST_TEST(robot.seg.rxCount(3) == robot.seg.counters().frames_ok - 1);  // the BRD does not read PDOs

  // SI command path: per-mille at each drive's own rated torque.
  DriveCommand c;
  c.controlword = controlword::kEnableOperation;
  c.mode_of_operation = 10;
  c.torque = 5.0;
  for (std::size_t i = 0; i < kDrives; ++i) m.setCommand(i, c);
  BOOST_REQUIRE(cycle(m, robot) == BusStatus::kOk);
  BOOST_REQUIRE(cycle(m, robot) == BusStatus::kOk);
  for (std::size_t i = 0; i < kDrives; ++i) {
    const double rated = 20.0 + static_cast<double>(i);
    BOOST_TEST(robot.seg.rx(i).target_torque == static_cast<std::int16_t>(std::nearbyint(5.0 / rated * 1000.0)));
    BOOST_TEST(m.feedback(i).torque == robot.seg.rx(i).target_torque * rated / 1000.0,
               boost::test_tools::tolerance(1e-12));
    BOOST_TEST(m.feedback(i).position == m.tx(i).position_actual / (10000.0 + 1000.0 * static_cast<double>(i)),
               boost::test_tools::tolerance(1e-12));
  }
}

BOOST_AUTO_TEST_CASE(count_slaves_and_missing_slave_gives_wrong_wkc) {
  VirtualRobot robot(kDrives);
  robot.seg.open();
  EthercatUdpMaster m(masterConfig(robot.seg.localPort()));
  m.open();
  BOOST_REQUIRE(cycle(m, robot) == BusStatus::kOk);
  BOOST_REQUIRE(cycle(m, robot) == BusStatus::kOk);
  const TxPdo good = m.tx(5);
  BOOST_TEST(good.position_actual == VirtualRobot::position(5, 0));

  robot.seg.setPresent(5, false);
  BOOST_TEST(!robot.seg.present(5));
  BOOST_TEST(cycle(m, robot) == BusStatus::kWrongWkc);
  BOOST_TEST(m.lastWkc() == 33u);
  BOOST_TEST(m.counters().wrong_wkc == 1u);
  BOOST_TEST(m.tx(5).position_actual == good.position_actual);  // last good values are kept
  BOOST_TEST(m.tx(6).position_actual == VirtualRobot::position(6, 0));  // nothing is unpacked on a wrong wkc

  robot.seg.setPresent(5, true);
  BOOST_TEST(cycle(m, robot) == BusStatus::kOk);
  BOOST_TEST(m.lastWkc() == 36u);
}

BOOST_AUTO_TEST_CASE(count_slaves_with_brd) {
  VirtualRobot robot(kDrives);
  robot.seg.open();
  EthercatUdpMaster m(masterConfig(robot.seg.localPort()));
  m.open();
  robot.seg.setPresent(2, false);
  {
    std::thread server([&] { (void)robot.seg.poll(2000000); });  // serves the one BRD
    BOOST_TEST(m.countSlaves(2000000) == static_cast<int>(kDrives - 1));
    server.join();
  }
  robot.seg.setPresent(2, true);
  {
    std::thread server([&] { (void)robot.seg.poll(2000000); });
    BOOST_TEST(m.countSlaves(2000000) == static_cast<int>(kDrives));
    server.join();
  }
  // The LRW exchange is unaffected afterwards.
  BOOST_TEST(cycle(m, robot) == BusStatus::kOk);
  robot.seg.setPresent(2, false);
  robot.seg.resetSequence();
  std::array<std::uint8_t, 32> f{};
  FrameBuilder b(f.data(), f.size());
  b.add(EcatCommand::kBrd, 1, 0, 2);
  const std::size_t n = b.finish();
  BOOST_TEST(robot.seg.process(f.data(), n) == SegmentStatus::kOk);
  FrameParser p;
  BOOST_REQUIRE(p.parse(f.data(), n) == FrameError::kOk);
  BOOST_TEST(p[0].wkc() == kDrives - 1);
  // Unsupported commands pass untouched and are counted.
  FrameBuilder b2(f.data(), f.size());
  b2.add(EcatCommand::kAprd, 9, 0x01300000u, 2);
  const std::size_t n2 = b2.finish();
  BOOST_TEST(robot.seg.process(f.data(), n2) == SegmentStatus::kOk);
  BOOST_REQUIRE(p.parse(f.data(), n2) == FrameError::kOk);
  BOOST_TEST(p[0].wkc() == 0u);
  BOOST_TEST(robot.seg.counters().unsupported_datagrams == 1u);
}

BOOST_AUTO_TEST_CASE(no_reply_timeout_and_stale_index) {
  VirtualRobot robot(kDrives);
  robot.seg.open();
  EthercatUdpMaster m(masterConfig(robot.seg.localPort()));
  m.open();
  BOOST_REQUIRE(cycle(m, robot) == BusStatus::kOk);

  // Nobody serves: timeout after ~2 ms.
  BOOST_REQUIRE(m.send() == BusStatus::kOk);
  const auto t0 = std::chrono::steady_clock::now();
  BOOST_TEST(m.receive(2000) == BusStatus::kNoReply);
  const double dt_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  BOOST_TEST(dt_ms >= 1.9);
  BOOST_TEST(dt_ms < 100.0);
  BOOST_TEST(m.counters().no_reply == 1u);
  // receive(0) only drains.
  BOOST_TEST(m.receive(0) == BusStatus::kNoReply);

  // The late reply arrives while the master already waits for the next frame.
  BOOST_REQUIRE(robot.serve() == SegmentStatus::kOk);  // answers the old frame
  BOOST_REQUIRE(m.send() == BusStatus::kOk);
  BOOST_TEST(m.receive(2000) == BusStatus::kStaleIndex);
  BOOST_TEST(m.counters().stale == 1u);
  BOOST_REQUIRE(robot.serve() == SegmentStatus::kOk);
  BOOST_TEST(m.receive(kTimeoutUs) == BusStatus::kOk);
  // Not open.
  EthercatUdpMaster closed(masterConfig(1));
  BOOST_TEST(closed.send() == BusStatus::kNotOpen);
  BOOST_TEST(closed.receive(0) == BusStatus::kNotOpen);
  EthercatUdpSlaveSegment closed_seg(VirtualRobot::makeConfig(2));
  BOOST_TEST(closed_seg.poll(0) == SegmentStatus::kNotOpen);
}

BOOST_AUTO_TEST_CASE(segment_rejects_and_counts_bad_frames) {
  VirtualRobot robot(kDrives);
  robot.seg.open();
  RawSocket raw;
  const std::uint16_t port = robot.seg.localPort();
  std::array<std::uint8_t, 2048> in{};

  // A valid LRW, as the master would send it.
  std::vector<std::uint8_t> good(kMaxFrameBytes);
  FrameBuilder b(good.data(), good.size());
  b.add(EcatCommand::kLrw, 10, 0x00010000u, static_cast<std::uint16_t>(robot.seg.layout().imageBytes()));
  good.resize(b.finish());

  auto expect = [&](const std::vector<std::uint8_t>& f, SegmentStatus want, bool replied) {
    raw.sendTo(port, f.data(), f.size());
    BOOST_TEST(robot.seg.poll(kTimeoutUs) == want);
    BOOST_TEST((raw.recv(in.data(), in.size(), replied ? 1000 : 5) >= 0) == replied);
  };
  expect(good, SegmentStatus::kOk, true);
  FrameParser p;
  BOOST_REQUIRE(p.parse(good.data(), good.size()) == FrameError::kOk);
  expect({}, SegmentStatus::kMalformed, false);              // empty datagram
  expect({0x01}, SegmentStatus::kMalformed, false);          // 1 byte
  std::vector<std::uint8_t> f = good;
  le::putU16(f.data(), static_cast<std::uint16_t>(le::getU16(f.data()) & 0x0FFF) | 0x5000);
  expect(f, SegmentStatus::kWrongType, false);
  f = good;
  f.resize(f.size() - 3);                                    // truncated
  expect(f, SegmentStatus::kMalformed, false);
  f = good;
  f.push_back(0);                                            // length mismatch
  expect(f, SegmentStatus::kMalformed, false);
  f.assign(2000, 0x11);                                      // oversized UDP datagram
  le::putU16(f.data(), 0x1000 | 1998);
  expect(f, SegmentStatus::kOversized, false);
  f = good;                                                  // replay of index 10
  expect(f, SegmentStatus::kOutOfSequence, false);
  f[3] = 5;                                                  // going back
  expect(f, SegmentStatus::kOutOfSequence, false);
  f[3] = 11;                                                 // next index: fine
  expect(f, SegmentStatus::kOk, true);
  f[3] = 100;                                                // a jump (lost frames / master restart): resync
  expect(f, SegmentStatus::kOk, true);

  const EthercatUdpSlaveCounters& c = robot.seg.counters();
  BOOST_TEST(c.frames_ok == 3u);
  BOOST_TEST(c.malformed == 4u);
  BOOST_TEST(c.wrong_type == 1u);
  BOOST_TEST(c.oversized == 1u);
  BOOST_TEST(c.out_of_sequence == 2u);
  BOOST_TEST(c.rejected() == 8u);
}

BOOST_AUTO_TEST_CASE(master_rejects_and_counts_bad_replies) {
  RawSocket rogue;  // plays the slave segment
  RawSocket stranger;
  EthercatUdpMaster m(masterConfig(rogue.port));
  m.open();
  EthercatUdpSlaveSegment emu(VirtualRobot::makeConfig(kDrives));  // in-memory processing only
  std::array<std::uint8_t, 2048> frame{};
  auto roundTrip = [&]() -> std::vector<std::uint8_t> {
    BOOST_REQUIRE(m.send() == BusStatus::kOk);
    const long n = rogue.recv(frame.data(), frame.size(), 1000);
    BOOST_REQUIRE(n > 0);
    std::vector<std::uint8_t> f(frame.begin(), frame.begin() + n);
    emu.resetSequence();
    BOOST_REQUIRE(emu.process(f.data(), f.size()) == SegmentStatus::kOk);
    return f;  // the correct reply
  };
  auto send = [&](const std::vector<std::uint8_t>& f) { rogue.sendTo(m.localPort(), f.data(), f.size()); };

  std::vector<std::uint8_t> reply = roundTrip();
  send(reply);
  BOOST_TEST(m.receive(kTimeoutUs) == BusStatus::kOk);

  reply = roundTrip();
  std::vector<std::uint8_t> f = reply;
  f[2] = static_cast<std::uint8_t>(EcatCommand::kLrd);        // wrong command
  send(f);
  f = reply;
  f.resize(f.size() - 1);                                     // truncated
  send(f);
  f = reply;
  le::putU16(f.data(), 0x3000 | (le::getU16(f.data()) & 0x07FF));  // wrong type
  send(f);
  f = reply;
  f[12] ^= 0x01;                                              // an output byte changed on the way
  send(f);
  f.assign(1600, 0);                                          // oversized
  send(f);
  f = reply;
  f[3] = static_cast<std::uint8_t>(f[3] - 1);                 // older index
  send(f);
  stranger.sendTo(m.localPort(), reply.data(), reply.size());  // right bytes, wrong sender
  BOOST_TEST(m.receive(5000) == BusStatus::kMalformed);
  BOOST_TEST(m.counters().malformed == 5u);
  BOOST_TEST(m.counters().stale == 1u);
  BOOST_TEST(m.counters().foreign == 1u);
  send(reply);  // the real reply still counts
  BOOST_TEST(m.receive(kTimeoutUs) == BusStatus::kOk);

  reply = roundTrip();
  f = reply;
  le::putU16(f.data() + f.size() - 2, 35);  // wkc one short
  send(f);
  BOOST_TEST(m.receive(kTimeoutUs) == BusStatus::kWrongWkc);
  BOOST_TEST(m.lastWkc() == 35u);
  send(reply);  // a reply after the verdict is stale
  BOOST_TEST(m.receive(5000) == BusStatus::kStaleIndex);
}

BOOST_AUTO_TEST_CASE(fuzz_garbage_datagrams_both_sides) {
  std::mt19937 g(20240611);
  std::uniform_int_distribution<int> byte(0, 255);
  constexpr int kDatagrams = 20000;

  // Templates: valid frames to mutate.
  VirtualRobot robot(kDrives);
  robot.seg.open();
  std::vector<std::uint8_t> lrw(kMaxFrameBytes);
  {
    FrameBuilder b(lrw.data(), lrw.size());
    b.add(EcatCommand::kLrw, 0, 0x00010000u, static_cast<std::uint16_t>(robot.seg.layout().imageBytes()));
    lrw.resize(b.finish());
  }
  std::vector<std::uint8_t> multi(kMaxFrameBytes);
  {
    FrameBuilder b(multi.data(), multi.size());
    b.add(EcatCommand::kLwr, 0, 0x00010000u, 40);
    b.add(EcatCommand::kBrd, 0, 0, 2);
    b.add(EcatCommand::kLrd, 0, 0x00010000u + 12 * 19, 60);
    multi.resize(b.finish());
  }
  auto garbage = [&](const std::vector<std::uint8_t>& tmpl, std::vector<std::uint8_t>& out) {
    const int kind = byte(g) % 4;
    if (kind == 0) {  // random bytes, random length (incl. empty and oversized)
      out.resize(static_cast<std::size_t>(std::uniform_int_distribution<int>(0, 1700)(g)));
      for (auto& x : out) x = static_cast<std::uint8_t>(byte(g));
    } else {  // a valid frame with a few flipped bytes, then maybe truncated / extended
      out = tmpl;
      const int flips = 1 + byte(g) % 4;
      for (int k = 0; k < flips; ++k) {
        // Bias the flips toward the headers, where the parser decides.
        const std::size_t lim = byte(g) % 2 ? std::min<std::size_t>(out.size(), 32) : out.size();
        out[static_cast<std::size_t>(std::uniform_int_distribution<std::size_t>(0, lim - 1)(g))] =
            static_cast<std::uint8_t>(byte(g));
      }
      if (kind == 2) out.resize(static_cast<std::size_t>(std::uniform_int_distribution<std::size_t>(0, out.size())(g)));
      if (kind == 3 && byte(g) % 2) out.resize(out.size() + static_cast<std::size_t>(byte(g) % 8), 0xA5);
    }
  };

  // ---- slave segment side --------------------------------------------------
  RawSocket raw;
  std::vector<std::uint8_t> d;
  d.reserve(2048);
  std::vector<std::vector<std::uint8_t>> batch(kDatagrams);
  for (int i = 0; i < kDatagrams; ++i) garbage(i % 3 ? lrw : multi, batch[static_cast<std::size_t>(i)]);
  long replies = 0;
  const long allocs_before = heapAllocations();
  for (int i = 0; i < kDatagrams; ++i) {
    const auto& f = batch[static_cast<std::size_t>(i)];
    if (i % 7 == 0) robot.seg.resetSequence();
    raw.sendTo(robot.seg.localPort(), f.data(), f.size());
    const SegmentStatus s = robot.seg.poll(kTimeoutUs);
    BOOST_REQUIRE(s != SegmentStatus::kNoFrame);
    if (s == SegmentStatus::kOk) replies += raw.drain();
  }
  BOOST_TEST(heapAllocations() == allocs_before);
  replies += raw.drain();
  const EthercatUdpSlaveCounters& c = robot.seg.counters();
  BOOST_TEST(c.frames_ok + c.rejected() == static_cast<std::uint64_t>(kDatagrams));
  BOOST_TEST(c.rejected() > static_cast<std::uint64_t>(kDatagrams) / 2);
  BOOST_TEST(c.oversized > 0u);
  BOOST_TEST(c.wrong_type > 0u);
  BOOST_TEST(c.malformed > 0u);
  BOOST_TEST(c.frames_ok > 0u);
  BOOST_TEST(replies <= static_cast<long>(c.frames_ok));
  BOOST_TEST_MESSAGE("segment fuzz: ok " << c.frames_ok << ", malformed " << c.malformed << ", oversized "
                                         << c.oversized << ", wrong_type " << c.wrong_type << ", out_of_sequence "
                                         << c.out_of_sequence);

  // In-memory processing: another 100k frames, no socket.
  std::array<std::uint8_t, 2048> mem{};
  for (int i = 0; i < 100000; ++i) {
    garbage(i % 2 ? lrw : multi, d);
    std::memcpy(mem.data(), d.data(), d.size());
    robot.seg.resetSequence();
    (void)robot.seg.process(mem.data(), d.size());
  }

  // ---- master side: garbage from the "slave" address, then the true reply ----
  RawSocket rogue;
  EthercatUdpMaster m(masterConfig(rogue.port));
  m.open();
  EthercatUdpSlaveSegment emu(VirtualRobot::makeConfig(kDrives));
  std::array<std::uint8_t, 2048> frame{};
  constexpr int kPerFrame = 10;
  long sent = 0, ok = 0;
  for (int r = 0; r < kDatagrams / kPerFrame; ++r) {
    BOOST_REQUIRE(m.send() == BusStatus::kOk);
    const long n = rogue.recv(frame.data(), frame.size(), 1000);
    BOOST_REQUIRE(n > 0);
    std::vector<std::uint8_t> reply(frame.begin(), frame.begin() + n);
    emu.resetSequence();
    BOOST_REQUIRE(emu.process(reply.data(), reply.size()) == SegmentStatus::kOk);
    for (int k = 0; k < kPerFrame; ++k) {
      garbage(reply, d);
      rogue.sendTo(m.localPort(), d.data(), d.size());
      ++sent;
    }
    rogue.sendTo(m.localPort(), reply.data(), reply.size());
    ++sent;
    const BusStatus s = m.receive(kTimeoutUs);
    if (s == BusStatus::kOk) ++ok;
    else if (s == BusStatus::kWrongWkc) m.receive(2000);  // the true reply is now stale: drain it
  }
  while (m.receive(2000) != BusStatus::kNoReply) {
  }
  const EthercatUdpMasterCounters& mc = m.counters();
  const std::uint64_t seen = mc.replies_ok + mc.wrong_wkc + mc.malformed + mc.stale + mc.foreign;
  BOOST_TEST(seen == static_cast<std::uint64_t>(sent));
  BOOST_TEST(ok >= kDatagrams / kPerFrame * 9 / 10);
  BOOST_TEST(mc.malformed > static_cast<std::uint64_t>(kDatagrams) / 2);
  BOOST_TEST(mc.foreign == 0u);
  BOOST_TEST_MESSAGE("master fuzz: ok " << mc.replies_ok << ", malformed " << mc.malformed << ", stale " << mc.stale
                                        << ", wrong_wkc " << mc.wrong_wkc);
}

BOOST_AUTO_TEST_CASE(configuration_errors_name_the_field) {
  auto expectMsg = [](auto&& fn, std::initializer_list<const char*> needles) {
    try {
      fn();
      BOOST_ERROR("no exception");
    } catch (const std::exception& e) {
      const std::string msg = e.what();
      for (const char* n : needles) BOOST_TEST(msg.find(n) != std::string::npos, "'" << n << "' not in: " << msg);
    }
  };
  expectMsg([] { EthercatUdpMaster m(EthercatUdpMasterConfig{}); }, {"EthercatUdpMasterConfig.slaves", "empty"});
  expectMsg(
      [] {
        EthercatUdpMasterConfig c = masterConfig(1);
        c.slaves[2].scaling.rated_torque = -1.0;
        EthercatUdpMaster m(c);
      },
      {"EthercatUdpMasterConfig.slaves[2].scaling.rated_torque"});
  expectMsg(
      [] {
        // 128 + 128 bytes per slave: the 6th slave does not fit 1486 bytes.
        std::vector<PdoEntry> big(32, PdoEntry{0x0000, 0, 32});
        EthercatUdpSlaveConfig c;
        c.slaves.assign(8, EthercatSlaveConfig{PdoMapping(big, big), DriveScaling{}});
        EthercatUdpSlaveSegment s(c);
      },
      {"EthercatUdpSlaveConfig.slaves[5]", "oversized"});
  expectMsg(
      [] {
        EthercatUdpMasterConfig c = masterConfig(1);
        c.bind_address = "localhost-ish";
        EthercatUdpMaster m(c);
        m.open();
      },
      {"EthercatUdpMasterConfig.bind_address", "localhost-ish"});
  expectMsg(
      [] {
        EthercatUdpMasterConfig c = masterConfig(1);
        c.slave_address = "300.1.1.1";
        EthercatUdpMaster m(c);
        m.open();
      },
      {"EthercatUdpMasterConfig.slave_address"});
  expectMsg(
      [] {
        EthercatUdpMaster m(masterConfig(0));
        m.open();
      },
      {"EthercatUdpMasterConfig.slave_port = 0"});
  RawSocket taken;
  expectMsg(
      [&] {
        EthercatUdpSlaveConfig c = VirtualRobot::makeConfig(2);
        c.bind_port = taken.port;
        EthercatUdpSlaveSegment s(c);
        s.open();
      },
      {"EthercatUdpSlaveConfig.bind_port", std::to_string(taken.port).c_str(), std::strerror(EADDRINUSE)});
  expectMsg(
      [] {
        EthercatUdpSlaveConfig c = VirtualRobot::makeConfig(2);
        c.bind_address = "10.255.255.1";  // not a local address
        EthercatUdpSlaveSegment s(c);
        s.open();
      },
      {"EthercatUdpSlaveConfig.bind_port", std::strerror(EADDRNOTAVAIL)});
  // Defaults: loopback, slave port 34980, ephemeral master port.
  BOOST_TEST(EthercatUdpMasterConfig{}.bind_address == "127.0.0.1");
  BOOST_TEST(EthercatUdpMasterConfig{}.bind_port == 0);
  BOOST_TEST(EthercatUdpMasterConfig{}.slave_port == 34980);
  BOOST_TEST(EthercatUdpSlaveConfig{}.bind_port == 34980);
}
