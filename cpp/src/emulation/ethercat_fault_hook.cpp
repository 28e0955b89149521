#include "poise/emulation/ethercat_fault_hook.hpp"

namespace poise {
namespace faults {
namespace {
constexpr std::size_t kSlots = 2 * LinkFaultRates::kMaxDelayTicks;  // ≤ one frame per tick in flight, with margin
}  // namespace

EthercatFaultHook::EthercatFaultHook(ethercat::EthercatUdpSlaveSegment& segment, const LinkFaultRates& to_robot,
                                     const LinkFaultRates& to_controller, std::uint64_t seed)
    : segment_(segment),
      to_robot_(to_robot, seed, "FaultOptions.to_robot"),
      to_controller_(to_controller, seed + 1, "FaultOptions.to_controller"),
      rx_held_(kSlots, ethercat::kMaxFrameBytes),
      tx_delay_(kSlots, ethercat::kMaxFrameBytes) {}

void EthercatFaultHook::corrupt(std::uint8_t* data, std::size_t& bytes, std::uint64_t nth) noexcept {
  if (nth % 2 == 0 || bytes < ethercat::kFrameHeaderBytes) {
    if (bytes > 0) --bytes;  // header length ≠ bytes that follow: malformed
  } else {
    data[1] = static_cast<std::uint8_t>((data[1] & 0x0Fu) | 0x20u);  // header type 2 (bits 12–15): wrong type
  }
}

bool EthercatFaultHook::onReceive(std::uint8_t* data, std::size_t& bytes, std::size_t /*capacity*/) noexcept {
  if (!active_) return true;
  switch (to_robot_.next()) {
    case LinkAction::kPass: return true;
    case LinkAction::kDrop: return false;
    case LinkAction::kCorrupt: corrupt(data, bytes, to_robot_.counters().corrupted); return true;
    case LinkAction::kDuplicate:
      if (!rx_held_.push(data, bytes, tick_)) to_robot_.countDelayOverflow();  // the copy, right after
      return true;
    case LinkAction::kDelay:
      if (!rx_held_.push(data, bytes, tick_ + to_robot_.rates().delay_ticks)) to_robot_.countDelayOverflow();
      return false;
  }
  return true;
}

bool EthercatFaultHook::onReply(std::uint8_t* data, std::size_t bytes) noexcept {
  if (!active_) return true;
  switch (to_controller_.next()) {
    case LinkAction::kPass: return true;
    case LinkAction::kDrop: return false;
    case LinkAction::kCorrupt: {
      corrupt(data, bytes, to_controller_.counters().corrupted);
      segment_.sendRaw(data, bytes);
      return false;  // sent here: its length may have changed
    }
    case LinkAction::kDuplicate: segment_.sendRaw(data, bytes); return true;
    case LinkAction::kDelay:
      if (!tx_delay_.push(data, bytes, tick_ + to_controller_.rates().delay_ticks)) to_controller_.countDelayOverflow();
      return false;
  }
  return true;
}

bool EthercatFaultHook::takeDelivery(std::uint8_t* out, std::size_t& bytes) noexcept {
  return rx_held_.popDue(tick_, out, bytes);
}

void EthercatFaultHook::tick() noexcept {
  ++tick_;
  std::size_t bytes = 0;
  while (tx_delay_.popDue(tick_, scratch_.data(), bytes)) segment_.sendRaw(scratch_.data(), bytes);
}

}  // namespace faults
}  // namespace poise
