"""The per-tick log of a closed-loop run as Parquet (Apache Arrow): one row per
1 kHz tick, named columns with the unit in the name (`com_true_x_m`,
`ft_left_fz_N`, `tick_us`, …) and, in the schema metadata (key `poise`), a JSON
description: the unit, frame and meaning of every column, the status codes,
the actuator order. The ground-truth MuJoCo qpos decimated to the video frame
rate goes to a second file (`qpos_frames.parquet`: tick, t_s, qpos_0 …) from
which a video can be rendered offline (poise.sim.video).

Any Arrow reader opens these files (pandas, polars, DuckDB, MATLAB, R arrow);
`read_log(path)` returns a dict of numpy arrays without pandas.
"""
from __future__ import annotations

import json
import pathlib

import numpy as np

from .. import _core


def enum_names(enum) -> dict:
    """{code as logged: name} of a bound enum of poise._core, so a log's codes decode in C++'s own words."""
    return {int(v.value): k for k, v in enum.__members__.items()}


CONTROLLER_STATUS = enum_names(_core.ControllerStatus)
GAIT_PHASE = enum_names(_core.GaitPhase)
WBC_STATUS = enum_names(_core.WbcStatus)
SOLE_EDGE = enum_names(_core.SoleEdge)
_XYZ, _WXYZ = "xyz", "wxyz"
_WRENCH = ("fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm")


# Where a tick's time goes (ClosedLoopLog::kStageNames), logged every tick.
STAGES = {
    "estimator": "controller: encoders → joints (ankle FK) and the EKF step",
    "dynamics": "controller: Pinocchio update (kinematics, Jacobians, M, centroidal map)",
    "momentum": "controller: momentum coordination (stages 1–3)",
    "wbc": "controller: whole-body QP (assembly + ProxQP update + solve)",
    "indicators": "controller: torque map, ZMP, balance indicators, telemetry",
    "wbc_assemble": "whole-body QP: task and constraint assembly, equality elimination",
    "wbc_qp_update": "whole-body QP: ProxQP update",
    "wbc_qp_solve": "whole-body QP: ProxQP solve",
    "sim_step": "simulator: command application and mj_step (not part of the controller tick)",
}


def joint_torque_names(actuator_names) -> list:
    """Row names of ClosedLoopLog.joint_torque: a motor's joint, an ankle's crank_a/b → roll/pitch."""
    out = []
    for a in actuator_names:
        if a.endswith("_ankle_crank_a"):
            out.append(a[: -len("_crank_a")] + "_roll")
        elif a.endswith("_ankle_crank_b"):
            out.append(a[: -len("_crank_b")] + "_pitch")
        else:
            out.append(a)
    return out


