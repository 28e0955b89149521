// CanTransport — the RT-safe interface between the motor drivers and a CAN bus
// (SocketCAN, CAN over UDP, ...).
//
// Lifecycle: construct with a configuration → open() (configure time: may
// allocate, throws on bad configuration or OS failure) → send()/receive() from
// ONE thread (RT-safe: non-blocking, no allocation, no exception) → close().
// The counters are plain integers owned by that thread.
#pragma once

#include <cstddef>
#include <cstdint>

#include "poise/drivers/can/can_frame.hpp"

namespace poise {
namespace can {

/// Outcome of send()/receive(). Never thrown.
enum class CanStatus : std::uint8_t {
  kOk = 0,
  kWouldBlock,    ///< receive: nothing pending; send: the OS queue is full (frame dropped)
  kNotOpen,       ///< open() was not called (or failed), or close() was called
  kInvalidFrame,  ///< send: !frame.valid() (or a batch too large); nothing was sent
  kMalformed,     ///< receive: only malformed input was read in this call (counted;
                  ///< call again — more may be pending)
  kError,         ///< an OS error; see CanTransport::lastErrno()
};

const char* to_string(CanStatus s) noexcept;

/// Transport-independent counters (monotonic since open()).
struct CanCounters {
  std::uint64_t sent{0};          ///< frames handed to the OS
  std::uint64_t received{0};      ///< frames delivered by receive()
  std::uint64_t tx_dropped{0};    ///< frames not sent: OS queue full or OS error
  std::uint64_t tx_invalid{0};    ///< frames refused by send(): !valid()
  std::uint64_t rx_malformed{0};  ///< rejected input: UDP datagrams / SocketCAN reads
  std::uint64_t rx_dropped{0};    ///< well-formed frames not delivered (stale or
                                  ///< duplicate sequence number, error frames)
  std::uint64_t rx_lost{0};       ///< datagrams known to be lost (UDP sequence gaps)
  std::uint64_t errors{0};        ///< OS errors other than would-block
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  CanTransport() = default;
  CanTransport(const CanTransport&) = delete;
  CanTransport& operator=(const CanTransport&) = delete;

  /// Queues one frame without blocking. RT-safe.
  virtual CanStatus send(const CanFrame& frame) noexcept = 0;
  /// Queues `n` frames. The default sends them one by one and stops at the
  /// first status other than kOk (frames before it went out); transports that
  /// can (CAN over UDP: one datagram) send all or none. RT-safe.
  virtual CanStatus sendBatch(const CanFrame* frames, std::size_t n) noexcept {
    if (frames == nullptr || n == 0) return CanStatus::kInvalidFrame;
    for (std::size_t i = 0; i < n; ++i) {
      const CanStatus s = send(frames[i]);
      if (s != CanStatus::kOk) return s;
    }
    return CanStatus::kOk;
  }
  /// Takes one received frame without blocking; kWouldBlock when none is
  /// pending (`frame` unchanged unless kOk). RT-safe.
  virtual CanStatus receive(CanFrame& frame) noexcept = 0;

  /// Waits up to timeout_us [µs] until receive() has something to return
  /// (a frame, or input to reject); false on timeout or when not open.
  /// timeout_us = 0 only checks. RT-safe (bounded by the timeout).
  virtual bool waitReadable(std::uint32_t timeout_us) noexcept = 0;

  /// Releases the OS resources; idempotent, also done by the destructor.
  /// Not RT-safe (a system call that may sleep).
  virtual void close() noexcept = 0;
  virtual bool isOpen() const noexcept = 0;

  const CanCounters& counters() const noexcept { return counters_; }
  /// errno of the last kError (0 if none). RT-safe.
  int lastErrno() const noexcept { return last_errno_; }

 protected:
  CanCounters counters_;
  int last_errno_{0};
};

}  // namespace can
}  // namespace poise
