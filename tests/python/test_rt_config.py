"""poise rt-config writes a configuration that the C++ loader (the one poise_rt
runs) accepts, and bad files are rejected naming the field."""
import pathlib

import numpy as np
import pytest
import yaml

from poise import _core
from poise.cli import main
from poise.rt import read_log, write_rt_config


def test_rt_config_cli_writes_a_file_poise_rt_loads(tmp_path):
    assert main(["rt-config", "--out", str(tmp_path), "--bus", "ethercat", "--port", "47100", "--lockstep"]) == 0
    c = _core.load_rt_config(str(tmp_path / "rt.yaml"))
    assert c.bus_kind == "ethercat"
    assert c.clock == "bus"
    assert len(c.actuator_names) == 21
    assert pathlib.Path(c.urdf_path).is_file() and pathlib.Path(c.mjcf_path).is_file()
    assert c.log_columns[:3] == ["t", "state", "faults"]
    assert c.controller.momentum.enabled


def test_rt_config_stand_pose_is_the_simulated_nominal_stance(tmp_path):
    path = write_rt_config(tmp_path, bus="can_mit")
    data = yaml.safe_load(path.read_text())
    robot = _core.MujocoRobot(_core.MujocoRobotOptions(xml=(tmp_path / "pa45.mjcf").read_text()))
    frame = robot.read_sensors()
    pose = data["loop"]["stand_pose"]
    assert sorted(pose) == sorted(robot.actuator_names)  # a mapping (written in key order)
    np.testing.assert_allclose([pose[n] for n in robot.actuator_names], frame.encoder_position)
    # every motor's torque limit is representable in its MIT range
    for m in data["bus"]["can"]["motors"]:
        assert m["limits"]["t_max"] > m["channel"]["torque_limit"] > 0


def test_bad_rt_config_names_file_field_value_and_expectation(tmp_path):
    path = write_rt_config(tmp_path, bus="can_mit")
    data = yaml.safe_load(path.read_text())
    data["controller"]["wbc"]["kp_com"] = "stiff"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=r"rt\.yaml: controller\.wbc\.kp_com = stiff: expected a number"):
        _core.load_rt_config(str(path))
    with pytest.raises(ValueError, match="port"):
        write_rt_config(tmp_path / "x", port=80)


def test_read_log_reads_the_format_and_counts_gaps(tmp_path):
    cols = ["seq", "t", "x"]
    rows = np.array([[0, 0.0, 1.0], [1, 0.001, 2.0], [4, 0.004, 3.0]])  # records 2, 3 dropped
    p = tmp_path / "a.log"
    p.write_bytes(b"POISE_RT_LOG 1 3\n" + ",".join(cols).encode() + b"\n" + rows.astype("<f8").tobytes())
    log = read_log(p)
    assert log["dropped"] == 2
    np.testing.assert_array_equal(log["x"], [1.0, 2.0, 3.0])
    p.write_bytes(b"NOT A LOG\n")
    with pytest.raises(ValueError, match="not a poise_rt log"):
        read_log(p)


