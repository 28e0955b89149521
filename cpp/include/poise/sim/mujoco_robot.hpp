// MujocoRobot — the simulated robot behind the SensorFrame / ActuatorCommand
// contract (poise/common/robot_io.hpp), stepped from C++ so that a closed loop
// (controller + physics at 1 kHz) runs far faster than real time.
//
// Model / Data: the mjModel is compiled once from an XML string at
// construction (configure time, may throw); the mjData is this instance's
// workspace. Per-tick entry points (readSensors, applyCommand, step) are
// RT-safe: no heap allocation, no exceptions.
//
// One tick:  readSensors(frame) → controller → applyCommand(cmd) → step().
//
// Sensor timing. step() runs MuJoCo's split step (mj_step2 with the command,
// then mj_step1 on the new state), so after step():
//   * encoders and gyro (position/velocity sensors) are those of the new state;
//   * accelerometer and foot F/T (acceleration/force sensors) are those of the
//     interval just simulated (computed with the command that was applied) —
//     the best causal value: the new interval's forces depend on the next command.
// With several physics steps per tick, the IMU and the F/T report their mean over the tick's steps,
// as a real sensor's anti-aliasing filter and decimation do: a sample of the last step alone aliases
// the stiff transmissions' and the contacts' sub-millisecond ringing into the 1 kHz frame.
//
// Robot contract read from the MJCF (poise's robot files build it: python/poise/robots):
//   actuators: joint-transmission motors (order = MJCF order = actuator order);
//   per actuator joint J: jointpos sensor enc_pos_J, jointvel sensor enc_vel_J;
//   site `imu` with sensors imu_gyro (gyro) and imu_accel (accelerometer);
//   sites left_ft / right_ft with sensors {left,right}_ft_force / _torque;
//   geoms floor, left_sole_geom, right_sole_geom; the ankles' roll and pitch joints
//   (MujocoRobotOptions::ankle_joints); optionally a keyframe `stance`, the nominal pose, and a
//   numeric `poise_substeps`, the physics steps per tick (stiff transmissions).
#pragma once

#include "poise/common/robot_io.hpp"
#include "poise/common/types.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

struct mjModel_;
struct mjData_;

namespace poise::sim {

/// Configuration of a MujocoRobot. validate() throws std::invalid_argument
/// naming the field, its value and the valid range.
struct MujocoRobotOptions {
  std::string xml;                 ///< MJCF text (required, non-empty)
  double timestep{0.0};            ///< [s] override; 0 = keep the XML's (e.g. 1 ms). Valid: 0 or (0, 0.1]
  // Additive Gaussian sensor noise (std dev, ≥ 0), drawn from std::mt19937_64(seed).
  double gyro_noise{0.0};          ///< [rad/s]
  double accel_noise{0.0};         ///< [m/s²]
  double encoder_position_noise{0.0};  ///< [rad]
  double encoder_velocity_noise{0.0};  ///< [rad/s]
  double ft_force_noise{0.0};      ///< [N]
  double ft_torque_noise{0.0};     ///< [N·m]
  std::uint64_t seed{0};
  /// Sensor-to-command latency [ticks]: the command given at tick k acts from
  /// tick k + latency_ticks (held until replaced). Valid: [0, 1000].
  int latency_ticks{0};
  /// Sliding friction of the two sole geoms (they get contact priority over
  /// the floor, so this value is the contact's). Unset = the XML's. Valid: (0, 10].
  std::optional<double> foot_friction;
  /// The ankles' joints [left roll, left pitch, right roll, right pitch] (ground truth of the ankle angles);
  /// an empty name means "<side>_ankle_roll" / "<side>_ankle_pitch".
  std::array<std::string, 4> ankle_joints{};
  ActuatorDrive drive{ActuatorDrive::kTorque};
  /// kPosition: the servos' gains per actuator [N·m/rad], [N·m·s/rad] (size numActuators(), finite, ≥ 0;
  /// checked at construction). The servo's torque stays within ctrlrange.
  VecX servo_kp, servo_kd;

