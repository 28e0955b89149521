// VirtualRobot — the MuJoCo robot (MujocoRobot) behind the REAL bus
// protocols: one device-side emulator (CAN MIT motors + sensor frames over
// CAN-over-UDP, or EtherCAT-style CiA 402 drives + sensor slaves over UDP)
// that a controller's CanMitBus / EthercatBus talks to exactly as to the
// hardware, with seeded fault injection on the link and on the devices.
// The same RtConfig (rt_config.hpp) drives both ends.
//
// Timing. The robot waits in its nominal stance (MujocoRobot::reset), time
// frozen, until the devices act on a first command (CAN: the first MIT
// command; EtherCAT: the first frame after which every drive is in Operation
// enabled — frames before that are answered without stepping). Then:
//   kLockstep  exactly one physics step per control tick, replies deferred:
//              receive the tick's commands → step → device states from the new
//              MuJoCo state → replies + sensor sample. The controller thus
//              reads the post-step state of the command it sent, the timing of
//              ClosedLoopSimulation (readSensors → command → step → readSensors).
//              CAN: a tick's command set is complete when every motor has been
//              commanded since the last step; if a frame is lost, the step
//              happens when a motor is commanded a second time (the controller
//              moved on; that command opens the next set) or set_timeout_us
//              after the set's first command, whichever comes first; a motor
//              without a command keeps its last set-point. EtherCAT: one LRW
//              frame = one step.
//   kRealtime  one physics step per model timestep (e.g. 1 kHz) on absolute
//              CLOCK_MONOTONIC deadlines; between steps the devices answer
//              every frame at once with the latest state and hold the latest
//              set-points (as hardware does).
// Per step: each actuator's torque is its device's law (PD + feed-forward of
// the last set-point received, 0 if the drive is not enabled / not in motor
// mode / faulted) on the present encoder state, applied as MuJoCo torque;
// the IMU and foot F/T samples come from MujocoRobot::readSensors.
//
// Model / Data: options are validated and everything (MuJoCo model, sockets,
// fault workspaces) is built at construction; run() allocates nothing per
// step and throws nothing. One thread calls run(); stop() may be called from
// any thread (or a signal handler: it only stores an atomic flag).
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "poise/common/robot_io.hpp"
#include "poise/emulation/link_faults.hpp"
#include "poise/config/rt_config.hpp"
#include "poise/sim/fall_detection.hpp"
#include "poise/sim/mujoco_robot.hpp"

namespace poise {
namespace sim {

enum class VirtualRobotMode : std::uint8_t { kLockstep = 0, kRealtime };
const char* to_string(VirtualRobotMode m) noexcept;

enum class DeviceFaultKind : std::uint8_t {
  kMotorFault = 0,  ///< actuator `index` reports a fault (MIT error byte / CiA 402 Fault) and applies no torque
  kSensorStop,      ///< every sensor stream stops (CAN: no sensor frames; EtherCAT: counters freeze)
  kSensorInvalid,   ///< sensor `index` (0 IMU, 1 left F/T, 2 right F/T) has no finite reading (NaN → INVALID on the wire)
};
const char* to_string(DeviceFaultKind k) noexcept;

/// A device fault scheduled on the robot's clock (sim time since the first command).
struct DeviceFault {
  DeviceFaultKind kind{DeviceFaultKind::kMotorFault};
  int index{0};              ///< actuator (bus order) or sensor (see the kind); ignored for kSensorStop
  double start{0.0};         ///< [s] ≥ 0
  double duration{std::numeric_limits<double>::infinity()};  ///< [s] > 0 (inf: until the end)
  /// kMotorFault: CiA 402 error code (EtherCAT, 0x603F) ≠ 0; its low byte (or 1
  /// if that is 0) is the MIT error byte (CAN).
  std::uint16_t code{0x2310};
};

/// Fault injection, deterministic from `seed`. Link faults act from the
/// first physics step (bring-up — motor mode, drive enabling — is fault-free,
/// so a run's faults do not depend on how long bring-up took).
struct FaultOptions {
  std::uint64_t seed{1};
  faults::LinkFaultRates to_robot;       ///< controller → robot (per CAN frame / EtherCAT frame)
  faults::LinkFaultRates to_controller;  ///< robot → controller (per CAN-over-UDP datagram / EtherCAT frame)
  std::vector<DeviceFault> device_faults;

