"""Control figures.

wbc.tick — one WholeBodyQp.solve (QP assembly + ProxQP dense solve, warm
started) for pa45 standing in double support, the CoM acceleration demand
varying randomly from tick to tick as under pushes. Timed in C++. Goal (issue
3): median ≤ 40 µs, p99 ≤ 100 µs. The QP ProxQP sees has the equalities
eliminated (nv − 6 variables, no equality rows); the phase medians
(assemble = cost, constraints and elimination; qp_update; qp_solve) come from
WholeBodyQp's own per-tick timings. The TSID side-by-side figure on the same
problem is wbc.tsid_peer (bench/figures_tsid.py; TSID builds from source,
bench only).

controller.tick — the whole BalanceController tick inside a closed-loop stand
(goal: median ≤ 100 µs), with the closed loop's real-time factor.
"""
from __future__ import annotations

import numpy as np

import timing

SAMPLES = 3000


def _wbc_tick() -> dict:
    import poise

    desc = poise.robots.pa45()
    model = desc.control_model()
    q = model.neutral_configuration()
    q[2] = desc.root_height
    jac = [poise.ParallelAnkle(desc.ankle_geometry(s)).jacobian(np.zeros(2), np.zeros(2)) for s in ("left", "right")]
    wbc = poise.WholeBodyQp(model, desc.wbc_config())
    phases = poise._core.bench.time_wbc_tick(model, desc.wbc_config(), q, jac, SAMPLES, 1, True)
    out = timing.summarize_us(phases["total"])
    for name in ("assemble", "qp_update", "qp_solve"):
        out[f"{name}_median_us"] = round(float(np.median(phases[name])), 2)
    out.update({"robot": "pa45", "nv": model.nv, "qp_variables": int(phases["qp_variables"]),
                "qp_equalities": 0, "full_space_variables": wbc.num_variables, "eliminated_equalities": 18,
                "qp_inequalities": wbc.num_inequalities, "goal_median_us": 40.0, "goal_p99_us": 100.0})
    return out


def _controller_tick() -> dict:
    """BalanceController.update — the whole tick (ankle FK, EKF, dynamics, WBC,
    actuator map) — timed in C++ inside a 2 s closed-loop stand in MuJoCo."""
    import poise

    desc = poise.robots.pa45()
    robot = poise.MujocoRobot(poise.MujocoRobotOptions(xml=desc.mjcf()))
    controller = poise.BalanceController(desc.control_model(), desc.balance_controller_config(robot.actuator_names))
    log = poise.ClosedLoopLog()
    summary = desc.closed_loop(robot, controller).run(2.0, [], log)
    out = timing.summarize_us(log.tick_us[: log.size])
    out.update({"robot": "pa45", "closed_loop_realtime_factor": round(summary.realtime_factor, 2),
                "goal_median_us": 100.0})
    return out


FIGURES = {"wbc.tick": _wbc_tick, "controller.tick": _controller_tick}
