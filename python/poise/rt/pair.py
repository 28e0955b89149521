"""Run poise_rt against the virtual robot: two processes over loopback UDP,
exactly as poise_rt runs against hardware.

    python -m poise.rt.pair --config rt.yaml --duration 60 --out pair/ [-- VIRTUAL-ROBOT ARGS]

poise_rt shuts down (damping, then disabled) `duration` seconds after its
start; the virtual robot keeps simulating until poise_rt has exited (a robot
in damping sinks, as it would out of its gantry), so `stood` asks whether it
fell BEFORE poise_rt left balancing (and whether it left it without a fault):
the figure of merit of a run.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

from . import executable


def run_pair(config, duration: float, out, *, vr_args=(), rt_args=(), realtime: bool = False,
             timeout: float | None = None) -> dict:
    """Starts `poise virtual-robot` (waits until it listens), runs poise_rt for `duration`, stops the robot.
    realtime False: poise_rt without mlockall / SCHED_FIFO (--no-realtime). Returns
    {"rt": poise_rt's summary, "vr": the robot's summary, "stood": bool, "balanced_s": float}."""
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
                rt = subprocess.run(rt_cmd, stdout=rt_log, stderr=subprocess.STDOUT, env=env, timeout=timeout)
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
    # both processes stamp CLOCK_MONOTONIC (their own clocks drift apart when a tick overruns)
    left_balancing = rt_summary["states_monotonic_s"].get("damping", rt_summary["states_monotonic_s"].get("disabled"))
    fell_at = vr_summary["fall_monotonic_s"]
    result = {"rt": rt_summary, "vr": vr_summary, "rt_returncode": rt.returncode,
              "balanced_s": rt_summary["balanced_s"],
              "stood": bool("balancing" in rt_summary["states"] and not rt_summary["faults"]
                            and (fell_at is None or fell_at > left_balancing))}
    (out / "pair.json").write_text(json.dumps({k: result[k] for k in ("stood", "balanced_s", "rt_returncode")}
                                              | {"rt_faults": rt_summary["faults"],
                                                 "vr_fell_after_rt_left_balancing_s":
                                                     None if fell_at is None else fell_at - left_balancing},
                                              indent=2) + "\n")
    return result


def build_parser() -> argparse.ArgumentParser:
    """The parser of `python -m poise.rt.pair` (also walked by docs/gen_reference.py)."""
    p = argparse.ArgumentParser(prog="python -m poise.rt.pair", description=__doc__.split("\n\n")[0])
    p.add_argument("--config", required=True)
    p.add_argument("--duration", type=float, required=True, help="poise_rt's run [s] (start to shutdown)")
    p.add_argument("--out", required=True)
    p.add_argument("--realtime", action="store_true", help="poise_rt with mlockall / SCHED_FIFO (loop.priority)")
    p.add_argument("vr_args", nargs=argparse.REMAINDER, help="after --: arguments of poise virtual-robot")
    return p


def main(argv=None) -> int:
    a = build_parser().parse_args(argv)
    vr_args = a.vr_args[1:] if a.vr_args[:1] == ["--"] else a.vr_args
    r = run_pair(a.config, a.duration, a.out, vr_args=vr_args, realtime=a.realtime)
    rt = r["rt"]
    print(json.dumps({"stood": r["stood"], "balanced_s": r["balanced_s"], "rt_final_state": rt["final_state"],
                      "rt_faults": rt["faults"], "vr_fell_at_s": r["vr"]["fall_time_s"],
                      "rt_overruns": rt["overruns"], "vr_overruns": r["vr"]["counters"]["overruns"],
                      "compute_us": rt["timing_us"]["compute"], "wake_latency_us": rt["timing_us"]["wake_latency"],
                      "realtime": rt["realtime"]}))
    return 0 if r["stood"] else 1


if __name__ == "__main__":
    sys.exit(main())
