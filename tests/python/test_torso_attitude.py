"""The torso attitude law (Foot Tilting §III-C) in the closed loop: after a push it
brings the torso back upright, where the fixed standing reference it replaces
leaves an offset; it is configurable from YAML and validated there."""
import numpy as np
import pytest

from poise import _core
from poise.sim import stand


def _run(tmp_path, enabled: bool):
    push = _core.Push(np.array([90.0, 0.0, 0.0]), 0.5, 0.1)  # 9 N·s forward, survived either way
    path = tmp_path / f"attitude_{enabled}.yaml"
    path.write_text(f"torso_attitude:\n  enabled: {str(enabled).lower()}\n")
    result = stand.run_stand(3.5, [push], sensor_noise=False, config=path)
    assert result.summary["fell"] is False
    a = _core.closed_loop_log_arrays(result.log)
    return np.asarray(a["time"]), np.degrees(np.abs(np.asarray(a["torso"][1]))), np.asarray(a["torso"][4])


def test_the_law_brings_the_torso_back_upright_after_a_push(tmp_path):
    t, pitch_on, rate_on = _run(tmp_path, True)
    _, pitch_off, rate_off = _run(tmp_path, False)
    late = t > 3.0
    assert pitch_on.max() > 0.5                      # the push did tilt the torso
    assert pitch_on[late].max() < 0.05               # back upright (deg)
    assert pitch_on[late].max() < 0.5 * pitch_off[late].max()
    assert np.abs(rate_on).max() > 0.02 and np.all(rate_off == 0.0)  # the law drives the reference


def test_gains_come_from_yaml_and_bad_values_name_the_field(tmp_path):
    from poise.config import load_config
    from poise.robots import pa45

    names = list(_core.MujocoRobot(_core.MujocoRobotOptions(xml=pa45().mjcf())).actuator_names)
    good = tmp_path / "good.yaml"
    good.write_text("torso_attitude:\n  kp: 3.5\n  ki: 0.4\n")
    cfg = load_config(good, names)
    assert cfg.torso_attitude.kp == 3.5 and cfg.torso_attitude.ki == 0.4 and cfg.torso_attitude.kd == 0.2
    bad = tmp_path / "bad.yaml"
    bad.write_text("torso_attitude:\n  max_rate: -1.0\n")
    with pytest.raises(ValueError, match="max_rate"):
        load_config(bad, names)


def _mean_pelvis_pitch_deg(result, after: float) -> float:
    a = _core.closed_loop_log_arrays(result.log)
    t, (w, x, y, z) = np.asarray(a["time"]), np.asarray(a["base_quat_true"])
    pitch = np.degrees(np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0)))
    return float(pitch[t > after].mean())


def test_the_kinematic_controller_integrates_the_servos_lean_away_by_default(tmp_path):
    """Under the kinematic controller the default K_i is K_p²/(4 (1 + K_d)): the pelvis's steady forward lean
    that pa45-position's compliant servos leave while walking (about 4° with K_i = 0) is integrated
    away; a K_i given in the configuration is used as given."""
    from poise.sim.walk import run_walk

    zero = tmp_path / "ki0.yaml"
    zero.write_text("torso_attitude:\n  ki: 0.0\n")
    runs = {name: run_walk(0.3, 8.0, robot="pa45-position", embedded_motion=True, sensor_noise=False, config=cfg)
            for name, cfg in (("default", None), ("zero", zero))}
    assert not any(r.summary["fell"] for r in runs.values())
    lean = {name: _mean_pelvis_pitch_deg(r, 5.0) for name, r in runs.items()}
    assert lean["zero"] > 2.0                          # the lean is there without the integral
    assert abs(lean["default"]) < 0.4 * lean["zero"]   # and mostly gone with it


def test_the_default_integral_gain_is_resolved_per_controller():
    cfg = _core.TorsoAttitudeConfig()
    assert cfg.ki < 0.0                                # the controller's default
    assert cfg.effective_ki(False) == 0.0
    critical = cfg.kp ** 2 / (4.0 * (1.0 + cfg.kd))     # (1 + K_d) s² + K_p s + K_i critically damped
    assert cfg.effective_ki(True) == pytest.approx(critical)
    assert _core.TorsoAttitude(cfg, True).config.ki == pytest.approx(critical)
    assert cfg.effective_ki(True, True) == 0.0         # the vibration damping reads the pelvis's rate as sway
