// Walking-command saturation — see the header for the reachable set and the rates.
#include "poise/planning/walk_command.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "poise/common/config_error.hpp"
#include "poise/planning/lipm_mpc.hpp"

namespace poise {

namespace {

const char* const kOwner = "WalkCommandLimits";

bool finite(const WalkCommand& c) {
  return std::isfinite(c.forward) && std::isfinite(c.lateral) && std::isfinite(c.yaw_rate);
}

// x moved toward `to` by at most `step` (≥ 0).
double approach(double x, double to, double step) { return x + std::clamp(to - x, -step, step); }

// The translation (forward, lateral) projected onto the box of its yaw rate;
// true if it moved.
bool projectTranslation(const WalkCommandLimits& l, WalkCommand& c) {
  const double half = 0.5 * c.yaw_rate * l.step_duration;  // φ/2 [rad]
  double uf_max = 0.0, ul_max = 0.0;
  l.translationBox(2.0 * half, uf_max, ul_max);
  uf_max = std::max(uf_max, 0.0);
  ul_max = std::max(ul_max, 0.0);
  const double ch = std::cos(half), sh = std::sin(half);
  // u = R(φ/2) v, clamped, back by R(−φ/2)
  const double uf = ch * c.forward - sh * c.lateral, ul = sh * c.forward + ch * c.lateral;
  // inside up to round-off (the rotation there and back): unchanged, so that saturation is idempotent
  constexpr double kTol = 1e-12;  // [m/s]
  if (std::abs(uf) <= uf_max + kTol && std::abs(ul) <= ul_max + kTol) return false;
  const double uf_c = std::clamp(uf, -uf_max, uf_max), ul_c = std::clamp(ul, -ul_max, ul_max);
  c.forward = ch * uf_c + sh * ul_c;
  c.lateral = -sh * uf_c + ch * ul_c;
  return true;
}

}  // namespace

void WalkCommandLimits::translationBox(double step_yaw, double& max_u_forward, double& max_u_lateral) const noexcept {
  const double half_w = 0.5 * step_width;
  const double h = half_w * (1.0 - std::cos(step_yaw));  // how much the turn narrows the lateral step [m]
  max_u_forward = (forward_reach - half_w * std::abs(std::sin(step_yaw))) / step_duration;
  max_u_lateral = std::min((inward_reach - h) / step_duration, (outward_reach + h) / step_duration);
  // the speeds' own limits (equal to the box at φ = 0, where they bind only once a caller lowered them)
  max_u_forward = std::min(max_u_forward, max_forward_speed);
  max_u_lateral = std::min(max_u_lateral, max_lateral_speed);
}

WalkCommandLimits WalkCommandLimits::fromMpcConfig(const LipmMpcConfig& mpc) {
  mpc.validate();  // includes command_saturation < planned_step_fraction: a_f > 0
  WalkCommandLimits l;
  const double T = mpc.step_duration, s = mpc.command_saturation, w = mpc.step_width;
  const double E_1 = std::expm1(lipmOmega(mpc.gravity, mpc.z_com) * T);  // E − 1
  const double lateral_room = std::min(w - mpc.min_step_width, mpc.max_step_width - w);
  l.step_duration = T;
  l.step_width = w;
  l.forward_reach = s * mpc.max_step_length;
  l.inward_reach = s * (w - mpc.min_step_width);
  l.outward_reach = s * (mpc.max_step_width - w);
  l.max_forward_speed = s * mpc.max_step_length / T;
  l.max_lateral_speed = s * lateral_room / T;
  l.max_forward_acceleration = (mpc.planned_step_fraction - s) * mpc.max_step_length * E_1 / (T * T);
  l.max_lateral_acceleration = (1.0 - s) * lateral_room * E_1 / (T * T);
  // The yaw limit: σ θ_max, lowered (bisection) until the translation box is non-empty.
  double phi = s * mpc.max_step_yaw;
  double uf = 0.0, ul = 0.0;
  l.translationBox(phi, uf, ul);
  if (uf < 0.0 || ul < 0.0) {
    double lo = 0.0, hi = phi;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      l.translationBox(mid, uf, ul);
      (uf >= 0.0 && ul >= 0.0 ? lo : hi) = mid;
    }
    phi = lo;
  }
  l.max_yaw_rate = phi / T;
  l.max_yaw_acceleration = l.max_yaw_rate / T;
  l.validate();
  return l;
}

