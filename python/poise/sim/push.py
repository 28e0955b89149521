"""`poise bench push`: the largest pelvis impulse the standing robot survives without stepping.

A scan, then a bisection, on the impulse J of a 0.1 s push (force J / 0.1 s)
applied at t = 1 s to the robot standing on its own estimator (C++ closed
loop, sensor noise on); a trial survives if the robot has not fallen 3 s after
the push (poise.sim's fall criteria). Survival is not monotonic in J: past the
first fall there are isolated impulses that are survived again (where the
push's timing against the controller's contact and hip-strategy switching
happens to work out), so a plain bisection from [0, 40] N·s can land in such a
pocket or stop short of one at random. The scan walks up from `low` in
`step` N·s until the first fall; the bisection then refines between the last
survived and that first fall. The result is the largest impulse below which
every scanned impulse was survived.

Near that boundary survival is chaotic: the sensor noise's seed alone moves
it by a few N·s. The fall is decided within ~0.3 s after the push, by whether
the upper body's rotation, braked before the pelvis tilts too far, leaves the
capture point inside the feet. `max_impulse_over_seeds` repeats
the search once per noise seed and reports the median, with the spread. With
`replicas` (`bench push --replicas 5`), a trial is 5 runs that differ in the
push's start (spread over one push duration) and the noise seed, and the
impulse counts as survived only when 4 of them survive (`quorum`): a single
trajectory per impulse gives thresholds that a neighbouring seed or a few ms
of timing undo.

Compared with the analytic ankle-only bound of the LIPM: the capture point
ξ = x + v/ω stays inside the support polygon iff the velocity gained from the
push satisfies v ≤ ω·d_edge, i.e. J ≤ m·ω·d_edge, with d_edge the distance
from the CoM projection to the polygon edge in the push direction and
ω = √(g / z_com).
"""
from __future__ import annotations

import math

import numpy as np

from ..robots import load_robot
from .stand import run_stand

DIRECTIONS = {"forward": (1.0, 0.0), "backward": (-1.0, 0.0), "left": (0.0, 1.0), "right": (0.0, -1.0)}
PUSH_START, PUSH_DURATION, SETTLE_AFTER = 1.0, 0.1, 3.0
# Replica k's noise seed is seed + k·stride: apart from the neighbouring seeds a --seeds list names.
REPLICA_SEED_STRIDE = 1000


def ankle_only_bound(direction: str, robot="pa45") -> dict:
    """m·ω·d_edge [N·s] for the robot in its nominal stance (feet side by side, soles flat)."""
    r = load_robot(robot)
    bound = r.ankle_only_bound()[direction]
    q = r.quantities
    return {"impulse_Ns": bound, "d_edge_m": bound / (q.mass * q.omega), "omega_per_s": q.omega, "mass_kg": q.mass}


def pelvis_push(direction: str, impulse: float, start: float = PUSH_START):
    """poise.Push of `impulse` [N·s] over PUSH_DURATION from `start` [s] in one of DIRECTIONS."""
    from .. import _core

    ux, uy = DIRECTIONS[direction]
    force = impulse / PUSH_DURATION
    return _core.Push(np.array([ux * force, uy * force, 0.0]), start, PUSH_DURATION)


def push_trial(direction: str, impulse: float, *, start: float = PUSH_START, **stand):
    """The standing run of one trial (StandResult): pushed at `start`, then SETTLE_AFTER seconds.
    stand: run_stand's keywords (robot, sensor_noise, noise_scale, latency_ticks, seed, config,
    momentum_coordination)."""
    return run_stand(start + PUSH_DURATION + SETTLE_AFTER, [pelvis_push(direction, impulse, start)], **stand)


