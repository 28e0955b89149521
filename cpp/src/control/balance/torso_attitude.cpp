#include "poise/control/balance/torso_attitude.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "poise/common/config_error.hpp"
#include "poise/estimation/so3.hpp"

namespace poise {

void TorsoAttitudeConfig::validate() const { checkRanges("TorsoAttitudeConfig", *this); }

TorsoAttitude::TorsoAttitude(const TorsoAttitudeConfig& config) : config_(config) { config_.validate(); }

void TorsoAttitude::reset(const Mat3& R_world_torso_ref) {
  R_ref_ = R_world_torso_ref;
  R_d_ = R_world_torso_ref;
  omega_d_.setZero();
  error_.setZero();
  integral_.setZero();
}

bool TorsoAttitude::update(const Mat3& R_world_torso, const Vec3& omega_torso_world, double dt) {
  if (!(std::isfinite(dt) && dt > 0.0 && R_world_torso.allFinite() && omega_torso_world.allFinite())) {
    omega_d_.setZero();
    return false;
  }
  if (!config_.enabled) {
    R_d_ = R_ref_;
    omega_d_.setZero();
    error_ = so3::log(R_ref_ * R_world_torso.transpose());
    return true;
  }
  error_ = so3::log(R_ref_ * R_world_torso.transpose());
  const double lim = config_.integral_limit;
  integral_ = (integral_ + error_ * dt).cwiseMax(-lim).cwiseMin(lim);
  Vec3 w = config_.kp * error_ - config_.kd * omega_torso_world + config_.ki * integral_;
  const double n = w.norm();
  if (n > config_.max_rate) w *= config_.max_rate / n;
  omega_d_ = w;
  R_d_ = so3::normalize(so3::exp(omega_d_ * dt) * R_d_);
  return true;
}

}  // namespace poise
