"""`poise virtual-robot`: a robot in MuJoCo behind the real bus protocols (CAN MIT
over CAN-over-UDP, or EtherCAT-style over UDP), read from the same YAML file
as poise_rt, with fault injection. The C++ VirtualRobot runs in a thread (the
GIL released); SIGINT / SIGTERM stop it and the summary is written.

    poise virtual-robot --config rt.yaml [--lockstep] [--loss 0.1] [--motor-fault 3@2.0] --out vr/
    poise virtual-robot --robot g1/robot.yaml --bus ethercat     # the configuration poise_rt --robot derives
"""
from __future__ import annotations

import json
import math
import pathlib
import signal
import sys
import threading
import time

from .. import _core


def _window(text: str, flag: str, *, indexed: bool) -> tuple:
    """'[I@]START[+DURATION]' → (index, start, duration); ValueError names the flag and the text."""
    index = 0
    body = text
    if indexed:
        if "@" not in text:
            raise ValueError(f"{flag} {text!r}: expected INDEX@START[+DURATION] (e.g. 3@2.0+0.5)")
        idx, body = text.split("@", 1)
        try:
            index = int(idx)
        except ValueError:
            raise ValueError(f"{flag} {text!r}: INDEX must be an integer") from None
    start, _, dur = body.partition("+")
    try:
        start_s = float(start)
        dur_s = float(dur) if dur else math.inf
    except ValueError:
        raise ValueError(f"{flag} {text!r}: START and DURATION must be numbers (seconds)") from None
    if not (start_s >= 0 and dur_s > 0):
        raise ValueError(f"{flag} {text!r}: expected START >= 0 and DURATION > 0")
    return index, start_s, dur_s


def _rate(value: float, flag: str) -> float:
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{flag} = {value}: expected a rate in [0, 1]")
    return value


def build_options(config_path, *, lockstep=None, duration: float = 0.0, pushes=(), loss: float = 0.0,
                  loss_to_robot=None, loss_to_controller=None, corrupt: float = 0.0, duplicate: float = 0.0,
                  delay: float = 0.0, delay_ticks: int = 1, motor_faults=(), sensor_stops=(), sensor_nans=(),
                  seed: int = 1, stop_on_fall: bool = True):
    """VirtualRobotOptions from a poise_rt configuration file plus the run's faults.
    lockstep None: from the file (loop.clock bus → lockstep). Fault windows are (index, start, duration)."""
    cfg = _core.load_rt_config(str(config_path))
    if lockstep is None:
        lockstep = cfg.clock == "bus"
    mode = _core.VirtualRobotMode.LOCKSTEP if lockstep else _core.VirtualRobotMode.REALTIME
    o = _core.VirtualRobotOptions.from_config(cfg, mode)
    o.duration = float(duration)
    o.pushes = list(pushes)
    o.stop_on_fall = stop_on_fall
    f = o.faults
    f.seed = int(seed)
    for name, rate_override in (("to_robot", loss_to_robot), ("to_controller", loss_to_controller)):
        r = getattr(f, name)
        r.loss = _rate(loss if rate_override is None else rate_override, f"--loss-{name.replace('_', '-')}")
        r.corrupt = _rate(corrupt, "--corrupt")
        r.duplicate = _rate(duplicate, "--duplicate")
        r.delay = _rate(delay, "--delay")
        r.delay_ticks = int(delay_ticks)
        setattr(f, name, r)
    faults = []
    for kind, windows in ((_core.DeviceFaultKind.MOTOR_FAULT, motor_faults),
                          (_core.DeviceFaultKind.SENSOR_STOP, sensor_stops),
                          (_core.DeviceFaultKind.SENSOR_INVALID, sensor_nans)):
        for index, start, dur in windows:
            faults.append(_core.DeviceFault(kind, int(index), float(start), float(dur)))
    f.device_faults = faults
    o.faults = f
    o.validate()
    return o, cfg


def _counters(c) -> dict:
    link = lambda lc: {k: int(getattr(lc, k)) for k in ("units", "dropped", "corrupted", "duplicated", "delayed",  # noqa: E731
                                                       "delay_overflow")}
    out = {k: int(getattr(c, k)) for k in ("steps", "commands", "sets_complete", "sets_repeated", "sets_timed_out",
                                           "frames_received", "rejected", "malformed", "oversized", "wrong_version",
                                           "out_of_sequence", "lost", "send_failed", "non_finite_torques", "overruns",
                                           "motor_fault_ticks", "sensor_stop_ticks", "sensor_invalid_ticks",
                                           "device_faults_started")}
    out["faults_injected"] = int(c.faults_injected)
    out["to_robot"] = link(c.to_robot)
    out["to_controller"] = link(c.to_controller)
    return out


def summary_dict(s, options, cfg) -> dict:
    return {
        "fell": bool(s.fell),
        "fall_reason": s.fall_reason,
        "fall_time_s": s.fall_time if s.fell else None,
        "fall_monotonic_s": s.fall_monotonic if s.fell else None,
        "fall_criteria": "pelvis below 0.55 m, pelvis tilt > 0.7 rad, or a non-sole body touching the floor",
        "stopped": bool(s.stopped),
        "mode": "lockstep" if options.mode == _core.VirtualRobotMode.LOCKSTEP else "realtime",
        "bus": cfg.bus_kind,
        "config": cfg.source_path,
        "steps": int(s.steps),
        "duration_s": s.sim_time,
        "wall_s": s.wall_time,
        "realtime_factor": s.sim_time / s.wall_time if s.wall_time > 0 else 0.0,
        "max_abs_torque_Nm": s.max_abs_torque,
        "counters": _counters(s.counters),
        # ground truth for the walking figures (poise.rt.pair): every options.trajectory_period
        "com_trajectory": {"columns": ["t_s", "monotonic_s", "x_m", "y_m", "z_m"],
                           "period_s": options.trajectory_period,
                           "rows": [[float(v) for v in row] for row in s.com_trajectory]},
    }


