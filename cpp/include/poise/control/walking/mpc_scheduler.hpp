// MpcScheduler — the one MPC scheduling logic of the walking pipeline: from
// the tick's MpcRequest to a LIPM plan in the PlanMailbox, at a fixed period
// (10–20 ms typical). `poise sim walk` runs it between chunks of the closed
// loop (same thread as the tick); poise_rt runs it on its own non-real-time
// thread, reading a copy of the tick's state (GaitSnapshot) and handing the
// gait's start / stop back as a GaitCommand.
//
// Every cycle (step()):
//   - a pending stop() is asked of the gait once the applied command is at
//     rest and stop_steps steps have passed since stop();
//   - if the tick wants a plan (MpcRequest::valid: not standing, not during
//     the gait initiation or a stop), the command moves one period toward the
//     saturated request through the WalkCommandLimiter (walk_command.hpp: the
//     one rule of every walking-command path), or toward standing still while
//     the previous solve did not converge;
//   - the MPC starts from x_ref + k (x_est − x_ref): k = liftoff_feedback on
//     the first solve of each single support (the real ZMP is then on the
//     stance foot, as the LIPM has it), state_feedback otherwise. k = 1 at
//     lift-off corrects the same error twice (CoP and footstep): the step
//     width oscillates, so a fraction is fed back;
//   - the plan is posted, stamped with the request's t_state.
//
// start() from standing (or stopping) resets the limiter and aims the gait
// initiation at the command one step of acceleration from rest
// (WalkCommandLimiter::start); while walking it only cancels a pending stop.
// stop() ramps the command to zero at the rate limit first: from walking speed
// the stop primitive alone needs a ZMP far ahead of the front foot.
//
// Threading: one thread calls every method (the scheduler's). RT: step(),
// start(), stop() and setCommand() allocate nothing and throw nothing (the
// MPC solve is RT-safe); the constructor validates and throws
// std::invalid_argument naming the field, its value and the valid range.
#pragma once

#include "poise/control/walking/plan_mailbox.hpp"
#include "poise/control/walking/walking_reference.hpp"
#include "poise/planning/lipm_mpc.hpp"
#include "poise/planning/walk_command.hpp"

#include <cstdint>

namespace poise {

struct MpcSchedulerConfig {
  double period{0.01};            ///< solve period [s], [0.001, 0.1] (the limiter's dt)
  double state_feedback{0.0};     ///< k on every solve but a single support's first, [0, 1]
  double liftoff_feedback{0.0};   ///< k on the first solve of each single support, [0, 1]
  /// Lowers the forward and lateral rate limit to this [m/s²], (0, 100]
  /// (never raises it); 0: the limits derived from the MPC's configuration.
  double command_acceleration{0.0};
  int stop_steps{2};              ///< steps after stop() before the gait's stop, [0, 20]

  /// Throws std::invalid_argument "MpcSchedulerConfig.<field> = <value>: expected <range>". Not RT-safe.
  void validate() const;

