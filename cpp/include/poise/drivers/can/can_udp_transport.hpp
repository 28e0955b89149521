// CanUdpTransport — classic CAN frames over UDP, for tests, simulators and
// remote benches. Non-blocking IPv4 UDP socket, bound to 127.0.0.1 by default.
//
// Wire framing (compatible with the open "cannelloni" UDP format, version 2;
// all multi-byte fields big-endian / network byte order):
//
//   datagram = header, then `count` frames, nothing after the last frame
//   header (5 bytes):
//     u8   version   = 2
//     u8   op_code   = 0 (DATA; cannelloni's ACK = 1 / NACK = 2 are rejected)
//     u8   seq_no    sender's datagram counter, +1 per datagram, wraps 255 → 0
//     u16  count     number of CAN frames that follow
//   frame (5 + n bytes):
//     u32  can_id    identifier | CAN_EFF_FLAG 0x80000000 (29-bit id)
//                               | CAN_RTR_FLAG 0x40000000 (remote request)
//                               | CAN_ERR_FLAG 0x20000000 (error frame)
//     u8   len       payload length 0..8; bit 0x80 = CAN FD frame (rejected here)
//     u8   data[n]   n = len, or n = 0 for an RTR frame (it has a len but no data)
//
// Sending: one datagram per send() (count = 1) or per sendBatch() (count ≤
// kMaxFramesPerDatagram, so a datagram stays ≤ kMaxDatagramBytes, one Ethernet
// MTU). Only datagrams that left the socket consume a sequence number.
//
// Receiving: a datagram is validated as a whole before any of its frames is
// delivered; receive() then hands out its frames one at a time. A malformed
// datagram is dropped entirely and counted once, by the first reason found:
//   oversized      > kMaxDatagramBytes
//   truncated      shorter than the header or than its frames declare
//   wrong_version  version ≠ 2
//   wrong_op_code  op_code ≠ DATA
//   fd_frame       a frame's len has bit 0x80 (CAN FD)
//   bad_length     a frame's len > 8
//   bad_id         a standard (no EFF flag) frame with id bits above 0x7FF set
//   trailing_bytes bytes left after the declared frames
// Error frames (CAN_ERR_FLAG) are well-formed but not delivered (error_frames).
// Sequence numbers (checked after validation, first datagram synchronises):
//   d = (seq − expected) mod 256;  d = 0 in order;  1 ≤ d ≤ 127: a gap, d datagrams
//   counted as lost, the datagram is accepted;  d ≥ 128: stale — a duplicate
//   (seq = expected − 1) or reordered datagram, dropped (its frames count as
//   rx_dropped). After kResyncAfterStale consecutive stale datagrams (a restarted
//   sender) the receiver re-synchronises on the next one (seq_resync).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "poise/common/fields.hpp"
#include "poise/drivers/can/can_transport.hpp"
#include "poise/drivers/udp/udp_socket.hpp"

namespace poise {
namespace can {

/// Configuration; read by open(). Addresses are IPv4 dotted quads.
struct CanUdpConfig {
  std::string local_address{"127.0.0.1"};   ///< bind address ("0.0.0.0" = all interfaces)
  std::uint16_t local_port{0};              ///< bind port; 0 = an ephemeral port (see localPort())
  std::string remote_address{"127.0.0.1"};  ///< where send() goes
  std::uint16_t remote_port{0};             ///< 0 = no remote yet (only if !require_remote)
  bool require_remote{true};                ///< open() throws if remote_port == 0
  int receive_buffer_bytes{0};              ///< SO_RCVBUF request [bytes]; 0 = the OS default
  int send_buffer_bytes{0};                 ///< SO_SNDBUF request [bytes]; 0 = the OS default

  /// The configurable fields (require_remote is the caller's choice, not a file's).
  template <class V>
  static void fields(V& v) {
    using C = CanUdpConfig;
    v("local_address", &C::local_address, field::any(), "", "bind address, a dotted quad (0.0.0.0: all interfaces)");
    v("local_port", &C::local_port, field::any(), "", "bind port; 0: an ephemeral port");
    v("remote_address", &C::remote_address, field::any(), "", "where the frames go, a dotted quad");
    v("remote_port", &C::remote_port, field::any(), "", "its port");
    v("receive_buffer_bytes", &C::receive_buffer_bytes, field::nonNegative("≥ 0 bytes (0: the OS default)"), "bytes",
      "SO_RCVBUF request; 0: the OS default");
    v("send_buffer_bytes", &C::send_buffer_bytes, field::nonNegative("≥ 0 bytes (0: the OS default)"), "bytes",
      "SO_SNDBUF request; 0: the OS default");
  }
};

/// Per-reason counters of the UDP transport (monotonic since open()).
struct CanUdpCounters {
  std::uint64_t datagrams_sent{0};
  std::uint64_t datagrams_received{0};  ///< well-formed, in-sequence datagrams accepted
  // malformed datagrams, by reason (their sum is CanCounters::rx_malformed)
  std::uint64_t oversized{0};
  std::uint64_t truncated{0};
  std::uint64_t wrong_version{0};
  std::uint64_t wrong_op_code{0};
  std::uint64_t fd_frame{0};
  std::uint64_t bad_length{0};
  std::uint64_t bad_id{0};
  std::uint64_t trailing_bytes{0};
  // well-formed but not delivered
  std::uint64_t error_frames{0};     ///< frames with CAN_ERR_FLAG
  std::uint64_t seq_duplicate{0};    ///< datagrams with seq = expected − 1
  std::uint64_t seq_reordered{0};    ///< other stale datagrams
  std::uint64_t seq_lost{0};         ///< datagrams missing in sequence gaps (= CanCounters::rx_lost)
  std::uint64_t seq_resync{0};       ///< re-synchronisations after a stale run
};

class CanUdpTransport final : public CanTransport {
 public:
  static constexpr std::uint8_t kVersion = 2;
  static constexpr std::uint8_t kOpData = 0;
  static constexpr std::size_t kHeaderBytes = 5;
  static constexpr std::size_t kMaxFrameBytes = 4 + 1 + 8;
  static constexpr std::size_t kMaxDatagramBytes = 1472;  ///< 1500 MTU − IPv4 − UDP headers
  static constexpr std::size_t kMaxFramesPerDatagram = (kMaxDatagramBytes - kHeaderBytes) / kMaxFrameBytes;
  static constexpr int kMaxDatagramsPerReceive = 64;  ///< bound on the work of one receive()
  static constexpr int kResyncAfterStale = 8;
  static constexpr std::uint32_t kEffFlag = 0x80000000u;
  static constexpr std::uint32_t kRtrFlag = 0x40000000u;
  static constexpr std::uint32_t kErrFlag = 0x20000000u;
  static constexpr std::uint8_t kFdLenFlag = 0x80;

