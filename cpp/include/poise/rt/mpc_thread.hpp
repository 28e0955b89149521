// MpcThread — poise_rt's walking planner: the MpcScheduler (the one the
// simulation runs) on its own non-real-time thread, beside the 1 kHz tick.
//
// Every walking.scheduler.period of the TICK's clock (100 Hz by default; in a
// bus-paced lockstep run the robot's simulated time) it — sleeping in between
// until the next cycle is due when the tick runs on the wall clock, polling
// the tick's snapshots every 200 µs when it is paced by the bus —
//   1. reads the walking commands: the UDP channel's newest accepted datagram
//      (walk_command_channel.hpp) and the entries of commands.schedule that
//      are due (poise_rt's clock since start); the newest of either wins;
//   2. stops a walk whose UDP command is older than commands.timeout;
//   3. turns the command into the gait's lifecycle: walk and standing in
//      Balancing (start_allowed) → the scheduler's start(); stand while
//      walking → its stop() (the ramp to rest, then the gait's stop);
//   4. runs one scheduler cycle on the tick's newest TickSnapshot and posts
//      the plan through the PlanMailbox; the gait's start / stop go back to
//      the tick through RtLoop::gaitCommands() (LatestValue).
// The tick never waits for this thread: it keeps the last valid plan, and a
// plan older than walking.max_plan_age stops the walk (RtLoop).
//
// A shutdown while walking (TickSnapshot::shutdown) overrides the command:
// the stop sequence as for a stand command, and no start after it.
//
// A walk that ended without being asked to (a stale command, the tick's
// stop for a stale plan) is not restarted by the same command: walking again
// needs a command to stand first, then to walk (a new start).
//
// Threading: start() launches the thread (call it before the RT settings of
// the calling thread, so that it keeps the default scheduler), stop() joins
// it; the accessors are valid after stop(). The thread allocates nothing per
// cycle except the event list (reserved; non-RT thread).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "poise/control/walking/mpc_scheduler.hpp"
#include "poise/planning/lipm_mpc.hpp"
#include "poise/rt/latency_histogram.hpp"
#include "poise/config/rt_config.hpp"
#include "poise/rt/rt_loop.hpp"
#include "poise/rt/walk_command_channel.hpp"

namespace poise {
namespace rt {

/// One change of the walking lifecycle, as the MPC thread saw or caused it.
struct WalkEvent {
  enum class Kind : std::uint8_t {
    kStart,            ///< start asked of the gait
    kStopCommanded,    ///< stand commanded while walking: the ramp to rest, then the gait's stop
    kStopStale,        ///< the UDP command went stale while walking
    kEndedUnasked,     ///< the walk ended without this thread's stop (the tick's, for a stale plan)
    kFault,            ///< the loop left Balancing / Walking (damping) while the gait was walking
    kStopShutdown,     ///< the loop shuts down while walking: the stop sequence, then damping
  };
  Kind kind{Kind::kStart};
  double t{0.0};             ///< the tick clock [s]
  WalkCommand command;       ///< the command then
};
const char* to_string(WalkEvent::Kind k) noexcept;

struct MpcThreadCounters {
  std::uint64_t wakeups{0};           ///< the thread's wake-ups (each looks for a new snapshot)
  std::uint64_t cycles{0};
  std::uint64_t plans_posted{0};
  std::uint64_t script_commands{0};   ///< schedule entries applied
  std::uint64_t stale_stops{0};
};

class MpcThread {
 public:
  /// Builds the MPC, the scheduler and (commands.port ≠ 0) the command
  /// channel for `loop` (walking enabled). Throws std::invalid_argument /
  /// std::runtime_error naming the field. Not RT-safe.
  MpcThread(const RtConfig& config, RtLoop& loop);
  ~MpcThread();
  MpcThread(const MpcThread&) = delete;
  MpcThread& operator=(const MpcThread&) = delete;

  void start();
  void stop();

  /// The command channel's port (0: no channel).
  std::uint16_t commandPort() const noexcept { return channel_ ? channel_->port() : 0; }

  // after stop()
  const MpcScheduler& scheduler() const { return *scheduler_; }
  const MpcThreadCounters& counters() const { return counters_; }
  const WalkCommandChannelCounters* channelCounters() const { return channel_ ? &channel_->counters() : nullptr; }
  bool fifo() const { return fifo_; }                ///< walking.priority was granted
  bool affinityOk() const { return affinity_ok_; }   ///< walking.cpu was granted
  /// The tick clock of the last accepted datagram [s] (−inf: none, or no channel).
  double lastCommandAccepted() const;
  const std::vector<WalkEvent>& events() const { return events_; }
  const LatencyHistogram& solveTime() const { return solve_; }     ///< per solve [ns]
  /// From the tick's snapshot to the plan's post (wall clock) [ns]: what the tick waits for a fresh plan.
  const LatencyHistogram& planLatency() const { return latency_; }

 private:
  void run() noexcept;
  void cycle(const TickSnapshot& s) noexcept;
  void command(bool walk, const WalkCommand& c, bool from_udp, double now) noexcept;
  void event(WalkEvent::Kind k, double t) noexcept;
  void post(const GaitCommand& g) noexcept;

  static constexpr std::int64_t kPollNs = 200'000;  // the wait between snapshots when no cycle is due [ns]

  RtConfig config_;
  RtLoop& loop_;
  std::unique_ptr<LipmMpc> mpc_;
  std::unique_ptr<MpcScheduler> scheduler_;
  std::unique_ptr<WalkCommandChannel> channel_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  MpcThreadCounters counters_;
  std::vector<WalkEvent> events_;
  LatencyHistogram solve_, latency_;
  // the command and the lifecycle (thread-owned)
  bool want_walk_{false};
  bool from_udp_{false};        // the command in force came from the channel (it ages)
  bool armed_{true};            // false after an unasked end: a stand command re-arms
  bool walking_{false};         // this thread started a walk that has not ended
  bool saw_walking_{false};     // ... and the tick's gait has left standing since
  bool stop_asked_{false};      // this thread asked the gait for its stop
  bool active_{false};          // the loop is in Balancing / Walking
  bool shutdown_{false};        // the loop is shutting down (latched): walk commands are no longer obeyed
  std::size_t script_next_{0};
  double next_cycle_{0.0};
  double start_posted_{-1.0};   // tick clock of the last start posted [s]
  bool fifo_{false}, affinity_ok_{false};
};

}  // namespace rt
}  // namespace poise