def trial_outcome(direction: str, impulse: float, *, robot="pa45", sensor_noise: bool = True, config=None,
                  momentum_coordination: bool = True, seed: int = 1, **stand) -> dict:
    """One trial: {"survived": not fallen SETTLE_AFTER seconds after the push, plus the push's outcome
    (poise.sim.push_outcome: the indicators' verdicts, the tilt figures)}. stand: push_trial's other keywords."""
    result = push_trial(direction, impulse, robot=robot, sensor_noise=sensor_noise, config=config,
                        momentum_coordination=momentum_coordination, seed=seed, **stand)
    return {"survived": not result.summary["fell"], **result.summary["pushes"][0]}


def survives(direction: str, impulse: float, **trial) -> bool:
    """One trial survived (trial_outcome's keywords)."""
    return trial_outcome(direction, impulse, **trial)["survived"]


def default_quorum(replicas: int) -> int:
    """Replicas that must survive for an impulse to count as survived: 4 of 5, ⌈0.8 n⌉ in general."""
    return math.ceil(0.8 * replicas)


def replica_starts(replicas: int, start: float = PUSH_START) -> list:
    """Each replica's push start [s]: spread over one push duration from `start`, so the push meets the
    controller in another state each time while the push itself stays the same."""
    return [start + k * PUSH_DURATION / replicas for k in range(replicas)]


def survives_replicas(direction: str, impulse: float, *, replicas: int = 5, quorum: int | None = None,
                      start: float = PUSH_START, seed: int = 1, **stand) -> dict:
    """The impulse under the replica rule: replica k pushes at replica_starts()[k] with noise seed
    `seed + k·REPLICA_SEED_STRIDE` (replica 0 is the single trial); survived when at least `quorum` (default_quorum) replicas survive.
    Returns {"survived", "replicas_survived", "replicas", "quorum", "single_survived"}."""
    quorum = default_quorum(replicas) if quorum is None else quorum
    if not 1 <= quorum <= replicas:
        raise ValueError(f"quorum = {quorum}: expected 1 <= quorum <= replicas ({replicas})")
    alive = [survives(direction, impulse, start=t, seed=seed + k * REPLICA_SEED_STRIDE, **stand)
             for k, t in enumerate(replica_starts(replicas, start))]
    return {"survived": sum(alive) >= quorum, "replicas_survived": int(sum(alive)), "replicas": replicas,
            "quorum": quorum, "single_survived": bool(alive[0])}


def scan_bisect(trial, *, low: float, high: float, step: float, tolerance: float) -> tuple:
    """The module docstring's search on trial(impulse) -> survived: a scan up from `low` (must survive) in `step`
    to the first fall (before `high`, which must not be survived), then a bisection to `tolerance` between the
    last survived and that fall. Returns (largest survived, first fall) [N·s]."""
    if not trial(low):
        raise RuntimeError(f"scan start invalid: impulse {low} N·s fell")
    ok_at, fall_at = low, None
    value = low
    while fall_at is None:
        value = min(value + step, high)
        if trial(value):
            ok_at = value
            if value >= high:
                raise RuntimeError(f"scan end invalid: impulse {high} N·s survived (raise --max-impulse)")
        else:
            fall_at = value
    lo, hi = ok_at, fall_at
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if trial(mid) else (lo, mid)
    return lo, hi