  template <class V>
  static void fields(V& v) {
    using C = MpcSchedulerConfig;
    v("period", &C::period, field::in(0.001, 0.1, "in [0.001, 0.1] s (10–20 ms typical)"), "s",
      "the MPC's solve period (its rate: 1 / period)");
    v("state_feedback", &C::state_feedback, field::in(0.0, 1.0), "",
      "k: the measured CoM state's share in the MPC's initial state, every solve but a single support's first");
    v("liftoff_feedback", &C::liftoff_feedback, field::in(0.0, 1.0), "", "k on the first solve of each single support");
    v("command_acceleration", &C::command_acceleration,
      field::in(0.0, 100.0, "in (0, 100] m/s², or 0 (the derived rate limit)"), "m/s²",
      "lowers the forward and lateral command rate limit to this (never raises it); 0: the limit derived from the MPC");
    v("stop_steps", &C::stop_steps, field::in(0, 20, "an integer in [0, 20]"), "steps", "steps after stop() before the gait's stop");
  }
};

/// What the scheduler reads of the tick: a copy, so that another thread can read it.
struct GaitSnapshot {
  MpcRequest request;
  GaitPhase phase{GaitPhase::kStanding};
  int step_index{0};
};
/// The copy of `walking`'s request, phase and step index. RT-safe.
GaitSnapshot gaitSnapshot(const WalkingReference& walking) noexcept;

/// What the scheduler asks of the gait (applied by the tick's thread).
struct GaitCommand {
  enum class Kind : std::uint8_t { kNone = 0, kStart, kStop };
  Kind kind{Kind::kNone};
  FootSide first_swing{FootSide::kLeft};
  Vec2 v_start_heading{Vec2::Zero()};  ///< WalkingReference::requestStart's start velocity [m/s]
};
/// requestStart / requestStop on `walking` (nothing for kNone). RT-safe.
void applyGaitCommand(const GaitCommand& command, WalkingReference& walking) noexcept;

struct MpcSchedulerCounters {
  std::uint64_t solves{0};
  std::uint64_t not_converged{0};
  std::uint64_t liftoff_solves{0};        ///< solves with k = liftoff_feedback
  std::uint64_t saturated_solves{0};      ///< solves whose request was beyond reach
  std::uint64_t rate_limited_solves{0};   ///< solves whose applied command was still ramping
  std::uint64_t invalid_commands{0};      ///< non-finite commands (stood still instead)
  bool command_saturated{false};          ///< some command was beyond reach
};

class MpcScheduler {
 public:
  /// Plans with `mpc` for a WalkingReference of `walking` and posts to
  /// `mailbox` (both must outlive the scheduler). Checks that the gait's
  /// T_ss + T_ds, the reference's step_duration and z_com are the MPC's, and
  /// that the mailbox is sized for its horizon. Throws std::invalid_argument.
  /// Not RT-safe. The WalkingReference must use limits() (setCommandLimits).
  MpcScheduler(const MpcSchedulerConfig& config, LipmMpc& mpc, const WalkingReferenceConfig& walking,
               PlanMailbox& mailbox, const WalkCommand& command = WalkCommand{});

  /// The command limits a scheduler of `config` plans with for `mpc`:
  /// WalkCommandLimits::fromMpcConfig, its forward / lateral rates lowered to
  /// command_acceleration (if set). Throws std::invalid_argument. Not RT-safe.
  static WalkCommandLimits limitsFor(const MpcSchedulerConfig& config, const LipmMpcConfig& mpc);

  const MpcSchedulerConfig& config() const { return config_; }
  const WalkCommandLimits& limits() const { return limiter_.limits(); }
  const WalkCommandLimiter& limiter() const { return limiter_; }
  WalkCommandLimiter& limiter() { return limiter_; }

  /// New velocity command, used from the next solve (saturated; a non-finite
  /// component: zero). Returns saturateWalkCommand's status. RT-safe.
  std::uint32_t setCommand(const WalkCommand& command) noexcept;
  const WalkCommand& command() const { return command_; }
  /// The nearest reachable command to command() (without the rate limit). RT-safe.
  WalkCommand reachable() const noexcept;
  /// What the MPC saw last (saturated and rate-limited).
  const WalkCommand& applied() const { return limiter_.applied(); }

  /// Start walking (see the header). `first_swing` nullptr: the right foot
  /// when walking to the right, else the left. RT-safe.
  GaitCommand start(const GaitSnapshot& gait, const FootSide* first_swing = nullptr) noexcept;
  /// Stop walking: the command ramps to zero; the gait's stop once at rest and
  /// stop_steps steps later (at once when standing). RT-safe.
  GaitCommand stop(const GaitSnapshot& gait) noexcept;
  bool stopPending() const { return stop_pending_; }

  /// One cycle from the tick's state; true if a plan was posted. `gait_out`:
  /// the stop to ask of the gait now, if any (else kNone). RT-safe.
  bool step(const GaitSnapshot& gait, GaitCommand& gait_out) noexcept;

  const MpcSchedulerCounters& counters() const { return counters_; }
  const LipmPlan& plan() const { return mpc_.plan(); }
  std::int64_t lastSolveNs() const { return last_solve_ns_; }  ///< the last solve's duration [ns]

 private:
  void note(std::uint32_t status) noexcept;
  GaitCommand maybeStop(const GaitSnapshot& gait) noexcept;

  MpcSchedulerConfig config_;
  LipmMpc& mpc_;
  PlanMailbox& mailbox_;
  WalkCommandLimiter limiter_;
  WalkCommand command_{};
  MpcSchedulerCounters counters_;
  bool was_single_support_{false};
  bool last_failed_{false};
  bool stop_pending_{false};
  int stop_after_step_{0};
  std::int64_t last_solve_ns_{0};
};

}  // namespace poise
