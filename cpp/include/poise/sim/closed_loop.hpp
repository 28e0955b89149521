// ClosedLoopSimulation — the BalanceController driving the simulated robot at
// 1 kHz, all in C++ (no Python per tick): read sensors → controller tick →
// apply command → mj_step. Pushes are external forces on a body for a time
// window. Ground truth is used only for evaluation (the summary and the log),
// never by the controller.
#pragma once

#include "poise/common/robot_io.hpp"
#include "poise/control/balance/balance_controller.hpp"
#include "poise/control/walking/walking_reference.hpp"
#include "poise/sim/fall_detection.hpp"  // Push, FallCriteria
#include "poise/sim/mujoco_robot.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace poise {
using sim::MujocoRobot;

/// Per-tick log, columns of length `ticks` (filled up to `size`), preallocated
/// by resize() (not RT) and filled by ClosedLoopSimulation::run without
/// allocation. Frames: "world" is MuJoCo's world (= the estimator's, the robot
/// starts at the origin); "sensor" is the F/T sensor (sole) frame.
struct ClosedLoopLog {
  int size{0};
  VecX time;                                      ///< [s]
  // state: ground truth (MuJoCo) and estimate (EKF / controller)
  Mat3X base_position_true, base_position_est;    ///< pelvis origin, world [m]
  Mat3X base_velocity_true, base_velocity_est;    ///< world [m/s]
  Eigen::Matrix<double, 4, Eigen::Dynamic> base_quat_true, base_quat_est;  ///< R_world_base as (w, x, y, z)
  VecX orientation_error;                         ///< angle of R_estᵀ R_true [rad]
  Mat3X com_true, com_est, com_ref;               ///< CoM, world [m]
  Mat3X com_velocity_true, com_velocity_est, com_velocity_ref;  ///< world [m/s]
  // WBC outputs and measurements
  Mat3X zmp;                                      ///< from the WBC wrenches, world [m]
  Mat3X zmp_measured;                             ///< walking: from the measured F/T at the estimated soles, world [m] (NaN otherwise)
  Mat3X zmp_ref;                                  ///< walking: the plan's ZMP reference, world [m] (standing: CoM ref x, y)
  /// 4 × ticks, walking (zeros without a WalkingReference): gait phase
  /// (GaitPhase as a number), step index, plan age [s], MPC request valid (1/0)
  MatX gait;
  /// 6 × ticks each, sole-frame origins (left xyz, right xyz), world [m]: the
  /// WBC's reference (swing trajectory or held support pose), the estimate
  /// (leg kinematics on the EKF's base) and the truth (MuJoCo's sole body)
  MatX foot_ref, foot_est, foot_true;
  /// Ground truth (MuJoCo) about the CoM, world: spin angular momentum L [N·m·s]
  /// and the whole-body angular velocity I_CM⁻¹ L [rad/s] (Global Motion Control §II-A; its
  /// integral is the whole-body angular excursion)
  Mat3X angular_momentum_true, whole_body_angular_velocity_true;
  MatX wbc_wrench;                                ///< 12 × ticks: left (f, τ), right (f, τ), world axes at the soles [N, N·m]
  /// 8 × ticks, momentum coordination: l̇_ref (x, y, z, world) [N·m], τ_ankle (x, y), τ_hip (x, y) in the
  /// virtual foot axes [N·m], hip strategy active (1/0)
  MatX momentum;
  /// 6 × ticks, the torso attitude law: e = log(R_ref R_tᵀ) (x, y, z) [rad], ω_d (x, y, z) [rad/s], world
  MatX torso;
  MatX ft_wrench;                                 ///< 12 × ticks: measured F/T, left (f, τ), right (f, τ), sensor frame
  MatX contact;                                   ///< 2 × ticks: the controller's contact flags (1/0), left, right
  Mat3X capture_point;                            ///< rows: x, y, margin to the support polygon [m]
  VecX energy;                                    ///< energy fall indicator E [J] (> 0: fall predicted)
  VecX push_recovery;                             ///< PushRecoveryMode's level ∈ [0, 1] (0: the standing weights)
  /// 3 × ticks, foot tilting: the edge both feet pivot on (SoleEdge: 0 flat, 1 toe,
  /// 2 heel), each foot's tilt toward it (left, right) [rad]
  MatX foot_tilt;
  /// 8 × ticks, standing's recovery step: active (1/0), its gait phase (GaitPhase), the swing foot (FootSide:
  /// 1 left, −1 right), steps taken, the swing target's sole origin (x, y) and the virtual ZMP (x, y) [m], world
  MatX recovery_step;
  /// 6 × ticks, walking's support-base planning (zeros without a WalkingReference): the swing re-planned (1/0),
  /// swings re-planned so far, the predicted capture point's signed distance to the MPC's support base [m]
  /// (> 0 inside; 0 off single support), the re-planned swing's duration [s] (0: the MPC's footstep), the
  /// planned swing target's ZMP point (x, y) [m], world
  MatX support_base;
  VecX tick_us;                                   ///< controller tick compute time [µs]
  /// kStages × ticks [µs]: the controller's stages (BalanceTelemetry::StageTimes,
  /// in kStageNames order) and the simulator's step (applyCommand + mj_step).
  MatX stage_us;
  static constexpr int kStages = 9;
  static constexpr const char* kStageNames[kStages] = {
      "estimator", "dynamics", "momentum", "wbc", "indicators", "wbc_assemble", "wbc_qp_update", "wbc_qp_solve", "sim_step"};
  VecX qp_iterations;
  VecX qp_failures;                               ///< cumulative WBC fallbacks
  /// wbc.solver jerk: the largest excess of a limit row over its bound (N, N·m or rad/s²; 0 with the QP)
  VecX wbc_limit_violation;
  VecX wbc_status;                                ///< WbcStatus as a number (0 ok, 1 fallback, 2 not initialized)
  VecX status;                                    ///< ControllerStatus as a number
  MatX command;                                   ///< actuator torques (num_actuators × ticks) [N·m]
  /// Joint-space torque of the command (num_actuators × ticks) [N·m], one row
  /// per actuator slot: a motor's row is its joint's torque; an ankle's crank_a
  /// / crank_b rows are that ankle's roll / pitch torque J_a⁻ᵀ τ_θ at the
  /// measured crank angles — the WBC's serial-equivalent τ unless clamped.
  MatX joint_torque;
  Mat3X push_force;                               ///< external force on the pelvis, world [N]
  // ground-truth MuJoCo qpos at `video_fps` (for offline rendering)
  double video_fps{30.0};                         ///< frames per simulated second (0: none)
  int num_frames{0};
  MatX qpos_frames;                               ///< nq × frames (filled up to num_frames)
  Eigen::VectorXi qpos_frame_tick;                ///< tick index of each frame

