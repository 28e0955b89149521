"""`poise rt-config`: a complete poise_rt / virtual-robot configuration for a robot (default pa45).

Writes <out>/rt.yaml (every key: what poise derives for the robot, the rest the
C++ defaults, written by the C++ writer over the field lists), <out>/pa45.urdf
(the control model) and <out>/pa45.mjcf (the simulated robot). The motor map is the MuJoCo
actuator order; each motor's torque limit is its actuator's ctrlrange (the
ankle crank motors: the ankle motor limit), its MIT fixed-point torque range
20 % wider so the limit itself is representable. The stand-up PD (800 N·m/rad,
10 N·m·s/rad) holds pa45 upright for the seconds before the balance
controller takes over; a much softer PD lets the robot tip backwards
before the handover.
"""
from __future__ import annotations

import math
import pathlib

import numpy as np

from .. import _core
from ..config import to_data


#: poise_rt's bus read timeout in lockstep runs [µs]: the robot is another
#: process, so a tick's reply can be late by however long the OS deschedules
#: it; the watchdog counts ticks, and a timeout of 5 ms per tick means only a
#: 25 ms stall of the robot reads as "5 ms of silence". (Realtime: 500 µs.)
LOCKSTEP_READ_TIMEOUT_US = 5000

#: The whole-bus watchdog must ride through random loss without a false trip: a cycle in which no
#: device answers (EtherCAT: its one frame, carrying every device, lost; CAN: every motor's reply lost
#: at once) with probability DESIGN_CYCLE_LOSS, independently, and at most one false trip per
#: FALSE_TRIP_INTERVAL_S of running.
DESIGN_CYCLE_LOSS = {"ethercat": 0.1, "can_mit": 0.1 ** 4}  # CAN: ≥ 4 independent frames per cycle
FALSE_TRIP_INTERVAL_S = 3.15e7  # a year


def silence_budget(period: float, loss: float, interval: float = FALSE_TRIP_INTERVAL_S) -> int:
    """The watchdog's silence in cycles: the smallest T with (1 − loss) · loss^T / period ≤ 1 / interval,
    the rate at which T lost cycles in a row (a false trip) begin. A real silence is caught after T cycles."""
    if not (0.0 < loss < 1.0 and period > 0.0 and interval > 0.0):
        raise ValueError(f"silence_budget(period={period}, loss={loss}, interval={interval}): expected loss in (0, 1)")
    return max(1, math.ceil(math.log(period / (interval * (1.0 - loss))) / math.log(loss) - 1e-9))


def watchdog_timeout(bus: str, period: float) -> float:
    """safety.watchdog_timeout for `bus`: silence_budget cycles, at least 5 ms (the CAN figure).
    EtherCAT at 1 kHz: 11 cycles (10 % cycle loss: one false trip in ~3 years; a silence caught in 11 ms)."""
    return round(max(0.005, silence_budget(period, DESIGN_CYCLE_LOSS[bus]) * period), 9)


def walking_section(desc, cfg, *, enabled: bool = True) -> dict:
    """poise_rt's `walking:` section for the robot `desc` and its controller configuration `cfg`: the walking
    reference, the MPC and the scheduler exactly as `poise sim walk` builds them (poise.sim.walk)."""
    from ..sim.walk import mpc_config, walking_reference_config

    params = desc.walking_parameters()
    wcfg = walking_reference_config(desc, cfg, params)
    mcfg = mpc_config(desc, wcfg, params)
    return {"enabled": bool(enabled), "scheduler": {"liftoff_feedback": float(params.liftoff_feedback)},
            "mpc": to_data(mcfg), "reference": to_data(wcfg)}


