#include "poise/control/walking/plan_mailbox.hpp"

#include <stdexcept>
#include <string>

namespace poise {

namespace {

void sizePlan(LipmPlan& p, int n) {
  p.footsteps_world.setZero(n, 2);
  p.nominal_world.setZero(n, 2);
  p.footstep_yaw.setZero(n);
  p.footstep_side.setZero(n);
  p.com_position_world.setZero(n + 1, 2);
  p.com_velocity_world.setZero(n + 1, 2);
}

bool sized(const LipmPlan& p, int n) {
  return p.footsteps_world.rows() == n && p.nominal_world.rows() == n && p.footstep_yaw.size() == n &&
         p.footstep_side.size() == n && p.com_position_world.rows() == n + 1 && p.com_velocity_world.rows() == n + 1;
}

}  // namespace

PlanMailbox::PlanMailbox(int horizon_steps) : horizon_(horizon_steps) {
  if (horizon_steps < 1)
    throw std::invalid_argument("PlanMailbox.horizon_steps = " + std::to_string(horizon_steps) +
                                ": expected >= 1 (the MPC's horizon N)");
  for (PlanMessage& s : slots_) sizePlan(s.plan, horizon_steps);
}

bool PlanMailbox::post(const LipmPlan& plan, double t_state) {
  if (!sized(plan, horizon_)) return false;
  PlanMessage& s = slots_[back_];
  s.plan = plan;  // same sizes: Eigen copies in place, no allocation
  s.t_state = t_state;
  s.sequence = ++write_sequence_;
  // Publish: hand the filled slot to the middle, take the old middle as the next back.
  back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & 3u;
  posted_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

bool PlanMailbox::fetch() {
  if (!(middle_.load(std::memory_order_relaxed) & kFresh)) return false;
  front_ = middle_.exchange(front_, std::memory_order_acq_rel) & 3u;
  return true;
}

}  // namespace poise
