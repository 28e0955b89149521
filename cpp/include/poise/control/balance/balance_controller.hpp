// BalanceController — the composed 1 kHz tick (docs/concepts/tick.md):
//
//   SensorFrame (actuator space: crank angles, motor encoders, IMU, F/T)
//     → ParallelAnkle::forward per foot   θ → (roll, pitch), J_a, q̇_ankle = J_a θ̇
//     → leg kinematics                    s_k = foot contact point in the base frame
//     → BaseStateEkf::step                p, v, R of the base (never ground truth)
//     → FloatingBaseDynamics::update      at the estimated (q, v)
//     → TorsoAttitude                     the torso orientation reference
//     → ReferenceSource::update           StandingReference (CoM and feet captured at
//                                         activate(), the hip strategy) or an attached one (walking)
//     → MomentumCoordination::update      l̇_ref, selected joints' velocity refs
//     → WholeBodyQp::solve                τ (serial-equivalent), ankle motor torques
//     → ActuatorCommand                   motors: τ; ankle cranks: J_aᵀ τ_ankle
//     → AdmittanceTorqueTracking          position drives only: τ → the servos' position references
//   or, with embedded_motion.enabled (position drives), after the references:
//     → EmbeddedMotionController          the CoM Jacobian with embedded motion → joint position references
//     → ActuatorCommand                   servos: q_cmd, q̇ (ankle cranks through ParallelAnkle::inverse)
//
// Lifecycle: construct (configure: validates, sizes everything, throws on bad
// input) → activate(first frame) → update() every tick (RT-safe: no
// allocation, no exception). Anything non-finite or a failed estimator puts
// the command into joint damping (τ = −kd·θ̇, actuator space) for that tick.
#pragma once

#include "poise/common/robot_io.hpp"
#include "poise/control/actuation/admittance_torque_tracking.hpp"
#include "poise/control/balance/balance_indicators.hpp"
#include "poise/control/balance/foot_tilt_recovery.hpp"
#include "poise/control/actuation/ankle_vibration_damping.hpp"
#include "poise/control/balance/posture_wave.hpp"
#include "poise/control/balance/push_recovery.hpp"
#include "poise/control/balance/recovery_step.hpp"
#include "poise/control/balance/standing_reference.hpp"
#include "poise/control/balance/reference_source.hpp"
#include "poise/control/balance/torso_attitude.hpp"
#include "poise/control/gmc/global_motion_control.hpp"
#include "poise/control/kinematic/embedded_motion_controller.hpp"
#include "poise/control/momentum/momentum_coordination.hpp"
#include "poise/control/wbc/whole_body_qp.hpp"
#include "poise/dynamics/floating_base_dynamics.hpp"
#include "poise/estimation/base_state_ekf.hpp"
#include "poise/kinematics/parallel_ankle.hpp"
#include "poise/model/robot_model.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace poise {

