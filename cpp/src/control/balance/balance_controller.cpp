#include "poise/control/balance/balance_controller.hpp"

#include "poise/common/config_error.hpp"
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "poise/dynamics/zmp.hpp"

namespace poise {

namespace {

constexpr const char* kSide[2] = {"left", "right"};

/// The CM's height above the soles at the model's neutral configuration [m] (GMC's ω₀ until activation
/// measures the stance's). Configure time.
double neutralCmHeight(const RobotModel& model) {
  FloatingBaseDynamics d(model);
  d.update(model.neutralConfiguration(), VecX::Zero(model.nv()));
  return d.comPosition().z() - 0.5 * (d.contactPosition(0).z() + d.contactPosition(1).z());
}

/// The WBC as the controller runs it: with momentum coordination on, its angular-momentum task carries the
/// coordination's reference at its own weight; with GMC, the CoM and angular-momentum tasks take GMC's
/// weights (the angular one per (M h)², global_motion_control.hpp).
WbcConfig wbcConfigFor(const BalanceControllerConfig& c, const RobotModel& model) {
  WbcConfig w = c.wbc;
  if (c.momentum.enabled) w.w_angular_momentum = c.momentum.wbc_angular_momentum_weight;
  if (c.gmc.enabled) {
    const double mh = model.mass() * neutralCmHeight(model);
    w.w_com = c.gmc.wbc_com_weight;
    w.w_angular_momentum = c.gmc.wbc_com_weight * c.gmc.wbc_angular_momentum_weight / (mh * mh);
  }
  if (c.foot_tilt.enabled) w.foot_tilting = true;
  return w;
}

/// Quaternion (x, y, z, w) of a rotation matrix, Pinocchio's free-flyer order.
void setBaseOrientation(const Mat3& R, VecX& q) {
  Eigen::Quaterniond quat(R);
  quat.normalize();
  q[3] = quat.x();
  q[4] = quat.y();
  q[5] = quat.z();
  q[6] = quat.w();
}

}  // namespace

const char* to_string(ControllerStatus s) {
  switch (s) {
    case ControllerStatus::kOk: return "ok";
    case ControllerStatus::kNotActive: return "not_active";
    case ControllerStatus::kWbcFallback: return "wbc_fallback";
    case ControllerStatus::kEstimatorFault: return "estimator_fault";
    case ControllerStatus::kInputFault: return "input_fault";
  }
  return "unknown";
}

void BalanceControllerConfig::validate() const {
  if (actuator_names.empty())
    throw std::invalid_argument("BalanceControllerConfig.actuator_names: expected the bus's actuator names, got none");
  checkRanges("BalanceControllerConfig", *this);
  wbc.validate();
  ekf.validate();
  momentum.validate();
  torso_attitude.validate();
  push_recovery.validate();
  foot_tilt.validate();
  admittance.validate();
  embedded_motion.validate();
  posture_wave.validate();
  vibration_damping.validate();
  gmc.validate();
  recovery_step.validate();
  requireConfig(!recovery_step.enabled || !embedded_motion.enabled, "BalanceControllerConfig", "recovery_step.enabled",
                "true", "false with embedded_motion.enabled (the recovery step plans for the torque WBC's swing task)");
  requireConfig(!gmc.enabled || !embedded_motion.enabled, "BalanceControllerConfig", "gmc.enabled", "true",
                "false with embedded_motion.enabled (GMC's forcing feeds the torque WBC's momentum tasks; the "
                "kinematic controller has none)");
  requireConfig(!vibration_damping.enabled || embedded_motion.enabled, "BalanceControllerConfig",
                "vibration_damping.enabled", "true",
                "false without embedded_motion.enabled (the damping takes the base's rate for the legs' sway, "
                "which holds while the kinematic controller holds the torso; the torque WBC moves the base itself)");
  requireConfig(!vibration_damping.enabled || vibration_damping.gain_roll > 0.0 || vibration_damping.gain_pitch > 0.0,
                "BalanceControllerConfig", "vibration_damping.gain_roll", vibration_damping.gain_roll,
                "> 0 for roll or pitch with vibration_damping.enabled (poise sim flexible-mode suggests them)");
  requireConfig(!embedded_motion.enabled || drive == ActuatorDrive::kPosition, "BalanceControllerConfig",
                "embedded_motion.enabled", "true",
                "false on a robot with torque drives (the kinematic controller commands position servos: "
                "actuators.drive: position)");
  requireConfig(ft_sensor_height >= 0.0 && ft_sensor_height <= 0.2, "BalanceControllerConfig", "ft_sensor_height",
                ft_sensor_height, "in [0, 0.2] m");
  if (transmission_stiffness.size() > 0)
    requirePerName("BalanceControllerConfig", "transmission_stiffness", transmission_stiffness, actuator_names, false,
                   "N·m/rad");
  if (drive == ActuatorDrive::kPosition) {  // with drive = position
    requirePerName("BalanceControllerConfig", "servo_kp", servo_kp, actuator_names, true, "N·m/rad");
    requirePerName("BalanceControllerConfig", "servo_kd", servo_kd, actuator_names, false, "N·m·s/rad");
  }
}

BalanceController::BalanceController(const RobotModel& model, const BalanceControllerConfig& config)
    : model_(model),
      config_((config.validate(), config)),
      ankle_{},
      ekf_(config.ekf),
      dyn_(model),
      kin_(model),
      wbc_(model, wbcConfigFor(config, model)),
      momentum_(model, config.momentum, config.wbc),
      attitude_(config.torso_attitude, config.embedded_motion.enabled, config.vibration_damping.enabled),
      standing_(config.push_recovery, FootTiltRecovery(config.foot_tilt, config.wbc.sole, config.wbc.cop_margin, model.mass(),
                                                        config.ekf.gravity),
                RecoveryStep(config.recovery_step, gmc::GlobalBody{model.mass(), model.gravity()},
                             config.ft_sensor_height),
                config.hold_double_support),
      torso_frame_id_(model.frameId(config.wbc.torso_frame)),
      posture_wave_(model, config.posture_wave),
      vibration_(config.vibration_damping, config.dt),
      gmc_(config.gmc, gmc::GlobalBody{model.mass(), model.gravity()}, neutralCmHeight(model), config.dt) {
  const int nj = model.numJoints();
  for (int k = 0; k < 2; ++k) {
    ankle_roll_[k] = model.jointIndex(config_.wbc.ankles[k].roll_joint);
    ankle_pitch_[k] = model.jointIndex(config_.wbc.ankles[k].pitch_joint);
    if (parallel(k)) ankle_[k].emplace(config_.ankle_geometry[k]);
  }
  // Map every actuator to a control-model joint or an ankle crank; every joint
  // must be driven (the two ankle joints of each foot by its two cranks).
  std::vector<int> driven(nj, 0);
  effort_limit_.setZero(numActuators());
  for (int i = 0; i < numActuators(); ++i) {
    const std::string& name = config_.actuator_names[i];
    ActuatorSlot slot;
    bool crank = false;
    for (int k = 0; k < 2; ++k) {
      if (!parallel(k)) continue;
      for (int c = 0; c < 2; ++c) {
        if (name == std::string(kSide[k]) + (c == 0 ? "_ankle_crank_a" : "_ankle_crank_b")) {
          slot.role = c == 0 ? Role::kCrankA : Role::kCrankB;
          slot.side = k;
          (c == 0 ? crank_a_actuator_ : crank_b_actuator_)[k] = i;
          effort_limit_[i] = config_.wbc.ankles[k].motor_torque_max;
          crank = true;
        }
      }
    }
    if (!crank) {
      slot.role = Role::kJoint;
      slot.joint = model.jointIndex(name);  // throws naming the joint if unknown
      effort_limit_[i] = model.jointEffortLimits()[slot.joint];
      ++driven[slot.joint];
    }
    slots_.push_back(slot);
  }
  for (int k = 0; k < 2; ++k) {
    if (!parallel(k)) continue;  // a serial ankle's joints are driven by their own actuators
    if (crank_a_actuator_[k] < 0 || crank_b_actuator_[k] < 0)
      throw std::invalid_argument(std::string("BalanceControllerConfig.actuator_names: no ") + kSide[k] +
                                  "_ankle_crank_a/_b actuators (the parallel ankle needs both)");
    driven[ankle_roll_[k]] += 1;
    driven[ankle_pitch_[k]] += 1;
  }
  for (int j = 0; j < nj; ++j) {
    if (driven[j] != 1)
      throw std::invalid_argument("BalanceControllerConfig.actuator_names: joint " + model.jointNames()[j] +
                                  (driven[j] == 0 ? " has no actuator" : " is driven twice"));
  }
  for (int k = 0; k < 2; ++k) {
    if (parallel(k)) {
      ankle_actuator_[k] = {crank_a_actuator_[k], crank_b_actuator_[k]};
      continue;
    }
    for (int i = 0; i < numActuators(); ++i) {
      if (slots_[i].role != Role::kJoint) continue;
      if (slots_[i].joint == ankle_roll_[k]) ankle_actuator_[k][0] = i;
      if (slots_[i].joint == ankle_pitch_[k]) ankle_actuator_[k][1] = i;
    }
  }
  excitation_.setZero(numActuators());
  deflection_.setZero(numActuators());
  deflection_rate_.setZero(numActuators());
  if (config_.drive == ActuatorDrive::kTorque && config_.transmission_rate_cutoff > 0.0)
    deflection_rate_pole_ = std::exp(-2.0 * M_PI * config_.transmission_rate_cutoff * config_.dt);
  servo_theta_.setZero(numActuators());
  servo_theta_dot_.setZero(numActuators());
  telemetry_.actuator_torque_desired.setZero(numActuators());
  telemetry_.actuator_torque_measured.setZero(numActuators());
  if (config_.drive == ActuatorDrive::kPosition)
    admittance_.emplace(config_.admittance, config_.servo_kp, config_.servo_kd, effort_limit_, config_.dt,
                        config_.transmission_stiffness);
  if (config_.embedded_motion.enabled)
    kinematic_.emplace(model, config_.embedded_motion, torso_frame_id_, config_.dt);
  q_joints_.setZero(nj);
  v_joints_.setZero(nj);
  q_kin_ = model.neutralConfiguration();
  q_ = model.neutralConfiguration();
  v_.setZero(model.nv());
  telemetry_.q = q_;
  telemetry_.v = v_;
  ref_.q_posture = VecX::Zero(nj);
  ref_.v_posture = VecX::Zero(nj);
  posture_wave_applied_.setZero(nj);
  telemetry_.momentum = momentum_.state();
  for (auto& J : J_a_) J.setIdentity();
}

bool BalanceController::jointsFromEncoders(const SensorFrame& frame) {
  if (frame.encoder_position.size() != numActuators() || frame.encoder_velocity.size() != numActuators()) return false;
  if (!frame.encoder_position.allFinite() || !frame.encoder_velocity.allFinite()) return false;
  // the link side of a flexible transmission: the encoder minus the spring's deflection (zero when rigid)
  for (int i = 0; i < numActuators(); ++i) {
    if (slots_[i].role == Role::kJoint) {
      q_joints_[slots_[i].joint] = frame.encoder_position[i] - deflection_[i];
      v_joints_[slots_[i].joint] = frame.encoder_velocity[i] - deflection_rate_[i];
    }
  }
  for (int k = 0; k < 2; ++k) {
    if (!ankle_[k]) continue;  // serial: its joints were read above
    const int a = crank_a_actuator_[k], b = crank_b_actuator_[k];
    const Vec2 theta(frame.encoder_position[a] - deflection_[a], frame.encoder_position[b] - deflection_[b]);
    // the links' rates: the encoders' less the deflection's low-passed rate (zero when rigid)
    const Vec2 theta_dot(frame.encoder_velocity[a] - deflection_rate_[a], frame.encoder_velocity[b] - deflection_rate_[b]);
    Vec2 q_ankle;
    const AnkleStatus fk = ankle_[k]->forward(theta, q_ankle);
    if (fk != AnkleStatus::kOk && fk != AnkleStatus::kOutOfRange) return false;
    Mat2 J;
    const AnkleStatus js = ankle_[k]->jacobian(theta, q_ankle, J);
    if (js != AnkleStatus::kOk && js != AnkleStatus::kOutOfRange) return false;
    J_a_[k] = J;
    const Vec2 q_dot = J * theta_dot;
    q_joints_[ankle_roll_[k]] = q_ankle[0];
    q_joints_[ankle_pitch_[k]] = q_ankle[1];
    v_joints_[ankle_roll_[k]] = q_dot[0];
    v_joints_[ankle_pitch_[k]] = q_dot[1];
  }
  return true;
}

void BalanceController::legKinematics(BaseStateEkf::FootMeasurements& feet) {
  // Base at the origin with identity orientation: contact frames come out in the base frame.
  q_kin_.tail(model_.numJoints()) = q_joints_;
  kin_.updateKinematics(q_kin_);
  const double var = config_.kinematics_std * config_.kinematics_std;
  for (int k = 0; k < 2; ++k) {
    const std::size_t id = model_.contactFrameIds()[k];
    feet[k].p_foot_base = kin_.framePosition(id) + kin_.frameRotation(id) * pivot_sole_[k];
    feet[k].cov = Mat3::Identity() * var;
    feet[k].valid = true;
  }
}

bool BalanceController::activate(const SensorFrame& frame) {
  if (!jointsFromEncoders(frame)) return false;
  BaseStateEkf::FootMeasurements feet;
  legKinematics(feet);
  if (ekf_.initializeStanding(frame.imu, feet) != EkfResult::kOk) return false;
  q_.head<3>() = ekf_.position();
  setBaseOrientation(ekf_.rotation(), q_);
  q_.tail(model_.numJoints()) = q_joints_;
  v_.setZero();
  dyn_.update(q_, v_);
  ref_.p_com = dyn_.comPosition();
  ref_.v_com.setZero();
  ref_.a_com.setZero();
  ref_.R_torso = dyn_.frameRotation(model_.frameId(config_.wbc.torso_frame));
  attitude_.reset(ref_.R_torso);
  have_indicators_ = false;
  ref_.q_posture = q_joints_;
  ref_.v_posture.setZero();
  ref_.in_contact = {true, true};
  for (int k = 0; k < 2; ++k) {
    ref_.p_foot[k] = dyn_.contactPosition(k);
    ref_.R_foot[k] = dyn_.contactRotation(k);
  }
  ReferenceContext ctx;
  referenceContext(frame, ctx);
  standing_.activate(ctx, ref_);
  if (source_) source_->activate(ctx, ref_);
  telemetry_.p_com_ref = ref_.p_com;
  if (kinematic_) {
    const double sole_z = 0.5 * (ref_.p_foot[0].z() + ref_.p_foot[1].z());
    kinematic_->activate(q_joints_, ref_.p_com.z() - sole_z);
  }
  l_dot_com_wbc_.setZero();
  com_excitation_applied_ = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  posture_wave_applied_.setZero();
  vibration_.reset();
  gmc_.reset(ref_.p_com.z() - 0.5 * (ref_.p_foot[0].z() + ref_.p_foot[1].z()));
  telemetry_.gmc = gmc::GmcTick{};
  ticks_active_ = 0;
  active_ = true;
  return true;
}

void BalanceController::referenceContext(const SensorFrame& frame, ReferenceContext& ctx) const {
  ctx.dt = config_.dt;
  for (int k = 0; k < 2; ++k) {
    ctx.normal_force[k] = frame.foot[k].force.z();
    ctx.ft_force_sole[k] = frame.foot[k].force;
    ctx.ft_torque_sole[k] = frame.foot[k].torque;
    ctx.p_sole_world[k] = dyn_.contactPosition(k);
    ctx.R_sole_world[k] = dyn_.contactRotation(k);
    ctx.omega_sole_world[k].noalias() = dyn_.contactJacobian(k).bottomRows<3>() * v_;
  }
  ctx.p_com_world = dyn_.comPosition();
  ctx.v_com_world = dyn_.comVelocity();
  ctx.l_dot_com_world = l_dot_com_wbc_;
  ctx.mass = model_.mass();
  ctx.sole = config_.wbc.sole;
  for (int k = 0; k < 2; ++k) ctx.contact_detected[k] = ekf_.inContact(k);
  ctx.previous.valid = have_indicators_;
  ctx.previous.capture_point_margin = telemetry_.indicators.capture_point_margin;
  ctx.previous.v_com_xy = telemetry_.v_com.head<2>();
  ctx.previous.fall_predicted = telemetry_.indicators.fall_predicted;
  ctx.previous.capture_point = telemetry_.indicators.capture_point;
}

void BalanceController::rememberDeflection(const ActuatorCommand& cmd) {
  const VecX& k = config_.transmission_stiffness;
  if (k.size() != numActuators()) return;
  for (int i = 0; i < numActuators(); ++i) {
    const double t = config_.drive == ActuatorDrive::kPosition ? telemetry_.actuator_torque_desired[i] : cmd.torque[i];
    const double d = k[i] > 0.0 && std::isfinite(t) ? t / k[i] : 0.0;
    const double a = deflection_rate_pole_;
    deflection_rate_[i] = a * deflection_rate_[i] + (1.0 - a) * (d - deflection_[i]) / config_.dt;
    deflection_[i] = d;
  }
}

void BalanceController::dampingCommand(const SensorFrame& frame, ActuatorCommand& cmd) {
  if (admittance_) {  // a position servo cannot damp: it holds where it is, and the admittance starts over
    for (int i = 0; i < numActuators(); ++i) {
      const double q = i < frame.encoder_position.size() ? frame.encoder_position[i] : 0.0;
      cmd.position[i] = std::isfinite(q) ? q : admittance_->position()[i];
      cmd.velocity[i] = 0.0;
      cmd.torque[i] = 0.0;
    }
    admittance_->reset();
    cmd.kp.setZero();
    cmd.kd.setZero();
    ++telemetry_.damping_ticks;
    deflection_.setZero();  // a servo holding where it is: its torque is unknown
    deflection_rate_.setZero();
    return;
  }
  for (int i = 0; i < numActuators(); ++i) {
    const double v = i < frame.encoder_velocity.size() ? frame.encoder_velocity[i] : 0.0;
    const double t = std::isfinite(v) ? -config_.damping_kd * v : 0.0;
    cmd.torque[i] = std::clamp(t, -effort_limit_[i], effort_limit_[i]);
  }
  cmd.kp.setZero();
  cmd.kd.setZero();
  ++telemetry_.damping_ticks;
  rememberDeflection(cmd);
}

namespace {
using Clock = std::chrono::steady_clock;
double microseconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}
}  // namespace

