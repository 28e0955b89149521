"""Run poise_rt against the virtual robot: two processes over loopback UDP,
exactly as poise_rt runs against hardware.

    python -m poise.rt.pair --config rt.yaml --duration 60 --out pair/ [-- VIRTUAL-ROBOT ARGS]
    python -m poise.rt.pair --config rt.yaml --duration 60 --walk 0.48 --out pair/

poise_rt shuts down (damping, then disabled) `duration` seconds after its
start (a walk first stops into balancing, loop.walk_stop_timeout); the virtual
robot keeps simulating until poise_rt has exited (a robot in damping sinks, as
it would out of its gantry), so `stood` asks whether it fell BEFORE poise_rt
left balancing (and whether it left it without a fault): the figure of merit
of a run.

--walk VX drives poise_rt's command channel (poise.rt.Commander, commands.port)
from the start: poise_rt starts walking once it has balanced for
walking.min_balancing. --stand-after S sends stand S seconds (poise_rt's clock)
after the walk began; --pause-after S stops sending then (the command goes
stale). The walking figures, over the steady part (from `steady_after` s after
the walk began to its end, or to the stop asked of it): speed_mps (the true CoM's displacement along x /
time, from the virtual robot), zmp_err_max_mm (the measured ZMP minus the
plan's, x and y, in single support, from poise_rt's log), and the fall time.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np

from . import STATES, executable

WALKING = STATES.index("walking")
#: the walk events that ask the gait to stop (poise_rt's summary, walking.events)
STOP_EVENTS = ("stop_commanded", "stop_stale_command", "stop_shutdown")


class _RtClock:
    """poise_rt's clock and state, from the tail of its log file while it runs (the writer flushes every few ms)."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        self.ncols = self.header = None

    def now(self):
        """(t [s], state) of the newest record, or None before the first."""
        try:
            with open(self.path, "rb") as f:
                if self.header is None:
                    head = f.read(1 << 16)
                    first = head.find(b"\n")
                    second = head.find(b"\n", first + 1)
                    if second < 0:
                        return None
                    self.ncols = int(head[:first].split()[2])
                    self.header = second + 1
                size = os.fstat(f.fileno()).st_size
                rows = (size - self.header) // (8 * self.ncols)
                if rows < 1:
                    return None
                f.seek(self.header + (rows - 1) * 8 * self.ncols)
                rec = np.frombuffer(f.read(8 * self.ncols), dtype="<f8")
                return float(rec[1]), int(rec[2])  # after seq: t, state
        except (FileNotFoundError, ValueError, IndexError):
            return None


def _drive_commands(rt, clock, commander, walk, stand_after, pause_after, prelude=None) -> dict:
    """Sends `walk` until poise_rt exits; stand / pause `stand_after` / `pause_after` s after the walk began.
    Nothing is sent before poise_rt's first log record (its command channel is bound before its log opens);
    then prelude(commander), if given, then the walk."""
    while rt.poll() is None and clock.now() is None:
        time.sleep(0.01)
    if prelude is not None:
        prelude(commander)
    commander.walk(*walk)
    walk_t = None
    actions = {}
    while rt.poll() is None:
        time.sleep(0.01)
        now = clock.now()
        if now is None:
            continue
        t, state = now
        if walk_t is None and state == WALKING:
            walk_t = t
        if walk_t is None:
            continue
        if stand_after is not None and "stand" not in actions and t >= walk_t + stand_after:
            commander.stand()
            actions["stand"] = t
        if pause_after is not None and "pause" not in actions and t >= walk_t + pause_after:
            commander.pause()
            actions["pause"] = t
    return {"walk_seen_s": walk_t, **{f"{k}_sent_s": v for k, v in actions.items()}}


