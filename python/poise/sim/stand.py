"""`poise sim stand`: the standing robot, optionally pushed, on its own estimator.

Everything per tick runs in C++ (poise.ClosedLoopSimulation: MuJoCo step +
BalanceController); this module configures the run (controller configuration:
the robot's defaults or a YAML file, poise.config), then writes the summary
(`summary.json`), the per-tick log (`log.parquet`, one row per tick, units in
the column names and the schema metadata; `qpos_frames.parquet`, the ground
truth at 30 fps, poise.sim.log), plots (`stand.png`, `wrench.png`) and
optionally an mp4 rendered headless from the logged qpos (`stand.mp4`,
poise.sim.video).
"""
from __future__ import annotations

import json
import math
import pathlib
from dataclasses import dataclass, field

import numpy as np

from .. import _core
from ..robots import load_robot
from .push_outcome import push_outcomes
from .strategy import apply_strategy


def parse_push(text: str):
    """'fx,fy,start,duration' (N, N, s, s) → poise.Push. ValueError names the field."""
    parts = text.split(",")
    if len(parts) != 4:
        raise ValueError(f"--push {text!r}: expected 'fx,fy,start,duration' (4 numbers), got {len(parts)}")
    try:
        fx, fy, start, duration = (float(p) for p in parts)
    except ValueError:
        raise ValueError(f"--push {text!r}: every field must be a number (fx N, fy N, start s, duration s)") from None
    if duration <= 0 or start < 0:
        raise ValueError(f"--push {text!r}: expected start >= 0 and duration > 0")
    return _core.Push(np.array([fx, fy, 0.0]), start, duration)


@dataclass
class StandResult:
    summary: dict
    log: object   # poise.ClosedLoopLog
    actuator_names: list = field(default_factory=list)
    xml: str = ""  # the simulated MJCF (for rendering)


def make_robot(desc, *, sensor_noise: bool = True, noise_scale: float = 1.0, latency_ticks: int = 0, seed: int = 1):
    """(MujocoRobot, options) of the robot's simulation model with the sensor model of the closed-loop runs.
    noise_scale: factor on every sensor noise's standard deviation (≥ 0; with sensor_noise only)."""
    if not (math.isfinite(noise_scale) and noise_scale >= 0):
        raise ValueError(f"noise_scale = {noise_scale}: expected a finite number >= 0")
    opts = _core.MujocoRobotOptions(xml=desc.mjcf())
    opts.ankle_joints = desc.ankle_joints
    opts.drive = desc.drive
    if desc.spec.servo is not None:
        opts.servo_kp, opts.servo_kd = desc.servo_gains(desc.actuated_joints())
    if sensor_noise:  # an industrial MEMS IMU, 19-bit encoders, a 6-axis F/T cell
        k = noise_scale
        opts.gyro_noise, opts.accel_noise = k * 0.002, k * 0.02
        opts.encoder_position_noise, opts.encoder_velocity_noise = k * 1e-5, k * 2e-3
        opts.ft_force_noise, opts.ft_torque_noise = k * 1.0, k * 0.05
    opts.latency_ticks = latency_ticks
    opts.seed = seed
    return _core.MujocoRobot(opts), opts