def log_columns(log, actuator_names, *, walking: bool = False) -> tuple:
    """(columns, description): columns name → (ticks,) array; description name → {unit, frame, doc}."""
    a = _core.closed_loop_log_arrays(log)
    cols, desc = {}, {}

    def add(name, values, unit, frame="", doc=""):
        cols[name] = np.ascontiguousarray(values)
        desc[name] = {"unit": unit, "frame": frame, "doc": doc}

    def vec3(prefix, key, unit_suffix, unit, frame, doc):
        for i, ax in enumerate(_XYZ):
            add(f"{prefix}_{ax}_{unit_suffix}", a[key][i], unit, frame, doc)

    add("t_s", a["time"], "s", doc="simulated time at the tick's sensor read")
    add("tick", np.arange(a["time"].size, dtype=np.int64), "", doc="tick index (1 kHz)")
    # state: ground truth and estimate
    vec3("base_pos_true", "base_position_true", "m", "m", "world", "pelvis origin, MuJoCo ground truth")
    vec3("base_pos_est", "base_position_est", "m", "m", "world", "pelvis origin, EKF")
    vec3("base_vel_true", "base_velocity_true", "mps", "m/s", "world", "pelvis origin velocity, ground truth")
    vec3("base_vel_est", "base_velocity_est", "mps", "m/s", "world", "pelvis origin velocity, EKF")
    for i, c in enumerate(_WXYZ):
        add(f"base_quat_true_{c}", a["base_quat_true"][i], "", "world←base", "pelvis orientation, ground truth")
        add(f"base_quat_est_{c}", a["base_quat_est"][i], "", "world←base", "pelvis orientation, EKF (w ≥ 0)")
    add("orientation_error_rad", a["orientation_error"], "rad", doc="angle of R_estᵀ R_true")
    vec3("com_true", "com_true", "m", "m", "world", "CoM, ground truth")
    vec3("com_est", "com_est", "m", "m", "world", "CoM of the control model at the estimated state")
    vec3("com_ref", "com_ref", "m", "m", "world", "CoM reference of the WBC")
    vec3("com_vel_true", "com_velocity_true", "mps", "m/s", "world", "CoM velocity, ground truth")
    vec3("com_vel_est", "com_velocity_est", "mps", "m/s", "world", "CoM velocity at the estimated state")
    vec3("com_vel_ref", "com_velocity_ref", "mps", "m/s", "world", "CoM velocity reference of the WBC")
    # wrenches, ZMP, balance indicators
    vec3("zmp", "zmp", "m", "m", "world", "ZMP of the WBC's contact wrenches")
    for s, side in enumerate(("left", "right")):
        for i, comp in enumerate(_WRENCH):
            add(f"wbc_{side}_{comp}", a["wbc_wrench"][6 * s + i], comp.split("_")[1].replace("Nm", "N·m"),
                "world axes at the sole", f"{side} contact wrench the WBC asked for")
        for i, comp in enumerate(_WRENCH):
            add(f"ft_{side}_{comp}", a["ft_wrench"][6 * s + i], comp.split("_")[1].replace("Nm", "N·m"),
                "sensor (sole)", f"{side} measured F/T: wrench of the ground on the robot, about the sensor origin")
        add(f"contact_{side}", a["contact"][s], "", doc=f"{side} foot in contact for the controller (1/0)")
    # momentum coordination (zero / inactive when switched off, l̇_ref = −K_l·l then)
    for i, c in enumerate("xyz"):
        add(f"l_dot_ref_{c}_Nm", a["momentum"][i], "N·m", "world", "reference centroidal angular-momentum rate")
    for i, c in enumerate("xy"):
        add(f"tau_ankle_{c}_Nm", a["momentum"][3 + i], "N·m", "virtual foot", "stage 1: ankle part of the CoM law's moment")
        add(f"tau_hip_{c}_Nm", a["momentum"][5 + i], "N·m", "virtual foot", "stage 1: part beyond the threshold (hips)")
    add("hip_strategy", a["momentum"][7], "", doc="1 when the ankle part saturated (stage 2 active)")
    # torso attitude law (Foot Tilting §III-C): error to the standing posture and the rate reference
    for i, c in enumerate("xyz"):
        add(f"torso_err_{c}_rad", a["torso"][i], "rad", "world", "attitude error log(R_ref R_torsoᵀ)")
        add(f"torso_rate_ref_{c}_radps", a["torso"][3 + i], "rad/s", "world", "attitude law's torso rate ω_d")
    add("capture_point_x_m", a["capture_point"][0], "m", "world", "instantaneous capture point")
    add("capture_point_y_m", a["capture_point"][1], "m", "world", "instantaneous capture point")
    add("capture_point_margin_m", a["capture_point"][2], "m", doc="signed distance to the support-polygon edge (> 0 inside)")
    add("energy_J", a["energy"], "J", doc="energy fall indicator (> 0: fall predicted)")
    add("push_recovery_level", a["push_recovery"], "",
        doc="standing push recovery's level (0: the standing WBC weights, 1: the hip strategy's)")
    add("foot_tilt_edge", a["foot_tilt"][0].astype(np.int64), "",
        doc="the sole edge both feet pivot on: " + json.dumps(SOLE_EDGE))
    add("foot_tilt_left_rad", a["foot_tilt"][1], "rad", "sole", "the left foot's tilt toward that edge")
    add("foot_tilt_right_rad", a["foot_tilt"][2], "rad", "sole", "the right foot's tilt toward that edge")
    rs = a["recovery_step"]
    add("recovery_step_active", rs[0].astype(np.int64), "", doc="standing's recovery step in progress (1/0)")
    add("recovery_step_phase", rs[1].astype(np.int64), "", doc="its gait phase: " + json.dumps(GAIT_PHASE))
    add("recovery_step_swing_side", rs[2].astype(np.int64), "", doc="its swing foot: 1 left, -1 right")
    add("recovery_steps", rs[3].astype(np.int64), "", doc="recovery steps taken")
    for i, c in enumerate("xy"):
        add(f"recovery_step_target_{c}_m", rs[4 + i], "m", "world", "the swing target's sole origin")
        add(f"recovery_step_virtual_zmp_{c}_m", rs[6 + i], "m", "world", "support-base planning's virtual ZMP")
    # controller
    add("tick_us", a["tick_us"], "µs", doc="controller tick compute time")
    for stage in STAGES:
        add(f"stage_{stage}_us", a[f"stage_us_{stage}"], "µs", doc=STAGES[stage])
    add("qp_iterations", a["qp_iterations"].astype(np.int64), "", doc="ProxQP iterations")
    add("qp_failures", a["qp_failures"].astype(np.int64), "", doc="cumulative WBC fallbacks")
    add("wbc_limit_violation", a["wbc_limit_violation"], "", doc="wbc.solver jerk: the largest excess of a limit row "
        "over its bound, in the row's units (N, N·m or rad/s²); 0 with the QP")
    add("wbc_status", a["wbc_status"].astype(np.int64), "", doc=json.dumps(WBC_STATUS))
    add("controller_status", a["status"].astype(np.int64), "", doc=json.dumps(CONTROLLER_STATUS))
    for i, name in enumerate(actuator_names):
        add(f"cmd_{name}_Nm", a["command"][i], "N·m", "actuator", "actuator torque command")
    for i, name in enumerate(joint_torque_names(actuator_names)):
        add(f"tau_{name}_Nm", a["joint_torque"][i], "N·m", "joint",
            "joint-space torque of the command (ankles: J_a⁻ᵀ τ_θ at the measured cranks; = WBC τ unless clamped)")
    vec3("push", "push_force", "N", "N", "world", "external force on the pelvis")
    if walking:  # the walking references and the ground-truth spin (poise sim walk)
        vec3("zmp_meas", "zmp_measured", "m", "m", "world", "ZMP of the measured F/T wrenches at the estimated soles")
        vec3("zmp_ref", "zmp_ref", "m", "m", "world", "walking: the plan's ZMP reference (standing: CoM reference)")
        add("gait_phase", a["gait"][0].astype(np.int64), "", doc=json.dumps(GAIT_PHASE))
        add("gait_step", a["gait"][1].astype(np.int64), "", doc="touchdowns since the walk started")
        add("plan_age_s", a["gait"][2], "s", doc="age of the MPC plan the CoM reference is sampled from")
        add("mpc_request_valid", a["gait"][3].astype(np.int64), "", doc="1 when the tick asks the MPC for a plan")
        sb = a["support_base"]
        add("support_base_active", sb[0].astype(np.int64), "",
            doc="walking: the swing is re-planned by support-base planning (1/0)")
        add("support_base_steps", sb[1].astype(np.int64), "", doc="swings re-planned so far")
        add("support_base_capture_distance_m", sb[2], "m", "world",
            "the predicted capture point's signed distance to the MPC's support base (> 0 inside; 0 off single support)")
        add("support_base_swing_duration_s", sb[3], "s", doc="the re-planned swing's duration (0: the MPC's footstep)")
        for i, c in enumerate("xy"):
            add(f"support_base_target_{c}_m", sb[4 + i], "m", "world", "the planned swing target's ZMP point")
        for k, side in enumerate(("left", "right")):
            for key, what, doc in (("foot_ref", "ref", "WBC reference (swing trajectory or held support pose)"),
                                   ("foot_est", "est", "leg kinematics on the EKF's base"),
                                   ("foot_true", "true", "MuJoCo ground truth (the sole body's origin)")):
                for i, ax in enumerate(_XYZ):
                    add(f"{side}_sole_{what}_{ax}_m", a[key][3 * k + i], "m", "world", f"sole-frame origin: {doc}")
        vec3("spin_L_true", "angular_momentum_true", "Nms", "N·m·s", "world",
             "spin angular momentum about the CoM, ground truth")
        vec3("wb_omega_true", "whole_body_angular_velocity_true", "radps", "rad/s", "world",
             "whole-body angular velocity I_CM⁻¹ L, ground truth")
    return cols, desc


