"""`poise bench push`: a scan then a bisection on the pelvis impulse, beside the analytic ankle-only bound."""
import json
import math

import pytest

from poise import cli
from poise.sim import push


def test_ankle_only_bound_is_m_omega_d_edge():
    b = push.ankle_only_bound("forward")
    assert b["d_edge_m"] == pytest.approx(0.14 - 0.02)       # toe − CoM offset
    assert b["impulse_Ns"] == pytest.approx(45.0 * math.sqrt(9.81 / 0.85) * 0.12, rel=1e-6)
    assert push.ankle_only_bound("backward")["d_edge_m"] == pytest.approx(0.08 + 0.02)


def test_scan_and_bisection_bracket_the_first_fall(capsys):
    assert cli.main(["bench", "push", "--direction", "backward", "--max-impulse", "24", "--step", "4",
                     "--tolerance", "1", "--no-noise"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert 0 < r["first_fall_Ns"] - r["max_impulse_Ns"] <= 1.0
    survived = {t["impulse_Ns"]: t["survived"] for t in r["trials"]}
    assert survived[r["max_impulse_Ns"]] is True and survived[r["first_fall_Ns"]] is False
    # every impulse tried below the result was survived (the scan's guarantee)
    assert all(ok for j, ok in survived.items() if j <= r["max_impulse_Ns"])
    scan = [t["impulse_Ns"] for t in r["trials"]][: int(r["first_fall_Ns"] // 4) + 1]
    assert scan == [4.0 * i for i in range(len(scan))]
    assert 0 < r["max_impulse_Ns"] < r["ankle_only_bound_Ns"] * 2


def test_bad_direction_and_bracket_are_rejected():
    with pytest.raises(ValueError, match="'up'"):
        push.max_impulse("up")
    with pytest.raises(ValueError, match="low < high"):
        push.max_impulse("left", low=5, high=1)
    with pytest.raises(ValueError, match="step 0"):
        push.max_impulse("left", step=0)


def test_the_search_per_noise_seed_reports_the_median_and_the_range(monkeypatch):
    searched = []

    def fake_search(direction, *, seed, **kw):
        searched.append((seed, kw["step"]))
        value = {3: 21.0, 5: 23.5, 7: 22.0}[seed]
        return {"max_impulse_Ns": value, "first_fall_Ns": value + 0.25, "seed": seed, "trials": [],
                "scan_step_Ns": kw["step"], "ankle_only_bound_Ns": 20.0, "d_edge_m": 0.12,
                "momentum_coordination": True}

    monkeypatch.setattr(push, "max_impulse", fake_search)
    r = push.max_impulse_over_seeds("forward", [3, 5, 7], step=0.5)
    assert searched == [(3, 0.5), (5, 0.5), (7, 0.5)]          # one search per seed, same settings
    assert r["max_impulse_Ns"] == 22.0 and r["ratio_to_bound"] == pytest.approx(1.1)
    assert (r["max_impulse_min_Ns"], r["max_impulse_max_Ns"]) == (21.0, 23.5)
    assert [s["seed"] for s in r["per_seed"]] == [3, 5, 7]
    with pytest.raises(ValueError, match="without sensor noise"):
        push.max_impulse_over_seeds("forward", [1, 2], sensor_noise=False)
    with pytest.raises(ValueError, match="no repeats"):
        push.max_impulse_over_seeds("forward", [1, 1])


def test_seeds_on_the_command_line(capsys):
    assert cli.main(["bench", "push", "--direction", "backward", "--max-impulse", "24", "--step", "4",
                     "--tolerance", "2", "--seeds", "1,2"]) == 0
    r = json.loads(capsys.readouterr().out)
    per_seed = [s["max_impulse_Ns"] for s in r["per_seed"]]
    assert r["seeds"] == [1, 2] and len(per_seed) == 2
    assert r["max_impulse_Ns"] == pytest.approx(sum(per_seed) / 2)   # the median of two
    assert r["max_impulse_min_Ns"] == min(per_seed) > 0
    for bad, why in (("1,x", "comma-separated integers"), ("2,2", "distinct")):
        assert cli.main(["bench", "push", "--direction", "left", "--seeds", bad]) == 2
        assert why in capsys.readouterr().err
    assert cli.main(["bench", "push", "--direction", "left", "--seeds", "1,2", "--no-noise"]) == 2
    assert "without sensor noise" in capsys.readouterr().err
