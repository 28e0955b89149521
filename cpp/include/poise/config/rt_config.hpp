// RtConfig — the one YAML file that `poise_rt` (the real-time executable) and
// `poise virtual-robot` (the MuJoCo robot that emulates the hardware) both
// read: the robot description, the balance controller, the bus and its motor
// map, the safety limits and the real-time loop. Loaded and validated once,
// before anything moves; every error names the file, the dotted YAML path of
// the field, its value and what was expected, e.g.
//
//   rt.yaml: bus.can.motors[3].can_id = 0: expected an integer in [1, 255]
//
// The sections: robot, controller (BalanceControllerConfig, the keys of `poise
// export-config`), bus, safety, loop, walking, commands. Each section is a
// struct below whose field list (`fields()`) declares its keys, ranges, units
// and docs once; the generated configuration reference (docs/reference/config.md)
// tabulates them. A missing key keeps the default; an unknown key is an error
// naming the valid ones.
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
  std::vector<std::string> contact_frames;  ///< left sole, right sole (frames of the URDF)
  std::map<std::string, double> armature;   ///< reflected rotor inertia by joint name [kg·m²]
  std::vector<std::string> actuator_names;      ///< bus / actuator order
  std::array<AnkleGeometry, 2> ankle_geometry;  ///< left, right

  /// The control model's options (armature, contact frames).
  RobotModelOptions modelOptions() const;

  template <class V>
  static void fields(V& v) {
    using C = RobotSection;
    v("urdf", &C::urdf_path, field::any(), "", "the control model's URDF (relative to the file); required, must exist");
    v("mjcf", &C::mjcf_path, field::any(), "", "the simulated robot's MJCF (only the virtual robot reads it); empty: none");
    v("contact_frames", &C::contact_frames, field::any(), "", "two frames of the URDF: the left and right sole");
    v("armature", &C::armature, field::any(), "kg·m²", "reflected rotor inertia by joint name, added to the mass matrix");
    v("actuator_names", &C::actuator_names, field::any(), "", "the actuators in bus order; required");
    v("ankle_geometry", &C::ankle_geometry, field::any(), "", "[left, right]: a parallel ankle's linkage (unused if serial)");
  }
};

enum class BusKind : std::uint8_t { kCanMit = 0, kEthercat };
inline field::EnumNames<BusKind> fieldEnumNames(BusKind) {
  static constexpr field::EnumName<BusKind> kNames[] = {{BusKind::kCanMit, "can_mit"}, {BusKind::kEthercat, "ethercat"}};
  return {kNames, 2};
}
enum class CanTransportKind : std::uint8_t { kUdp = 0, kSocketCan };
inline field::EnumNames<CanTransportKind> fieldEnumNames(CanTransportKind) {
  static constexpr field::EnumName<CanTransportKind> kNames[] = {{CanTransportKind::kUdp, "udp"},
                                                                 {CanTransportKind::kSocketCan, "socketcan"}};
  return {kNames, 2};
}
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

  template <class V>
  static void fields(V& v) {
    using C = BusSection;
    v("kind", &C::kind, field::any(), "", "the bus; required");
    v("can", &C::can, field::any(), "", "kind can_mit: the MIT-protocol CAN bus and its motor map");
    v("transport", &C::transport, field::any(), "", "kind can_mit: CAN over UDP, or the kernel's SocketCAN");
    v("can_udp", &C::can_udp, field::any(), "",
      "transport udp: the controller's end (the virtual robot binds remote_*, sends to local_*, so both ports ≠ 0)");
    v("socketcan", &C::socketcan, field::any(), "", "transport socketcan");
    v("ethercat", &C::ethercat, field::any(), "",
      "kind ethercat: the master binds bind_*, the slaves (the virtual robot) are at slave_*");
  }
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

  template <class V>
  static void fields(V& v) {
    using C = WalkingSection;
    v("enabled", &C::enabled, field::any(), "", "false: poise_rt only stands");
    v("min_balancing", &C::min_balancing, field::in(0.0, 60.0, "a time in [0, 60] s"), "s",
      "a start is honoured only after this long in balancing");
    v("max_plan_age", &C::max_plan_age, field::any(), "s",
      "the newest plan older than this: the gait's stop; in [2 × scheduler.period, 1]");
    v("cpu", &C::cpu, field::atLeast(-1, "−1 (no affinity) or a CPU index ≥ 0"), "", "pin the MPC thread to this CPU; −1: none");
    v("priority", &C::priority, field::in(0, 98, "0 (the default scheduler) or 1..98 (below loop.priority)"), "",
      "the MPC thread's SCHED_FIFO priority, below loop.priority; 0: the default scheduler");
    v("scheduler", &C::scheduler, field::any(), "", "the MPC scheduler (period: the MPC's rate)");
    v("mpc", &C::mpc, field::any(), "", "the footstep MPC (LipmMpcConfig, as `Footstep MPC` above)");
    v("reference", &C::reference, field::any(), "", "the walking references (WalkingReferenceConfig, as above)");
  }
};

