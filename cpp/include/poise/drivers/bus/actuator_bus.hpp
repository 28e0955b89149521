// ActuatorBus — the one interface between the real-time loop and a robot's
// field bus (CAN MIT-mode motors, EtherCAT-style CiA 402 drives, ...), so that
// adding a bus never touches the controller. It works in ACTUATOR space
// (robot_io.hpp: crank angles, motor torques in actuator order); each
// implementation maps to its devices' own coordinates through a per-actuator
// ActuatorChannel (direction, zero offset, torque limit).
//
// Lifecycle: construct with a configuration (validated: std::invalid_argument
// naming the field, the value and what was expected) → open() (configure
// time: sockets, enabling; may throw std::runtime_error) → per tick
// read() then write() from ONE thread — RT-safe: no allocation, no exception,
// no blocking beyond the configured read timeout → close().
//
// Safety contract of write(): the command that reaches a device is never NaN
// and its feed-forward torque is within ±torque_limit (actuator space). A
// non-finite entry of an actuator's command (torque, position, velocity, kp or
// kd) makes that actuator's command a DAMPING command (kp = 0, kd =
// damping_kd, velocity 0, torque 0), counted in nan_commands. A command
// of the wrong size sends damping to every actuator.
//
// SensorFrame::fault_bits layout (set by read(), latched per device until it
// reports no fault again):
//   bit i (i < kMaxActuators)  actuator i reports a fault (MIT error byte ≠ 0,
//                              CiA 402 Fault / Fault reaction / error code ≠ 0)
//   bit 24  IMU: fault or no finite reading
//   bit 25  left foot F/T: fault or no finite reading
//   bit 26  right foot F/T: fault or no finite reading
#pragma once

#include <cstdint>
#include <string>

#include "poise/common/fields.hpp"
#include "poise/common/robot_io.hpp"

namespace poise {
namespace bus {

constexpr int kMaxActuators = 24;

namespace fault_bits {
constexpr std::uint32_t actuator(int i) { return 1u << i; }
constexpr std::uint32_t kImu = 1u << 24;
constexpr std::uint32_t kLeftFoot = 1u << 25;
constexpr std::uint32_t kRightFoot = 1u << 26;
constexpr std::uint32_t kActuatorMask = (1u << kMaxActuators) - 1u;
}  // namespace fault_bits

/// Outcome of read(). Never thrown.
enum class BusReadStatus : std::uint8_t {
  kOk = 0,        ///< every device answered this tick; the frame is fresh
  kPartial,       ///< some devices answered; the others keep their last values (counted)
  kNoData,        ///< nothing valid arrived before the timeout; the frame keeps its last values
  kSizeMismatch,  ///< frame.encoder_* not sized to numActuators(); nothing written
  kNotOpen,
};

/// Outcome of write(). Never thrown.
enum class BusWriteStatus : std::uint8_t {
  kOk = 0,
  kSanitized,     ///< sent, after replacing a non-finite command by damping or clamping a value
  kSizeMismatch,  ///< the command had the wrong size: damping was sent to every actuator
  kSendFailed,    ///< the transport refused the frame(s) (OS queue full or error)
  kNotOpen,
};

const char* to_string(BusReadStatus s) noexcept;
const char* to_string(BusWriteStatus s) noexcept;

/// Bus-level counters, monotonic since open(). Transport counters (datagrams,
/// per-reason malformed input) stay in the transport; these count what the
/// bus saw per tick.
struct BusCounters {
  std::uint64_t reads{0};
  std::uint64_t writes{0};
  std::uint64_t read_ok{0};             ///< reads that returned kOk
  std::uint64_t read_no_data{0};        ///< reads that returned kNoData (timeout)
  std::uint64_t actuator_missing{0};    ///< per actuator and tick: no reply/feedback this tick
  std::uint64_t sensor_missing{0};      ///< per sensor frame (CAN) / slave (EtherCAT) and tick
  std::uint64_t malformed{0};           ///< frames/replies that did not decode
  std::uint64_t stale{0};               ///< old or repeated sensor samples, stale frame indices
  std::uint64_t lost{0};                ///< sensor samples known lost (sequence gaps)
  std::uint64_t duplicate{0};           ///< a second reply of one motor within one tick
  std::uint64_t foreign{0};             ///< frames for no configured device
  std::uint64_t wrong_wkc{0};           ///< EtherCAT: working counter ≠ expected
  std::uint64_t nan_commands{0};        ///< per actuator: non-finite input → damping
  std::uint64_t clamped_commands{0};    ///< per actuator: a value clamped (torque limit, range)
  std::uint64_t send_failed{0};
  std::uint64_t fault_reports{0};       ///< per read: devices reporting a fault
};

/// Per-actuator mapping between actuator space and the device's own
/// coordinates, plus the limits the bus enforces. Device = motor:
///   θ_actuator = direction · (q_motor − zero_offset),   θ̇ = direction · q̇_motor,
///   τ_actuator = direction · τ_motor.
struct ActuatorChannel {
  double direction{1.0};     ///< +1 or −1
  double zero_offset{0.0};   ///< motor angle at actuator angle 0 [rad]
  double torque_limit{10.0}; ///< |feed-forward torque| bound, actuator space [N·m], > 0
  double damping_kd{1.0};    ///< kd of the damping command [N·m·s/rad], ≥ 0