def walking_figures(rt_summary: dict, vr_summary: dict, log: dict | None, *, steady_after: float = 2.0) -> dict:
    """walked, speed_mps, zmp_err_max_mm, fall time of a walking pair's last walk (see the module docstring).

    The two processes' clocks differ (the robot's stops while a command set is lost), so the walk is lined up
    with the robot's trajectory through CLOCK_MONOTONIC, which both stamp; the log's figures use poise_rt's clock."""
    w = rt_summary.get("walking", {})
    out = {"walked": False, "walking_s": w.get("walking_s", 0.0), "steps": w.get("steps", 0),
           "speed_mps": None, "zmp_err_max_mm": None, "zmp_err_rms_mm": None,
           "fall_time_s": vr_summary.get("fall_time_s"), "fell_while_walking": False, "steady_window_s": None}
    if not w.get("walks"):
        return out
    mono = rt_summary["states_monotonic_s"]
    start, start_m = w["last_walk_start_s"], w["last_walk_start_monotonic_s"]
    if w["last_walk_end_s"] > start:
        end, end_m = w["last_walk_end_s"], w["last_walk_end_monotonic_s"]
    else:  # still walking when poise_rt left control (a fault, the shutdown timed out)
        left = min((k for k in ("damping", "disabled") if k in rt_summary["states"]), key=rt_summary["states"].get,
                   default=None)
        end = rt_summary["states"][left] if left else rt_summary["duration_s"]
        end_m = mono[left] if left else math.inf
    # the steady part ends where the walk was asked to stop (its ramp to rest is not steady walking); its
    # CLOCK_MONOTONIC by interpolating poise_rt's clock between the walk's start and end
    stop = min((e["t"] for e in w.get("events", []) if e["kind"] in STOP_EVENTS and start <= e["t"] <= end),
               default=None)
    steady_end, steady_end_m = end, end_m
    if stop is not None:
        steady_end = stop
        steady_end_m = start_m + (stop - start) * ((end_m - start_m) / (end - start) if math.isfinite(end_m) else 1.0)
    t0, t1 = start + steady_after, steady_end
    out["steady_window_s"] = [t0, t1]
    traj = np.asarray(vr_summary.get("com_trajectory", {}).get("rows", []), dtype=float).reshape(-1, 5)
    if len(traj) >= 2:
        s0 = float(np.interp(start_m, traj[:, 1], traj[:, 0])) + steady_after
        s1 = float(np.interp(min(steady_end_m, traj[-1, 1]), traj[:, 1], traj[:, 0]))
        win = (traj[:, 0] >= s0) & (traj[:, 0] <= s1)
        if win.sum() >= 2:
            x, t = traj[win, 2], traj[win, 0]
            out["speed_mps"] = float((x[-1] - x[0]) / (t[-1] - t[0]))
    if log is not None:
        from .. import _core
        ss = ((log["gait_phase"] == int(_core.GaitPhase.single_support.value)) & (log["t"] >= t0) & (log["t"] <= t1))
        if ss.any():
            e = 1000.0 * np.array([log["zmp_meas_x"][ss] - log["zmp_ref_x"][ss],
                                   log["zmp_meas_y"][ss] - log["zmp_ref_y"][ss]])
            out["zmp_err_max_mm"] = [float(v) for v in np.abs(e).max(axis=1)]
            out["zmp_err_rms_mm"] = [float(v) for v in np.sqrt((e ** 2).mean(axis=1))]
    fell_m = vr_summary.get("fall_monotonic_s")
    out["fell_while_walking"] = bool(fell_m is not None and start_m < fell_m <= end_m)
    out["walked"] = bool(out["walking_s"] > steady_after and not out["fell_while_walking"])
    return out


