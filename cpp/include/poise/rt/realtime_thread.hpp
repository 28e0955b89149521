// Real-time setup of the calling thread and its 1 kHz clock.
//
// configureRealtime(): mlockall, SCHED_FIFO at a priority, CPU affinity and
// a heap that never returns memory to the OS (so a tick never page-faults or
// calls mmap) — each step degrades to a warning where the system does not
// permit it (no CAP_SYS_NICE / RLIMIT_RTPRIO, RLIMIT_MEMLOCK, a CPU that does
// not exist). Not RT-safe (call once before the loop).
//
// PeriodicClock: absolute deadlines on CLOCK_MONOTONIC (clock_nanosleep
// TIMER_ABSTIME), so jitter never accumulates into drift; a tick that
// overruns its deadline skips the missed ones (counted) instead of bursting.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace poise {
namespace rt {

struct RealtimeRequest {
  bool lock_memory{true};
  int priority{80};  ///< SCHED_FIFO 1..99; 0 = leave the scheduler alone
  int cpu{-1};       ///< −1 = no affinity
  std::size_t stack_prefault_bytes{256 * 1024};  ///< touched once so the RT stack is resident
  double busy_wait_share{0.0};  ///< the part of each period spent busy-waiting (loop.busy_wait / period)
};

/// The kernel's budget for SCHED_FIFO threads: sched_rt_runtime_us / sched_rt_period_us (0.95 by default);
/// 1 when throttling is off (runtime −1) or the files cannot be read. Not RT-safe.
double rtThrottleBudget();

struct RealtimeReport {
  bool memory_locked{false};
  bool fifo{false};
  int priority{0};
  bool pinned{false};
  int cpu{-1};
  std::vector<std::string> warnings;  ///< one line per request that could not be honoured
};

RealtimeReport configureRealtime(const RealtimeRequest& request);

/// Monotonic time [ns]. RT-safe.
std::int64_t monotonicNs() noexcept;

/// The calling thread's counters (getrusage RUSAGE_THREAD; zeros where
/// refused). RT-safe (one system call, no allocation).
struct ThreadUsage {
  std::int64_t minor_faults{0};
  std::int64_t major_faults{0};
  std::int64_t voluntary_switches{0};    ///< sleeps and waits (the clock, the bus)
  std::int64_t involuntary_switches{0};  ///< preemptions
};
ThreadUsage threadUsage() noexcept;

/// The CPU a thread runs on, sampled (once per tick): the migrations between
/// samples and the CPUs seen. RT-safe.
class CpuTracker {
 public:
  void sample() noexcept;
  std::uint64_t migrations() const noexcept { return migrations_; }
  /// Bit c: CPU c was seen (CPUs ≥ 64 are counted as migrations only).
  std::uint64_t cpuMask() const noexcept { return mask_; }

 private:
  int last_{-1};
  std::uint64_t migrations_{0};
  std::uint64_t mask_{0};
};

/// The time the hypervisor took from all CPUs since boot, /proc/stat's steal
/// column [ns]; −1 where unavailable. Not RT-safe (reads a file).
std::int64_t stealTimeNs();

class PeriodicClock {
 public:
  /// spin_ns: the last part of each wait is a busy-wait on the clock instead
  /// of a sleep (0: sleep to the deadline), in [0, period_ns). Throws
  /// std::invalid_argument otherwise.
  explicit PeriodicClock(std::int64_t period_ns, std::int64_t spin_ns = 0);
  /// The first deadline is now + one period. RT-safe.
  void start() noexcept;
  /// Sleeps until the next deadline; returns the wake-up latency [ns] (time
  /// of waking − deadline, ≥ 0 in practice). If the deadline had already
  /// passed by more than a period, the missed deadlines are skipped (counted
  /// in overruns()) and the call returns at once. RT-safe.
  std::int64_t waitNext() noexcept;
  /// Index of the current deadline since start() (skipped ones included). RT-safe.
  std::uint64_t tick() const noexcept { return tick_; }
  std::uint64_t overruns() const noexcept { return overruns_; }
  std::int64_t periodNs() const noexcept { return period_ns_; }
  std::int64_t spinNs() const noexcept { return spin_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t spin_ns_;
  std::int64_t deadline_ns_{0};
  std::uint64_t tick_{0};
  std::uint64_t overruns_{0};
};

}  // namespace rt
}  // namespace poise
