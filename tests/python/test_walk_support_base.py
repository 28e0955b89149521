"""Support-base planning while walking (walking.support_base, `poise sim walk --support-base`, `poise bench
walk-push`): a push at the left foot's lift-off that topples the walking robot is survived when the swing lands
where the planner puts it; no swing is re-planned on an unpushed walk; the log's columns; the defaults from the
robot; the walking-push benchmark's search and its bad input."""
import json

import numpy as np
import pytest

from poise import _core, cli
from poise.robots import load_robot
from poise.sim import walk_push
from poise.sim.walk import run_walk, walking_reference_config


@pytest.fixture(scope="module")
def liftoff():
    return walk_push.push_time("liftoff", seed=1)


def test_a_push_toward_the_swing_foot_that_topples_the_walk_is_survived_with_support_base_planning(liftoff):
    t = liftoff["push_time_s"]
    assert walk_push.PROBE_FROM <= t < walk_push.PROBE_FROM + 0.8 and liftoff["single_support_s"] > 0
    assert not walk_push.survives("left", 14.0, start=t, seed=1)
    r = run_walk(0.48, t + walk_push.SETTLE_AFTER, seed=1, support_base=True,
                 pushes=[walk_push.pelvis_push("left", 14.0, t)])
    s = r.summary
    assert not s["fell"], s["fall_reason"]
    assert s["support_base"] and s["support_base_steps"] >= 1
    a = _core.closed_loop_log_arrays(r.log)
    time, sb = a["time"], a["support_base"]
    active = sb[0] > 0.5
    assert active.any() and not active[time < t].any()  # nothing re-planned before the push
    # a re-planned swing is never longer than the gait's, and never shorter than the planner's shortest swing
    wcfg = walking_reference_config(load_robot("pa45"), load_robot("pa45").balance_controller_config())
    durations = sb[3][active]
    assert np.all(durations <= liftoff["single_support_s"] + 1e-9)
    assert np.all(durations >= wcfg.support_base.planner.min_swing_duration - 1e-9)


def test_an_unpushed_walk_replans_nothing_and_keeps_its_zmp_error():
    on = run_walk(0.48, 4.0, seed=2, support_base=True).summary
    off = run_walk(0.48, 4.0, seed=2).summary
    assert not on["fell"] and on["support_base_steps"] == 0
    assert on["zmp_err_max_mm"] == off["zmp_err_max_mm"]


def test_the_defaults_come_from_the_robot():
    for name in ("pa45", "pa45-small"):
        r = load_robot(name)
        cfg = r.balance_controller_config()
        sb = walking_reference_config(r, cfg).support_base
        q, w = r.quantities, r.walking_parameters()
        assert not sb.enabled
        assert sb.planner.max_step_length == pytest.approx(0.55 * q.leg_length)
        assert sb.planner.max_step_width == pytest.approx(w.max_step_width)
        assert sb.planner.danger_margin == pytest.approx(cfg.wbc.cop_margin)
        assert walking_reference_config(r, cfg, support_base=True).support_base.enabled


def test_the_sim_walk_flag_arms_it(tmp_path):
    out = tmp_path / "w"
    assert cli.main(["sim", "walk", "--speed", "0.3", "--duration", "1.0", "--support-base", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["support_base"] is True and summary["support_base_steps"] == 0


def test_the_walk_push_search_reports_both_modes_per_seed(monkeypatch):
    # the search on a stand-in trial: survived below a per-mode, per-seed limit
    limits = {(False, 1): 9.0, (False, 2): 11.0, (True, 1): 17.0, (True, 2): 19.5}
    monkeypatch.setattr(walk_push, "push_time", lambda phase, **k: {"push_time_s": 6.6, "liftoff_s": 6.6,
                                                                     "single_support_s": 0.3})
    monkeypatch.setattr(walk_push, "survives", lambda d, j, *, start, seed, support_base, **k:
                        j <= limits[(support_base, seed)])
    r = walk_push.compare("left", "liftoff", [1, 2], step=2.0, tolerance=0.5)
    assert r["without"]["max_impulse_Ns"] == pytest.approx(np.median([8.75, 10.75]), abs=0.5)
    assert r["with_support_base"]["max_impulse_min_Ns"] <= 17.0 and r["with_support_base"]["worst_seed"] == 1
    assert r["ratio"] > 1.5 and [p["seed"] for p in r["without"]["per_seed"]] == [1, 2]


@pytest.mark.parametrize("argv, message", [
    (["--seeds", "1,1"], "--seeds"),
    (["--jobs", "0"], "--jobs"),
])
def test_walk_push_bad_input_is_named(argv, message, capsys):
    assert cli.main(["bench", "walk-push", "--direction", "left", "--phase", "liftoff", *argv]) == 2
    assert message in capsys.readouterr().err
    with pytest.raises(ValueError, match="--phase"):
        walk_push.push_time("late")
