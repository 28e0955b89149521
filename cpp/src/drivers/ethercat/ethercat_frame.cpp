// EtherCAT frame codec — see the header for the layout.
#include "poise/drivers/ethercat/ethercat_frame.hpp"

#include <cstring>

#include "poise/drivers/ethercat/little_endian.hpp"

namespace poise::ethercat {

namespace {
constexpr std::uint16_t kLengthMask = 0x07FF;
constexpr std::uint16_t kCirculatingBit = 1u << 14;
constexpr std::uint16_t kMoreFollowsBit = 1u << 15;
}  // namespace

const char* to_string(FrameError e) {
  switch (e) {
    case FrameError::kOk: return "ok";
    case FrameError::kTooShort: return "too_short";
    case FrameError::kOversized: return "oversized";
    case FrameError::kWrongType: return "wrong_type";
    case FrameError::kLengthMismatch: return "length_mismatch";
    case FrameError::kTruncatedDatagram: return "truncated_datagram";
    case FrameError::kTrailingBytes: return "trailing_bytes";
    case FrameError::kTooManyDatagrams: return "too_many_datagrams";
  }
  return "unknown";
}

std::uint16_t DatagramView::wkc() const { return le::getU16(wkc_ptr); }
void DatagramView::setWkc(std::uint16_t w) const { le::putU16(wkc_ptr, w); }

FrameError FrameParser::parse(std::uint8_t* frame, std::size_t bytes) {
  count_ = 0;
  if (bytes > kMaxFrameBytes) return FrameError::kOversized;
  if (frame == nullptr || bytes < kFrameHeaderBytes + kDatagramHeaderBytes + kWkcBytes) return FrameError::kTooShort;
  const std::uint16_t header = le::getU16(frame);
  if ((header >> 12) != kFrameTypeDatagrams) return FrameError::kWrongType;
  if ((header & kLengthMask) != bytes - kFrameHeaderBytes) return FrameError::kLengthMismatch;

  std::size_t pos = kFrameHeaderBytes;
  for (;;) {
    if (count_ == kMaxDatagrams) return FrameError::kTooManyDatagrams;
    if (pos + kDatagramHeaderBytes + kWkcBytes > bytes) return FrameError::kTruncatedDatagram;
    std::uint8_t* h = frame + pos;
    DatagramView& v = views_[count_];
    v.cmd = h[0];
    v.idx = h[1];
    v.address = le::getU32(h + 2);
    const std::uint16_t len_flags = le::getU16(h + 6);
    v.length = len_flags & kLengthMask;
    v.circulating = (len_flags & kCirculatingBit) != 0;
    v.more_follows = (len_flags & kMoreFollowsBit) != 0;
    v.irq = le::getU16(h + 8);
    const std::size_t end = pos + kDatagramHeaderBytes + v.length + kWkcBytes;
    if (end > bytes) return FrameError::kTruncatedDatagram;
    v.data = h + kDatagramHeaderBytes;
    v.wkc_ptr = v.data + v.length;
    ++count_;
    pos = end;
    if (!v.more_follows) {
      if (pos != bytes) {
        count_ = 0;
        return FrameError::kTrailingBytes;
      }
      return FrameError::kOk;
    }
    if (pos == bytes) {
      count_ = 0;
      return FrameError::kTruncatedDatagram;  // M set, nothing follows
    }
  }
}

FrameBuilder::FrameBuilder(std::uint8_t* buffer, std::size_t capacity)
    : buf_(buffer), capacity_(capacity < kMaxFrameBytes ? capacity : kMaxFrameBytes) {}

std::uint8_t* FrameBuilder::add(EcatCommand cmd, std::uint8_t idx, std::uint32_t address, std::uint16_t length,
                                std::uint16_t irq) {
  const std::size_t need = kDatagramHeaderBytes + length + kWkcBytes;
  if (buf_ == nullptr || length > kLengthMask || size_ + need > capacity_) return nullptr;
  std::uint8_t* h = buf_ + size_;
  h[0] = static_cast<std::uint8_t>(cmd);
  h[1] = idx;
  le::putU32(h + 2, address);
  le::putU16(h + 6, length);
  le::putU16(h + 8, irq);
  std::memset(h + kDatagramHeaderBytes, 0, length + kWkcBytes);
  if (last_header_) le::putU16(last_header_ + 6, le::getU16(last_header_ + 6) | kMoreFollowsBit);
  last_header_ = h;
  size_ += need;
  return h + kDatagramHeaderBytes;
}

std::size_t FrameBuilder::finish() {
  if (last_header_ == nullptr) return 0;
  const std::size_t payload = size_ - kFrameHeaderBytes;
  le::putU16(buf_, static_cast<std::uint16_t>((payload & kLengthMask) | (kFrameTypeDatagrams << 12)));
  return size_;
}

}  // namespace poise::ethercat
