// poise_rt — the standalone real-time executable: one YAML config in, the
// balance controller on a field bus at 1 kHz, a log file and a JSON summary out.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>

#include "poise/rt/rt_session.hpp"

namespace {

poise::rt::RtSession* g_session = nullptr;

extern "C" void onSignal(int) {
  if (g_session) g_session->requestStop();
}

constexpr const char* kUsage = R"(usage: poise_rt --config FILE [options]

Runs the poise balance controller against a robot on a field bus (CAN MIT
over CAN-over-UDP or SocketCAN, EtherCAT-style over UDP) — hardware or the
MuJoCo virtual robot (`poise virtual-robot --config FILE`).

Lifecycle: enabling -> calibrating -> standing_up -> stand_hold -> balancing
<-> walking (walking.enabled: commands on the UDP channel commands.port, or
the script commands.schedule; `poise rt command`);
faults (watchdog, motor/sensor fault, bad encoder, tilt, controller fallbacks)
-> damping; SIGINT/SIGTERM or --duration -> damping -> disabled -> exit (while
walking, the walk first stops into balancing, for at most loop.walk_stop_timeout).

options:
  --config FILE     the YAML configuration (poise rt-config writes one for pa45)
  --duration S      shut down S seconds after start (overrides loop.duration)
  --log FILE        per-tick binary log (overrides loop.log; read with poise.rt.read_log)
  --summary FILE    also write the JSON summary there (it is always printed on stdout)
  --clock realtime|bus   override loop.clock (bus: paced by the robot, for lockstep runs)
  --no-realtime     no mlockall, no SCHED_FIFO, no affinity (loop.lock_memory/priority/cpu,
                    walking.priority/cpu)
  --check           load and validate the configuration, then exit
  --robot ROBOT     (the poise_rt console script) instead of --config: the configuration
                    `poise rt-config --robot ROBOT` derives, from a robot.yaml or a built-in robot,
                    with --bus can_mit|ethercat and --port P; `poise virtual-robot --robot ROBOT`
                    derives the same file
)";

int fail(const std::string& message, int code = 2) {
  std::cerr << "poise_rt: error: " << message << "\n";
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path, log_path, summary_path, clock;
  double duration = -1.0;
  bool no_realtime = false, check_only = false, have_log = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(std::string(name) + ": expected a value");
      return argv[++i];
    };
    try {
      if (a == "-h" || a == "--help") {
        std::cout << kUsage;
        return 0;
      } else if (a == "--config") {
        config_path = value("--config");
      } else if (a == "--duration") {
        const std::string v = value("--duration");
        std::size_t used = 0;
        duration = std::stod(v, &used);
        if (used != v.size() || !(duration >= 0.0)) throw std::invalid_argument("--duration = " + v + ": expected seconds ≥ 0");
      } else if (a == "--log") {
        log_path = value("--log");
        have_log = true;
      } else if (a == "--summary") {
        summary_path = value("--summary");
      } else if (a == "--clock") {
        clock = value("--clock");
        if (clock != "realtime" && clock != "bus") throw std::invalid_argument("--clock = " + clock + ": expected realtime or bus");
      } else if (a == "--no-realtime") {
        no_realtime = true;
      } else if (a == "--check") {
        check_only = true;
      } else {
        throw std::invalid_argument("unknown argument " + a + " (see --help)");
      }
    } catch (const std::invalid_argument& e) {
      return fail(e.what());
    } catch (const std::out_of_range&) {
      return fail(a + ": value out of range");
    }
  }
  if (config_path.empty()) return fail("--config FILE is required (see --help)");

  poise::rt::RtConfig config;
  try {
    config = poise::rt::loadRtConfig(config_path);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  if (duration >= 0.0) config.loop.duration = duration;
  if (have_log) config.loop.log_path = log_path;
  if (clock == "realtime") config.loop.clock = poise::rt::LoopClock::kRealtime;
  if (clock == "bus") config.loop.clock = poise::rt::LoopClock::kBus;
  if (no_realtime) {
    config.loop.lock_memory = false;
    config.loop.priority = 0;
    config.loop.cpu = -1;
    config.walking.priority = 0;
    config.walking.cpu = -1;
  }

  try {
    poise::rt::RtSession session(config);
    if (check_only) {
      std::cout << "poise_rt: " << config_path << ": configuration valid (" << session.loop().controller().numActuators()
                << " actuators on " << poise::rt::to_string(config.bus.kind) << ")\n";
      return 0;
    }
    g_session = &session;
    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    session.run();
    g_session = nullptr;
    for (const auto& w : session.realtimeReport().warnings) std::cerr << "poise_rt: warning: " << w << "\n";
    const std::string summary = session.summaryJson();
    std::cout << summary;
    if (!summary_path.empty()) {
      std::ofstream out(summary_path);
      if (!out) return fail("--summary " + summary_path + ": cannot write", 1);
      out << summary;
    }
    return session.loop().faults() ? 3 : 0;
  } catch (const std::exception& e) {
    g_session = nullptr;
    return fail(e.what(), 1);
  }
}
