// The walking command channel: the datagram's round trip and CRC (zlib's),
// every bad input rejected and counted (malformed, oversized, wrong version,
// stale / out-of-order), a silent channel forgetting its sender's sequence,
// and LatestValue (the tick ↔ MPC thread hand-over) never tearing a value.
#define BOOST_TEST_MODULE walk_command_channel
#include <boost/test/unit_test.hpp>

#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>

#include "poise/drivers/udp/udp_socket.hpp"
#include "poise/rt/latest_value.hpp"
#include "poise/rt/walk_command_channel.hpp"

using namespace poise;
using namespace poise::rt;

namespace {

std::array<std::uint8_t, kWalkDatagramBytes> datagram(std::uint32_t seq, bool walk, double vx, double vy = 0.0,
                                                      double wz = 0.0) {
  std::array<std::uint8_t, kWalkDatagramBytes> d{};
  WalkDatagram w;
  w.sequence = seq;
  w.walk = walk;
  w.command = WalkCommand{vx, vy, wz};
  encodeWalkDatagram(w, d.data());
  return d;
}

void refreshCrc(std::uint8_t* d) {
  const std::uint32_t c = crc32(d, 28);
  for (int k = 0; k < 4; ++k) d[28 + k] = static_cast<std::uint8_t>(c >> (8 * k));
}

struct Sender {
  udp::UdpSocket socket;
  udp::Endpoint to;
  explicit Sender(std::uint16_t port) {
    socket.open(udp::UdpSocketOptions{});
    to = udp::makeEndpoint("127.0.0.1", port, "test");
  }
  void send(const void* data, std::size_t bytes) { BOOST_TEST(socket.sendTo(data, bytes, to) == static_cast<ssize_t>(bytes)); }
};

}  // namespace

BOOST_AUTO_TEST_CASE(crc32_is_zlibs) {
  const char* text = "123456789";
  BOOST_TEST(crc32(reinterpret_cast<const std::uint8_t*>(text), 9) == 0xCBF43926u);  // the CRC-32 check value
}

BOOST_AUTO_TEST_CASE(a_datagram_round_trips) {
  auto d = datagram(7, true, 0.48, -0.1, 0.25);
  BOOST_TEST(std::memcmp(d.data(), "PWCM", 4) == 0);
  WalkDatagram out;
  BOOST_TEST((decodeWalkDatagram(d.data(), d.size(), d.size(), out) == WalkDatagramStatus::kOk));
  BOOST_TEST(out.sequence == 7u);
  BOOST_TEST(out.walk);
  BOOST_TEST(out.command.forward == static_cast<double>(0.48f));
  BOOST_TEST(out.command.lateral == static_cast<double>(-0.1f));
  BOOST_TEST(out.command.yaw_rate == 0.25);
}

BOOST_AUTO_TEST_CASE(bad_datagrams_are_classified) {
  WalkDatagram out;
  auto status = [&](const std::uint8_t* d, std::size_t cap, std::size_t bytes) {
    return decodeWalkDatagram(d, cap, bytes, out);
  };
  auto d = datagram(1, true, 0.3);
  BOOST_TEST((status(d.data(), d.size(), 31) == WalkDatagramStatus::kMalformed));   // short
  BOOST_TEST((status(d.data(), d.size(), 40) == WalkDatagramStatus::kOversized));   // long (its tail cut)
  auto bad_crc = d;
  bad_crc[16] ^= 0x01;
  BOOST_TEST((status(bad_crc.data(), 32, 32) == WalkDatagramStatus::kMalformed));
  auto v2 = d;
  v2[4] = 2;
  refreshCrc(v2.data());
  BOOST_TEST((status(v2.data(), 32, 32) == WalkDatagramStatus::kWrongVersion));
  auto magic = d;
  magic[0] = 'X';
  refreshCrc(magic.data());
  BOOST_TEST((status(magic.data(), 32, 32) == WalkDatagramStatus::kMalformed));
  auto flags = d;
  flags[6] |= 0x02;  // an undefined flag
  refreshCrc(flags.data());
  BOOST_TEST((status(flags.data(), 32, 32) == WalkDatagramStatus::kMalformed));
  auto reserved = d;
  reserved[13] = 1;
  refreshCrc(reserved.data());
  BOOST_TEST((status(reserved.data(), 32, 32) == WalkDatagramStatus::kMalformed));
  auto nan = datagram(1, true, std::numeric_limits<double>::quiet_NaN());
  BOOST_TEST((status(nan.data(), 32, 32) == WalkDatagramStatus::kMalformed));
  auto inf = datagram(1, true, 0.0, 0.0, std::numeric_limits<double>::infinity());
  BOOST_TEST((status(inf.data(), 32, 32) == WalkDatagramStatus::kMalformed));
  BOOST_TEST((status(d.data(), 32, 3) == WalkDatagramStatus::kMalformed));
}

