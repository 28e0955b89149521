"""Momentum coordination in the closed loop: switched on by default, off by the
CLI flag or the YAML config, and its hip strategy engaged exactly while a push
saturates the ankles (the deadzone of stage 2)."""
import json

import numpy as np
import pytest

from poise import _core, cli
from poise.robots import pa45
from poise.sim import read_log, stand


def test_on_by_default_and_the_flag_switches_it_off(tmp_path):
    on = stand.run_stand(0.3, sensor_noise=False)
    assert on.summary["momentum_coordination"] is True
    out = tmp_path / "off"
    assert cli.main(["sim", "stand", "--duration", "0.3", "--no-noise", "--no-momentum-coordination",
                     "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["momentum_coordination"] is False and s["fell"] is False
    log = read_log(out / "log.parquet")
    assert np.all(log["hip_strategy"] == 0)


def test_yaml_config_switches_it_off(tmp_path):
    path = tmp_path / "off.yaml"
    path.write_text("momentum:\n  enabled: false\n")
    result = stand.run_stand(0.3, sensor_noise=False, config=path)
    assert result.summary["momentum_coordination"] is False


def test_hip_strategy_only_while_the_push_saturates_the_ankles(tmp_path):
    push = _core.Push(np.array([90.0, 0.0, 0.0]), 0.5, 0.1)  # 9 N·s forward: survived either way
    result = stand.run_stand(2.5, [push], sensor_noise=False)
    assert result.summary["fell"] is False
    stand.write_outputs(result, tmp_path)
    log = read_log(tmp_path / "log.parquet")
    t, hip = log["t_s"], log["hip_strategy"] == 1
    assert not hip[t < 0.5].any()            # standing still: the ankles suffice, l̇_ref = −K_l·l only
    assert hip[(t >= 0.5) & (t < 0.8)].any()  # the push: beyond the threshold, the hips take the rest
    assert not hip[t > 2.2].any()            # recovered: back inside the deadzone
    # while engaged, l̇_ref carries the hip part (|l̇_ref| > 0), bounded by max_rate
    cfg = pa45().balance_controller_config()
    l_dot = np.column_stack([log[f"l_dot_ref_{a}_Nm"] for a in "xyz"])
    assert np.abs(l_dot).max() <= cfg.momentum.max_rate + 1e-9
    assert np.abs(l_dot[hip]).max() > 1.0
    # forward push, CoM pushed ahead: the CoP runs to the toes, the hip part is a pitch moment
    assert np.abs(log["tau_hip_y_Nm"][hip]).max() > np.abs(log["tau_hip_x_Nm"][hip]).max()