  void resize(int ticks, int num_actuators, int nq = 0, double dt = 0.001);
};

struct ClosedLoopSummary {
  bool fell{false};
  std::string fall_reason;
  double duration_s{0.0};          ///< simulated time actually run
  double wall_s{0.0};
  double realtime_factor{0.0};     ///< simulated / wall time
  double tick_us_median{0.0}, tick_us_p99{0.0};
  /// Median of each stage [µs], ClosedLoopLog::kStageNames order (the loop's
  /// cost where the realtime factor goes; measured whether or not a log is kept).
  std::array<double, ClosedLoopLog::kStages> stage_us_median{};
  long qp_failures{0};
  long qp_relaxed_solves{0};       ///< WBC ticks solved with the joint-limit rows relaxed
  long damping_ticks{0};
  double estimator_velocity_rmse_mps{0.0};
  double estimator_orientation_rmse_deg{0.0};
  /// EKF foot updates gated out as slips (EkfStatus::slips) and touchdowns it detected
  unsigned long long estimator_slips{0}, estimator_touchdowns{0};
  double com_drift_mm{0.0};        ///< |CoM(end) − CoM(start)| [mm]
  double min_capture_point_margin_m{0.0};  ///< smallest margin of the capture point [m]
  double max_energy_J{0.0};        ///< largest energy indicator [J]
  bool fall_predicted{false};      ///< the energy indicator was > 0 at some tick
};

