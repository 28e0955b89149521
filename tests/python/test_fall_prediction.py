"""`poise bench fall-prediction`: the indicators' verdicts against the outcome over a grid of standing pushes."""
import json

import pytest

from poise import cli
from poise.sim import fall_prediction


def test_the_grid_lands_on_its_decimals_and_refuses_an_empty_range():
    assert fall_prediction.ratio_grid(0.5, 1.0, 0.1) == [0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    assert fall_prediction.ratio_grid(1.0, 1.0, 0.5) == [1.0]
    with pytest.raises(ValueError, match="LOW <= HIGH"):
        fall_prediction.ratio_grid(2.0, 1.0, 0.1)
    with pytest.raises(ValueError, match="STEP > 0"):
        fall_prediction.ratio_grid(0.5, 1.0, 0.0)


def test_every_trial_of_the_grid_is_run_and_each_miss_is_named(monkeypatch):
    ran = []

    def fake_outcome(direction, impulse, *, seed, strategy, **kw):
        ran.append((direction, strategy, impulse, seed))
        fell = impulse > 20.0
        # the energy verdict calls seed 2's 19.85 N·s push a fall (a false alarm); the capture point agrees
        return {"survived": not fell, "energy_predicts_fall": fell or (seed == 2 and impulse > 19.0),
                "capture_point_predicts_fall": fell}

    monkeypatch.setattr(fall_prediction, "trial_outcome", fake_outcome)
    monkeypatch.setattr(fall_prediction, "ankle_only_bound", lambda d, robot: {"impulse_Ns": 18.05})
    r = fall_prediction.sweep(["forward"], ["hip"], [1, 2], [1.0, 1.1, 1.2])
    assert sorted(ran) == sorted(("forward", "hip", round(x * 18.05, 3), s) for x in (1.0, 1.1, 1.2) for s in (1, 2))
    rep = r["per_direction"]["forward"]["strategies"]["hip"]
    assert rep["capture_point"]["accuracy"] == 1.0
    e = rep["energy"]
    assert (e["predicted_fell"], e["predicted_survived"], e["false_alarm"], e["missed_fall"]) == (2, 3, 1, 0)
    assert e["accuracy"] == pytest.approx(5 / 6)
    assert rep["misses"]["energy"] == [{"impulse_Ns": 19.855, "seed": 2, "outcome": "survived", "verdict": "fall"}]
    row = rep["per_impulse"][1]
    assert (row["impulse_Ns"], row["runs"], row["survived"], row["energy_predicts_fall"]) == (19.855, 2, 2, 1)
    assert r["prediction_delay_s"] == 0.1    # the verdicts are read until 0.1 s after the push


def test_bad_arguments_are_refused_naming_them(capsys):
    with pytest.raises(ValueError, match="'up'"):
        fall_prediction.sweep(["up"], ["hip"], [1], [1.0])
    with pytest.raises(ValueError, match="'knee'"):
        fall_prediction.sweep(["forward"], ["knee"], [1], [1.0])
    with pytest.raises(ValueError, match="no repeats"):
        fall_prediction.sweep(["forward"], ["hip"], [1, 1], [1.0])
    assert cli.main(["bench", "fall-prediction", "--ratios", "0.5-2"]) == 2
    assert "--ratios '0.5-2'" in capsys.readouterr().err


def test_a_small_sweep_runs_the_real_trials(capsys):
    # far below and far above the bound: both verdicts right, the outcomes as the physics has them
    assert cli.main(["bench", "fall-prediction", "--direction", "forward", "--strategy", "ankle",
                     "--ratios", "0.4:2.0:1.6", "--seeds", "1"]) == 0
    r = json.loads(capsys.readouterr().out)
    rep = r["per_direction"]["forward"]["strategies"]["ankle"]
    assert [row["survived"] for row in rep["per_impulse"]] == [1, 0]
    assert rep["energy"]["accuracy"] == 1.0 and rep["capture_point"]["accuracy"] == 1.0
