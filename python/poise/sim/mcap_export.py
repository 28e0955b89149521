"""A closed-loop run's log as MCAP (`poise log export RUN --mcap`), for Foxglove and PlotJuggler.

Channels (JSON messages with a JSON Schema each; log time = simulated time):

    /tf             foxglove.FrameTransforms: every body of the simulated robot relative to its parent body
                    (the base relative to `world`), from the ground-truth qpos frames, plus the estimated base
                    (`<base>_estimate` relative to `world`, the EKF's pose at the same ticks)
    /joint_states   poise.JointState: the controlled joints' position [rad] (ground truth) and joint-space
                    torque [N·m] (the log's tau_<joint>_Nm), at the qpos frames' rate
    /log/<group>    poise.log.<group>: the per-tick columns of log.parquet, grouped by their first word
                    (/log/com: com_true_x_m, com_est_x_m, …), every value a number; each property's
                    description and the channel's `units` metadata give the unit (and the frame)

The frames come from the MJCF stored in the log's metadata (`mjcf`); a log written before it was stored
there takes its robot's model (the summary's robot_file or robot name).
"""
from __future__ import annotations

import json
import pathlib

import numpy as np

from .log import qpos_frames, read_log, read_log_metadata, run_files, run_model_xml

#: a message's time (Foxglove's Time: seconds and nanoseconds)
TIMESTAMP_SCHEMA = {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}}
FRAME_TRANSFORMS_SCHEMA = {
    "title": "foxglove.FrameTransforms",
    "description": "frame transforms (Foxglove's FrameTransforms: a list of FrameTransform)",
    "type": "object",
    "properties": {"transforms": {"type": "array", "items": {
        "type": "object",
        "properties": {
            "timestamp": TIMESTAMP_SCHEMA,
            "parent_frame_id": {"type": "string"},
            "child_frame_id": {"type": "string"},
            "translation": {"type": "object", "description": "child origin in the parent frame [m]",
                            "properties": {a: {"type": "number"} for a in "xyz"}},
            "rotation": {"type": "object", "description": "parent←child rotation (unit quaternion)",
                         "properties": {a: {"type": "number"} for a in "xyzw"}}}}}},
}
JOINT_STATE_SCHEMA = {
    "title": "poise.JointState",
    "description": "joint positions [rad] and joint-space torques [N·m], one entry per named joint",
    "type": "object",
    "properties": {
        "timestamp": TIMESTAMP_SCHEMA,
        "name": {"type": "array", "items": {"type": "string"}},
        "position": {"type": "array", "items": {"type": "number"}, "description": "rad (ground truth)"},
        "effort": {"type": "array", "items": {"type": "number"}, "description": "N·m (the command's joint torque)"},
    },
}


class JsonMcap:
    """An MCAP file of JSON messages, each channel with a JSON Schema (Foxglove's and PlotJuggler's reader).

        with JsonMcap(path) as w:
            ch = w.channel("/topic", schema, {"units": ...})
            w.send(ch, t_s, {...})          # log time = publish time = t_s [s]
        w.counts                            # {topic: messages}
    """

    def __init__(self, path):
        self.path = pathlib.Path(path)
        self.counts = {}

    def __enter__(self):
        from mcap.writer import Writer

        self._file = open(self.path, "wb")
        self._writer = Writer(self._file)
        self._writer.start(profile="", library="poise")
        return self

    def __exit__(self, *exc):
        try:
            self._writer.finish()
        finally:
            self._file.close()
        return False

    def channel(self, topic: str, schema: dict, metadata: dict | None = None) -> tuple:
        sid = self._writer.register_schema(schema["title"], "jsonschema", json.dumps(schema).encode())
        self.counts[topic] = 0
        return topic, self._writer.register_channel(topic, "json", sid, metadata or {})

    def send(self, ch: tuple, time_s: float, message: dict) -> None:
        ns = int(round(time_s * 1e9))
        self._writer.add_message(ch[1], log_time=ns, publish_time=ns, data=json.dumps(message).encode(),
                                 sequence=self.counts[ch[0]])
        self.counts[ch[0]] += 1


def _stamp(t: float) -> dict:
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def log_groups(columns) -> dict:
    """{group: [column, …]} of a log's columns by their first word (t_s and tick are the messages' time)."""
    groups = {}
    for c in columns:
        if c in ("t_s", "tick"):
            continue
        groups.setdefault(c.split("_", 1)[0], []).append(c)
    return groups


def _group_schema(group: str, names: list, described: dict) -> dict:
    props = {"timestamp": TIMESTAMP_SCHEMA}
    for n in names:
        d = described.get(n, {})
        text = "; ".join(x for x in (d.get("unit") or "dimensionless", d.get("frame", ""), d.get("doc", "")) if x)
        props[n] = {"type": ["number", "null"], "description": text}  # null: NaN in the log (not measured)
    return {"title": f"poise.log.{group}", "type": "object", "properties": props}


