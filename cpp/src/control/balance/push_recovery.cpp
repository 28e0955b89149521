#include "poise/control/balance/push_recovery.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "poise/common/config_error.hpp"

namespace poise {

void PushRecoveryConfig::validate() const { checkRanges("PushRecoveryConfig", *this); }

PushRecoveryMode::PushRecoveryMode(const PushRecoveryConfig& config) : config_((config.validate(), config)) {}

void PushRecoveryMode::reset() {
  level_ = 0.0;
  since_recovered_ = 0.0;
  engaged_ = false;
  held_axis_.setZero();
}

double PushRecoveryMode::update(double capture_point_margin, double dt) {
  return update(capture_point_margin, Vec2::Zero(), Vec2::Zero(), dt);
}

double PushRecoveryMode::update(double capture_point_margin, const Vec2& v_com_xy, const Vec2& x_heading_xy,
                                double dt) {
  if (!config_.enabled || !(dt > 0.0) || !std::isfinite(dt)) return level_;
  const bool at_edge = !(capture_point_margin >= config_.trigger_margin);  // NaN: at the edge
  if (at_edge) {
    if (!engaged_) {
      ++engagements_;
      // a sagittal push: |cos(v, heading)| ≥ cos 45°
      const double speed = v_com_xy.norm(), heading = x_heading_xy.norm();
      const bool sagittal = speed >= 1e-3 && heading > 0.0 && std::isfinite(speed * heading) &&
                            std::abs(v_com_xy.dot(x_heading_xy)) >= std::sqrt(0.5) * speed * heading;
      if (sagittal)
        held_axis_ = Vec3(v_com_xy.x() / speed, v_com_xy.y() / speed, 0.0);
      else
        held_axis_.setZero();
    }
    engaged_ = true;
    since_recovered_ = 0.0;
  } else if (engaged_) {
    since_recovered_ += dt;
    if (since_recovered_ > config_.hold_time) engaged_ = false;
  }
  level_ = std::clamp(level_ + (engaged_ ? dt / config_.engage_time : -dt / config_.release_time), 0.0, 1.0);
  return level_;
}

void PushRecoveryMode::apply(WbcReferences& ref) const {
  const auto blend = [this](double k) { return 1.0 + level_ * (k - 1.0); };
  ref.torso_weight_scale = blend(config_.torso_weight_scale);
  ref.posture_weight_scale = blend(config_.posture_weight_scale);
  ref.waist_posture_weight_scale = ref.posture_weight_scale;
  ref.angular_momentum_weight_scale = blend(config_.angular_momentum_weight_scale);
  // the held roll row only while the mode acts (at level 0 it is the standing task's)
  ref.angular_momentum_held_axis = level_ > 0.0 ? held_axis_ : Vec3::Zero();
  ref.angular_momentum_held_weight_scale = blend(config_.held_roll_momentum_weight_scale);
  ref.angular_momentum_held_damping = level_ * config_.held_roll_momentum_damping;
  ref.com_weight_scale = blend(config_.com_weight_scale);
  ref.com_kp_scale = Mat3::Identity() * blend(config_.com_kp_scale);
  ref.com_kd_scale = Mat3::Identity() * blend(config_.com_kd_scale);
}

}  // namespace poise
