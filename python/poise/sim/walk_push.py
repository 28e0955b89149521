"""`poise bench walk-push`: the largest 0.1 s pelvis impulse the walking robot survives, pushed at a stated phase
of its gait, with support-base planning (WalkingReferenceConfig.support_base) and without it, in the same run.

The robot walks at `speed` (0.48 m/s by default) from rest on its own estimator, sensor noise on. The push starts
at a stated phase of the first single support of the LEFT foot after PROBE_FROM seconds (the walk is periodic by
then): `liftoff` (the left foot leaves the ground), `midswing` (half its swing) or `touchdown` (its planned
landing). So a push to the left is toward the swinging foot and one to the right toward the stance foot. The
lift-off's time is measured per noise seed and mode on an unpushed run of the same configuration: the simulation is
deterministic, so the pushed run is that run until the push. A trial survives if the robot has not fallen
SETTLE_AFTER seconds after the push (poise.sim's fall criteria); the search is poise bench push's scan and
bisection (push.scan_bisect), once per noise seed; the median, the lowest seed and every seed's limit are reported.
"""
from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from .push import DIRECTIONS, pelvis_push, scan_bisect

PHASES = {"liftoff": 0.0, "midswing": 0.5, "touchdown": 1.0}  # share of the left foot's swing
PROBE_FROM, SETTLE_AFTER = 6.0, 3.0


def push_time(phase: str, *, robot="pa45", speed: float = 0.48, seed: int = 1, support_base: bool = False) -> dict:
    """When a push at `phase` starts [s]: the first left lift-off after PROBE_FROM on the unpushed walk, plus the
    phase's share of that swing's planned duration. Returns {"push_time_s", "liftoff_s", "single_support_s"}."""
    from .. import _core
    from ..robots import load_robot
    from .walk import run_walk

    if phase not in PHASES:
        raise ValueError(f"--phase {phase!r}: expected one of {', '.join(PHASES)}")
    r = run_walk(speed, PROBE_FROM + 2.0, robot=robot, seed=seed, support_base=support_base)
    if r.summary["fell"]:
        raise RuntimeError(f"the unpushed walk at {speed} m/s fell (seed {seed}): {r.summary['fall_reason']}")
    a = _core.closed_loop_log_arrays(r.log)
    t, gait, left = a["time"], a["gait"][0].astype(int), a["contact"][0]
    single = int(_core.GaitPhase.single_support.value)
    lifts = t[1:][(gait[1:] == single) & (gait[:-1] != single) & (left[1:] < 0.5)]
    lifts = lifts[lifts >= PROBE_FROM]
    if not lifts.size:
        raise RuntimeError(f"no left lift-off after {PROBE_FROM} s on the unpushed walk (seed {seed})")
    t_ss = load_robot(robot).walking_parameters().single_support
    return {"push_time_s": float(lifts[0] + PHASES[phase] * t_ss), "liftoff_s": float(lifts[0]),
            "single_support_s": float(t_ss)}


def survives(direction: str, impulse: float, *, start: float, robot="pa45", speed: float = 0.48, seed: int = 1,
             support_base: bool = False) -> bool:
    """One walk pushed by `impulse` [N·s] toward `direction` from `start` [s]: True if it has not fallen
    SETTLE_AFTER seconds after the push."""
    from .walk import run_walk

    r = run_walk(speed, start + SETTLE_AFTER, robot=robot, seed=seed, support_base=support_base,
                 pushes=[pelvis_push(direction, impulse, start)])
    return not r.summary["fell"]


def max_impulse(direction: str, phase: str, *, robot="pa45", speed: float = 0.48, seed: int = 1,
                support_base: bool = False, low: float = 2.0, high: float = 60.0, step: float = 2.0,
                tolerance: float = 0.5) -> dict:
    """The largest impulse survived at `phase` for one noise seed (push.scan_bisect's search)."""
    if direction not in DIRECTIONS:
        raise ValueError(f"--direction {direction!r}: expected one of {', '.join(DIRECTIONS)}")
    when = push_time(phase, robot=robot, speed=speed, seed=seed, support_base=support_base)
    trials = []

    def trial(value: float) -> bool:
        ok = survives(direction, value, start=when["push_time_s"], robot=robot, speed=speed, seed=seed,
                      support_base=support_base)
        trials.append({"impulse_Ns": value, "survived": ok})
        return ok

    lo, hi = scan_bisect(trial, low=low, high=high, step=step, tolerance=tolerance)
    return {"seed": seed, "support_base": support_base, "max_impulse_Ns": lo, "first_fall_Ns": hi, **when,
            "trials": trials}


def _search(job):
    return max_impulse(**job)


def compare(direction: str, phase: str, seeds, *, jobs: int = 1, **search) -> dict:
    """max_impulse per noise seed with support-base planning and without: per mode the median, the lowest and
    highest seed, every seed's limit; and the ratio of the medians (with / without). jobs: processes."""
    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds {seeds}: expected at least one seed, no repeats")
    work = [dict(direction=direction, phase=phase, seed=s, support_base=mode, **search)
            for mode in (False, True) for s in seeds]
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            runs = list(pool.map(_search, work))
    else:
        runs = [_search(w) for w in work]
    out = {"direction": direction, "phase": phase, "phase_share_of_swing": PHASES[phase], "seeds": seeds,
           "speed_mps": search.get("speed", 0.48), "settle_after_s": SETTLE_AFTER,
           "push_duration_s": 0.1}
    for mode, name in ((False, "without"), (True, "with_support_base")):
        rs = [r for r in runs if r["support_base"] is mode]
        v = np.array([r["max_impulse_Ns"] for r in rs])
        out[name] = {"max_impulse_Ns": float(np.median(v)), "max_impulse_min_Ns": float(v.min()),
                     "max_impulse_max_Ns": float(v.max()),
                     "worst_seed": int(rs[int(np.argmin(v))]["seed"]),
                     "per_seed": [{k: r[k] for k in ("seed", "max_impulse_Ns", "first_fall_Ns", "push_time_s")}
                                  for r in rs]}
    base = out["without"]["max_impulse_Ns"]
    out["ratio"] = out["with_support_base"]["max_impulse_Ns"] / base if base > 0 else math.nan
    return out
