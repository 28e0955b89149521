#include "poise/control/balance/standing_reference.hpp"

#include <utility>

namespace poise {

StandingReference::StandingReference(const PushRecoveryConfig& push_recovery, FootTiltRecovery foot_tilt,
                                     RecoveryStep recovery_step, bool hold_double_support)
    : push_recovery_(push_recovery),
      foot_tilt_(std::move(foot_tilt)),
      recovery_step_(std::move(recovery_step)),
      hold_double_support_(hold_double_support) {}

void StandingReference::activate(const ReferenceContext& ctx, WbcReferences& ref) {
  push_recovery_.reset();
  foot_tilt_.reset();
  recovery_step_.activate(ctx, ref);
}

void StandingReference::update(const ReferenceContext& ctx, WbcReferences& ref) noexcept {
  // A step starts only from flat feet; while it steps it owns the contacts, the feet and the CoM.
  if (recovery_step_.enabled() && (recovery_step_.active() || foot_tilt_.edge() == SoleEdge::kNone))
    recovery_step_.update(ctx, ref);
  if (!hold_double_support_ && !recovery_step_.active())
    for (int k = 0; k < 2; ++k)
      ref.in_contact[k] = ctx.contact_detected[k] || (ref.in_contact[k] && !ctx.contact_detected[1 - k]);
  // While a step catches the push, neither the hip strategy (its trunk rotation would spend the angular momentum
  // the step's landing needs) nor the foot tilt acts.
  if (recovery_step_.active()) {
    push_recovery_.reset();
    foot_tilt_.reset();
    return;
  }
  // The hip strategy acts on the previous tick's capture point (none before the first tick's indicators).
  if (ctx.previous.valid) {
    const Vec2 x_heading = (ctx.R_sole_world[0].col(0) + ctx.R_sole_world[1].col(0)).head<2>();
    push_recovery_.update(ctx.previous.capture_point_margin, ctx.previous.v_com_xy, x_heading, ctx.dt);
  }
  push_recovery_.apply(ref);
  foot_tilt_.update(ctx);
  foot_tilt_.apply(ref);
}

}  // namespace poise
