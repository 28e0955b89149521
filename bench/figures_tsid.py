"""TSID side-by-side figure for the whole-body QP.

wbc.tsid_peer — the wbc.tick problem (pa45 standing in double support, the CoM
acceleration demand varying randomly from tick to tick, N(0, 0.3 m/s²) on x and
y as in cpp/bindings/bench_control.cpp) solved by poise's WholeBodyQp (ProxQP,
eliminated equalities, timed in C++) and by TSID (`tsid` on PyPI:
InverseDynamicsFormulationAccForce + SolverHQuadProgFast, i.e. eiquadprog), on
the same URDF and state, in the same run. Reports both medians / p99 and
ratio_poise_over_tsid = poise median / TSID median, plus the difference of the
two solutions (τ, v̇, contact wrenches) at the nominal stance and at one pushed
demand.

The TSID problem, term by term against WholeBodyQp (whole_body_qp.hpp):
  * model: pin.buildModelFromXML(pa45().urdf(), JointModelFreeFlyer) + the
    same armature (TSID rotor_inertias, gear ratio 1: added to M's diagonal);
  * CoM task (w_com, kp_com, kd_com): two TaskComEquality masked to the
    horizontal rows (w_com) and the vertical row (com_height_weight_ratio ·
    w_com), as poise weights them;
  * torso orientation: TaskSE3Equality on "torso", mask [0 0 0 1 1 1] (w_torso);
  * angular momentum: TaskAMEquality, l̇_ref = 0 (w_angular_momentum);
  * posture: TaskJointPosture, reference = joint zeros (w_posture);
  * regularization ½ w_accel_reg ‖v̇‖²: on the joints folded exactly into the
    posture task (weight w_posture + w_accel_reg, gains × w_posture/(w_posture
    + w_accel_reg)), on the base a TaskSE3Equality on the root frame with
    zero gains (local frame: its Jacobian is the identity on v_base);
  * contacts: Contact6d on left_sole/right_sole, priority 0 (J v̇ + J̇ v = 0),
    the sole rectangle shrunk by cop_margin as its 4 points, μ = friction,
    f_min/f_max on the total normal force; force regularization w_force_reg on
    the 6-D wrench (weight vector ones);
  * torque bounds: TaskActuationBounds, a box at the URDF effort limits;
  * joint limits: TaskJointBounds with dt = limit_horizon, velocity bounds
    ±v_max (so (±v_max − v)/T as in poise) and acceleration bounds = poise's
    position term 2 (q_lim − q − v T)/T² clipped to ±max_joint_acceleration,
    evaluated once at the (fixed) standing state.
What differs (reported in `differences`): TSID's friction pyramid is per
corner point (4 × 4 rows on 12 point forces) instead of one pyramid + CoP +
yaw-torque rows on the wrench; no knee-guard or ankle-motor rows (the ankle
torque limit is a box on the serial-equivalent joints, not poise's motor-space
parallelogram); TSID keeps all equalities (v̇ and 24 point forces, dense
eiquadprog), poise eliminates them (nv − 6 variables).

Timing: poise's numbers are C++ loops (poise._bench.time_wbc_tick): the QP
alone as wbc.tick, and with FloatingBaseDynamics.update inside the loop (the
same work as TSID's computeProblemData + solve: ratio_poise_with_dynamics_over_tsid).
TSID's is a Python loop over its Python binding
(sample.second_derivative(a) → setReference → computeProblemData → solve), so
it includes the Python→C++ call overhead of those calls per tick (measured
and reported: python_call_us, the time of one trivial TSID getter call).

TSID is a bench peer only (never a runtime or test dependency): without it
the figure returns {"skipped": ...}. It has no wheel for every Python and
builds from source against the installed `pin` (see third_party_notes.md).
"""
from __future__ import annotations

import time

import numpy as np

import timing

SAMPLES = 3000


def _version(dist: str) -> str:
    from importlib import metadata
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "?"


SKIP = "tsid not installed (bench only: pip install tsid, builds from source ~5 min)"