def run(options, cfg, out=None, *, ready_file=None) -> dict:
    """Runs until duration / a fall / SIGINT or SIGTERM; writes out/summary.json if `out`; returns the summary."""
    vr = _core.VirtualRobot(options)
    result = []
    thread = threading.Thread(target=lambda: result.append(vr.run()), daemon=True)
    previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    for sig in previous:
        signal.signal(sig, lambda *_: vr.stop())
    try:
        thread.start()
        print(f"poise virtual-robot: {cfg.bus_kind} on 127.0.0.1:{vr.port} "
              f"({'lockstep' if options.mode == _core.VirtualRobotMode.LOCKSTEP else 'realtime'}), waiting for commands",
              file=sys.stderr, flush=True)
        if ready_file:
            pathlib.Path(ready_file).write_text(str(vr.port))
        while thread.is_alive():
            thread.join(0.1)
    finally:
        vr.stop()
        thread.join()
        for sig, h in previous.items():
            signal.signal(sig, h)
    summary = summary_dict(result[0], options, cfg)
    if out is not None:
        out = pathlib.Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def main_from_args(args) -> int:
    from ..sim.stand import parse_push

    try:
        if args.robot:
            from .config import robot_rt_config

            args.config = str(robot_rt_config(args.robot, bus=args.bus, port=args.port, lockstep=bool(args.lockstep)))
            print(f"poise virtual-robot: {args.robot} on {args.bus}: {args.config}", file=sys.stderr)
        options, cfg = build_options(
            args.config, lockstep=True if args.lockstep else (False if args.realtime else None),
            duration=args.duration, pushes=[parse_push(p) for p in args.push], loss=args.loss,
            loss_to_robot=args.loss_to_robot, loss_to_controller=args.loss_to_controller, corrupt=args.corrupt,
            duplicate=args.duplicate, delay=args.delay, delay_ticks=args.delay_ticks,
            motor_faults=[_window(t, "--motor-fault", indexed=True) for t in args.motor_fault],
            sensor_stops=[_window(t, "--sensor-stop", indexed=False) for t in args.sensor_stop],
            sensor_nans=[_window(t, "--sensor-nan", indexed=True) for t in args.sensor_nan],
            seed=args.seed, stop_on_fall=not args.keep_running_after_fall)
    except ValueError as e:
        print(f"poise virtual-robot: error: {e}", file=sys.stderr)
        return 2
    t0 = time.monotonic()
    s = run(options, cfg, args.out, ready_file=args.ready_file)
    print(json.dumps({k: s[k] for k in ("fell", "fall_reason", "mode", "bus", "steps", "duration_s", "realtime_factor")}))
    print(f"poise virtual-robot: {s['steps']} steps in {time.monotonic() - t0:.1f} s"
          + (f", summary in {args.out}/summary.json" if args.out else ""), file=sys.stderr)
    return 1 if s["fell"] else 0


def add_arguments(p) -> None:
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--config", help="the poise_rt YAML (poise rt-config writes one)")
    src.add_argument("--robot", metavar="ROBOT", help="a robot.yaml or a built-in robot: the configuration "
                     "poise_rt --robot derives from it (with --bus, --port; --lockstep: loop.clock bus)")
    p.add_argument("--bus", choices=("can_mit", "ethercat"), default="can_mit", help="with --robot (default can_mit)")
    p.add_argument("--port", type=int, default=47000, help="with --robot: the first UDP port (default 47000)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--lockstep", action="store_true", help="one physics step per command set (default if loop.clock: bus)")
    mode.add_argument("--realtime", action="store_true", help="1 kHz on the wall clock (default if loop.clock: realtime)")
    p.add_argument("--duration", type=float, default=0.0, help="sim seconds after the first command (0: until SIGINT)")
    p.add_argument("--push", action="append", default=[], metavar="FX,FY,START,DURATION",
                   help="force on the pelvis [N, N, s, s] on the robot's clock; repeatable")
    p.add_argument("--loss", type=float, default=0.0, help="random frame loss rate, both directions")
    p.add_argument("--loss-to-robot", type=float, default=None, help="loss rate of command frames (overrides --loss)")
    p.add_argument("--loss-to-controller", type=float, default=None, help="loss rate of reply datagrams / frames")
    p.add_argument("--corrupt", type=float, default=0.0, help="rate of frames made malformed (both directions)")
    p.add_argument("--duplicate", type=float, default=0.0, help="rate of duplicated frames (both directions)")
    p.add_argument("--delay", type=float, default=0.0, help="rate of delayed frames (both directions)")
    p.add_argument("--delay-ticks", type=int, default=1, help="delay of a delayed frame [ticks], 1..16")
    p.add_argument("--motor-fault", action="append", default=[], metavar="I@T[+D]",
                   help="actuator I reports a fault from T for D s (default: to the end); repeatable")
    p.add_argument("--sensor-stop", action="append", default=[], metavar="T[+D]", help="all sensor streams stop")
    p.add_argument("--sensor-nan", action="append", default=[], metavar="S@T[+D]",
                   help="sensor S (0 IMU, 1 left F/T, 2 right F/T) sends NaN")
    p.add_argument("--seed", type=int, default=1, help="fault-injection seed")
    p.add_argument("--keep-running-after-fall", action="store_true", help="do not stop at the first fall")
    p.add_argument("--ready-file", help=argparse_suppress())
    p.add_argument("--out", help="directory for summary.json")


def argparse_suppress():
    import argparse

    return argparse.SUPPRESS
