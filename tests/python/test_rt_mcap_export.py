"""`poise log export RT_LOG --mcap --config rt.yaml`: poise_rt's own log as MCAP, read back with mcap's reader."""
import json

import numpy as np
import pinocchio as pin
import pytest
import yaml

from poise import _core, cli
from poise.rt import STATES, read_log, write_rt_config
from poise.rt.pair import run_pair
from conftest import free_udp_port_blocks

mcap_reader = pytest.importorskip("mcap.reader")
_ports = free_udp_port_blocks(47700)
BALANCING = STATES.index("balancing")


@pytest.fixture(scope="module")
def rt_run(tmp_path_factory):
    """A lockstep pair on the CAN bus: poise_rt stands pa45 up and balances it (from ≈ 0.65 s to 2 s)."""
    root = tmp_path_factory.mktemp("rt")
    cfg = write_rt_config(root / "cfg", bus="can_mit", port=next(_ports), lockstep=True, log=str(root / "rt.log"))
    data = yaml.safe_load(cfg.read_text())
    data["loop"].update(stand_up=0.3, stand_hold=0.3)
    cfg.write_text(yaml.safe_dump(data, sort_keys=False))
    r = run_pair(cfg, 2.0, root / "pair", timeout=120)
    assert r["stood"], r["vr"]["fall_reason"]
    return root / "rt.log", cfg


def _messages(path):
    with open(path, "rb") as f:
        out = {}
        for schema, channel, message in mcap_reader.make_reader(f).iter_messages():
            out.setdefault(channel.topic, []).append((schema, channel, message, json.loads(message.data)))
    return out


def _pose(tr) -> pin.SE3:
    r, t = tr["rotation"], tr["translation"]
    return pin.SE3(pin.Quaternion(r["w"], r["x"], r["y"], r["z"]).matrix(), np.array([t["x"], t["y"], t["z"]]))


def test_the_rt_log_exports_with_units_joint_states_and_frames_that_put_the_soles_on_the_floor(rt_run, capsys):
    log_path, cfg = rt_run
    assert cli.main(["log", "export", str(log_path), "--mcap", "--config", str(cfg), "--no-progress"]) == 0
    printed = json.loads(capsys.readouterr().out)
    topics = _messages(log_path.with_suffix(".mcap"))
    log = read_log(log_path)
    records = log["t"].size
    assert printed["messages"] == {t: len(m) for t, m in topics.items()} and printed["dropped_records"] == 0
    assert set(topics) == {"/tf", "/joint_states", "/actuators", *(f"/log/{g}" for g in
                           ("status", "timing", "bus", "estimate", "imu", "ft", "walking"))}
    assert all(len(m) == records for m in topics.values())
    # every scalar column in exactly one group, with its unit from RtLoop::logColumnInfo
    config = _core.load_rt_config(str(cfg))
    unit = {name: u for name, u, _, _ in config.log_column_info}
    logged = [n for t, m in topics.items() if t.startswith("/log/") for n in m[0][3] if n != "timestamp"]
    assert sorted(logged) == sorted(c for c in log if c not in ("t", "dropped") and not c.startswith(
        ("pos_", "vel_", "tau_", "qdes_")))
    schema, channel, message, estimate = topics["/log/estimate"][-1]
    assert json.loads(channel.metadata["units"])["com_z"] == unit["com_z"] == "m"
    assert json.loads(schema.data)["properties"]["com_z"]["description"].startswith("m; ")
    assert estimate["com_z"] == pytest.approx(log["com_z"][-1]) and message.log_time == round(log["t"][-1] * 1e9)
    assert json.loads(topics["/log/timing"][0][1].metadata["units"])["compute_us"] == "µs"
    # the actuators as the bus saw them; the joints through the parallel ankle's forward kinematics
    # the balancing tick where the left ankle works hardest: a torque-mapping error shows there
    balancing = np.flatnonzero(log["state"] == BALANCING)
    k = int(balancing[np.argmax(np.abs(log["tau_left_ankle_crank_a"][balancing]) +
                                np.abs(log["tau_left_ankle_crank_b"][balancing]))])
    act = topics["/actuators"][k][3]
    assert act["position"] == pytest.approx([log[f"pos_{a}"][k] for a in config.actuator_names])
    joints = topics["/joint_states"][k][3]
    theta = [log["pos_left_ankle_crank_a"][k], log["pos_left_ankle_crank_b"][k]]
    q_ankle = _core.ParallelAnkle(config.ankle_geometry[0]).forward(theta)
    q = dict(zip(joints["name"], joints["position"]))
    assert [q["left_ankle_roll"], q["left_ankle_pitch"]] == pytest.approx(list(q_ankle), abs=1e-9)
    assert q["left_knee"] == pytest.approx(log["pos_left_knee"][k])
    ankle = _core.ParallelAnkle(config.ankle_geometry[0])
    tau_theta = [log["tau_left_ankle_crank_a"][k], log["tau_left_ankle_crank_b"][k]]
    tau = dict(zip(joints["name"], joints["effort"]))
    assert [tau["left_ankle_roll"], tau["left_ankle_pitch"]] == pytest.approx(
        list(ankle.ankle_torque(theta, tau_theta)), rel=1e-6, abs=1e-9)
    assert max(abs(t) for t in tau_theta) > 0.5  # the ankle carries the robot: a mapping error would show
    # the frames: world → root from the estimate while balancing, root → links from the joints; the soles end on
    # the floor (z ≈ 0, level) because the estimate and the kinematics agree
    tf = {t["child_frame_id"]: t for t in topics["/tf"][k][3]["transforms"]}
    root = next(t["parent_frame_id"] for t in tf.values() if t["parent_frame_id"] != "world")
    assert tf[root]["parent_frame_id"] == "world"
    for sole in data_contact_frames(cfg):
        world_sole = _pose(tf[root]) * _pose(tf[sole])
        assert abs(world_sole.translation[2]) < 0.01, (sole, world_sole.translation)
        assert world_sole.rotation[2, 2] > np.cos(0.05)
    # before the estimator runs there is no world → root transform
    assert not any(t["parent_frame_id"] == "world" for t in topics["/tf"][0][3]["transforms"])


def data_contact_frames(cfg) -> list:
    return yaml.safe_load(cfg.read_text())["robot"]["contact_frames"]


def test_an_rt_log_needs_the_configuration_it_ran_with(rt_run, tmp_path, capsys):
    log_path, cfg = rt_run
    assert cli.main(["log", "export", str(log_path), "--mcap", "--no-progress"]) == 2
    assert "a poise_rt log: give --config" in capsys.readouterr().err
    # a configuration for another robot (pa45-serial: ankle joints, no cranks) does not describe this log's columns
    other = write_rt_config(tmp_path / "serial", robot="pa45-serial", bus="can_mit", port=next(_ports))
    assert cli.main(["log", "export", str(log_path), "--mcap", "--config", str(other), "--no-progress"]) == 2
    assert "its columns are not those of" in capsys.readouterr().err


def test_the_rate_option_thins_every_channel(rt_run, tmp_path, capsys):
    log_path, cfg = rt_run
    out = tmp_path / "thin.mcap"
    assert cli.main(["log", "export", str(log_path), "--mcap", "--config", str(cfg), "--rate", "100",
                     "--out", str(out), "--no-progress"]) == 0
    counts = json.loads(capsys.readouterr().out)["messages"]
    records = read_log(log_path)["t"].size
    assert set(counts.values()) == {len(range(0, records, 10))}