def controller_config(desc, robot, config=None, *, momentum_coordination: bool = True,
                      angular_momentum_weight_scale: float = 1.0, strategy: str | None = None,
                      embedded_motion: bool = False, posture_wave: dict | None = None,
                      vibration_damping: tuple | None = None, gmc: bool = False, allow_step: bool = False,
                      wbc_solver: str | None = None):
    """(BalanceControllerConfig, source text): the robot's defaults, a YAML path over them
    (poise.config.load_config) or a BalanceControllerConfig; momentum_coordination=False switches it off over
    whatever the config says. angular_momentum_weight_scale: factor on the WBC's angular-momentum task weight,
    the one it runs with either way (wbc.w_angular_momentum, and momentum.wbc_angular_momentum_weight while
    momentum coordination is on); 0 switches the task off. strategy: a push-recovery strategy's modes armed
    over it (poise.sim.strategy). embedded_motion: the kinematic controller with the embedded-motion CoM
    Jacobian instead of the torque WBC (embedded_motion.enabled; a robot with position drives). posture_wave:
    {"joints": [...], "offset": [...], "amplitude": [...], "frequency": Hz, ...} over the config's posture_wave
    (PostureWaveConfig: an arm's greeting wave). vibration_damping: (gain_roll, gain_pitch) [s] switching the
    ankles' vibration damping on (VibrationDampingConfig; with the kinematic controller). gmc: Global Motion
    Control as the source of the torque WBC's CoM and angular-momentum references (gmc.enabled). allow_step: a
    standing recovery step when the capture point leaves the support polygon (recovery_step.enabled). wbc_solver:
    "qp" (ProxQP, hard limits) or "jerk" (the analytic jerk-level solution, limits as penalties) over the
    config's wbc.solver; None: the config's."""
    config_source = f"{desc.name} defaults"
    if config is None:
        cfg = desc.balance_controller_config(robot.actuator_names)
    elif isinstance(config, (str, pathlib.Path)):
        from ..config import load_config
        cfg, config_source = load_config(config, robot.actuator_names, robot=desc), str(config)
    else:  # a copy: the switches below scale and set fields, and a push search passes one object to every trial
        from ..config import read_mapping
        config_source = "BalanceControllerConfig object"
        cfg = read_mapping(config, {}, config_source, validate=False)
    if not momentum_coordination:
        mc = cfg.momentum
        mc.enabled = False
        cfg.momentum = mc
    if angular_momentum_weight_scale != 1.0:
        if not (math.isfinite(angular_momentum_weight_scale) and angular_momentum_weight_scale >= 0.0):
            raise ValueError(f"angular_momentum_weight_scale = {angular_momentum_weight_scale}: expected a finite "
                             f"number >= 0")
        w, mc = cfg.wbc, cfg.momentum
        w.w_angular_momentum *= angular_momentum_weight_scale
        mc.wbc_angular_momentum_weight *= angular_momentum_weight_scale
        gm = cfg.gmc
        gm.wbc_angular_momentum_weight *= angular_momentum_weight_scale
        cfg.wbc, cfg.momentum, cfg.gmc = w, mc, gm
    apply_strategy(cfg, strategy)
    if embedded_motion:
        if desc.drive != _core.ActuatorDrive.position:
            raise ValueError(f"embedded_motion: robot {desc.name} has {desc.drive.name} drives; the kinematic "
                             f"controller commands position servos (a robot file with actuators.drive: position)")
        em = cfg.embedded_motion
        em.enabled = True
        cfg.embedded_motion = em
    if posture_wave:
        pw = cfg.posture_wave
        for key, value in posture_wave.items():
            if key.startswith("_") or not hasattr(pw, key):
                raise ValueError(f"posture_wave.{key}: unknown field")
            setattr(pw, key, value)
        try:
            pw.validate()
        except ValueError as exc:
            raise ValueError(str(exc).replace("PostureWaveConfig.", "posture_wave.")) from None
        cfg.posture_wave = pw
    if vibration_damping is not None:
        vd = cfg.vibration_damping
        vd.enabled = True
        vd.gain_roll, vd.gain_pitch = (float(g) for g in vibration_damping)
        try:
            vd.validate()
        except ValueError as exc:
            raise ValueError(str(exc).replace("VibrationDampingConfig.", "vibration_damping.")) from None
        cfg.vibration_damping = vd
    if gmc:
        _enable_for_torque_wbc(cfg, "gmc", "gmc", "Global Motion Control feeds the torque WBC's momentum tasks")
    if allow_step:
        _enable_for_torque_wbc(cfg, "recovery_step", "allow_step", "the recovery step plans for the torque WBC's swing task")
    if wbc_solver is not None:
        names = _core.WbcSolver.__members__
        if wbc_solver not in names:
            raise ValueError(f"wbc_solver = {wbc_solver!r}: expected one of {', '.join(names)}")
        w = cfg.wbc
        w.solver = names[wbc_solver]
        cfg.wbc = w
    return cfg, config_source