class ClosedLoopSimulation {
 public:
  ClosedLoopSimulation(MujocoRobot& robot, BalanceController& controller, FallCriteria fall = {});

  /// The hold of the nominal stance while the contacts settle before activation, per actuator: PD gains
  /// [N·m/rad], [N·m·s/rad] (finite, ≥ 0) and a feed-forward torque [N·m] (finite; empty: zero), sizes the
  /// robot's actuators. Unset: each joint a PD at kSettleBandwidth on its own joint-space inertia, no
  /// feed-forward. Configure time; throws on bad sizes or values.
  void setSettleHold(const VecX& kp, const VecX& kd, const VecX& torque = VecX());
  /// The settle hold's default: each joint a critically damped PD of this bandwidth [rad/s] on its inertia.
  static constexpr double kSettleBandwidth = 30.0;

  /// Activates the controller on the robot's first frame (settling the robot in
  /// its nominal stance), then runs `duration` seconds. Stops early on a fall.
  /// `log` (optional) is resized here (not RT; the loop itself does not allocate).
  /// Same as begin(duration, …) + advance(duration) + summary().
  ClosedLoopSummary run(double duration, const std::vector<Push>& pushes, ClosedLoopLog* log = nullptr);

  // ---- chunked runs (walking: the MPC scheduler solves between chunks)
  /// Settles the robot, activates the controller and prepares a run of at most
  /// `max_duration` seconds (log and statistics sized here; not RT). Returns
  /// false if the controller could not activate (summary().fell is then set).
  bool begin(double max_duration, const std::vector<Push>& pushes, ClosedLoopLog* log = nullptr);
  /// Runs `seconds` more (rounded to ticks, capped at the max duration),
  /// continuing the same log and statistics; stops at a fall. Returns the
  /// simulated time since begin() [s]. No allocation inside the loop.
  double advance(double seconds);
  /// The statistics so far (also valid mid-run).
  ClosedLoopSummary summary() const;
  bool finished() const { return !begun_ || fell_ || k_ >= ticks_; }
  bool fell() const { return fell_; }
  double time() const { return k_ * dt_; }  ///< simulated time since begin() [s]

  /// Log the walking references of `walking` (zmp_ref, gait rows); nullptr: none.
  void setWalkingReference(const WalkingReference* walking) { walking_ = walking; }

 private:
  void tick();

  MujocoRobot& robot_;
  BalanceController& controller_;
  FallCriteria fall_;
  // joint-space ankle torques for the log: crank actuator indices, own FK
  std::array<std::array<int, 2>, 2> crank_{{{{-1, -1}}, {{-1, -1}}}};  // [side][a, b]
  std::array<std::optional<ParallelAnkle>, 2> ankle_;  // parallel ankles only
  VecX settle_kp_, settle_kd_, settle_torque_;  // empty: derived at begin() (kSettleBandwidth)
  const WalkingReference* walking_{nullptr};
  // run state (begin() … advance() …)
  bool begun_{false}, fell_{false};
  std::string fall_reason_;
  int ticks_{0}, k_{0}, n_{0}, next_frame_tick_{0}, pelvis_{-1};
  double dt_{0.001}, wall_s_{0.0}, sum_v2_{0.0}, sum_ang2_{0.0};
  double min_cp_margin_{0.0}, max_energy_{0.0};
  bool fall_predicted_{false};
  Vec3 com_start_{Vec3::Zero()};
  std::vector<Push> pushes_;
  ClosedLoopLog* log_{nullptr};
  SensorFrame frame_;
  ActuatorCommand cmd_;
  std::vector<double> tick_us_;
  std::array<std::vector<double>, ClosedLoopLog::kStages> stage_us_;
};

}  // namespace poise