ControllerStatus BalanceController::update(const SensorFrame& frame, ActuatorCommand& cmd) {
  const Clock::time_point t_start = Clock::now();
  cmd.sequence = frame.sequence;
  if (!active_) {
    dampingCommand(frame, cmd);
    return ControllerStatus::kNotActive;
  }
  const ControllerStatus estimated = estimate(frame);
  if (estimated != ControllerStatus::kOk) {
    dampingCommand(frame, cmd);
    return estimated;
  }
  const Clock::time_point t_estimated = Clock::now();
  dyn_.update(q_, v_);
  const Clock::time_point t_dynamics = Clock::now();
  attitude();
  references(frame);
  buildSupportPolygon();
  WbcStatus ws = WbcStatus::kOk;
  Clock::time_point t_momentum = Clock::now();
  if (kinematic_) {
    ws = kinematicCommand(frame, cmd) ? WbcStatus::kOk : WbcStatus::kFallback;
    if (ws == WbcStatus::kOk && config_.vibration_damping.enabled) dampVibration(cmd);
  } else {
    if (config_.gmc.enabled)
      globalMotion();
    else
      momentum_.update(dyn_, v_, ref_);
    t_momentum = Clock::now();
    ws = wbc_.solve(dyn_, q_, v_, ref_, J_a_, wbc_out_);
    if (config_.gmc.enabled && telemetry_.gmc.status != gmc::GmcStatus::kFallback) ref_.a_com = a_com_source_;
    rememberMomentumRate(ws == WbcStatus::kOk || ws == WbcStatus::kRelaxedLimits ? ControllerStatus::kOk
                                                                                 : ControllerStatus::kWbcFallback);
    mapToActuators(cmd);
    telemetry_.actuator_torque_desired = cmd.torque;
    if (admittance_) positionCommand(frame, cmd);
  }
  rememberDeflection(cmd);
  const Clock::time_point t_wbc = Clock::now();
  const ControllerStatus status =
      ws == WbcStatus::kOk || ws == WbcStatus::kRelaxedLimits ? ControllerStatus::kOk : ControllerStatus::kWbcFallback;
  record(ws);
  BalanceTelemetry::StageTimes& st = telemetry_.stage_us;
  st.estimator_us = microseconds(t_start, t_estimated);
  st.dynamics_us = microseconds(t_estimated, t_dynamics);
  st.momentum_us = microseconds(t_dynamics, t_momentum);
  st.wbc_us = microseconds(t_momentum, t_wbc);
  st.indicators_us = microseconds(t_wbc, Clock::now());
  st.wbc_assemble_us = wbc_out_.assemble_us;
  st.wbc_qp_update_us = wbc_out_.qp_update_us;
  st.wbc_qp_solve_us = wbc_out_.qp_solve_us;
  return status;
}

