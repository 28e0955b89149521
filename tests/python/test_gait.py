"""The bound swing trajectory and gait scheduler: configuration errors, the
swing's end states and re-targeting, and a start → steps → stop walk driven
from Python with a simulated F/T sensor and LipmMpc footsteps."""
import numpy as np
import pytest

import poise

WEIGHT = 441.0  # pa45 [N]


def test_bad_configs_raise_value_errors_naming_the_field():
    cfg = poise.GaitSchedulerConfig()
    cfg.load_ramp_duration = 0.09  # + 0.04 unload > 0.1 double support
    with pytest.raises(ValueError, match=r"GaitSchedulerConfig\.load_ramp_duration = 0\.09"):
        poise.GaitScheduler(cfg)
    scfg = poise.SwingTrajectoryConfig()
    scfg.apex_height = -0.01
    with pytest.raises(ValueError, match=r"SwingTrajectoryConfig\.apex_height"):
        poise.SwingTrajectory(scfg)
    cfg = poise.GaitSchedulerConfig()
    cfg.swing = scfg
    with pytest.raises(ValueError, match=r"GaitSchedulerConfig\.swing\.apex_height"):
        cfg.validate()


def test_swing_reaches_the_apex_and_lands_at_rest_and_retargets_smoothly():
    swing = poise.SwingTrajectory()
    assert swing.start(np.zeros(3), 0.0, np.array([0.2, 0.0, 0.0]), 0.3, 0.3)
    apex = swing.sample(swing.apex_time)
    assert apex.p_foot[2] == pytest.approx(swing.config.apex_height, abs=1e-12)
    assert apex.v_foot[2] == pytest.approx(0.0, abs=1e-9)
    end = swing.sample(0.3)
    np.testing.assert_allclose(end.p_foot, [0.2, 0.0, 0.0], atol=1e-10)
    np.testing.assert_allclose(end.v_foot, 0.0, atol=1e-9)
    assert end.yaw == pytest.approx(0.3)
    before = swing.sample(0.1)
    assert swing.retarget(0.1, np.array([0.25, 0.03, 0.0]), 0.3)
    after = swing.sample(0.1)
    np.testing.assert_allclose(after.p_foot, before.p_foot, atol=1e-12)
    np.testing.assert_allclose(after.v_foot, before.v_foot, atol=1e-9)
    np.testing.assert_allclose(swing.sample(0.3).p_foot, [0.25, 0.03, 0.0], atol=1e-10)
    assert not swing.retarget(0.29, np.array([0.3, 0.0, 0.0]), 0.0)  # too close to touchdown


def _forces(out):
    """Simulated F/T: the feet in contact share the weight by their ramps; the
    swing foot feels the ground from its planned touchdown time on."""
    feet = out.feet
    total = sum(f.force_scale for f in feet if f.in_contact)
    f = np.zeros(2)
    for k, foot in enumerate(feet):
        if foot.in_contact:
            f[k] = WEIGHT * foot.force_scale / total
        elif out.time_in_phase >= out.phase_duration - 1e-9:
            f[k] = 300.0
    return f


def test_a_walk_through_python_with_mpc_footsteps():
    gait = poise.GaitScheduler()
    gait.reset(np.array([0.0, 0.09, 0.0]), 0.0, np.array([0.0, -0.09, 0.0]), 0.0)
    mpc = poise.LipmMpc()
    out = gait.update(np.array([WEIGHT / 2, WEIGHT / 2]))
    assert out.phase == poise.GaitPhase.standing
    gait.request_start(poise.FootSide.left)
    phases, touchdowns, updates = [], [], set()
    for tick in range(3000):
        out = gait.update(_forces(out))
        if not phases or phases[-1] != out.phase:
            phases.append(out.phase)
        if out.phase in (poise.GaitPhase.single_support, poise.GaitPhase.double_support,
                         poise.GaitPhase.starting) and tick % 20 == 0:
            # a 50 Hz MPC: stance = the foot that stays, its footstep to the foot that lifts / swings
            stance = out.feet[0 if out.stance_side == poise.FootSide.left else 1].reference.p_foot[:2]
            remaining = out.time_to_touchdown + 0.5 * gait.double_support_duration
            plan = mpc.solve(np.array([stance[0], 0.0]), np.array([0.3, 0.0]), stance, out.stance_side,
                             min(remaining, mpc.config.step_duration), np.array([0.3, 0.0]))
            updates.add(gait.apply_plan(plan))
        for f in out.feet:
            assert 0.0 <= f.force_scale <= 1.0
            assert f.in_contact != f.swinging
        assert max(f.force_scale for f in out.feet if f.in_contact) == 1.0
        if out.events.touchdown:
            touchdowns.append(out.feet[0 if out.events.side == poise.FootSide.left else 1].reference.p_foot)
            assert not out.events.early_touchdown and not out.events.late_touchdown
            if len(touchdowns) == 4:
                gait.request_stop()
        if out.events.walking_stopped:
            break
    S, D = poise.GaitPhase.single_support, poise.GaitPhase.double_support
    # the stop came on the 4th touchdown's tick: that double support turns into the stop at once
    assert phases == [poise.GaitPhase.starting, S, D, S, D, S, D, S, D, poise.GaitPhase.stopping,
                      poise.GaitPhase.standing]
    assert out.step_index == 4
    assert poise.FootstepUpdate.retargeted in updates and poise.FootstepUpdate.stored in updates
    xs = [p[0] for p in touchdowns]
    assert all(b > a for a, b in zip(xs, xs[1:]))  # the MPC's footsteps walk forward
    assert all(f.in_contact and f.force_scale == 1.0 for f in out.feet)