BOOST_AUTO_TEST_CASE(the_channel_accepts_the_newest_and_counts_every_rejection) {
  WalkCommandChannel ch("127.0.0.1", 0, 0.5);
  BOOST_REQUIRE(ch.port() != 0);
  Sender tx(ch.port());
  auto wait = [] { std::this_thread::sleep_for(std::chrono::milliseconds(20)); };
  BOOST_TEST(!ch.poll(0.0));
  auto a = datagram(5, true, 0.3), b = datagram(6, true, 0.4);
  tx.send(a.data(), a.size());
  tx.send(b.data(), b.size());
  wait();
  BOOST_TEST(ch.poll(1.0));
  BOOST_TEST(ch.latest().sequence == 6u);
  BOOST_TEST(ch.latest().command.forward == static_cast<double>(0.4f));
  BOOST_TEST(ch.lastAccepted() == 1.0);
  // stale (a replay of 5), duplicate (6), too long, too short, another version, garbage
  auto v2 = datagram(9, true, 0.1);
  v2[4] = 2;
  refreshCrc(v2.data());
  std::array<std::uint8_t, 100> big{};
  std::memcpy(big.data(), datagram(10, true, 0.1).data(), 32);
  const char garbage[] = "walk please";
  tx.send(a.data(), a.size());
  tx.send(b.data(), b.size());
  tx.send(big.data(), big.size());
  tx.send(a.data(), 20);
  tx.send(v2.data(), v2.size());
  tx.send(garbage, sizeof garbage);
  wait();
  BOOST_TEST(!ch.poll(1.1));
  const auto& c = ch.counters();
  BOOST_TEST(c.received == 8u);
  BOOST_TEST(c.accepted == 2u);
  BOOST_TEST(c.out_of_order == 2u);
  BOOST_TEST(c.oversized == 1u);
  BOOST_TEST(c.wrong_version == 1u);
  BOOST_TEST(c.malformed == 2u);
  BOOST_TEST(c.rejected() == 6u);
  BOOST_TEST(ch.latest().sequence == 6u);  // untouched by the rejected ones
  // a sender restarted after the channel fell silent (> timeout) is heard again from 1
  auto restart = datagram(1, false, 0.0);
  tx.send(restart.data(), restart.size());
  wait();
  BOOST_TEST(ch.poll(2.0));
  BOOST_TEST(ch.latest().sequence == 1u);
  BOOST_TEST(!ch.latest().walk);
}

BOOST_AUTO_TEST_CASE(the_channel_names_its_config_fields) {
  try {
    WalkCommandChannel ch("localhost", 0, 0.5);
    BOOST_FAIL("a name is not an address");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(std::string(e.what()).find("commands.address") != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(latest_value_never_tears_and_the_newest_wins) {
  struct Big {
    std::array<double, 64> v{};
  };
  LatestValue<Big> box;
  BOOST_TEST(!box.fetch());
  BOOST_TEST(box.sequence() == 0u);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    Big b;
    for (int k = 1; k <= 200000; ++k) {
      b.v.fill(k);
      box.publish(b);
    }
    done = true;
  });
  double last = 0.0;
  long torn = 0, backwards = 0;
  while (!done) {
    if (!box.fetch()) continue;
    const Big& b = box.value();
    for (double x : b.v) torn += x != b.v[0];
    backwards += b.v[0] < last;
    last = b.v[0];
  }
  writer.join();
  box.fetch();  // the last value, unless the loop above already took it
  BOOST_TEST(box.value().v[0] == 200000.0);
  BOOST_TEST(box.sequence() == 200000u);
  BOOST_TEST(torn == 0);
  BOOST_TEST(backwards == 0);
  BOOST_TEST(!box.fetch());  // nothing new
}
