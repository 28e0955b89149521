#include "poise/control/walking/mpc_scheduler.hpp"

#include "poise/common/config_error.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace poise {

namespace {

std::int64_t steadyNs() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

WalkCommandLimits MpcScheduler::limitsFor(const MpcSchedulerConfig& config, const LipmMpcConfig& mpc) {
  config.validate();
  WalkCommandLimits limits = WalkCommandLimits::fromMpcConfig(mpc);
  if (config.command_acceleration > 0.0) {
    limits.max_forward_acceleration = std::min(limits.max_forward_acceleration, config.command_acceleration);
    if (limits.max_lateral_acceleration > 0.0)
      limits.max_lateral_acceleration = std::min(limits.max_lateral_acceleration, config.command_acceleration);
  }
  return limits;
}

void MpcSchedulerConfig::validate() const {
  checkRanges("MpcSchedulerConfig", *this);
}

GaitSnapshot gaitSnapshot(const WalkingReference& walking) noexcept {
  GaitSnapshot s;
  s.request = walking.mpcRequest();
  s.phase = walking.gait().phase;
  s.step_index = walking.telemetry().step_index;
  return s;
}

void applyGaitCommand(const GaitCommand& command, WalkingReference& walking) noexcept {
  if (command.kind == GaitCommand::Kind::kStart) walking.requestStart(command.first_swing, command.v_start_heading);
  else if (command.kind == GaitCommand::Kind::kStop) walking.requestStop();
}

MpcScheduler::MpcScheduler(const MpcSchedulerConfig& config, LipmMpc& mpc, const WalkingReferenceConfig& walking,
                           PlanMailbox& mailbox, const WalkCommand& command)
    : config_(config), mpc_(mpc), mailbox_(mailbox), limiter_(limitsFor(config, mpc.config())) {
  const LipmMpcConfig& m = mpc.config();
  const double t_s = walking.gait.single_support_duration + walking.gait.double_support_duration;
  std::ostringstream o;
  if (std::abs(t_s - m.step_duration) > 1e-9) {
    o << "MpcScheduler: gait T_ss + T_ds = " << t_s << " s but the MPC's step_duration = " << m.step_duration
      << " s: expected equal (the LIPM's step is the gait's)";
    throw std::invalid_argument(o.str());
  }
  if (std::abs(walking.step_duration - m.step_duration) > 1e-9 || std::abs(walking.z_com - m.z_com) > 1e-9) {
    o << "MpcScheduler: WalkingReferenceConfig (step_duration " << walking.step_duration << ", z_com "
      << walking.z_com << ") differs from the MPC's (" << m.step_duration << ", " << m.z_com << ")";
    throw std::invalid_argument(o.str());
  }
  if (mailbox.horizonSteps() != m.horizon_steps) {
    o << "MpcScheduler: mailbox sized for " << mailbox.horizonSteps() << " steps, MPC horizon " << m.horizon_steps;
    throw std::invalid_argument(o.str());
  }
  setCommand(command);
}

void MpcScheduler::note(std::uint32_t status) noexcept {
  if (status & kWalkCommandSaturated) counters_.command_saturated = true;
  if (status & kWalkCommandInvalid) ++counters_.invalid_commands;
}

std::uint32_t MpcScheduler::setCommand(const WalkCommand& command) noexcept {
  command_ = command;
  WalkCommand reach;
  const std::uint32_t status = saturateWalkCommand(limits(), command_, reach);
  note(status);
  return status;
}

WalkCommand MpcScheduler::reachable() const noexcept {
  WalkCommand reach;
  saturateWalkCommand(limits(), command_, reach);
  return reach;
}

GaitCommand MpcScheduler::start(const GaitSnapshot& gait, const FootSide* first_swing) noexcept {
  stop_pending_ = false;
  GaitCommand out;
  out.kind = GaitCommand::Kind::kStart;
  if (gait.phase != GaitPhase::kStanding && gait.phase != GaitPhase::kStopping) {
    // walking: only cancels a pending stop (the gait keeps its swing order and its speed)
    out.first_swing = first_swing ? *first_swing : FootSide::kLeft;
    return out;
  }
  note(limiter_.start(command_));
  const WalkCommand& a = limiter_.applied();
  out.first_swing = first_swing ? *first_swing : (limiter_.target().lateral < 0.0 ? FootSide::kRight : FootSide::kLeft);
  out.v_start_heading = Vec2(a.forward, a.lateral);
  return out;
}

GaitCommand MpcScheduler::stop(const GaitSnapshot& gait) noexcept {
  setCommand(WalkCommand{0.0, 0.0, 0.0});
  if (gait.phase == GaitPhase::kStanding) {
    stop_pending_ = false;
    GaitCommand out;
    out.kind = GaitCommand::Kind::kStop;
    return out;
  }
  stop_pending_ = true;
  stop_after_step_ = gait.step_index + config_.stop_steps;
  return maybeStop(gait);
}

GaitCommand MpcScheduler::maybeStop(const GaitSnapshot& gait) noexcept {
  GaitCommand out;
  const WalkCommand& a = limiter_.applied();
  const bool at_rest = a.forward == 0.0 && a.lateral == 0.0 && a.yaw_rate == 0.0;
  if (at_rest && gait.step_index >= stop_after_step_) {
    stop_pending_ = false;
    out.kind = GaitCommand::Kind::kStop;
  }
  return out;
}

bool MpcScheduler::step(const GaitSnapshot& gait, GaitCommand& gait_out) noexcept {
  gait_out = GaitCommand{};
  if (stop_pending_) gait_out = maybeStop(gait);
  const MpcRequest& r = gait.request;
  const bool single = gait.phase == GaitPhase::kSingleSupport;
  const bool liftoff = single && !was_single_support_;
  was_single_support_ = single;
  if (!r.valid) return false;
  // after a failed solve: toward standing still, until the MPC solves again
  const std::uint32_t status = limiter_.update(last_failed_ ? WalkCommand{} : command_, config_.period);
  if (!last_failed_) {
    if (status & kWalkCommandSaturated) {
      ++counters_.saturated_solves;
      counters_.command_saturated = true;
    }
    if (status & kWalkCommandRateLimited) ++counters_.rate_limited_solves;
  }
  const WalkCommand& c = limiter_.applied();
  const std::int64_t t0 = steadyNs();
  double k = config_.state_feedback;  // the MPC's initial state: x_ref + k (x_est − x_ref)
  if (liftoff && config_.liftoff_feedback > 0.0) {
    k = config_.liftoff_feedback;
    ++counters_.liftoff_solves;
  }
  LipmMpcInput in;
  in.c_com_world = r.c_ref_world + k * (r.c_com_world - r.c_ref_world);
  in.v_com_world = r.v_ref_world + k * (r.v_com_world - r.v_ref_world);
  in.p_stance_world = r.p_stance_world;
  in.stance_side = r.stance_side;
  in.time_remaining = r.time_remaining;
  in.v_cmd_heading = Vec2(c.forward, c.lateral);
  in.yaw_rate_cmd = c.yaw_rate;
  in.stance_yaw = r.stance_yaw;
  const LipmMpcStatus solved = mpc_.solve(in);
  last_solve_ns_ = steadyNs() - t0;
  ++counters_.solves;
  last_failed_ = solved != LipmMpcStatus::kSolved;
  if (last_failed_) ++counters_.not_converged;
  return mailbox_.post(mpc_.plan(), r.t_state);
}

}  // namespace poise