  /// Throws std::invalid_argument naming the field ("FaultOptions.device_faults[1].index (= 30): ...").
  void validate(int num_actuators) const;
};

struct VirtualRobotOptions {
  MujocoRobotOptions robot;  ///< the simulated robot (xml required)
  /// Bus kind, motor/drive map, addresses (the CONTROLLER's view, rt_config.hpp):
  /// CAN: this robot binds can_udp.remote_port (0: an ephemeral port, see
  /// VirtualRobot::port()) and sends to can_udp.local_address:local_port
  /// (≠ 0; "0.0.0.0" is sent to as 127.0.0.1); transport must be udp.
  /// EtherCAT: this robot binds ethercat.slave_port (0: ephemeral) and answers
  /// every frame's sender.
  rt::BusSection bus;
  /// MJCF actuator name of each bus actuator (bus order); empty = the MJCF's order.
  std::vector<std::string> actuator_names;
  VirtualRobotMode mode{VirtualRobotMode::kRealtime};
  FaultOptions faults;
  std::vector<Push> pushes;      ///< on the pelvis, by sim time
  FallCriteria fall;
  bool stop_on_fall{true};       ///< run() returns at the first fall
  double duration{0.0};          ///< [s] sim time after the first command; 0 = until stop()
  std::string bind_address{"127.0.0.1"};  ///< whatever the config says (a virtual robot is local)
  std::uint32_t set_timeout_us{300};   ///< CAN lockstep: step an incomplete set after this [µs], 1..100000
  std::uint32_t poll_timeout_us{2000}; ///< longest wait before run() looks at stop() again [µs], 1..1000000
  /// Ground truth for evaluation: the true CoM is recorded every this many
  /// sim seconds [s], [0.001, 10] (VirtualRobotSummary::com_trajectory) ...
  double trajectory_period{0.1};
  /// ... into this many preallocated samples, [0, 10⁷] (0: none; when full, recording stops).
  std::size_t trajectory_capacity{36000};

  /// Throws std::invalid_argument naming the field, the value and what was
  /// expected (the bus configs are validated by their emulators). Not RT-safe.
  void validate() const;

  /// The virtual robot of an RtConfig (the same YAML as poise_rt): robot.xml
  /// read from config.robot.mjcf_path, bus = config.bus, actuator_names =
  /// config.robot.actuator_names; everything else default. Throws
  /// std::invalid_argument "robot.mjcf_path (= '...'): ..." if there is no
  /// readable MJCF. Not RT-safe.
  static VirtualRobotOptions fromConfig(const rt::RtConfig& config, VirtualRobotMode mode = VirtualRobotMode::kRealtime);
};

/// Monotonic counters of one VirtualRobot.
struct VirtualRobotCounters {
  std::uint64_t steps{0};             ///< physics steps
  std::uint64_t commands{0};          ///< CAN: MIT commands decoded; EtherCAT: frames processed
  std::uint64_t sets_complete{0};     ///< lockstep steps on a complete command set (EtherCAT: every frame)
  std::uint64_t sets_repeated{0};     ///< CAN lockstep: steps because a motor was commanded twice
  std::uint64_t sets_timed_out{0};    ///< CAN lockstep: steps after set_timeout_us
  std::uint64_t frames_received{0};   ///< CAN: CAN frames taken; EtherCAT: frames received (accepted or not)
  // input rejected by the robot's end (its transport / decoders)
  std::uint64_t rejected{0};          ///< sum of the reasons below
  std::uint64_t malformed{0};         ///< CAN: bad datagrams (truncated, op code, FD, length, id, trailing) + undecodable MIT frames; EtherCAT: malformed + wrong type
  std::uint64_t oversized{0};
  std::uint64_t wrong_version{0};     ///< CAN-over-UDP version ≠ 2 (EtherCAT: 0)
  std::uint64_t out_of_sequence{0};   ///< CAN: stale/duplicate datagram seq; EtherCAT: frame index repeats or goes back
  std::uint64_t lost{0};              ///< CAN: datagrams known lost (seq gaps)
  std::uint64_t send_failed{0};
  std::uint64_t non_finite_torques{0};  ///< device torques that were not finite (applied as 0)
  std::uint64_t overruns{0};          ///< realtime: deadlines missed by more than one period
  // injected faults
  faults::LinkFaultCounters to_robot, to_controller;
  std::uint64_t motor_fault_ticks{0};    ///< steps × actuators with an injected motor fault
  std::uint64_t sensor_stop_ticks{0};    ///< steps with the sensor streams stopped
  std::uint64_t sensor_invalid_ticks{0}; ///< steps × sensors sending NaN
  std::uint64_t device_faults_started{0};  ///< scheduled device faults that became active
  std::uint64_t faultsInjected() const noexcept {
    return to_robot.injected() + to_controller.injected() + motor_fault_ticks + sensor_stop_ticks + sensor_invalid_ticks;
  }
};

/// One ground-truth sample: the true CoM (the floating body's subtree), world frame.
struct TrajectorySample {
  double t{0.0};          ///< sim time [s]
  double monotonic{0.0};  ///< CLOCK_MONOTONIC [s] (to line up with poise_rt's states_monotonic_s)
  Vec3 com{Vec3::Zero()}; ///< [m]
};

struct VirtualRobotSummary {
  bool fell{false};
  std::string fall_reason;       ///< "" if it did not fall
  double fall_time{-1.0};        ///< [s] sim time of the fall (−1: none)
  double fall_monotonic{-1.0};   ///< [s] CLOCK_MONOTONIC at the fall (−1: none), to line up with poise_rt
  bool stopped{false};           ///< ended by stop()
  std::uint64_t steps{0};
  double sim_time{0.0};          ///< [s]
  double wall_time{0.0};         ///< [s] of run()
  double max_abs_torque{0.0};    ///< largest |τ| applied to MuJoCo [N·m]
  VirtualRobotCounters counters;
  std::vector<TrajectorySample> com_trajectory;  ///< every trajectory_period from the first step
};

class VirtualRobot {
 public:
  /// Validates the options, compiles the MJCF, maps bus actuators to MJCF
  /// actuators, builds the emulator and the fault injectors and binds the
  /// socket (std::invalid_argument for bad options, std::runtime_error for a
  /// socket error). Resets to the nominal stance. Not RT-safe.
  explicit VirtualRobot(VirtualRobotOptions options);
  ~VirtualRobot();
  VirtualRobot(const VirtualRobot&) = delete;
  VirtualRobot& operator=(const VirtualRobot&) = delete;

