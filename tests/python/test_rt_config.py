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
    assert list(pose) == list(robot.actuator_names)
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
