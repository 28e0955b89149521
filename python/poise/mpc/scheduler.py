"""MpcScheduler: solve the LIPM MPC between chunks of the C++ closed loop."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import _core


@dataclass
class WalkCommand:
    """Velocity command in the heading frame: forward [m/s], lateral [m/s], yaw rate [rad/s]."""
    forward: float = 0.0
    lateral: float = 0.0
    yaw_rate: float = 0.0

    def validate(self) -> None:
        for name in ("forward", "lateral", "yaw_rate"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f"WalkCommand.{name} = {v}: expected a finite number")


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
    footsteps are open-loop; k = 1 at lift-off corrected the same error twice
    (CoP and footstep) and the step width oscillated into a fall in 4 s; 0.3
    walked (see the closing notes of issue 4 for the figures).

    command_acceleration [m/s²] (None: off) rate-limits the forward and lateral
    command the MPC sees: from the first solve of a walk it moves toward the
    requested command by at most command_acceleration × period per solve (a
    step change to a fast walk otherwise asks the first steps for the whole
    change at once). The yaw rate is not limited.

    stop() first commands zero velocity for stop_steps steps, then asks the
    gait for the stop: the stop primitive brings the CoM to rest between the
    feet within one double support, which from 0.48 m/s needs a ZMP far ahead
    of the front foot (pa45 fell in 3 of 4 stops at 0.48 m/s with
    stop_steps = 0, the stop at the next touchdown).
    """

    def __init__(self, mpc, mailbox, walking, period: float = 0.01, command: WalkCommand | None = None,
                 state_feedback: float = 0.0, liftoff_feedback: float = 0.0,
                 command_acceleration: float | None = None, stop_steps: int = 2):
        for name, k in (("state_feedback", state_feedback), ("liftoff_feedback", liftoff_feedback)):
            if not (0.0 <= k <= 1.0):
                raise ValueError(f"MpcScheduler.{name} = {k}: expected in [0, 1]")
        if command_acceleration is not None and not (0.0 < command_acceleration <= 100.0):
            raise ValueError(f"MpcScheduler.command_acceleration = {command_acceleration}: expected in (0, 100] m/s² "
                             f"or None (no limit)")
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
        self.mpc, self.mailbox, self.walking, self.period = mpc, mailbox, walking, period
        self.state_feedback = state_feedback
        self.liftoff_feedback = liftoff_feedback
        self.liftoff_solves = 0
        self._was_single_support = False
        self.command = command or WalkCommand()
        self.command.validate()
        self.command_acceleration = command_acceleration
        if not (isinstance(stop_steps, int) and 0 <= stop_steps <= 20):
            raise ValueError(f"MpcScheduler.stop_steps = {stop_steps!r}: expected an integer in [0, 20]")
        self.stop_steps = stop_steps
        self._stop_after_step = None  # step index at which the pending stop is requested
        self.applied = WalkCommand()  # what the MPC saw last (the rate-limited command)
        self.solves = 0
        self.not_converged = 0
        self.solve_s: list = []

    def set_command(self, command: WalkCommand) -> None:
        """New velocity command, used from the next solve."""
        command.validate()
        self.command = command

    def start(self, first_swing=None) -> None:
        """Start walking (first swing foot: left by default, or right when walking to the right). The gait
        initiation aims at the command's gait (WalkingReference.request_start), or, with the rate limit
        (command_acceleration), at standing still, where the ramp starts."""
        if first_swing is None:
            first_swing = _core.FootSide.right if self.command.lateral < 0 else _core.FootSide.left
        self.applied = WalkCommand()  # a walk starts from rest: the rate limit ramps from 0
        self._stop_after_step = None
        v = (np.zeros(2) if self.command_acceleration is not None
             else np.array([self.command.forward, self.command.lateral], dtype=float))
        self.walking.request_start(first_swing, v)

    def stop(self) -> None:
        """Stop walking: zero velocity for stop_steps steps, then the gait's stop."""
        self.command = WalkCommand(0.0, 0.0, 0.0)
        if self.stop_steps == 0 or self.walking.phase == _core.GaitPhase.standing:
            self._stop_after_step = None
            self.walking.request_stop()
        else:
            self._stop_after_step = self.walking.telemetry.step_index + self.stop_steps

    @property
    def stop_pending(self) -> bool:
        """A stop() waits for its deceleration steps."""
        return self._stop_after_step is not None

    def step(self) -> bool:
        """One MPC update from the tick's current request; True if a plan was posted."""
        if self._stop_after_step is not None and self.walking.telemetry.step_index >= self._stop_after_step:
            self._stop_after_step = None
            self.walking.request_stop()
        r = self.walking.mpc_request
        single = self.walking.phase == _core.GaitPhase.single_support
        liftoff = single and not self._was_single_support
        self._was_single_support = single
        if not r.valid:
            return False
        c = self._rate_limited()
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
        if plan.status != _core.LipmMpcStatus.solved:
            self.not_converged += 1
        return bool(self.mailbox.post(plan, r.t_state))

    def _rate_limited(self) -> WalkCommand:
        want = self.command
        if self.command_acceleration is None:
            self.applied = WalkCommand(want.forward, want.lateral, want.yaw_rate)
            return self.applied
        dv = self.command_acceleration * self.period
        a = self.applied
        self.applied = WalkCommand(a.forward + min(max(want.forward - a.forward, -dv), dv),
                                   a.lateral + min(max(want.lateral - a.lateral, -dv), dv), want.yaw_rate)
        return self.applied