def _enable_for_torque_wbc(cfg, section: str, option: str, reason: str) -> None:
    """cfg.<section>.enabled = True; ValueError naming `option` with the kinematic controller (embedded_motion)."""
    if cfg.embedded_motion.enabled:
        raise ValueError(f"{option}: {reason}; it does not run with the kinematic controller (embedded_motion)")
    part = getattr(cfg, section)
    part.enabled = True
    setattr(cfg, section, part)


def whole_body_controller(cfg) -> str:
    """The controller's last stage under `cfg`: "embedded_motion" (the kinematic controller) or "wbc" (the torque
    QP, through the admittance on position drives)."""
    return "embedded_motion" if cfg.embedded_motion.enabled else "wbc"


def fall_criteria_text(fall) -> str:
    return (f"base below {fall.min_base_height:.3f} m, base tilt > {fall.max_tilt} rad, or a non-sole body touching "
            f"the floor")


def run_stand(duration: float, pushes=(), *, robot="pa45", sensor_noise: bool = True, noise_scale: float = 1.0,
              latency_ticks: int = 0, seed: int = 1, config=None, momentum_coordination: bool = True,
              angular_momentum_weight_scale: float = 1.0, strategy: str | None = None,
              embedded_motion: bool = False, posture_wave: dict | None = None,
              vibration_damping: tuple | None = None, gmc: bool = False, allow_step: bool = False,
              wbc_solver: str | None = None) -> StandResult:
    """robot: a built-in name, a robot.yaml path or a poise.robots.Robot.
    noise_scale: factor on the sensor noise (make_robot); latency_ticks: sensor-to-command latency [ticks].
    config: None (the robot's defaults), a YAML path (poise.config.load_config) or a BalanceControllerConfig.
    momentum_coordination=False switches it off over whatever the config says (the comparison baseline);
    angular_momentum_weight_scale: factor on the WBC's angular-momentum task weight (controller_config).
    strategy: "ankle" | "hip" | "tilt" | "auto" (poise.sim.strategy) over the config; None: the config's own.
    embedded_motion: the kinematic controller instead of the torque WBC; vibration_damping: its ankles' damping
    gains (controller_config); posture_wave: a joint motion over the
    posture references (controller_config); gmc: Global Motion Control on (controller_config); allow_step: a
    recovery step when the feet cannot hold the push (controller_config); wbc_solver: "qp" or "jerk" over the
    config's (controller_config)."""
    if not duration > 0:
        raise ValueError(f"duration = {duration}: expected > 0 s")
    desc = load_robot(robot)
    robot, opts = make_robot(desc, sensor_noise=sensor_noise, noise_scale=noise_scale, latency_ticks=latency_ticks,
                             seed=seed)
    model = desc.control_model()
    cfg, config_source = controller_config(desc, robot, config, momentum_coordination=momentum_coordination,
                                           angular_momentum_weight_scale=angular_momentum_weight_scale,
                                           strategy=strategy, embedded_motion=embedded_motion,
                                           posture_wave=posture_wave, vibration_damping=vibration_damping, gmc=gmc,
                                           allow_step=allow_step, wbc_solver=wbc_solver)
    controller = _core.BalanceController(model, cfg)
    fall = desc.fall_criteria()
    sim = desc.closed_loop(robot, controller)
    log = _core.ClosedLoopLog()
    s = sim.run(duration, list(pushes), log)
    summary = {
        "fell": bool(s.fell),
        "fall_reason": s.fall_reason,
        "fall_criteria": fall_criteria_text(fall),
        "robot": desc.name,
        "robot_file": str(desc.path),
        "duration_s": s.duration_s,
        "realtime_factor": s.realtime_factor,
        "tick_us": {"median": s.tick_us_median, "p99": s.tick_us_p99},
        "tick_breakdown_us": dict(s.stage_us_median),
        "qp_failures": int(s.qp_failures),
        "qp_relaxed_solves": int(s.qp_relaxed_solves),
        "estimator_slips": int(s.estimator_slips),
        "estimator_touchdowns": int(s.estimator_touchdowns),
        "damping_ticks": int(s.damping_ticks),
        "estimator_velocity_rmse_mps": s.estimator_velocity_rmse_mps,
        "estimator_orientation_rmse_deg": s.estimator_orientation_rmse_deg,
        "com_drift_mm": s.com_drift_mm,
        "min_capture_point_margin_m": s.min_capture_point_margin_m,
        "max_energy_J": s.max_energy_J,
        "fall_predicted_by_energy": bool(s.fall_predicted),
        "pushes": [{"force_N": [float(p.force_world[0]), float(p.force_world[1])], "start_s": p.start,
                    "duration_s": p.duration, "impulse_Ns": float(np.linalg.norm(p.force_world) * p.duration),
                    **outcome}
                   for p, outcome in zip(pushes, push_outcomes(_core.closed_loop_log_arrays(log), list(pushes)))],
        "sensor_noise": sensor_noise,
        "noise_scale": noise_scale,
        "latency_ticks": latency_ticks,
        "config": config_source,
        "momentum_coordination": bool(cfg.momentum.enabled),
        "whole_body_controller": whole_body_controller(cfg),
        "gmc": bool(cfg.gmc.enabled),
        "wbc_solver": cfg.wbc.solver.name,
        "angular_momentum_weight": float(controller.wbc_config.w_angular_momentum),
        "com_weight": float(controller.wbc_config.w_com),
        "strategy": strategy or "configured",
        "sole": {"toe_m": cfg.wbc.sole.toe, "heel_m": cfg.wbc.sole.heel, "half_width_m": cfg.wbc.sole.half_width},
        "hip_strategy_armed": bool(cfg.push_recovery.enabled),
        "foot_tilt_armed": bool(cfg.foot_tilt.enabled),
        "recovery_step_armed": bool(cfg.recovery_step.enabled),
        "recovery_steps": int(controller.recovery_step.steps),
        "recovery_step_refused_ticks": int(controller.recovery_step.refused),
    }
    return StandResult(summary, log, list(robot.actuator_names), opts.xml)