  /// Throws std::invalid_argument "<owner>.direction = 0.5: expected +1 or −1"
  /// etc. (direction ±1; zero_offset finite; torque_limit finite > 0;
  /// damping_kd finite ≥ 0). Not RT-safe.
  void validate(const std::string& owner) const;

  template <class V>
  static void fields(V& v) {
    using C = ActuatorChannel;
    v("direction", &C::direction, field::in(-1.0, 1.0, "+1 or −1"), "", "+1 or −1: the motor's sense against the actuator's");
    v("zero_offset", &C::zero_offset, field::finite("a finite angle"), "rad", "the motor angle at actuator angle 0");
    v("torque_limit", &C::torque_limit, field::positive("a torque > 0 N·m"), "N·m",
      "|feed-forward torque| bound, actuator space");
    v("damping_kd", &C::damping_kd, field::nonNegative("a damping ≥ 0 N·m·s/rad"), "N·m·s/rad",
      "kd of the damping command");
  }

  double toActuatorPosition(double q_motor) const noexcept { return direction * (q_motor - zero_offset); }
  double toActuatorVelocity(double qd_motor) const noexcept { return direction * qd_motor; }
  double toActuatorTorque(double tau_motor) const noexcept { return direction * tau_motor; }
  double toMotorPosition(double theta) const noexcept { return direction * theta + zero_offset; }
};

/// One actuator's set-point (either space): τ = kp·(position − q) + kd·(velocity − q̇) + torque.
struct Setpoint {
  double position{0.0};  ///< [rad]
  double velocity{0.0};  ///< [rad/s]
  double kp{0.0};        ///< [N·m/rad]
  double kd{0.0};        ///< [N·m·s/rad]
  double torque{0.0};    ///< [N·m]
};

/// What sanitizing changed.
enum class SetpointFix : std::uint8_t { kNone = 0, kClamped, kDamping };

/// Actuator i of `cmd` → a safe MOTOR-space set-point: damping if any entry
/// is non-finite; torque clamped to ±torque_limit; negative gains to 0.
/// `cmd` must have at least i + 1 entries in every vector. RT-safe.
SetpointFix motorSetpoint(const ActuatorChannel& ch, const ActuatorCommand& cmd, int i, Setpoint& out) noexcept;
/// The damping set-point in motor space. RT-safe.
Setpoint dampingSetpoint(const ActuatorChannel& ch) noexcept;
/// A device-side MOTOR-space set-point → actuator space (emulators). RT-safe.
Setpoint toActuatorSetpoint(const ActuatorChannel& ch, const Setpoint& motor) noexcept;
/// True if every vector of `cmd` has n entries. RT-safe.
bool commandSized(const ActuatorCommand& cmd, int n) noexcept;

class ActuatorBus {
 public:
  virtual ~ActuatorBus() = default;
  ActuatorBus() = default;
  ActuatorBus(const ActuatorBus&) = delete;
  ActuatorBus& operator=(const ActuatorBus&) = delete;

  /// Brings the bus up (sockets, device enable requests). Throws
  /// std::runtime_error naming the config field on failure. Not RT-safe.
  virtual void open() = 0;
  /// Fills `frame` (sized with frame.resize(numActuators()) beforehand) with
  /// what arrived this tick, waiting at most the configured read timeout.
  /// Sets frame.sequence (+1 per call), frame.time [s since open()] and
  /// frame.fault_bits. RT-safe.
  virtual BusReadStatus read(SensorFrame& frame) noexcept = 0;
  /// Sends one command to every actuator (see the safety contract). RT-safe.
  virtual BusWriteStatus write(const ActuatorCommand& command) noexcept = 0;
  /// Asks the devices to stop applying torque and releases the bus.
  /// Idempotent. Not RT-safe.
  virtual void close() noexcept = 0;
  virtual bool isOpen() const noexcept = 0;
  virtual int numActuators() const noexcept = 0;
  /// Short name for logs ("can_mit", "ethercat"). RT-safe.
  virtual const char* name() const noexcept = 0;
  /// Every device is enabled and applies the commands it receives (EtherCAT:
  /// every drive in Operation enabled; buses without an enable handshake:
  /// true once open). The loop waits for it before commanding torque. RT-safe.
  virtual bool devicesEnabled() const noexcept { return isOpen(); }

  const BusCounters& counters() const noexcept { return counters_; }
  /// Actuators (bit i) and sensors (bits 24–26) that did not answer in the
  /// last read(). RT-safe.
  std::uint32_t lastMissing() const noexcept { return last_missing_; }

 protected:
  /// For write(): actuator i's safe MOTOR-space set-point — damping if the
  /// command is mis-sized (`sized` false, not counted) or non-finite (counted
  /// in nan_commands), else motorSetpoint() (a fix counted in
  /// clamped_commands). Returns what was fixed. RT-safe.
  SetpointFix safeSetpoint(const ActuatorChannel& ch, const ActuatorCommand& cmd, bool sized, int i,
                           Setpoint& out) noexcept;

  BusCounters counters_;
  std::uint32_t last_missing_{0};
};

}  // namespace bus
}  // namespace poise