ControllerStatus BalanceController::estimate(const SensorFrame& frame) {
  if (!jointsFromEncoders(frame) || !frame.imu.gyro.allFinite() || !frame.imu.accel.allFinite())
    return ControllerStatus::kInputFault;
  BaseStateEkf::FootMeasurements feet;
  legKinematics(feet);
  const BaseStateEkf::NormalForces fz{{frame.foot[0].force.z(), frame.foot[1].force.z()}};
  ekf_.step(frame.imu, config_.dt, fz, feet);
  if (!ekf_.position().allFinite() || !ekf_.velocity().allFinite() || !ekf_.rotation().allFinite())
    return ControllerStatus::kEstimatorFault;
  // Estimated full state in Pinocchio's free-flyer coordinates.
  const Mat3& R = ekf_.rotation();
  q_.head<3>() = ekf_.position();
  setBaseOrientation(R, q_);
  q_.tail(model_.numJoints()) = q_joints_;
  v_.head<3>().noalias() = R.transpose() * ekf_.velocity();
  v_.segment<3>(3) = ekf_.angularVelocity();
  v_.tail(model_.numJoints()) = v_joints_;
  return ControllerStatus::kOk;
}

void BalanceController::attitude() {
  // Torso task reference from the attitude law (measured torso rate from the
  // dynamics' forward pass: the WBC forms the torso Jacobian itself).
  // With a reference source the law runs in its heading frame: measured torso
  // rotated back by the heading change, the law's outputs rotated forward.
  double psi = 0.0, psi_rate = 0.0;
  if (source_) source_->heading(psi, psi_rate);
  if (psi == 0.0 && psi_rate == 0.0) {
    attitude_.update(dyn_.frameRotation(torso_frame_id_), dyn_.frameAngularVelocity(torso_frame_id_), config_.dt);
    ref_.R_torso = attitude_.desired();
    ref_.omega_torso = attitude_.desiredRate();
  } else {
    const Mat3 Rz = Eigen::AngleAxisd(psi, Vec3::UnitZ()).toRotationMatrix();
    const Vec3 w_heading(0.0, 0.0, psi_rate);
    attitude_.update(Rz.transpose() * dyn_.frameRotation(torso_frame_id_),
                     Rz.transpose() * (dyn_.frameAngularVelocity(torso_frame_id_) - w_heading), config_.dt);
    ref_.R_torso = Rz * attitude_.desired();
    ref_.omega_torso = Rz * attitude_.desiredRate() + w_heading;
  }
}

