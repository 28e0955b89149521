// RtConfig — the one YAML file that `poise_rt` (the real-time executable) and
// `poise virtual-robot` (the MuJoCo robot that emulates the hardware) both
// read: the robot description, the balance controller, the bus and its motor
// map, the safety limits and the real-time loop. Loaded and validated once,
// before anything moves; every error names the file, the dotted YAML path of
// the field, its value and what was expected, e.g.
//
//   rt.yaml: bus.can.motors[3].can_id = 0: expected an integer in [1, 255]
//
// Layout of the file (every section optional except robot and bus; a missing
// key keeps the default below, an unknown key is an error naming the valid ones):
//
//   robot:      urdf, mjcf (paths relative to the file), contact_frames,
//               armature {joint: kg·m²}, actuator_names [...] (bus order),
//               ankle_geometry [left, right] (AnkleGeometry fields)
//   controller: BalanceControllerConfig (same keys as `poise export-config`)
//   bus:        kind: can_mit | ethercat
//               can:       CanMitBusConfig (motors [...]: can_id, limits, channel)
//               transport: udp | socketcan;  can_udp: CanUdpConfig;  socketcan: {interface}
//               ethercat:  EthercatBusConfig (drives [...]: scaling, channel)
//   safety:     watchdog_timeout, device_timeout, max_base_tilt, fault_ticks_to_damping,
//               fallback_ticks_to_damping, encoder_range_margin
//   loop:       period, clock (realtime | bus), priority, cpu, lock_memory, busy_wait,
//               duration, calibrate, stand_up, stand_hold, stand_kp, stand_kd,
//               stand_pose {actuator: rad}, damping_time, walk_stop_timeout, log, log_capacity
//   walking:    enabled, min_balancing, max_plan_age, cpu, priority,
//               scheduler: MpcSchedulerConfig (period: the MPC rate), mpc: LipmMpcConfig,
//               reference: WalkingReferenceConfig (same keys as the Python bindings)
//   commands:   address, port (0: no UDP channel), timeout,
//               schedule [{t, walk, vx, vy, wz}, ...] (t: seconds since poise_rt's start)
//
// Units: SI (s, rad, N·m); durations in seconds.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "poise/common/fields.hpp"
#include "poise/control/balance/balance_controller.hpp"
#include "poise/control/walking/mpc_scheduler.hpp"
#include "poise/control/walking/walking_reference.hpp"
#include "poise/drivers/bus/can_mit_bus.hpp"
#include "poise/drivers/bus/ethercat_bus.hpp"
#include "poise/drivers/can/can_udp_transport.hpp"
#include "poise/drivers/can/socketcan_transport.hpp"
#include "poise/kinematics/parallel_ankle.hpp"
#include "poise/model/robot_model.hpp"

namespace poise {
struct WalkingReferenceConfig;  // control/walking/walking_reference.hpp
struct LipmMpcConfig;           // planning/lipm_mpc.hpp
namespace rt {

struct RobotSection {
  std::string urdf_path;   ///< control model (absolute after loading)
  std::string mjcf_path;   ///< simulation model: only the virtual robot reads it ("" = none)
  RobotModelOptions model; ///< armature, contact frames
  std::vector<std::string> actuator_names;      ///< bus / actuator order
  std::array<AnkleGeometry, 2> ankle_geometry;  ///< left, right
};

enum class BusKind : std::uint8_t { kCanMit = 0, kEthercat };
enum class CanTransportKind : std::uint8_t { kUdp = 0, kSocketCan };
const char* to_string(BusKind k) noexcept;

struct BusSection {
  BusKind kind{BusKind::kCanMit};
  // kind == can_mit
  bus::CanMitBusConfig can;
  CanTransportKind transport{CanTransportKind::kUdp};
  /// The controller's end. The virtual robot binds remote_address:remote_port
  /// and sends to local_address:local_port (so local_port must be fixed, ≠ 0).
  can::CanUdpConfig can_udp;
  can::SocketCanConfig socketcan;
  // kind == ethercat: the master binds bind_*, the slaves (virtual robot) are at slave_*.
  bus::EthercatBusConfig ethercat;

