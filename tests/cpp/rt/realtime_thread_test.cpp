// The real-time thread's helpers: what poise_rt's summary reports of the RT
// thread (the CPUs it ran on and its migrations, its page faults), and the
// clock never waking a tick before its deadline, with or without a busy-wait.
#define BOOST_TEST_MODULE realtime_thread
#include <boost/test/unit_test.hpp>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <stdexcept>
#include <string>
#include <thread>

#include "poise/rt/realtime_thread.hpp"

using namespace poise::rt;

namespace {
bool pinTo(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}
}  // namespace

BOOST_AUTO_TEST_CASE(the_cpu_tracker_counts_a_migration_and_the_cpus_seen) {
  cpu_set_t allowed;
  BOOST_REQUIRE(pthread_getaffinity_np(pthread_self(), sizeof allowed, &allowed) == 0);
  int a = -1, b = -1;
  for (int c = 0; c < 64 && b < 0; ++c)
    if (CPU_ISSET(c, &allowed)) (a < 0 ? a : b) = c;
  BOOST_REQUIRE_MESSAGE(b >= 0, "needs two CPUs");
  CpuTracker t;
  BOOST_REQUIRE(pinTo(a));
  t.sample();
  t.sample();
  BOOST_TEST(t.migrations() == 0u);
  BOOST_REQUIRE(pinTo(b));
  t.sample();
  BOOST_REQUIRE(pinTo(a));
  t.sample();
  BOOST_TEST(t.migrations() == 2u);
  BOOST_TEST(t.cpuMask() == ((std::uint64_t{1} << a) | (std::uint64_t{1} << b)));
  pthread_setaffinity_np(pthread_self(), sizeof allowed, &allowed);
}

BOOST_AUTO_TEST_CASE(thread_usage_counts_the_page_faults_of_fresh_memory) {
  const long page = sysconf(_SC_PAGESIZE);
  constexpr int kPages = 64;
  auto* p = static_cast<volatile char*>(mmap(nullptr, kPages * page, PROT_READ | PROT_WRITE,
                                             MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
  BOOST_REQUIRE(p != MAP_FAILED);
  const ThreadUsage before = threadUsage();
  for (int i = 0; i < kPages; ++i) p[i * page] = 1;  // first touch of each page: a minor fault
  const ThreadUsage after = threadUsage();
  munmap(const_cast<char*>(p), kPages * page);
  BOOST_TEST(after.minor_faults - before.minor_faults >= kPages);
  BOOST_TEST(after.major_faults - before.major_faults == 0);
}

BOOST_AUTO_TEST_CASE(steal_time_is_read_from_proc_stat_and_never_decreases) {
  const std::int64_t a = stealTimeNs();
  BOOST_REQUIRE(a >= 0);  // Linux has /proc/stat
  BOOST_TEST(stealTimeNs() >= a);
}

BOOST_AUTO_TEST_CASE(the_clock_never_returns_before_its_deadline_with_or_without_busy_wait) {
  BOOST_CHECK_THROW(PeriodicClock(1'000'000, 1'000'000), std::invalid_argument);
  BOOST_CHECK_THROW(PeriodicClock(1'000'000, -1), std::invalid_argument);
  for (const std::int64_t spin : {std::int64_t{0}, std::int64_t{400'000}}) {
    PeriodicClock clock(1'000'000, spin);
    BOOST_TEST(clock.spinNs() == spin);
    const std::int64_t t0 = monotonicNs();
    clock.start();
    for (int k = 1; k <= 20; ++k) {
      const std::int64_t latency = clock.waitNext();
      const std::int64_t now = monotonicNs();
      // the k-th deadline is start + k periods (skipped ones included)
      const std::int64_t deadline = t0 + static_cast<std::int64_t>(clock.tick()) * 1'000'000;
      BOOST_TEST(latency >= 0);
      BOOST_TEST(now >= deadline);
    }
  }
}

BOOST_AUTO_TEST_CASE(busy_waiting_under_sched_fifo_is_warned_against_the_kernels_rt_budget) {
  const double budget = rtThrottleBudget();
  BOOST_TEST((budget > 0.0 && budget <= 1.0));
  for (const double share : {0.0, 0.3, 0.97}) {
    RealtimeReport report;
    std::thread t([&] {
      RealtimeRequest req;
      req.lock_memory = false;
      req.priority = 10;
      req.stack_prefault_bytes = 0;
      req.busy_wait_share = share;
      report = configureRealtime(req);
    });
    t.join();
    int spin_warnings = 0;
    bool certain = false;
    for (const auto& w : report.warnings) {
      if (w.find("loop.busy_wait spins") == std::string::npos) continue;
      ++spin_warnings;
      certain = w.find("the spin alone exceeds the budget") != std::string::npos;
    }
    if (!report.fifo || budget >= 1.0 || share == 0.0) {  // no SCHED_FIFO, no throttling, or no spin: nothing to say
      BOOST_TEST(spin_warnings == 0, "share " << share);
    } else {
      BOOST_TEST(spin_warnings == 1, "share " << share);
      BOOST_TEST(certain == (share >= budget), "share " << share);
    }
  }
}
