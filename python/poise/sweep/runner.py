"""One run of a sweep → one row: the run's parameters, the figures of its summary, fell or not.

`run_one(task)` is what a backend's worker calls; it reuses the commands' own functions (poise.sim.stand's
run_stand, poise.sim.walk's run_walk, poise.sim.push's trials and search) on the robot perturbation.robot_for
gives it. A Python exception is the backend's to record (backends.error_row); a crash or a hang kills the worker,
which the backend records too.
"""
from __future__ import annotations

import math
import pathlib
import time
from dataclasses import dataclass

import numpy as np

from .perturbation import Perturbation, robot_for
from .spec import SweepSpec

#: summary keys that echo a run's inputs rather than measure it (the row has the parameters already)
ECHOES = {"robot", "robot_file", "config", "fall_criteria", "sensor_noise", "noise_scale", "latency_ticks",
          "momentum_coordination", "angular_momentum_weight", "duration_s", "pushes", "command", "outputs", "command_limits",
          "reachable_command", "walking_weight_scales", "walking_com_gain_scales", "swing_landing",
          "arm_swing_rad_per_m", "steady_window_s"}
#: unit suffixes of summary keys: a list's axis goes before them (zmp_err_max_mm [x, y] → zmp_err_max_x_mm)
UNITS = ("mm", "m", "mps", "s", "deg", "Nm", "N", "J", "us", "Ns", "radps", "rad")
AXES = "xyz"


@dataclass(frozen=True)
class Task:
    """What a worker needs for one run: the spec, the run's index and parameters, the sweep's folder."""
    spec: SweepSpec
    run_id: int
    params: dict
    out: str


def run_one(task: Task) -> dict:
    """The row of one run (status "ok"); exceptions propagate to the backend."""
    spec, p = task.spec, task.params
    started = time.time()
    t0 = time.perf_counter()
    robot = robot_for(spec.robot, perturbation_of(spec, p), pathlib.Path(task.out) / "robots")
    if spec.scenario == "rt_pair":
        figures = _rt_pair(spec, p, robot, task)
        return {"run_id": task.run_id, "status": "ok", "error": None, "started_at": started,
                "wall_s": time.perf_counter() - t0, "robot_file": str(robot.path), **p, **figures}
    stand = dict(robot=robot, sensor_noise=p["noise_scale"] > 0, noise_scale=p["noise_scale"],
                 latency_ticks=int(round(1e-3 * p["latency_ms"] / robot.sim_timestep)), config=spec.config,
                 momentum_coordination=p["momentum_coordination"],
                 angular_momentum_weight_scale=p["angular_momentum_weight_scale"])
    if p.get("strategy", "configured") != "configured":
        stand["strategy"] = p["strategy"]
    figures = SCENARIO_RUNS[spec.scenario](spec, p, stand)
    return {"run_id": task.run_id, "status": "ok", "error": None, "started_at": started,
            "wall_s": time.perf_counter() - t0, "robot_file": str(robot.path), **p, **figures}


def perturbation_of(spec: SweepSpec, p: dict) -> Perturbation:
    return Perturbation(mass_scale=p["mass_scale"], com_offset=(p["com_offset_x"], p["com_offset_y"], p["com_offset_z"]),
                        inertia_scale=p["inertia_scale"], friction=p["friction"],
                        torque_limit_scale=p["torque_limit_scale"], links=spec.links)


def _stand(spec: SweepSpec, p: dict, stand: dict) -> dict:
    from ..sim.stand import run_stand

    return summary_figures(run_stand(spec.duration, [], seed=p["noise_seed"], **stand).summary)


def _push(spec: SweepSpec, p: dict, stand: dict) -> dict:
    """Replica k pushes at push.replica_starts()[k] with noise seed noise_seed + k·push.REPLICA_SEED_STRIDE (as
    bench push's replicas); the figures are replica 0's (the single run), `fell` is the replica rule's."""
    from ..sim import push
    from ..sim.stand import run_stand

    duration = spec.duration_of(p)
    fell = []
    figures = {}
    for k, start in enumerate(push.replica_starts(spec.replicas, p["push_time"])):
        pelvis = push.pelvis_push(p["push_direction"], p["push_impulse"], start)
        summary = run_stand(duration + start - p["push_time"], [pelvis],
                            seed=p["noise_seed"] + k * push.REPLICA_SEED_STRIDE, **stand).summary
        fell.append(summary["fell"])
        if k == 0:
            figures = summary_figures(summary)
    survived = len(fell) - sum(fell)
    figures.update({"fell_single": fell[0], "replicas_survived": survived, "fell": survived < spec.quorum})
    return figures


def _push_limit(spec: SweepSpec, p: dict, stand: dict) -> dict:
    from ..sim import push

    r = push.max_impulse(p["push_direction"], seed=p["noise_seed"], replicas=spec.replicas, quorum=spec.quorum,
                         **spec.search, **stand)
    return {"max_impulse_Ns": r["max_impulse_Ns"], "first_fall_Ns": r["first_fall_Ns"],
            "ankle_only_bound_Ns": r["ankle_only_bound_Ns"], "ratio_to_bound": r["ratio_to_bound"],
            "trials": len(r["trials"])}


