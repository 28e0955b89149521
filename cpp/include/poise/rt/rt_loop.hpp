// RtLoop — one tick of poise_rt: bus read → safety checks → lifecycle →
// controller or stand-up ramp → bus write → log record. Its compute time runs
// from the read's return to the command being ready (the bus I/O timed apart). RT-safe: tick()
// allocates nothing, locks nothing, throws nothing; the only I/O is the bus.
//
// Lifecycle (one state per tick, transitions at tick boundaries):
//
//   Enabling ──(every device heard at least once, and enabled)──▶ Calibrating
//   Calibrating ──(encoders finite and in range for `calibrate` s)──▶ StandingUp
//   StandingUp ──(`stand_up` s: measured pose → stand_pose, smooth)──▶ StandHold
//   StandHold ──(`stand_hold` s, then BalanceController::activate)──▶ Balancing
//   Balancing ──(walking: the MPC thread's start, after walking.min_balancing s)──▶ Walking
//   Walking ──(the gait back to standing: a commanded stop, a stale command, or a
//              plan older than walking.max_plan_age)──▶ Balancing
//   any ──(fault: watchdog, motor/sensor fault, bad encoder, tilt,
//          controller fallback run, enable timeout)──▶ Damping (latched)
//   any ──(stop requested: signal or loop.duration)──▶ Damping ──(`damping_time`)──▶ Disabled
//     (while Walking: the walk first stops into Balancing, the MPC thread's stop
//      sequence, for at most loop.walk_stop_timeout; then Damping)
//
// Commands: Enabling and Damping send joint damping (τ = 0, kd = the
// controller's damping_kd, actuator space); Calibrating holds the pose
// measured on entry, StandingUp/StandHold a joint PD (stand_kp, stand_kd);
// Balancing and Walking the BalanceController's command (with walking
// enabled its references come from the WalkingReference, whose plans the MPC
// thread posts through the PlanMailbox; the tick never waits for one: it
// follows the last valid plan, and past walking.max_plan_age asks the gait
// for its stop). The bus enforces the final
// limits (never NaN, |τ| ≤ its channel's torque_limit); the loop counts what
// the bus had to fix.
//
// Time base: tick index × loop.period (deterministic in bus-paced lockstep
// runs; in real-time runs the clock's skipped deadlines advance the index).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "poise/common/robot_io.hpp"
#include "poise/control/balance/balance_controller.hpp"
#include "poise/control/walking/mpc_scheduler.hpp"
#include "poise/control/walking/plan_mailbox.hpp"
#include "poise/control/walking/walking_reference.hpp"
#include "poise/drivers/bus/actuator_bus.hpp"
#include "poise/model/robot_model.hpp"
#include "poise/rt/latency_histogram.hpp"
#include "poise/rt/latest_value.hpp"
#include "poise/rt/log_ring.hpp"
#include "poise/config/rt_config.hpp"