def write_log(log, actuator_names, out_dir: pathlib.Path, metadata: dict | None = None, *,
              walking: bool = False) -> list:
    """Writes out_dir/log.parquet and out_dir/qpos_frames.parquet; returns their names."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    cols, desc = log_columns(log, actuator_names, walking=walking)
    meta = {"columns": desc, "actuator_names": list(actuator_names), "rate_hz": 1000.0, **(metadata or {})}
    table = pa.table(cols).replace_schema_metadata({"poise": json.dumps(meta)})
    pq.write_table(table, out_dir / "log.parquet", compression="zstd")
    a = _core.closed_loop_log_arrays(log)
    frames, ticks = a["qpos_frames"], a["qpos_frame_tick"]
    fcols = {"tick": ticks.astype(np.int64), "t_s": ticks * 1e-3}
    fcols.update({f"qpos_{i}": np.ascontiguousarray(frames[i]) for i in range(frames.shape[0])})
    ftable = pa.table(fcols).replace_schema_metadata(
        {"poise": json.dumps({"fps": float(a["video_fps"]), "doc": "ground-truth MuJoCo qpos (closed-chain MJCF)"})})
    pq.write_table(ftable, out_dir / "qpos_frames.parquet", compression="zstd")
    return ["log.parquet", "qpos_frames.parquet"]


def read_log(path, *, as_pandas: bool = False):
    """A log written by `poise sim stand` (log.parquet or qpos_frames.parquet).

    Returns a dict column name → numpy array; as_pandas=True returns a
    pandas.DataFrame instead (pandas is not a poise dependency)."""
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    if as_pandas:
        return table.to_pandas()
    return {name: table.column(name).to_numpy() for name in table.column_names}


def read_log_metadata(path) -> dict:
    """The JSON description stored in the file's schema metadata (units, frames, status codes, …)."""
    import pyarrow.parquet as pq

    meta = pq.read_schema(path).metadata or {}
    return json.loads(meta.get(b"poise", b"{}"))


