"""Any walking command is safe (issue 27): the C++ saturation rule (poise.WalkCommandLimits,
saturate_walk_command, WalkCommandLimiter) from Python, the MpcScheduler on every path, and a
property-based test over the command space in short lockstep simulations of pa45.

The property test runs a few derandomized examples (the same ones on every machine); set
POISE_WALK_COMMAND_EXAMPLES to run more (bench/walk_commands.py runs the long sweep).
"""
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from poise import _core
from poise.mpc import MpcScheduler, WalkCommand
from poise.sim import walk

SAT, RATE, INVALID = (int(_core.WalkCommandStatus.saturated), int(_core.WalkCommandStatus.rate_limited),
                      int(_core.WalkCommandStatus.invalid))


def _limits(robot="pa45", **walking):
    desc = walk.load_robot(robot)
    params = desc.walking_parameters()
    for k, v in walking.items():
        setattr(params, k, v)
    wcfg = walk.walking_reference_config(desc, desc.balance_controller_config(), params)
    return _core.WalkCommandLimits.from_mpc_config(walk.mpc_config(desc, wcfg, params))


def _pa45_limits():
    return _limits()


def test_limits_follow_the_robots_step_limits_and_timing():
    lim = _pa45_limits()
    desc = walk.load_robot("pa45")
    p = desc.walking_parameters()
    T, L, w = p.single_support + p.double_support, p.max_step_length, p.step_width
    omega = math.sqrt(9.81 / (desc.quantities.com_height - p.com_lowering))
    assert lim.max_forward_speed == pytest.approx(0.8 * L / T)
    assert lim.max_lateral_speed == pytest.approx(0.8 * min(w - p.min_step_width, p.max_step_width - w) / T)
    lo, hi = desc.spec.urdf.joints["left_hip_yaw"]["lower"], desc.spec.urdf.joints["left_hip_yaw"]["upper"]
    assert lim.max_yaw_rate == pytest.approx(0.8 * min(-lo, hi) / T)   # from the hip-yaw range
    assert lim.max_forward_acceleration == pytest.approx(0.1 * L * math.expm1(omega * T) / T ** 2)
    # a longer step reaches further
    longer = _limits(max_step_length=0.46)
    assert longer.max_forward_speed == pytest.approx(0.8 * 0.46 / T)
    # the limits are the robot's: pa45 at 0.6 x its size walks slower (equal Froude number)
    small = _limits("pa45-small")
    assert small.max_forward_speed == pytest.approx(lim.max_forward_speed * math.sqrt(0.6), rel=0.02)
    bad = _core.LipmMpcConfig()
    bad.command_saturation = 0.95
    with pytest.raises(ValueError, match="command_saturation = 0.95"):
        _core.WalkCommandLimits.from_mpc_config(bad)


def test_saturation_from_python_is_the_cpp_rule():
    lim = _pa45_limits()
    c, s = _core.saturate_walk_command(lim, WalkCommand(1.0, 0.0, 0.0))
    assert (c.forward, s) == (pytest.approx(lim.max_forward_speed), SAT)
    c, s = _core.saturate_walk_command(lim, WalkCommand(0.3, 0.05, 0.2))
    assert c == WalkCommand(0.3, 0.05, 0.2) and s == 0
    c, s = _core.saturate_walk_command(lim, WalkCommand(float("nan"), 0.0, 0.0))
    assert c == WalkCommand() and s == INVALID
    start, s = _core.walk_start_command(lim, WalkCommand(5.0, 0.0, 0.0))
    assert start.forward == pytest.approx(lim.max_forward_acceleration * lim.step_duration)
    assert s == SAT | RATE
    # the MPC's references use the same rule
    mpc = _core.LipmMpc(_core.LipmMpcConfig())
    plan = mpc.solve(np.zeros(2), np.zeros(2), np.array([0.0, -0.09]), _core.FootSide.right, 0.3,
                     np.array([5.0, 1.0]), 2.0)
    want, _ = _core.saturate_walk_command(_core.WalkCommandLimits.from_mpc_config(mpc.config), WalkCommand(5, 1, 2))
    assert list(plan.v_cmd) == [want.forward, want.lateral] and plan.yaw_rate_cmd == want.yaw_rate


def test_walking_reference_saturates_its_start_velocity():
    mcfg = _core.LipmMpcConfig()
    box = _core.PlanMailbox(mcfg.horizon_steps)
    w = _core.WalkingReference(_core.WalkingReferenceConfig(), box)
    w.request_start(_core.FootSide.left, np.array([1.0, 0.5]))
    assert list(w.start_velocity) == [1.0, 0.5]          # no limits: as given
    lim = _core.WalkCommandLimits.from_mpc_config(mcfg)
    w.set_command_limits(lim)
    w.request_start(_core.FootSide.left, np.array([1.0, 0.5]))
    want, _ = _core.walk_start_command(lim, WalkCommand(1.0, 0.5, 0.0))
    assert list(w.start_velocity) == pytest.approx([want.forward, want.lateral])
    assert w.start_velocity[0] < lim.max_forward_speed and w.start_velocity[1] <= lim.max_lateral_speed


# ---------------------------------------------------------------- the property over the command space

_EXAMPLES = int(os.environ.get("POISE_WALK_COMMAND_EXAMPLES", "6"))
_DURATION = float(os.environ.get("POISE_WALK_COMMAND_DURATION", "5.0"))

_command = st.builds(WalkCommand, st.floats(-2.0, 5.0), st.floats(-1.0, 1.0), st.floats(-2.0, 2.0))
# the start command, then up to two step changes at random times of the walk
_changes = st.lists(st.tuples(st.floats(1.0, _DURATION - 1.0), _command), max_size=2)


def _check_walk(first: WalkCommand, changes) -> None:
    r = walk.run_walk(first.forward, _DURATION, lateral=first.lateral, yaw_rate=first.yaw_rate,
                      command_changes=changes, steady_after=1.0)
    s = r.summary
    assert not s["fell"], (first, changes, s["fall_reason"])
    lim = s["command_limits"]
    # the walked speed, averaged over a gait period, stays within the reachable bound (with a margin for the
    # sway and the tracking error)
    speed = walk.period_speed(_core.closed_loop_log_arrays(r.log))
    bound = math.hypot(lim["max_speed_mps"], lim["max_lateral_mps"])
    assert speed.max() < 1.1 * bound + 0.05, (first, changes, float(speed.max()), bound)
    every = [first] + [c for _, c in changes]
    beyond = any(_core.saturate_walk_command(_pa45_limits(), c)[1] & SAT for c in every)
    assert s["command_saturated"] == beyond


@settings(max_examples=_EXAMPLES, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(first=_command, changes=_changes)
def test_any_command_walks_without_a_fall(first, changes):
    _check_walk(first, changes)


@pytest.mark.parametrize("first,changes", [
    (WalkCommand(5.0, 0.0, 0.0), [(3.0, WalkCommand(-2.0, 0.0, 0.0))]),     # the fastest reversal
    (WalkCommand(0.0, 1.0, 2.0), [(2.5, WalkCommand(5.0, -1.0, -2.0))]),    # every axis at once, reversed
])
def test_corner_commands_walk_without_a_fall(first, changes):
    _check_walk(first, changes)
