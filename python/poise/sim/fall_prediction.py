"""`poise bench fall-prediction`: the fall indicators measured as predictors over a sweep of standing pushes.

Each trial is one `poise bench push` trial (push.trial_outcome): the robot standing on its own estimator, sensor
noise on, pushed on the pelvis for 0.1 s at t = 1 s, survived if it has not fallen 3 s after the push. The sweep
runs every impulse of a grid (multiples of the direction's LIPM ankle-only bound m·ω·d_edge, so that one grid
serves every robot and direction) for every noise seed and strategy. A verdict is the indicator's prediction
from the push's start to PREDICTION_DELAY after its end (push_outcome): the energy indicator (Active Control of
Under-actuated Foot Tilting for Humanoid Push Recovery, §II-A, eqs. 1–5) and the capture point.

Unlike the bisection of `bench push`, whose trials cluster at the survival boundary, the grid spreads the trials
over the range a user pushes in; the report gives each impulse's row (how many seeds survived, how many each
verdict called a fall) so that where the misses sit, and how wide the uncertain band is, can be read off.
"""
from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

import numpy as np

from .push import DIRECTIONS, PUSH_DURATION, SETTLE_AFTER, ankle_only_bound, trial_outcome
from .push_outcome import PREDICTION_DELAY, confusion
from .strategy import STRATEGIES

VERDICTS = {"energy": "energy_predicts_fall", "capture_point": "capture_point_predicts_fall"}
DEFAULT_RATIOS = (0.5, 2.0, 0.1)  # the grid's first, last and step, × the ankle-only bound


def ratio_grid(low: float, high: float, step: float) -> list:
    """low, low + step, … ≤ high (rounded to 1e-9 so that 0.1 steps land on their decimals)."""
    if not (0.0 < low <= high and step > 0.0):
        raise ValueError(f"--ratios {low}:{high}:{step}: expected 0 < LOW <= HIGH and STEP > 0")
    n = int(np.floor((high - low) / step + 1e-9)) + 1
    return [round(low + k * step, 9) for k in range(n)]


def _trial(job: dict) -> dict:
    job = dict(job)
    direction, impulse = job.pop("direction"), job.pop("impulse_Ns")
    o = trial_outcome(direction, impulse, **job)
    return {"direction": direction, "impulse_Ns": impulse, "seed": job["seed"], "strategy": job["strategy"],
            "survived": o["survived"], **{v: o[v] for v in VERDICTS.values()},
            **{k: o.get(k) for k in ("energy_max_J", "capture_point_margin_min_m")}}


def sweep(directions, strategies, seeds, ratios, *, robot="pa45", jobs: int = 1, **stand) -> dict:
    """Every (direction, strategy, seed, impulse) trial of the grid `ratios` (× each direction's ankle-only bound).
    strategies: names of poise.sim.strategy.STRATEGIES. stand: trial_outcome's other keywords (config,
    momentum_coordination, wbc_solver …). Returns {"prediction_delay_s", "seeds", "ratios", "per_direction":
    {direction: {"ankle_only_bound_Ns", "strategies": {strategy: report}}}} with report as `report()`."""
    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds {seeds}: expected at least one seed, no repeats")
    for d in directions:
        if d not in DIRECTIONS:
            raise ValueError(f"--direction {d!r}: expected one of {', '.join(DIRECTIONS)}")
    for s in strategies:
        if s not in STRATEGIES:
            raise ValueError(f"--strategy {s!r}: expected one of {', '.join(STRATEGIES)}")
    if jobs < 1:
        raise ValueError(f"--jobs {jobs}: expected >= 1")
    bounds = {d: ankle_only_bound(d, robot)["impulse_Ns"] for d in directions}
    work = [dict(direction=d, impulse_Ns=round(r * bounds[d], 3), seed=s, strategy=st, robot=robot, **stand)
            for d in directions for st in strategies for r in ratios for s in seeds]
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            trials = list(pool.map(_trial, work, chunksize=4))
    else:
        trials = [_trial(w) for w in work]
    out = {"prediction_delay_s": PREDICTION_DELAY, "push_duration_s": PUSH_DURATION, "settle_after_s": SETTLE_AFTER,
           "seeds": seeds, "ratios": list(ratios), "robot": robot, "per_direction": {}}
    for d in directions:
        per = {st: report([t for t in trials if t["direction"] == d and t["strategy"] == st], bounds[d])
               for st in strategies}
        out["per_direction"][d] = {"ankle_only_bound_Ns": bounds[d], "strategies": per}
    return out


def report(trials, bound: float) -> dict:
    """One direction and strategy: each verdict's confusion (push_outcome.confusion) over the trials, the rows
    per impulse, and the missed trials. bound: the direction's ankle-only bound [N·s]."""
    impulses = sorted({t["impulse_Ns"] for t in trials})
    rows = []
    for j in impulses:
        at = [t for t in trials if t["impulse_Ns"] == j]
        rows.append({"impulse_Ns": j, "ratio_to_bound": j / bound, "runs": len(at),
                     "survived": sum(t["survived"] for t in at),
                     **{f"{name}_predicts_fall": sum(t[key] for t in at) for name, key in VERDICTS.items()}})
    misses = {name: [{"impulse_Ns": t["impulse_Ns"], "seed": t["seed"],
                      "outcome": "survived" if t["survived"] else "fell",
                      "verdict": "fall" if t[key] else "survive"}
                     for t in trials if t[key] == t["survived"]]
              for name, key in VERDICTS.items()}
    return {**{name: confusion(trials, key) for name, key in VERDICTS.items()}, "per_impulse": rows,
            "misses": misses}
