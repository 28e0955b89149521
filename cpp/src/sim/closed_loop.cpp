#include "poise/sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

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
                   &capture_point, &push_force})
    m->setZero(3, ticks);
  base_quat_true.setZero(4, ticks);
  base_quat_est.setZero(4, ticks);
  for (VecX* v : {&orientation_error, &energy, &tick_us, &qp_iterations, &qp_failures, &wbc_status, &status})
    v->setZero(ticks);
  wbc_wrench.setZero(12, ticks);
  momentum.setZero(8, ticks);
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
      ankle_{{ParallelAnkle(controller.config().ankle_geometry[0]), ParallelAnkle(controller.config().ankle_geometry[1])}} {
  if (robot.numActuators() != controller.numActuators())
    throw std::invalid_argument("ClosedLoopSimulation: robot has " + std::to_string(robot.numActuators()) +
                                " actuators, controller expects " + std::to_string(controller.numActuators()));
  const std::vector<std::string>& names = controller.config().actuator_names;
  const char* side[2] = {"left", "right"};
  for (int k = 0; k < 2; ++k) {
    crank_[k][0] = actuatorIndex(names, std::string(side[k]) + "_ankle_crank_a");
    crank_[k][1] = actuatorIndex(names, std::string(side[k]) + "_ankle_crank_b");
  }
}