struct BalanceControllerConfig {
  /// Actuator names in bus/simulator order (e.g. MujocoRobot::actuatorNames()).
  /// Each is a control-model joint name, or a parallel ankle's crank "<side>_ankle_crank_{a,b}".
  std::vector<std::string> actuator_names;
  /// left, right; used for a parallel ankle (wbc.ankles[k].kind), ignored for a serial one
  std::array<AnkleGeometry, 2> ankle_geometry;
  /// How the robot's drives take a command (from the robot, not configurable). kPosition: the WBC's
  /// torques become position references through `admittance`, with the servos' gains below.
  ActuatorDrive drive{ActuatorDrive::kTorque};
  VecX servo_kp, servo_kd;  ///< kPosition: each actuator's servo gains [N·m/rad], [N·m·s/rad], actuator order
  /// The F/T sensor's origin above its sole frame [m] (from the robot): the ankle torque a position
  /// drive tracks is measured from the sensor's wrench.
  double ft_sensor_height{0.0};
  /// Flexible transmissions (from the robot): each actuator's spring between the encoder (motor side) and
  /// its link [N·m/rad], actuator order; 0 for a rigid one, empty for a rigid robot. The controller's link
  /// angles are the encoders' minus the spring's deflection τ/k under the torque it last sent.
  VecX transmission_stiffness;
  /// Torque drives on those springs: the links' rates are the encoders' minus the deflection's rate, τ̇/k of
  /// the commands low-passed at this cutoff [Hz]; 0: the encoders' rates. A position drive's deflection is the
  /// servo model's predicted torque, whose rate is its encoders' noise: it always uses the encoders' rates.
  double transmission_rate_cutoff{20.0};
  WbcConfig wbc;
  EkfConfig ekf;
  MomentumCoordinationConfig momentum;    ///< momentum.enabled = false: l̇_ref = −K_l·l only
  TorsoAttitudeConfig torso_attitude;     ///< the torso task's reference law (Foot Tilting §III-C)
  /// Standing (no reference source): the hip strategy's weights while the capture
  /// point is at the support polygon's edge (push_recovery.hpp). Off by default.
  PushRecoveryConfig push_recovery;
  /// Standing: sagittal pushes recovered by tilting both feet onto an edge
  /// (foot_tilt_recovery.hpp; sizes the WBC for tilting). Off by default.
  FootTiltConfig foot_tilt;
  /// Position drives: the admittance that turns each torque into a servo reference (seed 004 §II-D).
  AdmittanceConfig admittance;
  /// Position drives: the kinematic whole-body controller instead of the torque WBC (MAHRU-R §III).
  EmbeddedMotionConfig embedded_motion;
  /// A joint motion over the posture references (an arm's greeting wave); none by default.
  PostureWaveConfig posture_wave;
  /// Position drives: the loaded ankles' servo references damp the body's sway (MAHRU-R §IV-A). Off by default.
  VibrationDampingConfig vibration_damping;
  /// Torque drives: Global Motion Control as the source of the WBC's CoM acceleration and angular-momentum
  /// rate (global_motion_control.hpp). Off by default.
  gmc::GmcConfig gmc;
  /// Standing: a recovery step when the capture point leaves the support polygon (recovery_step.hpp: support-base
  /// planning places and times it). Off by default.
  RecoveryStepConfig recovery_step;
  double dt{0.001};                       ///< tick [s]
  /// Standing: the WBC keeps both feet in contact whatever the F/T detector
  /// says (its flags still drive the EKF's leg-kinematics updates). false: the
  /// WBC's contacts follow the detector (a foot unloaded below force_off
  /// becomes a swing foot).
  bool hold_double_support{true};
  double damping_kd{3.0};                 ///< safe-mode joint damping [N·m·s/rad], actuator space
  double kinematics_std{2e-3};            ///< σ of the leg-kinematics foot position [m]

  /// The configurable fields (the keys of `poise export-config` and of a
  /// robot file's `controller:`): actuator_names and ankle_geometry describe
  /// the robot and come from it, so they are not in the list.
  template <class V>
  static void fields(V& v) {
    using C = BalanceControllerConfig;
    v("wbc", &C::wbc, field::any(), "", "the whole-body QP (WbcConfig)");
    v("ekf", &C::ekf, field::any(), "", "the base-state estimator (EkfConfig)");
    v("momentum", &C::momentum, field::any(), "", "momentum coordination (MomentumCoordinationConfig)");
    v("torso_attitude", &C::torso_attitude, field::any(), "", "the torso task's reference law (TorsoAttitudeConfig)");
    v("push_recovery", &C::push_recovery, field::any(), "", "standing push recovery (PushRecoveryConfig)");
    v("foot_tilt", &C::foot_tilt, field::any(), "", "standing push recovery by active foot tilting (FootTiltConfig)");
    v("admittance", &C::admittance, field::any(), "",
      "position drives: torque through the servo's reference (AdmittanceConfig)");
    v("embedded_motion", &C::embedded_motion, field::any(), "",
      "position drives: the kinematic controller with the embedded-motion CoM Jacobian (EmbeddedMotionConfig)");
    v("posture_wave", &C::posture_wave, field::any(), "",
      "a joint motion over the posture references, e.g. an arm's greeting wave (PostureWaveConfig)");
    v("vibration_damping", &C::vibration_damping, field::any(), "",
      "position drives: the ankles' references damp the support leg's sway (VibrationDampingConfig)");
    v("gmc", &C::gmc, field::any(), "",
      "Global Motion Control: the final global forcing as the WBC's CoM and angular-momentum references (GmcConfig)");
    v("recovery_step", &C::recovery_step, field::any(), "",
      "standing: a recovery step placed and timed by support-base planning (RecoveryStepConfig)");
    v("dt", &C::dt, field::inOpenLow(0.0, 0.01, "in (0, 0.01] s"), "s", "tick");
    v("hold_double_support", &C::hold_double_support, field::any(), "",
      "standing: the WBC keeps both feet in contact whatever the F/T detector says");
    v("damping_kd", &C::damping_kd, field::nonNegative(">= 0"), "N·m·s/rad", "safe-mode joint damping, actuator space");
    v("kinematics_std", &C::kinematics_std, field::positive("> 0"), "m", "σ of the leg-kinematics foot position");
    v("transmission_rate_cutoff", &C::transmission_rate_cutoff, field::nonNegative(">= 0"), "Hz",
      "flexible transmissions, torque drives: the deflection rate's low-pass (link rate = encoder rate − τ̇/k); 0: the encoders' rates");
  }