def rt_config_data(*, robot="pa45", bus: str = "can_mit", port: int = 47000, lockstep: bool = False,
                   log: str = "poise_rt.log", momentum_coordination: bool = True, walking: bool = True) -> tuple:
    """(config dict, urdf text, mjcf text) for `robot` (a built-in name or a robot.yaml): the keys poise derives
    for the robot and these options; every other key keeps its C++ default. port: the first of the
    UDP ports used on 127.0.0.1 (CAN: port = controller, port + 1 = robot; EtherCAT: port + 2 = the slaves;
    port + 3: the walking command channel). walking: walking.enabled (the section is written either way)."""
    from ..robots import load_robot

    if bus not in ("can_mit", "ethercat"):
        raise ValueError(f"bus = {bus!r}: expected 'can_mit' or 'ethercat'")
    if not 1024 <= port <= 65000:
        raise ValueError(f"port = {port}: expected 1024..65000")
    desc = load_robot(robot)
    mjcf = desc.mjcf()
    robot = _core.MujocoRobot(_core.MujocoRobotOptions(xml=mjcf))
    names = list(robot.actuator_names)
    frame = robot.read_sensors()
    stand_pose = {n: float(q) for n, q in zip(names, frame.encoder_position)}
    ctrl_hi = np.asarray(robot.ctrl_upper)
    cfg = desc.balance_controller_config(names)
    if not momentum_coordination:
        mc = cfg.momentum
        mc.enabled = False
        cfg.momentum = mc
    damping_kd = float(cfg.damping_kd)
    ankle_motor = {m: desc.spec.legs[s].ankle.motor_torque_max for s in ("left", "right")
                   for m in desc.spec.legs[s].ankle.motors}
    motors, drives = [], []
    for i, n in enumerate(names):
        limit = ankle_motor[n] if n in ankle_motor else float(ctrl_hi[i])
        if not (math.isfinite(limit) and limit > 0):
            raise ValueError(f"actuator {n}: ctrlrange upper = {limit}: expected a finite torque limit > 0")
        t_range = round(1.2 * limit, 3)
        channel = {"torque_limit": limit, "damping_kd": damping_kd}
        motors.append({"can_id": i + 1, "limits": {"kp_max": 1000.0, "kd_max": 20.0, "t_min": -t_range,
                                                   "t_max": t_range},
                       "channel": channel})
        drives.append({"scaling": {"rated_torque": t_range}, "channel": channel})
    read_timeout = {"read_timeout_us": LOCKSTEP_READ_TIMEOUT_US} if lockstep else {}
    data = {
        "robot": {
            "urdf": f"{desc.name}.urdf", "mjcf": f"{desc.name}.mjcf",
            "contact_frames": list(desc.contact_frames),
            "armature": {k: float(v) for k, v in desc.armature().items()},
            "actuator_names": names,
            # a serial ankle has no linkage: its entry keeps the C++ default, which nothing reads
            "ankle_geometry": [to_data(desc.ankle_geometry(s) if desc.spec.legs[s].ankle.kind == "parallel"
                                       else _core.AnkleGeometry(), top=False) for s in ("left", "right")],
        },
        "controller": to_data(cfg),
        "bus": {
            "kind": bus,
            "can": {"motors": motors, **read_timeout},
            "can_udp": {"local_port": port, "remote_port": port + 1},
            "ethercat": {"slave_port": port + 2, "drives": drives, **read_timeout},
        },
        "safety": {"watchdog_timeout": watchdog_timeout(bus, float(cfg.dt))},
        "loop": {"period": float(cfg.dt), "clock": "bus" if lockstep else "realtime", "stand_kp": 800.0,
                 "stand_kd": 10.0, "stand_pose": stand_pose, "log": log},
        "walking": walking_section(desc, cfg, enabled=walking),
        "commands": {"port": port + 3},
    }
    return data, desc.urdf(), mjcf


def robot_rt_config(robot, *, bus: str = "can_mit", port: int = 47000, lockstep: bool = False,
                    cache_dir=None) -> pathlib.Path:
    """The rt.yaml that `poise rt-config --robot ROBOT --bus BUS --port PORT [--lockstep]` would write, in a
    folder named by a hash of the robot's files and these options (under $XDG_CACHE_HOME/poise/rt or
    ~/.cache/poise/rt): `poise_rt --robot` and `poise virtual-robot --robot` derive the same file from the
    same robot file, and a changed robot file gets a new folder. Written once (atomically); returns its path."""
    import hashlib
    import os
    import tempfile

    from ..robots import load_robot

    desc = load_robot(robot)
    h = hashlib.sha256()
    for text in (desc.spec.path.read_text(), desc.urdf(), desc.mjcf(), f"{bus}|{port}|{lockstep}"):
        h.update(text.encode())
    root = pathlib.Path(cache_dir or os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache") / "poise" / "rt"
    out = root / f"{desc.name}-{bus}-{h.hexdigest()[:16]}"
    path = out / "rt.yaml"
    if path.is_file():
        return path
    root.mkdir(parents=True, exist_ok=True)
    tmp = pathlib.Path(tempfile.mkdtemp(dir=root, prefix=".writing-"))
    write_rt_config(tmp, robot=robot, bus=bus, port=port, lockstep=lockstep)
    try:
        tmp.rename(out)  # another process may have written the same folder meanwhile: keep theirs
    except OSError:
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
    return path


def write_rt_config(out, **kwargs) -> pathlib.Path:
    """Writes rt.yaml, <robot>.urdf and <robot>.mjcf into directory `out` (created); returns the rt.yaml path.
    kwargs: see rt_config_data."""
    import yaml

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    data, urdf, mjcf = rt_config_data(**kwargs)
    name = data["robot"]["urdf"][:-len(".urdf")]
    (out / data["robot"]["urdf"]).write_text(urdf)
    (out / data["robot"]["mjcf"]).write_text(mjcf)
    header = (f"# poise_rt / poise virtual-robot configuration for {name} (poise rt-config).\n"
              "# Units: SI (s, rad, N·m). Sections: robot, controller, bus, safety, loop, walking, commands\n"
              "# (every key: docs/reference/config.md, poise_rt files).\n")
    path = out / "rt.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=110))
    path.write_text(header + _core.rt_config_to_yaml(_core.load_rt_config(str(path))))  # every key
    return path
