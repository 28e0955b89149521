#include "poise/control/walking/plan_mailbox.hpp"

#include <stdexcept>
#include <string>

namespace poise {

PlanMailbox::PlanMailbox(int horizon_steps) : horizon_(horizon_steps) {
  if (horizon_steps < 1)
    throw std::invalid_argument("PlanMailbox.horizon_steps = " + std::to_string(horizon_steps) +
                                ": expected >= 1 (the MPC's horizon N)");
  for (PlanMessage& s : slots_) s.plan.resize(horizon_steps);
}

bool PlanMailbox::post(const LipmPlan& plan, double t_state) {
  if (!plan.sizedFor(horizon_)) return false;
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