def write_outputs(result: StandResult, out: pathlib.Path, *, video: bool = False) -> list:
    """summary.json, log.parquet, qpos_frames.parquet, stand.png, wrench.png (+ stand.mp4). Returns the names."""
    from . import log as logio

    out.mkdir(parents=True, exist_ok=True)
    written = logio.write_log(result.log, result.actuator_names, out,
                              metadata={"summary": result.summary, "robot": result.summary.get("robot", ""),
                                        "mjcf": result.xml})
    cols = logio.read_log(out / "log.parquet")
    written.append(_plot(cols, out / "stand.png"))
    written.append(_plot_wrench(cols, result, out / "wrench.png"))
    plots = ["stand.png", "wrench.png"]
    if result.summary.get("pushes"):
        written.append(_plot_push(cols, result, out / "push.png"))
        plots.append("push.png")
    outputs = {"log": "log.parquet", "qpos_frames": "qpos_frames.parquet", "plots": plots,
               "log_rows": int(cols["t_s"].size), "log_columns": len(cols)}
    result.summary["outputs"] = outputs
    error = None
    if video:
        from .video import render_log_video
        outputs["video"] = render_log_video(result.log, result.xml, out / "stand.mp4")
        if "error" in outputs["video"]:  # no headless GL: everything else is still written
            error = RuntimeError(outputs["video"]["error"])
        else:
            written.append("stand.mp4")
    (out / "summary.json").write_text(json.dumps(result.summary, indent=2))
    if error is not None:
        raise error
    return ["summary.json", *written]


def _push_windows(ax, c: dict):
    on = np.hypot(c["push_x_N"], c["push_y_N"]) > 0
    if not on.any():
        return
    t = c["t_s"]
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    for a, b in zip(edges[::2], edges[1::2]):
        ax.axvspan(t[a], t[b - 1], color="tab:red", alpha=0.15, lw=0)


