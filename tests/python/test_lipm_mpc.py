"""The bound LIPM MPC: configuration errors, the plan's arrays, and a walk at
the commanded speed driven through the Python API."""
import numpy as np
import pytest

import poise


def _sway_velocity(mpc):
    """At rest in x; in y on the lateral sway orbit of the nominal width, at the
    start of a right-foot stance (ẏ = −ω (w/2) tanh(ωT/2))."""
    w, T = mpc.config.step_width, mpc.config.step_duration
    return np.array([0.0, -mpc.omega * 0.5 * w * np.tanh(0.5 * mpc.omega * T)])


def _walk(mpc, v_cmd, steps, ticks_per_step=20):
    """A LIPM walker re-planned ticks_per_step times a step; returns the CoM
    positions at the step boundaries and the last plan."""
    T = mpc.config.step_duration
    c, v = np.zeros(2), _sway_velocity(mpc)
    p, side = np.array([0.0, -0.09]), poise.FootSide.right
    boundaries = []
    for _ in range(steps):
        for i in range(ticks_per_step):
            plan = mpc.solve(c, v, p, side, T * (ticks_per_step - i) / ticks_per_step, v_cmd)
            assert plan.status == poise.LipmMpcStatus.solved
            for a in range(2):
                c[a], v[a] = poise.lipm_in_step(mpc.omega, np.array([c[a], v[a]]), p[a], T / ticks_per_step)
        p = plan.footsteps[0].copy()
        side = poise.FootSide.left if side == poise.FootSide.right else poise.FootSide.right
        boundaries.append(c.copy())
    return np.array(boundaries), plan


def test_defaults_follow_the_seed_table_with_a_reachable_step_length():
    cfg = poise.LipmMpcConfig()
    assert (cfg.gravity, cfg.z_com, cfg.horizon_steps, cfg.step_duration, cfg.q_velocity, cfg.r_zmp) == \
        (9.81, 0.85, 10, 0.4, 1.0, 0.1)
    assert cfg.max_step_length / cfg.step_duration >= 0.48


def test_bad_configuration_raises_naming_the_field():
    cfg = poise.LipmMpcConfig()
    cfg.step_duration = -0.4
    with pytest.raises(ValueError, match=r"LipmMpcConfig\.step_duration = -0\.4.*\(0, 5\] s"):
        poise.LipmMpc(cfg)
    cfg = poise.LipmMpcConfig()
    cfg.min_step_width = 0.3
    cfg.max_step_width = 0.2
    with pytest.raises(ValueError, match="max_step_width"):
        cfg.validate()


def test_plan_arrays_have_the_horizon_shapes():
    mpc = poise.LipmMpc(poise.LipmMpcConfig())
    plan = mpc.solve(np.zeros(2), _sway_velocity(mpc), np.array([0.0, -0.09]), poise.FootSide.right, 0.4,
                     np.array([0.3, 0.0]))
    assert plan.status == poise.LipmMpcStatus.solved
    assert plan.footsteps.shape == (10, 2) and plan.nominal_footsteps.shape == (10, 2)
    assert plan.com_position.shape == (11, 2) and plan.com_velocity.shape == (11, 2)
    assert list(plan.footstep_side[:4]) == [1, -1, 1, -1]
    assert plan.footsteps[0, 1] > 0.0 > plan.footsteps[1, 1]  # left, right, ... about the centre line
    c, v, p = plan.sample(0.4)  # the step boundary: still the stance foot's ZMP
    np.testing.assert_allclose(c, plan.com_position[0], atol=1e-9)
    np.testing.assert_allclose(v, plan.com_velocity[0], atol=1e-9)
    np.testing.assert_allclose(p, plan.p_stance, atol=1e-12)
    _, _, p = plan.sample(0.4 + 1e-9)
    np.testing.assert_allclose(p, plan.footsteps[0], atol=1e-12)


def test_the_plan_reaches_the_commanded_speed():
    mpc = poise.LipmMpc(poise.LipmMpcConfig())
    com, plan = _walk(mpc, np.array([0.48, 0.0]), steps=25)
    speed = (com[-1, 0] - com[-11, 0]) / (10 * mpc.config.step_duration)
    assert speed == pytest.approx(0.48, rel=0.01)
    assert np.all(np.diff(plan.footsteps[:, 0]) <= mpc.config.max_step_length + 1e-7)


def test_a_command_beyond_the_step_limit_is_saturated():
    mpc = poise.LipmMpc(poise.LipmMpcConfig())
    cfg = mpc.config
    _, plan = _walk(mpc, np.array([1.0, 0.0]), steps=15)
    assert plan.v_cmd[0] == pytest.approx(cfg.command_saturation * cfg.max_step_length / cfg.step_duration)
    steps = np.diff(np.vstack([plan.p_stance, plan.footsteps])[:, 0])
    np.testing.assert_allclose(steps[:5], cfg.command_saturation * cfg.max_step_length, atol=1e-3)
    assert np.all(steps <= cfg.max_step_length + 1e-7)
