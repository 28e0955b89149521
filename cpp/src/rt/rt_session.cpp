#include "poise/rt/rt_session.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "poise/drivers/bus/can_mit_bus.hpp"
#include "poise/drivers/bus/ethercat_bus.hpp"
#include "poise/drivers/can/can_udp_transport.hpp"
#include "poise/drivers/can/socketcan_transport.hpp"

namespace poise {
namespace rt {

BusHandle makeBus(const BusSection& section) {
  BusHandle h;
  if (section.kind == BusKind::kEthercat) {
    h.bus = std::make_unique<bus::EthercatBus>(section.ethercat);
    return h;
  }
  if (section.transport == CanTransportKind::kSocketCan) {
    auto t = std::make_unique<can::SocketCanTransport>(section.socketcan);
    try {
      t->open();
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("bus.socketcan.interface = ") + section.socketcan.interface_name +
                               ": cannot open the SocketCAN interface: " + e.what() +
                               " (no CAN support in this kernel? use bus.transport: udp)");
    }
    h.transport = std::move(t);
  } else {
    auto t = std::make_unique<can::CanUdpTransport>(section.can_udp);
    t->open();
    h.transport = std::move(t);
  }
  h.bus = std::make_unique<bus::CanMitBus>(*h.transport, section.can);
  return h;
}

namespace {
std::string readFile(const std::string& path, const char* field) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(std::string(field) + " = " + path + ": cannot read the file");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

void histogramJson(std::ostringstream& o, const char* name, const LatencyHistogram& h) {
  o << quoted(name) << ": {\"count\": " << h.count() << ", \"median\": " << 1e-3 * h.quantileNs(0.5)
    << ", \"p99\": " << 1e-3 * h.quantileNs(0.99) << ", \"max\": " << 1e-3 * static_cast<double>(h.maxNs())
    << ", \"mean\": " << 1e-3 * h.meanNs() << "}";
}
}  // namespace

RtSession::RtSession(const RtConfig& config) : config_(config) {
  model_ = std::make_unique<RobotModel>(
      RobotModel::fromUrdf(readFile(config_.robot.urdf_path, "robot.urdf"), config_.robot.modelOptions()));
  bus_ = makeBus(config_.bus);
  if (!config_.loop.log_path.empty())
    ring_ = std::make_unique<LogRing>(RtLoop::logColumns(config_), config_.loop.log_capacity);
  loop_ = std::make_unique<RtLoop>(config_, *model_, *bus_.bus, ring_.get());
  if (loop_->walkingEnabled()) mpc_ = std::make_unique<MpcThread>(config_, *loop_);
  // The writer thread starts before the RT settings, so it keeps the default scheduler.
  if (ring_) writer_ = std::make_unique<LogWriter>(*ring_, config_.loop.log_path);
}

RtSession::~RtSession() {
  if (mpc_) mpc_->stop();
  if (bus_.bus) bus_.bus->close();
  if (writer_) writer_->finish();
}

void RtSession::run() {
  // Before the RT settings: the MPC thread keeps the default scheduler (and its own affinity, walking.cpu).
  if (mpc_) mpc_->start();
  RealtimeRequest req;
  req.lock_memory = config_.loop.lock_memory;
  req.priority = config_.loop.priority;
  req.cpu = config_.loop.cpu;
  req.busy_wait_share = config_.loop.busy_wait / config_.loop.period;
  rt_report_ = configureRealtime(req);
  bus_.bus->open();
  const std::int64_t steal0 = stealTimeNs();
  const ThreadUsage u0 = threadUsage();
  const std::int64_t t0 = monotonicNs();
  if (config_.loop.clock == LoopClock::kRealtime) {
    PeriodicClock clock(static_cast<std::int64_t>(std::llround(config_.loop.period * 1e9)),
                        static_cast<std::int64_t>(std::llround(config_.loop.busy_wait * 1e9)));
    clock.start();
    while (!loop_->finished()) {
      const std::int64_t wake = clock.waitNext();
      loop_->tick(clock.tick() - 1, wake);
      cpus_.sample();
    }
    overruns_ = clock.overruns();
  } else {
    for (std::uint64_t k = 0; !loop_->finished(); ++k) {
      loop_->tick(k, 0);
      cpus_.sample();
    }
  }
  wall_s_ = 1e-9 * static_cast<double>(monotonicNs() - t0);
  const ThreadUsage u1 = threadUsage();
  usage_ = {u1.minor_faults - u0.minor_faults, u1.major_faults - u0.major_faults,
            u1.voluntary_switches - u0.voluntary_switches, u1.involuntary_switches - u0.involuntary_switches};
  const std::int64_t steal1 = stealTimeNs();
  steal_ns_ = steal0 >= 0 && steal1 >= 0 ? steal1 - steal0 : -1;
  if (mpc_) mpc_->stop();
  bus_.bus->close();
  if (writer_) writer_->finish();
}

void RtSession::walkingJson(std::ostringstream& o) const {
  const RtCounters& c = loop_->counters();
  const double dt = config_.loop.period;
  o << ",\n  \"walking\": {\"enabled\": " << (mpc_ ? "true" : "false");
  if (!mpc_) {
    o << "}";
    return;
  }
  const MpcSchedulerCounters& sc = mpc_->scheduler().counters();
  const MpcThreadCounters& tc = mpc_->counters();
  o << ", \"walks\": " << c.walks << ", \"walks_ended\": " << c.walks_ended
    << ", \"walking_s\": " << static_cast<double>(c.walking_ticks) * dt << ", \"last_walk_start_s\": " << c.last_walk_start
    << ", \"last_walk_end_s\": " << c.last_walk_end << ", \"last_walk_start_monotonic_s\": "
    << 1e-9 * static_cast<double>(c.last_walk_start_monotonic_ns) << ", \"last_walk_end_monotonic_s\": "
    << 1e-9 * static_cast<double>(c.last_walk_end_monotonic_ns) << ", \"gait_starts\": " << c.gait_starts
    << ", \"gait_stops\": " << c.gait_stops << ", \"starts_refused\": " << c.starts_refused
    << ", \"plan_timeouts\": " << c.plan_timeouts << ", \"plans_fetched\": " << c.plans_fetched
    << ", \"shutdown_walk_stops\": " << c.shutdown_walk_stops << ", \"shutdown_walk_timeouts\": " << c.shutdown_walk_timeouts
    << ", \"max_plan_age_s\": " << c.max_plan_age << ", \"final_gait_phase\": "
    << static_cast<int>(loop_->walking()->gait().phase) << ", \"steps\": " << loop_->walking()->telemetry().step_index;
  o << ",\n    \"mpc\": {\"period_s\": " << config_.walking.scheduler.period << ", \"sched_fifo\": "
    << (mpc_->fifo() ? "true" : "false") << ", \"priority\": " << config_.walking.priority << ", \"cpu\": "
    << (config_.walking.cpu >= 0 && mpc_->affinityOk() ? config_.walking.cpu : -1) << ", \"wakeups\": " << tc.wakeups
    << ", \"cycles\": " << tc.cycles
    << ", \"solves\": " << sc.solves << ", \"not_converged\": " << sc.not_converged
    << ", \"plans_posted\": " << tc.plans_posted << ", \"saturated_solves\": " << sc.saturated_solves
    << ", \"rate_limited_solves\": " << sc.rate_limited_solves << ", \"command_saturated\": "
    << (sc.command_saturated ? "true" : "false") << ", ";
  histogramJson(o, "solve_us", mpc_->solveTime());
  o << ", ";
  histogramJson(o, "plan_latency_us", mpc_->planLatency());
  o << "},\n    \"commands\": {\"port\": " << mpc_->commandPort() << ", \"timeout_s\": " << config_.commands.timeout
    << ", \"script_entries\": " << config_.commands.schedule.size() << ", \"script_applied\": " << tc.script_commands
    << ", \"stale_stops\": " << tc.stale_stops << ", \"last_accepted_s\": ";
  if (std::isfinite(mpc_->lastCommandAccepted())) o << mpc_->lastCommandAccepted();
  else o << "null";
  if (const WalkCommandChannelCounters* cc = mpc_->channelCounters())
    o << ", \"received\": " << cc->received << ", \"accepted\": " << cc->accepted << ", \"rejected\": " << cc->rejected()
      << ", \"malformed\": " << cc->malformed << ", \"oversized\": " << cc->oversized
      << ", \"wrong_version\": " << cc->wrong_version << ", \"out_of_order\": " << cc->out_of_order;
  o << "},\n    \"events\": [";
  const auto& ev = mpc_->events();
  for (std::size_t i = 0; i < ev.size(); ++i)
    o << (i ? ", " : "") << "{\"t\": " << ev[i].t << ", \"kind\": " << quoted(to_string(ev[i].kind))
      << ", \"vx\": " << ev[i].command.forward << ", \"vy\": " << ev[i].command.lateral
      << ", \"wz\": " << ev[i].command.yaw_rate << "}";
  o << "]}";
}

std::string RtSession::summaryJson() const {
  const RtLoop& l = *loop_;
  const RtCounters& c = l.counters();
  const bus::BusCounters& b = bus_.bus->counters();
  std::ostringstream o;
  o << std::setprecision(10);
  o << "{\n  \"config\": " << quoted(config_.source_path) << ",\n  \"bus\": " << quoted(bus_.bus->name())
    << ",\n  \"clock\": " << quoted(config_.loop.clock == LoopClock::kRealtime ? "realtime" : "bus")
    << ",\n  \"final_state\": " << quoted(to_string(l.state())) << ",\n  \"duration_s\": " << l.time()
    << ",\n  \"wall_s\": " << wall_s_ << ",\n  \"ticks\": " << c.ticks << ",\n  \"overruns\": " << overruns_;
  o << ",\n  \"states\": {";
  bool first = true;
  for (int s = 0; s < kNumRtStates; ++s) {
    const std::uint64_t t = c.state_entry_tick[static_cast<std::size_t>(s)];
    if (t == 0) continue;
    o << (first ? "" : ", ") << quoted(to_string(static_cast<RtState>(s))) << ": "
      << static_cast<double>(t - 1) * config_.loop.period;
    first = false;
  }
  o << "},\n  \"states_monotonic_s\": {";
  first = true;
  for (int s = 0; s < kNumRtStates; ++s) {
    const std::int64_t t = c.state_entry_monotonic_ns[static_cast<std::size_t>(s)];
    if (t == 0) continue;
    o << (first ? "" : ", ") << quoted(to_string(static_cast<RtState>(s))) << ": " << 1e-9 * static_cast<double>(t);
    first = false;
  }
  o << "},\n  \"faults\": {";
  first = true;
  for (int f = 0; f < rt_fault::kCount; ++f) {
    const std::uint64_t t = c.fault_tick[static_cast<std::size_t>(f)];
    if (t == 0) continue;
    o << (first ? "" : ", ") << quoted(rt_fault::name(f)) << ": " << static_cast<double>(t - 1) * config_.loop.period;
    first = false;
  }
  o << "},\n  \"balanced_s\": " << static_cast<double>(c.controller_ticks) * config_.loop.period;
  o << ",\n  \"counters\": {\"frames_ok\": " << c.frames_ok << ", \"frames_partial\": " << c.frames_partial
    << ", \"frames_none\": " << c.frames_none << ", \"controller_fallbacks\": " << c.controller_fallbacks
    << ", \"damping_ticks\": " << c.damping_ticks << ", \"commands_fixed\": " << c.commands_fixed
    << ", \"write_failures\": " << c.write_failures << "}";
  o << ",\n  \"bus_counters\": {\"reads\": " << b.reads << ", \"read_ok\": " << b.read_ok
    << ", \"read_no_data\": " << b.read_no_data << ", \"actuator_missing\": " << b.actuator_missing
    << ", \"sensor_missing\": " << b.sensor_missing << ", \"malformed\": " << b.malformed << ", \"stale\": " << b.stale
    << ", \"lost\": " << b.lost << ", \"duplicate\": " << b.duplicate << ", \"foreign\": " << b.foreign
    << ", \"wrong_wkc\": " << b.wrong_wkc << ", \"nan_commands\": " << b.nan_commands
    << ", \"clamped_commands\": " << b.clamped_commands << ", \"send_failed\": " << b.send_failed
    << ", \"fault_reports\": " << b.fault_reports << "}";
  o << ",\n  \"timing_us\": {";
  histogramJson(o, "compute", l.computeTime());
  o << ", ";
  histogramJson(o, "wake_latency", l.wakeLatency());
  o << ", ";
  histogramJson(o, "controller_update", l.controllerTime());
  o << ", ";
  histogramJson(o, "bus_write", l.writeTime());
  o << ", ";
  histogramJson(o, "bus_read", l.readTime());
  o << "}";
  walkingJson(o);
  o << ",\n  \"realtime\": {\"memory_locked\": " << (rt_report_.memory_locked ? "true" : "false")
    << ", \"sched_fifo\": " << (rt_report_.fifo ? "true" : "false") << ", \"priority\": " << rt_report_.priority
    << ", \"cpu\": " << rt_report_.cpu << ", \"cpus_used\": [";
  for (int c = 0, n = 0; c < 64; ++c)
    if (cpus_.cpuMask() & (std::uint64_t{1} << c)) o << (n++ ? ", " : "") << c;
  o << "], \"cpu_migrations\": " << cpus_.migrations() << ", \"minor_faults\": " << usage_.minor_faults
    << ", \"major_faults\": " << usage_.major_faults << ", \"involuntary_switches\": " << usage_.involuntary_switches
    << ", \"steal_ms\": ";
  if (steal_ns_ >= 0) o << 1e-6 * static_cast<double>(steal_ns_);
  else o << "null";
  o << ", \"warnings\": [";
  for (std::size_t i = 0; i < rt_report_.warnings.size(); ++i) o << (i ? ", " : "") << quoted(rt_report_.warnings[i]);
  o << "]}";
  o << ",\n  \"log\": {\"path\": " << quoted(config_.loop.log_path) << ", \"records\": "
    << (writer_ ? writer_->written() : 0) << ", \"dropped\": " << (ring_ ? ring_->dropped() : 0) << "}\n}\n";
  return o.str();
}

}  // namespace rt
}  // namespace poise