  void validate() const;  ///< throws std::invalid_argument naming the field
};

enum class ControllerStatus : std::uint8_t {
  kOk = 0,
  kNotActive,        ///< update() before activate(): damping
  kWbcFallback,      ///< the QP failed: its fallback torques were sent
  kEstimatorFault,   ///< non-finite estimate: damping
  kInputFault,       ///< non-finite sensor values: damping
};
const char* to_string(ControllerStatus s);

/// Per-tick values for logging (written by update(), read after it).
struct BalanceTelemetry {
  VecX q, v;                              ///< estimated configuration / velocity (Pinocchio)
  Vec3 p_com{Vec3::Zero()}, v_com{Vec3::Zero()};
  Vec3 p_com_ref{Vec3::Zero()};
  Vec3 zmp{Vec3::Zero()};                 ///< from the WBC's contact wrenches (world)
  std::array<Vec6, 2> wrench{{Vec6::Zero(), Vec6::Zero()}};  ///< WBC contact wrenches [f; τ], world axes at the soles
  std::array<bool, 2> contact{{true, true}};
  std::array<Vec3, 2> p_sole{{Vec3::Zero(), Vec3::Zero()}};  ///< estimated sole-frame origins (left, right), world [m]
  BalanceIndicators indicators;           ///< capture point, its margin, energy fall indicator
  MomentumCoordinationState momentum;     ///< stages 1–3 of this tick
  gmc::GmcTick gmc;                       ///< Global Motion Control's tick (gmc.enabled; else its default)
  Vec3 torso_error{Vec3::Zero()};         ///< attitude law: e = log(R_ref R_tᵀ) [rad], world
  Vec3 torso_rate_ref{Vec3::Zero()};      ///< attitude law: ω_d [rad/s], world (the torso task's reference)
  double push_recovery_level{0.0};        ///< PushRecoveryMode's level ∈ [0, 1] (0: the standing weights)
  RecoveryStepState recovery_step;        ///< standing's recovery step (its target, phase, steps taken)
  SoleEdge foot_tilt_edge{SoleEdge::kNone};  ///< the edge both feet pivot on (kNone: flat)
  std::array<double, 2> foot_tilt{{0.0, 0.0}};  ///< each foot's tilt toward that edge [rad]
  WbcStatus wbc_status{WbcStatus::kNotInitialized};
  int qp_iterations{0};
  long qp_failures{0};
  /// wbc.solver jerk: the largest excess of a limit row over its bound at the solution, in the row's units
  /// (N, N·m or rad/s²; before the torques' clipping); 0 with the QP
  double wbc_limit_violation{0.0};
  long qp_relaxed_solves{0};              ///< WBC solves with the joint-limit rows relaxed (kRelaxedLimits)
  long damping_ticks{0};
  /// Position drives: the torque each actuator's admittance tracks (τ_d, the WBC's plus the
  /// excitation) and the torque it measured (the sole F/T for a loaded foot's ankle, elsewhere the
  /// servo's law on the last reference and the encoders it was sent with) [N·m], actuator order;
  /// torque drives: τ_d and zeros.
  VecX actuator_torque_desired, actuator_torque_measured;
  /// Where this tick's compute time went [µs] (steady clock): sensors → joints
  /// and EKF, Pinocchio update, momentum coordination, WBC (assembly + ProxQP
  /// update + solve, the three parts in `wbc_*_us`), indicators and telemetry.
  struct StageTimes {
    double estimator_us{0.0}, dynamics_us{0.0}, momentum_us{0.0}, wbc_us{0.0}, indicators_us{0.0};
    double wbc_assemble_us{0.0}, wbc_qp_update_us{0.0}, wbc_qp_solve_us{0.0};
  } stage_us;
};

