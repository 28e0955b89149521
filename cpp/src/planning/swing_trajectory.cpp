#include "poise/planning/swing_trajectory.hpp"

#include "poise/common/config_error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace poise {

namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapToPi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a - kPi;
}

bool finite3(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

// Below this change of the target height, z is not re-fitted on a retarget
// (re-fitting the same boundary data over a short remaining time only adds
// round-off) [m].
constexpr double kHeightChangeEps = 1e-9;

// Slack on time comparisons of clocks accumulated from ticks [s].
constexpr double kTimeEps = 1e-9;

}  // namespace

// ---------------------------------------------------------------- QuinticSegment

void QuinticSegment::fit(double t_start, double h, double p0, double v0, double a0, double p1, double v1,
                         double a1) {
  t0 = t_start;
  duration = h;
  // With u_k = c_k h^k, the end conditions are linear in (u3, u4, u5):
  //   u3 + u4 + u5 = D,  3u3 + 4u4 + 5u5 = V h,  6u3 + 12u4 + 20u5 = A h²
  // for D = p1 − (p0 + v0 h + a0 h²/2), V = v1 − (v0 + a0 h), A = a1 − a0.
  const double D = p1 - (p0 + v0 * h + 0.5 * a0 * h * h);
  const double Vh = (v1 - (v0 + a0 * h)) * h;
  const double Ah2 = (a1 - a0) * h * h;
  const double u3 = 10.0 * D - 4.0 * Vh + 0.5 * Ah2;
  const double u4 = -15.0 * D + 7.0 * Vh - Ah2;
  const double u5 = 6.0 * D - 3.0 * Vh + 0.5 * Ah2;
  const double h2 = h * h, h3 = h2 * h;
  c = {p0, v0, 0.5 * a0, u3 / h3, u4 / (h3 * h), u5 / (h3 * h2)};
}

void QuinticSegment::eval(double t, double& p, double& v, double& a) const {
  const double tau = std::clamp(t - t0, 0.0, duration);
  p = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
  v = c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
  a = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
}

// ---------------------------------------------------------------- config

void SwingTrajectoryConfig::validate(const char* prefix) const {
  checkRanges(prefix, *this);
  requireConfigRange(prefix, "horizontal_finish_phase", horizontal_finish_phase, std::max(0.5, apex_phase), 1.0,
                     "in [max(0.5, apex_phase), 1]");
  const double stop = touchdown_descent_speed * touchdown_descent_speed / (2.0 * late_descent_acceleration);
  if (!std::isfinite(max_late_descent) || max_late_descent <= 0.0 || max_late_descent > 0.2 ||
      max_late_descent < stop) {
    std::ostringstream os;
    os << "in [max(touchdown_descent_speed² / (2 late_descent_acceleration) = " << stop << ", > 0), 0.2] m";
    const std::string s = os.str();
    throwConfigError(prefix, "max_late_descent", max_late_descent, s.c_str());
  }
}

// ---------------------------------------------------------------- trajectory

SwingTrajectory::SwingTrajectory(const SwingTrajectoryConfig& config) : config_(config) {
  config_.validate();
  // Late descent: speed (downward) u0 → u_peak → 0 at ±a, covering exactly D.
  const double u0 = config_.touchdown_descent_speed, uc = config_.late_descent_speed;
  const double a = config_.late_descent_acceleration, D = config_.max_late_descent;
  double peak = uc;
  const double d_first = std::abs(uc * uc - u0 * u0) / (2.0 * a);
  const double d_stop = uc * uc / (2.0 * a);
  if (u0 <= uc && d_first + d_stop > D) peak = std::sqrt(a * D + 0.5 * u0 * u0);  // triangular: never cruises
  const double d1 = std::abs(peak * peak - u0 * u0) / (2.0 * a);
  const double d3 = peak * peak / (2.0 * a);
  late_u0_ = u0;
  late_peak_ = peak;
  late_a1_ = peak >= u0 ? a : -a;
  late_t1_ = std::abs(peak - u0) / a;
  late_t2_ = std::max(0.0, D - d1 - d3) / peak;
  late_t3_ = peak / a;
}