def _plot(c: dict, path: pathlib.Path) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = c["t_s"]
    fig, ax = plt.subplots(2, 2, figsize=(13, 8), constrained_layout=True)
    for axis, color in (("x", "tab:blue"), ("y", "tab:orange")):
        ax[0, 0].plot(t, 1000 * (c[f"com_true_{axis}_m"] - c[f"com_ref_{axis}_m"]), color=color, label=f"CoM {axis} − ref")
        ax[0, 0].plot(t, 1000 * (c[f"zmp_{axis}_m"] - c[f"com_ref_{axis}_m"]), color=color, ls=":",
                      label=f"ZMP {axis} − CoM ref")
    ax[0, 0].set_ylabel("mm")
    ax[0, 0].set_title("CoM and ZMP (WBC wrenches) relative to the CoM reference (red: pushes)")
    ax[0, 0].legend(fontsize=8)
    for axis, color in (("x", "tab:blue"), ("y", "tab:orange"), ("z", "tab:green")):
        ax[0, 1].plot(t, c[f"base_vel_true_{axis}_mps"], color=color, label=f"true v{axis}")
        ax[0, 1].plot(t, c[f"base_vel_est_{axis}_mps"], color=color, ls="--", label=f"EKF v{axis}")
    ax[0, 1].set_ylabel("m/s")
    ax[0, 1].set_title("base velocity: EKF vs ground truth")
    ax[0, 1].legend(fontsize=8, ncol=3)
    ax[1, 0].plot(t, np.degrees(c["orientation_error_rad"]))
    ax[1, 0].set_ylabel("deg")
    ax[1, 0].set_title("EKF orientation error")
    ax[1, 1].hist(c["tick_us"], bins=60)
    ax[1, 1].set_xlabel("controller tick [µs]")
    ax[1, 1].set_title("tick compute time")
    for a in (ax[0, 0], ax[0, 1], ax[1, 0]):
        a.set_xlabel("t [s]")
        _push_windows(a, c)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path.name


def support_polygon(xml: str, qpos) -> np.ndarray:
    """(8, 2) sole corners (x, y) in the world at `qpos` (MuJoCo's sole box geoms)."""
    import mujoco

    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_forward(m, d)
    corners = []
    for side in ("left", "right"):
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{side}_sole_geom")
        sx, sy = m.geom_size[g][:2]
        R, p = d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g]
        for u, v in ((1, 1), (1, -1), (-1, -1), (-1, 1)):
            corners.append((p + R @ np.array([u * sx, v * sy, 0.0]))[:2])
    return np.array(corners)


def _initial_support(result: StandResult):
    """The support polygon of the run's first logged frame (support_polygon), None if no frame was logged."""
    frames = _core.closed_loop_log_arrays(result.log)["qpos_frames"]
    return support_polygon(result.xml, frames[:, 0]) if frames.shape[1] else None


def _save_figure(fig, ax, c: dict, path: pathlib.Path) -> str:
    """Time axes labelled, the pushes shaded, `fig` written to `path` and closed; returns the file's name."""
    import matplotlib.pyplot as plt

    for axx in ax.ravel():
        axx.set_xlabel("t [s]")
        _push_windows(axx, c)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path.name


