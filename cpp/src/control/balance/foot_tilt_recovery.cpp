#include "poise/control/balance/foot_tilt_recovery.hpp"

#include <algorithm>
#include <cmath>

#include "poise/common/config_error.hpp"

namespace poise {

void FootTiltConfig::validate() const {
  checkRanges("FootTiltConfig", *this);
  requireConfig(target_tilt < tilt_threshold, "FootTiltConfig", "target_tilt", target_tilt,
                "< tilt_threshold (" + configValueText(tilt_threshold) + " rad)");
  requireConfig(release_tilt < tilt_threshold, "FootTiltConfig", "release_tilt", release_tilt,
                "< tilt_threshold (" + configValueText(tilt_threshold) + " rad)");
}

FootTiltRecovery::FootTiltRecovery(const FootTiltConfig& config, const WbcSole& sole, double cop_margin, double mass,
                                   double gravity)
    : config_(config), sole_(sole), cop_margin_(cop_margin), mass_(mass), gravity_(gravity) {
  const double th = config_.tilt_threshold;
  kp_ = config_.stopper_stiffness > 0.0 ? config_.stopper_stiffness : mass_ * gravity_ * (sole_.toe + sole_.heel) / (th * th * th);
  kd_ = config_.stopper_damping;
}

void FootTiltRecovery::reset() noexcept {
  edge_ = SoleEdge::kNone;
  time_in_tilt_ = 0.0;
  theta_ = theta_dot_ = alpha_ref_ = alpha_min_ = alpha_max_ = {0.0, 0.0};
  progress_ = 0.0;
  returning_ = false;
  rise_ = rise_rate_ = 0.0;
  raised_ = false;
}

double FootTiltRecovery::pitchFromLevel(const Mat3& R) {
  // the sole's x axis below the horizontal: R = Ry(θ)·… gives x_z = −sin θ
  const Vec3 x = R.col(0);
  return std::atan2(-x.z(), x.head<2>().norm());
}

void FootTiltRecovery::update(const ReferenceContext& ctx) noexcept {
  if (!config_.enabled) return;
  const Vec2 h_raw = (ctx.R_sole_world[0].col(0) + ctx.R_sole_world[1].col(0)).head<2>();
  if (h_raw.norm() > 1e-6) heading_ = h_raw.normalized();
  const Vec2 centre = 0.5 * (ctx.p_sole_world[0] + ctx.p_sole_world[1]).head<2>();
  const double along = (ctx.p_com_world.head<2>() - centre).dot(heading_);  // CoM ahead of the sole frames [m]
  const double v_along = ctx.v_com_world.head<2>().dot(heading_);
  const double mid = 0.5 * (sole_.toe - sole_.heel);
  if (edge_ == SoleEdge::kNone) {
    const bool triggered = ctx.previous.valid && (ctx.previous.fall_predicted ||
                                                  ctx.previous.capture_point_margin < cop_margin_ + config_.trigger_margin);
    progress_ = std::clamp((along - mid) / ((along >= mid ? sole_.toe : -sole_.heel) - mid), 0.0, 1.0);
    // the edge the capture point lies beyond (sagittal: ahead of or behind the soles more than beside them)
    const Vec2 d = ctx.previous.capture_point - centre;
    const double d_along = d.dot(heading_) - mid;
    const double d_lat = std::abs(d.x() * heading_.y() - d.y() * heading_.x());
    const double out_along = std::abs(d_along) - 0.5 * (sole_.toe + sole_.heel);
    const Vec2 separation = (ctx.p_sole_world[0] - ctx.p_sole_world[1]).head<2>();
    const double out_lat = d_lat - 0.5 * std::abs(separation.x() * heading_.y() - separation.y() * heading_.x()) -
                           sole_.half_width;
    if (!triggered || out_along <= 0.0 || out_along < out_lat) return;
    edge_ = d_along > 0.0 ? SoleEdge::kToe : SoleEdge::kHeel;
    time_in_tilt_ = 0.0;
    returning_ = false;
  }
  const double s = edge_ == SoleEdge::kToe ? 1.0 : -1.0;
  const double x_edge = edge_ == SoleEdge::kToe ? sole_.toe : -sole_.heel;
  time_in_tilt_ += ctx.dt;
  progress_ = std::clamp((along - mid) / (x_edge - mid), 0.0, 1.0);
  // the equivalent pendulum from the edge (mid-point of the two feet's edges) to the CoM
  Vec3 p_edge = Vec3::Zero();
  for (int k = 0; k < 2; ++k) p_edge += 0.5 * (ctx.p_sole_world[k] + ctx.R_sole_world[k].col(0) * x_edge);
  const double r2 = std::max((ctx.p_com_world - p_edge).squaredNorm(), 1e-4);
  const double inertia = mass_ * r2;
  const double th = config_.tilt_threshold;
  const double kd = kd_ > 0.0 ? kd_ : 2.0 * std::sqrt(3.0 * kp_ * th * th * inertia) / th;
  // the tilt law: θ_d until the CoM turns back from the edge (and its capture point is inside), then flat
  if (!returning_ && time_in_tilt_ >= config_.min_tilt_time && s * v_along < 0.0 &&
      ctx.previous.capture_point_margin > 0.0)
    returning_ = true;
  const double theta_d = returning_ ? 0.0 : (config_.target_tilt > 0.0 ? config_.target_tilt : 0.5 * th);
  const double height = std::max(ctx.p_com_world.z() - p_edge.z(), 1e-2);
  const double wt = config_.tilt_bandwidth > 0.0 ? config_.tilt_bandwidth : 3.0 * std::sqrt(gravity_ / height);
  bool flat = true;
  double mean = 0.0, mean_rate = 0.0;
  for (int k = 0; k < 2; ++k) {
    const double theta = s * pitchFromLevel(ctx.R_sole_world[k]);
    // the foot's pitch rate about its y axis from the estimated sole angular velocity (sign as θ)
    theta_dot_[k] = s * ctx.omega_sole_world[k].dot(ctx.R_sole_world[k].col(1));
    theta_[k] = theta;
    const double t = std::max(theta, 0.0);
    const double tau = -kp_ * t * t * t - (t > 0.0 && theta_dot_[k] > 0.0 ? t * kd * theta_dot_[k] : 0.0);
    const double law = wt * wt * (theta_d - theta) - 2.0 * wt * theta_dot_[k];
    alpha_ref_[k] = std::isfinite(tau) && std::isfinite(law) ? s * (law + tau / inertia) : 0.0;
    // θ stays in [0, θ_th] over the horizon at constant tilt acceleration a_t = s α
    const double T = config_.stopper_horizon;
    const double a_hi = 2.0 * (th - theta - theta_dot_[k] * T) / (T * T);
    const double a_lo = 2.0 * (-theta - theta_dot_[k] * T) / (T * T);
    alpha_min_[k] = s > 0.0 ? a_lo : -a_hi;
    alpha_max_[k] = s > 0.0 ? a_hi : -a_lo;
    flat = flat && theta < config_.release_tilt;
    mean += 0.5 * t;
    mean_rate += 0.5 * (t > 0.0 ? theta_dot_[k] : 0.0);
  }
  // the body rises with the feet (the virtual pendulum elongated over the edge, §II-B Fig. 2c)
  const double lever = std::abs(x_edge);
  rise_ = lever * std::sin(mean);
  rise_rate_ = lever * std::cos(mean) * mean_rate;
  if (returning_ && flat) {
    edge_ = SoleEdge::kNone;
    alpha_ref_ = {0.0, 0.0};
    rise_ = rise_rate_ = 0.0;
  }
}

void FootTiltRecovery::apply(WbcReferences& ref) noexcept {
  if (!config_.enabled) return;
  // the CoM height reference rises with the ankles while tilting, and is given back flat
  if (edge_ == SoleEdge::kNone && raised_) {
    ref.p_com.z() = z_stand_;
    ref.v_com.z() = vz_stand_;
    raised_ = false;
  } else if (edge_ != SoleEdge::kNone) {
    if (!raised_) {
      z_stand_ = ref.p_com.z();
      vz_stand_ = ref.v_com.z();
      raised_ = true;
    }
    ref.p_com.z() = z_stand_ + rise_;
    ref.v_com.z() = vz_stand_ + rise_rate_;
  }
  ref.tilt_edge = {edge_, edge_};
  ref.tilt_acceleration_ref = edge_ == SoleEdge::kNone ? std::array<double, 2>{{0.0, 0.0}} : alpha_ref_;
  if (edge_ != SoleEdge::kNone) {
    ref.tilt_acceleration_min = alpha_min_;
    ref.tilt_acceleration_max = alpha_max_;
  }
  // the CoM law stiffer along the heading as the CoM nears the edge
  const Vec3 h(heading_.x(), heading_.y(), 0.0);
  const Mat3 hh = h * h.transpose();
  const Mat3 S_p = Mat3::Identity() + (config_.stiffness_ratio - 1.0) * progress_ * hh;
  const Mat3 S_d = Mat3::Identity() + (config_.damping_ratio - 1.0) * progress_ * hh;
  ref.com_kp_scale = S_p * ref.com_kp_scale;
  ref.com_kd_scale = S_d * ref.com_kd_scale;
}

}  // namespace poise
