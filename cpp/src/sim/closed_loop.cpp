#include "poise/sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include <mujoco/mujoco.h>

namespace poise {

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(p * (v.size() - 1))));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double rotationAngle(const Mat3& R) { return Eigen::AngleAxisd(R).angle(); }

Eigen::Vector4d wxyz(const Eigen::Quaterniond& q) {
  const double s = q.w() < 0.0 ? -1.0 : 1.0;  // one hemisphere: comparable columns
  return Eigen::Vector4d(s * q.w(), s * q.x(), s * q.y(), s * q.z());
}

int actuatorIndex(const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

void ClosedLoopLog::resize(int ticks, int num_actuators, int nq, double dt) {
  size = 0;
  time.setZero(ticks);
  for (Mat3X* m : {&base_position_true, &base_position_est, &base_velocity_true, &base_velocity_est, &com_true,
                   &com_est, &com_ref, &com_velocity_true, &com_velocity_est, &com_velocity_ref, &zmp,
                   &zmp_measured, &zmp_ref, &angular_momentum_true, &whole_body_angular_velocity_true,
                   &capture_point, &push_force})
    m->setZero(3, ticks);
  base_quat_true.setZero(4, ticks);
  base_quat_est.setZero(4, ticks);
  for (VecX* v : {&orientation_error, &energy, &push_recovery, &tick_us, &qp_iterations, &qp_failures, &wbc_limit_violation,
                   &wbc_status, &status})
    v->setZero(ticks);
  wbc_wrench.setZero(12, ticks);
  momentum.setZero(8, ticks);
  foot_tilt.setZero(3, ticks);
  recovery_step.setZero(8, ticks);
  support_base.setZero(6, ticks);
  gait.setZero(4, ticks);
  foot_ref.setZero(6, ticks);
  foot_est.setZero(6, ticks);
  foot_true.setZero(6, ticks);
  torso.setZero(6, ticks);
  ft_wrench.setZero(12, ticks);
  contact.setZero(2, ticks);
  stage_us.setZero(kStages, ticks);
  command.setZero(num_actuators, ticks);
  joint_torque.setZero(num_actuators, ticks);
  num_frames = 0;
  const int frames = video_fps > 0.0 && ticks > 0 ? static_cast<int>(std::floor(ticks * dt * video_fps)) + 2 : 0;
  qpos_frames.setZero(nq, frames);
  qpos_frame_tick.setZero(frames);
}

ClosedLoopSimulation::ClosedLoopSimulation(MujocoRobot& robot, BalanceController& controller, FallCriteria fall)
    : robot_(robot),
      controller_(controller),
      fall_(fall),
      ankle_{} {
  if (robot.numActuators() != controller.numActuators())
    throw std::invalid_argument("ClosedLoopSimulation: robot has " + std::to_string(robot.numActuators()) +
                                " actuators, controller expects " + std::to_string(controller.numActuators()));
  const std::vector<std::string>& names = controller.config().actuator_names;
  const char* side[2] = {"left", "right"};
  for (int k = 0; k < 2; ++k) {
    if (controller.config().wbc.ankles[k].kind != AnkleKind::kParallel) continue;  // serial: no cranks
    crank_[k][0] = actuatorIndex(names, std::string(side[k]) + "_ankle_crank_a");
    crank_[k][1] = actuatorIndex(names, std::string(side[k]) + "_ankle_crank_b");
    ankle_[k].emplace(controller.config().ankle_geometry[k]);
  }
}

void ClosedLoopSimulation::setSettleHold(const VecX& kp, const VecX& kd, const VecX& torque) {
  const int nu = robot_.numActuators();
  if (kp.size() != nu || kd.size() != nu || (torque.size() != 0 && torque.size() != nu))
    throw std::invalid_argument("ClosedLoopSimulation::setSettleHold: kp / kd / torque have sizes " +
                                std::to_string(kp.size()) + " / " + std::to_string(kd.size()) + " / " +
                                std::to_string(torque.size()) + ", expected the robot's " + std::to_string(nu) +
                                " actuators (torque may be empty)");
  if (!kp.allFinite() || !kd.allFinite() || !torque.allFinite() || (kp.array() < 0.0).any() ||
      (kd.array() < 0.0).any())
    throw std::invalid_argument("ClosedLoopSimulation::setSettleHold: expected finite gains >= 0 and a finite torque");
  settle_kp_ = kp;
  settle_kd_ = kd;
  settle_torque_ = torque.size() == nu ? torque : VecX::Zero(nu);
}

ClosedLoopSummary ClosedLoopSimulation::run(double duration, const std::vector<Push>& pushes, ClosedLoopLog* log) {
  if (begin(duration, pushes, log)) advance(duration);
  return summary();
}

bool ClosedLoopSimulation::begin(double max_duration, const std::vector<Push>& pushes, ClosedLoopLog* log) {
  const int nu = robot_.numActuators();
  dt_ = robot_.timestep();
  ticks_ = static_cast<int>(std::lround(max_duration / dt_));
  k_ = n_ = next_frame_tick_ = 0;
  fell_ = false;
  fall_reason_.clear();
  wall_s_ = sum_v2_ = sum_ang2_ = 0.0;
  min_cp_margin_ = std::numeric_limits<double>::infinity();
  max_energy_ = -std::numeric_limits<double>::infinity();
  fall_predicted_ = false;
  pushes_ = pushes;
  log_ = log;
  frame_.resize(nu);
  cmd_.resize(nu);
  // fresh buffers (not assign()): the allocation count of a run does not depend on the previous run
  tick_us_ = std::vector<double>(static_cast<std::size_t>(std::max(ticks_, 1)), 0.0);
  for (auto& v : stage_us_) v = std::vector<double>(static_cast<std::size_t>(std::max(ticks_, 1)), 0.0);
  if (log_) log_->resize(ticks_, nu, robot_.nq(), dt_);

  // Settle the contacts in the nominal stance with a joint PD hold, then
  // activate the controller on a frame of the robot standing still.
  robot_.reset();
  robot_.readSensors(frame_);
  cmd_.position = frame_.encoder_position;
  cmd_.velocity.setZero();
  cmd_.torque.setZero();
  if (settle_kp_.size() == nu) {
    cmd_.kp = settle_kp_;
    cmd_.kd = settle_kd_;
    cmd_.torque = settle_torque_;
  } else {  // critically damped at kSettleBandwidth on each joint's own inertia: stable at any scale
    const VecX inertia = robot_.actuatorJointInertia();
    cmd_.kp = inertia * (kSettleBandwidth * kSettleBandwidth);
    cmd_.kd = inertia * (2.0 * kSettleBandwidth);
  }
  for (int i = 0; i < 200; ++i) {
    robot_.applyCommand(cmd_);
    robot_.step();
  }
  robot_.readSensors(frame_);
  begun_ = true;
  if (!controller_.activate(frame_)) {
    fell_ = true;
    fall_reason_ = "controller could not activate on the settled robot";
    return false;
  }
  pelvis_ = robot_.baseBodyId();
  com_start_ = robot_.comPosition();
  return true;
}

double ClosedLoopSimulation::advance(double seconds) {
  if (finished()) return time();
  const int end = std::min(ticks_, k_ + static_cast<int>(std::lround(seconds / dt_)));
  const auto wall0 = std::chrono::steady_clock::now();
  while (k_ < end && !fell_) tick();
  wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return time();
}

void ClosedLoopSimulation::tick() {
  const int k = k_;
  const double dt = dt_;
  ClosedLoopLog* log = log_;
  SensorFrame& frame = frame_;
  ActuatorCommand& cmd = cmd_;
  const double t = k * dt;
  const Vec3 f = pushForceAt(pushes_, t);
  robot_.applyExternalForce(pelvis_, f, Vec3::Zero());
  if (log && k >= next_frame_tick_ && log->num_frames < log->qpos_frames.cols()) {
    // ground truth at t = k·dt, video_fps frames per simulated second
    log->qpos_frames.col(log->num_frames) = robot_.qpos();
    log->qpos_frame_tick[log->num_frames] = k;
    ++log->num_frames;
    next_frame_tick_ = static_cast<int>(std::ceil(log->num_frames / (log->video_fps * dt) - 1e-9));
  }

  robot_.readSensors(frame);
  const auto c0 = std::chrono::steady_clock::now();
  const ControllerStatus status = controller_.update(frame, cmd);
  const auto c1 = std::chrono::steady_clock::now();
  robot_.applyCommand(cmd);
  robot_.step();
  const auto c2 = std::chrono::steady_clock::now();
  const std::size_t kk = static_cast<std::size_t>(k);
  tick_us_[kk] = std::chrono::duration<double, std::micro>(c1 - c0).count();
  {
    const BalanceTelemetry::StageTimes& st = controller_.telemetry().stage_us;
    const double stage[ClosedLoopLog::kStages] = {st.estimator_us,    st.dynamics_us,      st.momentum_us,
                                                  st.wbc_us,          st.indicators_us,    st.wbc_assemble_us,
                                                  st.wbc_qp_update_us, st.wbc_qp_solve_us,
                                                  std::chrono::duration<double, std::micro>(c2 - c1).count()};
    for (int i = 0; i < ClosedLoopLog::kStages; ++i) stage_us_[static_cast<std::size_t>(i)][kk] = stage[i];
    if (log)
      for (int i = 0; i < ClosedLoopLog::kStages; ++i) log->stage_us(i, k) = stage[i];
  }

  // evaluation on ground truth
  const BaseStateEkf& ekf = controller_.estimator();
  const Vec3 v_true = robot_.baseLinearVelocity();
  const Mat3 R_true = robot_.baseRotation();
  const double ang = rotationAngle(ekf.rotation().transpose() * R_true);
  sum_v2_ += (ekf.velocity() - v_true).squaredNorm();
  sum_ang2_ += ang * ang;
  ++n_;
  const BalanceIndicators& ind = controller_.telemetry().indicators;
  min_cp_margin_ = std::min(min_cp_margin_, ind.capture_point_margin);
  max_energy_ = std::max(max_energy_, ind.energy);
  fall_predicted_ = fall_predicted_ || ind.fall_predicted;
  if (log) {
    const BalanceTelemetry& tel = controller_.telemetry();
    log->capture_point.col(k) = Vec3(ind.capture_point.x(), ind.capture_point.y(), ind.capture_point_margin);
    log->energy[k] = ind.energy;
    log->push_recovery[k] = tel.push_recovery_level;
    log->foot_tilt.col(k) = Vec3(static_cast<double>(tel.foot_tilt_edge), tel.foot_tilt[0], tel.foot_tilt[1]);
    {
      const RecoveryStepState& rs = tel.recovery_step;
      auto c = log->recovery_step.col(k);
      c << (rs.active ? 1.0 : 0.0), static_cast<double>(rs.phase), static_cast<double>(static_cast<int>(rs.swing_side)),
          static_cast<double>(rs.steps), rs.plan.target_sole.x(), rs.plan.target_sole.y(), rs.plan.virtual_zmp.x(),
          rs.plan.virtual_zmp.y();
    }
    log->time[k] = t;
    log->base_position_true.col(k) = robot_.basePosition();
    log->base_position_est.col(k) = ekf.position();
    log->base_velocity_true.col(k) = v_true;
    log->base_velocity_est.col(k) = ekf.velocity();
    log->orientation_error[k] = ang;
    log->com_true.col(k) = robot_.comPosition();
    log->com_ref.col(k) = tel.p_com_ref;
    log->com_est.col(k) = tel.p_com;
    log->com_velocity_true.col(k) = robot_.comVelocity();  // also runs mj_subtreeVel
    {
      // whole-body inertia about the CoM: Σ R_i I_i R_iᵀ + m_i (|r_i|² 1 − r_i r_iᵀ)
      const mjModel* mm = robot_.model();
      const mjData* md = robot_.data();
      const Vec3 com = robot_.comPosition();
      Mat3 I = Mat3::Zero();
      for (int b = 1; b < mm->nbody; ++b) {
        const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(md->ximat + 9 * b);
        const Vec3 d(mm->body_inertia[3 * b], mm->body_inertia[3 * b + 1], mm->body_inertia[3 * b + 2]);
        const Vec3 r = Eigen::Map<const Vec3>(md->xipos + 3 * b) - com;
        I.noalias() += R * d.asDiagonal() * R.transpose();
        I += mm->body_mass[b] * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
      }
      const Vec3 L = Eigen::Map<const Vec3>(md->subtree_angmom + 3 * pelvis_);
      log->angular_momentum_true.col(k) = L;
      log->whole_body_angular_velocity_true.col(k) = I.ldlt().solve(L);
    }
    log->com_velocity_est.col(k) = tel.v_com;
    log->com_velocity_ref.col(k) = controller_.references().v_com;
    log->base_quat_true.col(k) = robot_.baseQuaternion();
    log->base_quat_est.col(k) = wxyz(Eigen::Quaterniond(ekf.rotation()));
    log->zmp.col(k) = tel.zmp;
    if (walking_) {
      const WalkingTelemetry& wt = walking_->telemetry();
      log->zmp_ref.col(k) = wt.zmp_ref;
      log->zmp_measured.col(k) = wt.zmp_measured;
      log->gait(0, k) = static_cast<double>(wt.phase);
      log->gait(1, k) = wt.step_index;
      log->gait(2, k) = wt.plan_age;
      log->gait(3, k) = walking_->mpcRequest().valid ? 1.0 : 0.0;
      const SupportBaseSteppingState& sb = walking_->supportBase();
      log->support_base(0, k) = sb.active ? 1.0 : 0.0;
      log->support_base(1, k) = sb.steps;
      log->support_base(2, k) = sb.capture_distance;
      log->support_base(3, k) = sb.swing_duration;
      log->support_base.col(k).tail<2>() = sb.plan.target_zmp_point;
    } else {
      log->zmp_ref.col(k) = Vec3(tel.p_com_ref.x(), tel.p_com_ref.y(), tel.zmp.z());
      log->zmp_measured.col(k).setConstant(std::numeric_limits<double>::quiet_NaN());  // walking only
    }
    log->wbc_wrench.col(k).head<6>() = tel.wrench[0];
    log->wbc_wrench.col(k).tail<6>() = tel.wrench[1];
    log->momentum.col(k).head<3>() = tel.momentum.l_dot_ref;
    log->momentum.col(k).segment<2>(3) = tel.momentum.tau_ankle;
    log->momentum.col(k).segment<2>(5) = tel.momentum.tau_hip;
    log->momentum(7, k) = tel.momentum.hip_strategy ? 1.0 : 0.0;
    log->torso.col(k).head<3>() = tel.torso_error;
    log->torso.col(k).tail<3>() = tel.torso_rate_ref;
    for (int s = 0; s < 2; ++s) {
      log->ft_wrench.col(k).segment<3>(6 * s) = frame.foot[s].force;
      log->ft_wrench.col(k).segment<3>(6 * s + 3) = frame.foot[s].torque;
      log->contact(s, k) = tel.contact[s] ? 1.0 : 0.0;
      log->foot_ref.col(k).segment<3>(3 * s) = controller_.references().p_foot[s];
      log->foot_est.col(k).segment<3>(3 * s) = tel.p_sole[s];
      log->foot_true.col(k).segment<3>(3 * s) = robot_.solePosition(s);
    }
    log->tick_us[k] = tick_us_[kk];
    log->qp_iterations[k] = tel.qp_iterations;
    log->qp_failures[k] = static_cast<double>(tel.qp_failures);
    log->wbc_limit_violation[k] = tel.wbc_limit_violation;
    log->wbc_status[k] = static_cast<double>(tel.wbc_status);
    log->status[k] = static_cast<double>(status);
    log->command.col(k) = cmd.torque;
    log->joint_torque.col(k) = cmd.torque;
    for (int s = 0; s < 2; ++s) {
      const int a = crank_[s][0], b = crank_[s][1];
      if (a < 0 || b < 0) continue;
      const Vec2 theta(frame.encoder_position[a], frame.encoder_position[b]);
      Vec2 q_ankle;
      Mat2 J_a;
      double tau_roll = std::numeric_limits<double>::quiet_NaN(), tau_pitch = tau_roll;
      if (ankle_[s]->forward(theta, q_ankle) != AnkleStatus::kOutsideWorkspace &&
          ankle_[s]->jacobian(theta, q_ankle, J_a) != AnkleStatus::kOutsideWorkspace) {
        const Vec2 tq = ParallelAnkle::ankleTorque(J_a, Vec2(cmd.torque[a], cmd.torque[b]));
        tau_roll = tq[0];
        tau_pitch = tq[1];
      }
      log->joint_torque(a, k) = tau_roll;
      log->joint_torque(b, k) = tau_pitch;
    }
    log->push_force.col(k) = f;
    log->size = k + 1;
  }
  ++k_;
  if (const char* reason = fallReason(robot_, fall_)) {
    fell_ = true;
    fall_reason_ = reason;  // once per run (the loop stops here)
  }
}

ClosedLoopSummary ClosedLoopSimulation::summary() const {
  ClosedLoopSummary summary;
  summary.fell = fell_;
  summary.fall_reason = fall_reason_;
  if (!begun_ || k_ == 0) return summary;
  const std::size_t m = static_cast<std::size_t>(k_);
  const std::vector<double> tick_us(tick_us_.begin(), tick_us_.begin() + static_cast<std::ptrdiff_t>(m));
  summary.duration_s = n_ * dt_;
  summary.wall_s = wall_s_;
  summary.realtime_factor = wall_s_ > 0.0 ? summary.duration_s / wall_s_ : 0.0;
  summary.tick_us_median = percentile(tick_us, 0.5);
  summary.tick_us_p99 = percentile(tick_us, 0.99);
  for (int i = 0; i < ClosedLoopLog::kStages; ++i) {
    const std::vector<double>& v = stage_us_[static_cast<std::size_t>(i)];
    summary.stage_us_median[static_cast<std::size_t>(i)] =
        percentile(std::vector<double>(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m)), 0.5);
  }
  summary.qp_failures = controller_.telemetry().qp_failures;
  summary.qp_relaxed_solves = controller_.telemetry().qp_relaxed_solves;
  summary.estimator_slips = controller_.estimator().status().slips;
  summary.estimator_touchdowns = controller_.estimator().status().touchdowns;
  summary.damping_ticks = controller_.telemetry().damping_ticks;
  summary.estimator_velocity_rmse_mps = n_ ? std::sqrt(sum_v2_ / n_) : 0.0;
  summary.estimator_orientation_rmse_deg = n_ ? std::sqrt(sum_ang2_ / n_) * 180.0 / 3.14159265358979323846 : 0.0;
  summary.com_drift_mm = (robot_.comPosition() - com_start_).norm() * 1000.0;
  summary.min_capture_point_margin_m = min_cp_margin_;
  summary.max_energy_J = max_energy_;
  summary.fall_predicted = fall_predicted_;
  return summary;
}

}  // namespace poise