void BalanceController::references(const SensorFrame& frame) {
  // Every source starts from the neutral weight scales and a zero posture
  // velocity (walking sets the arm swing's); momentum coordination then sets
  // the selected joints' velocities about it.
  ref_.v_posture.setZero();
  ref_.com_weight_scale = 1.0;
  ref_.torso_weight_scale = 1.0;
  ref_.posture_weight_scale = 1.0;
  ref_.waist_posture_weight_scale = 1.0;
  ref_.angular_momentum_weight_scale = 1.0;
  ref_.angular_momentum_held_axis.setZero();
  ref_.angular_momentum_held_weight_scale = 1.0;
  ref_.angular_momentum_held_damping = 0.0;
  ref_.com_kp_scale.setIdentity();
  ref_.com_kd_scale.setIdentity();
  ref_.tilt_edge = {SoleEdge::kNone, SoleEdge::kNone};
  ref_.tilt_acceleration_ref = {0.0, 0.0};
  ref_.tilt_acceleration_min = {-1e20, -1e20};
  ref_.tilt_acceleration_max = {1e20, 1e20};
  ReferenceContext ctx;
  referenceContext(frame, ctx);
  // the last tick's CoM excitation out first: a source that keeps its CoM reference (standing) sees its own
  ref_.p_com -= com_excitation_applied_[0];
  ref_.v_com -= com_excitation_applied_[1];
  ref_.a_com -= com_excitation_applied_[2];
  if (ref_.q_posture.size() == posture_wave_applied_.size()) ref_.q_posture -= posture_wave_applied_;
  if (source_)
    source_->update(ctx, ref_);
  else
    standing_.update(ctx, ref_);
  ref_.p_com += com_excitation_[0];
  ref_.v_com += com_excitation_[1];
  ref_.a_com += com_excitation_[2];
  com_excitation_applied_ = com_excitation_;
  if (!posture_wave_.empty() && ref_.q_posture.size() == posture_wave_applied_.size()) {
    posture_wave_applied_.setZero();
    posture_wave_.apply(static_cast<double>(ticks_active_) * config_.dt, posture_wave_applied_, ref_.v_posture);
    ref_.q_posture += posture_wave_applied_;
  }
  ++ticks_active_;
  telemetry_.push_recovery_level = standing_.pushRecovery().level();
  telemetry_.recovery_step = source_ ? RecoveryStepState{} : standing_.recoveryStep().state();
  telemetry_.foot_tilt_edge = ref_.tilt_edge[0];
  for (int k = 0; k < 2; ++k) telemetry_.foot_tilt[k] = standing_.footTilt().tilt(k);
  movePivots();
}

