"""The standing recovery step (controller.recovery_step, --allow-step): support-base planning (GMC §IV-A) places and
times one step when the capture point leaves the support polygon, so a push that topples the robot on flat feet
is survived with the step; the robot's derived defaults, the flag and bad fields named."""
import json

import pytest

from poise import cli, config
from poise.robots import load_robot
from poise.sim.push import push_trial


def _trial(direction, impulse, allow_step, robot="pa45"):
    return push_trial(direction, impulse, robot=robot, sensor_noise=False, allow_step=allow_step).summary


@pytest.mark.parametrize("direction, impulse", [("forward", 30.0), ("backward", 30.0)])
def test_a_push_that_topples_the_standing_robot_is_survived_with_a_step(direction, impulse):
    without = _trial(direction, impulse, False)
    with_step = _trial(direction, impulse, True)
    assert without["fell"] and without["recovery_steps"] == 0
    assert not with_step["fell"], with_step["fall_reason"]
    assert with_step["recovery_step_armed"] and with_step["recovery_steps"] >= 1


def test_the_defaults_come_from_the_robot():
    for name in ("pa45", "pa45-small"):
        r = load_robot(name)
        c = r.balance_controller_config()
        rs, q, w = c.recovery_step, r.quantities, r.walking_parameters()
        assert not rs.enabled
        assert rs.planner.max_step_length == pytest.approx(0.55 * q.leg_length)
        assert rs.planner.max_step_width == pytest.approx(w.max_step_width)
        assert rs.planner.min_swing_duration == pytest.approx(0.8 * w.single_support)
        assert rs.planner.danger_margin == pytest.approx(c.wbc.cop_margin)
        assert rs.gait.start_shift_duration == pytest.approx(rs.gait.unload_ramp_duration)


def test_the_flag_and_the_yaml_switch_arm_it(tmp_path):
    out = tmp_path / "o"
    assert cli.main(["sim", "stand", "--allow-step", "--duration", "0.3", "--no-noise", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["recovery_step_armed"] is True and s["recovery_steps"] == 0 and not s["fell"]
    on = tmp_path / "step.yaml"
    on.write_text("recovery_step:\n  enabled: true\n  planner: {max_step_length: 0.3}\n")
    cfg = config.load_config(on)
    assert cfg.recovery_step.enabled and cfg.recovery_step.planner.max_step_length == 0.3


@pytest.mark.parametrize("text, expected", [
    ("recovery_step: {planner: {max_step_length: 0}}", r"recovery_step\.planner\.max_step_length = 0"),
    ("recovery_step: {trigger_margin: -1}", r"recovery_step\.trigger_margin = -1"),
    ("recovery_step: {planner: {min_swing_duration: 0.5, max_swing_duration: 0.3}}",
     r"max_swing_duration = 0\.3.*>= min_swing_duration"),
    ("recovery_step: {enabeld: true}", r"recovery_step\.enabeld: unknown key.*enabled"),
])
def test_a_bad_field_is_refused_naming_it(tmp_path, text, expected):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    with pytest.raises(config.ConfigError, match=expected):
        config.load_config(p)


def test_it_is_refused_with_the_kinematic_controller(tmp_path, capsys):
    assert cli.main(["sim", "stand", "--robot", "pa45-position", "--embedded-motion", "--allow-step",
                     "--duration", "0.1", "--out", str(tmp_path / "o")]) == 2
    assert "allow_step" in capsys.readouterr().err
