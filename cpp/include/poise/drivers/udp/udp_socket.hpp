// UdpSocket — the one IPv4 UDP socket setup shared by the UDP transports
// (CAN over UDP, EtherCAT over UDP): parse a dotted-quad address, create a
// non-blocking close-on-exec datagram socket, optionally size its kernel
// buffers, bind it (127.0.0.1 by default in every caller's config), report the
// bound port; then non-blocking sendto/recvfrom and a poll with a deadline.
//
// Configure-time calls (parseIpv4, open) throw with a message naming the
// caller's config field, the value and the errno text. Everything else is
// RT-safe: no allocation, no exception, only non-blocking system calls
// (sendto, recvfrom, ppoll, clock_gettime).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace poise {
namespace udp {

/// An IPv4 address and port, both in NETWORK byte order (as in sockaddr_in),
/// so that comparing a datagram's source costs two integer compares.
struct Endpoint {
  std::uint32_t address{0};  ///< network order
  std::uint16_t port{0};     ///< network order
  friend bool operator==(const Endpoint& a, const Endpoint& b) noexcept {
    return a.address == b.address && a.port == b.port;
  }
  friend bool operator!=(const Endpoint& a, const Endpoint& b) noexcept { return !(a == b); }
};

/// `text` as a dotted quad → network-order address. Names are not resolved
/// (no DNS at configure time). Throws std::invalid_argument
/// "<field> = '<text>': expected an IPv4 address (dotted quad, e.g. 127.0.0.1)".
/// Not RT-safe.
std::uint32_t parseIpv4(const std::string& text, const std::string& field);
/// parseIpv4(address) with a host-order port. Not RT-safe.
Endpoint makeEndpoint(const std::string& address, std::uint16_t port, const std::string& field);

/// CLOCK_MONOTONIC [ns]. RT-safe.
std::int64_t monotonicNs() noexcept;
/// Waits until `fd` is readable or CLOCK_MONOTONIC passes `deadline_ns`;
/// false on timeout (or a poll error other than EINTR). A deadline in the past
/// returns false without polling. RT-safe.
bool waitReadable(int fd, std::int64_t deadline_ns) noexcept;

/// How to open a socket, and how the caller names these settings in its own
/// configuration (used verbatim in error messages).
struct UdpSocketOptions {
  std::string bind_address{"127.0.0.1"};  ///< dotted quad ("0.0.0.0" = all interfaces)
  std::uint16_t bind_port{0};             ///< 0 = an ephemeral port (see UdpSocket::localPort)
  int receive_buffer_bytes{0};            ///< SO_RCVBUF request; 0 = the OS default
  int send_buffer_bytes{0};               ///< SO_SNDBUF request; 0 = the OS default
  std::string owner{"UdpSocket"};         ///< e.g. "CanUdpTransport"
  std::string address_field{"bind_address"};  ///< e.g. "CanUdpConfig.local_address"
  std::string port_field{"bind_port"};        ///< e.g. "CanUdpConfig.local_port"
};

class UdpSocket {
 public:
  UdpSocket() = default;
  ~UdpSocket() { close(); }
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;

  /// socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC) → buffer sizes →
  /// bind → getsockname. Closes a socket already open first. Throws
  /// std::invalid_argument naming options.address_field (bad address) or the
  /// buffer size (negative), std::runtime_error with the call, the field, the
  /// value and the errno text (socket/setsockopt/bind failure); on a throw
  /// nothing stays open. Not RT-safe.
  void open(const UdpSocketOptions& options);
  /// Idempotent. Not RT-safe (close() may sleep).
  void close() noexcept;
  bool isOpen() const noexcept { return fd_ >= 0; }
  int fd() const noexcept { return fd_; }
  /// The bound port in host order (the ephemeral one if bind_port was 0); 0 if closed.
  std::uint16_t localPort() const noexcept { return local_port_; }

  /// One datagram, non-blocking (MSG_DONTWAIT | MSG_NOSIGNAL). Returns the
  /// bytes sent, or −errno (−EBADF when closed). RT-safe.
  ssize_t sendTo(const void* data, std::size_t bytes, const Endpoint& to) noexcept;
  /// One datagram, non-blocking, with MSG_TRUNC: the return value is the
  /// datagram's real size (possibly > capacity: it was cut), or −errno
  /// (−EAGAIN when nothing is queued, −EBADF when closed; EINTR is retried).
  /// `from` (may be null) receives the source. RT-safe.
  ssize_t receive(void* buffer, std::size_t capacity, Endpoint* from) noexcept;
  /// receive(), waiting for input until CLOCK_MONOTONIC passes `deadline_ns`
  /// (monotonicNs() based); −EAGAIN on timeout. RT-safe.
  ssize_t receiveBefore(void* buffer, std::size_t capacity, Endpoint* from, std::int64_t deadline_ns) noexcept;
  /// waitReadable(fd(), deadline_ns). RT-safe.
  bool waitReadable(std::int64_t deadline_ns) const noexcept;

 private:
  int fd_{-1};
  std::uint16_t local_port_{0};
};

}  // namespace udp
}  // namespace poise
