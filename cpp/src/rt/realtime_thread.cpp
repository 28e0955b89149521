#include "poise/rt/realtime_thread.hpp"

#include "poise/common/config_error.hpp"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace poise {
namespace rt {

namespace {
void prefaultStack(std::size_t bytes) {
  if (bytes == 0) return;
  // A VLA-free way to touch the stack: a fixed chunk, recursively.
  constexpr std::size_t kChunk = 16 * 1024;
  unsigned char chunk[kChunk];
  for (std::size_t i = 0; i < kChunk; i += 4096) chunk[i] = 0;
  __asm__ __volatile__("" : : "r"(chunk) : "memory");  // the writes must happen
  if (bytes > kChunk) prefaultStack(bytes - kChunk);
}
}  // namespace

double rtThrottleBudget() {
  long runtime = 0, period = 0;
  std::ifstream rf("/proc/sys/kernel/sched_rt_runtime_us"), pf("/proc/sys/kernel/sched_rt_period_us");
  if (!(rf >> runtime) || !(pf >> period) || runtime < 0 || period <= 0) return 1.0;
  return std::min(1.0, static_cast<double>(runtime) / static_cast<double>(period));
}

RealtimeReport configureRealtime(const RealtimeRequest& request) {
  RealtimeReport r;
  // The heap keeps what it has (no trimming, no mmap for large blocks): a
  // buffer freed and re-allocated at run time never goes back to the kernel.
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  if (request.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      r.warnings.push_back(std::string("mlockall failed (") + std::strerror(errno) +
                           "): pages may fault in the loop; raise RLIMIT_MEMLOCK (ulimit -l) or run with CAP_IPC_LOCK");
    }
  }
  prefaultStack(request.stack_prefault_bytes);
  if (request.priority > 0) {
    sched_param sp{};
    sp.sched_priority = request.priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (err == 0) {
      r.fifo = true;
      r.priority = request.priority;
    } else {
      r.warnings.push_back(std::string("SCHED_FIFO priority ") + std::to_string(request.priority) + " refused (" +
                           std::strerror(err) + "): running under the default scheduler; needs CAP_SYS_NICE or RLIMIT_RTPRIO");
    }
  }
  // A thread spinning under SCHED_FIFO spends its spin and its tick against
  // the kernel's RT budget; past it the kernel stops the thread for the rest
  // of each period of sched_rt_period_us (tens of ms: overruns, a fall).
  const double budget = rtThrottleBudget();
  if (r.fifo && request.busy_wait_share > 0.0 && budget < 1.0) {
    std::ostringstream w;
    w << "loop.busy_wait spins " << 100.0 * request.busy_wait_share << " % of each period under SCHED_FIFO: with the "
      << "tick's own time it must stay below the kernel's RT budget of " << 100.0 * budget
      << " % (sched_rt_runtime_us / sched_rt_period_us), or the kernel stops the thread"
      << (request.busy_wait_share >= budget ? " (it will: the spin alone exceeds the budget)" : "");
    r.warnings.push_back(w.str());
  }
  if (request.cpu >= 0) {
    const long n = sysconf(_SC_NPROCESSORS_ONLN);
    if (request.cpu >= n) {
      r.warnings.push_back("cpu " + std::to_string(request.cpu) + " does not exist (" + std::to_string(n) +
                           " online): no affinity");
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(request.cpu, &set);
      const int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
      if (err == 0) {
        r.pinned = true;
        r.cpu = request.cpu;
      } else {
        r.warnings.push_back("affinity to cpu " + std::to_string(request.cpu) + " refused (" + std::strerror(err) + ")");
      }
    }
  }
  return r;
}

std::int64_t monotonicNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

ThreadUsage threadUsage() noexcept {
  ThreadUsage u;
  rusage r{};
  if (getrusage(RUSAGE_THREAD, &r) != 0) return u;
  u.minor_faults = r.ru_minflt;
  u.major_faults = r.ru_majflt;
  u.voluntary_switches = r.ru_nvcsw;
  u.involuntary_switches = r.ru_nivcsw;
  return u;
}

void CpuTracker::sample() noexcept {
  const int cpu = sched_getcpu();
  if (cpu < 0) return;
  if (last_ >= 0 && cpu != last_) ++migrations_;
  last_ = cpu;
  if (cpu < 64) mask_ |= std::uint64_t{1} << cpu;
}

std::int64_t stealTimeNs() {
  std::ifstream in("/proc/stat");
  std::string line;
  if (!in || !std::getline(in, line) || line.rfind("cpu ", 0) != 0) return -1;
  // cpu  user nice system idle iowait irq softirq steal ... [USER_HZ ticks]
  std::istringstream f(line.substr(4));
  long long v[8] = {};
  for (long long& x : v)
    if (!(f >> x)) return -1;
  const long hz = sysconf(_SC_CLK_TCK);
  return hz > 0 ? v[7] * (1'000'000'000 / hz) : -1;
}

PeriodicClock::PeriodicClock(std::int64_t period_ns, std::int64_t spin_ns) : period_ns_(period_ns), spin_ns_(spin_ns) {
  requireConfig(period_ns > 0, "PeriodicClock", "period_ns", period_ns, "> 0 ns");
  requireConfig(spin_ns >= 0 && spin_ns < period_ns, "PeriodicClock", "spin_ns", spin_ns,
                "in [0, " + std::to_string(period_ns) + ") ns");
}

void PeriodicClock::start() noexcept {
  deadline_ns_ = monotonicNs() + period_ns_;
  tick_ = 0;
  overruns_ = 0;
}

std::int64_t PeriodicClock::waitNext() noexcept {
  std::int64_t now = monotonicNs();
  if (now - deadline_ns_ > period_ns_) {
    const std::int64_t missed = (now - deadline_ns_) / period_ns_;
    overruns_ += static_cast<std::uint64_t>(missed);
    tick_ += static_cast<std::uint64_t>(missed);
    deadline_ns_ += missed * period_ns_;
  }
  const std::int64_t wake_ns = deadline_ns_ - spin_ns_;
  if (now < wake_ns) {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wake_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(wake_ns % 1'000'000'000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  now = monotonicNs();
  while (now < deadline_ns_) now = monotonicNs();
  const std::int64_t latency = now - deadline_ns_;
  deadline_ns_ += period_ns_;
  ++tick_;
  return latency;
}

}  // namespace rt
}  // namespace poise
