"""`poise log export RUN --mcap`: a run's log as MCAP, read back with the mcap package's reader."""
import json

import mujoco
import numpy as np
import pytest

from poise import cli
from poise.sim import read_log, read_log_metadata, stand
from poise.sim.log import qpos_frames

mcap_reader = pytest.importorskip("mcap.reader")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("stand")
    result = stand.run_stand(0.6, [stand.parse_push("150,0,0.2,0.1")], seed=2)
    stand.write_outputs(result, out)
    return out


def messages(path):
    with open(path, "rb") as f:
        reader = mcap_reader.make_reader(f)
        summary = reader.get_summary()
        out = {}
        for schema, channel, message in reader.iter_messages():
            out.setdefault(channel.topic, []).append((schema, channel, message, json.loads(message.data)))
    return summary, out


def test_the_export_reads_back_with_its_schemas_units_and_values(run, capsys):
    assert cli.main(["log", "export", str(run), "--mcap", "--no-progress"]) == 0
    printed = json.loads(capsys.readouterr().out)
    summary, topics = messages(run / "log.mcap")
    log = read_log(run / "log.parquet")
    described = read_log_metadata(run / "log.parquet")["columns"]
    ticks = log["t_s"].size
    assert printed["messages"] == {t: len(m) for t, m in topics.items()}
    # the scalar channels: every column but the time, one message per tick, the units in schema and metadata
    logged = {name for t, m in topics.items() if t.startswith("/log/") for name in m[0][3] if name != "timestamp"}
    assert logged == set(log) - {"t_s", "tick"}
    schema, channel, message, com = topics["/log/com"][123]
    assert schema.name == "poise.log.com" and schema.encoding == "jsonschema" and channel.message_encoding == "json"
    assert com["com_true_x_m"] == pytest.approx(log["com_true_x_m"][123])
    assert message.log_time == round(log["t_s"][123] * 1e9)
    assert com["timestamp"]["sec"] * 10 ** 9 + com["timestamp"]["nsec"] == message.log_time
    units = json.loads(channel.metadata["units"])
    assert units["com_true_x_m"] == "m" == described["com_true_x_m"]["unit"]
    properties = json.loads(schema.data)["properties"]
    assert properties["com_true_x_m"]["description"].startswith("m; world")
    assert all(len(topics[t]) == ticks for t in topics if t.startswith("/log/"))
    pushes = [m[3]["push_x_N"] for m in topics["/log/push"]]
    assert max(pushes) == pytest.approx(150.0) and pushes[0] == 0.0
    # the joint states and frames at the ground truth's frame rate
    frame_ticks, qpos, _ = qpos_frames(run / "qpos_frames.parquet")
    assert len(topics["/joint_states"]) == len(topics["/tf"]) == frame_ticks.size
    m = mujoco.MjModel.from_xml_string(read_log_metadata(run / "log.parquet")["mjcf"])
    k = frame_ticks.size // 2
    js = topics["/joint_states"][k][3]
    knee = js["name"].index("left_knee")
    adr = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "left_knee")]
    assert js["position"][knee] == pytest.approx(qpos[k][adr])
    assert js["effort"][knee] == pytest.approx(log["tau_left_knee_Nm"][frame_ticks[k]])
    tf = topics["/tf"][k]
    assert tf[0].name == "foxglove.FrameTransforms"
    frames = {t["child_frame_id"]: t for t in tf[3]["transforms"]}
    assert len(frames) == m.nbody - 1 + 1                         # every body, and the estimated base
    base = frames["pelvis"]
    assert base["parent_frame_id"] == "world"
    assert [base["translation"][a] for a in "xyz"] == pytest.approx(qpos[k][:3])
    assert [base["rotation"][a] for a in "wxyz"] == pytest.approx(qpos[k][3:7])
    est = frames["pelvis_estimate"]
    assert est["translation"]["z"] == pytest.approx(log["base_pos_est_z_m"][frame_ticks[k]])
    # a child's pose composes with its parent's into its world pose (the tree is relative)
    d = mujoco.MjData(m)
    d.qpos[:] = qpos[k]
    mujoco.mj_kinematics(m, d)
    torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
    parent = m.body_parentid[torso]
    rel = frames["torso"]["translation"]
    world = d.xpos[parent] + d.xmat[parent].reshape(3, 3) @ np.array([rel[a] for a in "xyz"])
    assert world == pytest.approx(d.xpos[torso])
    assert summary.statistics.message_count == sum(len(v) for v in topics.values())


def test_a_lower_rate_and_the_errors(run, tmp_path, capsys):
    out = tmp_path / "slow.mcap"
    assert cli.main(["log", "export", str(run / "log.parquet"), "--mcap", "--rate", "100", "--out", str(out),
                     "--no-progress"]) == 0
    _, topics = messages(out)
    assert len(topics["/log/com"]) == read_log(run / "log.parquet")["t_s"].size // 10
    assert cli.main(["log", "export", str(run)]) == 2
    assert "give --mcap" in capsys.readouterr().err
    assert cli.main(["log", "export", str(tmp_path / "nothing"), "--mcap"]) == 2
    assert "no log.parquet" in capsys.readouterr().err
