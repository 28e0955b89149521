"""poise_rt's binary log as MCAP (`poise log export RT_LOG --mcap --config rt.yaml`), for Foxglove and PlotJuggler.

The log holds what the robot's bus and estimator saw; the configuration it ran with gives the model (the URDF),
the actuators' order and the parallel ankles' geometry. Channels (JSON messages with a JSON Schema each; log
time = poise_rt's loop time `t`):

    /tf             foxglove.FrameTransforms: every link of the control model (URDF) relative to the root link,
                    from the joint positions below, and the root link relative to `world` from the estimated
                    base pose (only at ticks where the estimator runs: balancing or walking)
    /joint_states   poise.JointState: the control model's joints, position [rad] and velocity [rad/s] from the
                    encoders (a parallel ankle's roll and pitch through its forward kinematics), effort [N·m]
                    in joint space (a parallel ankle's crank torques through J_aᵀ)
    /actuators      poise.ActuatorState: each actuator in bus order as the bus saw it (encoder position,
                    velocity, commanded torque and position)
    /log/<group>    poise.rt.log.<group>: the other columns in their groups (status, timing, bus, estimate, imu,
                    ft, walking), with units and frames, all from RtLoop::logColumnInfo (each property's
                    description and the channel's `units` metadata)
"""
from __future__ import annotations

import json
import pathlib

import numpy as np

from ..sim.mcap_export import (FRAME_TRANSFORMS_SCHEMA, TIMESTAMP_SCHEMA, JsonMcap, _bar, _finite, _group_schema, _stamp,
                               _transform)

MAGIC = b"POISE_RT_LOG"
ACTUATOR_PREFIXES = ("pos_", "vel_", "tau_", "qdes_")


def _numbers(description: str) -> dict:
    """A JSON Schema array of numbers, null where the log has NaN."""
    return {"type": "array", "items": {"type": ["number", "null"]}, "description": description}


def _state_schema(title: str, description: str, fields: dict) -> dict:
    """A per-tick message: timestamp, names, and one array per field (`fields`: name → its description)."""
    return {"title": title, "description": description, "type": "object",
            "properties": {"timestamp": TIMESTAMP_SCHEMA, "name": {"type": "array", "items": {"type": "string"}},
                           **{k: _numbers(d) for k, d in fields.items()}}}


ACTUATOR_STATE_SCHEMA = _state_schema(
    "poise.ActuatorState", "each actuator in bus order: what its encoder read and what was commanded",
    {"position": "rad (encoder)", "velocity": "rad/s (encoder)", "torque": "N·m (commanded motor torque)",
     "position_command": "rad (commanded position; null when its kp is 0)"})
RT_JOINT_STATE_SCHEMA = _state_schema(
    "poise.JointState", "the control model's joints: position [rad], velocity [rad/s], joint-space torque [N·m]",
    {"position": "rad (from the encoders)", "velocity": "rad/s (from the encoders; null at an ankle singularity)",
     "effort": "N·m (commanded, joint space; null at an ankle singularity)"})


def is_rt_log(path) -> bool:
    """True when `path` is a file that starts like a poise_rt log."""
    path = pathlib.Path(path)
    if not path.is_file():
        return False
    with open(path, "rb") as f:
        return f.read(len(MAGIC)) == MAGIC