def _walk(spec: SweepSpec, p: dict, stand: dict) -> dict:
    from ..sim import push
    from ..sim.walk import run_walk

    pushes = [push.pelvis_push(p["push_direction"], p["push_impulse"], p["push_time"])] if p["push_impulse"] else []
    result = run_walk(p["speed"], spec.duration, pushes=pushes, seed=p["noise_seed"], **stand)
    figures = summary_figures(result.summary)
    if pushes:
        figures.update(push_gait_phase(result.log, p["push_time"]))
    return figures


def push_gait_phase(log, push_time: float) -> dict:
    """Where in the gait a walking push started, measured from the run's log: the GaitPhase code at the push
    (push_gait_phase: 0 standing … 4 stopping) and push_step_fraction, the time since the last lift-off over
    that step's length (lift-off to the next lift-off) — 0 at lift-off, the single-support share at
    touchdown, up to 1 (NaN outside a step: before the first lift-off or after the last)."""
    from .. import _core

    a = _core.closed_loop_log_arrays(log)
    t, phase = a["time"], a["gait"][0].astype(int)
    single = int(_core.GaitPhase.single_support.value)
    liftoffs = t[1:][(phase[1:] == single) & (phase[:-1] != single)]
    k = min(int(np.searchsorted(t, push_time)), t.size - 1)
    before, after = liftoffs[liftoffs <= push_time], liftoffs[liftoffs > push_time]
    fraction = ((push_time - before[-1]) / (after[0] - before[-1]) if before.size and after.size else math.nan)
    return {"push_gait_phase": int(phase[k]), "push_step_fraction": float(fraction)}


#: rt_pair runs use 10 UDP ports each on 127.0.0.1 from here, by run id (runs in flight never share them)
RT_PORT_BASE, RT_PORT_SLOTS = 48000, 1500


def _rt_pair(spec: SweepSpec, p: dict, robot, task: Task) -> dict:
    """poise.rt.pair's lockstep pair on the perturbed robot (its control model the base's): the row has the
    pair's verdict (fell: it did not stay up under poise_rt, or fell while walking), poise_rt's faults,
    overruns and compute time, the bus counters, and the walk's figures when it walked."""
    from ..rt import write_rt_config
    from ..rt.pair import run_pair
    from ..sim import push

    folder = pathlib.Path(task.out) / "rt_pairs" / f"run_{task.run_id}"
    port = RT_PORT_BASE + 10 * (task.run_id % RT_PORT_SLOTS)
    cfg = write_rt_config(folder / "cfg", robot=str(robot.path), bus=p["bus"], port=port, lockstep=True,
                          log=str(folder / "rt.log"), momentum_coordination=p["momentum_coordination"])
    vr_args = ["--loss", repr(p["frame_loss"]), "--seed", str(p["noise_seed"])]
    if p["push_impulse"]:
        ux, uy = push.DIRECTIONS[p["push_direction"]]
        force = p["push_impulse"] / push.PUSH_DURATION
        vr_args += ["--push", f"{ux * force!r},{uy * force!r},{p['push_time']!r},{push.PUSH_DURATION!r}"]
    walk = p["speed"] if p["speed"] else None
    r = run_pair(cfg, spec.duration, folder / "pair", vr_args=vr_args, walk=walk, timeout=spec.timeout)
    rt = r["rt"]
    w = r["walking"] or {}
    fell = not r["stood"] or bool(w.get("fell_while_walking"))
    figures = {"fell": fell, "stood": r["stood"], "balanced_s": r["balanced_s"], "rt_faults": len(rt["faults"]),
               "rt_fault_names": ",".join(sorted(rt["faults"])), "rt_returncode": r["rt_returncode"]}
    figures.update(summary_figures({"overruns": rt.get("overruns"), "compute_us": rt["timing_us"]["compute"],
                                    "rt": rt["counters"], "bus": rt["bus_counters"], "walked": w.get("walked"),
                                    "walk_speed_mps": w.get("speed_mps"), "zmp_err_max_mm": w.get("zmp_err_max_mm"),
                                    "zmp_err_rms_mm": w.get("zmp_err_rms_mm")}))
    return figures


SCENARIO_RUNS = {"stand": _stand, "push": _push, "push_limit": _push_limit, "walk": _walk}


def summary_figures(summary: dict) -> dict:
    """The summary's figures as flat columns: numbers, flags and fall_reason; a list of 2–3 numbers by axis
    (zmp_err_max_mm → zmp_err_max_x_mm, _y_mm); a mapping of numbers by key (tick_us → tick_us_median, _p99).
    Echoes of the inputs (ECHOES) and deeper structure are left out."""
    out = {}
    for key, v in summary.items():
        if key in ECHOES:
            continue
        if isinstance(v, (bool, int, float)) or v is None:
            out[key] = _number(v)
        elif key == "fall_reason":
            out[key] = str(v)
        elif isinstance(v, list) and 2 <= len(v) <= 3 and all(_is_number(x) for x in v):
            out.update({_with_axis(key, AXES[i]): _number(x) for i, x in enumerate(v)})
        elif isinstance(v, dict) and v and all(_is_number(x) for x in v.values()):
            out.update({f"{key}_{k}": _number(x) for k, x in v.items()})
    return out


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _number(v):
    """Floats as floats (NaN for a non-finite figure, so a Parquet column keeps one type), flags as flags."""
    if isinstance(v, bool) or v is None:
        return v
    return float(v) if math.isfinite(v) else math.nan


def _with_axis(key: str, axis: str) -> str:
    head, _, unit = key.rpartition("_")
    return f"{head}_{axis}_{unit}" if head and unit in UNITS else f"{key}_{axis}"
