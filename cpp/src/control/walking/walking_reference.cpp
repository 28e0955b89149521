#include "poise/control/walking/walking_reference.hpp"

#include "poise/common/config_error.hpp"
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "poise/control/balance/gait_references.hpp"
#include "poise/dynamics/zmp.hpp"

namespace poise {

namespace {

bool stepping(GaitPhase p) {
  return p == GaitPhase::kStarting || p == GaitPhase::kSingleSupport || p == GaitPhase::kDoubleSupport;
}

}  // namespace

void WalkingReferenceConfig::validate() const {
  gait.validate();
  constexpr const char* kOwner = "WalkingReferenceConfig";
  checkRanges(kOwner, *this);
  requireConfigRange(kOwner, "zmp_offset_sole.x", zmp_offset_sole.x(), -0.5, 0.5, "in [-0.5, 0.5] m");
  requireConfigRange(kOwner, "zmp_offset_sole.y", zmp_offset_sole.y(), -0.5, 0.5, "in [-0.5, 0.5] m");
  for (Eigen::Index i = 0; i < posture_offset_walking.size(); ++i) {
    requireConfigRange(kOwner, ("posture_offset_walking[" + std::to_string(i) + "]").c_str(), posture_offset_walking[i], -1.0, 1.0, "in [-1, 1] rad");
  }
  for (Eigen::Index i = 0; i < arm_swing.size(); ++i) {
    requireConfigRange(kOwner, ("arm_swing[" + std::to_string(i) + "]").c_str(), arm_swing[i], -5.0, 5.0, "in [-5, 5] rad/m");
  }
  validateNested(kOwner, "support_base", support_base);
  if (posture_offset_walking.size() > 0 && arm_swing.size() > 0 &&
      posture_offset_walking.size() != arm_swing.size())
    throw std::invalid_argument("WalkingReferenceConfig.arm_swing has " + std::to_string(arm_swing.size()) +
                                " entries: expected posture_offset_walking's " +
                                std::to_string(posture_offset_walking.size()) + " (both the posture's nv − 6)");
}

WalkingReference::WalkingReference(const WalkingReferenceConfig& config, PlanMailbox& mailbox)
    : config_((config.validate(), config)),
      mailbox_(mailbox),
      scheduler_(config.gait),
      omega_(std::sqrt(config.gravity / config.z_com)),
      q_stand_(VecX::Zero(std::max(config.posture_offset_walking.size(), config.arm_swing.size()))),
      support_base_(config.support_base, config.zmp_offset_sole, config.ft_sensor_height, config.gait.contact.force_off) {}

Vec2 WalkingReference::zmpPoint(const Vec3& p_sole_world, double yaw) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Vec2& o = config_.zmp_offset_sole;
  return Vec2(p_sole_world.x() + c * o.x() - s * o.y(), p_sole_world.y() + s * o.x() + c * o.y());
}

void WalkingReference::activate(const ReferenceContext& ctx, WbcReferences& ref) {
  t_ = 0.0;
  scheduler_.reset(ctx.p_sole_world[0], yawOf(ctx.R_sole_world[0]), ctx.p_sole_world[1], yawOf(ctx.R_sole_world[1]));
  GaitInput in;
  in.dt = 0.0;  // refused by the scheduler: writes the standing output without advancing
  in.normal_force = ctx.normal_force;
  scheduler_.update(in, gait_);
  while (mailbox_.fetch()) {
  }  // a plan posted before this walk is stale
  z_ground_ = 0.5 * (ctx.p_sole_world[0].z() + ctx.p_sole_world[1].z());
  vz_ground_ = az_ground_ = 0.0;
  comp_in_prev_.setZero();
  comp_hp_.setZero();
  comp_p_.setZero();
  comp_v_.setZero();
  comp_a_.setZero();
  com_height_ = ref.p_com.z() - z_ground_;
  walk_progress_.fit(0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);  // standing: no crouch, standing weights
  if (q_stand_.size() > 0) {
    if (ref.q_posture.size() != q_stand_.size()) {
      std::ostringstream os;
      os << "WalkingReferenceConfig." << (config_.arm_swing.size() > 0 ? "arm_swing" : "posture_offset_walking")
         << " has " << q_stand_.size()
         << " entries: expected the controller's posture size " << ref.q_posture.size() << " (nv − 6)";
      throw std::invalid_argument(os.str());
    }
    q_stand_ = ref.q_posture;
  }
  yaw_start_ = 0.0;
  double yaw_rate_unused = 0.0;
  heading(yaw_start_, yaw_rate_unused);  // with yaw_start_ = 0: the mean heading now
  c_stand_ = ref.p_com.head<2>();
  source_ = ComSource::kHold;
  have_plan_ = false;
  request_ = MpcRequest{};
  telemetry_ = WalkingTelemetry{};
  support_base_.activate(ctx.mass, config_.gravity, config_.z_com);
  have_mpc_target_ = have_dcm_offset_ = false;
  telemetry_.zmp_ref = Vec3(c_stand_.x(), c_stand_.y(), 0.5 * (ctx.p_sole_world[0].z() + ctx.p_sole_world[1].z()));
}

