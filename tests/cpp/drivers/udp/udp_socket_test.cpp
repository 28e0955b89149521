// udp::UdpSocket on loopback: ephemeral bind, a datagram both ways with its
// source endpoint, MSG_TRUNC sizes, the poll deadline, buffer sizes, and
// configuration errors that name the caller's field, value and errno text.
#define BOOST_TEST_MODULE udp_socket
#include <boost/test/unit_test.hpp>

#include "poise/drivers/udp/udp_socket.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

using namespace poise::udp;

namespace {
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

UdpSocketOptions named(std::uint16_t port = 0) {
  UdpSocketOptions o;
  o.bind_port = port;
  o.owner = "Owner";
  o.address_field = "Cfg.addr";
  o.port_field = "Cfg.port";
  return o;
}
}  // namespace

BOOST_AUTO_TEST_CASE(datagrams_both_ways_with_source_and_truncation) {
  UdpSocket a, b;
  a.open(named());
  b.open(named());
  BOOST_REQUIRE(a.isOpen() && b.isOpen());
  BOOST_TEST(a.localPort() != 0);
  BOOST_TEST(a.localPort() != b.localPort());
  const Endpoint to_b = makeEndpoint("127.0.0.1", b.localPort(), "f");
  const std::array<std::uint8_t, 5> msg{1, 2, 3, 4, 5};
  BOOST_TEST(a.sendTo(msg.data(), msg.size(), to_b) == 5);
  std::array<std::uint8_t, 16> buf{};
  Endpoint from{};
  const ssize_t n = b.receiveBefore(buf.data(), buf.size(), &from, monotonicNs() + 100000000);
  BOOST_REQUIRE(n == 5);
  BOOST_TEST(std::memcmp(buf.data(), msg.data(), 5) == 0);
  BOOST_TEST((from == makeEndpoint("127.0.0.1", a.localPort(), "f")));
  // Nothing queued: -EAGAIN at once from receive(), after the deadline from receiveBefore().
  BOOST_TEST(b.receive(buf.data(), buf.size(), nullptr) == -EAGAIN);
  const std::int64_t t0 = monotonicNs();
  BOOST_TEST(b.receiveBefore(buf.data(), buf.size(), nullptr, t0 + 3000000) == -EAGAIN);
  const std::int64_t waited = monotonicNs() - t0;
  BOOST_TEST(waited >= 3000000);
  BOOST_TEST(waited < 200000000);
  // MSG_TRUNC: the real size of a datagram larger than the buffer.
  std::array<std::uint8_t, 40> big{};
  BOOST_TEST(b.sendTo(big.data(), big.size(), makeEndpoint("127.0.0.1", a.localPort(), "f")) == 40);
  BOOST_TEST(a.receiveBefore(buf.data(), 8, nullptr, monotonicNs() + 100000000) == 40);
  // Closed: -EBADF, no wait.
  a.close();
  BOOST_TEST(!a.isOpen());
  BOOST_TEST(a.localPort() == 0);
  BOOST_TEST(a.sendTo(msg.data(), msg.size(), to_b) == -EBADF);
  BOOST_TEST(a.receive(buf.data(), buf.size(), nullptr) == -EBADF);
  BOOST_TEST(!a.waitReadable(monotonicNs() + 1000000));
}

BOOST_AUTO_TEST_CASE(buffer_sizes_are_applied) {
  // Small requests (below the defaults and the sysctl caps): Linux stores
  // twice the request (its bookkeeping share), so an ignored option shows.
  UdpSocketOptions o = named();
  o.receive_buffer_bytes = 4096;
  o.send_buffer_bytes = 8192;
  UdpSocket s;
  s.open(o);
  int rcv = 0, snd = 0;
  socklen_t len = sizeof rcv;
  BOOST_REQUIRE(getsockopt(s.fd(), SOL_SOCKET, SO_RCVBUF, &rcv, &len) == 0);
  len = sizeof snd;
  BOOST_REQUIRE(getsockopt(s.fd(), SOL_SOCKET, SO_SNDBUF, &snd, &len) == 0);
  BOOST_TEST(rcv == 2 * 4096);
  BOOST_TEST(snd == 2 * 8192);
}

BOOST_AUTO_TEST_CASE(errors_name_field_value_and_errno) {
  try {
    parseIpv4("10.0.0", "Cfg.addr");
    BOOST_ERROR("no throw");
  } catch (const std::invalid_argument& e) {
    BOOST_TEST(has(e.what(), "Cfg.addr = '10.0.0'"));
    BOOST_TEST(has(e.what(), "IPv4"));
  }
  BOOST_CHECK_THROW(parseIpv4("localhost", "f"), std::invalid_argument);
  BOOST_TEST(parseIpv4("127.0.0.1", "f") == htonl(0x7F000001u));

  UdpSocket taken;
  taken.open(named());
  UdpSocket clash;
  try {
    clash.open(named(taken.localPort()));
    BOOST_ERROR("no throw");
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    BOOST_TEST_MESSAGE(m);
    BOOST_TEST(has(m, "Owner: bind(127.0.0.1:" + std::to_string(taken.localPort()) + ")"));
    BOOST_TEST(has(m, "Cfg.port = " + std::to_string(taken.localPort())));
    BOOST_TEST(has(m, std::strerror(EADDRINUSE)));
  }
  BOOST_TEST(!clash.isOpen());

  UdpSocketOptions o = named();
  o.bind_address = "192.0.2.1";  // TEST-NET-1: never local
  try {
    clash.open(o);
    BOOST_ERROR("no throw");
  } catch (const std::runtime_error& e) {
    BOOST_TEST(has(e.what(), "Cfg.addr = '192.0.2.1'"));
    BOOST_TEST(has(e.what(), std::strerror(EADDRNOTAVAIL)));
  }
  o = named();
  o.receive_buffer_bytes = -1;
  BOOST_CHECK_THROW(clash.open(o), std::invalid_argument);
  BOOST_TEST(!clash.isOpen());
}
