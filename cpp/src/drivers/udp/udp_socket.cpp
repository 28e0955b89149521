#include "poise/drivers/udp/udp_socket.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <string>

namespace poise {
namespace udp {
namespace {

sockaddr_in toSockaddr(const Endpoint& e) noexcept {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = e.address;
  sa.sin_port = e.port;
  return sa;
}

[[noreturn]] void failErrno(int fd, const std::string& what, int e) {
  if (fd >= 0) ::close(fd);
  throw std::runtime_error(what + ": " + std::strerror(e));
}

void setBuffer(int fd, int option, int bytes, const UdpSocketOptions& o, const char* name) {
  if (bytes == 0) return;
  if (::setsockopt(fd, SOL_SOCKET, option, &bytes, sizeof bytes) != 0) {
    failErrno(fd, o.owner + ": setsockopt(" + name + ", " + std::to_string(bytes) + ") failed", errno);
  }
}

}  // namespace

std::uint32_t parseIpv4(const std::string& text, const std::string& field) {
  in_addr a{};
  if (inet_pton(AF_INET, text.c_str(), &a) != 1) {
    throw std::invalid_argument(field + " = '" + text +
                                "': expected an IPv4 address (dotted quad, e.g. 127.0.0.1)");
  }
  return a.s_addr;
}

Endpoint makeEndpoint(const std::string& address, std::uint16_t port, const std::string& field) {
  return Endpoint{parseIpv4(address, field), htons(port)};
}

std::int64_t monotonicNs() noexcept {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

bool waitReadable(int fd, std::int64_t deadline_ns) noexcept {
  for (;;) {
    const std::int64_t remaining = deadline_ns - monotonicNs();
    if (remaining <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    const timespec ts{static_cast<time_t>(remaining / 1000000000LL), static_cast<long>(remaining % 1000000000LL)};
    const int r = ppoll(&p, 1, &ts, nullptr);
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) return false;
  }
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept : fd_(other.fd_), local_port_(other.local_port_) {
  other.fd_ = -1;
  other.local_port_ = 0;
}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = other.fd_;
    local_port_ = other.local_port_;
    other.fd_ = -1;
    other.local_port_ = 0;
  }
  return *this;
}

void UdpSocket::open(const UdpSocketOptions& o) {
  close();
  const Endpoint local = makeEndpoint(o.bind_address, o.bind_port, o.address_field);
  if (o.receive_buffer_bytes < 0 || o.send_buffer_bytes < 0) {
    throw std::invalid_argument(o.owner + ": socket buffer sizes (receive " + std::to_string(o.receive_buffer_bytes) +
                                ", send " + std::to_string(o.send_buffer_bytes) +
                                " bytes) must be ≥ 0 (0 = the OS default)");
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) failErrno(-1, o.owner + ": socket(AF_INET, SOCK_DGRAM) failed", errno);
  setBuffer(fd, SO_RCVBUF, o.receive_buffer_bytes, o, "SO_RCVBUF");
  setBuffer(fd, SO_SNDBUF, o.send_buffer_bytes, o, "SO_SNDBUF");
  sockaddr_in sa = toSockaddr(local);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0) {
    const std::string where = o.bind_address + ":" + std::to_string(o.bind_port);
    failErrno(fd,
              o.owner + ": bind(" + where + ") failed (" + o.address_field + " = '" + o.bind_address + "', " +
                  o.port_field + " = " + std::to_string(o.bind_port) + ")",
              errno);
  }
  socklen_t len = sizeof sa;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len) != 0) {
    failErrno(fd, o.owner + ": getsockname failed", errno);
  }
  fd_ = fd;
  local_port_ = ntohs(sa.sin_port);
}

void UdpSocket::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  local_port_ = 0;
}

ssize_t UdpSocket::sendTo(const void* data, std::size_t bytes, const Endpoint& to) noexcept {
  if (fd_ < 0) return -EBADF;
  const sockaddr_in sa = toSockaddr(to);
  const ssize_t n =
      ::sendto(fd_, data, bytes, MSG_DONTWAIT | MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&sa), sizeof sa);
  return n < 0 ? -errno : n;
}

ssize_t UdpSocket::receive(void* buffer, std::size_t capacity, Endpoint* from) noexcept {
  if (fd_ < 0) return -EBADF;
  for (;;) {
    sockaddr_in src{};
    socklen_t src_len = sizeof src;
    const ssize_t n = ::recvfrom(fd_, buffer, capacity, MSG_DONTWAIT | MSG_TRUNC, reinterpret_cast<sockaddr*>(&src),
                                 &src_len);
    if (n >= 0) {
      if (from != nullptr) *from = Endpoint{src.sin_addr.s_addr, src.sin_port};
      return n;
    }
    if (errno == EINTR) continue;
    return errno == EWOULDBLOCK ? -EAGAIN : -errno;
  }
}

ssize_t UdpSocket::receiveBefore(void* buffer, std::size_t capacity, Endpoint* from,
                                 std::int64_t deadline_ns) noexcept {
  for (;;) {
    const ssize_t n = receive(buffer, capacity, from);
    if (n != -EAGAIN) return n;
    if (!waitReadable(deadline_ns)) return -EAGAIN;
  }
}

bool UdpSocket::waitReadable(std::int64_t deadline_ns) const noexcept {
  return fd_ >= 0 && udp::waitReadable(fd_, deadline_ns);
}

}  // namespace udp
}  // namespace poise