void WalkingReference::applyFootstep(const LipmPlan& plan, const ReferenceContext& ctx) {
  if (plan.footsteps_world.rows() < 1) return;
  const int s = plan.footstep_side[0];
  if (s != static_cast<int>(FootSide::kLeft) && s != static_cast<int>(FootSide::kRight)) return;
  const FootSide side = static_cast<FootSide>(s);
  // In the first half of a double support the plan's first footstep is the
  // foot that has just landed: nothing to re-target.
  if (!stepping(gait_.phase) || side != gait_.swing_side) return;
  const double yaw = plan.footstep_yaw[0];
  const double c = std::cos(yaw), sn = std::sin(yaw);
  const Vec2& o = config_.zmp_offset_sole;
  const double x_sole = plan.footsteps_world(0, 0) - (c * o.x() - sn * o.y());
  const double y_sole = plan.footsteps_world(0, 1) - (sn * o.x() + c * o.y());
  const Vec3 p_sole = swingTarget(side, x_sole, y_sole, ctx);
  mpc_target_sole_ = p_sole;
  mpc_target_yaw_ = yaw;
  mpc_target_side_ = side;
  have_mpc_target_ = true;
  // b: the plan's DCM at the ZMP's switch over its nominal first footstep (its anchoring), for this stance
  if (plan.stance_side == otherSide(side) && plan.com_position_world.rows() > 0 && plan.nominal_world.rows() > 0 &&
      plan.omega > 0.0) {
    dcm_offset_ = (plan.com_position_world.row(0) + plan.com_velocity_world.row(0) / plan.omega -
                   plan.nominal_world.row(0)).transpose();
    dcm_offset_stance_ = plan.stance_side;
    have_dcm_offset_ = dcm_offset_.allFinite();
  }
  if (support_base_.active()) return;  // this swing lands where support-base planning puts it
  const FootstepUpdate u = scheduler_.setFootstepTarget(side, p_sole, yaw);
  if (u == FootstepUpdate::kFrozen || u == FootstepUpdate::kInvalid) ++telemetry_.footsteps_rejected;
}

Vec3 WalkingReference::swingTarget(FootSide side, double x_sole, double y_sole, const ReferenceContext& ctx) const {
  const SwingSample& support = gait_.feet[footIndex(otherSide(side))].reference;
  // the step length along the support foot's heading
  const double step = std::abs(std::cos(support.yaw_foot) * (x_sole - support.p_foot_world.x()) +
                               std::sin(support.yaw_foot) * (y_sole - support.p_foot_world.y()));
  const double depth = config_.swing_target_depth +
                       config_.swing_depth_per_step_length * std::max(0.0, step - config_.swing_depth_step_length);
  // Below the support sole as estimated now, not as held since its touchdown: a foot landing
  // heel first holds a height a few mm above the flat foot's, and a target under it lands late
  // or not at all (the estimate of a flat support foot is stable to < 1 mm).
  const double z_support = ctx.p_sole_world[footIndex(otherSide(side))].z();
  return Vec3(x_sole, y_sole, (std::isfinite(z_support) ? z_support : support.p_foot_world.z()) - depth);
}

