#include "poise/control/kinematic/embedded_motion_controller.hpp"

#include "poise/common/config_error.hpp"
#include "poise/estimation/so3.hpp"

#include <algorithm>
#include <cmath>

namespace poise {

void EmbeddedMotionConfig::validate() const {
  checkRanges("EmbeddedMotionConfig", *this);
  requireConfig(zmp_gain_scale < com_gain_scale, "EmbeddedMotionConfig", "zmp_gain_scale", zmp_gain_scale,
                "below com_gain_scale (" + std::to_string(com_gain_scale) + "): the CoM/ZMP loop is stable for k_c > k_z");
}

EmbeddedMotionController::EmbeddedMotionController(const RobotModel& model, const EmbeddedMotionConfig& config,
                                                   std::size_t torso_frame_id, double dt)
    : model_(model),
      config_((config.validate(), config)),
      jacobian_(model, torso_frame_id, config.damping, config.singular_value),
      dt_(dt) {
  const int nj = model.numJoints();
  task_.joint_velocity.setZero(nj);
  q_cmd_.setZero(nj);
  q_dot_.setZero(nj);
  v_.setZero(model.nv());
  // first-order low-pass, exact discretisation of 1 / (1 + s / (2π f_c))
  zmp_alpha_ = 1.0 - std::exp(-2.0 * M_PI * config.zmp_cutoff * dt);
  velocity_alpha_ = 1.0 - std::exp(-2.0 * M_PI * config.velocity_cutoff * dt);
}

void EmbeddedMotionController::activate(const VecX& q_joints, double com_height) {
  q_cmd_ = q_joints;
  q_dot_.setZero();
  v_.setZero();
  const double omega = std::sqrt(model_.gravity() / std::max(com_height, 1e-3));
  k_c_ = config_.com_gain_scale * omega;
  k_z_ = config_.zmp_gain_scale * omega;
  have_zmp_ = false;
  have_velocity_ = false;
  base_leg_ = 0;
  active_ = true;
}

void EmbeddedMotionController::restart(const VecX& q_joints) {
  if (q_joints.size() == q_cmd_.size() && q_joints.allFinite()) q_cmd_ = q_joints;
  q_dot_.setZero();
  have_zmp_ = false;
  have_velocity_ = false;
}

bool EmbeddedMotionController::update(const FloatingBaseDynamics& dyn, const WbcReferences& ref,
                                      const EmbeddedMotionInput& in) {
  if (!active_) return false;
  if (!ref.in_contact[0] && !ref.in_contact[1]) return false;
  if (!in.p_com.allFinite() || !in.v_com.allFinite() || !std::isfinite(in.ground_z)) return false;
  if (ref.in_contact[0] != ref.in_contact[1]) base_leg_ = ref.in_contact[0] ? 0 : 1;
  task_.base_leg = base_leg_;
  // the CoM/ZMP law
  if (in.zmp_valid && in.zmp.allFinite()) {
    zmp_filtered_ = have_zmp_ ? Vec3(zmp_filtered_ + zmp_alpha_ * (in.zmp - zmp_filtered_)) : in.zmp;
    have_zmp_ = true;
  }
  const double g = model_.gravity();
  const double h_ref = std::max(ref.p_com.z() - in.ground_z, 1e-3);
  const Vec2 zmp_ref = ref.p_com.head<2>() - ref.a_com.head<2>() * (h_ref / g);
  v_com_filtered_ = have_velocity_ ? Vec3(v_com_filtered_ + velocity_alpha_ * (in.v_com - v_com_filtered_)) : in.v_com;
  have_velocity_ = true;
  Vec3 c_dot = ref.v_com + k_c_ * (ref.p_com - in.p_com) + config_.com_damping * (ref.v_com - v_com_filtered_);
  if (have_zmp_) c_dot.head<2>() -= k_z_ * (zmp_ref - zmp_filtered_.head<2>());
  task_.com_velocity = c_dot;
  task_.torso_angular_velocity = ref.omega_torso;
  // the soles: a foot in contact stays; the swing foot follows its reference
  for (int k = 0; k < 2; ++k) {
    Vec6& x = task_.sole_twist[static_cast<std::size_t>(k)];
    if (ref.in_contact[static_cast<std::size_t>(k)]) {
      x.setZero();
      continue;
    }
    const Vec3 e_p = ref.p_foot[static_cast<std::size_t>(k)] - dyn.contactPosition(k);
    const Vec3 e_r = so3::log(ref.R_foot[static_cast<std::size_t>(k)] * dyn.contactRotation(k).transpose());
    x = ref.v_foot[static_cast<std::size_t>(k)];
    x.head<3>() += config_.foot_gain * e_p;
    x.tail<3>() += config_.foot_gain * e_r;
  }
  // the posture's rates (the legs' too: the bias of their damped solution)
  const int nj = model_.numJoints();
  const bool have_posture = ref.q_posture.size() == nj;
  const bool have_rate = ref.v_posture.size() == nj;
  for (int j = 0; j < nj; ++j) {
    const double q_ref = have_posture ? ref.q_posture[j] : q_cmd_[j];
    const double v_ref = have_rate ? ref.v_posture[j] : 0.0;
    task_.joint_velocity[j] = v_ref + config_.posture_gain * (q_ref - q_cmd_[j]);
  }
  if (!jacobian_.solve(dyn, task_, v_)) return false;
  // integrate within the joint limits (and their rates)
  const VecX& lo = model_.jointLowerLimits();
  const VecX& hi = model_.jointUpperLimits();
  const VecX& v_max = model_.jointVelocityLimits();
  for (int j = 0; j < nj; ++j) {
    double qd = v_[6 + j];
    if (v_max[j] > 0.0) qd = std::clamp(qd, -v_max[j], v_max[j]);
    const double q = std::clamp(q_cmd_[j] + qd * dt_, lo[j], hi[j]);
    q_dot_[j] = (q - q_cmd_[j]) / dt_;
    q_cmd_[j] = q;
  }
  return true;
}

}  // namespace poise
