// StandingReference — the references of standing, as a ReferenceSource like
// walking: both feet held in contact for the WBC (or following the
// estimator's contact detection when hold_double_support is off), the CoM,
// feet and posture where activate() captured them, and the hip strategy
// (PushRecoveryMode) scaling the task weights while the capture point is at the
// support polygon's edge, and the foot tilting of sagittal pushes
// (FootTiltRecovery), and a recovery step when neither holds the push (RecoveryStep). The BalanceController runs it whenever no other source
// is attached.
#pragma once

#include "poise/control/balance/foot_tilt_recovery.hpp"
#include "poise/control/balance/push_recovery.hpp"
#include "poise/control/balance/recovery_step.hpp"
#include "poise/control/balance/reference_source.hpp"

namespace poise {

class StandingReference final : public ReferenceSource {
 public:
  /// `hold_double_support`: keep both feet in contact whatever the estimator
  /// detects. The config is validated by the caller. Not RT-safe.
  StandingReference(const PushRecoveryConfig& push_recovery, FootTiltRecovery foot_tilt, RecoveryStep recovery_step,
                    bool hold_double_support);

  /// Keeps the captured standing references; resets the hip strategy. Not RT-safe.
  void activate(const ReferenceContext& ctx, WbcReferences& ref) override;
  /// Contact flags, the hip strategy's weight factors, the foot tilt, and the recovery step (while it steps it
  /// owns the contacts, the feet and the CoM; the feet do not tilt). RT-safe.
  void update(const ReferenceContext& ctx, WbcReferences& ref) noexcept override;

  const PushRecoveryMode& pushRecovery() const { return push_recovery_; }
  const FootTiltRecovery& footTilt() const { return foot_tilt_; }
  const RecoveryStep& recoveryStep() const { return recovery_step_; }

 private:
  PushRecoveryMode push_recovery_;
  FootTiltRecovery foot_tilt_;
  RecoveryStep recovery_step_;
  bool hold_double_support_{true};
};

}  // namespace poise