void BalanceController::buildSupportPolygon() {
  Vec2 corners[8];
  int n = 0, feet = 0;
  double z = 0.0;
  const WbcSole& sole = config_.wbc.sole;
  for (int k = 0; k < 2; ++k) {
    if (!ref_.in_contact[k]) continue;
    const auto c = soleCorners(dyn_.contactPosition(k), dyn_.contactRotation(k), sole.toe, sole.heel, sole.half_width);
    for (const Vec2& v : c) corners[n++] = v;
    z += dyn_.contactPosition(k).z();
    ++feet;
  }
  support_polygon_.build(corners, n);
  if (feet > 0) support_ground_z_ = z / feet;  // no contact: the last ground
}

void BalanceController::globalMotion() {
  // The global state from the model at the estimate: L about the CM and the locked inertia. Pinocchio's free
  // flyer takes the base rate in the base frame, so the angular rows' base-rate block is I R_base.
  gmc::GmcMeasurement m;
  m.cm = dyn_.comPosition();
  m.cm_velocity = dyn_.comVelocity();
  m.spin = dyn_.centroidalMomentum().tail<3>();
  m.inertia.noalias() = dyn_.centroidalMomentumMatrix().block<3, 3>(3, 3) * ekf_.rotation().transpose();
  m.ground_z = support_ground_z_;
  double psi = 0.0, psi_rate = 0.0;
  if (source_) source_->heading(psi, psi_rate);
  gmc::GlobalTargets target;
  const double mass = model_.mass();
  target.cm = ref_.p_com;
  target.momentum = mass * ref_.v_com;
  target.momentum_rate = mass * ref_.a_com;
  target.excursion = Vec3(0.0, 0.0, psi);
  target.spin = Vec3(0.0, 0.0, m.inertia(2, 2) * psi_rate);
  const gmc::GmcTick& t = gmc_.update(m, target, support_polygon_);
  telemetry_.gmc = t;
  if (t.status == gmc::GmcStatus::kFallback) {  // the CoM law and momentum coordination as without GMC
    momentum_.update(dyn_, v_, ref_);
    return;
  }
  // F = M a_CM is eq. 2b's feedback already: the CoM law keeps only its feed-forward, for this solve (the
  // source's own a_com is restored after it: standing keeps its reference from tick to tick).
  a_com_source_ = ref_.a_com;
  ref_.a_com = t.forcing.segment<3>(gmc::kForce) / mass;
  ref_.com_kp_scale.setZero();
  ref_.com_kd_scale.setZero();
  momentum_.follow(dyn_, v_, ref_, t.forcing.segment<3>(gmc::kTorque));
}

