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

controller.tick_paced — the same tick paced as poise_rt paces it: one tick per
controller period of the wall clock (absolute deadlines, the thread asleep in
between; SCHED_FIFO where permitted), beside the back-to-back figure measured in
the same call (hot_*, ratio_*): what waiting between ticks costs the tick when
nothing else differs (its working set is no longer in the caches).

embedded_motion.tick — the whole BalanceController tick of pa45-position (position servos) standing in
MuJoCo with the kinematic controller (controller.embedded_motion: the CoM Jacobian with embedded motion),
beside the same robot's tick with the torque WBC through the admittance, measured in the same call on the
same stand (ratio_*), each with its last stage's median (embedded_motion_stage_*, wbc_stage_*). The
estimator, dynamics update and indicators are the same code on both sides; what differs is the last stage
(the 6 × n damped solve of the embedded-motion Jacobian, against the WBC's QP and the admittance).

gmc.solve — one Global Motion Control solve (poise_gmc: the support base of both soles' corners with its area
matrix, the GMC PD law, the minimum of V_GS + V_SB on the 6-D forcing space) on pa45 standing, with wbc.tick's
random CoM acceleration demand as the PD law's ṗ_tar, beside wbc.tick timed in the same call (ratio_*). The
difference that remains: the GMC solve has 6 unknowns and no joint space, no torque, friction or CoP limits;
the WBC's QP solves the joint accelerations, torques and contact wrenches under them. It is what the GMC
adds to a tick that keeps the WBC for the joint space.

wbc.jerk_tick — the same stand and random CoM demand as wbc.tick, solved by the jerk-level solve
(wbc.solver: jerk; gmc::JerkLevelSolver, "Global Motion Control and Support Base Planning" §III-C) beside
ProxQP timed in the same call (qp_*, ratio_*). Both sides assemble the same reduced problem (tasks,
elimination, limit rows: the assemble phase is shared code); what differs is the solve: ProxQP's
active-set-free interior iterations with hard limits against a few Newton passes of one n × n LDLT each with
the limits as penalties, which hold only to within the penalty (limit_violation_max_*, in the row's units).

wbc.tick_talos, controller.tick_talos — the same for PAL's TALOS (example-robot-data, through `poise robot
init`, serial ankles), the largest test robot.
"""
from __future__ import annotations

import contextlib
import os

import numpy as np

import timing

SAMPLES = 3000


def _robot(name: str):
    """A built-in robot, or `talos`: PAL's TALOS from example-robot-data through `poise robot init` (the largest of
    the test robots), written to a temporary folder."""
    import poise

    if name != "talos":
        return poise.load_robot(name)
    import pathlib
    import tempfile

    import cmeel
    from poise.robots.init import init_robot

    urdf = (pathlib.Path(cmeel.__file__).parents[1] / "cmeel.prefix" / "share" / "example-robot-data" / "robots" /
            "talos_data" / "robots" / "talos_reduced.urdf")
    folder = pathlib.Path(tempfile.mkdtemp(prefix="poise_talos_"))
    return poise.load_robot(init_robot(urdf, folder, name="talos")["path"])


def _stance(desc):
    model = desc.control_model()
    q = model.neutral_configuration()
    q[2] = desc.root_height
    q[7:] = desc.stance()
    return q


def _ankle_jacobians(desc):
    import poise

    out = []
    for s in ("left", "right"):
        if desc.ankle_kinds[s] == "parallel":
            a = poise.ParallelAnkle(desc.ankle_geometry(s))
            out.append(a.jacobian(a.inverse(np.zeros(2)), np.zeros(2)))
        else:
            out.append(np.eye(2))
    return out


def _wbc_problem(robot: str):
    """(robot, control model, stance q, ankle Jacobians, WbcConfig) of wbc.tick's standing problem."""
    desc = _robot(robot)
    return desc, desc.control_model(), _stance(desc), _ankle_jacobians(desc), desc.wbc_config()


def _wbc_tick(robot: str = "pa45") -> dict:
    import poise
    import poise._bench

    desc, model, q, jac, config = _wbc_problem(robot)
    wbc = poise.WholeBodyQp(model, config)
    phases = poise._bench.time_wbc_tick(model, config, q, jac, SAMPLES, 1, True)
    out = timing.summarize_us(phases["total"])
    for name in ("assemble", "qp_update", "qp_solve"):
        out[f"{name}_median_us"] = round(float(np.median(phases[name])), 2)
    out.update({"robot": desc.name, "mass_kg": round(desc.mass, 2), "nv": model.nv,
                "qp_variables": int(phases["qp_variables"]), "qp_equalities": 0,
                "full_space_variables": wbc.num_variables, "eliminated_equalities": 18,
                "qp_inequalities": wbc.num_inequalities, "goal_median_us": 40.0, "goal_p99_us": 100.0})
    return out


def _wbc_jerk_tick(robot: str = "pa45") -> dict:
    """wbc.tick's problem solved by the jerk-level solve, beside ProxQP in the same call."""
    import poise
    import poise._bench

    desc, model, q, jac, config = _wbc_problem(robot)
    jerk_config = desc.wbc_config()
    jerk_config.solver = poise.WbcSolver.jerk
    jerk = poise._bench.time_wbc_tick(model, jerk_config, q, jac, SAMPLES, 1, True)
    qp = poise._bench.time_wbc_tick(model, config, q, jac, SAMPLES, 1, True)
    out = timing.summarize_us(jerk["total"])
    peer = timing.summarize_us(qp["total"])
    out.update({"robot": desc.name, "solve_median_us": round(float(np.median(jerk["qp_solve"])), 2),
                "assemble_median_us": round(float(np.median(jerk["assemble"])), 2),
                "passes_median": float(np.median(jerk["iterations"])), "passes_max": int(np.max(jerk["iterations"])),
                "max_passes": int(jerk_config.jerk.max_passes),
                "limit_violation_max_median": float(np.median(jerk["limit_violation"])),
                "limit_violation_max_max": float(np.max(jerk["limit_violation"])),
                "qp_median_us": peer["median_us"], "qp_p99_us": peer["p99_us"],
                "qp_solve_median_us": round(float(np.median(qp["qp_solve"]) + np.median(qp["qp_update"])), 2),
                "ratio_median": round(out["median_us"] / peer["median_us"], 3),
                "ratio_p99": round(out["p99_us"] / peer["p99_us"], 3), "samples": SAMPLES})
    return out


def _stand(desc, embedded_motion: bool = False):
    """(closed loop, its log, the controller's dt) of a noise-free stand of `desc` in MuJoCo (embedded_motion:
    the kinematic controller instead of the WBC)."""
    import poise
    from poise.sim.stand import controller_config, make_robot

    sim_robot, _ = make_robot(desc, sensor_noise=False)
    config, _ = controller_config(desc, sim_robot, embedded_motion=embedded_motion)
    controller = poise.BalanceController(desc.control_model(), config)
    return desc.closed_loop(sim_robot, controller), poise.ClosedLoopLog(), float(config.dt)


def _controller_tick(robot: str = "pa45") -> dict:
    """BalanceController.update — the whole tick (ankle FK, EKF, dynamics, WBC,
    actuator map) — timed in C++ inside a 2 s closed-loop stand in MuJoCo."""
    desc = _robot(robot)
    sim, log, _ = _stand(desc)
    summary = sim.run(2.0, [], log)
    out = timing.summarize_us(log.tick_us[: log.size])
    out.update({"robot": desc.name, "mass_kg": round(desc.mass, 2), "nv": desc.control_model().nv,
                "fell": bool(summary.fell), "closed_loop_realtime_factor": round(summary.realtime_factor, 2),
                "goal_median_us": 100.0})
    return out


def _embedded_motion_tick(robot: str = "pa45-position") -> dict:
    """BalanceController.update with the embedded-motion controller against the WBC + admittance, same robot,
    same 2 s noise-free stand, one call."""
    import poise

    desc = _robot(robot)
    out = {"robot": desc.name}
    for key, embedded in (("embedded_motion", True), ("wbc", False)):
        sim, log, _ = _stand(desc, embedded_motion=embedded)
        summary = sim.run(2.0, [], log)
        a = poise._core.closed_loop_log_arrays(log)
        tick = timing.summarize_us(a["tick_us"])
        out.update({f"{key}_median_us": tick["median_us"], f"{key}_p99_us": tick["p99_us"],
                    f"{key}_stage_median_us": round(float(np.median(a["stage_us_wbc"])), 4),
                    f"{key}_fell": bool(summary.fell)})
    out["n"] = tick["n"]
    out["ratio_median"] = round(out["embedded_motion_median_us"] / out["wbc_median_us"], 3)
    out["ratio_p99"] = round(out["embedded_motion_p99_us"] / out["wbc_p99_us"], 3)
    return out


@contextlib.contextmanager
def _sched_fifo():
    """This thread under SCHED_FIFO 70 (below poise_rt's default 80) where permitted; yields whether it is."""
    before = os.sched_getscheduler(0), os.sched_getparam(0)
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(70))
        fifo = True
    except (PermissionError, OSError):
        fifo = False
    try:
        yield fifo
    finally:
        if fifo:
            os.sched_setscheduler(0, *before)


def _controller_tick_paced(robot: str = "pa45") -> dict:
    """controller.tick with one tick per period of the wall clock (poise._bench.run_closed_loop_paced), and the
    back-to-back figure of the same call."""
    import poise._bench

    hot = _controller_tick(robot)
    desc = _robot(robot)
    sim, log, dt = _stand(desc)
    sim.begin(2.0, [], log)
    with _sched_fifo() as fifo:
        poise._bench.run_closed_loop_paced(sim, 2.0, dt)
    out = timing.summarize_us(log.tick_us[: log.size])
    out.update({"robot": desc.name, "period_s": dt, "sched_fifo": fifo, "fell": bool(sim.fell),
                "hot_median_us": hot["median_us"], "hot_p99_us": hot["p99_us"],
                "ratio_median": round(out["median_us"] / hot["median_us"], 3),
                "ratio_p99": round(out["p99_us"] / hot["p99_us"], 3)})
    return out


WALK_SPEED, WALK_SECONDS, WALK_START = 0.48, 10.0, 0.5  # [m/s], [s], [s]: the walking peers' walk


def _controller_walk_tick(robot: str = "pa45", paced: bool = False) -> dict:
    """BalanceController.update while walking in-process (poise.sim.walk.run_walk, sensor noise on, seed 1) at
    WALK_SPEED: the ticks from 1 s after the start command on. paced: each MPC period of the closed loop run one
    tick per period of the wall clock under SCHED_FIFO where permitted (as controller.tick_paced)."""
    import poise._bench
    from poise.sim.walk import run_walk

    desc = _robot(robot)
    dt = float(desc.balance_controller_config().dt)

    def paced_advance(sim, seconds):
        poise._bench.run_closed_loop_paced(sim, seconds, dt)

    with _sched_fifo() if paced else contextlib.nullcontext(False) as fifo:
        r = run_walk(WALK_SPEED, WALK_SECONDS, robot=desc, start_at=WALK_START,
                     advance=paced_advance if paced else None)
    a = poise._core.closed_loop_log_arrays(r.log)
    walking = a["time"] >= WALK_START + 1.0
    out = timing.summarize_us(a["tick_us"][walking])
    out.update({"robot": desc.name, "speed_cmd_mps": WALK_SPEED, "paced": paced, "sched_fifo": bool(fifo),
                "fell": bool(r.summary["fell"])})
    return out


def _gmc_solve(robot: str = "pa45") -> dict:
    """One GMC solve (support base, PD law, the potentials' minimum) beside wbc.tick, same run, same stand and
    the same random CoM acceleration demand."""
    import pinocchio as pin

    import poise
    import poise._bench

    desc = _robot(robot)
    model = desc.control_model()
    q = _stance(desc)
    config = desc.wbc_config()
    pm, pd, q_pin = desc.pinocchio_at_stance()
    pin.ccrba(pm, pd, q_pin, np.zeros(pm.nv))
    inertia = np.array(pd.Ig.inertia)  # about the CM, world axes (the base is level at the stance)
    gmc = poise._bench.time_gmc_solve(model, config, q, inertia, SAMPLES, 1)
    wbc = poise._bench.time_wbc_tick(model, config, q, _ankle_jacobians(desc), SAMPLES, 1, True)
    out = timing.summarize_us(gmc["total"])
    peer = timing.summarize_us(wbc["total"])
    out.update({"robot": desc.name, "iterations_median": float(np.median(gmc["iterations"])),
                "iterations_max": int(np.max(gmc["iterations"])), "converged": int(gmc["converged"]),
                "samples": SAMPLES, "wbc_median_us": peer["median_us"], "wbc_p99_us": peer["p99_us"],
                "ratio_median": round(out["median_us"] / peer["median_us"], 3),
                "ratio_p99": round(out["p99_us"] / peer["p99_us"], 3)})
    return out


FIGURES = {"wbc.tick": _wbc_tick, "wbc.jerk_tick": _wbc_jerk_tick, "gmc.solve": _gmc_solve, "controller.tick": _controller_tick, "controller.tick_paced": _controller_tick_paced,
           "controller.walk_tick": _controller_walk_tick,
           "controller.walk_tick_paced": lambda: _controller_walk_tick(paced=True),
           "embedded_motion.tick": _embedded_motion_tick,
           "wbc.tick_talos": lambda: _wbc_tick("talos"), "controller.tick_talos": lambda: _controller_tick("talos")}
