// Walking commands from outside poise_rt: one small UDP datagram (127.0.0.1 by
// default) that a person's joystick bridge or a higher-level planner sends
// repeatedly (10–50 Hz), each carrying the whole command (a level, not an
// event: a lost datagram costs nothing, the next one says the same).
//
// Datagram, 32 bytes, little-endian (poise.rt.Commander builds it):
//
//   offset size  field
//        0    4  magic     "PWCM" (0x50 0x57 0x43 0x4D)
//        4    2  version   1 (uint16)
//        6    2  flags     bit 0: walk (1: walk at the velocity, 0: stand / stop);
//                          other bits 0
//        8    4  sequence  uint32, increasing per sender (1, 2, …)
//       12    4  reserved  0
//       16    4  forward   float32 [m/s] (heading frame)
//       20    4  lateral   float32 [m/s], left > 0
//       24    4  yaw_rate  float32 [rad/s], left > 0
//       28    4  crc32     CRC-32 (IEEE 802.3, zlib.crc32) of bytes 0–27
//
// Rejected and counted (never acted on): longer than 32 bytes (oversized);
// another magic, shorter than 32 bytes, a bad CRC, reserved bits or bytes set,
// a non-finite velocity (malformed); a version other than 1 (wrong_version);
// a sequence number not above the last accepted one (out_of_order: a stale,
// duplicated or reordered datagram). Once no datagram has been accepted for
// the channel's timeout, the next valid one is accepted whatever its sequence
// (a restarted sender starts again at 1). An accepted velocity beyond the
// robot's reach is not an error: the walking-command rule saturates it
// (walk_command.hpp).
//
// Threading: the MPC thread owns the channel (non-blocking reads, no lock);
// decodeWalkDatagram and encodeWalkDatagram are pure and RT-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "poise/drivers/udp/udp_socket.hpp"
#include "poise/planning/walk_command.hpp"

namespace poise {
namespace rt {

constexpr std::size_t kWalkDatagramBytes = 32;
constexpr std::uint16_t kWalkDatagramVersion = 1;
constexpr std::uint16_t kWalkFlagWalk = 1u << 0;

/// A decoded datagram.
struct WalkDatagram {
  std::uint32_t sequence{0};
  bool walk{false};
  WalkCommand command;
};

enum class WalkDatagramStatus : std::uint8_t { kOk = 0, kMalformed, kOversized, kWrongVersion };

/// Decodes `bytes` bytes (the datagram's real size: may exceed what was
/// stored in `data`, which holds min(bytes, capacity)). RT-safe.
WalkDatagramStatus decodeWalkDatagram(const std::uint8_t* data, std::size_t capacity, std::size_t bytes,
                                      WalkDatagram& out) noexcept;
/// The 32-byte datagram of `d`. RT-safe.
void encodeWalkDatagram(const WalkDatagram& d, std::uint8_t out[kWalkDatagramBytes]) noexcept;
/// CRC-32 (IEEE 802.3, reflected, as zlib.crc32). RT-safe.
std::uint32_t crc32(const std::uint8_t* data, std::size_t bytes) noexcept;

struct WalkCommandChannelCounters {
  std::uint64_t received{0};       ///< datagrams read
  std::uint64_t accepted{0};
  std::uint64_t malformed{0};
  std::uint64_t oversized{0};
  std::uint64_t wrong_version{0};
  std::uint64_t out_of_order{0};   ///< sequence not above the last accepted (stale, duplicate, reordered)
  std::uint64_t rejected() const noexcept { return malformed + oversized + wrong_version + out_of_order; }
};

class WalkCommandChannel {
 public:
  /// Binds address:port (non-blocking). Throws std::invalid_argument /
  /// std::runtime_error naming commands.address / commands.port. Not RT-safe.
  WalkCommandChannel(const std::string& address, std::uint16_t port, double timeout);

  std::uint16_t port() const noexcept { return socket_.localPort(); }

  /// Reads every queued datagram; `now` is the receiver's clock [s] (the tick
  /// clock of the MPC thread's snapshot). True if at least one was accepted:
  /// latest() is then the newest accepted. Non-blocking; allocates nothing.
  bool poll(double now) noexcept;
  const WalkDatagram& latest() const noexcept { return latest_; }
  /// The clock of the last accepted datagram [s] (−inf: none yet).
  double lastAccepted() const noexcept { return last_accepted_; }
  const WalkCommandChannelCounters& counters() const noexcept { return counters_; }

 private:
  udp::UdpSocket socket_;
  double timeout_;
  WalkDatagram latest_;
  bool have_sequence_{false};
  double last_accepted_;
  WalkCommandChannelCounters counters_;
};

}  // namespace rt
}  // namespace poise
