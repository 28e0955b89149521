// What crosses the boundary between the controller and a robot — real (over a
// bus) or simulated (MuJoCo): sensor frames in, actuator commands out, both in
// ACTUATOR space (for the parallel ankle: the two crank angles and motor
// torques, never the ankle angles). Sized once at configure time; per-tick
// code only writes into them.
#pragma once

#include "poise/common/types.hpp"

#include <array>
#include <cstdint>

namespace poise {

/// One IMU sample in the IMU frame (pelvis-mounted).
struct ImuSample {
  Vec3 gyro{Vec3::Zero()};    ///< angular rate [rad/s], IMU frame
  Vec3 accel{Vec3::Zero()};   ///< specific force [m/s²], IMU frame (≈ +9.81 z at rest)
};

/// One 6-axis force/torque sensor between the foot and its sole plate: the
/// wrench the ground (through the sole) exerts ON the robot, expressed in the
/// sensor frame (sole axes, z up), torque about the sensor origin. Standing
/// still, force.z() ≈ +(share of m·g) > 0. Each adapter (MuJoCo, bus) converts
/// its device's sign convention to this one.
struct FootWrenchSample {
  Vec3 force{Vec3::Zero()};   ///< [N], sensor frame
  Vec3 torque{Vec3::Zero()};  ///< [N·m], about the sensor origin, sensor frame
};

/// Everything the robot reports in one tick.
struct SensorFrame {
  std::uint64_t sequence{0};  ///< increments by one per frame; gaps = lost frames
  double time{0.0};           ///< [s] robot clock
  ImuSample imu;
  VecX encoder_position;      ///< actuator angles [rad], actuator order
  VecX encoder_velocity;      ///< actuator velocities [rad/s], actuator order
  std::array<FootWrenchSample, 2> foot{};  ///< left, right
  std::uint32_t fault_bits{0};  ///< any motor/sensor fault reported by the hardware

  void resize(int num_actuators) {
    encoder_position.setZero(num_actuators);
    encoder_velocity.setZero(num_actuators);
  }
};

/// How a robot's drives turn a command into joint torque (a robot file's actuators.drive).
enum class ActuatorDrive : std::uint8_t {
  /// τ = torque + kp (position − q) + kd (velocity − v): MIT-mode / CiA 402 CST drives.
  kTorque = 0,
  /// A position servo with its own, fixed gains: τ = k_p (position − q) + k_d (velocity − v); the
  /// command's torque, kp and kd are not used (vendor position interfaces, harmonic-drive servos).
  kPosition,
};
inline const char* to_string(ActuatorDrive d) { return d == ActuatorDrive::kPosition ? "position" : "torque"; }

/// What the controller sends each tick, actuator order. Torque mode with an
/// optional joint-level PD (kp, kd ≥ 0) around (q_des, v_des), as MIT-mode
/// drives and CiA 402 CST/CSP drives accept.
struct ActuatorCommand {
  std::uint64_t sequence{0};
  VecX torque;                ///< feed-forward torque [N·m]
  VecX position;              ///< [rad] (used where kp > 0)
  VecX velocity;              ///< [rad/s] (used where kd > 0)
  VecX kp;                    ///< [N·m/rad]
  VecX kd;                    ///< [N·m·s/rad]

  void resize(int num_actuators) {
    torque.setZero(num_actuators);
    position.setZero(num_actuators);
    velocity.setZero(num_actuators);
    kp.setZero(num_actuators);
    kd.setZero(num_actuators);
  }
};

}  // namespace poise