def _plot_push(c: dict, result: StandResult, path: pathlib.Path) -> str:
    """The sagittal push recovery (the figure of Active Control of Under-actuated Foot Tilting, §IV Fig. 8):
    the measured CoP on the soles against their toe and heel edges, the capture point and the CoM, each
    foot's tilt, and the body's pitch."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = c["t_s"]
    sole = result.summary["sole"]
    fig, ax = plt.subplots(2, 2, figsize=(13, 8), constrained_layout=True)
    fz = c["ft_left_fz_N"] + c["ft_right_fz_N"]
    with np.errstate(invalid="ignore", divide="ignore"):
        cop = np.where(fz > 1.0, -(c["ft_left_ty_Nm"] + c["ft_right_ty_Nm"]) / fz, np.nan)
    ax[0, 0].plot(t, cop, lw=0.8, label="CoP x on the soles (measured F/T)")
    for edge, name in ((sole["toe_m"], "toe"), (-sole["heel_m"], "heel")):
        ax[0, 0].axhline(edge, color="tab:green", lw=0.8)
        ax[0, 0].text(t[0], edge, f" {name} edge", va="bottom", fontsize=8, color="tab:green")
    ax[0, 0].set_ylabel("m (sole frame)")
    ax[0, 0].set_title("centre of pressure on the soles")
    ax[0, 0].legend(fontsize=8)
    ax[0, 1].plot(t, c["capture_point_x_m"], label="capture point x")
    ax[0, 1].plot(t, c["com_true_x_m"], lw=0.8, label="CoM x (true)")
    poly = _initial_support(result)
    if poly is not None:
        ax[0, 1].axhspan(poly[:, 0].min(), poly[:, 0].max(), color="tab:green", alpha=0.1, lw=0,
                         label="support polygon (flat feet)")
    ax[0, 1].set_ylabel("m (world)")
    ax[0, 1].set_title("capture point and CoM, forward")
    ax[0, 1].legend(fontsize=8)
    tilting = c["foot_tilt_edge"] != 0
    for side, color in (("left", "tab:blue"), ("right", "tab:orange")):
        ax[1, 0].plot(t, np.degrees(np.where(tilting, c[f"foot_tilt_{side}_rad"], 0.0)), color=color, label=side)
    ax[1, 0].set_ylabel("deg")
    ax[1, 0].set_title("foot tilt toward the pivot edge (0: flat feet)")
    ax[1, 0].legend(fontsize=8)
    w, x, y, z = (c[f"base_quat_true_{k}"] for k in "wxyz")
    pitch = np.degrees(np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0)))
    ax[1, 1].plot(t, pitch, label="pelvis pitch (true)")
    ax11 = ax[1, 1].twinx()
    ax11.plot(t, np.gradient(pitch, t), color="tab:gray", lw=0.6, label="pitch rate")
    ax11.set_ylabel("deg/s")
    ax[1, 1].set_ylabel("deg")
    ax[1, 1].set_title("body pitch")
    ax[1, 1].legend(fontsize=8, loc="upper left")
    ax11.legend(fontsize=8, loc="upper right")
    return _save_figure(fig, ax, c, path)


def _plot_wrench(c: dict, result: StandResult, path: pathlib.Path) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = c["t_s"]
    fig, ax = plt.subplots(2, 2, figsize=(13, 8), constrained_layout=True)
    for side, color in (("left", "tab:blue"), ("right", "tab:orange")):
        ax[0, 0].plot(t, c[f"ft_{side}_fz_N"], color=color, lw=0.8, label=f"{side}: measured F/T")
        if np.isfinite(c[f"wbc_{side}_fz_N"]).any():
            ax[0, 0].plot(t, c[f"wbc_{side}_fz_N"], color=color, ls="--", label=f"{side}: WBC")
    ax[0, 0].set_ylabel("N")
    ax[0, 0].set_title("normal force per foot")
    ax[0, 0].legend(fontsize=8)
    poly = _initial_support(result)
    for k, (axis, name) in enumerate((("x", "forward"), ("y", "lateral"))):
        axk = ax[1, k] if k else ax[0, 1]
        axk.plot(t, c[f"zmp_{axis}_m"], label="ZMP (WBC)")
        axk.plot(t, c[f"capture_point_{axis}_m"], lw=0.8, label="capture point")
        axk.plot(t, c[f"com_true_{axis}_m"], lw=0.8, label="CoM (true)")
        if poly is not None:
            lo, hi = poly[:, k].min(), poly[:, k].max()
            axk.axhspan(lo, hi, color="tab:green", alpha=0.1, lw=0, label="support polygon")
            axk.axhline(lo, color="tab:green", lw=0.8)
            axk.axhline(hi, color="tab:green", lw=0.8)
        axk.set_ylabel("m")
        axk.set_title(f"ZMP {axis} ({name}) vs the support polygon")
        axk.legend(fontsize=8)
    for name in result.actuator_names:
        if name.startswith("left_") and any(j in name for j in ("hip", "knee", "ankle")):
            ax[1, 0].plot(t, c[f"cmd_{name}_Nm"], lw=0.8, label=name.removeprefix("left_"))
    ax[1, 0].set_ylabel("N·m")
    ax[1, 0].set_title("left leg motor torque commands")
    ax[1, 0].legend(fontsize=7, ncol=2)
    return _save_figure(fig, ax, c, path)