void WalkingReference::planSupportBase(const ReferenceContext& ctx) noexcept {
  support_base_.measure(ctx);
  if (gait_.phase != GaitPhase::kSingleSupport || gait_.touchdown_late) {
    support_base_.endSwing();
    return;
  }
  if (!support_base_.enabled() || !have_dcm_offset_ || dcm_offset_stance_ != gait_.stance_side) return;
  const FootSide side = gait_.swing_side;
  SupportBaseSteppingInput in;
  in.stance_side = gait_.stance_side;
  in.time_in_phase = gait_.time_in_phase;
  in.swing_duration = gait_.phase_duration;
  in.switch_delay = 0.5 * scheduler_.doubleSupportDuration();
  const bool mpc = have_mpc_target_ && mpc_target_side_ == side;
  in.mpc_target_sole = mpc ? mpc_target_sole_ : scheduler_.swingTrajectory().targetWorld();
  in.target_yaw = mpc ? mpc_target_yaw_ : scheduler_.swingTrajectory().targetYaw();
  in.dcm_offset = dcm_offset_;
  SupportBaseSteppingOutput out;
  if (!support_base_.update(ctx, in, out)) return;
  // refused near the touchdown (the swing frozen): it lands as it was going to
  if (out.swing_duration < gait_.phase_duration && scheduler_.shortenSwing(out.swing_duration)) {
    gait_.phase_duration = out.swing_duration;
    gait_.time_to_touchdown = std::max(0.0, out.swing_duration - gait_.time_in_phase);
  }
  scheduler_.setFootstepTarget(side, swingTarget(side, out.target_sole.x(), out.target_sole.y(), ctx), in.target_yaw);
  // this tick's swing sample: re-timed and re-targeted
  const int k = footIndex(side);
  scheduler_.swingTrajectory().sample(gait_.time_in_phase, gait_.feet[k].reference);
}

void WalkingReference::startPrimitive(const WbcReferences& ref) {
  const int st = footIndex(gait_.stance_side), sw = footIndex(gait_.swing_side);
  const Vec2 p_st = zmpPoint(gait_.feet[st].reference.p_foot_world, gait_.feet[st].reference.yaw_foot);
  const Vec2 p_sw = zmpPoint(gait_.feet[sw].reference.p_foot_world, gait_.feet[sw].reference.yaw_foot);
  const Vec2 d = p_sw - p_st;
  const double w = d.norm();
  const Vec2 u = w > 1e-6 ? Vec2(d / w) : Vec2(0.0, 1.0);
  t_start_ = t_;
  c_start_ = ref.p_com.head<2>();
  p_start_stance_ = p_st;
  t_switch_ = std::max(0.05, config_.gait.start_shift_duration - 0.5 * scheduler_.doubleSupportDuration());
  // Target: the periodic gait's DCM when the ZMP moves onto the stance foot,
  // ξ* = mid-point − u·v*/ω with v* = ω (w/2) tanh(ω T_s/2). From rest at c0
  // with the ZMP held at p_s: ξ(t) = p_s + (c0 − p_s) e^{ωt}, solved for p_s.
  const double v_star = omega_ * 0.5 * w * std::tanh(0.5 * omega_ * config_.step_duration);
  Vec2 xi_star = 0.5 * (p_st + p_sw) - u * (v_star / omega_);
  // along the start's velocity command: the periodic gait's DCM is b = v T_s / (e^{ω T_s} − 1) ahead
  // of the stance ZMP when the ZMP moves onto it (ξ_{k+1} − p_{k+1} = ξ_k − p_k for p_{k+1} = p_k + v T_s)
  double yaw = 0.0, yaw_rate = 0.0;
  heading(yaw, yaw_rate);
  yaw += yaw_start_;
  const Vec2 v_world = Eigen::Rotation2Dd(yaw) * v_start_heading_;
  const Vec2 b = v_world * (config_.step_duration / std::expm1(omega_ * config_.step_duration));
  xi_star += b;
  const double e = std::exp(omega_ * t_switch_);
  p_shift_ = (xi_star - c_start_ * e) / (1.0 - e);
  for (int i = 0; i < 2; ++i) {
    const Vec2 x = lipmInStep(omega_, Vec2(c_start_[i], 0.0), p_shift_[i], t_switch_);
    c_switch_[i] = x[0];
    v_switch_[i] = x[1];
  }
  source_ = ComSource::kStart;
  have_plan_ = false;
  refitWalkProgress(1.0, config_.gait.start_shift_duration);
}