void SwingTrajectory::lateDescent(double tau, double& dz, double& vz, double& az) const {
  // d: distance below the target (≥ 0), u: downward speed, on three constant-acceleration parts.
  tau = std::max(0.0, tau);
  const double a = config_.late_descent_acceleration;
  double d = 0.0, u = late_u0_, acc = 0.0;
  if (tau < late_t1_) {
    acc = late_a1_;
    u = late_u0_ + acc * tau;
    d = late_u0_ * tau + 0.5 * acc * tau * tau;
  } else {
    d = late_u0_ * late_t1_ + 0.5 * late_a1_ * late_t1_ * late_t1_;
    const double tc = tau - late_t1_;
    if (tc < late_t2_) {
      u = late_peak_;
      d += late_peak_ * tc;
    } else {
      d += late_peak_ * late_t2_;
      const double td = tc - late_t2_;
      if (td < late_t3_) {
        acc = -a;
        u = late_peak_ - a * td;
        d += late_peak_ * td - 0.5 * a * td * td;
      } else {  // at rest, max_late_descent below the target
        u = 0.0;
        d += 0.5 * late_peak_ * late_t3_;
      }
    }
  }
  dz = -d;
  vz = -u;
  az = -acc;
}

bool SwingTrajectory::start(const Vec3& p_start_world, double yaw_start, const Vec3& p_target_world,
                            double yaw_target, double duration) {
  if (!finite3(p_start_world) || !finite3(p_target_world) || !std::isfinite(yaw_start) ||
      !std::isfinite(yaw_target) || !std::isfinite(duration) || duration < 2.0 * config_.min_retarget_time ||
      duration > 10.0)
    return false;
  active_ = true;
  duration_ = duration;
  t_apex_ = config_.apex_phase * duration;
  t_horizontal_ = config_.horizontal_finish_phase * duration;
  z_start_ = p_start_world.z();
  p_target_world_ = p_target_world;
  yaw_target_ = yaw_start + wrapToPi(yaw_target - yaw_start);
  x_.fit(0.0, t_horizontal_, p_start_world.x(), 0.0, 0.0, p_target_world.x(), 0.0, 0.0);
  y_.fit(0.0, t_horizontal_, p_start_world.y(), 0.0, 0.0, p_target_world.y(), 0.0, 0.0);
  yaw_.fit(0.0, t_horizontal_, yaw_start, 0.0, 0.0, yaw_target_, 0.0, 0.0);
  z_has_lift_ = true;
  fitVertical(0.0, z_start_, 0.0, 0.0);
  return true;
}

void SwingTrajectory::fitVertical(double t, double z, double vz, double az) {
  z_apex_ = std::max(z_start_, p_target_world_.z()) + config_.apex_height;
  const double v_td = -config_.touchdown_descent_speed;
  if (z_has_lift_ && t_apex_ - t >= config_.min_retarget_time - kTimeEps) {
    z_lift_.fit(t, t_apex_ - t, z, vz, az, z_apex_, 0.0, 0.0);
    z_descent_.fit(t_apex_, duration_ - t_apex_, z_apex_, 0.0, 0.0, p_target_world_.z(), v_td, 0.0);
  } else {
    z_has_lift_ = false;
    z_descent_.fit(t, duration_ - t, z, vz, az, p_target_world_.z(), v_td, 0.0);
  }
}

