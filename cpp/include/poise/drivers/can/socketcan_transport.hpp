// SocketCanTransport — Linux SocketCAN raw socket (AF_CAN, SOCK_RAW, CAN_RAW)
// bound to one interface ("can0", "vcan0", ...). Classic CAN only: CAN FD frames
// are not enabled on the socket; error frames are not subscribed to (the
// kernel's default filter), own frames are not looped back to this socket.
//
// On a kernel without CAN support socket(AF_CAN) fails with EAFNOSUPPORT and
// open() throws a std::runtime_error saying so (use CanUdpTransport instead).
#pragma once

#include <string>

#include "poise/common/fields.hpp"
#include "poise/drivers/can/can_transport.hpp"

namespace poise {
namespace can {

struct SocketCanConfig {
  std::string interface_name{"can0"};  ///< 1..IFNAMSIZ−1 (15) characters

  template <class V>
  static void fields(V& v) {
    v("interface", &SocketCanConfig::interface_name, field::any(), "", "the CAN interface's name, 1..15 characters");
  }
};

class SocketCanTransport final : public CanTransport {
 public:
  static constexpr int kMaxReadsPerReceive = 64;

  explicit SocketCanTransport(SocketCanConfig config = SocketCanConfig{});
  ~SocketCanTransport() override;

  /// Validates the interface name (std::invalid_argument naming
  /// SocketCanConfig.interface_name: empty, ≥ IFNAMSIZ characters, or containing
  /// '/' or whitespace), then socket() → if_nametoindex() → bind(); each failure
  /// throws std::runtime_error with the call and the errno text. Reopens if
  /// already open. Not RT-safe (configure time).
  void open();
  const SocketCanConfig& config() const noexcept { return config_; }
  /// The kernel's interface index (0 if not open).
  int interfaceIndex() const noexcept { return ifindex_; }

  /// write() of one struct can_frame, non-blocking. kWouldBlock when the
  /// device queue is full (EAGAIN/ENOBUFS; counted in tx_dropped). RT-safe.
  CanStatus send(const CanFrame& frame) noexcept override;
  /// read() of one struct can_frame, non-blocking (at most kMaxReadsPerReceive
  /// reads per call). Reads of another size (CAN FD) or with len > 8 are
  /// skipped and counted in rx_malformed, error frames in rx_dropped;
  /// kMalformed if only such input was read. RT-safe.
  CanStatus receive(CanFrame& frame) noexcept override;

  /// ppoll() on the raw socket for up to timeout_us [µs]. RT-safe.
  bool waitReadable(std::uint32_t timeout_us) noexcept override;

  void close() noexcept override;
  bool isOpen() const noexcept override { return fd_ >= 0; }

 private:
  SocketCanConfig config_;
  int fd_{-1};
  int ifindex_{0};
};

}  // namespace can
}  // namespace poise