  int numActuators() const;
};

struct SafetySection {
  /// Silence: no device answered for this long → damping [s]; (0, 1].
  double watchdog_timeout{0.005};
  /// One device (a motor, the IMU, an F/T sensor) silent for this long →
  /// damping [s]; ≥ watchdog_timeout. Longer than the whole-bus timeout so that
  /// random single-frame loss (10 %: 20 in a row ~ 1e-20) never trips it, while
  /// a dead device is caught in 20 ms.
  double device_timeout{0.02};
  /// Estimated (IMU) base tilt beyond this while balancing → damping [rad]; (0, π/2].
  double max_base_tilt{0.8};
  /// A motor fault bit, a device's sensor fault bit or a non-finite / out-of-range
  /// sensor value for this many consecutive ticks → damping; ≥ 1.
  int fault_ticks_to_damping{1};
  /// The controller's fallback (WBC failure, estimator fault) for this many
  /// consecutive ticks → damping; ≥ 1 (its own fallback torques are safe, so a
  /// few isolated ticks are ridden through).
  int fallback_ticks_to_damping{20};
  /// An encoder beyond its joint / crank range by more than this → fault [rad]; ≥ 0.
  double encoder_range_margin{0.1};

  template <class V>
  static void fields(V& v) {
    using C = SafetySection;
    v("watchdog_timeout", &C::watchdog_timeout, field::inOpenLow(0.0, 1.0, "a time in (0, 1] s"), "s",
      "no device answered for this long: damping");
    v("device_timeout", &C::device_timeout, field::any(), "s",
      "one device silent for this long: damping; in [watchdog_timeout, 1]");
    v("max_base_tilt", &C::max_base_tilt, field::inOpenLow(0.0, 1.5707963267948966, "an angle in (0, π/2] rad"), "rad",
      "estimated base tilt beyond this while balancing: damping");
    v("fault_ticks_to_damping", &C::fault_ticks_to_damping, field::atLeast(1, "an integer ≥ 1"), "ticks",
      "a fault bit or a bad sensor value for this many consecutive ticks: damping");
    v("fallback_ticks_to_damping", &C::fallback_ticks_to_damping, field::atLeast(1, "an integer ≥ 1"), "ticks",
      "the controller's fallback for this many consecutive ticks: damping");
    v("encoder_range_margin", &C::encoder_range_margin, field::nonNegative("an angle ≥ 0 rad"), "rad",
      "an encoder beyond its range by more than this: fault");
  }
};

enum class LoopClock : std::uint8_t {
  kRealtime = 0,  ///< absolute 1 kHz deadlines (clock_nanosleep), hardware and realtime virtual robot
  kBus,           ///< paced by the bus: each tick waits for the robot's frame (lockstep tests)
};
inline field::EnumNames<LoopClock> fieldEnumNames(LoopClock) {
  static constexpr field::EnumName<LoopClock> kNames[] = {{LoopClock::kRealtime, "realtime"}, {LoopClock::kBus, "bus"}};
  return {kNames, 2};
}

struct LoopSection {
  double period{0.001};     ///< tick [s]; must equal controller.dt
  LoopClock clock{LoopClock::kRealtime};
  int priority{80};         ///< SCHED_FIFO priority, 1..99; 0 = keep the default scheduler
  int cpu{-1};              ///< pin the RT thread to this CPU; −1 = no affinity
  bool lock_memory{true};   ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  /// The last part of each wait for a deadline busy-waits on the clock instead
  /// of sleeping [s], [0, period): the tick starts on time (no wake-up latency)
  /// for that much CPU per period; 0 = sleep to the deadline.
  double busy_wait{0.0};
  double duration{0.0};     ///< shut down (damping → disabled) this long after start [s]; 0 = until a signal
  double enable_timeout{1.0};  ///< bus up → every device answering and enabled, at most [s]
  double calibrate{0.05};   ///< encoder check / zero hold [s]
  double stand_up{1.0};     ///< ramp from the measured pose to stand_pose [s]
  double stand_hold{0.5};   ///< hold stand_pose before activating the balance controller [s]
  double stand_kp{300.0};   ///< joint PD of the stand-up ramp, actuator space [N·m/rad]
  double stand_kd{6.0};     ///< [N·m·s/rad]
  /// Target actuator angles of the stand-up ramp [rad] by actuator name
  /// (missing actuators: 0).
  std::map<std::string, double> stand_pose;
  double damping_time{0.5}; ///< joint damping before disabling on shutdown [s]
  /// A shutdown (signal, duration) while walking first stops the walk into
  /// balancing (the MPC thread's stop sequence), then damps; at most this long
  /// [s], [0, 60], after which it damps anyway; 0 = damp at once.
  double walk_stop_timeout{5.0};
  std::string log_path;     ///< "" = no log; relative to the working directory
  int log_capacity{8192};   ///< ring slots between the RT thread and the writer, power of two