void BalanceController::movePivots() {
  // A foot that starts (stops) pivoting on an edge: its leg-kinematics contact
  // point moves from the sole origin to the edge (back); the EKF's stationary
  // point moves with it, so the estimate sees no jump.
  const WbcSole& sole = config_.wbc.sole;
  for (int k = 0; k < 2; ++k) {
    const SoleEdge e = ref_.in_contact[k] ? ref_.tilt_edge[k] : SoleEdge::kNone;
    const Vec3 pivot(e == SoleEdge::kToe ? sole.toe : e == SoleEdge::kHeel ? -sole.heel : 0.0, 0.0, 0.0);
    if (pivot == pivot_sole_[k]) continue;
    ekf_.shiftContactPoint(k, dyn_.contactRotation(k) * (pivot - pivot_sole_[k]));
    pivot_sole_[k] = pivot;
  }
}

void BalanceController::rememberMomentumRate(ControllerStatus status) {
  // the solution's centroidal angular-momentum rate, for next tick's references
  if (status == ControllerStatus::kOk) {
    l_dot_com_wbc_.noalias() = dyn_.centroidalMomentumMatrix().bottomRows<3>() * wbc_out_.v_dot;
    l_dot_com_wbc_ += dyn_.centroidalMomentumBias().tail<3>();
    if (!l_dot_com_wbc_.allFinite()) l_dot_com_wbc_.setZero();
  } else {
    l_dot_com_wbc_.setZero();
  }
}

void BalanceController::mapToActuators(ActuatorCommand& cmd) const {
  for (int i = 0; i < numActuators(); ++i) {
    const ActuatorSlot& s = slots_[i];
    double t = 0.0;
    switch (s.role) {
      case Role::kJoint: t = wbc_out_.tau[s.joint]; break;
      case Role::kCrankA: t = wbc_out_.ankle_motor_torque[s.side][0]; break;
      case Role::kCrankB: t = wbc_out_.ankle_motor_torque[s.side][1]; break;
    }
    t += excitation_[i];
    if (!std::isfinite(t)) t = 0.0;
    cmd.torque[i] = std::clamp(t, -effort_limit_[i], effort_limit_[i]);
  }
  cmd.kp.setZero();
  cmd.kd.setZero();
}

