"""MpcScheduler: solve the LIPM MPC between chunks of the C++ closed loop."""
from __future__ import annotations

import logging
import time

import numpy as np

from .. import _core


# The walking command (forward, lateral [m/s] in the heading frame, yaw rate [rad/s]): the C++ type, so
# that the scheduler and the real-time command channel saturate the same values with the same rule.
WalkCommand = _core.WalkCommand

_SATURATED = int(_core.WalkCommandStatus.saturated)
_RATE_LIMITED = int(_core.WalkCommandStatus.rate_limited)
_INVALID = int(_core.WalkCommandStatus.invalid)
_log = logging.getLogger(__name__)


def _copy(c) -> WalkCommand:
    return WalkCommand(float(c.forward), float(c.lateral), float(c.yaw_rate))


class MpcScheduler:
    """Runs `mpc` (a poise.LipmMpc) every `period` [s] of simulated time for `walking`
    (a poise.WalkingReference) and posts each plan to `mailbox` (a poise.PlanMailbox).

    Call `step()` at every chunk boundary of the closed loop (the chunk length
    must be the period); it solves only when the tick asks for a plan
    (MpcRequest.valid: not while standing, during the gait initiation or a stop).

    The MPC's initial state is x_ref + k (x_est − x_ref): k = state_feedback on
    every solve, or k = liftoff_feedback on the first solve of each single
    support (the real ZMP is then on the stance foot, as the LIPM has it) and
    state_feedback on the others. With only the WBC's CoM feedback (k = 0) the
    footsteps are open-loop; k = 1 at lift-off corrects the same error twice
    (through the CoP and the footstep) and the step width oscillates, so a
    fraction of it is fed back.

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
        for name, k in (("state_feedback", state_feedback), ("liftoff_feedback", liftoff_feedback)):
            if not (0.0 <= k <= 1.0):
                raise ValueError(f"MpcScheduler.{name} = {k}: expected in [0, 1]")
        if command_acceleration is not None and not (0.0 < command_acceleration <= 100.0):
            raise ValueError(f"MpcScheduler.command_acceleration = {command_acceleration}: expected in (0, 100] m/s² "
                             f"or None (the derived rate limit)")
        if not (0.001 <= period <= 0.1):
            raise ValueError(f"MpcScheduler.period = {period}: expected in [0.001, 0.1] s (10–20 ms typical)")
        cfg_w, cfg_m = walking.config, mpc.config
        t_s = walking.single_support_duration + walking.double_support_duration
        if abs(t_s - cfg_m.step_duration) > 1e-9:
            raise ValueError(f"MpcScheduler: gait T_ss + T_ds = {t_s} s but the MPC's step_duration = "
                             f"{cfg_m.step_duration} s: expected equal (the LIPM's step is the gait's)")
        if abs(cfg_w.step_duration - cfg_m.step_duration) > 1e-9 or abs(cfg_w.z_com - cfg_m.z_com) > 1e-9:
            raise ValueError(f"MpcScheduler: WalkingReferenceConfig (step_duration {cfg_w.step_duration}, z_com "
                             f"{cfg_w.z_com}) differs from the MPC's ({cfg_m.step_duration}, {cfg_m.z_com})")
        if mailbox.horizon_steps != cfg_m.horizon_steps:
            raise ValueError(f"MpcScheduler: mailbox sized for {mailbox.horizon_steps} steps, MPC horizon "
                             f"{cfg_m.horizon_steps}")
        if not (isinstance(stop_steps, int) and 0 <= stop_steps <= 20):
            raise ValueError(f"MpcScheduler.stop_steps = {stop_steps!r}: expected an integer in [0, 20]")
        self.mpc, self.mailbox, self.walking, self.period = mpc, mailbox, walking, period
        self.state_feedback = state_feedback
        self.liftoff_feedback = liftoff_feedback
        self.liftoff_solves = 0
        self._was_single_support = False
        limits = _core.WalkCommandLimits.from_mpc_config(cfg_m)
        if command_acceleration is not None:
            limits.max_forward_acceleration = min(limits.max_forward_acceleration, command_acceleration)
            if limits.max_lateral_acceleration > 0.0:
                limits.max_lateral_acceleration = min(limits.max_lateral_acceleration, command_acceleration)
        self.limits = limits
        self.limiter = _core.WalkCommandLimiter(limits)
        walking.set_command_limits(limits)  # request_start saturates its start velocity with the same rule
        self.command_acceleration = command_acceleration
        self.stop_steps = stop_steps
        self._stop_after_step = None  # the gait's stop: at this step index, once the command is at rest
        self.command = WalkCommand()
        self.command_saturated = False
        self.saturated_solves = 0
        self.rate_limited_solves = 0
        self.invalid_commands = 0
        self.set_command(command or WalkCommand())
        self.solves = 0
        self.not_converged = 0
        self._last_failed = False
        self.solve_s: list = []

    @property
    def applied(self) -> WalkCommand:
        """What the MPC saw last (saturated and rate-limited)."""
        return _copy(self.limiter.applied)

    @property
    def reachable(self) -> WalkCommand:
        """The nearest reachable command to the current one (its saturation, without the rate limit)."""
        c, _ = _core.saturate_walk_command(self.limits, self.command)
        return c

    def set_command(self, command: WalkCommand) -> None:
        """New velocity command, used from the next solve: saturated to what the robot can reach (a
        non-finite component: zero, stand still) and reached at the rate limit."""
        self.command = _copy(command)
        reach, status = _core.saturate_walk_command(self.limits, self.command)
        self._note(status)
        if status & _SATURATED:
            _log.warning("walking command %s is beyond reach: walking at %s", self.command, reach)
        elif status & _INVALID:
            _log.warning("walking command %s is not finite: standing still", self.command)

    def _note(self, status: int) -> None:
        if status & _SATURATED:
            self.command_saturated = True
        if status & _INVALID:
            self.invalid_commands += 1

    def start(self, first_swing=None) -> None:
        """Start walking (first swing foot: left by default, or right when walking to the right). From
        standing (or stopping) the gait initiation aims at the command one step of acceleration from
        rest (WalkCommandLimiter.start); while walking it only cancels a pending stop."""
        self._stop_after_step = None
        phase = self.walking.phase
        if phase not in (_core.GaitPhase.standing, _core.GaitPhase.stopping):
            self.walking.request_start(first_swing if first_swing is not None else _core.FootSide.left)  # cancels a stop
            return
        status = self.limiter.start(self.command)
        self._note(status)
        a = self.limiter.applied
        if first_swing is None:
            first_swing = _core.FootSide.right if self.limiter.target.lateral < 0 else _core.FootSide.left
        self.walking.request_start(first_swing, np.array([a.forward, a.lateral], dtype=float))

    def stop(self) -> None:
        """Stop walking: the command ramps to zero; the gait's stop once it is at rest and stop_steps
        steps have passed."""
        self.set_command(WalkCommand(0.0, 0.0, 0.0))
        if self.walking.phase == _core.GaitPhase.standing:
            self._stop_after_step = None
            self.walking.request_stop()
        else:
            self._stop_after_step = self.walking.telemetry.step_index + self.stop_steps
            self._maybe_stop()

    @property
    def stop_pending(self) -> bool:
        """A stop() waits for its deceleration."""
        return self._stop_after_step is not None

    def _maybe_stop(self) -> None:
        a = self.limiter.applied
        at_rest = a.forward == 0.0 and a.lateral == 0.0 and a.yaw_rate == 0.0
        if at_rest and self.walking.telemetry.step_index >= self._stop_after_step:
            self._stop_after_step = None
            self.walking.request_stop()

    def step(self) -> bool:
        """One MPC update from the tick's current request; True if a plan was posted."""
        if self._stop_after_step is not None:
            self._maybe_stop()
        r = self.walking.mpc_request
        single = self.walking.phase == _core.GaitPhase.single_support
        liftoff = single and not self._was_single_support
        self._was_single_support = single
        if not r.valid:
            return False
        # after a failed solve: toward standing still, until the MPC solves again
        requested = WalkCommand() if self._last_failed else self.command
        status = self.limiter.update(requested, self.period)
        if not self._last_failed:
            self._note_solve(status)
        c = self.limiter.applied
        t0 = time.perf_counter()
        k = self.state_feedback  # the MPC's initial state: x_ref + k (x_est − x_ref)
        if liftoff and self.liftoff_feedback > 0.0:
            k = self.liftoff_feedback
            self.liftoff_solves += 1
        c_com = r.c_ref_world + k * (r.c_com_world - r.c_ref_world)
        v_com = r.v_ref_world + k * (r.v_com_world - r.v_ref_world)
        plan = self.mpc.solve(c_com, v_com, r.p_stance_world, r.stance_side, r.time_remaining,
                              np.array([c.forward, c.lateral]), c.yaw_rate, r.stance_yaw)
        self.solve_s.append(time.perf_counter() - t0)
        self.solves += 1
        self._last_failed = plan.status != _core.LipmMpcStatus.solved
        if self._last_failed:
            self.not_converged += 1
        return bool(self.mailbox.post(plan, r.t_state))

    def _note_solve(self, status: int) -> None:
        if status & _SATURATED:
            self.saturated_solves += 1
            self.command_saturated = True
        if status & _RATE_LIMITED:
            self.rate_limited_solves += 1