  template <class V>
  static void fields(V& v) {
    using C = LoopSection;
    const auto minute = field::in(0.0, 60.0, "a time in [0, 60] s");
    v("period", &C::period, field::inOpenLow(0.0, 0.1, "a tick in (0, 0.1] s"), "s", "the tick; equal to controller.dt");
    v("clock", &C::clock, field::any(), "", "realtime: absolute deadlines; bus: paced by the robot's frames (lockstep)");
    v("priority", &C::priority, field::in(0, 99, "0 (no SCHED_FIFO) or 1..99"), "",
      "SCHED_FIFO priority; 0: the default scheduler");
    v("cpu", &C::cpu, field::atLeast(-1, "−1 (no affinity) or a CPU index ≥ 0"), "", "pin the RT thread to this CPU; −1: none");
    v("lock_memory", &C::lock_memory, field::any(), "", "mlockall(MCL_CURRENT | MCL_FUTURE)");
    v("busy_wait", &C::busy_wait, field::nonNegative("a time in [0, period) s"), "s",
      "busy-wait this last part of each wait for a deadline instead of sleeping (the tick starts on time); 0: sleep");
    v("duration", &C::duration, field::nonNegative("≥ 0 s (0 = until a signal)"), "s",
      "shut down this long after start; 0: until a signal");
    v("enable_timeout", &C::enable_timeout, field::inOpenLow(0.0, 60.0, "a time in (0, 60] s"), "s",
      "bus up to every device answering and enabled, at most");
    v("calibrate", &C::calibrate, minute, "s", "encoder check / zero hold");
    v("stand_up", &C::stand_up, minute, "s", "ramp from the measured pose to stand_pose");
    v("stand_hold", &C::stand_hold, minute, "s", "hold stand_pose before the balance controller takes over");
    v("stand_kp", &C::stand_kp, field::nonNegative("a gain ≥ 0 N·m/rad"), "N·m/rad", "joint PD of the stand-up ramp, actuator space");
    v("stand_kd", &C::stand_kd, field::nonNegative("a gain ≥ 0 N·m·s/rad"), "N·m·s/rad", "its damping");
    v("stand_pose", &C::stand_pose, field::any(), "rad", "target actuator angles of the stand-up ramp by name (missing: 0)");
    v("damping_time", &C::damping_time, minute, "s", "joint damping before disabling on shutdown");
    v("walk_stop_timeout", &C::walk_stop_timeout, minute, "s",
      "a shutdown while walking stops the walk into balancing first, for at most this long, then damps; 0: damp at once");
    v("log", &C::log_path, field::any(), "", "the binary log's path (relative to the working directory); empty: none");
    v("log_capacity", &C::log_capacity, field::any(), "", "ring slots between the RT thread and the writer, a power of two in [16, 4194304]");
  }
};

/// Walking on poise_rt: the WalkingReference on the tick, the MPC scheduler
/// on its own non-real-time thread (poise/rt/mpc_thread.hpp).
struct WalkingSection {
  bool enabled{false};      ///< false: poise_rt only stands (no walking reference attached)
  /// A start is honoured only after this long in balancing [s], [0, 60]
  /// (the controller's first moments after the stand-up settle the robot).
  double min_balancing{0.5};
  /// The tick wants a plan but the newest one is older than this → the gait's
  /// stop (into balancing) [s], [2 · scheduler.period, 1]. Until then the tick
  /// keeps following the last valid plan.
  double max_plan_age{0.05};
  int cpu{-1};              ///< pin the MPC thread to this CPU; −1 = no affinity
  /// SCHED_FIFO priority of the MPC thread, below loop.priority (the tick
  /// preempts it), so that ordinary processes do not delay the plans; 0 = the
  /// default scheduler (no privileges needed).
  int priority{0};
  MpcSchedulerConfig scheduler;      ///< period = the MPC's rate (0.01 s: 100 Hz)
  LipmMpcConfig mpc;
  WalkingReferenceConfig reference;
};

/// One entry of a scripted command schedule (commands.schedule).
struct ScheduledCommand {
  double t{0.0};        ///< poise_rt's clock (tick × period since start) [s], ≥ 0, entries in order
  bool walk{true};      ///< true: walk at the velocity; false: stop into balancing
  WalkCommand command;  ///< vx, vy [m/s] (heading frame), wz [rad/s]
};

/// Walking commands from outside: UDP datagrams (walk_command_channel.hpp) and a script.
struct CommandsSection {
  std::string address{"127.0.0.1"};  ///< where the command channel listens (dotted quad)
  std::uint16_t port{0};             ///< its UDP port; 0 = no channel (script only)
  /// A walk whose last accepted datagram is older than this stops into
  /// balancing [s], (0, 10] (the script's commands do not age).
  double timeout{0.5};
  std::vector<ScheduledCommand> schedule;
};

struct RtConfig {
  std::string source_path;  ///< the file it was loaded from (absolute)
  RobotSection robot;
  BalanceControllerConfig controller;
  BusSection bus;
  SafetySection safety;
  LoopSection loop;
  WalkingSection walking;
  CommandsSection commands;
};

/// Loads and validates the file (also the nested C++ validate()s: controller,
/// bus, ankle geometry). Relative robot paths are resolved against the file's
/// directory; the URDF must exist. Throws std::invalid_argument with
/// "<file>: <dotted.path> = <value>: expected <what>". Not RT-safe.
RtConfig loadRtConfig(const std::string& path);
/// Same, from YAML text (`origin` names it in messages and resolves relative paths).
RtConfig parseRtConfig(const std::string& yaml_text, const std::string& origin);

// ---- the controller configuration alone (`poise export-config`, --config, a robot file's controller:) ----

/// Reads YAML text (a mapping of BalanceControllerConfig fields, any subset;
/// empty: none) over `config`: the keys given replace their values, a list
/// entry is read over the current entry at its index. `path` is the dotted
/// prefix of the mapping in messages ("" or e.g. "controller"). validate:
/// then config.validate(), its message given the file and the YAML path.
/// Throws std::invalid_argument "<origin>: <path.field> = <value>: expected
/// <what>" (`config` unchanged). Not RT-safe.
void readControllerConfig(const std::string& yaml_text, const std::string& origin, const std::string& path,
                          BalanceControllerConfig& config, bool validate = true);
/// The configurable fields of `config` as YAML (the keys readControllerConfig
/// reads; not actuator_names / ankle_geometry), in the field lists' order.
std::string writeControllerConfig(const BalanceControllerConfig& config);

/// One row of the configuration reference: a field of the field lists.
struct ConfigField {
  std::string path;           ///< dotted YAML path ("wbc.sole.toe"; list entries "wbc.ankles[].kind")
  std::string type;           ///< float, int, bool, str, mapping, list of …, or the enum's names
  std::string range;          ///< "[0, 1]", "> 0", "any", …
  std::string unit;           ///< SI unit ("" if none)
  std::string default_value;  ///< in YAML (flow style); "" for mappings and lists of mappings
  std::string doc;            ///< one line
};
/// Every field of a configuration's field lists, depth first, with `defaults`' values.
std::vector<ConfigField> configFields(const BalanceControllerConfig& defaults);
std::vector<ConfigField> configFields(const WalkingReferenceConfig& defaults);
std::vector<ConfigField> configFields(const LipmMpcConfig& defaults);
/// The `safety:` and `loop:` sections of a poise_rt file, with the C++ defaults (paths "safety.…", "loop.…").
std::vector<ConfigField> rtSectionFields();

}  // namespace rt
}  // namespace poise
