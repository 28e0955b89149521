#include "poise/control/walking/support_base_stepping.hpp"

#include <algorithm>
#include <cmath>

#include "poise/common/config_error.hpp"
#include "poise/control/balance/balance_indicators.hpp"
#include "poise/control/balance/gait_references.hpp"

namespace poise {

void SupportBaseSteppingConfig::validate() const {
  checkRanges("SupportBaseSteppingConfig", *this);
  validateNested("SupportBaseSteppingConfig", "planner", planner);
  validateNested("SupportBaseSteppingConfig", "pd", pd);
}

namespace {
SupportBaseSteppingConfig withOffset(SupportBaseSteppingConfig c, const Vec2& zmp_offset_sole) {
  c.planner.zmp_offset_sole = zmp_offset_sole;
  c.validate();
  return c;
}
}  // namespace

SupportBaseStepping::SupportBaseStepping(const SupportBaseSteppingConfig& config, const Vec2& zmp_offset_sole,
                                         double ft_sensor_height, double min_force)
    : config_(withOffset(config, zmp_offset_sole)), ft_sensor_height_(ft_sensor_height), min_force_(min_force) {}

void SupportBaseStepping::activate(double mass, double gravity, double cm_height) {
  state_ = SupportBaseSteppingState{};
  zmp_.reset();
  planner_.reset();
  if (!config_.enabled) return;
  requireConfig(mass > 0.0, "SupportBaseStepping", "mass", mass, "> 0 kg");
  requireConfig(gravity > 0.0, "SupportBaseStepping", "gravity", gravity, "> 0 m/s^2");
  requireConfig(cm_height > 0.0, "SupportBaseStepping", "cm_height", cm_height, "> 0 m");
  planner_.emplace(config_.planner, config_.pd, gmc::GlobalBody{mass, gravity}, cm_height);
}

void SupportBaseStepping::endSwing() noexcept {
  state_.active = false;
  state_.capture_distance = 0.0;
  state_.swing_duration = 0.0;
}

void SupportBaseStepping::measure(const ReferenceContext& ctx) noexcept {
  // the rate through a first-order filter of a tenth of the pendulum's time constant (F/T noise)
  if (enabled()) zmp_.update(ctx, ft_sensor_height_, min_force_, 0.1 / planner_->pendulumFrequency());
}

gmc::SupportBasePlan SupportBaseStepping::planFor(const ReferenceContext& ctx, const SupportBaseSteppingInput& in,
                                                  double time_to_switch) const noexcept {
  const int st = footIndex(in.stance_side);
  gmc::SupportBaseInput pin;
  pin.cm = ctx.p_com_world;
  pin.cm_velocity = ctx.v_com_world;
  pin.stance_sole = ctx.p_sole_world[st];
  pin.stance_yaw = yawOf(ctx.R_sole_world[st]);
  pin.stance_cop = state_.cop;
  pin.ground_z = ctx.p_sole_world[st].z();
  pin.swing_side = in.stance_side == FootSide::kLeft ? -1.0 : 1.0;
  pin.time_to_touchdown = std::max(0.0, time_to_switch);
  pin.dcm_offset = in.dcm_offset;
  return planner_->plan(pin);
}

bool SupportBaseStepping::update(const ReferenceContext& ctx, const SupportBaseSteppingInput& in,
                                 SupportBaseSteppingOutput& out) noexcept {
  if (!enabled()) return false;
  const int st = footIndex(in.stance_side);
  const Vec3& p_st = ctx.p_sole_world[st];
  const Mat3& R_st = ctx.R_sole_world[st];
  const WbcSole& sole = ctx.sole;
  const double w = planner_->pendulumFrequency();
  const Vec2 cp_now = ctx.p_com_world.head<2>() + ctx.v_com_world.head<2>() / w;
  state_.cop = solePointNearest(p_st, R_st, sole.toe, sole.heel, sole.half_width, config_.planner.danger_margin, cp_now);
  const double t_left = std::max(0.0, in.swing_duration - in.time_in_phase);
  state_.plan = planFor(ctx, in, t_left + in.switch_delay);
  if (!state_.plan.valid || !in.mpc_target_sole.allFinite() || !std::isfinite(in.target_yaw)) return state_.active;
  state_.capture_distance = twoSoleHullDistance(p_st, R_st, in.mpc_target_sole, rotZ(in.target_yaw), sole.toe,
                                                sole.heel, sole.half_width, state_.plan.capture_point_touchdown);
  if (!state_.active && state_.capture_distance < config_.capture_margin) {
    state_.active = true;
    ++state_.steps;
  }
  if (!state_.active) return false;
  // When: a step that reaches where it must land on schedule keeps the schedule (a sooner touchdown also cuts the
  // lateral sway short); one that does not lands as the measured ZMP reaches the stance sole's dangerous zone,
  // never later than planned.
  double duration = in.swing_duration;
  if (config_.adapt_touchdown && zmp_.valid && state_.plan.reach_limited) {
    ConvexPolygon stance;
    stance.build(soleCorners(p_st, R_st, sole.toe, sole.heel, sole.half_width));
    const double t_danger = planner_->dangerTime(stance, zmp_.zmp, zmp_.velocity, t_left);
    duration = std::clamp(in.time_in_phase + t_danger, std::min(config_.planner.min_swing_duration, in.swing_duration),
                          in.swing_duration);
    if (duration < in.swing_duration) {
      const gmc::SupportBasePlan sooner = planFor(ctx, in, duration - in.time_in_phase + in.switch_delay);
      if (sooner.valid) state_.plan = sooner;
    }
  }
  state_.swing_duration = duration;
  out.target_sole = state_.plan.target_sole;
  out.swing_duration = duration;
  return true;
}

}  // namespace poise