class BalanceController {
 public:
  BalanceController(const RobotModel& model, const BalanceControllerConfig& config);

  const BalanceControllerConfig& config() const { return config_; }
  int numActuators() const { return static_cast<int>(config_.actuator_names.size()); }

  /// Initializes the estimator from a frame of the robot standing still on both
  /// feet and captures the standing references (CoM, feet, posture). Returns
  /// false (controller stays inactive) if the frame cannot initialize it.
  bool activate(const SensorFrame& frame);
  bool active() const { return active_; }

  /// One tick. Writes `cmd` (actuator order; cmd must be sized numActuators()).
  ControllerStatus update(const SensorFrame& frame, ActuatorCommand& cmd);

  const BalanceTelemetry& telemetry() const { return telemetry_; }

  /// An actuator-space torque added to the WBC's every tick [N·m] (identification: torque tracking,
  /// frequency sweeps); zero by default. False (and unchanged) if its size is not numActuators() or a
  /// value is not finite. RT-safe.
  bool setExcitation(const VecX& tau);
  const VecX& excitation() const { return excitation_; }
  /// An offset added to the CoM reference every tick, with its velocity and acceleration [m], [m/s],
  /// [m/s²], world (identification: MAHRU-R §IV-B's CoM excitation); zero by default. False (and
  /// unchanged) if a value is not finite. RT-safe.
  bool setComExcitation(const Vec3& offset, const Vec3& velocity, const Vec3& acceleration);
  const BaseStateEkf& estimator() const { return ekf_; }
  const MomentumCoordination& momentumCoordination() const { return momentum_; }
  WbcReferences& references() { return ref_; }  ///< the balance layer may edit them between ticks

  /// Attach (or detach with nullptr) a source that writes the CoM, contact,
  /// force-ramp, feet and posture references every tick (reference_source.hpp);
  /// the controller then leaves them alone (hold_double_support is ignored).
  /// Call before activate() or between ticks; `source` must outlive its use.
  /// Not RT-safe in the sense that it changes behaviour: not from inside a tick.
  void setReferenceSource(ReferenceSource* source) { source_ = source; }
  ReferenceSource* referenceSource() const { return source_; }
  const StandingReference& standing() const { return standing_; }
  /// The torso attitude law in effect (its config() has the K_i the controller resolved).
  const TorsoAttitude& torsoAttitude() const { return attitude_; }
  /// Global Motion Control (runs with config.gmc.enabled; its tick() is this tick's forcing).
  const gmc::GlobalMotionControl& globalMotionControl() const { return gmc_; }
  /// The whole-body QP's configuration as the controller runs it (momentum coordination's or GMC's weights).
  const WbcConfig& wbcConfig() const { return wbc_.config(); }
  /// The support polygon of the soles in contact this tick (the balance indicators' and GMC's support base).
  const ConvexPolygon& supportPolygon() const { return support_polygon_; }

 private:
  enum class Role : std::uint8_t { kJoint, kCrankA, kCrankB };
  struct ActuatorSlot {
    Role role{Role::kJoint};
    int joint{-1};  // control-model joint index (kJoint)
    int side{0};    // 0 left, 1 right (cranks)
  };

  bool parallel(int side) const { return config_.wbc.ankles[side].kind == AnkleKind::kParallel; }
  bool jointsFromEncoders(const SensorFrame& frame);
  void referenceContext(const SensorFrame& frame, ReferenceContext& ctx) const;
  void legKinematics(BaseStateEkf::FootMeasurements& feet);
  void dampingCommand(const SensorFrame& frame, ActuatorCommand& cmd);
  // The tick's stages, in order (update() calls them; each RT-safe):
  ControllerStatus estimate(const SensorFrame& frame);  // encoders → joints, EKF → (q_, v_); a fault status
  void attitude();                                      // the torso attitude law → ref_.R_torso, omega_torso
  void references(const SensorFrame& frame);            // the attached reference source, or standing
  void movePivots();                                    // a tilting foot's contact point for the EKF: its edge
  void buildSupportPolygon();                           // the soles in contact → support_polygon_, ground_z_
  void globalMotion();                                  // gmc.enabled: the final forcing → the CoM and L̇ references
  void rememberMomentumRate(ControllerStatus status);   // the solution's L̇ for the next tick's references
  void mapToActuators(ActuatorCommand& cmd) const;      // WBC torques → actuators, within their limits
  void positionCommand(const SensorFrame& frame, ActuatorCommand& cmd);  // position drives: τ → servo references
  bool kinematicCommand(const SensorFrame& frame, ActuatorCommand& cmd);  // embedded motion: q_cmd → servo references
  void measuredWrenches(const SensorFrame& frame);      // the F/T wrenches as the tick's contact wrenches (kinematic)
  bool soleWrench(const SensorFrame& frame, int side, Vec6& w) const;  // a sole's F/T wrench at its origin, world
  bool contactZmp(double& ground_z, Vec3& zmp) const;  // the ZMP of the tick's contact wrenches, their ground
  void measureAnkleTorque(const SensorFrame& frame, int side);  // a loaded foot's ankle torque from its F/T
  void record(WbcStatus ws);                            // telemetry, ZMP, balance indicators

