// CanFrame — one classic CAN 2.0 frame (ISO 11898-1), a plain value type.
//
//  * id:       11-bit (standard, `extended == false`) or 29-bit (extended) identifier,
//              without any flag bits (flags are separate members).
//  * dlc:      payload length in bytes, 0..8 (classic CAN; CAN FD is not supported).
//  * data:     always 8 bytes; bytes at index ≥ dlc are ignored by operator== and
//              by the transports (they send zeros there).
//  * rtr:      remote transmission request — carries a dlc but no payload.
//
// No allocation, no exception: every member function is RT-safe.
#pragma once

#include <array>
#include <cstdint>

namespace poise {
namespace can {

struct CanFrame {
  static constexpr std::uint32_t kMaxStandardId = 0x7FFu;      ///< 11 bits
  static constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFFu; ///< 29 bits
  static constexpr std::uint8_t kMaxDlc = 8;

  std::uint32_t id{0};          ///< identifier, ≤ kMaxStandardId or ≤ kMaxExtendedId
  std::uint8_t dlc{0};          ///< payload length [bytes], 0..8
  bool extended{false};         ///< 29-bit identifier
  bool rtr{false};              ///< remote transmission request (no payload)
  std::array<std::uint8_t, 8> data{};  ///< payload, data[0] is sent first

  /// A standard (11-bit) data frame with `len` (clamped to 8) bytes from `bytes`
  /// (may be null when len == 0). RT-safe. Does not validate `id`: see valid().
  static CanFrame standard(std::uint32_t id, const std::uint8_t* bytes, std::uint8_t len) noexcept {
    return make(id, false, bytes, len);
  }
  /// An extended (29-bit) data frame; as standard().
  static CanFrame extendedFrame(std::uint32_t id, const std::uint8_t* bytes, std::uint8_t len) noexcept {
    return make(id, true, bytes, len);
  }

  /// dlc ≤ 8 and id within the 11- or 29-bit range of its format. RT-safe.
  bool valid() const noexcept {
    return dlc <= kMaxDlc && id <= (extended ? kMaxExtendedId : kMaxStandardId);
  }

  /// Equal when id, format, rtr, dlc and the first dlc data bytes are equal
  /// (an RTR frame's data bytes are not compared). RT-safe.
  friend bool operator==(const CanFrame& a, const CanFrame& b) noexcept {
    if (a.id != b.id || a.extended != b.extended || a.rtr != b.rtr || a.dlc != b.dlc) return false;
    if (a.rtr) return true;
    const std::uint8_t n = a.dlc <= kMaxDlc ? a.dlc : kMaxDlc;
    for (std::uint8_t i = 0; i < n; ++i) {
      if (a.data[i] != b.data[i]) return false;
    }
    return true;
  }
  friend bool operator!=(const CanFrame& a, const CanFrame& b) noexcept { return !(a == b); }

 private:
  static CanFrame make(std::uint32_t id, bool ext, const std::uint8_t* bytes, std::uint8_t len) noexcept {
    CanFrame f;
    f.id = id;
    f.extended = ext;
    f.dlc = len <= kMaxDlc ? len : kMaxDlc;
    if (bytes != nullptr) {
      for (std::uint8_t i = 0; i < f.dlc; ++i) f.data[i] = bytes[i];
    }
    return f;
  }
};

}  // namespace can
}  // namespace poise