namespace poise {
namespace rt {

enum class RtState : std::uint8_t {
  kEnabling = 0,
  kCalibrating,
  kStandingUp,
  kStandHold,
  kBalancing,
  kDamping,
  kDisabled,
  kWalking,  ///< last, so that the other states keep their numbers in logs
};
constexpr int kNumRtStates = 8;
const char* to_string(RtState s) noexcept;

/// Why the loop went to damping (bits, latched in RtLoop::faults()).
namespace rt_fault {
constexpr std::uint32_t kWatchdog = 1u << 0;          ///< the bus silent for watchdog_timeout, or a device for device_timeout
constexpr std::uint32_t kMotorFault = 1u << 1;        ///< a motor / drive reported a fault
constexpr std::uint32_t kSensorFault = 1u << 2;       ///< IMU / F/T fault bit or no finite reading
constexpr std::uint32_t kEncoderRange = 1u << 3;      ///< non-finite or out-of-range encoder
constexpr std::uint32_t kControllerFallback = 1u << 4;///< fallback_ticks_to_damping fallbacks in a row
constexpr std::uint32_t kTilt = 1u << 5;              ///< estimated tilt beyond safety.max_base_tilt
constexpr std::uint32_t kEnableTimeout = 1u << 6;     ///< devices not enabled within loop.enable_timeout
constexpr std::uint32_t kActivateFailed = 1u << 7;    ///< the balance controller refused the standing frame
constexpr int kCount = 8;
const char* name(int bit) noexcept;                   ///< "watchdog", ... for bit index 0..kCount−1
}  // namespace rt_fault

struct RtCounters {
  std::uint64_t ticks{0};
  std::uint64_t frames_ok{0};        ///< reads where every device answered
  std::uint64_t frames_partial{0};   ///< reads where some answered
  std::uint64_t frames_none{0};      ///< reads with nothing (timeout)
  std::uint64_t controller_ticks{0}; ///< ticks in Balancing
  std::uint64_t controller_fallbacks{0};  ///< controller status ≠ ok while Balancing
  std::uint64_t damping_ticks{0};
  std::uint64_t commands_fixed{0};   ///< writes the bus had to sanitize (NaN → damping, clamp)
  std::uint64_t write_failures{0};
  std::array<std::uint64_t, kNumRtStates> state_entry_tick{};  ///< first tick of each state (0 = never, else tick + 1)
  /// CLOCK_MONOTONIC at the first entry of each state [ns] (0 = never): lines
  /// the loop up with another process on the same machine (the virtual robot).
  std::array<std::int64_t, kNumRtStates> state_entry_monotonic_ns{};
  std::array<std::uint64_t, rt_fault::kCount> fault_tick{};    ///< first tick of each fault (0 = never, else tick + 1)
  // walking
  std::uint64_t walking_ticks{0};    ///< ticks in Walking
  std::uint64_t walks{0};            ///< entries into Walking
  std::uint64_t walks_ended{0};      ///< Walking → Balancing
  std::uint64_t gait_starts{0};      ///< starts applied to the gait
  std::uint64_t gait_stops{0};       ///< stops applied to the gait (the MPC thread's)
  std::uint64_t starts_refused{0};   ///< starts outside Balancing or before walking.min_balancing
  std::uint64_t plan_timeouts{0};    ///< the gait stopped for a plan older than walking.max_plan_age
  std::uint64_t plans_fetched{0};    ///< new plans the tick took from the mailbox
  std::uint64_t shutdown_walk_stops{0};     ///< shutdowns while walking whose walk stopped into balancing in time
  std::uint64_t shutdown_walk_timeouts{0};  ///< ... that were still walking at loop.walk_stop_timeout
  double last_walk_start{-1.0};      ///< tick clock of the last entry into Walking [s] (−1: none)
  double last_walk_end{-1.0};        ///< of the last Walking → Balancing [s]
  std::int64_t last_walk_start_monotonic_ns{0};  ///< CLOCK_MONOTONIC of those two [ns] (0: none), to line
  std::int64_t last_walk_end_monotonic_ns{0};    ///< them up with the virtual robot's clock
  double max_plan_age{0.0};          ///< the largest plan age the tick used while a plan was wanted [s]
};

/// What the tick publishes for the MPC thread after every controller update
/// (LatestValue: the thread reads the newest).
struct TickSnapshot {
  GaitSnapshot gait;
  double t{0.0};                     ///< the tick clock [s]
  std::int64_t monotonic_ns{0};      ///< CLOCK_MONOTONIC at publication [ns]
  RtState state{RtState::kEnabling};
  bool start_allowed{false};         ///< Balancing for at least walking.min_balancing, and no shutdown
  bool shutdown{false};              ///< shutting down while walking: stop the walk, start nothing
};

class RtLoop {
 public:
  /// Builds the controller from `model` and `config.controller` and sizes
  /// everything (the ring, if given, must have numLogColumns() − 1 user
  /// columns: use logColumns()). Throws std::invalid_argument on a mismatch
  /// between the bus and the config. Not RT-safe.
  RtLoop(const RtConfig& config, const RobotModel& model, bus::ActuatorBus& bus, LogRing* ring = nullptr);

  /// One column of the log record: its name, unit ("" for a code or a count),
  /// the group it is shown in (status, timing, bus, estimate, imu, ft,
  /// walking, actuators; "time" for t) and what it holds (with its frame).
  struct LogColumn {
    std::string name, unit, group, doc;
  };
  /// The log record's columns (without "seq"), in record order. Not RT-safe.
  static std::vector<LogColumn> logColumnInfo(const RtConfig& config);
  /// Their names, for LogRing. Not RT-safe.
  static std::vector<std::string> logColumns(const RtConfig& config);

  /// One tick: `tick` is the index of this tick since start (time = tick ×
  /// period), `wake_latency_ns` the clock's wake-up latency (0 when bus-paced).
  /// RT-safe.
  void tick(std::uint64_t tick, std::int64_t wake_latency_ns) noexcept;

  /// Asks for a clean shutdown (damping, then disabled; a walk first stops
  /// into balancing, see loop.walk_stop_timeout). Async-signal-safe.
  void requestStop() noexcept { stop_requested_.store(true, std::memory_order_relaxed); }
  bool finished() const noexcept { return state_ == RtState::kDisabled; }

