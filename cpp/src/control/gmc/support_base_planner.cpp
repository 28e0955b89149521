#include "poise/control/gmc/support_base_planner.hpp"

#include <algorithm>
#include <cmath>

#include "poise/common/config_error.hpp"
#include "poise/control/gmc/forcing_zmp.hpp"

namespace poise::gmc {

void SupportBasePlannerConfig::validate() const {
  constexpr const char* kOwner = "SupportBasePlannerConfig";
  checkRanges(kOwner, *this);
  requireConfig(max_swing_duration >= min_swing_duration, kOwner, "max_swing_duration", max_swing_duration,
                ">= min_swing_duration (" + std::to_string(min_swing_duration) + " s)");
  requireConfig(min_step_width < max_step_width, kOwner, "min_step_width", min_step_width,
                "< max_step_width (" + std::to_string(max_step_width) + " m)");
  requireConfigRange(kOwner, "zmp_offset_sole.x", zmp_offset_sole.x(), -0.5, 0.5, "in [-0.5, 0.5] m");
  requireConfigRange(kOwner, "zmp_offset_sole.y", zmp_offset_sole.y(), -0.5, 0.5, "in [-0.5, 0.5] m");
}

SupportBasePlanner::SupportBasePlanner(const SupportBasePlannerConfig& config, const GmcPdConfig& pd,
                                       const GlobalBody& body, double cm_height)
    : config_((config.validate(), config)), body_(body), law_(pd, body, cm_height) {}

Vec2 SupportBasePlanner::zmpPoint(const Vec3& p_sole, double yaw) const noexcept {
  return p_sole.head<2>() + Eigen::Rotation2Dd(yaw) * config_.zmp_offset_sole;
}

SupportBasePlan SupportBasePlanner::plan(const SupportBaseInput& in) const noexcept {
  SupportBasePlan out;
  const double t = in.time_to_touchdown;
  if (!in.cm.allFinite() || !in.cm_velocity.allFinite() || !in.stance_sole.allFinite() || !std::isfinite(in.stance_yaw) ||
      !std::isfinite(in.ground_z) || !std::isfinite(t) || !std::isfinite(in.swing_side))
    return out;
  const Vec2 p_stance = zmpPoint(in.stance_sole, in.stance_yaw);
  const double side = in.swing_side >= 0.0 ? 1.0 : -1.0;
  const Eigen::Rotation2Dd heading(in.stance_yaw);
  // The LIPM over the rest of the single support, the CoP held at stance_cop.
  const Vec2 cop = in.stance_cop.allFinite() ? in.stance_cop : p_stance;
  const double w = law_.pendulumFrequency(), tt = std::max(0.0, t);
  const double ch = std::cosh(w * tt), sh = std::sinh(w * tt);
  const Vec2 d0 = in.cm.head<2>() - cop, v0 = in.cm_velocity.head<2>();
  const Vec2 c_td = cop + d0 * ch + v0 * (sh / w);
  const Vec2 v_td = d0 * (w * sh) + v0 * ch;
  GlobalState s;
  s.cm = Vec3(c_td.x(), c_td.y(), in.cm.z());
  s.momentum = body_.mass * Vec3(v_td.x(), v_td.y(), in.cm_velocity.z());
  GlobalTargets target;
  target.cm = s.cm;  // at rest where the CM is at the touchdown: the law's momentum damping
  const GmcPdOutput law = law_.compute(s, target);
  Vec6 f = law.forcing;
  f.segment<3>(kTorque).setZero();  // the spin is not predicted
  const ForcingZmp z = forcingZmp(body_, s.cm, in.ground_z, f);
  if (law.status == GmcPdStatus::kNonFinite || !z.valid) return out;
  // The virtual support base's innermost point (the midpoint of the feet's ZMP points) at the virtual ZMP;
  // walking, the landing foot where the periodic gait has it relative to the DCM.
  const Vec2 wanted = in.dcm_offset.allFinite() ? Vec2(z.zmp - in.dcm_offset) : Vec2(2.0 * z.zmp - p_stance);
  Vec2 local = heading.inverse() * (wanted - p_stance);
  const Vec2 unclamped = local;
  local.x() = std::clamp(local.x(), -config_.max_step_length, config_.max_step_length);
  local.y() = side * std::clamp(side * local.y(), config_.min_step_width, config_.max_step_width);
  out.reach_limited = (local - unclamped).norm() > 1e-9;
  out.valid = true;
  out.virtual_zmp = z.zmp;
  out.cm_touchdown = c_td;
  out.capture_point_touchdown = c_td + v_td / w;
  out.target_zmp_point = p_stance + heading * local;
  const Vec2 sole = out.target_zmp_point - heading * config_.zmp_offset_sole;
  out.target_sole = Vec3(sole.x(), sole.y(), in.ground_z);
  return out;
}

double SupportBasePlanner::touchdownTime(const ConvexPolygon& stance_sole, const Vec2& zmp,
                                         const Vec2& zmp_velocity) const noexcept {
  const double t_min = config_.min_swing_duration, t_max = config_.max_swing_duration;
  return std::clamp(dangerTime(stance_sole, zmp, zmp_velocity, t_max), t_min, t_max);
}

double SupportBasePlanner::dangerTime(const ConvexPolygon& stance_sole, const Vec2& zmp, const Vec2& zmp_velocity,
                                      double horizon) const noexcept {
  if (!zmp.allFinite() || !zmp_velocity.allFinite() || !(horizon > 0.0)) return 0.0;
  // sd − margin is concave along the ray (a convex polygon's signed distance): bisect its first zero.
  const auto inside = [&](double t) { return stance_sole.signedDistance(zmp + zmp_velocity * t) > config_.danger_margin; };
  if (!inside(0.0)) return 0.0;
  if (inside(horizon)) return horizon;
  double lo = 0.0, hi = horizon;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (inside(mid) ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace poise::gmc
