#!/usr/bin/env python3
"""The long version of tests/python/test_walk_command.py (issue 27): random walking commands over
forward −2…5 m/s, lateral −1…1 m/s, yaw rate −2…2 rad/s, with step changes at random times, in
lockstep simulations of pa45 (sensor noise on). Prints one JSON line per run and a summary line.

    python bench/walk_commands.py [--runs 40] [--duration 20] [--seed 1] [--changes 3]

A run passes when the robot does not fall and the true CoM's velocity averaged over a gait period
stays within 1.1 × the reachable bound + 0.05 m/s. Exit status 1 if any run fails. Uses the installed
`poise` package (or PYTHONPATH) and builds nothing. The test command runs a few short examples of the
same property (POISE_WALK_COMMAND_EXAMPLES / POISE_WALK_COMMAND_DURATION there run more, longer).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np


def main(argv=None) -> int:
    from poise import _core
    from poise.sim import walk

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=40)
    p.add_argument("--duration", type=float, default=20.0, help="simulated seconds per run")
    p.add_argument("--seed", type=int, default=1, help="seed of the commands (the sensor-noise seed is the run's)")
    p.add_argument("--changes", type=int, default=3, help="at most this many step changes per run")
    a = p.parse_args(argv)
    rng = np.random.default_rng(a.seed)

    def command():
        return _core.WalkCommand(float(rng.uniform(-2.0, 5.0)), float(rng.uniform(-1.0, 1.0)),
                                 float(rng.uniform(-2.0, 2.0)))

    failures = 0
    wall0 = time.perf_counter()
    for i in range(a.runs):
        first = command()
        n = int(rng.integers(0, a.changes + 1))
        changes = sorted(((float(rng.uniform(1.0, a.duration - 1.0)), command()) for _ in range(n)),
                         key=lambda c: c[0])
        r = walk.run_walk(first.forward, a.duration, lateral=first.lateral, yaw_rate=first.yaw_rate,
                          command_changes=changes, seed=i + 1, steady_after=1.0)
        s = r.summary
        speed = walk.period_speed(_core.closed_loop_log_arrays(r.log))
        lim = s["command_limits"]
        bound = math.hypot(lim["max_speed_mps"], lim["max_lateral_mps"])
        ok = (not s["fell"]) and speed.size > 0 and speed.max() < 1.1 * bound + 0.05
        failures += not ok
        print(json.dumps({"run": i, "ok": bool(ok), "fell": s["fell"], "fall_reason": s["fall_reason"],
                          "duration_s": s["duration_s"],
                          "commands": [[0.5, first.forward, first.lateral, first.yaw_rate]] +
                                      [[tc, c.forward, c.lateral, c.yaw_rate] for tc, c in changes],
                          "max_period_speed_mps": float(speed.max()) if speed.size else None,
                          "bound_mps": bound, "not_converged": s["mpc"]["not_converged"],
                          "solves": s["mpc"]["solves"]}), flush=True)
    print(json.dumps({"name": "walk_commands", "runs": a.runs, "duration_s": a.duration, "seed": a.seed,
                      "failures": failures, "wall_s": time.perf_counter() - wall0}))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