  void validate() const;
};

/// What touches what (evaluation: "did it fall?").
struct ContactSummary {
  int num_contacts{0};            ///< all active contacts
  int num_floor_contacts{0};      ///< contacts involving the floor geom
  bool left_sole_on_floor{false};
  bool right_sole_on_floor{false};
  bool non_foot_floor_contact{false};  ///< any geom other than the soles touches the floor
  int first_non_foot_geom{-1};    ///< geom id of the first such contact (-1: none)
};

struct MujocoRobotCounters {
  std::uint64_t steps{0};               ///< mj_step equivalents since construction / reset
  std::uint64_t commands{0};            ///< applyCommand calls since construction / reset
  std::uint64_t non_finite_components{0};  ///< command components that were NaN/Inf (replaced by 0)
  std::uint64_t clamped_components{0};  ///< actuator torques clamped to ctrlrange
  std::uint64_t sensor_frames{0};       ///< readSensors calls
  int latency_ticks{0};                 ///< configured latency
  int latency_buffer_slots{0};          ///< ring-buffer size (latency_ticks + 1)
  int latency_buffer_filled{0};         ///< slots holding a received command (≤ slots)
  bool command_due{false};              ///< the first command has passed the latency: it acts now
};

class MujocoRobot {
 public:
  /// Compiles the model (throws std::runtime_error with MuJoCo's message on a
  /// bad XML, std::invalid_argument on bad options or a missing name), makes
  /// the data, resolves every name and resets to the nominal configuration.
  explicit MujocoRobot(MujocoRobotOptions options);
  ~MujocoRobot();
  MujocoRobot(const MujocoRobot&) = delete;
  MujocoRobot& operator=(const MujocoRobot&) = delete;

  // ---- description ----------------------------------------------------------
  int numActuators() const { return nu_; }
  const std::vector<std::string>& actuatorNames() const { return actuator_names_; }
  /// [lo, hi] per actuator [N·m] (±inf where the MJCF sets no ctrlrange).
  const VecX& ctrlLower() const { return ctrl_lo_; }
  const VecX& ctrlUpper() const { return ctrl_hi_; }
  /// The tick [s]: one step() = `substeps` physics steps of the model's timestep, the command and the
  /// servos re-evaluated at each (the MJCF's <numeric name="poise_substeps">, 1 without it).
  double timestep() const;
  int substeps() const { return substeps_; }
  int nq() const;
  int nv() const;
  double totalMass() const;          ///< mass of the floating body's subtree [kg]
  double soleMass() const;           ///< left + right sole bodies [kg] (below the F/T sensors)
  const MujocoRobotOptions& options() const { return options_; }
  int bodyId(const std::string& name) const;  ///< throws std::invalid_argument if absent
  int baseBodyId() const { return root_body_; }  ///< the floating body (the robot's base)
  /// Diagonal of the joint-space inertia at each actuator's joint [kg·m²] (rotor armature included) at the
  /// current configuration. Not RT-safe (allocates the result).
  VecX actuatorJointInertia() const;

  // ---- lifecycle --------------------------------------------------------------
  /// Back to the MJCF's nominal configuration (its keyframe `stance` if it has one, else qpos0: the robot
  /// stands, soles on z = 0), or to `qpos` (size nq) if given; zero velocity, zero controls, no
  /// external force, clears the latency buffer, the counters and the noise
  /// generator (re-seeded), then mj_forward. Not RT-safe.
  void reset(const VecX* qpos = nullptr);

  // ---- per tick (RT-safe: no allocation, no throw) --------------------------
  /// Fills `out` (resized on first use if its size is wrong — size it once with
  /// out.resize(numActuators()) to stay allocation-free). sequence++, time,
  /// IMU, encoders (actuator order), F/T in the poise convention, + noise.
  void readSensors(SensorFrame& out);
  /// τ_i = torque_i + kp_i (position_i − q_i) + kd_i (velocity_i − v_i) (ActuatorDrive::kTorque) or
  /// servo_kp_i (position_i − q_i) + servo_kd_i (velocity_i − v_i) (kPosition), clamped to
  /// ctrlrange; non-finite components → 0 (counted; kPosition: a non-finite position holds the joint where
  /// it is). kPosition before the first command: the servos are off (τ = 0). With latency L the command
  /// enters a ring buffer and acts from tick k + L; the PD is evaluated on the
  /// state at the tick it acts (as a drive does). Wrong-sized vectors are ignored
  /// (counted as non-finite for every actuator) — size with cmd.resize(numActuators()).
  void applyCommand(const ActuatorCommand& cmd);
  /// n physics steps (n ticks at the model timestep); each re-evaluates the
  /// command due at that tick. n ≤ 0: no-op.
  void step(int n = 1);
  /// Applied at the body's origin (world frame), persists until changed or reset.
  void applyExternalForce(int body_id, const Vec3& force_world, const Vec3& torque_world);
  void applyExternalForce(const std::string& body, const Vec3& force_world, const Vec3& torque_world);

