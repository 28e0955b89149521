// EthercatFaultHook — link faults (link_faults.hpp) on the EtherCAT-style
// slave segment of the virtual robot, per FRAME (one LRW per tick), through
// the segment's frame hook (ethercat::SegmentFrameHook):
//
//   toward the robot ("to_robot", frames from the master):
//     loss       the frame is discarded unprocessed (the master times out)
//     corrupt    one byte short or the EtherCAT header type changed, in turn:
//                the segment rejects it (malformed / wrong_type, counted)
//     duplicate  processed, then delivered again (its index repeats: the
//                segment rejects the copy as out of sequence, counted)
//     delay      delivered delay_ticks ticks later (by then out of sequence)
//   toward the controller ("to_controller", replies):
//     loss       not sent
//     corrupt    as above, so the master counts it malformed
//     duplicate  sent twice (the master counts the copy stale)
//     delay      sent delay_ticks ticks later (the master counts it stale)
//
// The virtual robot delivers held frames (delayed, duplicated) with
// takeDelivery() + EthercatRobotEmulator::receiveFrame, and calls tick() once
// per physics step. Inactive (the initial state) it passes every frame
// without drawing: the virtual robot turns it on at its first physics step,
// so that bring-up (drive enabling) is the same in every run.
// Everything except the constructor is RT-safe.
#pragma once

#include <array>
#include <cstdint>

#include "poise/drivers/ethercat/ethercat_frame.hpp"
#include "poise/drivers/ethercat/ethercat_udp.hpp"
#include "poise/emulation/link_faults.hpp"

namespace poise {
namespace faults {

class EthercatFaultHook final : public ethercat::SegmentFrameHook {
 public:
  /// `segment` must outlive the hook (install it with segment.setHook(this)).
  /// Each direction draws from its own generator (seed, seed + 1). Not RT-safe.
  EthercatFaultHook(ethercat::EthercatUdpSlaveSegment& segment, const LinkFaultRates& to_robot,
                    const LinkFaultRates& to_controller, std::uint64_t seed);

  bool onReceive(std::uint8_t* data, std::size_t& bytes, std::size_t capacity) noexcept override;
  bool onReply(std::uint8_t* data, std::size_t bytes) noexcept override;

  /// Faults on / off (initially off). RT-safe.
  void setActive(bool on) noexcept { active_ = on; }

  /// A held received frame now due (into `out`, ≥ kMaxFrameBytes): false if none. RT-safe.
  bool takeDelivery(std::uint8_t* out, std::size_t& bytes) noexcept;
  /// One physics step passed: sends the delayed replies now due. RT-safe.
  void tick() noexcept;

  const LinkFaultCounters& toRobot() const noexcept { return to_robot_.counters(); }
  const LinkFaultCounters& toController() const noexcept { return to_controller_.counters(); }

 private:
  static void corrupt(std::uint8_t* data, std::size_t& bytes, std::uint64_t nth) noexcept;

  ethercat::EthercatUdpSlaveSegment& segment_;
  LinkFaultInjector to_robot_, to_controller_;
  DelayLine rx_held_, tx_delay_;
  std::uint64_t tick_{0};
  bool active_{false};
  std::array<std::uint8_t, ethercat::kMaxFrameBytes> scratch_{};
};

}  // namespace faults
}  // namespace poise
