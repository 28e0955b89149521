// EtherCAT frame codec (IEC 61158-4-12 layout), as carried in the payload of a
// UDP datagram ("EtherCAT over UDP", port 0x88A4 = 34980). All little-endian.
//
//   frame    = header(2) datagram{1..n}
//   header   = u16: bits 0–10 length (bytes of datagrams that follow),
//                   bit 11 reserved (0), bits 12–15 type (1 = EtherCAT datagrams)
//   datagram = cmd u8 | idx u8 | address u32 | len u16 | irq u16 | data[len] | wkc u16
//              address: logical (LRD/LWR/LRW) or ADP u16 + ADO u16 (APxx/FPxx/Bxx)
//              len: bits 0–10 length, 11–13 reserved, bit 14 circulating (C),
//                   bit 15 more datagrams follow (M)
//
// The parser and builder work in place on caller-owned buffers: no
// allocation, no exception (RT-safe).
#pragma once

#include <cstddef>
#include <cstdint>

namespace poise::ethercat {

constexpr std::uint16_t kEthercatUdpPort = 0x88A4;  ///< 34980
constexpr std::size_t kFrameHeaderBytes = 2;
constexpr std::size_t kDatagramHeaderBytes = 10;
constexpr std::size_t kWkcBytes = 2;
/// Largest frame accepted or built (header + datagrams): an Ethernet payload.
constexpr std::size_t kMaxFrameBytes = 1500;
/// Largest data of a single datagram in a single-datagram frame.
constexpr std::size_t kMaxDatagramDataBytes = kMaxFrameBytes - kFrameHeaderBytes - kDatagramHeaderBytes - kWkcBytes;
constexpr std::uint8_t kFrameTypeDatagrams = 1;

/// EtherCAT datagram commands.
enum class EcatCommand : std::uint8_t {
  kNop = 0,
  kAprd = 1,
  kApwr = 2,
  kAprw = 3,
  kFprd = 4,
  kFpwr = 5,
  kFprw = 6,
  kBrd = 7,
  kBwr = 8,
  kBrw = 9,
  kLrd = 10,
  kLwr = 11,
  kLrw = 12,
  kArmw = 13,
  kFrmw = 14,
};

/// Why a frame was rejected by the parser.
enum class FrameError : std::uint8_t {
  kOk = 0,
  kTooShort,           ///< fewer bytes than a header and one empty datagram
  kOversized,          ///< more than kMaxFrameBytes
  kWrongType,          ///< header type ≠ 1
  kLengthMismatch,     ///< header length ≠ bytes after the header
  kTruncatedDatagram,  ///< a datagram (header, data or wkc) runs past the end, or M set on the last one
  kTrailingBytes,      ///< bytes after a datagram whose M bit is clear
  kTooManyDatagrams,   ///< more than FrameParser::kMaxDatagrams
};

const char* to_string(FrameError e);

/// One datagram inside a parsed frame; pointers into the frame buffer.
struct DatagramView {
  std::uint8_t cmd{0};
  std::uint8_t idx{0};
  std::uint32_t address{0};
  std::uint16_t length{0};
  bool circulating{false};
  bool more_follows{false};
  std::uint16_t irq{0};
  std::uint8_t* data{nullptr};  ///< `length` bytes, writable in place
  std::uint8_t* wkc_ptr{nullptr};

  std::uint16_t wkc() const;
  void setWkc(std::uint16_t w) const;
};

/// Parses a frame in place (the slave segment rewrites data and wkc in the
/// same buffer and sends it back). RT-safe.
class FrameParser {
 public:
  static constexpr std::size_t kMaxDatagrams = 32;

  FrameError parse(std::uint8_t* frame, std::size_t bytes);
  std::size_t count() const { return count_; }
  const DatagramView& operator[](std::size_t i) const { return views_[i]; }

 private:
  DatagramView views_[kMaxDatagrams];
  std::size_t count_{0};
};

/// Builds a frame into a caller-owned buffer: add() datagrams, then finish().
/// RT-safe.
class FrameBuilder {
 public:
  FrameBuilder(std::uint8_t* buffer, std::size_t capacity);

  /// Appends a datagram with zeroed data and wkc 0; returns its data pointer,
  /// or nullptr if it does not fit (in capacity, kMaxFrameBytes or the 11-bit
  /// length).
  std::uint8_t* add(EcatCommand cmd, std::uint8_t idx, std::uint32_t address, std::uint16_t length,
                    std::uint16_t irq = 0);
  /// Writes the frame header and the more-follows bits; returns the frame
  /// size in bytes (0 if no datagram was added).
  std::size_t finish();

 private:
  std::uint8_t* buf_;
  std::size_t capacity_;
  std::size_t size_{kFrameHeaderBytes};
  std::uint8_t* last_header_{nullptr};
};

}  // namespace poise::ethercat
