#include "poise/control/balance/torso_attitude.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "poise/common/config_error.hpp"
#include "poise/estimation/so3.hpp"

namespace poise {

void TorsoAttitudeConfig::validate() const { checkRanges("TorsoAttitudeConfig", *this); }

Vec3 rollPitchYaw(const Mat3& R) {
  // R = R_z(yaw) R_y(pitch) R_x(roll)
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return Vec3(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
}

Mat3 eulerRateMap(const Vec3& rpy) {
  const double cp = std::cos(rpy[1]), sp = std::sin(rpy[1]), cy = std::cos(rpy[2]), sy = std::sin(rpy[2]);
  Mat3 T;
  T << cy * cp, -sy, 0.0, sy * cp, cy, 0.0, -sp, 0.0, 1.0;
  return T;
}

Vec3 wrapAngles(const Vec3& a) {
  constexpr double kPi = 3.14159265358979323846;
  Vec3 out;
  for (int i = 0; i < 3; ++i) out[i] = std::remainder(a[i], 2.0 * kPi);
  return out;
}

TorsoAttitude::TorsoAttitude(const TorsoAttitudeConfig& config, bool kinematic_controller, bool vibration_damping)
    : config_(config) {
  config_.validate();
  config_.ki = config.effectiveKi(kinematic_controller, vibration_damping);
}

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
  Vec3 w;
  if (config_.euler_rates) {
    const Vec3 phi = rollPitchYaw(R_world_torso);
    const Vec3 e = wrapAngles(rollPitchYaw(R_ref_) - phi);
    integral_ = (integral_ + e * dt).cwiseMax(-lim).cwiseMin(lim);
    w = eulerRateMap(phi) * (config_.kp * e + config_.ki * integral_) - config_.kd * omega_torso_world;
  } else {
    integral_ = (integral_ + error_ * dt).cwiseMax(-lim).cwiseMin(lim);
    w = config_.kp * error_ - config_.kd * omega_torso_world + config_.ki * integral_;
  }
  const double n = w.norm();
  if (n > config_.max_rate) w *= config_.max_rate / n;
  omega_d_ = w;
  R_d_ = so3::normalize(so3::exp(omega_d_ * dt) * R_d_);
  return true;
}

}  // namespace poise
