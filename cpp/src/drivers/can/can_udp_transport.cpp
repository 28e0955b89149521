#include "poise/drivers/can/can_udp_transport.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace poise {
namespace can {

namespace {

inline std::uint32_t readU32(const std::uint8_t* p) noexcept {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

}  // namespace

CanUdpTransport::CanUdpTransport(CanUdpConfig config) : config_(std::move(config)) {}

CanUdpTransport::~CanUdpTransport() { close(); }

void CanUdpTransport::open() {
  close();
  // Validate the whole configuration before any socket exists.
  udp::parseIpv4(config_.local_address, "CanUdpConfig.local_address");
  if (config_.require_remote && config_.remote_port == 0) {
    throw std::invalid_argument(
        "CanUdpConfig.remote_port (= 0) must be in 1..65535 when require_remote is set");
  }
  udp::Endpoint remote{};
  if (config_.remote_port != 0) {
    remote = udp::makeEndpoint(config_.remote_address, config_.remote_port, "CanUdpConfig.remote_address");
  }
  udp::UdpSocketOptions options;
  options.bind_address = config_.local_address;
  options.bind_port = config_.local_port;
  options.receive_buffer_bytes = config_.receive_buffer_bytes;
  options.send_buffer_bytes = config_.send_buffer_bytes;
  options.owner = "CanUdpTransport";
  options.address_field = "CanUdpConfig.local_address";
  options.port_field = "CanUdpConfig.local_port";
  socket_.open(options);

  have_remote_ = config_.remote_port != 0;
  remote_ = remote;
  counters_ = CanCounters{};
  udp_ = CanUdpCounters{};
  last_errno_ = 0;
  tx_seq_ = 0;
  rx_synced_ = false;
  rx_expected_ = 0;
  stale_run_ = 0;
  rx_pos_ = 0;
  rx_pending_ = 0;
}

void CanUdpTransport::setRemote(const std::string& address, std::uint16_t port) {
  if (port == 0) throw std::invalid_argument("CanUdpConfig.remote_port (= 0) must be in 1..65535");
  remote_ = udp::makeEndpoint(address, port, "CanUdpConfig.remote_address");
  config_.remote_address = address;
  config_.remote_port = port;
  have_remote_ = true;
}

void CanUdpTransport::close() noexcept {
  socket_.close();
  rx_pending_ = 0;
}

bool CanUdpTransport::waitReadable(std::uint32_t timeout_us) noexcept {
  if (!isOpen()) return false;
  if (rx_pending_ > 0) return true;
  return socket_.waitReadable(udp::monotonicNs() + static_cast<std::int64_t>(timeout_us) * 1000);
}

CanStatus CanUdpTransport::send(const CanFrame& frame) noexcept { return sendBatch(&frame, 1); }

CanStatus CanUdpTransport::sendBatch(const CanFrame* frames, std::size_t n) noexcept {
  if (!isOpen() || !have_remote_) return CanStatus::kNotOpen;
  if (frames == nullptr || n == 0 || n > kMaxFramesPerDatagram) {
    counters_.tx_invalid += n;
    return CanStatus::kInvalidFrame;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!frames[i].valid()) {
      counters_.tx_invalid += n;
      return CanStatus::kInvalidFrame;
    }
  }
  std::uint8_t* p = tx_buf_.data();
  p[0] = kVersion;
  p[1] = kOpData;
  p[2] = tx_seq_;
  p[3] = static_cast<std::uint8_t>(n >> 8);
  p[4] = static_cast<std::uint8_t>(n & 0xFFu);
  std::size_t pos = kHeaderBytes;
  for (std::size_t i = 0; i < n; ++i) {
    const CanFrame& f = frames[i];
    const std::uint32_t id = f.id | (f.extended ? kEffFlag : 0u) | (f.rtr ? kRtrFlag : 0u);
    p[pos + 0] = static_cast<std::uint8_t>(id >> 24);
    p[pos + 1] = static_cast<std::uint8_t>(id >> 16);
    p[pos + 2] = static_cast<std::uint8_t>(id >> 8);
    p[pos + 3] = static_cast<std::uint8_t>(id);
    p[pos + 4] = f.dlc;
    pos += 5;
    if (!f.rtr) {
      for (std::uint8_t k = 0; k < f.dlc; ++k) p[pos + k] = f.data[k];
      pos += f.dlc;
    }
  }
  const ssize_t w = socket_.sendTo(p, pos, remote_);
  if (w == static_cast<ssize_t>(pos)) {
    ++tx_seq_;
    ++udp_.datagrams_sent;
    counters_.sent += n;
    return CanStatus::kOk;
  }
  counters_.tx_dropped += n;
  const int e = w < 0 ? static_cast<int>(-w) : EMSGSIZE;
  if (e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS) return CanStatus::kWouldBlock;
  ++counters_.errors;
  last_errno_ = e;
  return CanStatus::kError;
}

CanUdpTransport::Verdict CanUdpTransport::validateDatagram(const std::uint8_t* b, std::size_t n,
                                                           std::uint16_t& count) noexcept {
  if (n > kMaxDatagramBytes) return Verdict::kOversized;
  if (n < kHeaderBytes) return Verdict::kTruncated;
  if (b[0] != kVersion) return Verdict::kWrongVersion;
  if (b[1] != kOpData) return Verdict::kWrongOpCode;
  count = static_cast<std::uint16_t>((std::uint16_t{b[3]} << 8) | b[4]);
  std::size_t pos = kHeaderBytes;
  for (std::uint32_t i = 0; i < count; ++i) {
    if (n - pos < 5) return Verdict::kTruncated;
    const std::uint32_t id = readU32(b + pos);
    const std::uint8_t len = b[pos + 4];
    pos += 5;
    if (len & kFdLenFlag) return Verdict::kFdFrame;
    if (len > CanFrame::kMaxDlc) return Verdict::kBadLength;
    if (!(id & kEffFlag) && (id & CanFrame::kMaxExtendedId & ~CanFrame::kMaxStandardId)) {
      return Verdict::kBadId;
    }
    if (!(id & kRtrFlag)) {
      if (n - pos < len) return Verdict::kTruncated;
      pos += len;
    }
  }
  if (pos != n) return Verdict::kTrailingBytes;
  return Verdict::kOk;
}

void CanUdpTransport::countMalformed(Verdict v) noexcept {
  ++counters_.rx_malformed;
  switch (v) {
    case Verdict::kOversized: ++udp_.oversized; break;
    case Verdict::kTruncated: ++udp_.truncated; break;
    case Verdict::kWrongVersion: ++udp_.wrong_version; break;
    case Verdict::kWrongOpCode: ++udp_.wrong_op_code; break;
    case Verdict::kFdFrame: ++udp_.fd_frame; break;
    case Verdict::kBadLength: ++udp_.bad_length; break;
    case Verdict::kBadId: ++udp_.bad_id; break;
    case Verdict::kTrailingBytes: ++udp_.trailing_bytes; break;
    case Verdict::kOk: break;
  }
}

bool CanUdpTransport::acceptSequence(std::uint8_t seq, std::uint16_t count) noexcept {
  if (rx_synced_) {
    const std::uint8_t d = static_cast<std::uint8_t>(seq - rx_expected_);
    if (d >= 128) {
      if (++stale_run_ < kResyncAfterStale) {
        if (seq == static_cast<std::uint8_t>(rx_expected_ - 1)) {
          ++udp_.seq_duplicate;
        } else {
          ++udp_.seq_reordered;
        }
        counters_.rx_dropped += count;
        return false;
      }
      ++udp_.seq_resync;  // a restarted sender: take this datagram as the new origin
    } else if (d > 0) {
      udp_.seq_lost += d;
      counters_.rx_lost += d;
    }
  }
  rx_synced_ = true;
  rx_expected_ = static_cast<std::uint8_t>(seq + 1);
  stale_run_ = 0;
  return true;
}

bool CanUdpTransport::decodeFrameAt(const std::uint8_t* b, std::size_t& pos, CanFrame& frame) noexcept {
  const std::uint32_t id = readU32(b + pos);
  const std::uint8_t len = b[pos + 4];
  pos += 5;
  const bool rtr = (id & kRtrFlag) != 0;
  const std::size_t data_pos = pos;
  if (!rtr) pos += len;
  if (id & kErrFlag) return false;
  CanFrame f;
  f.extended = (id & kEffFlag) != 0;
  f.rtr = rtr;
  f.id = id & (f.extended ? CanFrame::kMaxExtendedId : CanFrame::kMaxStandardId);
  f.dlc = len;
  if (!rtr) {
    for (std::uint8_t k = 0; k < len; ++k) f.data[k] = b[data_pos + k];
  }
  frame = f;
  return true;
}

bool CanUdpTransport::nextPendingFrame(CanFrame& frame) noexcept {
  while (rx_pending_ > 0) {
    --rx_pending_;
    if (!decodeFrameAt(rx_buf_.data(), rx_pos_, frame)) {
      ++udp_.error_frames;
      ++counters_.rx_dropped;
      continue;
    }
    ++counters_.received;
    return true;
  }
  return false;
}

CanStatus CanUdpTransport::receive(CanFrame& frame) noexcept {
  if (!isOpen()) return CanStatus::kNotOpen;
  if (nextPendingFrame(frame)) return CanStatus::kOk;
  bool saw_malformed = false;
  for (int i = 0; i < kMaxDatagramsPerReceive; ++i) {
    const ssize_t r = socket_.receive(rx_buf_.data(), rx_buf_.size(), nullptr);
    if (r < 0) {
      const int e = static_cast<int>(-r);
      if (e == EAGAIN) return saw_malformed ? CanStatus::kMalformed : CanStatus::kWouldBlock;
      ++counters_.errors;
      last_errno_ = e;
      return CanStatus::kError;
    }
    std::uint16_t count = 0;
    const Verdict v = validateDatagram(rx_buf_.data(), static_cast<std::size_t>(r), count);
    if (v != Verdict::kOk) {
      countMalformed(v);
      saw_malformed = true;
      continue;
    }
    if (!acceptSequence(rx_buf_[2], count)) continue;
    ++udp_.datagrams_received;
    rx_pos_ = kHeaderBytes;
    rx_pending_ = count;
    if (nextPendingFrame(frame)) return CanStatus::kOk;
  }
  return saw_malformed ? CanStatus::kMalformed : CanStatus::kWouldBlock;
}

}  // namespace can
}  // namespace poise
