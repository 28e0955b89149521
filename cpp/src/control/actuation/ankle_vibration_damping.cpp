#include "poise/control/actuation/ankle_vibration_damping.hpp"

#include "poise/common/config_error.hpp"

#include <algorithm>
#include <cmath>

namespace poise {

void VibrationDampingConfig::validate() const { checkRanges("VibrationDampingConfig", *this); }

AnkleVibrationDamping::AnkleVibrationDamping(const VibrationDampingConfig& config, double dt)
    : config_((config.validate(), config)) {
  requireConfigRange("AnkleVibrationDamping", "dt", dt, 1e-5, 0.1, "in [1e-5, 0.1] s");
  const double a = 2.0 * M_PI * config.cutoff * dt;
  alpha_ = a / (1.0 + a);  // backward-Euler first order: y += α (x − y)
}

void AnkleVibrationDamping::reset() {
  omega_f_.setZero();
  started_ = false;
}

void AnkleVibrationDamping::update(const Vec3& omega_world) {
  if (!omega_world.allFinite()) return;
  omega_f_ = started_ ? Vec3(omega_f_ + alpha_ * (omega_world - omega_f_)) : omega_world;
  started_ = true;
}

Vec2 AnkleVibrationDamping::offset(const Vec3& a_roll, const Vec3& a_pitch, double share) const {
  if (!config_.enabled || !(share > 0.0)) return Vec2::Zero();
  const double s = std::min(share, 1.0);
  return Vec2(s * config_.gain_roll * a_roll.dot(omega_f_), s * config_.gain_pitch * a_pitch.dot(omega_f_));
}

}  // namespace poise