ClosedLoopSummary ClosedLoopSimulation::run(double duration, const std::vector<Push>& pushes, ClosedLoopLog* log) {
  const int nu = robot_.numActuators();
  const double dt = robot_.timestep();
  const int ticks = static_cast<int>(std::lround(duration / dt));
  SensorFrame frame;
  frame.resize(nu);
  ActuatorCommand cmd;
  cmd.resize(nu);
  std::vector<double> tick_us(static_cast<std::size_t>(std::max(ticks, 1)));
  std::array<std::vector<double>, ClosedLoopLog::kStages> stage_us;
  for (auto& s : stage_us) s.assign(static_cast<std::size_t>(std::max(ticks, 1)), 0.0);
  if (log) log->resize(ticks, nu, robot_.nq(), dt);

  // Settle the contacts in the nominal stance with a joint PD hold, then
  // activate the controller on a frame of the robot standing still.
  robot_.reset();
  robot_.readSensors(frame);
  cmd.position = frame.encoder_position;
  cmd.velocity.setZero();
  cmd.kp.setConstant(400.0);
  cmd.kd.setConstant(10.0);
  cmd.torque.setZero();
  for (int i = 0; i < 200; ++i) {
    robot_.applyCommand(cmd);
    robot_.step();
  }
  robot_.readSensors(frame);
  ClosedLoopSummary summary;
  if (!controller_.activate(frame)) {
    summary.fell = true;
    summary.fall_reason = "controller could not activate on the settled robot";
    return summary;
  }
  const int pelvis = robot_.bodyId("pelvis");
  const Vec3 com_start = robot_.comPosition();
  double sum_v2 = 0.0, sum_ang2 = 0.0;
  summary.min_capture_point_margin_m = std::numeric_limits<double>::infinity();
  summary.max_energy_J = -std::numeric_limits<double>::infinity();
  int n = 0;
  int next_frame_tick = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  for (int k = 0; k < ticks; ++k) {
    const double t = k * dt;
    const Vec3 f = pushForceAt(pushes, t);
    robot_.applyExternalForce(pelvis, f, Vec3::Zero());
    if (log && k >= next_frame_tick && log->num_frames < log->qpos_frames.cols()) {
      // ground truth at t = k·dt, video_fps frames per simulated second
      log->qpos_frames.col(log->num_frames) = robot_.qpos();
      log->qpos_frame_tick[log->num_frames] = k;
      ++log->num_frames;
      next_frame_tick = static_cast<int>(std::ceil(log->num_frames / (log->video_fps * dt) - 1e-9));
    }

    robot_.readSensors(frame);
    const auto c0 = std::chrono::steady_clock::now();
    const ControllerStatus status = controller_.update(frame, cmd);
    const auto c1 = std::chrono::steady_clock::now();
    robot_.applyCommand(cmd);
    robot_.step();
    const auto c2 = std::chrono::steady_clock::now();
    const std::size_t kk = static_cast<std::size_t>(k);
    tick_us[kk] = std::chrono::duration<double, std::micro>(c1 - c0).count();
    {
      const BalanceTelemetry::StageTimes& st = controller_.telemetry().stage_us;
      const double stage[ClosedLoopLog::kStages] = {st.estimator_us,    st.dynamics_us,      st.momentum_us,
                                                    st.wbc_us,          st.indicators_us,    st.wbc_assemble_us,
                                                    st.wbc_qp_update_us, st.wbc_qp_solve_us,
                                                    std::chrono::duration<double, std::micro>(c2 - c1).count()};
      for (int i = 0; i < ClosedLoopLog::kStages; ++i) stage_us[static_cast<std::size_t>(i)][kk] = stage[i];
      if (log)
        for (int i = 0; i < ClosedLoopLog::kStages; ++i) log->stage_us(i, k) = stage[i];
    }

    // evaluation on ground truth
    const BaseStateEkf& ekf = controller_.estimator();
    const Vec3 v_true = robot_.baseLinearVelocity();
    const Mat3 R_true = robot_.baseRotation();
    const double ang = rotationAngle(ekf.rotation().transpose() * R_true);
    sum_v2 += (ekf.velocity() - v_true).squaredNorm();
    sum_ang2 += ang * ang;
    ++n;
    const BalanceIndicators& ind = controller_.telemetry().indicators;
    summary.min_capture_point_margin_m = std::min(summary.min_capture_point_margin_m, ind.capture_point_margin);
    summary.max_energy_J = std::max(summary.max_energy_J, ind.energy);
    summary.fall_predicted = summary.fall_predicted || ind.fall_predicted;
    if (log) {
      const BalanceTelemetry& tel = controller_.telemetry();
      log->capture_point.col(k) = Vec3(ind.capture_point.x(), ind.capture_point.y(), ind.capture_point_margin);
      log->energy[k] = ind.energy;
      log->time[k] = t;
      log->base_position_true.col(k) = robot_.basePosition();
      log->base_position_est.col(k) = ekf.position();
      log->base_velocity_true.col(k) = v_true;
      log->base_velocity_est.col(k) = ekf.velocity();
      log->orientation_error[k] = ang;
      log->com_true.col(k) = robot_.comPosition();
      log->com_ref.col(k) = tel.p_com_ref;
      log->com_est.col(k) = tel.p_com;
      log->com_velocity_true.col(k) = robot_.comVelocity();
      log->com_velocity_est.col(k) = tel.v_com;
      log->com_velocity_ref.col(k) = controller_.references().v_com;
      log->base_quat_true.col(k) = robot_.baseQuaternion();
      log->base_quat_est.col(k) = wxyz(Eigen::Quaterniond(ekf.rotation()));
      log->zmp.col(k) = tel.zmp;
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
      }
      log->tick_us[k] = tick_us[static_cast<std::size_t>(k)];
      log->qp_iterations[k] = tel.qp_iterations;
      log->qp_failures[k] = static_cast<double>(tel.qp_failures);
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
        if (ankle_[s].forward(theta, q_ankle) != AnkleStatus::kOutsideWorkspace &&
            ankle_[s].jacobian(theta, q_ankle, J_a) != AnkleStatus::kOutsideWorkspace) {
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
    if (const char* reason = fallReason(robot_, fall_)) {
      summary.fall_reason = reason;
      summary.fell = true;
      tick_us.resize(static_cast<std::size_t>(k + 1));
      for (auto& v : stage_us) v.resize(static_cast<std::size_t>(k + 1));
      break;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  summary.duration_s = n * dt;
  summary.wall_s = wall;
  summary.realtime_factor = wall > 0.0 ? summary.duration_s / wall : 0.0;
  summary.tick_us_median = percentile(tick_us, 0.5);
  summary.tick_us_p99 = percentile(tick_us, 0.99);
  for (int i = 0; i < ClosedLoopLog::kStages; ++i)
    summary.stage_us_median[static_cast<std::size_t>(i)] = percentile(stage_us[static_cast<std::size_t>(i)], 0.5);
  summary.qp_failures = controller_.telemetry().qp_failures;
  summary.qp_relaxed_solves = controller_.telemetry().qp_relaxed_solves;
  summary.damping_ticks = controller_.telemetry().damping_ticks;
  summary.estimator_velocity_rmse_mps = n ? std::sqrt(sum_v2 / n) : 0.0;
  summary.estimator_orientation_rmse_deg = n ? std::sqrt(sum_ang2 / n) * 180.0 / 3.14159265358979323846 : 0.0;
  summary.com_drift_mm = (robot_.comPosition() - com_start).norm() * 1000.0;
  return summary;
}

}  // namespace poise
