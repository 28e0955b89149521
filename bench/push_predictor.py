#!/usr/bin/env python3
"""The fall indicators as predictors (Active Control of Under-actuated Foot Tilting, §II-A): over a grid of
0.1 s pelvis impulses in each sagittal direction and each standing strategy, does the verdict read shortly
after the push (poise.sim.push_outcome: from the push's start to 0.1 s after its end) agree with the outcome
3 s later? Prints one JSON line per direction and strategy with both verdicts' confusion and accuracy.

    python bench/push_predictor.py [--strategies ankle,hip,tilt,auto] [--directions forward,backward]
                                   [--low 0.5] [--high 1.6] [--step 1.0] [--seeds 1] [--workers 2] [--robot pa45]

The grid runs from low to high × the robot's LIPM ankle-only bound in `step` N·s, once per noise seed: a
uniform sweep, unlike `bench push`'s trials, which cluster at the survival boundary. Uses the installed
`poise` package (or PYTHONPATH) and builds nothing.
"""
from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor


def _trial(job):
    from poise.sim.push import trial_outcome

    direction, strategy, impulse, seed, robot = job
    o = trial_outcome(direction, impulse, robot=robot, seed=seed, strategy=strategy)
    return {"direction": direction, "strategy": strategy, "impulse_Ns": impulse, "seed": seed, **o}


def main(argv=None) -> int:
    from poise.sim.push import ankle_only_bound
    from poise.sim.push_outcome import PREDICTION_DELAY, confusion
    from poise.sim.strategy import parse_strategies

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--strategies", default="ankle,hip,tilt,auto")
    p.add_argument("--directions", default="forward,backward")
    p.add_argument("--low", type=float, default=0.5, help="grid start × the ankle-only bound")
    p.add_argument("--high", type=float, default=1.6, help="grid end × the ankle-only bound")
    p.add_argument("--step", type=float, default=1.0, help="grid step [N·s]")
    p.add_argument("--seeds", default="1", help="noise seeds, comma-separated")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--robot", default="pa45")
    a = p.parse_args(argv)
    strategies = parse_strategies(a.strategies)
    directions = [d.strip() for d in a.directions.split(",") if d.strip()]
    seeds = [int(s) for s in a.seeds.split(",")]
    if not (0 <= a.low < a.high and a.step > 0 and a.workers >= 1):
        p.error(f"expected 0 <= --low < --high, --step > 0, --workers >= 1 (got {a.low}, {a.high}, {a.step}, "
                f"{a.workers})")
    jobs = []
    for d in directions:
        bound = ankle_only_bound(d, a.robot)["impulse_Ns"]
        n = int((a.high - a.low) * bound / a.step) + 1
        jobs += [(d, s, round(a.low * bound + k * a.step, 3), seed, a.robot)
                 for s in strategies for k in range(n) for seed in seeds]
    with ProcessPoolExecutor(a.workers) as pool:
        rows = list(pool.map(_trial, jobs))
    for d in directions:
        for s in strategies:
            mine = [r for r in rows if r["direction"] == d and r["strategy"] == s]
            print(json.dumps({"direction": d, "strategy": s, "robot": a.robot, "seeds": seeds,
                              "impulses_Ns": [mine[0]["impulse_Ns"], mine[-1]["impulse_Ns"]], "runs": len(mine),
                              "fell": sum(not r["survived"] for r in mine), "prediction_delay_s": PREDICTION_DELAY,
                              "energy": confusion(mine, "energy_predicts_fall"),
                              "capture_point": confusion(mine, "capture_point_predicts_fall")}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
