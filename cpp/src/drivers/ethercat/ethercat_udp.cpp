// EtherCAT-style master and slave segment over UDP — see the header for the
// frame and image layout. Per-tick paths use only preallocated buffers and
// non-blocking syscalls (recvfrom, sendto, ppoll, clock_gettime) through udp::UdpSocket.
#include "poise/drivers/ethercat/ethercat_udp.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include "poise/drivers/ethercat/little_endian.hpp"

namespace poise::ethercat {

namespace {

using udp::monotonicNs;

udp::UdpSocketOptions socketOptions(const std::string& owner, const std::string& bind_address,
                                    std::uint16_t bind_port) {
  udp::UdpSocketOptions o;
  o.bind_address = bind_address;
  o.bind_port = bind_port;
  o.owner = owner;
  o.address_field = owner + ".bind_address";
  o.port_field = owner + ".bind_port";
  return o;
}

bool contains(std::uint32_t dg_address, std::size_t dg_length, std::uint64_t start, std::size_t bytes,
              std::size_t& offset) {
  const std::uint64_t a = dg_address;
  if (bytes == 0 || start < a || start + bytes > a + dg_length) return false;
  offset = static_cast<std::size_t>(start - a);
  return true;
}

}  // namespace

const char* to_string(BusStatus s) {
  switch (s) {
    case BusStatus::kOk: return "ok";
    case BusStatus::kNoReply: return "no_reply";
    case BusStatus::kWrongWkc: return "wrong_wkc";
    case BusStatus::kMalformed: return "malformed";
    case BusStatus::kStaleIndex: return "stale_index";
    case BusStatus::kSendFailed: return "send_failed";
    case BusStatus::kNotOpen: return "not_open";
  }
  return "unknown";
}

const char* to_string(SegmentStatus s) {
  switch (s) {
    case SegmentStatus::kOk: return "ok";
    case SegmentStatus::kNoFrame: return "no_frame";
    case SegmentStatus::kMalformed: return "malformed";
    case SegmentStatus::kOversized: return "oversized";
    case SegmentStatus::kWrongType: return "wrong_type";
    case SegmentStatus::kOutOfSequence: return "out_of_sequence";
    case SegmentStatus::kSendFailed: return "send_failed";
    case SegmentStatus::kNotOpen: return "not_open";
  }
  return "unknown";
}

// ---- layout -----------------------------------------------------------------

ProcessImageLayout::ProcessImageLayout(const std::vector<EthercatSlaveConfig>& slaves, std::uint32_t logical_address,
                                       const char* owner)
    : logical_address_(logical_address) {
  const std::string o(owner);
  if (slaves.empty()) throw std::invalid_argument(o + ".slaves: empty; expected at least one slave");
  areas_.resize(slaves.size());
  std::size_t rx = 0, tx = 0;
  unsigned wkc = 0;
  for (std::size_t i = 0; i < slaves.size(); ++i) {
    const std::string name = o + ".slaves[" + std::to_string(i) + "]";
    slaves[i].scaling.validate((name + ".scaling").c_str());
    const PdoMapping& m = slaves[i].mapping;
    if (m.rxBytes() == 0 && m.txBytes() == 0)
      throw std::invalid_argument(name + ".mapping: maps no object (rx and tx both empty)");
    areas_[i].rx_bytes = m.rxBytes();
    areas_[i].tx_bytes = m.txBytes();
    rx += m.rxBytes();
    tx += m.txBytes();
    if (rx + tx > kMaxDatagramDataBytes)
      throw std::invalid_argument(name + ": the process image reaches " + std::to_string(rx + tx) +
                                  " bytes with this slave; one LRW datagram holds at most " +
                                  std::to_string(kMaxDatagramDataBytes) + " bytes (oversized image)");
    wkc += lrwWkc(areas_[i]);
  }
  rx_block_bytes_ = rx;
  image_bytes_ = rx + tx;
  if (static_cast<std::uint64_t>(logical_address) + image_bytes_ > 0x100000000ULL)
    throw std::invalid_argument(o + ".logical_address = " + std::to_string(logical_address) +
                                ": the image would run past the 32-bit logical space");
  std::size_t r = 0, t = rx;
  for (Area& a : areas_) {
    a.rx_offset = r;
    a.tx_offset = t;
    r += a.rx_bytes;
    t += a.tx_bytes;
  }
  expected_wkc_ = static_cast<std::uint16_t>(wkc);
}

// ---- master -----------------------------------------------------------------

EthercatUdpMaster::EthercatUdpMaster(EthercatUdpMasterConfig config)
    : config_(std::move(config)),
      layout_(config_.slaves, config_.logical_address, "EthercatUdpMasterConfig"),
      tx_(config_.slaves.size()),
      tx_image_(layout_.imageBytes() - layout_.rxBlockBytes(), 0) {}

EthercatUdpMaster::~EthercatUdpMaster() { close(); }

void EthercatUdpMaster::open() {
  if (isOpen()) return;
  const std::string owner = "EthercatUdpMasterConfig";
  const udp::Endpoint slave = udp::makeEndpoint(config_.slave_address, config_.slave_port, owner + ".slave_address");
  if (config_.slave_port == 0)
    throw std::invalid_argument(owner + ".slave_port = 0: expected a port in [1, 65535]");
  slave_ = slave;
  socket_.open(socketOptions(owner, config_.bind_address, config_.bind_port));

  // The LRW frame, built once; send() only rewrites idx, the inputs and wkc.
  FrameBuilder b(out_.data(), out_.size());
  b.add(EcatCommand::kLrw, 0, layout_.logicalAddress(), static_cast<std::uint16_t>(layout_.imageBytes()));
  out_bytes_ = b.finish();
  counters_ = {};
  awaiting_ = false;
  idx_ = 0xFF;
  for (TxPdo& t : tx_) t = TxPdo{};
  std::fill(tx_image_.begin(), tx_image_.end(), std::uint8_t{0});
}

void EthercatUdpMaster::close() {
  socket_.close();
  awaiting_ = false;
}

void EthercatUdpMaster::setRx(std::size_t slave, const RxPdo& rx) {
  if (slave >= layout_.slaveCount()) return;
  std::uint8_t* image = out_.data() + kFrameHeaderBytes + kDatagramHeaderBytes;
  config_.slaves[slave].mapping.packRx(rx, image + layout_.area(slave).rx_offset);
}

void EthercatUdpMaster::setCommand(std::size_t slave, const DriveCommand& command) {
  if (slave >= layout_.slaveCount()) return;
  setRx(slave, config_.slaves[slave].scaling.toRx(command));
}

const TxPdo& EthercatUdpMaster::tx(std::size_t slave) const {
  return slave < tx_.size() ? tx_[slave] : zero_tx_;
}

const std::uint8_t* EthercatUdpMaster::txBytes(std::size_t slave) const {
  if (slave >= layout_.slaveCount()) return nullptr;
  return tx_image_.data() + (layout_.area(slave).tx_offset - layout_.rxBlockBytes());
}

DriveFeedback EthercatUdpMaster::feedback(std::size_t slave) const {
  if (slave >= layout_.slaveCount()) return DriveFeedback{};
  const EthercatSlaveConfig& s = config_.slaves[slave];
  return s.scaling.fromTx(tx_[slave], s.mapping);
}

BusStatus EthercatUdpMaster::send() {
  if (!isOpen()) return BusStatus::kNotOpen;
  ++idx_;
  std::uint8_t* h = out_.data() + kFrameHeaderBytes;
  h[1] = idx_;
  std::uint8_t* image = h + kDatagramHeaderBytes;
  std::memset(image + layout_.rxBlockBytes(), 0, layout_.imageBytes() - layout_.rxBlockBytes() + kWkcBytes);
  const ssize_t n = socket_.sendTo(out_.data(), out_bytes_, slave_);
  if (n != static_cast<ssize_t>(out_bytes_)) {
    last_errno_ = n < 0 ? static_cast<int>(-n) : EMSGSIZE;
    ++counters_.send_failed;
    awaiting_ = false;
    return BusStatus::kSendFailed;
  }
  ++counters_.frames_sent;
  awaiting_ = true;
  return BusStatus::kOk;
}

EthercatUdpMaster::Verdict EthercatUdpMaster::classify(std::size_t bytes, const udp::Endpoint& src) {
  if (src != slave_) return Verdict::kForeign;
  if (bytes > kMaxFrameBytes || parser_.parse(in_.data(), bytes) != FrameError::kOk || parser_.count() != 1)
    return Verdict::kMalformed;
  const DatagramView& v = parser_[0];
  // Any well-formed frame with another index answers an older frame (e.g. a
  // late LRW or a BRD from countSlaves()).
  if (!awaiting_ || v.idx != idx_) return Verdict::kStale;
  if (v.cmd != static_cast<std::uint8_t>(EcatCommand::kLrw) || v.address != layout_.logicalAddress() ||
      v.length != layout_.imageBytes())
    return Verdict::kMalformed;
  // Slaves only read the outputs: they must come back as sent.
  const std::uint8_t* sent = out_.data() + kFrameHeaderBytes + kDatagramHeaderBytes;
  if (std::memcmp(v.data, sent, layout_.rxBlockBytes()) != 0) return Verdict::kMalformed;
  last_wkc_ = v.wkc();
  if (last_wkc_ != layout_.expectedWkc()) return Verdict::kWrongWkc;
  return Verdict::kOk;
}

BusStatus EthercatUdpMaster::receive(std::uint32_t timeout_us) {
  if (!isOpen()) return BusStatus::kNotOpen;
  const std::int64_t deadline = monotonicNs() + static_cast<std::int64_t>(timeout_us) * 1000;
  bool seen_malformed = false, seen_stale = false;
  for (;;) {
    udp::Endpoint src{};
    const ssize_t n = socket_.receiveBefore(in_.data(), in_.size(), &src, deadline);
    if (n < 0) break;  // deadline passed (or a socket error: treated as no reply)
    switch (classify(static_cast<std::size_t>(n), src)) {
      case Verdict::kOk: {
        const std::uint8_t* image = parser_[0].data;
        std::memcpy(tx_image_.data(), image + layout_.rxBlockBytes(), tx_image_.size());
        for (std::size_t i = 0; i < layout_.slaveCount(); ++i)
          config_.slaves[i].mapping.unpackTx(image + layout_.area(i).tx_offset, tx_[i]);
        awaiting_ = false;
        ++counters_.replies_ok;
        return BusStatus::kOk;
      }
      case Verdict::kWrongWkc:
        awaiting_ = false;  // the reply to this frame is in; no other will come
        ++counters_.wrong_wkc;
        return BusStatus::kWrongWkc;
      case Verdict::kMalformed:
        ++counters_.malformed;
        seen_malformed = true;
        break;
      case Verdict::kStale:
        ++counters_.stale;
        seen_stale = true;
        break;
      case Verdict::kForeign:
        ++counters_.foreign;
        break;
    }
  }
  if (seen_malformed) return BusStatus::kMalformed;
  if (seen_stale) return BusStatus::kStaleIndex;
  ++counters_.no_reply;
  return BusStatus::kNoReply;
}

BusStatus EthercatUdpMaster::exchange(std::uint32_t timeout_us) {
  const BusStatus s = send();
  if (s != BusStatus::kOk) return s;
  return receive(timeout_us);
}

int EthercatUdpMaster::countSlaves(std::uint32_t timeout_us) {
  if (!isOpen()) return -1;
  awaiting_ = false;  // a pending LRW reply becomes stale
  const std::uint8_t idx = ++idx_;
  std::array<std::uint8_t, 32> frame{};
  FrameBuilder b(frame.data(), frame.size());
  b.add(EcatCommand::kBrd, idx, 0x00000000u, 2);
  const std::size_t bytes = b.finish();
  const ssize_t sent = socket_.sendTo(frame.data(), bytes, slave_);
  if (sent != static_cast<ssize_t>(bytes)) {
    last_errno_ = sent < 0 ? static_cast<int>(-sent) : EMSGSIZE;
    ++counters_.send_failed;
    return -1;
  }
  ++counters_.frames_sent;
  const std::int64_t deadline = monotonicNs() + static_cast<std::int64_t>(timeout_us) * 1000;
  for (;;) {
    udp::Endpoint src{};
    const ssize_t n = socket_.receiveBefore(in_.data(), in_.size(), &src, deadline);
    if (n < 0) {
      ++counters_.no_reply;
      return -1;
    }
    if (src != slave_) {
      ++counters_.foreign;
      continue;
    }
    if (static_cast<std::size_t>(n) > kMaxFrameBytes ||
        parser_.parse(in_.data(), static_cast<std::size_t>(n)) != FrameError::kOk || parser_.count() != 1 ||
        parser_[0].cmd != static_cast<std::uint8_t>(EcatCommand::kBrd)) {
      ++counters_.malformed;
      continue;
    }
    if (parser_[0].idx != idx) {
      ++counters_.stale;
      continue;
    }
    ++counters_.replies_ok;
    return parser_[0].wkc();
  }
}

// ---- slave segment ------------------------------------------------------------

EthercatUdpSlaveSegment::EthercatUdpSlaveSegment(EthercatUdpSlaveConfig config)
    : config_(std::move(config)),
      layout_(config_.slaves, config_.logical_address, "EthercatUdpSlaveConfig"),
      rx_(config_.slaves.size()),
      tx_(config_.slaves.size()),
      tx_raw_(layout_.imageBytes() - layout_.rxBlockBytes(), 0),
      present_(config_.slaves.size(), 1),
      rx_count_(config_.slaves.size(), 0) {}

EthercatUdpSlaveSegment::~EthercatUdpSlaveSegment() { close(); }

void EthercatUdpSlaveSegment::open() {
  if (isOpen()) return;
  socket_.open(socketOptions("EthercatUdpSlaveConfig", config_.bind_address, config_.bind_port));
  counters_ = {};
  has_last_idx_ = false;
}

void EthercatUdpSlaveSegment::close() { socket_.close(); }

const RxPdo& EthercatUdpSlaveSegment::rx(std::size_t slave) const {
  return slave < rx_.size() ? rx_[slave] : zero_rx_;
}

std::uint64_t EthercatUdpSlaveSegment::rxCount(std::size_t slave) const {
  return slave < rx_count_.size() ? rx_count_[slave] : 0;
}

void EthercatUdpSlaveSegment::setTx(std::size_t slave, const TxPdo& tx) {
  if (slave < tx_.size()) tx_[slave] = tx;
}

void EthercatUdpSlaveSegment::setTxBytes(std::size_t slave, const std::uint8_t* data, std::size_t bytes) {
  if (slave >= tx_.size() || data == nullptr) return;
  const ProcessImageLayout::Area& a = layout_.area(slave);
  std::memcpy(tx_raw_.data() + (a.tx_offset - layout_.rxBlockBytes()), data, std::min(bytes, a.tx_bytes));
}

void EthercatUdpSlaveSegment::setPresent(std::size_t slave, bool present) {
  if (slave < present_.size()) present_[slave] = present ? 1 : 0;
}

bool EthercatUdpSlaveSegment::present(std::size_t slave) const {
  return slave < present_.size() && present_[slave] != 0;
}

SegmentStatus EthercatUdpSlaveSegment::process(std::uint8_t* frame, std::size_t bytes) {
  switch (parser_.parse(frame, bytes)) {
    case FrameError::kOk: break;
    case FrameError::kOversized: ++counters_.oversized; return SegmentStatus::kOversized;
    case FrameError::kWrongType: ++counters_.wrong_type; return SegmentStatus::kWrongType;
    default: ++counters_.malformed; return SegmentStatus::kMalformed;
  }
  const std::uint8_t idx = parser_[0].idx;
  if (has_last_idx_) {
    const int diff = static_cast<std::int8_t>(static_cast<std::uint8_t>(idx - last_idx_));
    if (diff <= 0 && diff >= -kSequenceWindow) {
      ++counters_.out_of_sequence;
      return SegmentStatus::kOutOfSequence;
    }
  }
  last_idx_ = idx;
  has_last_idx_ = true;

  const std::uint64_t base = layout_.logicalAddress();
  for (std::size_t d = 0; d < parser_.count(); ++d) {
    const DatagramView& v = parser_[d];
    const auto cmd = static_cast<EcatCommand>(v.cmd);
    const bool reads = cmd == EcatCommand::kLrw || cmd == EcatCommand::kLwr;   // slave reads outputs
    const bool writes = cmd == EcatCommand::kLrw || cmd == EcatCommand::kLrd;  // slave writes inputs
    unsigned wkc = v.wkc();
    if (reads || writes) {
      for (std::size_t i = 0; i < layout_.slaveCount(); ++i) {
        if (!present_[i]) continue;
        const ProcessImageLayout::Area& a = layout_.area(i);
        const PdoMapping& m = config_.slaves[i].mapping;
        std::size_t off = 0;
        if (reads && contains(v.address, v.length, base + a.rx_offset, a.rx_bytes, off)) {
          m.unpackRx(v.data + off, rx_[i]);
          ++rx_count_[i];
          wkc += 1;
        }
        if (writes && contains(v.address, v.length, base + a.tx_offset, a.tx_bytes, off)) {
          std::memcpy(v.data + off, tx_raw_.data() + (a.tx_offset - layout_.rxBlockBytes()), a.tx_bytes);
          m.packTx(tx_[i], v.data + off);
          wkc += cmd == EcatCommand::kLrw ? 2 : 1;
        }
      }
    } else if (cmd == EcatCommand::kBrd) {
      for (std::size_t i = 0; i < layout_.slaveCount(); ++i) wkc += present_[i] ? 1 : 0;
    } else if (cmd != EcatCommand::kNop) {
      ++counters_.unsupported_datagrams;
    }
    v.setWkc(static_cast<std::uint16_t>(wkc));
  }
  ++counters_.frames_ok;
  return SegmentStatus::kOk;
}

SegmentStatus EthercatUdpSlaveSegment::poll(std::uint32_t timeout_us) {
  const SegmentStatus s = receive(timeout_us);
  return s == SegmentStatus::kOk ? reply() : s;
}

SegmentStatus EthercatUdpSlaveSegment::receive(std::uint32_t timeout_us) {
  if (!isOpen()) return SegmentStatus::kNotOpen;
  reply_pending_ = false;
  const std::int64_t deadline = monotonicNs() + static_cast<std::int64_t>(timeout_us) * 1000;
  udp::Endpoint src{};
  const ssize_t n = socket_.receiveBefore(buf_.data(), buf_.size(), &src, deadline);
  if (n < 0) return SegmentStatus::kNoFrame;
  std::size_t bytes = static_cast<std::size_t>(n);
  if (bytes > buf_.size()) {
    ++counters_.oversized;
    return SegmentStatus::kOversized;
  }
  if (hook_ && !hook_->onReceive(buf_.data(), bytes, buf_.size())) return SegmentStatus::kNoFrame;
  sender_ = src;
  has_sender_ = true;
  const SegmentStatus s = process(buf_.data(), bytes);
  if (s != SegmentStatus::kOk) return s;
  reply_bytes_ = bytes;
  reply_pending_ = true;
  return SegmentStatus::kOk;
}

SegmentStatus EthercatUdpSlaveSegment::receiveFrame(const std::uint8_t* data, std::size_t bytes) {
  if (!isOpen()) return SegmentStatus::kNotOpen;
  reply_pending_ = false;
  if (data == nullptr) return SegmentStatus::kNoFrame;
  if (bytes > buf_.size()) {
    ++counters_.oversized;
    return SegmentStatus::kOversized;
  }
  std::memcpy(buf_.data(), data, bytes);
  const SegmentStatus s = process(buf_.data(), bytes);
  if (s != SegmentStatus::kOk) return s;
  reply_bytes_ = bytes;
  reply_pending_ = has_sender_;
  return has_sender_ ? SegmentStatus::kOk : SegmentStatus::kNoFrame;
}

void EthercatUdpSlaveSegment::packInputs() {
  const std::uint64_t base = layout_.logicalAddress();
  for (std::size_t d = 0; d < parser_.count(); ++d) {
    const DatagramView& v = parser_[d];
    const auto cmd = static_cast<EcatCommand>(v.cmd);
    if (cmd != EcatCommand::kLrw && cmd != EcatCommand::kLrd) continue;
    for (std::size_t i = 0; i < layout_.slaveCount(); ++i) {
      if (!present_[i]) continue;
      const ProcessImageLayout::Area& a = layout_.area(i);
      std::size_t off = 0;
      if (!contains(v.address, v.length, base + a.tx_offset, a.tx_bytes, off)) continue;
      std::memcpy(v.data + off, tx_raw_.data() + (a.tx_offset - layout_.rxBlockBytes()), a.tx_bytes);
      config_.slaves[i].mapping.packTx(tx_[i], v.data + off);
    }
  }
}

SegmentStatus EthercatUdpSlaveSegment::reply() {
  if (!isOpen()) return SegmentStatus::kNotOpen;
  if (!reply_pending_) return SegmentStatus::kNoFrame;
  reply_pending_ = false;
  packInputs();  // the working counters were set by process()
  if (hook_ && !hook_->onReply(buf_.data(), reply_bytes_)) return SegmentStatus::kOk;
  return sendRaw(buf_.data(), reply_bytes_) ? SegmentStatus::kOk : SegmentStatus::kSendFailed;
}

bool EthercatUdpSlaveSegment::sendRaw(const std::uint8_t* data, std::size_t bytes) {
  if (!isOpen() || !has_sender_) return false;
  const ssize_t sent = socket_.sendTo(data, bytes, sender_);
  if (sent != static_cast<ssize_t>(bytes)) {
    last_errno_ = sent < 0 ? static_cast<int>(-sent) : EMSGSIZE;
    ++counters_.send_failed;
    return false;
  }
  return true;
}

}  // namespace poise::ethercat