bool SwingTrajectory::retarget(double t, const Vec3& p_target_world, double yaw_target) {
  if (!active_ || !finite3(p_target_world) || !std::isfinite(yaw_target) || !std::isfinite(t) || t < 0.0 ||
      t_horizontal_ - t < config_.min_retarget_time - kTimeEps)
    return false;
  SwingSample now;
  sample(t, now);
  const double h = t_horizontal_ - t;
  const bool height_changed = std::abs(p_target_world.z() - p_target_world_.z()) > kHeightChangeEps;
  p_target_world_ = p_target_world;
  yaw_target_ = now.yaw_foot + wrapToPi(yaw_target - now.yaw_foot);
  x_.fit(t, h, now.p_foot_world.x(), now.v_foot_world.x(), now.a_foot_world.x(), p_target_world.x(), 0.0, 0.0);
  y_.fit(t, h, now.p_foot_world.y(), now.v_foot_world.y(), now.a_foot_world.y(), p_target_world.y(), 0.0, 0.0);
  yaw_.fit(t, h, now.yaw_foot, now.yaw_rate_foot, now.yaw_acceleration_foot, yaw_target_, 0.0, 0.0);
  if (height_changed) {
    if (z_has_lift_ && t >= t_apex_) z_has_lift_ = false;  // past the apex: re-fit the descent only
    fitVertical(t, now.p_foot_world.z(), now.v_foot_world.z(), now.a_foot_world.z());
  }
  return true;
}

bool SwingTrajectory::retime(double t, double duration) {
  if (!active_ || !std::isfinite(t) || !std::isfinite(duration) || t < 0.0 || duration > 10.0 ||
      config_.horizontal_finish_phase * duration - t < config_.min_retarget_time - kTimeEps)
    return false;
  SwingSample now;
  sample(t, now);
  duration_ = duration;
  t_horizontal_ = config_.horizontal_finish_phase * duration;
  const double h = t_horizontal_ - t;
  x_.fit(t, h, now.p_foot_world.x(), now.v_foot_world.x(), now.a_foot_world.x(), p_target_world_.x(), 0.0, 0.0);
  y_.fit(t, h, now.p_foot_world.y(), now.v_foot_world.y(), now.a_foot_world.y(), p_target_world_.y(), 0.0, 0.0);
  yaw_.fit(t, h, now.yaw_foot, now.yaw_rate_foot, now.yaw_acceleration_foot, yaw_target_, 0.0, 0.0);
  if (z_has_lift_ && t >= t_apex_) z_has_lift_ = false;  // past the apex: the descent only
  t_apex_ = config_.apex_phase * duration;
  fitVertical(t, now.p_foot_world.z(), now.v_foot_world.z(), now.a_foot_world.z());
  return true;
}

void SwingTrajectory::sample(double t, SwingSample& out) const {
  if (!active_) {
    out = SwingSample{};
    return;
  }
  t = std::isfinite(t) ? std::max(0.0, t) : 0.0;
  if (t > duration_) {
    out.p_foot_world.head<2>() = p_target_world_.head<2>();
    out.v_foot_world.head<2>().setZero();
    out.a_foot_world.head<2>().setZero();
    out.yaw_foot = yaw_target_;
    out.yaw_rate_foot = 0.0;
    out.yaw_acceleration_foot = 0.0;
    double dz, vz, az;
    lateDescent(t - duration_, dz, vz, az);
    out.p_foot_world.z() = p_target_world_.z() + dz;
    out.v_foot_world.z() = vz;
    out.a_foot_world.z() = az;
    return;
  }
  x_.eval(t, out.p_foot_world.x(), out.v_foot_world.x(), out.a_foot_world.x());
  y_.eval(t, out.p_foot_world.y(), out.v_foot_world.y(), out.a_foot_world.y());
  yaw_.eval(t, out.yaw_foot, out.yaw_rate_foot, out.yaw_acceleration_foot);
  const QuinticSegment& z = (z_has_lift_ && t < t_apex_) ? z_lift_ : z_descent_;
  z.eval(t, out.p_foot_world.z(), out.v_foot_world.z(), out.a_foot_world.z());
}

}  // namespace poise