void WalkingReference::refitWalkProgress(double target, double duration) {
  double p = 0.0, v = 0.0, a = 0.0;
  walk_progress_.eval(t_, p, v, a);  // from where it is now (a stop may interrupt a start)
  walk_progress_.fit(t_, duration, p, v, a, target, 0.0, 0.0);
}

void WalkingReference::comFromPrimitive(double t, Vec2& c, Vec2& v, Vec2& p) const {
  for (int i = 0; i < 2; ++i) {
    const Vec2 x = t < t_switch_ ? lipmInStep(omega_, Vec2(c_start_[i], 0.0), p_shift_[i], t)
                                 : lipmInStep(omega_, Vec2(c_switch_[i], v_switch_[i]), p_start_stance_[i], t - t_switch_);
    c[i] = x[0];
    v[i] = x[1];
  }
  p = t < t_switch_ ? p_shift_ : p_start_stance_;
}

void WalkingReference::startStop(const WbcReferences& ref) {
  Vec2 mid = Vec2::Zero();
  for (int k = 0; k < 2; ++k) mid += 0.5 * zmpPoint(gait_.feet[k].reference.p_foot_world, gait_.feet[k].reference.yaw_foot);
  t_stop_ = t_;
  for (int i = 0; i < 2; ++i)
    stop_[i].fit(0.0, config_.stop_duration, ref.p_com[i], ref.v_com[i], ref.a_com[i], mid[i], 0.0, 0.0);
  c_stand_ = mid;
  source_ = ComSource::kStop;
  have_plan_ = false;
  refitWalkProgress(0.0, config_.stop_duration);
}

void WalkingReference::writeRequest(const ReferenceContext& ctx, const WbcReferences& ref) {
  MpcRequest& r = request_;
  r.t_state = t_;
  r.c_com_world = ctx.p_com_world.head<2>();
  r.v_com_world = ctx.v_com_world.head<2>();
  r.c_ref_world = ref.p_com.head<2>();
  r.v_ref_world = ref.v_com.head<2>();
  const double half_next = 0.5 * scheduler_.doubleSupportDuration();
  r.valid = source_ != ComSource::kStop;
  FootSide stance = gait_.stance_side;
  switch (gait_.phase) {
    case GaitPhase::kSingleSupport:
      r.time_remaining = gait_.time_to_touchdown + half_next;
      break;
    case GaitPhase::kDoubleSupport: {
      // the middle of the planned double support (an on-schedule touchdown came touchdown_advance early)
      const double adv = gait_.touchdown_advance;
      const double half = adv + 0.5 * (gait_.phase_duration - adv);
      if (gait_.time_in_phase < half) {  // the ZMP is still on the trailing foot
        stance = gait_.swing_side;
        r.time_remaining = half - gait_.time_in_phase;
      } else {
        r.time_remaining = gait_.time_to_touchdown + half_next;
      }
      break;
    }
    case GaitPhase::kStarting:
      r.valid = r.valid && gait_.time_to_liftoff <= half_next;  // before: the gait initiation
      r.time_remaining = gait_.time_to_touchdown + half_next;
      break;
    default:
      r.valid = false;
      r.time_remaining = 0.0;
      break;
  }
  const SwingSample& s = gait_.feet[footIndex(stance)].reference;
  r.stance_side = stance;
  r.p_stance_world = zmpPoint(s.p_foot_world, s.yaw_foot);
  r.stance_yaw = s.yaw_foot;
}