def max_impulse(direction: str, *, robot="pa45", low: float = 0.0, high: float = 40.0, step: float = 1.0,
                tolerance: float = 0.25, sensor_noise: bool = True, config=None, momentum_coordination: bool = True,
                seed: int = 1, replicas: int = 1, quorum: int | None = None, **stand) -> dict:
    """Scan up from `low` (must survive) in `step` N·s to the first fall (before `high`, which must not be
    survived), then bisection to `tolerance` N·s between the last survived and that fall.
    config: None (the robot's defaults), a YAML path or a BalanceControllerConfig (as run_stand).
    seed: the sensor noise's (run_stand). replicas > 1: an impulse is survived under the replica rule
    (survives_replicas, `quorum` of `replicas`). stand: run_stand's other keywords (noise_scale, latency_ticks)."""
    if direction not in DIRECTIONS:
        raise ValueError(f"--direction {direction!r}: expected one of {', '.join(DIRECTIONS)}")
    if not 0 <= low < high or tolerance <= 0 or step <= 0:
        raise ValueError(f"scan bounds: expected 0 <= low < high, step > 0 and tolerance > 0, "
                         f"got low {low}, high {high}, step {step}, tolerance {tolerance}")
    if replicas < 1:
        raise ValueError(f"replicas = {replicas}: expected >= 1")
    quorum = default_quorum(replicas) if quorum is None else quorum
    trials = []
    run = dict(robot=robot, sensor_noise=sensor_noise, config=config, momentum_coordination=momentum_coordination,
               **stand)

    def trial(value: float) -> bool:
        if replicas == 1:
            o = trial_outcome(direction, value, seed=seed, **run)
            trials.append({"impulse_Ns": value, "survived": o["survived"],
                           "energy_predicts_fall": o["energy_predicts_fall"],
                           "capture_point_predicts_fall": o["capture_point_predicts_fall"],
                           **{k: o[k] for k in ("tilt_max_deg", "time_on_edge_s") if k in o}})
            return o["survived"]
        r = survives_replicas(direction, value, replicas=replicas, quorum=quorum, seed=seed, **run)
        trials.append({"impulse_Ns": value, "survived": r["survived"], "replicas_survived": r["replicas_survived"]})
        return r["survived"]

    lo, hi = scan_bisect(trial, low=low, high=high, step=step, tolerance=tolerance)
    bound = ankle_only_bound(direction, robot)
    return {"direction": direction, "max_impulse_Ns": lo, "first_fall_Ns": hi, "scan_step_Ns": step,
            "push_duration_s": PUSH_DURATION, "ankle_only_bound_Ns": bound["impulse_Ns"],
            "ratio_to_bound": lo / bound["impulse_Ns"], "d_edge_m": bound["d_edge_m"],
            "momentum_coordination": momentum_coordination, "seed": seed, "replicas": replicas,
            "quorum": quorum if replicas > 1 else 1, "trials": trials}


def max_impulse_over_seeds(direction: str, seeds, *, sensor_noise: bool = True, **search) -> dict:
    """max_impulse once per sensor-noise seed (the same search otherwise): the median of the per-seed results,
    their range, and each seed's search. search: max_impulse's keywords (low, high, step, tolerance, config,
    momentum_coordination)."""
    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds {seeds}: expected at least one seed, no repeats")
    if len(seeds) > 1 and not sensor_noise:
        raise ValueError(f"seeds {seeds} without sensor noise: the seed only draws the noise, every run would be "
                         f"the same (one seed, or noise on)")
    runs = [max_impulse(direction, sensor_noise=sensor_noise, seed=s, **search) for s in seeds]
    values = np.array([r["max_impulse_Ns"] for r in runs])
    median = float(np.median(values))
    first = runs[0]
    return {"direction": direction, "max_impulse_Ns": median, "max_impulse_min_Ns": float(values.min()),
            "max_impulse_max_Ns": float(values.max()), "seeds": seeds,
            "per_seed": [{"seed": r["seed"], "max_impulse_Ns": r["max_impulse_Ns"], "first_fall_Ns": r["first_fall_Ns"],
                          "trials": r["trials"]} for r in runs],
            "scan_step_Ns": first["scan_step_Ns"], "push_duration_s": PUSH_DURATION,
            "ankle_only_bound_Ns": first["ankle_only_bound_Ns"],
            "ratio_to_bound": median / first["ankle_only_bound_Ns"],
            "ratio_to_bound_min": float(values.min()) / first["ankle_only_bound_Ns"],
            "ratio_to_bound_max": float(values.max()) / first["ankle_only_bound_Ns"],
            "d_edge_m": first["d_edge_m"], "momentum_coordination": first["momentum_coordination"]}
