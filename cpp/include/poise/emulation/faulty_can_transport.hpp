// FaultyCanTransport — a can::CanTransport decorator over the virtual robot's
// CAN-over-UDP end that injects link faults (link_faults.hpp):
//
//   toward the robot (receive(), per CAN FRAME, "to_robot"):
//     loss       the frame is not delivered
//     corrupt    its DLC is cut by one: an MIT command no longer decodes and
//                the motor emulator rejects and counts it (the malformed-frame
//                check of OUR protocol layer)
//     duplicate  delivered twice
//     delay      delivered delay_ticks ticks (physics steps, tick()) later
//   toward the controller (sendBatch(), per CAN FRAME too, "to_controller":
//   on a CAN bus frames are lost one by one; the batch is only the UDP framing,
//   and what passes still leaves in one datagram):
//     loss       the frame is not sent (the controller sees a missing reply)
//     corrupt    sent instead alone, as a malformed CAN-over-UDP datagram (wrong
//                version, a truncated frame, a trailing byte, in turn) from a
//                side socket, so the controller's CanUdpTransport rejects it and
//                counts it by reason (CanUdpCounters)
//     duplicate  sent twice in the datagram (a retransmitting node; the bus
//                counts the second motor reply as duplicate, a sensor frame as stale)
//     delay      sent alone delay_ticks ticks later (a late reply)
//
// A bit flip inside the payload of a well-formed CAN frame is caught by the
// CAN CRC below this layer (the controller never sees such a frame), so it is
// not emulated: corruption here is what OUR validation must catch.
//
// Inactive (setActive(false), the initial state) it passes everything through
// without drawing: the virtual robot turns faults on at its first physics
// step, so that bring-up (motor mode) is the same in every run.
//
// Everything except the constructor and open() is RT-safe.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "poise/drivers/can/can_udp_transport.hpp"
#include "poise/emulation/link_faults.hpp"
#include "poise/drivers/udp/udp_socket.hpp"

namespace poise {
namespace faults {

class FaultyCanTransport final : public can::CanTransport {
 public:
  /// `inner` must outlive this object and is opened by the caller. Rates are
  /// validated ("FaultOptions.to_robot.loss ..."); each direction draws from
  /// its own generator (seed, seed + 1). Not RT-safe.
  FaultyCanTransport(can::CanUdpTransport& inner, const LinkFaultRates& to_robot, const LinkFaultRates& to_controller,
                     std::uint64_t seed);

  /// Opens the side socket for corrupted datagrams (bound to bind_address,
  /// an ephemeral port), aimed at the controller's end. Only needed when
  /// to_controller.corrupt > 0. Throws as udp::UdpSocket::open. Not RT-safe.
  void openCorruptionSocket(const std::string& bind_address, const std::string& controller_address,
                            std::uint16_t controller_port);

  can::CanStatus send(const can::CanFrame& frame) noexcept override { return sendBatch(&frame, 1); }
  can::CanStatus sendBatch(const can::CanFrame* frames, std::size_t n) noexcept override;
  can::CanStatus receive(can::CanFrame& frame) noexcept override;
  bool waitReadable(std::uint32_t timeout_us) noexcept override;
  void close() noexcept override;
  bool isOpen() const noexcept override { return inner_.isOpen(); }

  /// Faults on / off (initially off). RT-safe.
  void setActive(bool on) noexcept { active_ = on; }
  bool active() const noexcept { return active_; }

  /// One physics step passed: sends the delayed batches now due; delayed
  /// received frames become deliverable. RT-safe.
  void tick() noexcept;
  std::uint64_t ticks() const noexcept { return tick_; }

  const LinkFaultCounters& toRobot() const noexcept { return to_robot_.counters(); }
  const LinkFaultCounters& toController() const noexcept { return to_controller_.counters(); }
  /// Corrupted datagrams the side socket failed to send (counted as corrupted anyway).
  std::uint64_t corruptSendFailed() const noexcept { return corrupt_send_failed_; }

 private:
  static constexpr std::size_t kMaxBatch = can::CanUdpTransport::kMaxFramesPerDatagram;
  void sendCorrupted(const can::CanFrame* frames, std::size_t n) noexcept;

  can::CanUdpTransport& inner_;
  LinkFaultInjector to_robot_, to_controller_;
  DelayLine rx_delay_;  // single frames
  DelayLine tx_delay_;  // whole batches
  can::CanFrame pending_{};  // delivered before anything else: a duplicate, or a due delayed frame waitReadable() took
  bool has_pending_{false};
  std::uint64_t tick_{0};
  bool active_{false};
  udp::UdpSocket corrupt_socket_;
  udp::Endpoint controller_{};
  std::uint8_t corrupt_seq_{0};
  std::uint64_t corrupt_send_failed_{0};
  std::array<can::CanFrame, kMaxBatch> batch_{};
  std::array<std::uint8_t, can::CanUdpTransport::kMaxDatagramBytes + 1> datagram_{};
};

}  // namespace faults
}  // namespace poise