class ActuatorsToJoints:
    """The control model's joint state from poise_rt's actuator columns, as BalanceController reads its encoders:
    an actuator named after a joint drives it; `<side>_ankle_crank_a/_b` drive a parallel ankle's roll and
    pitch (ParallelAnkle.forward, q̇ = J_a θ̇, τ_q = J_a⁻ᵀ τ_θ)."""

    def __init__(self, config, joint_names: list):
        from .. import _core

        self.actuators = list(config.actuator_names)
        self.joints = list(joint_names)
        index = {a: i for i, a in enumerate(self.actuators)}
        self.direct = [(index[j], k) for k, j in enumerate(self.joints) if j in index]
        self.ankles = []
        for side, wbc_ankle, geometry in zip(("left", "right"), config.controller.wbc.ankles, config.ankle_geometry):
            if wbc_ankle.kind != _core.AnkleKind.parallel:
                continue
            cranks = [index.get(f"{side}_ankle_crank_{c}") for c in "ab"]
            roll = wbc_ankle.roll_joint or f"{side}_ankle_roll"
            pitch = wbc_ankle.pitch_joint or f"{side}_ankle_pitch"
            if None in cranks or roll not in self.joints or pitch not in self.joints:
                raise ValueError(f"{config.source_path}: robot.actuator_names: the {side} parallel ankle needs "
                                 f"{side}_ankle_crank_a and _b, and joints {roll} and {pitch} in the URDF")
            self.ankles.append((_core.ParallelAnkle(geometry), cranks,
                                (self.joints.index(roll), self.joints.index(pitch))))
        driven = {k for _, k in self.direct} | {k for *_, pair in self.ankles for k in pair}
        missing = [j for k, j in enumerate(self.joints) if k not in driven]
        if missing:
            raise ValueError(f"{config.source_path}: robot.actuator_names: no actuator drives {', '.join(missing)}")

    def __call__(self, pos, vel, tau) -> tuple:
        """(q, q̇, τ) of the joints from one tick's actuator position [rad], velocity [rad/s], torque [N·m]."""
        n = len(self.joints)
        q, qd, t = np.zeros(n), np.zeros(n), np.zeros(n)
        for i, k in self.direct:
            q[k], qd[k], t[k] = pos[i], vel[i], tau[i]
        for ankle, (a, b), (kr, kp) in self.ankles:
            theta = np.array([pos[a], pos[b]])
            q_ankle, _ = ankle.try_forward(theta)
            try:
                J = ankle.jacobian(theta, q_ankle)
                qd_ankle = J @ np.array([vel[a], vel[b]])
                tau_ankle = np.linalg.solve(J.T, np.array([tau[a], tau[b]]))
            except (ValueError, np.linalg.LinAlgError):  # at a singularity: no joint-space rate or torque
                qd_ankle = tau_ankle = np.full(2, np.nan)
            q[[kr, kp]], qd[[kr, kp]], t[[kr, kp]] = q_ankle, qd_ankle, tau_ankle
        return q, qd, t