  /// The UDP port this robot listens on (the ephemeral one if configured 0).
  std::uint16_t port() const;
  int numActuators() const noexcept { return n_; }
  const VirtualRobotOptions& options() const noexcept { return options_; }

  /// Serves the bus and steps the robot until duration, a fall (stop_on_fall)
  /// or stop(). Call from one thread, once at a time; a second run()
  /// continues from the present state. No allocation per step.
  VirtualRobotSummary run();
  /// Ends run() within poll_timeout_us. Thread- and signal-safe. A stop()
  /// before run() makes the next run() return at once.
  void stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  bool running() const noexcept { return running_.load(std::memory_order_relaxed); }
  /// Physics steps so far (any thread). RT-safe.
  std::uint64_t steps() const noexcept { return steps_.load(std::memory_order_relaxed); }
  /// A copy of the counters: from the run() thread, or while run() is not running.
  VirtualRobotCounters counters() const;

  /// The simulated robot (ground truth for evaluation); touch it only while run() is not running.
  MujocoRobot& robot() noexcept { return *robot_; }
  const MujocoRobot& robot() const noexcept { return *robot_; }

  class Device;  // the bus end (CAN or EtherCAT), private to the implementation

 private:
  void stepPhysics() noexcept;         // one step: device torques → MuJoCo → device states
  void applyDeviceFaults(double t) noexcept;
  void publishState() noexcept;        // the MuJoCo state → the devices
  bool finished() const noexcept;      // duration reached or fallen (stop_on_fall)
  void runLockstep() noexcept;
  void runRealtime() noexcept;

  VirtualRobotOptions options_;
  std::unique_ptr<MujocoRobot> robot_;
  std::unique_ptr<Device> device_;
  int n_{0};
  std::vector<int> mj_index_;          // bus actuator i → MJCF actuator
  int pelvis_{-1};
  SensorFrame frame_;                  // MJCF order; the state after the last step
  ActuatorCommand command_;            // MJCF order; pure torque
  std::uint32_t invalid_sensors_{0};   // bit k: sensor k sends NaN this step
  std::vector<std::uint8_t> fault_active_;  // per device fault
  const char* fall_reason_{nullptr};
  double fall_time_{-1.0};
  double fall_monotonic_{-1.0};
  double max_abs_torque_{0.0};
  std::vector<TrajectorySample> trajectory_;  // reserved at construction
  double next_sample_{0.0};                   // sim time of the next trajectory sample [s]
  VirtualRobotCounters counters_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> steps_{0};
};

}  // namespace sim
}  // namespace poise
