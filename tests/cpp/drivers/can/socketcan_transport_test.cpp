// SocketCanTransport error paths. The build machine's kernel has no CAN
// support (socket(AF_CAN) → EAFNOSUPPORT); the tests accept either that failure
// or, on a kernel with CAN, "interface not found" for a name that does not
// exist — the message must say which, and name the cause.
#define BOOST_TEST_MODULE socketcan_transport
#include <boost/test/unit_test.hpp>

#include "poise/drivers/can/socketcan_transport.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ostream>
#include <stdexcept>
#include <string>

namespace poise {
namespace can {
std::ostream& operator<<(std::ostream& os, CanStatus s) { return os << to_string(s); }
}  // namespace can
}  // namespace poise

using namespace poise::can;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// errno of socket(AF_CAN, SOCK_RAW, CAN_RAW) on this machine (0 = CAN available).
int canSocketErrno() {
  const int fd = ::socket(AF_CAN, SOCK_RAW, CAN_RAW);
  if (fd >= 0) {
    ::close(fd);
    return 0;
  }
  return errno;
}

std::string openError(const std::string& name) {
  SocketCanTransport t(SocketCanConfig{name});
  try {
    t.open();
  } catch (const std::runtime_error& e) {
    BOOST_TEST(!t.isOpen());
    return e.what();
  }
  return "";
}

}  // namespace

BOOST_AUTO_TEST_CASE(open_fails_with_a_clear_message) {
  const int can_errno = canSocketErrno();
  BOOST_TEST_MESSAGE("socket(AF_CAN) on this kernel: " << (can_errno ? std::strerror(can_errno) : "ok"));
  // an interface that exists nowhere (valid name, 15 characters)
  const std::string msg = openError("poise_nocan_x15");
  BOOST_TEST_MESSAGE("open() error: " << msg);
  BOOST_REQUIRE(!msg.empty());
  BOOST_TEST(contains(msg, "SocketCAN"));
  if (can_errno == EAFNOSUPPORT) {
    BOOST_TEST(contains(msg, "socket(AF_CAN"));
    BOOST_TEST(contains(msg, std::strerror(EAFNOSUPPORT)));  // "Address family not supported by protocol"
    BOOST_TEST(contains(msg, "no CAN support"));
    BOOST_TEST(contains(msg, "UDP"));
  } else if (can_errno == 0) {
    BOOST_TEST(contains(msg, "not found"));
    BOOST_TEST(contains(msg, "poise_nocan_x15"));
  } else {
    BOOST_TEST(contains(msg, std::strerror(can_errno)));
  }
  // the default "can0" fails the same way here (or opens on a machine with a can0)
  SocketCanTransport def;
  try {
    def.open();
    BOOST_TEST(def.isOpen());
    BOOST_TEST(def.interfaceIndex() > 0);
  } catch (const std::runtime_error& e) {
    BOOST_TEST(contains(e.what(), "SocketCAN"));
    BOOST_TEST(!def.isOpen());
  }
}

BOOST_AUTO_TEST_CASE(invalid_interface_names_throw_invalid_argument) {
  const std::string too_long(IFNAMSIZ, 'c');  // 16 characters: one too many
  for (const std::string& name : {too_long, std::string(""), std::string("can/0"), std::string("can 0")}) {
    SocketCanTransport t(SocketCanConfig{name});
    try {
      t.open();
      BOOST_ERROR("open('" << name << "') did not throw");
    } catch (const std::invalid_argument& e) {
      BOOST_TEST_MESSAGE("name '" << name << "': " << e.what());
      BOOST_TEST(contains(e.what(), "SocketCanConfig.interface_name"));
      if (name == too_long) BOOST_TEST(contains(e.what(), "IFNAMSIZ"));
    } catch (const std::exception& e) {
      BOOST_ERROR("open('" << name << "') threw the wrong type: " << e.what());
    }
    BOOST_TEST(!t.isOpen());
  }
}

BOOST_AUTO_TEST_CASE(unopened_transport_reports_not_open) {
  SocketCanTransport t(SocketCanConfig{"poise_nocan_x15"});
  BOOST_CHECK_THROW(t.open(), std::runtime_error);
  CanFrame f = CanFrame::standard(0x123, nullptr, 0);
  BOOST_TEST(t.send(f) == CanStatus::kNotOpen);
  BOOST_TEST(t.receive(f) == CanStatus::kNotOpen);
  BOOST_TEST(!t.waitReadable(1000));  // no socket: false at once, no wait
  BOOST_TEST(t.sendBatch(&f, 1) == CanStatus::kNotOpen);
  BOOST_TEST(t.counters().sent == 0u);
  t.close();  // idempotent
  t.close();
  BOOST_TEST(!t.isOpen());
  BOOST_TEST(std::string(to_string(CanStatus::kNotOpen)) == "not_open");
}