  RtState state() const noexcept { return state_; }
  std::uint32_t faults() const noexcept { return faults_; }
  const RtCounters& counters() const noexcept { return counters_; }
  /// Per tick: from the bus frame's arrival (read() returned) to the
  /// command being ready for the bus (before write()) [ns]; the bus I/O
  /// around it is timed apart (readTime, writeTime).
  const LatencyHistogram& computeTime() const noexcept { return compute_; }
  const LatencyHistogram& wakeLatency() const noexcept { return wake_; }
  /// Part of the compute time [ns]: BalanceController::update (Balancing / Walking ticks).
  const LatencyHistogram& controllerTime() const noexcept { return controller_time_; }
  /// The bus I/O per tick [ns]: write() (after the compute time), read() (before it: the wait for the frame).
  const LatencyHistogram& writeTime() const noexcept { return write_time_; }
  const LatencyHistogram& readTime() const noexcept { return read_time_; }
  const BalanceController& controller() const noexcept { return *controller_; }
  const SensorFrame& frame() const noexcept { return frame_; }
  const ActuatorCommand& command() const noexcept { return cmd_; }
  double time() const noexcept { return time_; }

  // Walking (walking.enabled): the hand-overs with the MPC thread.
  bool walkingEnabled() const noexcept { return walking_ != nullptr; }
  /// Tick → MPC thread (the thread is the only reader).
  LatestValue<TickSnapshot>& tickSnapshots() noexcept { return snapshots_; }
  /// MPC thread → tick: the gait's start / stop (the thread is the only writer).
  LatestValue<GaitCommand>& gaitCommands() noexcept { return gait_commands_; }
  /// MPC thread → tick: the plans (the thread is the only writer). Precondition: walkingEnabled().
  PlanMailbox& planMailbox() noexcept { return *mailbox_; }
  const WalkingReference* walking() const noexcept { return walking_.get(); }

 private:
  void enter(RtState s) noexcept;
  void raise(std::uint32_t fault) noexcept;
  void watchdog(bus::BusReadStatus status) noexcept;
  void checkFrame() noexcept;
  bool encodersValid() const noexcept;
  double estimatedTilt() const noexcept;  // angle of the estimated base z axis from vertical [rad]
  void dampingCommand() noexcept;
  void poseCommand(const VecX& q_des, const VecX& v_des, double kp, double kd) noexcept;
  void applyGaitCommand() noexcept;   // the MPC thread's newest start / stop
  void superviseWalking() noexcept;   // Balancing ↔ Walking, the plan's age, the snapshot
  void log(bus::BusReadStatus rs, bus::BusWriteStatus ws, ControllerStatus cs, std::int64_t compute_ns,
           std::int64_t wake_ns, std::int64_t read_wait_ns) noexcept;

  const RtConfig config_;
  bus::ActuatorBus& bus_;
  LogRing* ring_;
  std::unique_ptr<BalanceController> controller_;
  int n_;
  std::int64_t timeout_ticks_, device_timeout_ticks_;
  std::uint64_t last_any_{0};  // tick any device was last heard
  std::uint32_t heard_{0};     // devices heard at least once since start
  std::uint32_t expected_devices_{0};  // bits of the devices the bus reports on (fixed at construction)
  double tilt_{0.0};           // this tick's estimated tilt while balancing (checked and logged)
  VecX q_lo_, q_hi_;                 // per actuator: valid encoder range (margin included)
  VecX q_stand_, q_start_, q_des_, v_des_;
  SensorFrame frame_;
  ActuatorCommand cmd_;
  std::array<std::uint64_t, 32> last_seen_{};  // per device bit: tick last heard
  RtState state_{RtState::kEnabling};
  std::uint64_t tick_{0}, state_tick_{0};
  double time_{0.0}, state_time_{0.0};
  std::uint32_t faults_{0};
  int fault_run_{0}, fallback_run_{0};
  bool stopping_{false};
  bool shutdown_walk_{false};   // stopping while walking: the walk ends into balancing before damping
  double shutdown_since_{0.0};  // tick clock of the stop request [s]
  bool watchdog_armed_{false};  // once every device answered (end of Enabling)
  std::atomic<bool> stop_requested_{false};
  RtCounters counters_;
  LatencyHistogram compute_, wake_, controller_time_, write_time_, read_time_;
  std::int64_t controller_ns_{0}, write_ns_{0};  // this tick's controller update and bus write
  // walking (null when walking.enabled is false)
  std::unique_ptr<PlanMailbox> mailbox_;
  std::unique_ptr<WalkingReference> walking_;
  LatestValue<TickSnapshot> snapshots_;
  LatestValue<GaitCommand> gait_commands_;
  std::uint64_t plan_sequence_{0};  // of the newest plan the tick took
  double plan_time_{0.0};           // tick clock when it arrived [s]
  double wanted_since_{-1.0};       // since when the tick wants a plan (−1: it does not) [s]
  bool plan_timed_out_{false};      // the gait's stop was asked for a stale plan (until standing)
};

}  // namespace rt
}  // namespace poise
