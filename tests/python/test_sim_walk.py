"""poise sim walk: a short walk on the robot's own estimator (C++ 1 kHz loop, Python MPC scheduler)."""
import json

import numpy as np
import pytest

from poise import _core
from poise.mpc import MpcScheduler, WalkCommand
from poise.sim import walk

FIELDS = ("fell", "duration_s", "realtime_factor", "speed_mps", "zmp_err_max_mm", "zmp_err_rms_mm", "com_std_mm",
          "spin_dimensionless_max", "angular_excursion_deg", "com_velocity_mps", "gait_period_s")


@pytest.fixture(scope="module")
def walk_02(tmp_path_factory):
    out = tmp_path_factory.mktemp("walk")
    result = walk.run_walk(0.2, 5.0, steady_after=1.5)
    written = walk.write_outputs(result, out)
    return result, out, written


def test_short_walk_does_not_fall_and_moves_forward(walk_02):
    result, _, _ = walk_02
    s = result.summary
    assert not s["fell"], s["fall_reason"]
    assert s["duration_s"] == pytest.approx(5.0)
    a = _core.closed_loop_log_arrays(result.log)
    # the walk starts at 0.5 s: ~4.5 s at 0.2 m/s, minus the start from rest
    dx = a["com_true"][0, -1] - a["com_true"][0, 0]
    assert 0.6 < dx < 1.1
    assert s["speed_mps"] == pytest.approx(0.2, abs=0.05)
    assert s["steps"] >= 9
    assert abs(a["com_true"][1, -1]) < 0.1          # walked straight
    assert s["gait_period_s"] == pytest.approx(0.8, abs=0.05)
    assert s["qp_failures"] == 0


def test_summary_has_every_field(walk_02):
    result, out, written = walk_02
    s = json.loads((out / "summary.json").read_text())
    for f in FIELDS:
        assert f in s, f
    for f in ("zmp_err_max_mm", "zmp_err_rms_mm", "com_std_mm", "angular_excursion_deg"):
        assert len(s[f]) == (3 if f == "angular_excursion_deg" else 2)
        assert all(np.isfinite(s[f]))
    assert set(s["com_velocity_mps"]) == {"x", "y", "z"}
    assert s["com_velocity_mps"]["x"][0] > 0.2 > s["com_velocity_mps"]["x"][1]
    assert s["spin_dimensionless_max"] > 0
    assert {"summary.json", "log.parquet", "walk.png", "torques.png"} <= set(written)
    assert s["mpc"]["solves"] > 300 and s["mpc"]["not_converged"] < s["mpc"]["solves"] // 10


def test_log_has_the_walking_columns(walk_02):
    from poise.sim.log import read_log

    _, out, _ = walk_02
    c = read_log(out / "log.parquet")
    for name in ("zmp_ref_x_m", "zmp_meas_y_m", "gait_phase", "gait_step", "plan_age_s", "spin_L_true_x_Nms"):
        assert name in c
    assert set(np.unique(c["gait_phase"])) >= {0, 1, 2, 3}
    assert c["plan_age_s"].max() < 0.0105          # a fresh plan every 10 ms


def test_scheduler_rejects_bad_configuration():
    mcfg = _core.LipmMpcConfig()
    wcfg = _core.WalkingReferenceConfig()
    box = _core.PlanMailbox(mcfg.horizon_steps)
    w = _core.WalkingReference(wcfg, box)
    with pytest.raises(ValueError, match="period"):
        MpcScheduler(_core.LipmMpc(mcfg), box, w, period=0.5)
    with pytest.raises(ValueError, match="state_feedback"):
        MpcScheduler(_core.LipmMpc(mcfg), box, w, state_feedback=2.0)
    mcfg.step_duration = 0.5
    with pytest.raises(ValueError, match="step_duration"):
        MpcScheduler(_core.LipmMpc(mcfg), box, w)
    with pytest.raises(ValueError, match="horizon"):
        MpcScheduler(_core.LipmMpc(_core.LipmMpcConfig()), _core.PlanMailbox(5), w)
    with pytest.raises(ValueError, match="forward"):
        WalkCommand(forward=float("nan")).validate()
    with pytest.raises(ValueError, match="z_com"):
        bad = _core.WalkingReferenceConfig()
        bad.z_com = -1.0
        _core.WalkingReference(bad, box)


def test_no_plan_is_posted_while_standing():
    mcfg = _core.LipmMpcConfig()
    box = _core.PlanMailbox(mcfg.horizon_steps)
    w = _core.WalkingReference(_core.WalkingReferenceConfig(), box)
    s = MpcScheduler(_core.LipmMpc(mcfg), box, w)
    assert not w.mpc_request.valid
    assert s.step() is False
    assert box.posted == 0