def test_poise_rt_executable_runs_and_rejects_bad_input(tmp_path):
    """The compiled poise_rt ships with the package (poise/bin); the `poise_rt` console script execs it.
    Run in tmp_path: the executable opens its log (poise_rt.log by default) in its working directory."""
    import shutil
    import subprocess

    from poise.rt import executable

    exe = [str(executable())]
    assert "usage: poise_rt --config FILE" in subprocess.run([*exe, "--help"], capture_output=True, text=True, cwd=tmp_path).stdout
    r = subprocess.run([*exe, "--config", str(tmp_path / "missing.yaml")], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and "missing.yaml: cannot open the configuration file" in r.stderr
    r = subprocess.run([*exe, "--duration", "-1", "--config", "x"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and "--duration = -1" in r.stderr
    path = write_rt_config(tmp_path, bus="can_mit")
    r = subprocess.run([*exe, "--config", str(path), "--check"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0 and "configuration valid (21 actuators on can_mit)" in r.stdout
    script = shutil.which("poise_rt")
    if script:  # installed (pip install .): the console script is the same program
        assert "usage: poise_rt" in subprocess.run([script, "--help"], capture_output=True, text=True, cwd=tmp_path).stdout


def test_the_walking_section_is_what_poise_sim_walk_runs(tmp_path):
    from poise.config import to_data
    from poise.robots import load_robot
    from poise.sim.walk import mpc_config, walking_reference_config

    path = write_rt_config(tmp_path, bus="can_mit", port=47120)
    c = _core.load_rt_config(str(path))
    assert c.walking_enabled and c.command_port == 47123 and c.command_schedule == []
    desc = load_robot("pa45")
    cfg = desc.balance_controller_config(list(c.actuator_names))
    params = desc.walking_parameters()
    wcfg = walking_reference_config(desc, cfg, params)
    assert to_data(c.walking_reference) == to_data(wcfg)          # every field read back as written
    assert to_data(c.walking_mpc) == to_data(mpc_config(desc, wcfg, params))
    assert c.walking_scheduler.period == 0.01 and c.walking_scheduler.liftoff_feedback == params.liftoff_feedback
    assert "gait_phase" in c.log_columns and "zmp_meas_y" in c.log_columns


@pytest.mark.parametrize("section, change, message", [
    ("commands", {"timeout": 0.0}, r"commands\.timeout = 0(\.0+)?: expected a time in \(0, 10\] s"),
    ("commands", {"address": "robot.local"}, r"commands\.address.*robot\.local.*IPv4"),
    ("commands", {"schedule": [{"t": 2.0, "vx": 0.3}, {"t": 1.0, "walk": False}]},
     r"commands\.schedule\[1\]\.t = 1(\.0+)?: expected a time ≥ the previous entry's"),
    ("commands", {"schedule": [{"vx": 0.3}]}, r"commands\.schedule\[0\]\.t = null"),
    ("commands", {"schedule": [{"t": 1.0, "speed": 0.3}]}, r"commands\.schedule\[0\]\.speed: unknown key.*vx"),
    ("walking", {"max_plan_age": 0.001}, r"walking\.max_plan_age = 0\.0010*: expected a time in \[2 × "),
    ("walking", {"scheduler": {"period": 0.5}}, r"walking\.scheduler: MpcSchedulerConfig\.period = 0\.5"),
    ("walking", {"mpc": {"step_duration": 0.5}}, r"walking: MpcScheduler: gait T_ss \+ T_ds"),
    ("walking", {"reference": {"gait": {"swing": {"apex_heigth": 0.1}}}},
     r"walking\.reference\.gait\.swing\.apex_heigth: unknown key.*did you mean 'apex_height'"),
])
def test_bad_walking_and_commands_sections_name_the_field(tmp_path, section, change, message):
    path = write_rt_config(tmp_path, bus="can_mit")
    data = yaml.safe_load(path.read_text())

    def merge(into, new):
        for k, v in new.items():
            if isinstance(v, dict) and isinstance(into.get(k), dict):
                merge(into[k], v)
            else:
                into[k] = v
    merge(data[section], change)
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=message):
        _core.load_rt_config(str(path))


def test_the_rt_file_switches_support_base_planning_and_names_a_bad_field(tmp_path):
    path = write_rt_config(tmp_path, bus="can_mit", port=47130)
    data = yaml.safe_load(path.read_text())
    sb = data["walking"]["reference"]["support_base"]
    assert sb["enabled"] is False and set(sb) == {"enabled", "capture_margin", "planner", "adapt_touchdown", "pd"}
    sb["enabled"] = True
    path.write_text(yaml.safe_dump(data))
    assert _core.load_rt_config(str(path)).walking_reference.support_base.enabled
    sb["capture_margin"] = 0.9
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=r"walking\.reference: .*support_base\.capture_margin = 0\.9"):
        _core.load_rt_config(str(path))