/// One entry of a scripted command schedule (commands.schedule).
struct ScheduledCommand {
  double t{0.0};     ///< poise_rt's clock (tick × period since start) [s], ≥ 0, entries in order
  bool walk{true};   ///< true: walk at the velocity; false: stop into balancing
  double vx{0.0};    ///< forward [m/s], heading frame
  double vy{0.0};    ///< lateral [m/s], heading frame
  double wz{0.0};    ///< yaw rate [rad/s]

  WalkCommand command() const { return WalkCommand{vx, vy, wz}; }

  template <class V>
  static void fields(V& v) {
    using C = ScheduledCommand;
    v("t", &C::t, field::nonNegative("a time ≥ 0 s"), "s", "poise_rt's clock since its start; required, in order");
    v("walk", &C::walk, field::any(), "", "true: walk at the velocity; false: stop into balancing");
    v("vx", &C::vx, field::finite(), "m/s", "forward velocity, heading frame");
    v("vy", &C::vy, field::finite(), "m/s", "lateral velocity, heading frame");
    v("wz", &C::wz, field::finite(), "rad/s", "yaw rate");
  }
};

/// Walking commands from outside: UDP datagrams (walk_command_channel.hpp) and a script.
struct CommandsSection {
  std::string address{"127.0.0.1"};  ///< where the command channel listens (dotted quad)
  std::uint16_t port{0};             ///< its UDP port; 0 = no channel (script only)
  /// A walk whose last accepted datagram is older than this stops into
  /// balancing [s], (0, 10] (the script's commands do not age).
  double timeout{0.5};
  std::vector<ScheduledCommand> schedule;

  template <class V>
  static void fields(V& v) {
    using C = CommandsSection;
    v("address", &C::address, field::any(), "", "where the UDP command channel listens, a dotted quad");
    v("port", &C::port, field::any(), "", "its port; 0: no channel (the script only)");
    v("timeout", &C::timeout, field::inOpenLow(0.0, 10.0, "a time in (0, 10] s"), "s",
      "a walk whose last datagram is older than this stops into balancing (the script's commands do not age)");
    v("schedule", &C::schedule, field::any(), "", "a scripted schedule for unattended runs");
  }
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

  template <class V>
  static void fields(V& v) {
    using C = RtConfig;
    v("robot", &C::robot, field::any(), "", "the robot description; required");
    v("controller", &C::controller, field::any(), "", "the balance controller (BalanceControllerConfig, as `Controller` above)");
    v("bus", &C::bus, field::any(), "", "the bus and its motor map; required");
    v("safety", &C::safety, field::any(), "", "the limits that send the robot to damping");
    v("loop", &C::loop, field::any(), "", "the real-time loop and its lifecycle");
    v("walking", &C::walking, field::any(), "", "walking on poise_rt");
    v("commands", &C::commands, field::any(), "", "walking commands from outside");
  }
};

/// Loads and validates the file (also the nested C++ validate()s: controller,
/// bus, ankle geometry). Relative robot paths are resolved against the file's
/// directory; the URDF must exist. Throws std::invalid_argument with
/// "<file>: <dotted.path> = <value>: expected <what>". Not RT-safe.
RtConfig loadRtConfig(const std::string& path);
/// Same, from YAML text (`origin` names it in messages and resolves relative paths).
RtConfig parseRtConfig(const std::string& yaml_text, const std::string& origin);

/// Every key of `config` as YAML, in the field lists' order (what loadRtConfig
/// reads back to the same configuration); robot.urdf and robot.mjcf relative to
/// the directory of config.source_path (if set). Not RT-safe.
std::string writeRtConfig(const RtConfig& config);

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
/// Every field of a poise_rt file but the controller's, walking.mpc's and
/// walking.reference's (their own tables), with the C++ defaults; paths "robot.…", "bus.…", ….
std::vector<ConfigField> rtSectionFields();

}  // namespace rt
}  // namespace poise