def run_pair(config, duration: float, out, *, vr_args=(), rt_args=(), realtime: bool = False,
             timeout: float | None = None, walk=None, stand_after: float | None = None,
             pause_after: float | None = None, steady_after: float = 2.0, prelude=None) -> dict:
    """Starts `poise virtual-robot` (waits until it listens), runs poise_rt for `duration`, stops the robot.
    realtime False: poise_rt without mlockall / SCHED_FIFO (--no-realtime). walk: (vx, vy, wz) or vx to send
    on the command channel (see the module docstring). Returns {"rt": poise_rt's summary, "vr": the robot's
    summary, "stood": bool, "balanced_s": float} (+ "walking": walking_figures when walk is given).
    prelude: called with the Commander once poise_rt listens, before the walk command (tests send raw datagrams)."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ready = out / "vr.ready"
    ready.unlink(missing_ok=True)
    env = dict(os.environ)
    vr_cmd = [sys.executable, "-m", "poise.cli", "virtual-robot", "--config", str(config), "--out", str(out / "vr"),
              "--ready-file", str(ready), "--keep-running-after-fall", *vr_args]
    with open(out / "vr.log", "w") as vr_log:
        vr = subprocess.Popen(vr_cmd, stdout=vr_log, stderr=subprocess.STDOUT, env=env)
        try:
            t0 = time.monotonic()
            while not ready.exists():
                if vr.poll() is not None:
                    raise RuntimeError(f"poise virtual-robot exited with {vr.returncode}: "
                                       + (out / "vr.log").read_text()[-2000:])
                if time.monotonic() - t0 > 60:
                    raise RuntimeError("poise virtual-robot did not start listening within 60 s")
                time.sleep(0.05)
            rt_cmd = [str(executable()), "--config", str(config), "--duration", str(duration),
                      "--summary", str(out / "rt_summary.json"), *([] if realtime else ["--no-realtime"]), *rt_args]
            with open(out / "rt.log.txt", "w") as rt_log:
                if walk is None:
                    rt = subprocess.run(rt_cmd, stdout=rt_log, stderr=subprocess.STDOUT, env=env, timeout=timeout)
                else:
                    rt, driven = _run_walking(config, rt_cmd, rt_log, env, timeout, walk, stand_after, pause_after,
                                              prelude)
        finally:
            if vr.poll() is None:
                vr.send_signal(signal.SIGINT)
            try:
                vr.wait(timeout=30)
            except subprocess.TimeoutExpired:
                vr.kill()
                vr.wait()
    if not (out / "rt_summary.json").exists():
        raise RuntimeError(f"poise_rt exited with {rt.returncode} without a summary: "
                           + (out / "rt.log.txt").read_text()[-2000:])
    rt_summary = json.loads((out / "rt_summary.json").read_text())
    vr_summary = json.loads((out / "vr" / "summary.json").read_text())
    walking = None
    if walk is not None:
        from . import read_log

        cfg = _load_yaml(config)
        log_path = cfg.get("loop", {}).get("log")
        log = read_log(log_path) if log_path and pathlib.Path(log_path).exists() else None
        walking = walking_figures(rt_summary, vr_summary, log, steady_after=steady_after) | {"commands": driven}
    # both processes stamp CLOCK_MONOTONIC (their own clocks drift apart when a tick overruns)
    left_balancing = rt_summary["states_monotonic_s"].get("damping", rt_summary["states_monotonic_s"].get("disabled"))
    fell_at = vr_summary["fall_monotonic_s"]
    result = {"rt": rt_summary, "vr": vr_summary, "rt_returncode": rt.returncode, "walking": walking,
              "balanced_s": rt_summary["balanced_s"],
              "stood": bool("balancing" in rt_summary["states"] and not rt_summary["faults"]
                            and (fell_at is None or fell_at > left_balancing))}
    (out / "pair.json").write_text(json.dumps({k: result[k] for k in ("stood", "balanced_s", "rt_returncode")}
                                              | {"rt_faults": rt_summary["faults"],
                                                 "vr_fell_after_rt_left_balancing_s":
                                                     None if fell_at is None else fell_at - left_balancing}
                                              | ({} if walking is None else {
                                                  k: walking[k] for k in ("walked", "speed_mps", "zmp_err_max_mm",
                                                                          "zmp_err_rms_mm", "fall_time_s",
                                                                          "fell_while_walking", "walking_s",
                                                                          "steps", "steady_window_s")}
                                                 | {"walk_events": rt_summary["walking"]["events"],
                                                    "compute_us": rt_summary["timing_us"]["compute"],
                                                    "bus_write_us": rt_summary["timing_us"]["bus_write"]}),
                                              indent=2) + "\n")
    return result


def _load_yaml(path) -> dict:
    import yaml

    return yaml.safe_load(pathlib.Path(path).read_text())


def _run_walking(config, rt_cmd, rt_log, env, timeout, walk, stand_after, pause_after, prelude):
    """poise_rt with a Commander on its command channel; returns (CompletedProcess-like, what was sent)."""
    from .commander import Commander

    cfg = _load_yaml(config)
    port = int(cfg.get("commands", {}).get("port", 0))
    if not cfg.get("walking", {}).get("enabled", False) or port == 0:
        raise ValueError(f"{config}: --walk needs walking.enabled: true and a commands.port (poise rt-config writes both)")
    log_path = cfg.get("loop", {}).get("log")
    if not log_path:
        raise ValueError(f"{config}: --walk needs loop.log (the pair follows poise_rt's clock in its log)")
    walk = (float(walk), 0.0, 0.0) if np.isscalar(walk) else tuple(float(v) for v in walk)
    rt = subprocess.Popen(rt_cmd, stdout=rt_log, stderr=subprocess.STDOUT, env=env)
    try:
        with Commander(port) as commander:
            driven = _drive_commands(rt, _RtClock(log_path), commander, walk, stand_after, pause_after, prelude)
            driven["datagrams_sent"] = commander.sent
        rt.wait(timeout=timeout)
    finally:
        if rt.poll() is None:
            rt.kill()
            rt.wait()
    return rt, driven


def build_parser() -> argparse.ArgumentParser:
    """The parser of `python -m poise.rt.pair` (also walked by docs/gen_reference.py)."""
    p = argparse.ArgumentParser(prog="python -m poise.rt.pair", description=__doc__.split("\n\n")[0])
    p.add_argument("--config", required=True)
    p.add_argument("--duration", type=float, required=True, help="poise_rt's run [s] (start to shutdown)")
    p.add_argument("--out", required=True)
    p.add_argument("--realtime", action="store_true", help="poise_rt with mlockall / SCHED_FIFO (loop.priority)")
    p.add_argument("--walk", type=float, default=None, metavar="VX",
                   help="walk forward at VX m/s through the command channel (walking.enabled, commands.port)")
    p.add_argument("--stand-after", type=float, default=None, metavar="S",
                   help="with --walk: command stand S s (poise_rt's clock) after the walk began")
    p.add_argument("--pause-after", type=float, default=None, metavar="S",
                   help="with --walk: stop sending S s after the walk began (the command goes stale)")
    p.add_argument("vr_args", nargs=argparse.REMAINDER, help="after --: arguments of poise virtual-robot")
    return p


def main(argv=None) -> int:
    a = build_parser().parse_args(argv)
    vr_args = a.vr_args[1:] if a.vr_args[:1] == ["--"] else a.vr_args
    r = run_pair(a.config, a.duration, a.out, vr_args=vr_args, realtime=a.realtime, walk=a.walk,
                 stand_after=a.stand_after, pause_after=a.pause_after)
    rt = r["rt"]
    print(json.dumps({"stood": r["stood"], "balanced_s": r["balanced_s"], "rt_final_state": rt["final_state"],
                      **({} if r["walking"] is None else {"walking": {k: v for k, v in r["walking"].items()
                                                                      if k != "commands"}}),
                      "rt_faults": rt["faults"], "vr_fell_at_s": r["vr"]["fall_time_s"],
                      "rt_overruns": rt["overruns"], "vr_overruns": r["vr"]["counters"]["overruns"],
                      "compute_us": rt["timing_us"]["compute"], "bus_write_us": rt["timing_us"]["bus_write"],
                      "wake_latency_us": rt["timing_us"]["wake_latency"],
                      "realtime": rt["realtime"]}))
    return 0 if r["stood"] and (r["walking"] is None or r["walking"]["walked"] or a.stand_after or a.pause_after) else 1


if __name__ == "__main__":
    sys.exit(main())
