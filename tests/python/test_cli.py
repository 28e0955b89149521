"""The `poise` command line: the demo writes what the README promises."""
import json

import pytest

from poise import cli


def test_demo_writes_summary_and_plots(tmp_path):
    assert cli.main(["demo", "--out", str(tmp_path), "--grid", "7", "5"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["robot"]["mass_kg"] == pytest.approx(45.0, rel=0.02)
    for side in ("left", "right"):
        ankle = summary["ankles"][side]
        assert ankle["ik_solved_fraction"] == 1.0
        assert ankle["mujoco_linkage_vs_forward_max_err_rad"] < 1e-3
        assert ankle["fk_roundtrip_err_max_rad"] < 1e-9
        assert (tmp_path / f"ankle_workspace_{side}.png").stat().st_size > 10_000
    for name in summary["renders"]:
        assert (tmp_path / name).stat().st_size > 10_000


def test_unknown_command_is_rejected(capsys):
    with pytest.raises(SystemExit):
        cli.main(["fly"])
    assert "invalid choice" in capsys.readouterr().err


def test_sim_walk_takes_the_walking_com_weight_and_refuses_a_bad_one(tmp_path, capsys):
    out = tmp_path / "walk"
    assert cli.main(["sim", "walk", "--speed", "0.2", "--duration", "1.5", "--com-weight-scale", "1",
                     "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["walking_weight_scales"]["com"] == 1.0
    assert summary["arm_swing_rad_per_m"] == 2.0  # the default
    assert cli.main(["sim", "walk", "--speed", "0.2", "--duration", "1.5", "--com-weight-scale", "0.5",
                     "--out", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err
    assert "walking_com_weight_scale = 0.5" in err and "[1, 10]" in err


def test_sim_walk_takes_the_walking_com_gains_and_refuses_bad_ones(tmp_path, capsys):
    out = tmp_path / "walk"
    assert cli.main(["sim", "walk", "--speed", "0.2", "--duration", "1.5", "--com-gain-scale-sagittal", "1,0.5",
                     "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["walking_com_gain_scales"] == {"sagittal_kp_kd": [1.0, 0.5], "lateral_kp_kd": [0.16, 0.4]}
    assert cli.main(["sim", "walk", "--speed", "0.2", "--duration", "1.5", "--com-gain-scale-lateral", "0.5,5",
                     "--out", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err
    assert "walking_com_kd_scale_lateral = 5" in err and "(0, 4]" in err
    with pytest.raises(SystemExit):
        cli.main(["sim", "walk", "--speed", "0.2", "--duration", "1.5", "--com-gain-scale-lateral", "0.5",
                  "--out", str(tmp_path / "bad2")])
    assert "expected two numbers KP,KD" in capsys.readouterr().err
