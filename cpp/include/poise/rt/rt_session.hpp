// RtSession — everything poise_rt runs, assembled from one RtConfig: the
// control model (URDF), the bus (CAN MIT over CAN-over-UDP or SocketCAN, or
// EtherCAT-style over UDP), the log ring and its writer thread, the RtLoop,
// the real-time settings of the calling thread and its clock.
//
//   RtSession s(config);      // configure time: may throw (names the field)
//   s.run();                  // the RT loop on the calling thread, until Disabled
//                             // (walking: the MPC thread beside it, mpc_thread.hpp)
//   s.summaryJson();          // what happened: states, faults, counters, timing
#pragma once

#include <memory>
#include <sstream>
#include <string>

#include "poise/drivers/bus/actuator_bus.hpp"
#include "poise/drivers/can/can_transport.hpp"
#include "poise/rt/log_ring.hpp"
#include "poise/rt/mpc_thread.hpp"
#include "poise/rt/realtime_thread.hpp"
#include "poise/config/rt_config.hpp"
#include "poise/rt/rt_loop.hpp"

namespace poise {
namespace rt {

/// The bus of a BusSection (and, for CAN, the transport it runs on, opened
/// here). Throws std::invalid_argument / std::runtime_error naming the config
/// field (e.g. SocketCAN on a kernel without AF_CAN). Not RT-safe.
struct BusHandle {
  std::unique_ptr<can::CanTransport> transport;  ///< CAN only
  std::unique_ptr<bus::ActuatorBus> bus;
};
BusHandle makeBus(const BusSection& section);

class RtSession {
 public:
  explicit RtSession(const RtConfig& config);
  ~RtSession();

  /// Applies the real-time settings to the calling thread, opens the bus and
  /// runs ticks until the loop is Disabled; then closes the bus and the log.
  /// Not re-entrant. Only the ticks are RT-safe.
  void run();
  /// Async-signal-safe: asks the loop for its shutdown sequence.
  void requestStop() noexcept { loop_->requestStop(); }

  const RtLoop& loop() const { return *loop_; }
  /// The walking planner (nullptr unless walking.enabled).
  const MpcThread* mpcThread() const { return mpc_.get(); }
  const RealtimeReport& realtimeReport() const { return rt_report_; }
  /// The run as one JSON object (see poise_rt --help). Not RT-safe.
  std::string summaryJson() const;

 private:
  void walkingJson(std::ostringstream& o) const;

  RtConfig config_;
  std::unique_ptr<RobotModel> model_;
  BusHandle bus_;
  std::unique_ptr<LogRing> ring_;
  std::unique_ptr<LogWriter> writer_;
  std::unique_ptr<RtLoop> loop_;
  std::unique_ptr<MpcThread> mpc_;
  RealtimeReport rt_report_;
  double wall_s_{0.0};
  std::uint64_t overruns_{0};
  // the RT thread over the loop: what could make a tick cost more than the same work in-process
  CpuTracker cpus_;
  ThreadUsage usage_;           // differences over the loop
  std::int64_t steal_ns_{-1};   // the hypervisor's share of every CPU during the loop (−1: unknown)
};

}  // namespace rt
}  // namespace poise