double WalkingReference::meanFootYaw() const noexcept {
  const double l = gait_.feet[0].reference.yaw_foot, r = gait_.feet[1].reference.yaw_foot;
  // mean heading through the (wrapped) difference: support yaws are measured in (−π, π], swing
  // yaws unwrapped; Rz(yaw) is what matters, so a 2π jump of the value is harmless
  return l + 0.5 * std::remainder(r - l, 2.0 * M_PI);
}

void WalkingReference::heading(double& yaw, double& yaw_rate) const noexcept {
  yaw = meanFootYaw() - yaw_start_;
  yaw_rate = 0.5 * (gait_.feet[0].reference.yaw_rate_foot + gait_.feet[1].reference.yaw_rate_foot);
}

void WalkingReference::measuredZmp(const ReferenceContext& ctx, double z_ground) {
  constexpr double kMinForce = 15.0;  // [N] a swing foot's sole plate reads a few N of inertia
  poise::measuredZmp(ctx, config_.ft_sensor_height, kMinForce, z_ground, telemetry_.zmp_measured);
}

void WalkingReference::compensateAngularMomentum(const ReferenceContext& ctx, double com_height) noexcept {
  const double k = config_.angular_momentum_compensation;
  const Vec3& ld = ctx.l_dot_com_world;
  const double dt = ctx.dt;
  if (k <= 0.0 || !(ctx.mass > 0.0) || !(com_height > 1e-3) || !(dt > 0.0) || !ld.allFinite()) {
    comp_p_.setZero();
    comp_v_.setZero();
    comp_a_.setZero();
    comp_hp_.setZero();
    comp_in_prev_.setZero();
    return;
  }
  // the CoM acceleration that keeps the multi-body ZMP where the LIPM's is
  const double u_max = config_.compensation_max_acceleration;
  const Vec2 u = (Vec2(-ld.y(), ld.x()) / (ctx.mass * com_height)).cwiseMax(-u_max).cwiseMin(u_max);
  const double wc = 2.0 * M_PI * config_.compensation_cutoff_frequency;
  const double alpha = 1.0 / (1.0 + wc * dt);
  comp_hp_ = alpha * (comp_hp_ + u - comp_in_prev_);  // 1st-order high-pass (backward Euler)
  comp_in_prev_ = u;
  // δc̈ = k·u_hp − 2 ω_c δċ − ω_c² δc (semi-implicit Euler): → ∬ u above ω_c, → 0 below
  comp_a_ = k * comp_hp_ - 2.0 * wc * comp_v_ - wc * wc * comp_p_;
  comp_v_ += dt * comp_a_;
  comp_p_ += dt * comp_v_;
}

void WalkingReference::compensateZmpModel(const LipmPlan& plan, double age, const Vec2& c, const Vec2& v, const Vec2& a,
                                          const Vec2& p) noexcept {
  const ZmpModel model{config_.zmp_model_a_sagittal, config_.zmp_model_a_lateral, config_.zmp_model_b_sagittal,
                       config_.zmp_model_b_lateral};
  if (!model.enabled()) return;
  // a new segment when the plan's ZMP moves (a switch; also the first plan of a walk)
  if (!segment_valid_ || (p - segment_zmp_).norm() > 1e-6) {
    segment_valid_ = true;
    segment_zmp_ = p;
    segment_start_ = c;
    segment_t0_ = t_;
  }
  // the segment's end in this plan: row 0 after τ, row k + 1 at the end of step k + 1
  const int n = static_cast<int>(plan.footsteps_world.rows());
  if (n == 0 || plan.com_position_world.rows() < n + 1) return;
  double t_end = plan.time_remaining;
  int row = 0;
  if (age >= plan.time_remaining && plan.step_duration > 0.0) {
    const int k = std::min(n - 1, static_cast<int>((age - plan.time_remaining) / plan.step_duration));
    row = k + 1;
    t_end = plan.time_remaining + (k + 1) * plan.step_duration;
  }
  const double elapsed = t_ - segment_t0_;
  const double duration = elapsed + std::max(0.0, t_end - age);
  const Vec2 c_end = plan.com_position_world.row(row).transpose();
  zmpModelCompensation(model, meanFootYaw(), p, segment_start_, c_end, elapsed, duration, c, v, a, zmp_ff_p_, zmp_ff_v_,
                       zmp_ff_a_);
}

