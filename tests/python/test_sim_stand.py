"""`poise sim stand`: the C++ controller standing the closed-chain pa45 on its own estimator."""
import json

import pytest

from poise import cli
from poise.sim import stand


def test_stand_cli_writes_the_contracted_summary(tmp_path):
    assert cli.main(["sim", "stand", "--duration", "1.5", "--push", "40,0,0.5,0.1", "--out", str(tmp_path)]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    for key in ("fell", "duration_s", "realtime_factor", "tick_us", "qp_failures", "estimator_velocity_rmse_mps",
                "estimator_orientation_rmse_deg", "com_drift_mm"):
        assert key in s, key
    assert s["fell"] is False
    assert s["duration_s"] == pytest.approx(1.5)
    assert s["qp_failures"] == 0
    assert s["estimator_velocity_rmse_mps"] < 0.03
    assert s["estimator_orientation_rmse_deg"] < 0.5
    assert s["com_drift_mm"] < 5.0
    assert set(s["tick_us"]) == {"median", "p99"}
    # a 4 N·s push leaves the capture point well inside the feet, the energy bounded
    assert s["min_capture_point_margin_m"] > 0.02
    assert s["max_energy_J"] < 0 and s["fall_predicted_by_energy"] is False
    header = (tmp_path / "log.csv").read_text().splitlines()[0].split(",")
    assert "base_vel_est_x" in header and "zmp_y" in header
    assert len((tmp_path / "log.csv").read_text().splitlines()) == 1 + 1500
    assert (tmp_path / "stand.png").stat().st_size > 10_000


def test_a_push_far_beyond_the_ankle_strategy_is_a_fall():
    result = stand.run_stand(3.0, [stand.parse_push("400,0,0.3,0.1")], sensor_noise=False)
    assert result.summary["fell"] is True
    assert result.summary["duration_s"] < 3.0
    assert result.summary["fall_predicted_by_energy"] is True
    assert result.summary["min_capture_point_margin_m"] < 0


@pytest.mark.parametrize("bad, field", [("1,2,3", "4 numbers"), ("a,0,1,0.1", "must be a number"), ("10,0,1,0", "duration > 0")])
def test_push_parsing_names_the_problem(bad, field):
    with pytest.raises(ValueError, match=field):
        stand.parse_push(bad)