  const RobotModel& model_;
  BalanceControllerConfig config_;
  std::array<std::optional<ParallelAnkle>, 2> ankle_;  // parallel ankles only
  BaseStateEkf ekf_;
  FloatingBaseDynamics dyn_;
  FloatingBaseDynamics kin_;   // leg kinematics with the base at the origin
  WholeBodyQp wbc_;
  MomentumCoordination momentum_;
  TorsoAttitude attitude_;
  StandingReference standing_;  // the references when no other source is attached
  std::size_t torso_frame_id_{0};
  std::vector<ActuatorSlot> slots_;
  std::array<int, 2> ankle_roll_{}, ankle_pitch_{};
  std::array<int, 2> crank_a_actuator_{{-1, -1}}, crank_b_actuator_{{-1, -1}};
  VecX q_joints_, v_joints_, q_kin_, q_, v_;
  std::array<Mat2, 2> J_a_{};
  std::array<Vec3, 2> pivot_sole_{{Vec3::Zero(), Vec3::Zero()}};  // each foot's contact point, sole frame [m]
  VecX effort_limit_;         // per actuator [N·m]
  VecX excitation_;           // per actuator [N·m]
  std::array<Vec3, 3> com_excitation_{{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()}};  // p, v, a
  std::array<Vec3, 3> com_excitation_applied_{{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()}};  // in ref_ now
  VecX servo_theta_, servo_theta_dot_;  // position drives: the encoders when the last reference was sent
  VecX deflection_;           // flexible transmissions: τ/k of the last command [rad], actuator order
  VecX deflection_rate_;      // its rate, low-passed [rad/s] (torque drives with transmission_rate_cutoff > 0)
  double deflection_rate_pole_{1.0};  // the low-pass's pole per tick (1: off)
  void rememberDeflection(const ActuatorCommand& cmd);  // the springs' deflection under the torque just sent
  std::optional<AdmittanceTorqueTracking> admittance_;  // position drives only
  std::optional<EmbeddedMotionController> kinematic_;   // embedded_motion.enabled only
  PostureWave posture_wave_;
  VecX posture_wave_applied_;  // the wave's offset in ref_.q_posture now [rad]
  AnkleVibrationDamping vibration_;  // acts with vibration_damping.enabled (position drives)
  void dampVibration(ActuatorCommand& cmd);  // the loaded ankles' reference offsets (after kinematicCommand)
  long ticks_active_{0};       // ticks since activate()
  std::array<std::array<int, 2>, 2> ankle_actuator_{{{{-1, -1}}, {{-1, -1}}}};  // [side][roll/crank a, pitch/crank b]
  WbcReferences ref_;
  ReferenceSource* source_{nullptr};
  WbcOutput wbc_out_;
  Vec3 l_dot_com_wbc_{Vec3::Zero()};  // last solution's centroidal angular-momentum rate [N·m], world
  BalanceTelemetry telemetry_;
  bool active_{false};
  ConvexPolygon support_polygon_;  // the soles in contact this tick (supportPolygon())
  double support_ground_z_{0.0};   // their height [m]
  Vec3 a_com_source_{Vec3::Zero()};  // the source's a_com while GMC's replaces it for the solve
  gmc::GlobalMotionControl gmc_;   // runs with gmc.enabled
  bool have_indicators_{false};  // telemetry_.indicators computed since activate()
};

}  // namespace poise
