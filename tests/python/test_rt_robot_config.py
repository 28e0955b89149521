"""poise_rt --robot / poise virtual-robot --robot: both derive the rt.yaml of `poise rt-config --robot` from the
robot file, into one folder named by the robot's files and the options, so the pair reads one configuration and
a changed robot file is never run with a stale one."""
from __future__ import annotations

import shutil

import pytest

from poise import _core
from poise.robots import load_robot
from poise.rt import _robot_config_args
from poise.rt.config import robot_rt_config


def test_the_same_robot_and_options_give_the_same_file(tmp_path):
    a = robot_rt_config("pa45-serial", bus="ethercat", port=47100, cache_dir=tmp_path)
    b = robot_rt_config("pa45-serial", bus="ethercat", port=47100, cache_dir=tmp_path)
    assert a == b and a.is_file()
    cfg = _core.load_rt_config(str(a))
    assert cfg.bus_kind == "ethercat"
    assert list(cfg.actuator_names) == list(load_robot("pa45-serial").actuator_order())
    # another bus or port: another folder
    assert robot_rt_config("pa45-serial", bus="can_mit", port=47100, cache_dir=tmp_path).parent != a.parent
    assert not list(tmp_path.glob("poise/rt/.writing-*"))  # written atomically, nothing left behind


def test_a_changed_robot_file_gets_a_new_configuration(tmp_path):
    data = load_robot("pa45-serial").spec.path.parent.parent  # the built-in robots (pa45-serial uses pa45's URDF)
    shutil.copytree(data, tmp_path / "robots")
    mine = tmp_path / "robots" / "pa45-serial"
    first = robot_rt_config(mine / "robot.yaml", cache_dir=tmp_path / "cache")
    text = (mine / "robot.yaml").read_text()
    (mine / "robot.yaml").write_text(text.replace("settle_kd: 10.0", "settle_kd: 12.0") if "settle_kd: 10.0" in text
                                     else text + "\n# edited\n")
    assert robot_rt_config(mine / "robot.yaml", cache_dir=tmp_path / "cache").parent != first.parent


def test_the_console_script_replaces_robot_by_config(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    args = _robot_config_args(["--robot", "pa45-serial", "--bus", "can_mit", "--duration", "2", "--clock", "bus"])
    assert args[0] == "--config" and args[2:] == ["--duration", "2", "--clock", "bus"]
    assert args[1] == str(robot_rt_config("pa45-serial", bus="can_mit", lockstep=True))
    assert _core.load_rt_config(args[1]).clock == "bus"  # --clock bus: the lockstep configuration
    assert _robot_config_args(["--config", "x.yaml"]) == ["--config", "x.yaml"]  # no --robot: untouched
    with pytest.raises(SystemExit, match="not both"):
        _robot_config_args(["--robot", "pa45", "--config", "x.yaml"])
    with pytest.raises(SystemExit, match="needs a value"):
        _robot_config_args(["--robot"])
    with pytest.raises(SystemExit, match="no_such_robot"):
        _robot_config_args(["--robot", "no_such_robot"])