void WalkingReference::swingArms(WbcReferences& ref) const noexcept {
  const SwingSample& l = gait_.feet[0].reference;
  const SwingSample& r = gait_.feet[1].reference;
  const double yaw = meanFootYaw();
  const Vec2 along(std::cos(yaw), std::sin(yaw));
  const double lead = along.dot((r.p_foot_world - l.p_foot_world).head<2>());
  const double lead_rate = along.dot((r.v_foot_world - l.v_foot_world).head<2>());
  ref.q_posture.noalias() += lead * config_.arm_swing;
  if (ref.v_posture.size() == ref.q_posture.size()) ref.v_posture.noalias() = lead_rate * config_.arm_swing;
}

void WalkingReference::followGround(double dt) noexcept {
  // Target: the mean height of the held support poses (both in double
  // support, the stance foot in single support). A critically damped second
  // order follower (natural frequency ground_follow_frequency) makes a 2–3 mm
  // change at a touchdown a smooth CoM-height reference with v and a.
  double z_target = 0.0;
  int n = 0;
  for (int k = 0; k < 2; ++k) {
    if (!gait_.feet[k].in_contact || gait_.feet[k].swinging) continue;
    z_target += gait_.feet[k].reference.p_foot_world.z();
    ++n;
  }
  if (n == 0 || !(dt > 0.0)) return;
  z_target /= n;
  const double wn = 2.0 * M_PI * config_.ground_follow_frequency;
  az_ground_ = wn * wn * (z_target - z_ground_) - 2.0 * wn * vz_ground_;
  vz_ground_ += az_ground_ * dt;
  z_ground_ += vz_ground_ * dt;
}