def _poise_problem():
    import poise

    desc = poise.robots.pa45()
    model = desc.control_model()
    config = desc.wbc_config()
    q = model.neutral_configuration()
    q[2] = desc.root_height
    jac = [poise.ParallelAnkle(desc.ankle_geometry(s)).jacobian(np.zeros(2), np.zeros(2)) for s in ("left", "right")]
    return poise, desc, model, config, q, jac


def _poise_solution(poise, model, config, q, jac, a_com):
    v = np.zeros(model.nv)
    dyn = poise.FloatingBaseDynamics(model)
    dyn.update(q, v)
    wbc = poise.WholeBodyQp(model, config)
    ref = poise.WbcReferences()
    ref.q_posture = np.zeros(model.num_joints)
    ref.p_com = dyn.com_position()
    ref.a_com = np.asarray(a_com, dtype=float)
    out = poise.WbcOutput()
    for _ in range(30):  # warm-started to convergence, as in the loop
        status = wbc.solve(dyn, q, v, ref, jac, out)
    return {"status": str(status), "tau": np.array(out.tau), "v_dot": np.array(out.v_dot),
            "wrench": [np.array(w) for w in out.wrench], "wbc": wbc, "dyn": dyn}


class _TsidProblem:
    """The WholeBodyQp double-support problem written in TSID."""

    def __init__(self, tsid, pin, desc, model, config, q, wbc):
        c = config
        pmodel = pin.buildModelFromXML(desc.urdf(), pin.JointModelFreeFlyer())
        self.robot = robot = tsid.RobotWrapper(pmodel, tsid.RootJointType.FLOATING_BASE_SYSTEM, False)
        names = [pmodel.names[i] for i in range(2, pmodel.njoints)]
        if names != list(model.joint_names):
            raise RuntimeError(f"joint order differs between poise and TSID: {names} vs {model.joint_names}")
        nj = robot.na
        robot.set_rotor_inertias(np.asarray(model.joint_armature, dtype=float))
        robot.set_gear_ratios(np.ones(nj))
        self.q = np.asarray(q, dtype=float).copy()
        self.v = np.zeros(robot.nv)
        self.form = form = tsid.InverseDynamicsFormulationAccForce("poise-peer", robot, False)
        form.computeProblemData(0.0, self.q, self.v)
        data = form.data()

        # contacts: 4 corner points of the sole rectangle shrunk by the CoP margin
        m = c.cop_margin
        toe, heel, hw = c.sole.toe - m, c.sole.heel - m, c.sole.half_width - m
        self.points = np.array([[toe, toe, -heel, -heel], [hw, -hw, hw, -hw], [0.0, 0.0, 0.0, 0.0]])
        self.contacts = []
        for frame in desc.contact_frames:
            contact = tsid.Contact6d(f"contact_{frame}", robot, frame, self.points, np.array([0.0, 0.0, 1.0]),
                                     c.friction, c.min_normal_force, c.max_normal_force)
            contact.setKp(np.zeros(6))
            contact.setKd(np.zeros(6))
            contact.setRegularizationTaskWeightVector(np.ones(6))
            contact.setReference(robot.framePosition(data, pmodel.getFrameId(frame)))
            form.addRigidContact(contact, c.w_force_reg, 1.0, 0)
            self.contacts.append(contact)

        # CoM: poise weights the horizontal rows w_com and the vertical row com_height_weight_ratio · w_com,
        # so TSID gets two masked CoM tasks (one task when the ratio is 1)
        self.com_sample = tsid.TrajectorySample(3)
        self.com_sample.value(np.array(robot.com(data)))
        self.com_sample.derivative(np.zeros(3))
        self.com_sample.second_derivative(np.zeros(3))
        ratio = float(c.com_height_weight_ratio)
        self.com_rows_weighted_apart = ratio != 1.0 and hasattr(tsid.TaskComEquality, "setMask")
        masks = ([(np.array([1.0, 1.0, 0.0]), c.w_com), (np.array([0.0, 0.0, 1.0]), ratio * c.w_com)]
                 if self.com_rows_weighted_apart else [(None, c.w_com)])
        self.com_tasks = []
        for i, (mask, weight) in enumerate(masks):
            task = tsid.TaskComEquality(f"com{i}", robot)
            task.setKp(c.kp_com * np.ones(3))
            task.setKd(c.kd_com * np.ones(3))
            if mask is not None:
                task.setMask(mask)
            task.setReference(self.com_sample)
            form.addMotionTask(task, weight, 1, 0.0)
            self.com_tasks.append(task)

        # torso orientation (angular part only), reference R = identity as poise's default
        torso = tsid.TaskSE3Equality("torso", robot, c.torso_frame)
        torso.setKp(c.kp_torso * np.ones(6))
        torso.setKd(c.kd_torso * np.ones(6))
        torso.setMask(np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]))
        H = robot.framePosition(data, pmodel.getFrameId(c.torso_frame))
        torso_ref = pin.SE3(np.eye(3), np.array(H.translation))
        torso.setReference(tsid.TrajectorySE3Constant("torso_ref", torso_ref).computeNext())
        form.addMotionTask(torso, c.w_torso, 1, 0.0)

        # centroidal angular momentum rate, l̇_ref = 0
        self.has_am_task = hasattr(tsid, "TaskAMEquality") and c.w_angular_momentum > 0.0
        if self.has_am_task:
            am = tsid.TaskAMEquality("angular_momentum", robot)
            am.setKp(np.zeros(3))
            am.setKd(np.zeros(3))
            am_ref = tsid.TrajectorySample(3)
            am.setReference(am_ref)
            form.addMotionTask(am, c.w_angular_momentum, 1, 0.0)

        # posture + joint part of the v̇ regularization (exact: one quadratic per joint)
        wp, wr = c.w_posture, c.w_accel_reg
        posture = tsid.TaskJointPosture("posture", robot)
        s = wp / (wp + wr)
        posture.setKp(s * c.kp_posture * np.ones(nj))
        posture.setKd(s * c.kd_posture * np.ones(nj))
        posture.setReference(tsid.TrajectoryEuclidianConstant("posture_ref", np.zeros(nj)).computeNext())
        form.addMotionTask(posture, wp + wr, 1, 0.0)
        # base part of the v̇ regularization: root frame, zero gains, local frame (J = [I 0])
        root = pmodel.names[1]  # the free-flyer joint's frame
        base = tsid.TaskSE3Equality("base_reg", robot, root)
        base.setKp(np.zeros(6))
        base.setKd(np.zeros(6))
        base.setReference(tsid.TrajectorySE3Constant("base_ref", robot.framePosition(data, pmodel.getFrameId(root))).computeNext())
        form.addMotionTask(base, wr, 1, 0.0)
        self.root_frame = root

        # torque bounds: box at the URDF effort limits
        tau_max = np.asarray(model.joint_effort_limits, dtype=float)
        act = tsid.TaskActuationBounds("torque_bounds", robot)
        act.setBounds(-tau_max, tau_max)
        form.addActuationTask(act, 1.0, 0, 0.0)

        # joint position / velocity limits as poise writes them (horizon T), at this fixed state
        T, amax = c.limit_horizon, c.max_joint_acceleration
        qj, vj = self.q[7:], self.v[6:]
        v_max = np.asarray(model.joint_velocity_limits, dtype=float)
        v_max = np.where(v_max > 0.0, v_max, 1e10)
        lo = np.maximum(2.0 * (np.asarray(wbc.joint_lower_bound) - qj - vj * T) / T**2, -amax)
        hi = np.minimum(2.0 * (np.asarray(wbc.joint_upper_bound) - qj - vj * T) / T**2, amax)
        bounds = tsid.TaskJointBounds("joint_bounds", robot, T)
        bounds.setVelocityBounds(-v_max, v_max)
        bounds.setAccelerationBounds(lo, hi)
        form.addMotionTask(bounds, 1.0, 0, 0.0)

        # the formulation holds C++ references: keep every task and trajectory alive with the problem
        self._keep = [pmodel, torso, posture, base, act, bounds] + ([am, am_ref] if self.has_am_task else [])
        self.solver = tsid.SolverHQuadProgFast("eiquadprog-fast")
        self.solver.resize(form.nVar, form.nEq, form.nIn)
        self.nVar, self.nEq, self.nIn = form.nVar, form.nEq, form.nIn

    def set_demand(self, a_com):
        self.com_sample.second_derivative(a_com)
        for task in self.com_tasks:
            task.setReference(self.com_sample)

    def tick(self, a_com):
        self.set_demand(a_com)
        hqp = self.form.computeProblemData(0.0, self.q, self.v)
        return self.solver.solve(hqp)

    def solution(self, a_com):
        sol = self.tick(np.asarray(a_com, dtype=float))
        wrenches = []
        for contact in self.contacts:
            f = np.asarray(self.form.getContactForce(contact.name, sol)).reshape(4, 3)
            wrenches.append(np.concatenate([f.sum(axis=0), np.cross(self.points.T, f).sum(axis=0)]))
        return {"status": int(sol.status), "tau": np.array(self.form.getActuatorForces(sol)),
                "v_dot": np.array(self.form.getAccelerations(sol)), "wrench": wrenches}


