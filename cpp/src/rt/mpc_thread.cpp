#include "poise/rt/mpc_thread.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "poise/rt/realtime_thread.hpp"

namespace poise {
namespace rt {

const char* to_string(WalkEvent::Kind k) noexcept {
  switch (k) {
    case WalkEvent::Kind::kStart: return "start";
    case WalkEvent::Kind::kStopCommanded: return "stop_commanded";
    case WalkEvent::Kind::kStopStale: return "stop_stale_command";
    case WalkEvent::Kind::kEndedUnasked: return "ended_unasked";
    case WalkEvent::Kind::kFault: return "left_control";
    case WalkEvent::Kind::kStopShutdown: return "stop_shutdown";
  }
  return "unknown";
}

MpcThread::MpcThread(const RtConfig& config, RtLoop& loop)
    : config_(config), loop_(loop), solve_(1000, 20'000'000), latency_(1000, 100'000'000) {
  if (!loop.walkingEnabled()) throw std::invalid_argument("MpcThread: walking.enabled is false");
  mpc_ = std::make_unique<LipmMpc>(config_.walking.mpc);
  scheduler_ = std::make_unique<MpcScheduler>(config_.walking.scheduler, *mpc_, config_.walking.reference,
                                              loop.planMailbox());
  if (config_.commands.port != 0)
    channel_ = std::make_unique<WalkCommandChannel>(config_.commands.address, config_.commands.port,
                                                    config_.commands.timeout);
  events_.reserve(4096);
}

MpcThread::~MpcThread() { stop(); }

double MpcThread::lastCommandAccepted() const {
  return channel_ ? channel_->lastAccepted() : -std::numeric_limits<double>::infinity();
}

void MpcThread::start() {
  if (thread_.joinable()) return;
  stop_.store(false, std::memory_order_relaxed);
  thread_ = std::thread([this] { run(); });
}

void MpcThread::stop() {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

void MpcThread::event(WalkEvent::Kind k, double t) noexcept {
  if (events_.size() < events_.capacity()) events_.push_back({k, t, scheduler_->command()});
}

void MpcThread::post(const GaitCommand& g) noexcept { loop_.gaitCommands().publish(g); }

void MpcThread::command(bool walk, const WalkCommand& c, bool from_udp, double now) noexcept {
  (void)now;
  if (!walk) armed_ = true;  // a stand command re-arms after an unasked end
  want_walk_ = walk;
  from_udp_ = from_udp;
  if (walk && !shutdown_) scheduler_->setCommand(c);  // shutting down: the stop's ramp to rest stays
}

void MpcThread::run() noexcept {
  if (config_.walking.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(config_.walking.cpu, &set);
    affinity_ok_ = pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
  }
  if (config_.walking.priority > 0) {
    sched_param p{};
    p.sched_priority = config_.walking.priority;
    fifo_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;  // refused without CAP_SYS_NICE: reported
  }
  const double period = config_.walking.scheduler.period;
  // On the wall clock (loop.clock: realtime) the tick's clock runs at real
  // time, so the thread sleeps until the next cycle is due instead of polling
  // every snapshot; paced by the bus, the tick's clock can run at any rate.
  const bool wall_clock = config_.loop.clock == LoopClock::kRealtime;
  LatestValue<TickSnapshot>& snapshots = loop_.tickSnapshots();
  bool first = true;
  std::int64_t due_ns = 0;  // CLOCK_MONOTONIC when the next cycle is due (0: unknown)
  while (!stop_.load(std::memory_order_relaxed)) {
    ++counters_.wakeups;
    if (!snapshots.fetch()) {
      const std::int64_t now = monotonicNs();
      if (due_ns - now > kPollNs) {
        // at most one period at a time, so that stop() joins promptly
        const std::int64_t until = std::min(due_ns, now + static_cast<std::int64_t>(period * 1e9));
        const timespec ts{static_cast<time_t>(until / 1'000'000'000), static_cast<long>(until % 1'000'000'000)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      } else {
        // the tick publishes every period: a short sleep keeps the reaction within a tick or two
        std::this_thread::sleep_for(std::chrono::nanoseconds(kPollNs));
      }
      continue;
    }
    const TickSnapshot& s = snapshots.value();
    const bool active = s.state == RtState::kBalancing || s.state == RtState::kWalking;
    if (!active || first || s.t + 1e-9 >= next_cycle_) {
      cycle(s);
      // the grid of the tick's clock; restarted if this thread fell a period behind
      next_cycle_ = (!first && s.t - next_cycle_ < period) ? next_cycle_ + period : s.t + period;
      first = false;
    }
    due_ns = wall_clock && active ? s.monotonic_ns + std::llround((next_cycle_ - s.t) * 1e9) : 0;
  }
}

void MpcThread::cycle(const TickSnapshot& s) noexcept {
  const double now = s.t;
  ++counters_.cycles;
  shutdown_ = shutdown_ || s.shutdown;
  // 1. the commands: the channel's newest, then the script's entries that are due
  if (channel_ && channel_->poll(now)) {
    const WalkDatagram& d = channel_->latest();
    command(d.walk, d.command, true, now);
  }
  const auto& script = config_.commands.schedule;
  while (script_next_ < script.size() && script[script_next_].t <= now + 1e-9) {
    const ScheduledCommand& c = script[script_next_++];
    command(c.walk, c.command(), false, now);
    ++counters_.script_commands;
  }
  // 2. a UDP command too old to trust: stand (and stay standing until re-armed). The ticks' times are
  // sums of the period, so an age of exactly the timeout is not counted as older (1 ns guard)
  if (from_udp_ && want_walk_ && now - channel_->lastAccepted() > config_.commands.timeout + 1e-9) {
    want_walk_ = false;
    armed_ = false;
    ++counters_.stale_stops;
    if (walking_) event(WalkEvent::Kind::kStopStale, now);
  }
  // 3. the lifecycle
  const bool active = s.state == RtState::kBalancing || s.state == RtState::kWalking;
  if (!active) {
    if (active_ && walking_ && s.gait.phase != GaitPhase::kStanding) event(WalkEvent::Kind::kFault, now);
    active_ = walking_ = saw_walking_ = stop_asked_ = false;
    return;
  }
  active_ = true;
  const bool moving = s.gait.phase != GaitPhase::kStanding;
  if (walking_) {
    if (moving) {
      saw_walking_ = true;
    } else if (saw_walking_ || now - start_posted_ > 0.1) {  // the walk is over
      if (!stop_asked_) {
        event(WalkEvent::Kind::kEndedUnasked, now);
        armed_ = false;
      }
      walking_ = saw_walking_ = stop_asked_ = false;
    }
  }
  const bool want_walk = want_walk_ && !shutdown_;
  if (want_walk && armed_) {
    if (!walking_ && !moving && s.start_allowed) {
      post(scheduler_->start(s.gait));
      walking_ = true;
      saw_walking_ = stop_asked_ = false;
      start_posted_ = now;
      event(WalkEvent::Kind::kStart, now);
    } else if (walking_ && scheduler_->stopPending() && !stop_asked_) {
      scheduler_->start(s.gait);  // walking on: cancels the ramp to rest (the gait was not asked to stop)
    }
  } else if (walking_ && !scheduler_->stopPending() && !stop_asked_) {
    const GaitCommand g = scheduler_->stop(s.gait);
    if (g.kind == GaitCommand::Kind::kStop) {
      post(g);
      stop_asked_ = true;
    }
    if (shutdown_) event(WalkEvent::Kind::kStopShutdown, now);
    else if (!want_walk_ && armed_) event(WalkEvent::Kind::kStopCommanded, now);
  }
  // 4. one scheduler cycle
  GaitCommand g;
  const std::uint64_t solves = scheduler_->counters().solves;
  if (scheduler_->step(s.gait, g)) {
    ++counters_.plans_posted;
    latency_.add(monotonicNs() - s.monotonic_ns);
  }
  if (scheduler_->counters().solves != solves) solve_.add(scheduler_->lastSolveNs());
  if (g.kind == GaitCommand::Kind::kStop) {
    post(g);
    stop_asked_ = true;
  }
}

}  // namespace rt
}  // namespace poise