void WalkingReference::update(const ReferenceContext& ctx, WbcReferences& ref) noexcept {
  t_ += ctx.dt;
  // 1. the newest plan, for the walk in progress
  if (mailbox_.fetch()) {
    const PlanMessage& msg = mailbox_.latest();
    if (msg.plan.status != LipmMpcStatus::kInvalidInput && stepping(gait_.phase) && source_ != ComSource::kStop) {
      have_plan_ = true;
      source_ = ComSource::kPlan;
      ++telemetry_.plans_used;
      applyFootstep(msg.plan, ctx);
    }
  }
  // 2. the phase machine on the measured forces and the estimated soles
  const GaitInput in = gaitInput(ctx);
  scheduler_.update(in, gait_);
  planSupportBase(ctx);
  const GaitEvents& ev = gait_.events;
  if (ev.walking_started) startPrimitive(ref);
  if ((gait_.phase == GaitPhase::kStopping || (gait_.phase == GaitPhase::kStanding && source_ != ComSource::kHold)) &&
      source_ != ComSource::kStop)
    startStop(ref);

  // 3. contacts, force ramps, swing feet
  gaitReferences(gait_, config_.max_normal_force, ref);

  // CoM (x, y) from the plan, the gait initiation or the stop; z held
  Vec2 c = c_stand_, v = Vec2::Zero(), a = Vec2::Zero(), p = c_stand_;
  zmp_ff_p_.setZero();
  zmp_ff_v_.setZero();
  zmp_ff_a_.setZero();
  if (source_ != ComSource::kPlan) segment_valid_ = false;
  telemetry_.plan_age = 0.0;
  switch (source_) {
    case ComSource::kPlan: {
      const PlanMessage& msg = mailbox_.latest();
      const double age = t_ - msg.t_state;
      msg.plan.sample(age, c, v, p);
      a = omega_ * omega_ * (c - p);
      telemetry_.plan_age = age;
      compensateZmpModel(msg.plan, age, c, v, a, p);
      break;
    }
    case ComSource::kStart:
      comFromPrimitive(t_ - t_start_, c, v, p);
      a = omega_ * omega_ * (c - p);
      break;
    case ComSource::kStop: {
      const double ts = t_ - t_stop_;
      for (int i = 0; i < 2; ++i) {
        double pi = 0.0, vi = 0.0, ai = 0.0;
        stop_[i].eval(ts, pi, vi, ai);
        c[i] = pi;
        v[i] = vi;
        a[i] = ai;
      }
      p = c - a / (omega_ * omega_);
      if (gait_.phase == GaitPhase::kStanding && ts >= config_.stop_duration) source_ = ComSource::kHold;
      break;
    }
    case ComSource::kHold:
      break;
  }
  if (support_base_.active()) {  // the CoM task follows the push the re-planned step catches
    c = ctx.p_com_world.head<2>();
    v = ctx.v_com_world.head<2>();
    p = support_base_.state().cop;
    a = omega_ * omega_ * (c - p);
    zmp_ff_p_.setZero();
    zmp_ff_v_.setZero();
    zmp_ff_a_.setZero();
  }
  followGround(ctx.dt);
  double s = 0.0, s_dot = 0.0, s_ddot = 0.0;
  walk_progress_.eval(t_, s, s_dot, s_ddot);
  const double dz = config_.walking_com_lowering;
  ref.p_com = Vec3(c.x(), c.y(), z_ground_ + com_height_ - dz * s);
  ref.v_com = Vec3(v.x(), v.y(), vz_ground_ - dz * s_dot);
  ref.a_com = Vec3(a.x(), a.y(), az_ground_ - dz * s_ddot);
  compensateAngularMomentum(ctx, ref.p_com.z() - z_ground_);
  if (q_stand_.size() > 0 && ref.q_posture.size() == q_stand_.size()) {
    ref.q_posture = q_stand_;
    if (config_.posture_offset_walking.size() > 0) ref.q_posture.noalias() += s * config_.posture_offset_walking;
    if (config_.arm_swing.size() > 0) swingArms(ref);
  }
  // the walking factors blend in with the walk's progress: 1 standing, the configured value walking
  const auto blend = [s](double k) { return 1.0 + s * (k - 1.0); };
  ref.com_weight_scale = blend(config_.walking_com_weight_scale);
  ref.torso_weight_scale = blend(config_.walking_torso_weight_scale);
  ref.posture_weight_scale = blend(config_.walking_posture_weight_scale);
  ref.waist_posture_weight_scale = blend(config_.walking_waist_posture_weight_scale);
  {  // CoM gain factors along / across the feet's heading
    const Mat3 R = rotZ(meanFootYaw());
    const Vec3 kp(blend(config_.walking_com_kp_scale_sagittal), blend(config_.walking_com_kp_scale_lateral), 1.0);
    const Vec3 kd(blend(config_.walking_com_kd_scale_sagittal), blend(config_.walking_com_kd_scale_lateral), 1.0);
    ref.com_kp_scale.noalias() = R * kp.asDiagonal() * R.transpose();
    ref.com_kd_scale.noalias() = R * kd.asDiagonal() * R.transpose();
  }


  // 4. what the next MPC solve starts from (the LIPM reference, without the
  // angular-momentum compensation's wiggle)
  writeRequest(ctx, ref);
  ref.p_com.head<2>() += comp_p_ + zmp_ff_p_;
  ref.v_com.head<2>() += comp_v_ + zmp_ff_v_;
  ref.a_com.head<2>() += comp_a_ + zmp_ff_a_;
  telemetry_.phase = gait_.phase;
  telemetry_.step_index = gait_.step_index;
  telemetry_.touchdown_overdue = gait_.touchdown_overdue;
  const double z_ground = gait_.feet[footIndex(gait_.stance_side)].reference.p_foot_world.z();
  telemetry_.zmp_ref = Vec3(p.x(), p.y(), z_ground);
  measuredZmp(ctx, z_ground);
}

}  // namespace poise