def _compare(p, t, dyn) -> dict:
    # TSID's Contact6d wrenches are in the sole frame; poise's in world axes at the sole origin
    w_t = [np.concatenate([dyn.contact_rotation(k) @ t["wrench"][k][:3], dyn.contact_rotation(k) @ t["wrench"][k][3:]])
           for k in range(2)]
    return {"max_abs_tau_diff_Nm": round(float(np.max(np.abs(p["tau"] - t["tau"]))), 6),
            "max_abs_tau_Nm": round(float(np.max(np.abs(p["tau"]))), 3),
            "max_abs_vdot_diff": round(float(np.max(np.abs(p["v_dot"] - t["v_dot"]))), 6),
            "max_abs_vdot": round(float(np.max(np.abs(p["v_dot"]))), 6),
            "max_abs_wrench_diff": round(float(max(np.max(np.abs(p["wrench"][k] - w_t[k])) for k in range(2))), 6),
            "normal_force_N": {"poise": [round(float(p["wrench"][k][2]), 3) for k in range(2)],
                               "tsid": [round(float(w_t[k][2]), 3) for k in range(2)]},
            "status": {"poise": p["status"], "tsid": t["status"]}}


def _tsid_peer() -> dict:
    try:
        import pinocchio as pin
        import tsid
    except ImportError:
        return {"skipped": SKIP}

    import poise._bench

    poise, desc, model, config, q, jac = _poise_problem()
    # poise, timed in C++ as wbc.tick (the QP alone), and with the dynamics update before it in the same loop:
    # TSID's computeProblemData redoes Pinocchio's forward pass, so the second is the same work on both sides
    phases = poise._bench.time_wbc_tick(model, config, q, jac, SAMPLES, 1, True)
    full = poise._bench.time_wbc_tick(model, config, q, jac, SAMPLES, 1, True, with_dynamics=True)
    solver = "ProxQP 0.8 dense (equalities eliminated)"
    out = {"robot": "pa45", "samples": SAMPLES,
           "poise": timing.summarize_us(phases["total"]) | {"qp_variables": int(phases["qp_variables"]),
                                                            "solver": solver, "timed": "WholeBodyQp.solve"},
           "poise_with_dynamics": timing.summarize_us(full["total"]) | {
               "dynamics_median_us": round(float(np.median(full["dynamics"])), 2), "solver": solver,
               "timed": "FloatingBaseDynamics.update + WholeBodyQp.solve"}}
    nominal_p = _poise_solution(poise, model, config, q, jac, np.zeros(3))
    try:
        peer = _TsidProblem(tsid, pin, desc, model, config, q, nominal_p["wbc"])
    except Exception as exc:  # noqa: BLE001 — the figure says why the peer is missing, never a fake number
        out["peer"] = f"peer unavailable: {type(exc).__name__}: {exc}"
        return out

    rng = np.random.default_rng(1)
    demands = np.zeros((SAMPLES, 3))
    demands[:, :2] = rng.normal(0.0, 0.3, size=(SAMPLES, 2))
    for i in range(50):
        peer.tick(demands[i])
    tsid_us = np.empty(SAMPLES)
    build_us = np.empty(SAMPLES)
    solve_us = np.empty(SAMPLES)
    failures = 0
    for i in range(SAMPLES):
        t0 = time.perf_counter_ns()
        peer.set_demand(demands[i])
        hqp = peer.form.computeProblemData(0.0, peer.q, peer.v)
        t1 = time.perf_counter_ns()
        sol = peer.solver.solve(hqp)
        t2 = time.perf_counter_ns()
        failures += sol.status != 0
        tsid_us[i] = (t2 - t0) / 1e3
        build_us[i] = (t1 - t0) / 1e3
        solve_us[i] = (t2 - t1) / 1e3
    getter = timing.time_python_call(lambda: peer.robot.nv, samples=500, batch=50)
    out["tsid"] = timing.summarize_us(tsid_us) | {
        "computeProblemData_median_us": round(float(np.median(build_us)), 2),
        "solve_median_us": round(float(np.median(solve_us)), 2),
        "qp": {"variables": peer.nVar, "equalities": peer.nEq, "inequalities": peer.nIn},
        "failures": int(failures), "version": _version("tsid"),
        "solver": "SolverHQuadProgFast (eiquadprog)",
        "python_call_us": round(float(np.median(getter)), 3), "python_calls_per_tick": 4}
    out["ratio_poise_over_tsid"] = round(out["poise"]["median_us"] / out["tsid"]["median_us"], 3)
    # the same work on both sides: dynamics update + task/constraint assembly + solve
    out["ratio_poise_with_dynamics_over_tsid"] = round(
        out["poise_with_dynamics"]["median_us"] / out["tsid"]["median_us"], 3)
    out["ratio_p99_poise_with_dynamics_over_tsid"] = round(
        out["poise_with_dynamics"]["p99_us"] / out["tsid"]["p99_us"], 3)
    out["pinocchio"] = pin.__version__

    dyn = nominal_p["dyn"]
    pushed = np.array([0.3, 0.2, 0.0])
    out["solution_diff"] = {
        "nominal": _compare(nominal_p, peer.solution(np.zeros(3)), dyn),
        "a_com_0.3_0.2": _compare(_poise_solution(poise, model, config, q, jac, pushed), peer.solution(pushed), dyn)}
    out["differences"] = (
        "TSID: friction pyramid per sole corner point (12 point forces per foot, CoP implicit, no yaw-torque "
        "row), no knee-guard row, ankle torque limit a box on the serial-equivalent joints (poise: motor-space "
        "parallelogram), all equalities kept (dense eiquadprog on v_dot + point forces); poise eliminates them. "
        "TSID's time is a Python loop: it includes the Python->C++ overhead of python_calls_per_tick calls "
        "(~python_call_us each); poise's is a C++ loop. ratio_poise_over_tsid leaves poise's dynamics update "
        "outside its timed loop while TSID's computeProblemData redoes it; ratio_poise_with_dynamics_over_tsid "
        "times it on both sides."
        + ("" if peer.has_am_task else " TSID has no TaskAMEquality here: angular-momentum task omitted.")
        + (" The CoM rows are weighted as poise's (horizontal w_com, vertical com_height_weight_ratio · w_com: "
           "two masked TSID CoM tasks)." if peer.com_rows_weighted_apart else
           "" if float(config.com_height_weight_ratio) == 1.0 else
           " TSID's TaskComEquality has no setMask here: its three CoM rows are weighted equally, poise's "
           "vertical row com_height_weight_ratio times more."))
    return out


FIGURES = {"wbc.tsid_peer": _tsid_peer}