bool BalanceController::setComExcitation(const Vec3& offset, const Vec3& velocity, const Vec3& acceleration) {
  if (!offset.allFinite() || !velocity.allFinite() || !acceleration.allFinite()) return false;
  com_excitation_ = {offset, velocity, acceleration};
  return true;
}

bool BalanceController::setExcitation(const VecX& tau) {
  if (tau.size() != numActuators() || !tau.allFinite()) return false;
  excitation_ = tau;
  return true;
}

void BalanceController::measureAnkleTorque(const SensorFrame& frame, int side) {
  // The ground's wrench on the sole, moved from the sensor to the sole frame's origin and into world
  // axes; the ankle joints balance it (the sole plate's own inertia neglected): τ = −Jᵀ w on their columns.
  Vec6 w;
  if (!soleWrench(frame, side, w)) return;  // keep the servo's estimate
  const Mat6X& J = dyn_.contactJacobian(side);
  const Vec2 tau_q(-J.col(6 + ankle_roll_[side]).dot(w), -J.col(6 + ankle_pitch_[side]).dot(w));
  const std::array<int, 2>& act = ankle_actuator_[side];
  if (parallel(side)) {  // crank torques τ_θ = J_aᵀ τ_q (q̇ = J_a θ̇)
    const Vec2 tau_theta = J_a_[side].transpose() * tau_q;
    telemetry_.actuator_torque_measured[act[0]] = tau_theta[0];
    telemetry_.actuator_torque_measured[act[1]] = tau_theta[1];
  } else {
    telemetry_.actuator_torque_measured[act[0]] = tau_q[0];
    telemetry_.actuator_torque_measured[act[1]] = tau_q[1];
  }
}

void BalanceController::positionCommand(const SensorFrame& frame, ActuatorCommand& cmd) {
  VecX& measured = telemetry_.actuator_torque_measured;
  // What each servo applied since the last command: its law on the last reference and on the state it
  // was sent at (a drive's reported current is the torque of its last cycle).
  admittance_->servoTorque(servo_theta_, servo_theta_dot_, measured);
  for (int k = 0; k < 2; ++k)
    if (ekf_.inContact(k)) measureAnkleTorque(frame, k);
  admittance_->update(cmd.torque, measured, frame.encoder_position, frame.encoder_velocity, cmd.position);
  servo_theta_ = frame.encoder_position;
  servo_theta_dot_ = frame.encoder_velocity;
  cmd.velocity.setZero();
  cmd.kp.setZero();
  cmd.kd.setZero();
}

bool BalanceController::soleWrench(const SensorFrame& frame, int side, Vec6& w) const {
  // the ground's wrench on the sole from the F/T: moved from the sensor to the sole frame's origin, world axes
  const FootWrenchSample& ft = frame.foot[static_cast<std::size_t>(side)];
  if (!ft.force.allFinite() || !ft.torque.allFinite()) return false;
  const Mat3& R = dyn_.contactRotation(side);
  const Vec3 moment_sole = ft.torque + Vec3(0.0, 0.0, config_.ft_sensor_height).cross(ft.force);
  w << R * ft.force, R * moment_sole;
  return true;
}

void BalanceController::measuredWrenches(const SensorFrame& frame) {
  // world axes at the sole frames, the torque about the sole origin (as the WBC's wrenches)
  for (int k = 0; k < 2; ++k) {
    Vec6& w = wbc_out_.wrench[static_cast<std::size_t>(k)];
    if (!soleWrench(frame, k, w)) w.setZero();
  }
}

bool BalanceController::contactZmp(double& ground_z, Vec3& zmp) const {
  ContactWrench w[2];
  for (int k = 0; k < 2; ++k) {
    w[k].p_world = dyn_.contactPosition(k);
    w[k].force_world = wbc_out_.wrench[static_cast<std::size_t>(k)].head<3>();
    w[k].torque_world = wbc_out_.wrench[static_cast<std::size_t>(k)].tail<3>();
  }
  // the ground under the feet in contact (both when standing; a swing foot is not on it)
  ground_z = ref_.in_contact[0] == ref_.in_contact[1] ? 0.5 * (w[0].p_world.z() + w[1].p_world.z())
                                                      : w[ref_.in_contact[0] ? 0 : 1].p_world.z();
  return zmpFromWrenches(w, 2, ground_z, zmp);
}

void BalanceController::dampVibration(ActuatorCommand& cmd) {
  // the base's angular velocity in world axes (v_ is the free flyer's, base frame)
  vibration_.update(ekf_.rotation() * v_.segment<3>(3));
  double fz[2] = {0.0, 0.0};  // the F/T normal forces: kinematicCommand put the measured wrenches in wbc_out_
  for (int k = 0; k < 2; ++k)
    if (ekf_.inContact(k)) fz[k] = std::max(wbc_out_.wrench[static_cast<std::size_t>(k)][2], 0.0);
  const double total = fz[0] + fz[1];
  if (!(total > 0.0)) return;
  for (int k = 0; k < 2; ++k) {
    const std::array<int, 2>& act = ankle_actuator_[k];
    if (fz[k] <= 0.0 || act[0] < 0 || act[1] < 0) continue;
    const Mat6X& J = dyn_.contactJacobian(k);  // its angular rows' ankle columns: the joints' axes, world
    const Vec2 dq = vibration_.offset(J.block<3, 1>(3, 6 + ankle_roll_[k]), J.block<3, 1>(3, 6 + ankle_pitch_[k]),
                                      fz[k] / total);
    Vec2 d = dq;
    if (parallel(k)) {  // crank offsets Δθ = J_a⁻¹ Δq (q̇ = J_a θ̇)
      if (!(std::abs(J_a_[k].determinant()) > 1e-9)) continue;
      d = J_a_[k].inverse() * dq;
    }
    for (int m = 0; m < 2; ++m) {
      const int i = act[static_cast<std::size_t>(m)];
      if (std::isfinite(d[m])) cmd.position[i] += d[m];
    }
  }
}

