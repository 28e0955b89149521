#include "poise/emulation/faulty_can_transport.hpp"

namespace poise {
namespace faults {

using can::CanFrame;
using can::CanStatus;
using can::CanUdpTransport;

namespace {
constexpr std::size_t kDelaySlots = 4 * LinkFaultRates::kMaxDelayTicks;  // a few units per tick in flight (rx)
constexpr std::size_t kTxDelaySlots = 32 * LinkFaultRates::kMaxDelayTicks;  // tx: single frames, up to ~30 per tick
}  // namespace

FaultyCanTransport::FaultyCanTransport(CanUdpTransport& inner, const LinkFaultRates& to_robot,
                                       const LinkFaultRates& to_controller, std::uint64_t seed)
    : inner_(inner),
      to_robot_(to_robot, seed, "FaultOptions.to_robot"),
      to_controller_(to_controller, seed + 1, "FaultOptions.to_controller"),
      rx_delay_(kDelaySlots * 8, sizeof(CanFrame)),
      tx_delay_(kTxDelaySlots, sizeof(CanFrame)) {}

void FaultyCanTransport::openCorruptionSocket(const std::string& bind_address, const std::string& controller_address,
                                              std::uint16_t controller_port) {
  udp::UdpSocketOptions o;
  o.bind_address = bind_address;
  o.owner = "FaultyCanTransport";
  o.address_field = "VirtualRobotOptions.bind_address";
  corrupt_socket_.open(o);
  controller_ = udp::makeEndpoint(controller_address, controller_port, "BusSection.can_udp.local_address");
}

CanStatus FaultyCanTransport::sendBatch(const CanFrame* frames, std::size_t n) noexcept {
  if (frames == nullptr || n == 0 || n > kMaxBatch) return CanStatus::kInvalidFrame;
  if (!active_) {
    const CanStatus s = inner_.sendBatch(frames, n);
    if (s == CanStatus::kOk) counters_.sent += n;
    else ++counters_.tx_dropped;
    return s;
  }
  // Each CAN frame meets its own fate, as on a CAN bus: the batch is only the
  // UDP framing. Passed and duplicated frames go out together in one datagram.
  std::size_t out = 0;
  for (std::size_t i = 0; i < n; ++i) {
    switch (to_controller_.next()) {
      case LinkAction::kPass:
        batch_[out++] = frames[i];
        break;
      case LinkAction::kDrop:
        break;
      case LinkAction::kCorrupt:
        sendCorrupted(&frames[i], 1);
        break;
      case LinkAction::kDuplicate:
        batch_[out++] = frames[i];
        if (out < kMaxBatch) batch_[out++] = frames[i];
        break;
      case LinkAction::kDelay:
        if (!tx_delay_.push(&frames[i], sizeof(CanFrame), tick_ + to_controller_.rates().delay_ticks))
          to_controller_.countDelayOverflow();
        break;
    }
  }
  counters_.sent += n;  // every frame left this node; the wire decided the rest
  if (out == 0) return CanStatus::kOk;
  const CanStatus s = inner_.sendBatch(batch_.data(), out);
  if (s != CanStatus::kOk) ++counters_.tx_dropped;
  return s;
}

void FaultyCanTransport::sendCorrupted(const CanFrame* frames, std::size_t n) noexcept {
  // The batch in the CAN-over-UDP wire format (can_udp_transport.hpp), then
  // one defect the receiver's validation must catch, in turn.
  std::uint8_t* p = datagram_.data();
  p[0] = CanUdpTransport::kVersion;
  p[1] = CanUdpTransport::kOpData;
  p[2] = corrupt_seq_++;
  p[3] = static_cast<std::uint8_t>(n >> 8);
  p[4] = static_cast<std::uint8_t>(n);
  std::size_t pos = CanUdpTransport::kHeaderBytes;
  for (std::size_t i = 0; i < n; ++i) {
    const CanFrame& f = frames[i];
    const std::uint32_t id = f.id | (f.extended ? CanUdpTransport::kEffFlag : 0u) | (f.rtr ? CanUdpTransport::kRtrFlag : 0u);
    p[pos++] = static_cast<std::uint8_t>(id >> 24);
    p[pos++] = static_cast<std::uint8_t>(id >> 16);
    p[pos++] = static_cast<std::uint8_t>(id >> 8);
    p[pos++] = static_cast<std::uint8_t>(id);
    p[pos++] = f.dlc;
    if (!f.rtr)
      for (std::uint8_t k = 0; k < f.dlc; ++k) p[pos++] = f.data[k];
  }
  switch (to_controller_.counters().corrupted % 3) {
    case 0: p[0] = CanUdpTransport::kVersion + 1; break;  // wrong_version
    case 1: --pos; break;                                 // truncated: the last frame is one byte short
    default: p[pos++] = 0xA5; break;                      // trailing_bytes
  }
  if (!corrupt_socket_.isOpen() || corrupt_socket_.sendTo(p, pos, controller_) != static_cast<ssize_t>(pos))
    ++corrupt_send_failed_;
}

CanStatus FaultyCanTransport::receive(CanFrame& frame) noexcept {
  if (has_pending_) {
    frame = pending_;
    has_pending_ = false;
    ++counters_.received;
    return CanStatus::kOk;
  }
  std::size_t bytes = 0;
  if (rx_delay_.popDue(tick_, &frame, bytes)) {
    ++counters_.received;
    return CanStatus::kOk;
  }
  for (;;) {
    const CanStatus s = inner_.receive(frame);
    if (s != CanStatus::kOk) return s;
    switch (active_ ? to_robot_.next() : LinkAction::kPass) {
      case LinkAction::kPass: break;
      case LinkAction::kDrop: continue;
      case LinkAction::kCorrupt:
        frame.dlc = frame.dlc > 0 ? static_cast<std::uint8_t>(frame.dlc - 1) : 1;
        break;
      case LinkAction::kDuplicate:
        pending_ = frame;
        has_pending_ = true;
        break;
      case LinkAction::kDelay:
        if (!rx_delay_.push(&frame, sizeof frame, tick_ + to_robot_.rates().delay_ticks))
          to_robot_.countDelayOverflow();
        continue;
    }
    ++counters_.received;
    return CanStatus::kOk;
  }
}

bool FaultyCanTransport::waitReadable(std::uint32_t timeout_us) noexcept {
  if (has_pending_) return true;
  CanFrame probe;
  std::size_t bytes = 0;
  // A due delayed frame is readable; peeking would need a second API, so
  // pop and re-deliver it as the pending duplicate slot (same order).
  if (rx_delay_.popDue(tick_, &probe, bytes)) {
    pending_ = probe;
    has_pending_ = true;
    return true;
  }
  return inner_.waitReadable(timeout_us);
}

void FaultyCanTransport::tick() noexcept {
  ++tick_;
  std::size_t bytes = 0;
  CanFrame late;
  while (tx_delay_.popDue(tick_, &late, bytes)) {
    if (inner_.sendBatch(&late, 1) != CanStatus::kOk) ++counters_.tx_dropped;
  }
}

void FaultyCanTransport::close() noexcept {
  corrupt_socket_.close();
  inner_.close();
}

}  // namespace faults
}  // namespace poise