void WalkCommandLimits::validate() const {
  requireConfigRange(kOwner, "step_duration", step_duration, 1e-3, 5.0, "in [0.001, 5] s");
  requireConfigRange(kOwner, "step_width", step_width, 1e-6, 100.0, "in (0, 100] m");
  requireConfigRange(kOwner, "forward_reach", forward_reach, 1e-9, 100.0, "in (0, 100] m");
  if (!(std::isfinite(inward_reach) && inward_reach >= 0.0 && inward_reach < step_width))
    throwConfigError(kOwner, "inward_reach", inward_reach,
                     "in [0, step_width = " + std::to_string(step_width) + ") m (the feet must stay apart)");
  requireConfigRange(kOwner, "outward_reach", outward_reach, 0.0, 100.0, "in [0, 100] m");
  requireConfigRange(kOwner, "max_forward_speed", max_forward_speed, 1e-9, 1e3, "in (0, 1000] m/s");
  requireConfigRange(kOwner, "max_lateral_speed", max_lateral_speed, 0.0, 1e3, "in [0, 1000] m/s");
  requireConfigRange(kOwner, "max_yaw_rate", max_yaw_rate, 0.0, 1e3, "in [0, 1000] rad/s");
  requireConfigRange(kOwner, "max_forward_acceleration", max_forward_acceleration, 1e-9, 1e4, "in (0, 1e4] m/s²");
  requireConfigRange(kOwner, "max_lateral_acceleration", max_lateral_acceleration, max_lateral_speed > 0.0 ? 1e-9 : 0.0,
                     1e4, max_lateral_speed > 0.0 ? "in (0, 1e4] m/s²" : "in [0, 1e4] m/s²");
  requireConfigRange(kOwner, "max_yaw_acceleration", max_yaw_acceleration, max_yaw_rate > 0.0 ? 1e-9 : 0.0, 1e5,
                     max_yaw_rate > 0.0 ? "in (0, 1e5] rad/s²" : "in [0, 1e5] rad/s²");
}

std::uint32_t saturateWalkCommand(const WalkCommandLimits& limits, const WalkCommand& requested,
                                  WalkCommand& out) noexcept {
  if (!finite(requested)) {
    out = WalkCommand{};
    return kWalkCommandInvalid;
  }
  out = requested;
  std::uint32_t status = kWalkCommandOk;
  const double yaw = std::clamp(out.yaw_rate, -limits.max_yaw_rate, limits.max_yaw_rate);
  if (yaw != out.yaw_rate) status |= kWalkCommandSaturated;
  out.yaw_rate = yaw;
  if (projectTranslation(limits, out)) status |= kWalkCommandSaturated;
  return status;
}

std::uint32_t walkStartCommand(const WalkCommandLimits& limits, const WalkCommand& requested,
                               WalkCommand& out) noexcept {
  WalkCommand target;
  std::uint32_t status = saturateWalkCommand(limits, requested, target);
  const double T = limits.step_duration;
  out.forward = approach(0.0, target.forward, limits.max_forward_acceleration * T);
  out.lateral = approach(0.0, target.lateral, limits.max_lateral_acceleration * T);
  out.yaw_rate = approach(0.0, target.yaw_rate, limits.max_yaw_acceleration * T);
  projectTranslation(limits, out);
  if (out.forward != target.forward || out.lateral != target.lateral || out.yaw_rate != target.yaw_rate)
    status |= kWalkCommandRateLimited;
  return status;
}

WalkCommandLimiter::WalkCommandLimiter(const WalkCommandLimits& limits) : limits_(limits) { limits_.validate(); }

void WalkCommandLimiter::reset(const WalkCommand& applied) noexcept {
  saturateWalkCommand(limits_, applied, applied_);
  target_ = applied_;
  status_ = kWalkCommandOk;
}

std::uint32_t WalkCommandLimiter::start(const WalkCommand& requested) noexcept {
  saturateWalkCommand(limits_, requested, target_);
  status_ = walkStartCommand(limits_, requested, applied_);
  return status_;
}

std::uint32_t WalkCommandLimiter::update(const WalkCommand& requested, double dt) noexcept {
  std::uint32_t status = saturateWalkCommand(limits_, requested, target_);
  if (std::isfinite(dt) && dt > 0.0) {
    applied_.forward = approach(applied_.forward, target_.forward, limits_.max_forward_acceleration * dt);
    applied_.lateral = approach(applied_.lateral, target_.lateral, limits_.max_lateral_acceleration * dt);
    applied_.yaw_rate = approach(applied_.yaw_rate, target_.yaw_rate, limits_.max_yaw_acceleration * dt);
    // on the way the yaw rate and the translation move separately: keep the pair reachable
    projectTranslation(limits_, applied_);
  }
  if (applied_.forward != target_.forward || applied_.lateral != target_.lateral ||
      applied_.yaw_rate != target_.yaw_rate)
    status |= kWalkCommandRateLimited;
  status_ = status;
  return status;
}

}  // namespace poise
