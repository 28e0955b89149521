"""MpcScheduler: the C++ MPC scheduler (poise.MpcScheduler, poise/control/walking/mpc_scheduler.hpp) driven
between chunks of the C++ closed loop, on the thread of the tick (the simulation's)."""
from __future__ import annotations

import logging

from .. import _core


# The walking command (forward, lateral [m/s] in the heading frame, yaw rate [rad/s]): the C++ type, so
# that the scheduler and the real-time command channel saturate the same values with the same rule.
WalkCommand = _core.WalkCommand

_SATURATED = int(_core.WalkCommandStatus.saturated)
_INVALID = int(_core.WalkCommandStatus.invalid)
_log = logging.getLogger(__name__)


def _copy(c) -> WalkCommand:
    return WalkCommand(float(c.forward), float(c.lateral), float(c.yaw_rate))


class MpcScheduler:
    """Runs `mpc` (a poise.LipmMpc) every `period` [s] of simulated time for `walking`
    (a poise.WalkingReference) and posts each plan to `mailbox` (a poise.PlanMailbox).

    The scheduling is the C++ `poise.MpcScheduler` (the one poise_rt runs on its MPC thread); this class
    reads the WalkingReference (`poise.GaitSnapshot`) and applies the scheduler's start / stop to it,
    both on the caller's thread. Call `step()` at every chunk boundary of the closed loop (the chunk
    length must be the period); it solves only when the tick asks for a plan (MpcRequest.valid: not
    while standing, during the gait initiation or a stop).

    The MPC's initial state is x_ref + k (x_est − x_ref): k = state_feedback on every solve, or
    k = liftoff_feedback on the first solve of each single support (the real ZMP is then on the stance
    foot, as the LIPM has it) and state_feedback on the others. With only the WBC's CoM feedback (k = 0)
    the footsteps are open-loop; k = 1 at lift-off corrects the same error twice (through the CoP and the
    footstep) and the step width oscillates, so a fraction of it is fed back.

    Every command goes through one rule, the C++ WalkCommandLimiter (walk_command.hpp), on every path:
    the start from standing (the gait initiation aims at the command one step of acceleration from
    rest), steady walking, a change mid-walk, a reversal and the stop. The limits come from the MPC's
    configuration (poise.WalkCommandLimits.from_mpc_config: its step limits and T_s): a command beyond
    reach walks at the nearest reachable command, and the applied command moves toward it at the
    derived accelerations. command_acceleration [m/s²] (None: the derived rates) lowers the forward
    and lateral rate further (never raises it).

    A solve that does not converge plans the nominal footsteps projected onto the reachable set (the
    MPC's fallback), and until a solve converges again the scheduler ramps the applied command toward
    standing still at the rate limit: a slower gait, which the MPC can solve again.

    stop() ramps the command to zero at the rate limit and asks the gait for the stop once the applied
    command is at rest and at least stop_steps steps have passed since stop(): the stop primitive
    brings the CoM to rest between the feet within one double support, which from walking speed needs
    a ZMP far ahead of the front foot (beyond the sole): the deceleration first brings it within reach.

    Saturation figures: `command_saturated` (some command was beyond reach), `reachable` (the current
    command's saturation), `applied` (what the MPC saw last), `saturated_solves` / `rate_limited_solves`
    / `invalid_commands`; set_command() logs a saturated or non-finite command (logger
    poise.mpc.scheduler, WARNING).
    """

    def __init__(self, mpc, mailbox, walking, period: float = 0.01, command: WalkCommand | None = None,
                 state_feedback: float = 0.0, liftoff_feedback: float = 0.0,
                 command_acceleration: float | None = None, stop_steps: int = 2):
        cfg = _core.MpcSchedulerConfig()  # validated by the C++ scheduler (MpcSchedulerConfig's field list)
        cfg.period, cfg.state_feedback, cfg.liftoff_feedback = period, state_feedback, liftoff_feedback
        cfg.command_acceleration = 0.0 if command_acceleration is None else command_acceleration
        cfg.stop_steps = stop_steps
        self.core = _core.MpcScheduler(cfg, mpc, walking.config, mailbox)
        self.mpc, self.mailbox, self.walking, self.period = mpc, mailbox, walking, period
        self.state_feedback, self.liftoff_feedback = state_feedback, liftoff_feedback
        self.command_acceleration, self.stop_steps = command_acceleration, stop_steps
        self.limits = self.core.limits
        self.limiter = self.core.limiter
        walking.set_command_limits(self.limits)  # request_start saturates its start velocity with the same rule
        self.set_command(command or WalkCommand())
        self.solve_s: list = []

    # -- counters (the C++ scheduler's)
    @property
    def solves(self) -> int:
        return int(self.core.counters.solves)

    @property
    def not_converged(self) -> int:
        return int(self.core.counters.not_converged)

    @property
    def liftoff_solves(self) -> int:
        return int(self.core.counters.liftoff_solves)

    @property
    def saturated_solves(self) -> int:
        return int(self.core.counters.saturated_solves)

    @property
    def rate_limited_solves(self) -> int:
        return int(self.core.counters.rate_limited_solves)

    @property
    def invalid_commands(self) -> int:
        return int(self.core.counters.invalid_commands)

    @property
    def command_saturated(self) -> bool:
        return bool(self.core.counters.command_saturated)

    @property
    def command(self) -> WalkCommand:
        return _copy(self.core.command)

    @property
    def applied(self) -> WalkCommand:
        """What the MPC saw last (saturated and rate-limited)."""
        return _copy(self.core.applied)

    @property
    def reachable(self) -> WalkCommand:
        """The nearest reachable command to the current one (its saturation, without the rate limit)."""
        return _copy(self.core.reachable)

    @property
    def stop_pending(self) -> bool:
        """A stop() waits for its deceleration."""
        return bool(self.core.stop_pending)

    def set_command(self, command: WalkCommand) -> None:
        """New velocity command, used from the next solve: saturated to what the robot can reach (a
        non-finite component: zero, stand still) and reached at the rate limit."""
        command = _copy(command)
        status = int(self.core.set_command(command))
        if status & _SATURATED:
            _log.warning("walking command %s is beyond reach: walking at %s", command, self.reachable)
        elif status & _INVALID:
            _log.warning("walking command %s is not finite: standing still", command)

    def start(self, first_swing=None) -> None:
        """Start walking (first swing foot: left by default, or right when walking to the right). From
        standing (or stopping) the gait initiation aims at the command one step of acceleration from
        rest (WalkCommandLimiter.start); while walking it only cancels a pending stop."""
        self.core.start(_core.GaitSnapshot(self.walking), first_swing).apply_to(self.walking)

    def stop(self) -> None:
        """Stop walking: the command ramps to zero; the gait's stop once it is at rest and stop_steps
        steps have passed."""
        self.core.stop(_core.GaitSnapshot(self.walking)).apply_to(self.walking)

    def step(self) -> bool:
        """One MPC update from the tick's current request; True if a plan was posted."""
        solves = self.core.counters.solves
        posted, gait = self.core.step(_core.GaitSnapshot(self.walking))
        gait.apply_to(self.walking)
        if self.core.counters.solves != solves:
            self.solve_s.append(self.core.last_solve_s)
        return bool(posted)
