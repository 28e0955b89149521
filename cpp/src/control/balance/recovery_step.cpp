#include "poise/control/balance/recovery_step.hpp"

#include <algorithm>
#include <cmath>

#include "poise/common/config_error.hpp"
#include "poise/control/balance/balance_indicators.hpp"
#include "poise/control/balance/gait_references.hpp"

namespace poise {

void RecoveryStepConfig::validate() const {
  checkRanges("RecoveryStepConfig", *this);
  validateNested("RecoveryStepConfig", "gait", gait);
  validateNested("RecoveryStepConfig", "planner", planner);
  validateNested("RecoveryStepConfig", "pd", pd);
}

RecoveryStep::RecoveryStep(const RecoveryStepConfig& config, const gmc::GlobalBody& body, double ft_sensor_height)
    : config_((config.validate(), config)),
      body_(body),
      ft_sensor_height_(ft_sensor_height),
      scheduler_(config.gait) {
  requireConfig(body.mass > 0.0, "RecoveryStep", "mass", body.mass, "> 0 kg");
  requireConfig(body.gravity > 0.0, "RecoveryStep", "gravity", body.gravity, "> 0 m/s^2");
}

void RecoveryStep::activate(const ReferenceContext& ctx, const WbcReferences& ref) {
  state_ = RecoveryStepState{};
  zmp_.reset();
  landed_ = false;
  last_margin_ = 0.0;
  z_stand_ = ref.p_com.z();
  scheduler_.reset(ctx.p_sole_world[0], yawOf(ctx.R_sole_world[0]), ctx.p_sole_world[1], yawOf(ctx.R_sole_world[1]));
  const double h = ref.p_com.z() - 0.5 * (ctx.p_sole_world[0].z() + ctx.p_sole_world[1].z());
  if (!config_.enabled || !(h > 0.0)) return;
  planner_.emplace(config_.planner, config_.pd, body_, h);
  omega_ = planner_->pendulumFrequency();
}

bool RecoveryStep::trigger(const ReferenceContext& ctx, const WbcReferences& ref) noexcept {
  const double margin = ctx.previous.capture_point_margin;
  const bool falling = margin < last_margin_;
  last_margin_ = margin;
  if (!ctx.previous.valid || !(margin < -config_.trigger_margin) || !falling) return false;
  if (config_.require_fall_prediction && !ctx.previous.fall_predicted) return false;
  if (!ref.in_contact[0] || !ref.in_contact[1]) return false;  // a step starts from both feet
  const double yaw = std::atan2(ctx.R_sole_world[0](1, 0) + ctx.R_sole_world[1](1, 0),
                                ctx.R_sole_world[0](0, 0) + ctx.R_sole_world[1](0, 0));
  const Vec2 mid = 0.5 * (ctx.p_sole_world[0] + ctx.p_sole_world[1]).head<2>();
  const Vec2 local = Eigen::Rotation2Dd(-yaw) * (ctx.previous.capture_point - mid);
  FootSide side;
  if (std::abs(local.y()) > ctx.sole.half_width)
    side = local.y() > 0.0 ? FootSide::kLeft : FootSide::kRight;
  else
    side = ctx.normal_force[0] <= ctx.normal_force[1] ? FootSide::kLeft : FootSide::kRight;
  const int st = footIndex(otherSide(side));
  ConvexPolygon stance;
  const WbcSole& sole = ctx.sole;
  stance.build(soleCorners(ctx.p_sole_world[st], ctx.R_sole_world[st], sole.toe, sole.heel, sole.half_width));
  // A step the leg cannot make catch the fall is not taken: the ankles and the hip strategy do better than a
  // swing that unloads a foot for nothing. The touchdown the measured ZMP asks for first; if the capture point
  // would then be outside the support the step reaches, the shortest swing; if still, no step.
  state_.swing_side = side;
  yaw_step_ = yaw;
  const double t_zmp = zmp_.valid ? planner_->touchdownTime(stance, zmp_.zmp, zmp_.velocity) : config_.planner.min_swing_duration;
  const Vec2 cop = stanceCop(ctx, st);
  double t_ss = t_zmp;
  if (!catches(ctx, st, cop, t_ss)) {
    t_ss = config_.planner.min_swing_duration;
    if (t_ss >= t_zmp || !catches(ctx, st, cop, t_ss)) {
      ++state_.refused;
      return false;
    }
  }
  scheduler_.reset(ctx.p_sole_world[0], yawOf(ctx.R_sole_world[0]), ctx.p_sole_world[1], yawOf(ctx.R_sole_world[1]));
  if (!scheduler_.setStepTiming(t_ss, config_.gait.double_support_duration)) return false;
  scheduler_.requestStart(side);
  state_.active = true;
  state_.touchdown_time = t_ss;
  ++state_.steps;
  landed_ = false;
  p_com_stand_ = ref.p_com;
  t_step_ = 0.0;
  lowering_.fit(0.0, config_.gait.start_shift_duration + t_ss, ref.p_com.z(), 0.0, 0.0, z_stand_ - config_.com_lowering,
                0.0, 0.0);
  return true;
}

Vec2 RecoveryStep::stanceCop(const ReferenceContext& ctx, int stance) const noexcept {
  const Vec2& cp = ctx.previous.capture_point;
  if (!cp.allFinite()) return planner_->zmpPoint(ctx.p_sole_world[stance], yawOf(ctx.R_sole_world[stance]));
  const WbcSole& sole = ctx.sole;
  return solePointNearest(ctx.p_sole_world[stance], ctx.R_sole_world[stance], sole.toe, sole.heel, sole.half_width,
                          config_.planner.danger_margin, cp);
}

bool RecoveryStep::catches(const ReferenceContext& ctx, int stance, const Vec2& cop, double t_ss) const noexcept {
  const gmc::SupportBasePlan plan = planFor(ctx, cop, config_.gait.start_shift_duration + t_ss);
  if (!plan.valid) return false;
  return twoSoleHullDistance(ctx.p_sole_world[stance], ctx.R_sole_world[stance], plan.target_sole, rotZ(yaw_step_),
                             ctx.sole.toe, ctx.sole.heel, ctx.sole.half_width, plan.capture_point_touchdown) >= 0.0;
}

gmc::SupportBasePlan RecoveryStep::planFor(const ReferenceContext& ctx, const Vec2& cop,
                                           double time_to_touchdown) const noexcept {
  const int st = footIndex(otherSide(state_.swing_side));
  gmc::SupportBaseInput in;
  in.cm = ctx.p_com_world;
  in.cm_velocity = ctx.v_com_world;
  in.stance_sole = ctx.p_sole_world[st];
  in.stance_yaw = yaw_step_;  // the feet's heading at the trigger: a stance foot that turns does not turn the reach
  in.ground_z = ctx.p_sole_world[st].z();
  in.swing_side = state_.swing_side == FootSide::kLeft ? 1.0 : -1.0;
  in.stance_cop = cop;
  in.time_to_touchdown = time_to_touchdown;
  return planner_->plan(in);
}

void RecoveryStep::replan(const ReferenceContext& ctx, const Vec2& cop) noexcept {
  double t_td = 0.0;
  switch (gait_.phase) {
    case GaitPhase::kSingleSupport:
      t_td = gait_.time_to_touchdown;
      break;
    case GaitPhase::kStarting:
      t_td = gait_.time_to_liftoff + state_.touchdown_time;
      break;
    case GaitPhase::kStanding:  // before the landing, only the trigger's tick: the start requested, not begun
      t_td = config_.gait.start_shift_duration + state_.touchdown_time;
      break;
    default:
      return;  // landed
  }
  state_.plan = planFor(ctx, cop, t_td);
  if (!state_.plan.valid) return;
  const Vec3 target = state_.plan.target_sole - Vec3(0.0, 0.0, config_.swing_target_depth);
  scheduler_.setFootstepTarget(state_.swing_side, target, yaw_step_);  // frozen near the touchdown: kept as it was
}

void RecoveryStep::update(const ReferenceContext& ctx, WbcReferences& ref) noexcept {
  // the rate through a first-order filter of a tenth of the pendulum's time constant
  zmp_.update(ctx, ft_sensor_height_, config_.gait.contact.force_off, omega_ > 0.0 ? 0.1 / omega_ : 0.0);
  if (!config_.enabled || !planner_) return;
  // after a step the standing posture's joint angles no longer fit the feet: its task stays soft
  if (state_.steps > 0) ref.posture_weight_scale = config_.posture_weight_scale;
  if (!state_.active && !trigger(ctx, ref)) return;
  // the stance sole's point nearest the capture point: the plan's pivot and the CoM reference's, once per tick
  const Vec2 cop = landed_ ? Vec2::Zero() : stanceCop(ctx, footIndex(otherSide(state_.swing_side)));
  if (!landed_) replan(ctx, cop);
  const GaitInput in = gaitInput(ctx);
  scheduler_.update(in, gait_);
  // one step: the gait stops at its touchdown
  if (gait_.phase == GaitPhase::kSingleSupport && !gait_.stop_pending) scheduler_.requestStop();
  if (gait_.events.touchdown) landed_ = true;
  state_.phase = gait_.phase;

  gaitReferences(gait_, config_.gait.full_normal_force, ref);
  const SwingSample& l = gait_.feet[0].reference;
  const SwingSample& r = gait_.feet[1].reference;
  t_step_ += ctx.dt;
  double z = 0.0, vz = 0.0, az = 0.0;
  lowering_.eval(t_step_, z, vz, az);
  if (!landed_) {
    const Vec2 c = ctx.p_com_world.head<2>();
    ref.p_com = Vec3(c.x(), c.y(), z);
    ref.v_com = Vec3(ctx.v_com_world.x(), ctx.v_com_world.y(), vz);
    const Vec2 a = omega_ * omega_ * (c - cop);
    ref.a_com = Vec3(a.x(), a.y(), az);
  } else {
    const Vec2 mid = 0.5 * (planner_->zmpPoint(l.p_foot_world, l.yaw_foot) + planner_->zmpPoint(r.p_foot_world, r.yaw_foot));
    ref.p_com = Vec3(mid.x(), mid.y(), z);
    ref.v_com = Vec3(0.0, 0.0, vz);
    ref.a_com = Vec3(0.0, 0.0, az);
  }
  if (!ref.p_com.allFinite() || !ref.v_com.allFinite() || !ref.a_com.allFinite()) {
    ref.p_com = p_com_stand_;
    ref.v_com.setZero();
    ref.a_com.setZero();
  }
  // both feet stand where the step left them; the step hands back once the CoM has come to rest over them
  if (gait_.phase == GaitPhase::kStanding && ctx.v_com_world.head<2>().norm() < config_.settle_speed) state_.active = false;
}

}  // namespace poise