  /// Benchmark helper: `ticks` × (readSensors, applyCommand(command), step()).
  /// Returns the wall-clock seconds spent.
  double runOpenLoop(int ticks, const ActuatorCommand& command);

  // ---- ground truth (evaluation only — never feed it to the controller) -----
  double time() const;
  Vec3 basePosition() const;               ///< floating body origin, world [m]
  Eigen::Vector4d baseQuaternion() const;  ///< (w, x, y, z), body → world
  Mat3 baseRotation() const;               ///< R_world_base
  Vec3 baseLinearVelocity() const;         ///< of the body origin, world frame [m/s]
  Vec3 baseAngularVelocityWorld() const;   ///< world frame [rad/s]
  Vec3 baseAngularVelocityBody() const;    ///< body frame [rad/s] (what an ideal gyro reads)
  Vec3 comPosition() const;                ///< subtree CoM of the floating body, world [m]
  Vec3 comVelocity();                      ///< its velocity, world [m/s] (runs mj_subtreeVel)
  Eigen::Map<const VecX> qpos() const;
  Eigen::Map<const VecX> qvel() const;
  void setState(const VecX& qpos, const VecX& qvel);  ///< then mj_forward; throws on sizes
  /// Origin of the sole body (side 0 = left, 1 = right), world [m]: the control
  /// model's sole frame (on the sole's bottom plane, below the ankle).
  Vec3 solePosition(int side) const;
  /// Truth ankle angles [roll, pitch] of side 0 = left, 1 = right [rad].
  Vec2 ankleAngles(int side) const;
  /// Actuator torques written to MuJoCo (after latency, PD, clamp) for the
  /// current tick: updated by applyCommand and at the end of step() (the command
  /// due at the new tick, PD on the new state); each physics step re-evaluates it first.
  Eigen::Map<const VecX> appliedControl() const;
  ContactSummary contacts() const;
  MujocoRobotCounters counters() const;  ///< RT-safe (a copy)

  /// Raw MuJoCo access (tests, tools). The model is owned by this instance.
  const mjModel_* model() const { return model_; }
  mjData_* data() { return data_; }

 private:
  struct Slot {  // one command in the latency ring buffer (sanitised)
    VecX torque, position, velocity, kp, kd;
    bool received{false};  // a command was written here (kPosition: the servos are on)
  };
  void resolveNames();
  void computeControl();  // due slot + current state → data->ctrl
  int sensorAdr(const std::string& name, int expected_type, int dim) const;

  MujocoRobotOptions options_;
  mjModel_* model_{nullptr};
  mjData_* data_{nullptr};
  int nu_{0};
  int substeps_{1};
  std::vector<std::string> actuator_names_;
  VecX ctrl_lo_, ctrl_hi_;
  std::vector<int> act_qpos_adr_, act_dof_adr_;
  std::vector<int> enc_pos_adr_, enc_vel_adr_;
  int gyro_adr_{-1}, accel_adr_{-1};
  std::array<int, 2> ft_force_adr_{{-1, -1}}, ft_torque_adr_{{-1, -1}};
  // the IMU's and F/T's readings over the last tick, noise-free: gyro, accel, then per foot force, torque
  std::array<double, 18> tick_mean_{};
  void sampleTickMean(double weight, bool first);  // tick_mean_ (+)= weight × sensordata
  int root_body_{-1};
  int floor_geom_{-1};
  std::array<int, 2> sole_geom_{{-1, -1}}, sole_body_{{-1, -1}};
  std::array<int, 2> ankle_roll_qadr_{{-1, -1}}, ankle_pitch_qadr_{{-1, -1}};

  std::vector<Slot> ring_;
  std::uint64_t tick_{0};
  std::uint64_t sequence_{0};
  std::uint64_t first_command_tick_{0};
  MujocoRobotCounters counters_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace poise::sim