class _UrdfKinematics:
    """Every link of a URDF (Pinocchio, free-flyer root) relative to its root link, at given joint positions."""

    def __init__(self, urdf_path: str):
        import pinocchio as pin

        self._pin = pin
        self.model = pin.buildModelFromUrdf(urdf_path, pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        m = self.model
        self.joints = [m.names[j] for j in range(2, m.njoints)]  # 0 universe, 1 the free flyer
        self.q_index = [m.joints[j].idx_q for j in range(2, m.njoints)]
        self.links = [f for f in range(m.nframes) if m.frames[f].type == pin.FrameType.BODY]
        self.root = next(m.frames[f].name for f in self.links if m.frames[f].parentJoint == 1)

    def transforms(self, q_joints, stamp: dict) -> list:
        pin, m, d = self._pin, self.model, self.data
        q = pin.neutral(m)
        q[self.q_index] = q_joints
        pin.framesForwardKinematics(m, d, q)
        out = []
        for f in self.links:
            name = m.frames[f].name
            if name == self.root:
                continue
            M = d.oMf[f]  # root link at the origin: the pose relative to it
            quat = pin.Quaternion(M.rotation)
            out.append(_transform(stamp, self.root, name, M.translation,
                                  [quat.w, quat.x, quat.y, quat.z]))
        return out


def export_rt_mcap(log_path, config_path, out=None, *, rate: float | None = None, progress: bool = False) -> dict:
    """Writes poise_rt's log `log_path` as MCAP (default: beside it, .mcap); `config_path` is the rt.yaml it ran
    with. rate [Hz]: every channel's message rate (default: every record). Returns {"path", "messages"}."""
    from .. import _core
    from . import read_log

    log_path = pathlib.Path(log_path)
    if rate is not None and not rate > 0:
        raise ValueError(f"rate = {rate}: expected > 0 Hz")
    if config_path is None:
        raise ValueError(f"{log_path}: a poise_rt log: give --config, the rt.yaml poise_rt ran with (its model, "
                         "actuators and ankles)")
    config = _core.load_rt_config(str(config_path))
    log = read_log(log_path)
    info = {name: (unit, group, doc) for name, unit, group, doc in config.log_column_info}
    info["seq"] = ("", "status", "record sequence number (a gap: dropped records)")
    names = [c for c in log if c != "dropped"]
    if [c for c in names if c != "seq"] != [name for name, *_ in config.log_column_info]:
        raise ValueError(f"{log_path}: its columns are not those of {config_path} (RtLoop::logColumns): was it "
                         "written with another configuration?")
    out = pathlib.Path(out) if out else log_path.with_suffix(".mcap")
    kin = _UrdfKinematics(config.urdf_path)
    to_joints = ActuatorsToJoints(config, kin.joints)
    t = log["t"]
    period = float(config.period)
    stride = max(1, int(round(1.0 / (rate * period)))) if rate else 1
    actuators = to_joints.actuators
    A = {p: np.column_stack([log[p + a] for a in actuators]) for p in ACTUATOR_PREFIXES}
    estimated = np.abs(np.column_stack([log[f"base_q{c}"] for c in "xyzw"])).sum(axis=1) > 0.5
    groups = {}
    for c in names:
        if info[c][1] not in ("time", "actuators"):  # t is the messages' time; actuators go to /actuators
            groups.setdefault(info[c][1], []).append(c)
    described = {c: {"unit": info[c][0], "doc": info[c][2]} for c in names}
    with JsonMcap(out) as w:
        tf = w.channel("/tf", FRAME_TRANSFORMS_SCHEMA, {"frames": f"URDF links relative to {kin.root}; {kin.root} "
                                                                  "relative to world from the estimated base pose"})
        js = w.channel("/joint_states", RT_JOINT_STATE_SCHEMA,
                       {"units": json.dumps({"position": "rad", "velocity": "rad/s", "effort": "N·m"})})
        ac = w.channel("/actuators", ACTUATOR_STATE_SCHEMA,
                       {"units": json.dumps({"position": "rad", "velocity": "rad/s", "torque": "N·m",
                                             "position_command": "rad"})})
        chans = {g: (cols, w.channel(f"/log/{g}", {**_group_schema(g, cols, described),
                                                   "title": f"poise.rt.log.{g}"},
                                     {"units": json.dumps({c: described[c]["unit"] for c in cols})}))
                 for g, cols in groups.items()}
        values = {g: np.column_stack([log[c] for c in cols]) for g, (cols, _) in chans.items()}
        for i in _bar(range(0, t.size, stride), progress, "records"):
            ti = float(t[i])
            stamp = _stamp(ti)
            q, qd, tau = to_joints(A["pos_"][i], A["vel_"][i], A["tau_"][i])
            transforms = kin.transforms(q, stamp)
            if estimated[i]:
                p = [log[f"base_{c}"][i] for c in "xyz"]
                quat = [log[f"base_q{c}"][i] for c in "wxyz"]
                transforms.append(_transform(stamp, "world", kin.root, p, quat))
            w.send(tf, ti, {"transforms": transforms})
            w.send(js, ti, {"timestamp": stamp, "name": kin.joints, "position": [_finite(v) for v in q],
                            "velocity": [_finite(v) for v in qd], "effort": [_finite(v) for v in tau]})
            w.send(ac, ti, {"timestamp": stamp, "name": actuators,
                            "position": [_finite(v) for v in A["pos_"][i]],
                            "velocity": [_finite(v) for v in A["vel_"][i]],
                            "torque": [_finite(v) for v in A["tau_"][i]],
                            "position_command": [_finite(v) for v in A["qdes_"][i]]})
            for g, (cols, ch) in chans.items():
                msg = {"timestamp": stamp}
                msg.update({c: _finite(v) for c, v in zip(cols, values[g][i])})
                w.send(ch, ti, msg)
    return {"path": str(out), "messages": w.counts, "dropped_records": int(log["dropped"])}
