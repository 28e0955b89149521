#include "poise/planning/gait_scheduler.hpp"

#include "poise/common/config_error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace poise {

namespace {

constexpr const char* kOwner = "GaitSchedulerConfig";

bool finite3(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

// Time comparisons on a clock accumulated from 1 ms ticks: 100 × 0.001 may
// fall 1e-16 short of 0.1 [s].
constexpr double kTimeEps = 1e-9;

// The timing rules shared by the config and setStepTiming (empty: valid).
const char* timingError(double t_ss, double t_ds, double load, double unload, double min_retarget) {
  if (!std::isfinite(t_ss) || t_ss < 0.1 || t_ss > 5.0 || t_ss < 2.0 * min_retarget) return "single_support_duration";
  if (!std::isfinite(t_ds) || t_ds < 0.01 || t_ds > 5.0) return "double_support_duration";
  if (load + unload > t_ds + kTimeEps) return "load_ramp_duration";
  return nullptr;
}

}  // namespace

const char* to_string(GaitPhase p) {
  switch (p) {
    case GaitPhase::kStanding: return "standing";
    case GaitPhase::kStarting: return "starting";
    case GaitPhase::kSingleSupport: return "single_support";
    case GaitPhase::kDoubleSupport: return "double_support";
    case GaitPhase::kStopping: return "stopping";
  }
  return "unknown";
}

const char* to_string(FootstepUpdate u) {
  switch (u) {
    case FootstepUpdate::kRetargeted: return "retargeted";
    case FootstepUpdate::kStored: return "stored";
    case FootstepUpdate::kFrozen: return "frozen";
    case FootstepUpdate::kInvalid: return "invalid";
  }
  return "unknown";
}

double smoothRamp(double u) {
  if (!(u > 0.0)) return 0.0;  // also NaN → 0
  if (u >= 1.0) return 1.0;
  return u * u * (3.0 - 2.0 * u);
}

// ---------------------------------------------------------------- config

void GaitSchedulerConfig::validate() const {
  swing.validate("GaitSchedulerConfig.swing");
  contact.validate("GaitSchedulerConfig.contact");
  checkRanges(kOwner, *this);
  const std::string ss_range = "in [max(0.1, 2 swing.min_retarget_time = " +
                               std::to_string(2.0 * swing.min_retarget_time) + "), 5] s";
  requireConfigRange(kOwner, "single_support_duration", single_support_duration, std::max(0.1, 2.0 * swing.min_retarget_time), 5.0,
            ss_range);
  if (load_ramp_duration + unload_ramp_duration > double_support_duration + kTimeEps)
    throwConfigError(kOwner, "load_ramp_duration", load_ramp_duration,
         "≤ double_support_duration − unload_ramp_duration = " +
             std::to_string(double_support_duration - unload_ramp_duration) +
             " s (the two ramps of a double support may not overlap)");
  requireConfigRange(kOwner, "start_shift_duration", start_shift_duration, unload_ramp_duration, 10.0,
            "in [unload_ramp_duration = " + std::to_string(unload_ramp_duration) + ", 10] s");
  requireConfigRange(kOwner, "on_schedule_window", on_schedule_window, 0.0, 0.5 * single_support_duration,
            "in [0, 0.5 single_support_duration = " + std::to_string(0.5 * single_support_duration) + "] s");
}

// ---------------------------------------------------------------- scheduler

GaitScheduler::GaitScheduler(const GaitSchedulerConfig& config)
    : config_((config.validate(), config)),
      swing_(config.swing),
      detectors_{{ContactDetector(config.contact), ContactDetector(config.contact)}} {
  t_ss_next_ = config_.single_support_duration;
  t_ds_next_ = config_.double_support_duration;
  t_ss_current_ = t_ss_next_;
  reset(Vec3::Zero(), 0.0, Vec3::Zero(), 0.0);
}

void GaitScheduler::reset(const Vec3& p_left_world, double yaw_left, const Vec3& p_right_world, double yaw_right) {
  p_support_world_ = {p_left_world, p_right_world};
  yaw_support_ = {yaw_left, yaw_right};
  has_target_ = {false, false};
  start_requested_ = stop_requested_ = timeout_reported_ = false;
  step_index_ = 0;
  for (auto& d : detectors_) d.reset(true);
  enter(GaitPhase::kStanding, 0.0);
  swing_side_ = first_swing_;
  stance_side_ = otherSide(first_swing_);
}

void GaitScheduler::enter(GaitPhase phase, double duration) {
  phase_ = phase;
  t_phase_ = 0.0;
  phase_duration_ = duration;
  touchdown_advance_ = 0.0;
  if (phase == GaitPhase::kStanding) has_target_ = {false, false};  // no stale footstep survives a stop
}

void GaitScheduler::requestStart(FootSide first_swing) {
  switch (phase_) {
    case GaitPhase::kStanding:
    case GaitPhase::kStopping:
      first_swing_ = first_swing;
      start_requested_ = true;
      break;
    default:  // already walking: cancels a pending stop
      stop_requested_ = false;
      break;
  }
}

void GaitScheduler::requestStop() {
  start_requested_ = false;
  if (phase_ != GaitPhase::kStanding && phase_ != GaitPhase::kStopping) stop_requested_ = true;
}

FootstepUpdate GaitScheduler::setFootstepTarget(FootSide side, const Vec3& p_target_world, double yaw_target) {
  if (!finite3(p_target_world) || !std::isfinite(yaw_target)) return FootstepUpdate::kInvalid;
  const int k = footIndex(side);
  if (phase_ == GaitPhase::kSingleSupport && side == swing_side_)
    return swing_.retarget(t_phase_, p_target_world, yaw_target) ? FootstepUpdate::kRetargeted
                                                                  : FootstepUpdate::kFrozen;
  p_target_world_[k] = p_target_world;
  yaw_target_[k] = yaw_target;
  has_target_[k] = true;
  return FootstepUpdate::kStored;
}

FootstepUpdate GaitScheduler::applyPlan(const LipmPlan& plan, double z_ground) {
  if (plan.status == LipmMpcStatus::kInvalidInput || plan.footsteps_world.rows() < 1 ||
      plan.footstep_yaw.size() < 1 || plan.footstep_side.size() < 1 || !std::isfinite(z_ground))
    return FootstepUpdate::kInvalid;
  const int s = plan.footstep_side[0];
  if (s != static_cast<int>(FootSide::kLeft) && s != static_cast<int>(FootSide::kRight))
    return FootstepUpdate::kInvalid;
  const FootSide side = static_cast<FootSide>(s);
  const bool stepping = phase_ == GaitPhase::kStarting || phase_ == GaitPhase::kSingleSupport ||
                        phase_ == GaitPhase::kDoubleSupport;
  if (stepping && side != swing_side_) return FootstepUpdate::kInvalid;  // a plan made for the other stance
  const Vec3 p(plan.footsteps_world(0, 0), plan.footsteps_world(0, 1), z_ground);
  return setFootstepTarget(side, p, plan.footstep_yaw[0]);
}

bool GaitScheduler::setStepTiming(double single_support, double double_support) {
  if (timingError(single_support, double_support, config_.load_ramp_duration, config_.unload_ramp_duration,
                  config_.swing.min_retarget_time))
    return false;
  t_ss_next_ = single_support;
  t_ds_next_ = double_support;
  return true;
}

bool GaitScheduler::shortenSwing(double single_support) {
  if (phase_ != GaitPhase::kSingleSupport || single_support >= phase_duration_ - kTimeEps ||
      timingError(single_support, t_ds_next_, config_.load_ramp_duration, config_.unload_ramp_duration,
                  config_.swing.min_retarget_time))
    return false;
  if (!swing_.retime(t_phase_, single_support)) return false;
  t_ss_current_ = single_support;
  phase_duration_ = single_support;
  return true;
}

void GaitScheduler::liftOff(const GaitInput& in, GaitEvents& ev) {
  const int k = footIndex(swing_side_);
  Vec3 p_start = p_support_world_[k];
  double yaw_start = yaw_support_[k];
  if (in.foot_pose_valid && finite3(in.p_foot_world[k]) && std::isfinite(in.yaw_foot[k])) {
    p_start = in.p_foot_world[k];
    yaw_start = in.yaw_foot[k];
  }
  // Without a footstep from the plan, the foot steps in place.
  const Vec3 p_target = has_target_[k] ? p_target_world_[k] : p_start;
  const double yaw_target = has_target_[k] ? yaw_target_[k] : yaw_start;
  has_target_[k] = false;
  t_ss_current_ = t_ss_next_;
  // start() only refuses non-finite data (checked above) or a duration out of
  // the validated range, so it succeeds here.
  swing_.start(p_start, yaw_start, p_target, yaw_target, t_ss_current_);
  const double carry = std::max(0.0, t_phase_ - phase_duration_);  // keep the schedule exact in time
  enter(GaitPhase::kSingleSupport, t_ss_current_);
  t_phase_ = carry;
  timeout_reported_ = false;
  ev.liftoff = true;
  ev.side = swing_side_;
}

void GaitScheduler::touchDown(const GaitInput& in, GaitEvents& ev) {
  const int k = footIndex(swing_side_);
  const double t_td = t_phase_, t_plan = phase_duration_;
  ev.touchdown = true;
  ev.side = swing_side_;
  // on schedule: a landing within on_schedule_window before T_ss keeps the lift-off's time
  const double advance = t_plan - t_td;
  const bool on_schedule = advance > 0.0 && advance <= config_.on_schedule_window + kTimeEps;
  ev.early_touchdown = !on_schedule && t_td < t_plan - config_.touchdown_tolerance;
  ev.late_touchdown = t_td > t_plan + config_.touchdown_tolerance;
  if (in.foot_pose_valid && finite3(in.p_foot_world[k]) && std::isfinite(in.yaw_foot[k])) {
    p_support_world_[k] = in.p_foot_world[k];
    yaw_support_[k] = in.yaw_foot[k];
  } else {
    SwingSample s;
    swing_.sample(t_td, s);
    p_support_world_[k] = s.p_foot_world;
    yaw_support_[k] = s.yaw_foot;
  }
  ++step_index_;
  stance_side_ = swing_side_;            // the landed foot stays
  swing_side_ = otherSide(swing_side_);  // the trailing foot lifts next
  enter(stop_requested_ ? GaitPhase::kStopping : GaitPhase::kDoubleSupport,
        t_ds_next_ + (on_schedule ? advance : 0.0));
  if (on_schedule) touchdown_advance_ = advance;
  stop_requested_ = false;
}

bool GaitScheduler::update(const GaitInput& in, GaitOutput& out) {
  GaitEvents ev;
  ev.side = swing_side_;
  for (int k = 0; k < 2; ++k) detectors_[k].update(in.normal_force[k]);
  const bool dt_ok = std::isfinite(in.dt) && in.dt > 0.0 && in.dt <= 1.0;
  if (dt_ok) {
    t_phase_ += in.dt;
    const double unload_begins = phase_duration_ - config_.unload_ramp_duration;
    switch (phase_) {
      case GaitPhase::kStanding:
        if (start_requested_) {
          start_requested_ = false;
          step_index_ = 0;
          swing_side_ = first_swing_;
          stance_side_ = otherSide(first_swing_);
          enter(GaitPhase::kStarting, config_.start_shift_duration);
          ev.walking_started = true;
          ev.side = swing_side_;
        }
        break;
      case GaitPhase::kStarting:
        if (stop_requested_ && t_phase_ < unload_begins) {  // the unload has not begun: back to standing
          stop_requested_ = false;
          enter(GaitPhase::kStanding, 0.0);
          ev.walking_stopped = true;
        } else if (t_phase_ >= phase_duration_ - kTimeEps) {
          liftOff(in, ev);
        }
        break;
      case GaitPhase::kDoubleSupport:
        if (stop_requested_ && t_phase_ < unload_begins) {  // stop now: the clock (and the load ramp) goes on
          stop_requested_ = false;
          phase_ = GaitPhase::kStopping;
        } else if (t_phase_ >= phase_duration_ - kTimeEps) {
          liftOff(in, ev);
        }
        break;
      case GaitPhase::kStopping:
        if (t_phase_ >= phase_duration_ - kTimeEps) {
          enter(GaitPhase::kStanding, 0.0);
          ev.walking_stopped = true;
        }
        break;
      case GaitPhase::kSingleSupport: {
        const int k = footIndex(swing_side_);
        const bool may_land = t_phase_ >= config_.min_touchdown_fraction * phase_duration_ - kTimeEps ||
                              t_phase_ >= phase_duration_ - config_.on_schedule_window - kTimeEps;
        if (detectors_[k].inContact() && may_land) {
          touchDown(in, ev);
        } else if (!timeout_reported_ && t_phase_ > phase_duration_ + config_.max_late_duration) {
          timeout_reported_ = true;
          ev.touchdown_timeout = true;
          ev.side = swing_side_;
        }
        break;
      }
    }
  }
  writeOutput(out);
  out.events = ev;
  return dt_ok;
}

double GaitScheduler::forceScale(int foot) const {
  const bool is_next_swing = foot == footIndex(swing_side_);
  const bool is_stance = foot == footIndex(stance_side_);
  const double unload = smoothRamp((phase_duration_ - t_phase_) / config_.unload_ramp_duration);
  const double load = smoothRamp(t_phase_ / config_.load_ramp_duration);
  switch (phase_) {
    case GaitPhase::kStanding: return 1.0;
    case GaitPhase::kStarting: return is_next_swing ? unload : 1.0;
    case GaitPhase::kSingleSupport: return is_next_swing ? 0.0 : 1.0;
    case GaitPhase::kDoubleSupport: return is_stance ? load : unload;
    case GaitPhase::kStopping: return is_stance ? load : 1.0;
  }
  return 1.0;
}

void GaitScheduler::writeOutput(GaitOutput& out) const {
  out.phase = phase_;
  out.stance_side = stance_side_;
  out.swing_side = phase_ == GaitPhase::kStanding ? first_swing_ : swing_side_;
  out.time_in_phase = t_phase_;
  out.phase_duration = phase_duration_;
  out.step_index = step_index_;
  out.stop_pending = stop_requested_;
  const double left = std::max(0.0, phase_duration_ - t_phase_);
  const bool swinging = phase_ == GaitPhase::kSingleSupport;
  const bool before_liftoff = phase_ == GaitPhase::kStarting || phase_ == GaitPhase::kDoubleSupport;
  out.time_to_liftoff = before_liftoff ? left : 0.0;
  out.time_to_touchdown = swinging ? left : before_liftoff ? left + t_ss_next_ : 0.0;
  out.touchdown_advance = touchdown_advance_;
  out.touchdown_late = swinging && t_phase_ > phase_duration_;
  out.touchdown_overdue = swinging && t_phase_ > phase_duration_ + config_.max_late_duration;
  for (int k = 0; k < 2; ++k) {
    FootGaitState& f = out.feet[k];
    f.swinging = swinging && k == footIndex(swing_side_);
    f.in_contact = !f.swinging;
    f.contact_detected = detectors_[k].inContact();
    f.force_scale = forceScale(k);
    f.normal_force_max = f.force_scale * config_.full_normal_force;
    if (f.swinging) {
      swing_.sample(t_phase_, f.reference);
    } else {
      f.reference = SwingSample{};
      f.reference.p_foot_world = p_support_world_[k];
      f.reference.yaw_foot = yaw_support_[k];
    }
  }
}

}  // namespace poise