def qpos_frames(path) -> tuple:
    """(ticks, qpos (frames × nq), fps) from a qpos_frames.parquet."""
    cols = read_log(path)
    nq = sum(1 for k in cols if k.startswith("qpos_"))
    q = np.column_stack([cols[f"qpos_{i}"] for i in range(nq)]) if nq else np.zeros((0, 0))
    return cols["tick"], q, float(read_log_metadata(path).get("fps", 30.0))


def run_files(run) -> tuple:
    """(log.parquet, qpos_frames.parquet) of a run folder (`poise sim stand / walk --out`) or of its log.parquet
    path. Raises FileNotFoundError when there is no log.parquet; the frames file is not checked."""
    run = pathlib.Path(run)
    log = run / "log.parquet" if run.is_dir() else run
    if not log.is_file():
        raise FileNotFoundError(f"{run}: no log.parquet (expected a poise sim stand / walk output folder)")
    return log, log.with_name("qpos_frames.parquet")


def run_model_xml(log_path, robot=None) -> str:
    """The MJCF of the robot a run simulated: `robot` (a built-in name or a robot.yaml) when given, else the
    log's metadata `mjcf`, else its robot (summary robot_file, then robot name). Raises ValueError naming the
    file and the field when the log has no poise metadata at all."""
    meta = read_log_metadata(log_path)
    if robot is None and meta.get("mjcf"):
        return meta["mjcf"]
    from ..robots import load_robot

    summary = meta.get("summary", {})
    source = robot or summary.get("robot_file") or meta.get("robot")
    if not source:
        if "columns" not in meta:
            raise ValueError(f"{log_path}: schema metadata 'poise' has no 'mjcf' and no 'robot': expected a log "
                             f"written by poise sim stand / walk (or name its robot)")
        source = "pa45"  # a poise log from before logs named their robot: pa45 was the only one then
    return load_robot(source).mjcf()