class _Kinematics:
    """Body poses of the simulated model at a qpos: each body relative to its parent."""

    def __init__(self, xml: str):
        import mujoco

        self._mj = mujoco
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.bodies = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}" for b in range(m.nbody)]
        free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        self.base = self.bodies[m.jnt_bodyid[free[0]]] if free else self.bodies[1]

    def joint_qpos_address(self, joint: str) -> int | None:
        j = self._mj.mj_name2id(self.model, self._mj.mjtObj.mjOBJ_JOINT, joint)
        return int(self.model.jnt_qposadr[j]) if j >= 0 else None

    def transforms(self, qpos: np.ndarray, stamp: dict) -> list:
        mj, m, d = self._mj, self.model, self.data
        d.qpos[:] = qpos
        mj.mj_kinematics(m, d)
        out = []
        for b in range(1, m.nbody):
            p = m.body_parentid[b]
            R_p = d.xmat[p].reshape(3, 3)
            t = R_p.T @ (d.xpos[b] - d.xpos[p])
            q_inv, q = np.zeros(4), np.zeros(4)
            mj.mju_negQuat(q_inv, d.xquat[p])
            mj.mju_mulQuat(q, q_inv, d.xquat[b])
            out.append(_transform(stamp, self.bodies[p], self.bodies[b], t, q))
        return out


def _transform(stamp: dict, parent: str, child: str, t, q_wxyz) -> dict:
    return {"timestamp": stamp, "parent_frame_id": parent, "child_frame_id": child,
            "translation": {"x": float(t[0]), "y": float(t[1]), "z": float(t[2])},
            "rotation": {"x": float(q_wxyz[1]), "y": float(q_wxyz[2]), "z": float(q_wxyz[3]), "w": float(q_wxyz[0])}}


def export_mcap(run, out=None, *, rate: float | None = None, robot=None, progress: bool = False) -> dict:
    """Writes the run's log as MCAP (default RUN/log.mcap). rate [Hz]: the /log channels' message rate (default:
    every tick). robot: the model for /tf if the log's metadata has none. Returns {"path", "messages": {topic: n}}."""
    log_path, frames_path = run_files(run)
    out = pathlib.Path(out) if out else log_path.with_name("log.mcap")
    meta = read_log_metadata(log_path)
    cols = read_log(log_path)
    described = meta.get("columns", {})
    t = cols["t_s"]
    rate_hz = float(meta.get("rate_hz", 1.0 / float(np.median(np.diff(t))) if t.size > 1 else 1000.0))
    stride = max(1, int(round(rate_hz / rate))) if rate else 1
    if rate is not None and not rate > 0:
        raise ValueError(f"rate = {rate}: expected > 0 Hz")
    kin = _Kinematics(run_model_xml(log_path, robot))
    ticks, qpos, _ = qpos_frames(frames_path) if frames_path.is_file() else (np.zeros(0, int), None, 0.0)
    joints = [c[len("tau_"):-len("_Nm")] for c in cols if c.startswith("tau_") and c.endswith("_Nm")
              and kin.joint_qpos_address(c[len("tau_"):-len("_Nm")]) is not None]
    with JsonMcap(out) as w:
        channel, send = w.channel, w.send
        tf = channel("/tf", FRAME_TRANSFORMS_SCHEMA, {"frames": "simulated bodies (ground truth), "
                                                               f"{kin.base}_estimate (EKF)"})
        js = channel("/joint_states", JOINT_STATE_SCHEMA, {"units": json.dumps({"position": "rad", "effort": "N·m"})})
        groups = {g: (names, channel(f"/log/{g}", _group_schema(g, names, described),
                                     {"units": json.dumps({n: described.get(n, {}).get("unit", "") for n in names})}))
                  for g, names in log_groups(cols).items()}
        row_of_tick = {int(k): i for i, k in enumerate(cols["tick"])}
        addresses = [kin.joint_qpos_address(j) for j in joints]
        for k, tick in enumerate(_bar(ticks, progress, "frames")):
            i = row_of_tick.get(int(tick))
            if i is None:
                continue
            stamp = _stamp(t[i])
            transforms = kin.transforms(qpos[k], stamp)
            p_est = [cols[f"base_pos_est_{a}_m"][i] for a in "xyz"]
            q_est = [cols[f"base_quat_est_{c}"][i] for c in "wxyz"]
            transforms.append(_transform(stamp, "world", f"{kin.base}_estimate", p_est, q_est))
            send(tf, t[i], {"transforms": transforms})
            send(js, t[i], {"timestamp": stamp, "name": joints,
                            "position": [float(qpos[k][a]) for a in addresses],
                            "effort": [float(cols[f"tau_{j}_Nm"][i]) for j in joints]})
        values = {g: np.column_stack([cols[n].astype(float) for n in names]) for g, (names, _) in groups.items()}
        integer = {n for n in cols if np.issubdtype(cols[n].dtype, np.integer)}
        for i in _bar(range(0, t.size, stride), progress, "ticks"):
            stamp = _stamp(t[i])
            for g, (names, ch) in groups.items():
                row = values[g][i]
                msg = {"timestamp": stamp}
                msg.update({n: (int(v) if n in integer else _finite(v)) for n, v in zip(names, row)})
                send(ch, t[i], msg)
    return {"path": str(out), "messages": w.counts}


def _finite(v: float):
    """JSON has no NaN: a value the log does not have at this tick (NaN) is null."""
    return float(v) if np.isfinite(v) else None


def _bar(items, enabled: bool, unit: str):
    if not enabled:
        return items
    import sys

    from tqdm import tqdm
    return tqdm(items, unit=unit, desc="poise log export", file=sys.stderr, dynamic_ncols=True)