bool BalanceController::kinematicCommand(const SensorFrame& frame, ActuatorCommand& cmd) {
  measuredWrenches(frame);
  EmbeddedMotionInput in;
  in.p_com = dyn_.comPosition();
  in.v_com = dyn_.comVelocity();
  in.zmp_valid = contactZmp(in.ground_z, in.zmp);
  if (!kinematic_->update(dyn_, ref_, in)) {
    kinematic_->restart(q_joints_);
    dampingCommand(frame, cmd);  // the servos hold where they are
    return false;
  }
  const VecX& q = kinematic_->jointPosition();
  const VecX& q_dot = kinematic_->jointVelocity();
  for (int i = 0; i < numActuators(); ++i) {
    if (slots_[i].role != Role::kJoint) continue;
    cmd.position[i] = q[slots_[i].joint];
    cmd.velocity[i] = q_dot[slots_[i].joint];
  }
  for (int k = 0; k < 2; ++k) {
    if (!ankle_[k]) continue;
    const int a = crank_a_actuator_[k], b = crank_b_actuator_[k];
    Vec2 theta(frame.encoder_position[a], frame.encoder_position[b]);
    ankle_[k]->inverse(Vec2(q[ankle_roll_[k]], q[ankle_pitch_[k]]), theta);  // unsolvable: θ stays the encoders
    // crank rates θ̇ = J_a⁻¹ q̇_ankle (J_a at the measured cranks)
    const Vec2 q_dot_ankle(q_dot[ankle_roll_[k]], q_dot[ankle_pitch_[k]]);
    const double det = J_a_[k].determinant();
    const Vec2 theta_dot = std::abs(det) > 1e-9 ? Vec2(J_a_[k].inverse() * q_dot_ankle) : Vec2::Zero();
    cmd.position[a] = theta[0];
    cmd.position[b] = theta[1];
    cmd.velocity[a] = theta_dot[0];
    cmd.velocity[b] = theta_dot[1];
  }
  // keep every reference where its servo can still produce the torque it asks (no wind-up)
  VecX& predicted = telemetry_.actuator_torque_desired;
  for (int i = 0; i < numActuators(); ++i) {
    const double kp = config_.servo_kp[i], kd = config_.servo_kd[i];
    const double theta = frame.encoder_position[i], theta_dot = frame.encoder_velocity[i];
    const double lead = (effort_limit_[i] + kd * std::abs(theta_dot - cmd.velocity[i])) / kp;
    const double p = std::clamp(cmd.position[i], theta - lead, theta + lead);
    if (p != cmd.position[i] && slots_[i].role == Role::kJoint) kinematic_->setJointPosition(slots_[i].joint, p);
    cmd.position[i] = p;
    predicted[i] = std::clamp(kp * (p - theta) + kd * (cmd.velocity[i] - theta_dot), -effort_limit_[i], effort_limit_[i]);
    cmd.torque[i] = 0.0;
  }
  telemetry_.actuator_torque_measured.setZero();
  cmd.kp.setZero();
  cmd.kd.setZero();
  return true;
}

void BalanceController::record(WbcStatus ws) {
  telemetry_.q = q_;
  telemetry_.v = v_;
  telemetry_.p_com = dyn_.comPosition();
  telemetry_.v_com = dyn_.comVelocity();
  telemetry_.p_com_ref = ref_.p_com;
  telemetry_.contact = ref_.in_contact;
  for (int k = 0; k < 2; ++k) telemetry_.p_sole[k] = dyn_.contactPosition(k);
  telemetry_.momentum = momentum_.state();
  telemetry_.torso_error = attitude_.error();
  telemetry_.torso_rate_ref = attitude_.desiredRate();
  telemetry_.wrench = wbc_out_.wrench;
  telemetry_.wbc_status = ws;
  telemetry_.qp_iterations = wbc_out_.iterations;
  telemetry_.qp_failures = wbc_out_.failures;
  telemetry_.wbc_limit_violation = wbc_out_.limit_violation_max;
  telemetry_.qp_relaxed_solves = wbc_out_.relaxed_solves;
  double ground_z = 0.0;
  contactZmp(ground_z, telemetry_.zmp);  // an undefined ZMP (no load) keeps the last
  // balance indicators over the support polygon of the feet in contact
  telemetry_.indicators = computeBalanceIndicators(model_.mass(), model_.gravity(), telemetry_.p_com, telemetry_.v_com,
                                                   support_polygon_, ground_z);
  have_indicators_ = true;
}

}  // namespace poise