  explicit CanUdpTransport(CanUdpConfig config = CanUdpConfig{});
  ~CanUdpTransport() override;

  /// Creates the non-blocking socket and binds it. Throws std::invalid_argument
  /// naming the CanUdpConfig field (bad address string, remote_port 0 while
  /// require_remote) and std::runtime_error with the errno text (socket/bind
  /// failure). Reopens if already open (counters and sequence state reset).
  /// Not RT-safe (configure time); nothing allocates after it.
  void open();
  /// Sets (or changes) the destination; same validation as open(). Not RT-safe.
  void setRemote(const std::string& address, std::uint16_t port);
  /// The bound port (the ephemeral one if local_port was 0); 0 if not open.
  std::uint16_t localPort() const noexcept { return socket_.localPort(); }
  const CanUdpConfig& config() const noexcept { return config_; }

  /// One frame in one datagram. RT-safe. kNotOpen also when no remote is set.
  CanStatus send(const CanFrame& frame) noexcept override;
  /// `n` frames (0 < n ≤ kMaxFramesPerDatagram) in one datagram, all or none:
  /// kInvalidFrame (nothing sent) if n is out of range or a frame is invalid.
  /// RT-safe.
  CanStatus sendBatch(const CanFrame* frames, std::size_t n) noexcept override;
  /// Next frame of the current datagram, else reads datagrams (at most
  /// kMaxDatagramsPerReceive) until one yields a frame. kWouldBlock when the
  /// socket is empty; kMalformed when malformed datagrams were dropped and no
  /// frame was found. If the bound is hit, more datagrams may still be pending
  /// (the next call continues). RT-safe.
  CanStatus receive(CanFrame& frame) noexcept override;

  /// True at once if frames of the current datagram are pending, else waits
  /// up to timeout_us [µs] for a datagram. RT-safe.
  bool waitReadable(std::uint32_t timeout_us) noexcept override;

  void close() noexcept override;
  bool isOpen() const noexcept override { return socket_.isOpen(); }

  const CanUdpCounters& udpCounters() const noexcept { return udp_; }

  /// Why a datagram is rejected (the reasons of the file comment, in order).
  enum class Verdict : std::uint8_t {
    kOk = 0,
    kOversized,
    kTruncated,
    kWrongVersion,
    kWrongOpCode,
    kFdFrame,
    kBadLength,
    kBadId,
    kTrailingBytes,
  };
  /// Validates a whole datagram of n bytes (no socket: the receive path and
  /// the fuzz harness use it); on kOk `count` is its number of frames. RT-safe.
  static Verdict validateDatagram(const std::uint8_t* data, std::size_t n, std::uint16_t& count) noexcept;
  /// Decodes the frame at data[pos] of a datagram validateDatagram() accepted
  /// and advances pos past it; false (frame unchanged) for an error frame
  /// (CAN_ERR_FLAG), which is not delivered. RT-safe.
  static bool decodeFrameAt(const std::uint8_t* data, std::size_t& pos, CanFrame& frame) noexcept;

 private:
  void countMalformed(Verdict v) noexcept;
  bool acceptSequence(std::uint8_t seq, std::uint16_t count) noexcept;
  bool nextPendingFrame(CanFrame& frame) noexcept;

  CanUdpConfig config_;
  udp::UdpSocket socket_;
  bool have_remote_{false};
  udp::Endpoint remote_{};
  std::uint8_t tx_seq_{0};
  bool rx_synced_{false};
  std::uint8_t rx_expected_{0};
  int stale_run_{0};
  std::size_t rx_pos_{0};          // read offset of the next pending frame
  std::uint16_t rx_pending_{0};    // frames of the current datagram not yet parsed
  CanUdpCounters udp_;
  std::array<std::uint8_t, kMaxDatagramBytes> tx_buf_{};
  std::array<std::uint8_t, kMaxDatagramBytes + 1> rx_buf_{};
};

}  // namespace can
}  // namespace poise
