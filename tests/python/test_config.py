"""YAML controller configuration: overrides over pa45's defaults, errors that name the dotted field,
export-config → load_config round trip, --config on the closed-loop commands."""
import json

import numpy as np
import pytest

from poise import cli, config
from poise.robots import pa45


def write(tmp_path, text, name="cfg.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_a_valid_override_changes_only_the_given_values(tmp_path):
    p = write(tmp_path, """
damping_kd: 2.5
wbc:
  friction: 0.5
  max_iterations: 150
  sole: {toe: 0.13}
  ankles: [{motor_torque_max: 50}, {motor_torque_max: 55.0}]
ekf:
  contact: {force_on: 70.0, dwell_ticks: 4}
  p_imu_base: [0.01, 0, 0.02]
""")
    cfg = config.load_config(p)
    ref = pa45().balance_controller_config()
    assert cfg.damping_kd == 2.5 and cfg.wbc.friction == 0.5 and cfg.wbc.max_iterations == 150
    assert cfg.wbc.sole.toe == 0.13 and cfg.wbc.sole.heel == ref.wbc.sole.heel
    assert [a.motor_torque_max for a in cfg.wbc.ankles] == [50.0, 55.0]
    assert cfg.wbc.ankles[0].roll_joint == "left_ankle_roll"
    assert cfg.ekf.contact.force_on == 70.0 and cfg.ekf.contact.dwell_ticks == 4
    assert cfg.ekf.contact.force_off == ref.ekf.contact.force_off
    np.testing.assert_array_equal(cfg.ekf.p_imu_base, [0.01, 0.0, 0.02])
    assert cfg.wbc.kp_com == ref.wbc.kp_com and cfg.dt == ref.dt
    assert list(cfg.actuator_names) == list(ref.actuator_names)


@pytest.mark.parametrize("text, expected", [
    ("wbc: {frictoin: 0.5}", [r"wbc\.frictoin: unknown key", r"did you mean 'friction'", r"a known key \(w_com, "]),
    ("ekf: {contact: {force_onn: 1}}", [r"ekf\.contact\.force_onn: unknown key", "force_off"]),
    ("gains: {}", ["gains: unknown key", "damping_kd"]),
    ("wbc: {max_iterations: 2.5}", [r"wbc\.max_iterations = 2\.5: expected an integer"]),
    ("wbc: {friction: fast}", [r"wbc\.friction = fast: expected a number"]),
    ("wbc: {friction: true}", [r"wbc\.friction = true: expected a number"]),
    ("wbc: {torso_frame: 3}", [r"wbc\.torso_frame = 3: expected a string"]),
    ("ekf: {p_imu_base: [0, 0]}", [r"ekf\.p_imu_base = \[0, 0\]: expected a list of 3 numbers"]),
    ("wbc: {ankles: [{motor_torque_max: 50}]}", [r"wbc\.ankles = .*expected a list of 2"]),
    ("wbc: {sole: 0.1}", [r"wbc\.sole = 0\.1: expected a mapping"]),
    ("wbc: {ankles: [{motor_torque_max: x}, {}]}", [r"wbc\.ankles\[0\]\.motor_torque_max = x: expected a number"]),
    ("wbc: {friction: -0.3}", [r"wbc\.friction = -0\.3", "expected"]),          # range: C++ validate()
    ("ekf: {gyro_noise: -1}", [r"ekf\.gyro_noise = -1", "expected"]),
    ("dt: 0.5", [r"^.*cfg\.yaml: dt = 0\.5.*: expected in \(0, 0\.01\]"]),
    ("wbc: {ankles: [{motor_torque_max: -5}, {}]}", [r"wbc\.ankles\[0\]\.motor_torque_max = -5"]),
    ("wbc: {friction: .nan}", [r"wbc\.friction = \.nan: expected a finite number"]),
    ("actuator_names: [a]", [r"actuator_names = \[a\]: expected no value here: it comes from robot\.actuator_names"]),
    ("- 1\n- 2", ["expected a mapping"]),
    ("wbc: {friction: [", ["not valid YAML"]),
])
def test_errors_name_the_file_and_the_dotted_field(tmp_path, text, expected):
    p = write(tmp_path, text)
    with pytest.raises(config.ConfigError) as info:
        config.load_config(p)
    msg = str(info.value)
    assert msg.startswith(str(p)), msg
    for pattern in expected:
        assert __import__("re").search(pattern, msg), (pattern, msg)


def test_an_empty_file_gives_the_defaults(tmp_path):
    assert config.to_data(config.load_config(write(tmp_path, ""))) == config.to_data(config.defaults())


def test_export_config_round_trips_to_the_defaults(tmp_path):
    out = tmp_path / "defaults.yaml"
    assert cli.main(["export-config", "--out", str(out)]) == 0
    text = out.read_text()
    assert "wbc:" in text and "ekf:" in text and "friction:" in text and "ankle_geometry" not in text
    loaded = config.load_config(out)
    assert config.to_data(loaded) == config.to_data(pa45().balance_controller_config())
    # every configurable scalar survives exactly (floats written with repr precision)
    assert loaded.wbc.knees[0].flexion_at_zero == pa45().balance_controller_config().wbc.knees[0].flexion_at_zero


def test_cli_config_is_validated_before_the_run(tmp_path, capsys):
    bad = write(tmp_path, "wbc: {friction: -1}")
    assert cli.main(["sim", "stand", "--duration", "0.2", "--config", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "poise sim stand:" in err and str(bad) in err and "wbc.friction = -1" in err
    assert not (tmp_path / "o").exists()
    assert cli.main(["bench", "push", "--direction", "forward", "--config", str(bad)]) == 2
    assert "poise bench push:" in capsys.readouterr().err


def test_cli_config_reaches_the_controller(tmp_path):
    from poise.sim import read_log

    # a shorter heel moves the support polygon's back edge from -0.08 m to -0.05 m: the capture
    # point's margin (computed by the controller over config.wbc.sole) shrinks from ~0.09 m to ~0.07 m
    good = write(tmp_path, "wbc:\n  sole: {heel: 0.05}\n")
    out = tmp_path / "o"
    assert cli.main(["sim", "stand", "--duration", "0.3", "--no-noise", "--config", str(good), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["config"] == str(good) and s["fell"] is False
    margin = read_log(out / "log.parquet")["capture_point_margin_m"]
    assert 0.05 < margin.max() < 0.08
