"""Standing push recovery by active foot tilting: the strategies by name, what a run's log says about its push
(the indicators' verdicts, the tilt figures), and the closed loop recovering a push on its toes."""
import json

import numpy as np
import pytest

from poise import _core, cli
from poise.robots import load_robot
from poise.sim import read_log
from poise.sim.push_outcome import PREDICTION_DELAY, confusion, push_outcomes
from poise.sim.strategy import STRATEGIES, apply_strategy, parse_strategies


def test_each_strategy_arms_its_recovery_modes_over_the_configuration():
    desc = load_robot("pa45")
    armed = {}
    for name in STRATEGIES:
        cfg = apply_strategy(desc.balance_controller_config(), name)
        armed[name] = (cfg.push_recovery.enabled, cfg.foot_tilt.enabled)
    assert armed == {"ankle": (False, False), "hip": (True, False), "tilt": (False, True), "auto": (True, True)}
    cfg = desc.balance_controller_config()
    before = (cfg.push_recovery.enabled, cfg.foot_tilt.enabled)
    assert (lambda c: (c.push_recovery.enabled, c.foot_tilt.enabled))(apply_strategy(cfg, None)) == before
    with pytest.raises(ValueError, match="strategy 'step': expected one of ankle, hip, tilt, auto"):
        apply_strategy(cfg, "step")
    assert parse_strategies("hip, tilt") == ["hip", "tilt"]
    for bad in ("", "hip,hip", "hip,step"):
        with pytest.raises(ValueError, match="--strategy"):
            parse_strategies(bad)


def _arrays(ticks=2000, dt=0.001):
    t = np.arange(ticks) * dt
    return {"time": t, "energy": np.full(ticks, -1.0), "capture_point": np.zeros((3, ticks)) + [[0], [0], [0.05]],
            "foot_tilt": np.zeros((3, ticks))}


def test_the_verdicts_are_read_within_the_delay_after_the_push_and_the_tilt_figures_from_the_edge_ticks():
    push = _core.Push(np.array([100.0, 0.0, 0.0]), 1.0, 0.1)
    a = _arrays()
    a["energy"][1250] = 0.5                                # 0.15 s after the push's end: too late
    (late,) = push_outcomes(a, [push])
    assert not late["energy_predicts_fall"] and late["prediction_delay_s"] == PREDICTION_DELAY
    assert "tilt_max_deg" not in late                      # the feet never tilted
    a["energy"][1150] = 0.5                                # within the delay
    a["capture_point"][2, 1020] = -0.01
    on = slice(1050, 1650)                                 # on the toes 0.6 s, up to 0.1 rad at 0.5 rad/s
    a["foot_tilt"][0, on] = 1
    ramp = np.minimum(0.5 * (a["time"][on] - 1.05), 0.1)
    a["foot_tilt"][1, on], a["foot_tilt"][2, on] = ramp, 0.9 * ramp
    (o,) = push_outcomes(a, [push])
    assert o["energy_predicts_fall"] and o["capture_point_predicts_fall"]
    assert o["tilt_max_deg"] == pytest.approx(np.degrees(0.1))
    assert o["tilt_rate_max_deg_per_s"] == pytest.approx(np.degrees(0.5 * 0.95), rel=1e-3)
    assert o["time_on_edge_s"] == pytest.approx(0.6)
    assert o["flat_again_after_s"] == pytest.approx(1.65 - 1.1)
    a["foot_tilt"][0, 1650:] = 1                           # still tilting at the end: not flat again
    assert push_outcomes(a, [push])[0]["flat_again_after_s"] is None


def test_the_confusion_counts_each_verdict_against_the_outcome():
    trials = [{"survived": False, "energy_predicts_fall": True}, {"survived": True, "energy_predicts_fall": False},
              {"survived": True, "energy_predicts_fall": True}, {"survived": False, "energy_predicts_fall": False},
              {"survived": True, "replicas_survived": 5}]  # a replica-rule trial has no verdict: left out
    c = confusion(trials, "energy_predicts_fall")
    assert (c["predicted_fell"], c["predicted_survived"], c["false_alarm"], c["missed_fall"], c["trials"]) == \
        (1, 1, 1, 1, 4)
    assert c["accuracy"] == 0.5


def test_a_forward_push_past_the_flat_feet_is_recovered_on_the_toes(tmp_path):
    # 21 N·s: past the flat feet's limit for this seed (bench push: ankle 20.0 N·s); the feet roll onto their
    # toes with the CoP on the toe edge, then land once the CoM turns back
    argv = ["sim", "stand", "--duration", "5", "--push", "210,0,2.0,0.1", "--strategy", "tilt", "--out", str(tmp_path)]
    assert cli.main(argv) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["fell"] is False and s["strategy"] == "tilt" and s["foot_tilt_armed"] and not s["hip_strategy_armed"]
    p = s["pushes"][0]
    assert 1.0 < p["tilt_max_deg"] < np.degrees(0.35)      # tilted, below the stoppers' θ_th
    assert p["time_on_edge_s"] > 0.3
    assert p["flat_again_after_s"] is not None and p["flat_again_after_s"] < 3.0
    log = read_log(tmp_path / "log.parquet")
    on_edge = log["foot_tilt_edge"] == 1                   # the toe
    fz = log["ft_left_fz_N"] + log["ft_right_fz_N"]
    cop_x = -(log["ft_left_ty_Nm"] + log["ft_right_ty_Nm"]) / fz
    assert np.median(cop_x[on_edge]) > s["sole"]["toe_m"] - 0.005   # the CoP on the toe edge while tilting
    assert (tmp_path / "push.png").stat().st_size > 10_000
    assert log["foot_tilt_edge"][-1] == 0


def test_a_bad_strategy_is_refused_naming_it(tmp_path, capsys):
    assert cli.main(["sim", "stand", "--duration", "1", "--strategy", "step", "--out", str(tmp_path)]) == 2
    assert "--strategy 'step': expected one of ankle, hip, tilt, auto" in capsys.readouterr().err
