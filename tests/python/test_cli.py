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
