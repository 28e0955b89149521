#include "poise/drivers/can/socketcan_transport.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include "poise/drivers/udp/udp_socket.hpp"  // waitReadable / monotonicNs (fd polling)

namespace poise {
namespace can {
namespace {

std::string errnoText(int e) { return std::string(std::strerror(e)); }

void validateInterfaceName(const std::string& name) {
  const std::string field = "SocketCanConfig.interface_name ('" + name + "')";
  if (name.empty()) throw std::invalid_argument(field + " must not be empty");
  if (name.size() >= IFNAMSIZ) {
    throw std::invalid_argument(field + " has " + std::to_string(name.size()) +
                                " characters; at most IFNAMSIZ-1 = " + std::to_string(IFNAMSIZ - 1) +
                                " are allowed");
  }
  for (const char c : name) {
    if (c == '/' || c == ':' || std::isspace(static_cast<unsigned char>(c)) ||
        !std::isprint(static_cast<unsigned char>(c))) {
      throw std::invalid_argument(field + " contains an invalid character ('/', ':', whitespace or "
                                  "non-printable)");
    }
  }
}

}  // namespace

SocketCanTransport::SocketCanTransport(SocketCanConfig config) : config_(std::move(config)) {}

SocketCanTransport::~SocketCanTransport() { close(); }

void SocketCanTransport::open() {
  close();
  validateInterfaceName(config_.interface_name);
  const int fd = ::socket(AF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    std::string msg = "SocketCAN: socket(AF_CAN, SOCK_RAW, CAN_RAW) failed: " + errnoText(e);
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT) {
      msg += " — this kernel has no CAN support (modprobe can can_raw, or use the CAN-over-UDP "
             "transport CanUdpTransport)";
    }
    throw std::runtime_error(msg);
  }
  const unsigned idx = ::if_nametoindex(config_.interface_name.c_str());
  if (idx == 0) {
    const int e = errno;
    ::close(fd);
    throw std::runtime_error("SocketCAN: interface SocketCanConfig.interface_name ('" +
                             config_.interface_name + "') not found: if_nametoindex failed: " +
                             errnoText(e));
  }
  const int off = 0;
  // Do not receive our own transmissions (loopback to other sockets stays on).
  ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &off, sizeof(off));
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(idx);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int e = errno;
    ::close(fd);
    throw std::runtime_error("SocketCAN: bind to interface '" + config_.interface_name +
                             "' (SocketCanConfig.interface_name) failed: " + errnoText(e));
  }
  fd_ = fd;
  ifindex_ = static_cast<int>(idx);
  counters_ = CanCounters{};
  last_errno_ = 0;
}

void SocketCanTransport::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  ifindex_ = 0;
}

bool SocketCanTransport::waitReadable(std::uint32_t timeout_us) noexcept {
  if (fd_ < 0) return false;
  return udp::waitReadable(fd_, udp::monotonicNs() + static_cast<std::int64_t>(timeout_us) * 1000);
}

CanStatus SocketCanTransport::send(const CanFrame& f) noexcept {
  if (fd_ < 0) return CanStatus::kNotOpen;
  if (!f.valid()) {
    ++counters_.tx_invalid;
    return CanStatus::kInvalidFrame;
  }
  can_frame raw{};
  raw.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.rtr ? CAN_RTR_FLAG : 0u);
  raw.len = f.dlc;
  if (!f.rtr) std::memcpy(raw.data, f.data.data(), f.dlc);
  const ssize_t w = ::send(fd_, &raw, sizeof(raw), MSG_DONTWAIT | MSG_NOSIGNAL);
  if (w == static_cast<ssize_t>(sizeof(raw))) {
    ++counters_.sent;
    return CanStatus::kOk;
  }
  ++counters_.tx_dropped;
  const int e = w < 0 ? errno : EMSGSIZE;
  if (e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS) return CanStatus::kWouldBlock;
  ++counters_.errors;
  last_errno_ = e;
  return CanStatus::kError;
}

CanStatus SocketCanTransport::receive(CanFrame& frame) noexcept {
  if (fd_ < 0) return CanStatus::kNotOpen;
  canfd_frame raw{};  // large enough for either MTU
  bool saw_malformed = false;
  for (int i = 0; i < kMaxReadsPerReceive; ++i) {
    const ssize_t r = ::recv(fd_, &raw, sizeof(raw), MSG_DONTWAIT);
    if (r < 0) {
      const int e = errno;
      if (e == EINTR) continue;
      if (e == EAGAIN || e == EWOULDBLOCK) break;
      ++counters_.errors;
      last_errno_ = e;
      return CanStatus::kError;
    }
    if (r != static_cast<ssize_t>(CAN_MTU) || raw.len > CAN_MAX_DLEN) {
      ++counters_.rx_malformed;
      saw_malformed = true;
      continue;
    }
    if (raw.can_id & CAN_ERR_FLAG) {
      ++counters_.rx_dropped;
      continue;
    }
    CanFrame f;
    f.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
    f.rtr = (raw.can_id & CAN_RTR_FLAG) != 0;
    f.id = raw.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    f.dlc = raw.len;
    if (!f.rtr) std::memcpy(f.data.data(), raw.data, raw.len);
    frame = f;
    ++counters_.received;
    return CanStatus::kOk;
  }
  return saw_malformed ? CanStatus::kMalformed : CanStatus::kWouldBlock;
}

}  // namespace can
}  // namespace poise
