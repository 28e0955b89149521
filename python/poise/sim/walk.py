"""`poise sim walk`: a robot walking in MuJoCo on its own estimator.

The 1 kHz tick is C++ (poise.ClosedLoopSimulation: MuJoCo step +
BalanceController with a WalkingReference attached); between chunks of one MPC
period the MPC scheduler (the C++ poise.MpcScheduler that poise_rt runs on its
MPC thread, driven by poise.mpc.MpcScheduler) solves the LIPM MPC from the
tick's MpcRequest (estimated CoM, the foot holding the ZMP, τ) and posts the
plan to the PlanMailbox. Ground truth is used only for the evaluation.

Outputs (write_outputs): summary.json (the walking figures below), log.parquet
and qpos_frames.parquet (poise.sim.log, plus the walking columns), walk.png
(ZMP reference vs measured in x and y, CoM velocities, gait phase),
torques.png (the six motor torques of the left leg, the two ankle motors
included) and optionally walk.mp4.

Figures (over the steady part: from `steady_after` seconds after the start
command to the end, or to the stop):
  speed_mps               mean forward speed of the true CoM (displacement along
                          the initial heading / time)
  zmp_err_max_mm, _rms_mm ZMP measured (F/T at the estimated soles) − the plan's
                          ZMP reference, x and y, in single support (in double
                          support the LIPM's ZMP jumps between the feet while
                          the real one moves continuously: not an error)
  com_std_mm              std of the true CoM − its reference, x and y, with the estimator's slow
                          drift (its error's moving average over two gait periods) removed;
                          com_std_uncorrected_mm: with only a linear trend removed
  spin_dimensionless_components_max  [x, y, z]: max |L_CM,i| / (m·H·V) per world axis, the seed's
                          definition (Global Motion Control §II-A: each component, the body's speed), H the
                          robot's height, V the CoM's mean horizontal speed over the steady window (below
                          0.01 m/s, walking in place: null)
  spin_dimensionless_max  max |L_CM| / (m·H·V), the norm, with the same V
  angular_excursion_deg   max |θ| of the whole-body angular excursion θ = ∫ I_CM⁻¹ L dt,
                          linear trend removed, about y (sagittal), x (coronal), z (transverse);
                          angular_excursion_per_cycle_deg: θ minus its one-gait-period moving average
  com_velocity_mps        {x, y, z: [max, min]} of the true CoM velocity
  zmp_err_angular_momentum_mm  the ZMP error's split (single support, ground truth): {"angular_momentum":
                          (−L̇_y, L̇_x)/(m (g + z̈)), the multi-body part the LIPM plans without (mostly the
                          swing leg's), "rest": the error minus that part (the CoM's acceleration off the
                          LIPM's, estimation)}, each {"max": [x, y], "rms": [x, y]}
  gait_period_s           mean time between touchdowns of the same foot
  left_leg_torque_range_Nm  {motor: [min, max]} of the left leg's six motor commands
                          (Parallel Ankle Kinematics and Momentum Coordination §5's torque profiles; the ankle's two crank motors included)
  left_knee_impact_peak_Nm  the left knee command's extreme within 50 ms after each left
                          touchdown: [median, smallest, largest] over the steady part
"""
from __future__ import annotations

import json
import math
import pathlib
import time
from dataclasses import dataclass, field

import numpy as np

from .. import _core
from ..mpc import MpcScheduler, WalkCommand
from ..robots import WalkingParameters, load_robot
from ..robots.defaults import support_base_reach
from .stand import controller_config, fall_criteria_text, make_robot, whole_body_controller


def _joint_axes_world(robot, joints) -> dict:
    """Each joint's axis in the world frame at the robot's stance (unit vectors)."""
    pm, pd, _ = robot.pinocchio_at_stance()
    return {j: robot.joint_axis_world(j, pm, pd) for j in joints}


def crouch_posture_offset(robot, lowering: float) -> np.ndarray:
    """The posture change (control-model joint order) that lowers the hips by `lowering` [m] with the feet
    flat under them: the knee flexes by Δκ (hip–ankle distance d = √(l₁² + l₂² + 2 l₁ l₂ cos κ)), the hip
    and the ankle pitch each turn back by Δκ/2 about the knee's axis (so the thigh-to-foot rotation is zero)."""
    q = robot.quantities
    l1, l2, k0 = q.thigh_length, q.shank_length, q.knee_flexion
    d0 = math.sqrt(l1 * l1 + l2 * l2 + 2 * l1 * l2 * math.cos(k0))
    d1 = d0 - lowering
    k1 = math.acos(max(-1.0, min(1.0, (d1 * d1 - l1 * l1 - l2 * l2) / (2 * l1 * l2))))
    dk = k1 - k0
    names = list(robot.control_model().joint_names)
    out = np.zeros(len(names))
    for side in ("left", "right"):
        leg = robot.spec.legs[side]
        axes = _joint_axes_world(robot, (leg.knee, leg.hip_pitch, leg.ankle.pitch))
        out[names.index(leg.knee)] = dk
        for j in (leg.hip_pitch, leg.ankle.pitch):
            out[names.index(j)] = -0.5 * dk * float(np.sign(axes[j] @ axes[leg.knee]))
    return out


def arm_swing_posture(robot, gain: float) -> np.ndarray:
    """WalkingReferenceConfig.arm_swing (control-model joint order) for `gain` [rad per m of the right foot's
    lead]: each shoulder pitches forward as the other side's foot leads. Forward is the rotation that moves a
    hanging arm's hand along +x, i.e. about −y."""
    if not (math.isfinite(gain) and abs(gain) <= 5.0 / robot.quantities.leg_length):
        raise ValueError(f"arm_swing = {gain}: expected a gain within ±5 rad per leg length "
                         f"(±{5.0 / robot.quantities.leg_length:.3g} rad/m)")
    names = list(robot.control_model().joint_names)
    out = np.zeros(len(names))
    if not robot.spec.arm_swing:
        return out
    left, right = robot.spec.arm_swing
    axes = _joint_axes_world(robot, (left, right))
    forward = {j: -float(np.sign(axes[j][1])) for j in (left, right)}
    out[names.index(left)] = forward[left] * gain
    out[names.index(right)] = -forward[right] * gain
    return out


def gait_config(cfg, p: WalkingParameters, *, min_touchdown_fraction: float = 1.0):
    """GaitSchedulerConfig from the walking parameters `p` for the controller configuration `cfg` (the walk's, and
    the standing recovery step's)."""
    g = _core.GaitSchedulerConfig()
    g.full_normal_force = cfg.wbc.max_normal_force
    g.single_support_duration, g.double_support_duration = p.single_support, p.double_support
    # The swing foot meets the ground moving down toward a target at the support sole's height, and a
    # contact within on_schedule_window of T is the touchdown: the double support absorbs the advance, so
    # the lift-off and the LIPM's ZMP switch keep their times, and the landed foot is planned as loaded.
    g.start_shift_duration = p.start_shift_duration
    g.load_ramp_duration, g.unload_ramp_duration = p.load_ramp_duration, p.unload_ramp_duration
    g.touchdown_tolerance, g.max_late_duration = p.touchdown_tolerance, p.max_late_duration
    sw = g.swing
    sw.touchdown_descent_speed = p.touchdown_descent_speed
    sw.apex_height = p.swing_apex_height
    sw.min_retarget_time = p.min_retarget_time
    sw.late_descent_speed, sw.late_descent_acceleration = p.late_descent_speed, p.late_descent_acceleration
    sw.max_late_descent = p.max_late_descent
    # x, y and yaw reach the target before the descent meets the ground: a foot that lands while it still
    # moves forward stops short of its step.
    sw.horizontal_finish_phase = 0.95
    g.swing = sw
    ct = g.contact
    ct.force_on, ct.force_off, ct.dwell_ticks = p.contact_force_on, p.contact_force_off, 1
    g.contact = ct
    # Other contacts count only once T is up (a scuff is not a landing); a late touchdown extends the swing.
    g.min_touchdown_fraction = min_touchdown_fraction
    g.on_schedule_window = p.on_schedule_window
    return g


def walking_reference_config(robot, cfg, params: WalkingParameters | None = None, *,
                             min_touchdown_fraction: float = 1.0, zmp_compensation: float = 0.0,
                             compensation_cutoff: float | None = None,
                             compensation_max_acceleration: float | None = None, support_base: bool = False):
    """WalkingReferenceConfig of `robot` (a poise.robots.Robot) for the controller configuration `cfg`, from
    the walking parameters `params` (default: robot.walking_parameters()).
    compensation_cutoff / compensation_max_acceleration: None keeps WalkingReferenceConfig's defaults.
    support_base: support-base planning re-plans a swing whose MPC footstep cannot catch the robot."""
    p = params or robot.walking_parameters()
    w = _core.WalkingReferenceConfig()
    w.step_duration = p.single_support + p.double_support
    w.gait = gait_config(cfg, p, min_touchdown_fraction=min_touchdown_fraction)
    w.stop_duration = p.stop_duration
    w.swing_target_depth = p.swing_target_depth
    w.swing_depth_per_step_length = p.swing_depth_per_step_length
    w.swing_depth_step_length = p.swing_depth_step_length
    w.max_normal_force = cfg.wbc.max_normal_force
    # Walking crouch: a foot a step ahead or behind must be within the knee guard's reach at the walking
    # height, so the LIPM plans at the lowered CoM and the posture follows it.
    q = robot.quantities
    w.walking_com_lowering = p.com_lowering
    w.z_com = q.com_height - p.com_lowering
    w.posture_offset_walking = crouch_posture_offset(robot, p.com_lowering)
    if p.arm_swing != 0.0:
        w.arm_swing = arm_swing_posture(robot, p.arm_swing)
    # Soft torso and posture while walking let the upper body take part of the swing leg's momentum (a rigid
    # torso sends it through the stance hip to the ankle and pins the CoP at the toe); a firmer CoM task gets
    # the CoM the acceleration the LIPM plans; softer CoM gains along and across the heading keep the CoM's
    # step-frequency wobble from becoming CoP off the plan (in single support the ZMP is the CoM's acceleration).
    w.walking_torso_weight_scale = p.torso_weight_scale
    w.walking_posture_weight_scale = p.posture_weight_scale
    w.walking_waist_posture_weight_scale = p.waist_posture_weight_scale
    w.walking_com_weight_scale = p.com_weight_scale
    w.walking_com_kp_scale_sagittal, w.walking_com_kd_scale_sagittal = p.com_gain_scale_sagittal
    w.walking_com_kp_scale_lateral, w.walking_com_kd_scale_lateral = p.com_gain_scale_lateral
    w.zmp_offset_sole = np.array([q.com_forward, 0.0])
    w.ft_sensor_height = robot.ft_sensor_height
    w.angular_momentum_compensation = zmp_compensation
    (w.zmp_model_a_sagittal, w.zmp_model_b_sagittal, w.zmp_model_a_lateral, w.zmp_model_b_lateral) = p.zmp_model
    if compensation_cutoff is not None:
        w.compensation_cutoff_frequency = compensation_cutoff
    if compensation_max_acceleration is not None:
        w.compensation_max_acceleration = compensation_max_acceleration
    sb = w.support_base
    sb.enabled = bool(support_base)
    sb.planner = support_base_reach(sb.planner, cfg, q, p)
    w.support_base = sb
    return w


def mpc_config(robot, walking_cfg, params: WalkingParameters | None = None):
    """LipmMpcConfig of `robot` at the walking configuration's height and step period."""
    p = params or robot.walking_parameters()
    m = _core.LipmMpcConfig()
    m.max_step_length = p.max_step_length
    m.z_com = walking_cfg.z_com
    m.step_duration = walking_cfg.gait.single_support_duration + walking_cfg.gait.double_support_duration
    m.step_width = p.step_width
    m.min_step_width, m.max_step_width = p.min_step_width, p.max_step_width
    m.max_step_yaw = p.max_step_yaw
    return m


@dataclass
class WalkResult:
    summary: dict
    log: object
    actuator_names: list = field(default_factory=list)
    xml: str = ""
    leg_motors: tuple = ()   # the left leg's actuators (torques.png)


def run_walk(speed: float, duration: float, *, robot="pa45", lateral: float = 0.0, yaw_rate: float = 0.0, pushes=(),
             sensor_noise: bool = True, noise_scale: float = 1.0, latency_ticks: int = 0, seed: int = 1,
             config=None, momentum_coordination: bool = True, angular_momentum_weight_scale: float = 1.0,
             mpc_period: float = 0.01, start_at: float = 0.5, stop_at: float | None = None,
             steady_after: float = 2.0, state_feedback: float = 0.0, liftoff_feedback: float | None = None,
             min_touchdown_fraction: float = 1.0, zmp_compensation: float = 0.0,
             compensation_cutoff: float | None = None, compensation_max_acceleration: float | None = None,
             command_acceleration: float | None = None, command_changes=(), embedded_motion: bool = False,
             posture_wave: dict | None = None, vibration_damping: tuple | None = None, gmc: bool = False,
             support_base: bool = False, wbc_solver: str | None = None, advance=None, **walking) -> WalkResult:
    """Walk `robot` (a built-in name, a robot.yaml path or a poise.robots.Robot) at (speed, lateral) [m/s] and
    yaw_rate [rad/s] for `duration` simulated seconds (start command at `start_at`, optional stop command at
    `stop_at`). Keyword arguments named as WalkingParameters fields (single_support, com_lowering, arm_swing, …;
    None: the robot's) override the robot's walking parameters. command_changes: (time [s], WalkCommand) pairs,
    each set at that time. noise_scale, latency_ticks: the sensor model's (poise.sim.stand.make_robot);
    config, momentum_coordination, angular_momentum_weight_scale, embedded_motion, posture_wave,
    vibration_damping, gmc, wbc_solver: the controller's (poise.sim.stand.controller_config). support_base: support-base
    planning re-plans a swing whose MPC footstep cannot catch the robot. advance(sim, seconds): runs the closed loop
    for one MPC period (default: sim.advance, as fast as it goes; bench/run.py paces it on the wall clock). See the
    module docstring for the figures."""
    for name, v in (("speed", speed), ("lateral", lateral), ("yaw_rate", yaw_rate)):
        if not math.isfinite(v):
            raise ValueError(f"{name} = {v}: expected a finite number")
    if not duration > start_at:
        raise ValueError(f"duration = {duration}: expected > start_at = {start_at} s")
    if stop_at is not None and not start_at < stop_at < duration:
        raise ValueError(f"stop_at = {stop_at}: expected in (start_at = {start_at}, duration = {duration}) s")
    desc = load_robot(robot)
    params = desc.walking_parameters()
    if liftoff_feedback is not None:
        params.liftoff_feedback = float(liftoff_feedback)
    for key, value in walking.items():
        if key not in WalkingParameters.names():
            raise TypeError(f"run_walk(): unknown walking parameter {key!r}; valid: {WalkingParameters.names()}")
        if value is not None:
            setattr(params, key, tuple(value) if isinstance(value, (list, tuple)) else float(value))
    robot, opts = make_robot(desc, sensor_noise=sensor_noise, noise_scale=noise_scale, latency_ticks=latency_ticks,
                             seed=seed)
    cfg, config_source = controller_config(desc, robot, config, momentum_coordination=momentum_coordination,
                                           angular_momentum_weight_scale=angular_momentum_weight_scale,
                                           embedded_motion=embedded_motion, posture_wave=posture_wave,
                                           vibration_damping=vibration_damping, gmc=gmc, wbc_solver=wbc_solver)
    wcfg = walking_reference_config(desc, cfg, params, min_touchdown_fraction=min_touchdown_fraction,
                                    zmp_compensation=zmp_compensation, compensation_cutoff=compensation_cutoff,
                                    compensation_max_acceleration=compensation_max_acceleration,
                                    support_base=support_base)
    mcfg = mpc_config(desc, wcfg, params)
    mpc = _core.LipmMpc(mcfg)
    mailbox = _core.PlanMailbox(mcfg.horizon_steps)
    walking = _core.WalkingReference(wcfg, mailbox)
    controller = _core.BalanceController(desc.control_model(), cfg)
    controller.set_reference_source(walking)
    fall = desc.fall_criteria()
    sim = desc.closed_loop(robot, controller)
    sim.set_walking_reference(walking)
    log = _core.ClosedLoopLog()
    scheduler = MpcScheduler(mpc, mailbox, walking, period=mpc_period,
                             command=WalkCommand(speed, lateral, yaw_rate), state_feedback=state_feedback,
                             liftoff_feedback=params.liftoff_feedback, command_acceleration=command_acceleration)
    wall0 = time.perf_counter()
    if not sim.begin(duration, list(pushes), log):
        raise RuntimeError(f"poise sim walk: {sim.summary().fall_reason}")
    started = stopped = False
    changes = sorted(command_changes, key=lambda c: c[0])
    while not sim.finished:
        t = sim.time
        while changes and t >= changes[0][0] - 1e-9:
            scheduler.set_command(changes.pop(0)[1])
        if not started and t >= start_at - 1e-9:
            scheduler.start()
            started = True
        if stop_at is not None and not stopped and t >= stop_at - 1e-9:
            scheduler.stop()
            stopped = True
        scheduler.step()
        (advance or type(sim).advance)(sim, mpc_period)
    wall = time.perf_counter() - wall0
    s = sim.summary()
    summary = {
        "fell": bool(s.fell),
        "fall_reason": s.fall_reason,
        "fall_criteria": fall_criteria_text(fall),
        "robot": desc.name,
        "robot_file": str(desc.path),
        "duration_s": s.duration_s,
        "realtime_factor": s.duration_s / wall if wall > 0 else 0.0,
        "realtime_factor_tick_loop": s.realtime_factor,
        "command": {"speed_mps": speed, "lateral_mps": lateral, "yaw_rate_radps": yaw_rate,
                    "start_s": start_at, "stop_s": stop_at},
        "tick_us": {"median": s.tick_us_median, "p99": s.tick_us_p99},
        "qp_failures": int(s.qp_failures),
        "qp_relaxed_solves": int(s.qp_relaxed_solves),
        "estimator_slips": int(s.estimator_slips),
        "estimator_touchdowns": int(s.estimator_touchdowns),
        "damping_ticks": int(s.damping_ticks),
        "estimator_velocity_rmse_mps": s.estimator_velocity_rmse_mps,
        "command_saturated": bool(scheduler.command_saturated),
        "reachable_command": _command_dict(_core.saturate_walk_command(scheduler.limits,
                                                                       WalkCommand(speed, lateral, yaw_rate))[0]),
        "command_limits": _limits_dict(scheduler.limits),
        "mpc": {"period_s": mpc_period, "solves": scheduler.solves, "not_converged": scheduler.not_converged,
                "saturated_solves": scheduler.saturated_solves, "rate_limited_solves": scheduler.rate_limited_solves,
                "state_feedback": state_feedback, "liftoff_feedback": params.liftoff_feedback,
                "liftoff_solves": scheduler.liftoff_solves,
                "command_acceleration_mps2": command_acceleration,
                "zmp_compensation": zmp_compensation, "compensation_cutoff_hz": wcfg.compensation_cutoff_frequency,
                "solve_us_median": float(np.median(scheduler.solve_s) * 1e6) if scheduler.solve_s else None,
                "plans_used": int(walking.telemetry.plans_used),
                "footsteps_rejected": int(walking.telemetry.footsteps_rejected)},
        "arm_swing_rad_per_m": params.arm_swing,
        "walking_weight_scales": {"com": wcfg.walking_com_weight_scale, "torso": wcfg.walking_torso_weight_scale,
                                  "posture": wcfg.walking_posture_weight_scale,
                                  "waist_posture": wcfg.walking_waist_posture_weight_scale},
        "walking_com_gain_scales": {"sagittal_kp_kd": [wcfg.walking_com_kp_scale_sagittal,
                                                       wcfg.walking_com_kd_scale_sagittal],
                                    "lateral_kp_kd": [wcfg.walking_com_kp_scale_lateral,
                                                      wcfg.walking_com_kd_scale_lateral]},
        "swing_landing": {"target_depth_m": wcfg.swing_target_depth,
                          "depth_per_step_length": wcfg.swing_depth_per_step_length,
                          "depth_step_length_m": wcfg.swing_depth_step_length,
                          "touchdown_descent_speed_mps": wcfg.gait.swing.touchdown_descent_speed,
                          "on_schedule_window_s": wcfg.gait.on_schedule_window,
                          "touchdown_dwell_ticks": wcfg.gait.contact.dwell_ticks},
        "steps": int(walking.telemetry.step_index),
        "support_base": bool(wcfg.support_base.enabled),
        "support_base_steps": int(walking.support_base.steps),
        "pushes": [{"force_N": [float(p.force_world[0]), float(p.force_world[1])], "start_s": p.start,
                    "duration_s": p.duration} for p in pushes],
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
    }
    summary.update(walking_figures(_core.closed_loop_log_arrays(log), mass=robot.total_mass,
                                   height=desc.standing_height, start_at=start_at,
                                   stop_at=stop_at, steady_after=steady_after,
                                   actuator_names=list(robot.actuator_names), leg_motors=left_leg_motors(desc),
                                   knee=desc.spec.legs["left"].knee))
    return WalkResult(summary, log, list(robot.actuator_names), opts.xml, left_leg_motors(desc))


def _command_dict(c) -> dict:
    return {"speed_mps": float(c.forward), "lateral_mps": float(c.lateral), "yaw_rate_radps": float(c.yaw_rate)}


def _limits_dict(l) -> dict:
    """The walking command's limits (poise.WalkCommandLimits, derived from the MPC's configuration)."""
    return {"max_speed_mps": l.max_forward_speed, "max_lateral_mps": l.max_lateral_speed,
            "max_yaw_rate_radps": l.max_yaw_rate, "max_acceleration_mps2": l.max_forward_acceleration,
            "max_lateral_acceleration_mps2": l.max_lateral_acceleration,
            "max_yaw_acceleration_radps2": l.max_yaw_acceleration}


SINGLE_SUPPORT = int(_core.GaitPhase.single_support.value)  # as logged in ClosedLoopLog.gait[0]


def zmp_shift_from_angular_momentum(t: np.ndarray, L: np.ndarray, vz_com: np.ndarray, mass: float,
                                    gravity: float = 9.81, smoothing: float = 0.01) -> np.ndarray:
    """The ZMP's multi-body part [m], (2, n): (−L̇_y, L̇_x) / (m (g + z̈)), with L (3, n) the centroidal angular
    momentum [N·m·s] and vz_com the CoM's vertical velocity [m/s] at times t. The ZMP of the whole robot is
    c − h c̈ / (g + z̈) plus this; the LIPM plans without it. Derivatives by central differences after a
    `smoothing`-second moving average (the simulator's contact solver adds ms-scale noise)."""
    Ls = np.array([_moving_average(x, t, smoothing) for x in L[:2]])
    L_dot = np.gradient(Ls, t, axis=1)
    z_dd = np.gradient(_moving_average(vz_com, t, smoothing), t)
    return np.array([-L_dot[1], L_dot[0]]) / (mass * np.maximum(gravity + z_dd, 0.1 * gravity))


# The spin is normalised by the body's speed: below this [m/s] (walking in place) it is not defined.
MIN_SPIN_SPEED = 0.01


def _max_rms(x: np.ndarray) -> dict:
    """{"max": max |x|, "rms": RMS of x} per row of x (2, n), as lists of floats."""
    return {"max": [float(v) for v in np.abs(x).max(axis=1)],
            "rms": [float(v) for v in np.sqrt((x ** 2).mean(axis=1))]}


def _moving_average(x: np.ndarray, t: np.ndarray, window: float) -> np.ndarray:
    """Centered moving average of samples x at times t over `window` seconds (shrinking at the ends)."""
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    half = max(1, int(round(0.5 * window / dt)))
    c = np.concatenate(([0.0], np.cumsum(x)))
    i = np.arange(x.size)
    lo, hi = np.maximum(i - half, 0), np.minimum(i + half + 1, x.size)
    return (c[hi] - c[lo]) / (hi - lo)


def period_speed(log_arrays: dict, *, period: float = 0.8, after: float = 1.0) -> np.ndarray:
    """The true CoM's horizontal speed [m/s] averaged over `period` seconds (a gait period: the sway averages
    out), from `after` seconds on, of a log (poise.closed_loop_log_arrays)."""
    t, v = log_arrays["time"], log_arrays["com_velocity_true"][:2]
    n = int(round(period / float(np.median(np.diff(t)))))
    w = t > after
    kernel = np.ones(n) / n
    return np.hypot(np.convolve(v[0, w], kernel, "valid"), np.convolve(v[1, w], kernel, "valid"))


def base_angular_rate_world(t: np.ndarray, quat: np.ndarray) -> np.ndarray:
    """(3, n) world angular velocity [rad/s] of a base orientation log quat (4, n; w, x, y, z): twice the vector
    part of q_k ⊗ q_{k−1}* over each tick (the first column repeats the second)."""
    w0, v0 = quat[0, :-1], quat[1:, :-1]
    w1, v1 = quat[0, 1:], quat[1:, 1:]
    # vector part of (w1, v1) ⊗ (w0, −v0) = −w1 v0 + w0 v1 − v1 × v0
    vec = -w1 * v0 + w0 * v1 - np.cross(v1.T, v0.T).T
    sign = np.sign(w1 * w0 + np.sum(v1 * v0, axis=0))  # the shorter way round
    rate = 2.0 * sign * vec / np.maximum(np.diff(t), 1e-12)
    return np.concatenate([rate[:, :1], rate], axis=1) if rate.shape[1] else np.zeros((3, t.size))


def left_leg_motors(robot) -> tuple:
    """The left leg's actuators: its joints, a parallel ankle's two motors in place of its pitch and roll."""
    leg = robot.spec.legs["left"]
    ankle = leg.ankle.motors if leg.ankle.kind == "parallel" else (leg.ankle.pitch, leg.ankle.roll)
    return (leg.hip_yaw, leg.hip_roll, leg.hip_pitch, leg.knee) + tuple(ankle)


def walking_figures(a: dict, *, mass: float, height: float, start_at: float,
                    stop_at: float | None, steady_after: float, actuator_names=(), leg_motors=(),
                    knee: str | None = None) -> dict:
    """The walking figures of a log (poise.closed_loop_log_arrays), see the module docstring."""
    t = a["time"]
    t0 = start_at + steady_after
    t1 = stop_at if stop_at is not None else (t[-1] if t.size else 0.0)
    win = (t >= t0) & (t <= t1)
    out = {"steady_window_s": [float(t0), float(t1)]}
    if win.sum() < 100:
        out.update({"speed_mps": None, "zmp_err_max_mm": None, "zmp_err_rms_mm": None,
                    "zmp_err_angular_momentum_mm": None, "com_std_mm": None,
                    "spin_dimensionless_max": None, "spin_dimensionless_components_max": None,
                    "angular_excursion_deg": None, "com_velocity_mps": None,
                    "gait_period_s": None, "left_leg_torque_range_Nm": None,
                    "left_knee_impact_peak_Nm": None, "com_std_uncorrected_mm": None,
                    "angular_excursion_per_cycle_deg": None, "single_support_base_rate_rms_deg_s": None,
                    "note": "steady window shorter than 0.1 s (fell early or short run)"})
        return out
    com, vcom = a["com_true"][:, win], a["com_velocity_true"][:, win]
    tw = t[win]
    heading = np.array([1.0, 0.0])
    out["speed_mps"] = float(heading @ (com[:2, -1] - com[:2, 0]) / (tw[-1] - tw[0]))
    ss = win & (a["gait"][0] == SINGLE_SUPPORT)
    if ss.any():
        e = 1000.0 * (a["zmp_measured"][:2, ss] - a["zmp_ref"][:2, ss])
        stats = _max_rms(e)
        out["zmp_err_max_mm"], out["zmp_err_rms_mm"] = stats["max"], stats["rms"]
        p_l = 1000.0 * zmp_shift_from_angular_momentum(t, a["angular_momentum_true"], a["com_velocity_true"][2],
                                                        mass)[:, ss]
        out["zmp_err_angular_momentum_mm"] = {"angular_momentum": _max_rms(p_l), "rest": _max_rms(e - p_l)}
    else:
        out["zmp_err_max_mm"] = out["zmp_err_rms_mm"] = out["zmp_err_angular_momentum_mm"] = None
    # the residual oscillation (MAHRU-R §IV-A): the pelvis's true roll and pitch rates in single support, which
    # the walking references hold at zero
    w_base = base_angular_rate_world(t, a["base_quat_true"])
    out["single_support_base_rate_rms_deg_s"] = (
        [float(np.degrees(np.sqrt(np.mean(w_base[i, ss] ** 2)))) for i in (0, 1)] if ss.any() else None)
    # gait period: time between touchdowns of the same foot (0.8 s nominal if too few steps)
    steps = a["gait"][1]
    td = np.flatnonzero(np.diff(steps) > 0) + 1
    td_t = t[td]
    td_t = td_t[(td_t >= t0) & (td_t <= t1)]
    out["gait_period_s"] = float(2.0 * np.diff(td_t).mean()) if td_t.size >= 3 else None
    period = out["gait_period_s"] or 0.8
    # true CoM − reference. The reference lives in the estimator's world frame, whose horizontal
    # position and yaw drift slowly (unobservable: decimetres over a minute, and with the yaw drift the
    # path curves, so a linear detrend leaves most of it). That drift is removed as the moving average
    # of (estimate − truth) over two gait periods; the estimator's faster errors stay in the figure.
    ec = 1000.0 * (com[:2] - a["com_ref"][:2, win])
    drift = 1000.0 * (a["com_est"][:2, win] - com[:2])
    out["com_std_mm"] = [float((e + _moving_average(d, tw, 2.0 * period)).std()) for e, d in zip(ec, drift)]
    out["com_std_uncorrected_mm"] = [float((e - np.polyval(np.polyfit(tw, e, 1), tw)).std()) for e in ec]
    L = a["angular_momentum_true"][:, win]
    body_speed = float(np.linalg.norm(com[:2, -1] - com[:2, 0]) / (tw[-1] - tw[0]))
    scale = mass * height * body_speed
    moving = body_speed >= MIN_SPIN_SPEED
    out["spin_dimensionless_components_max"] = [float(x) for x in np.abs(L).max(axis=1) / scale] if moving else None
    out["spin_dimensionless_max"] = float(np.linalg.norm(L, axis=0).max() / scale) if moving else None
    w = a["whole_body_angular_velocity_true"][:, win]
    dt = np.diff(tw, prepend=tw[0])
    theta = np.cumsum(w * dt, axis=1)
    exc = []
    for i in (1, 0, 2):  # sagittal (about y), coronal (about x), transverse (about z)
        p = np.polyfit(tw, theta[i], 1)
        exc.append(float(np.degrees(np.abs(theta[i] - np.polyval(p, tw)).max())))
    out["angular_excursion_deg"] = exc
    # the same with θ's moving average over one gait period removed instead of a linear trend: the
    # excursion within a gait cycle, without the heading's slow drift (the estimator's yaw drift turns
    # the true robot by a few degrees a minute, which a linear trend does not follow)
    out["angular_excursion_per_cycle_deg"] = [
        float(np.degrees(np.abs(theta[i] - _moving_average(theta[i], tw, period)).max())) for i in (1, 0, 2)]
    out["com_velocity_mps"] = {ax: [float(vcom[i].max()), float(vcom[i].min())] for i, ax in enumerate("xyz")}
    # Parallel Ankle Kinematics and Momentum Coordination §5's torque profiles: the left leg's motor commands [min, max] and the knee's
    # extreme within 50 ms after a left touchdown (the paper's "knee peak at impact")
    if actuator_names:
        rows = {n: i for i, n in enumerate(actuator_names)}
        cmd = a["command"][:, win]
        out["left_leg_torque_range_Nm"] = {n: [float(cmd[rows[n]].min()), float(cmd[rows[n]].max())]
                                           for n in leg_motors if n in rows}
        if knee in rows:
            contact = a["contact"][0]
            td_left = np.flatnonzero(np.diff(contact) > 0.5) + 1
            td_left = td_left[(t[td_left] >= t0) & (t[td_left] <= t1 - 0.05)]
            knee_cmd = a["command"][rows[knee]]
            peaks = [knee_cmd[i:i + 50][np.argmax(np.abs(knee_cmd[i:i + 50]))] for i in td_left]
            out["left_knee_impact_peak_Nm"] = ([float(np.median(peaks)), float(min(peaks, key=abs)),
                                                float(max(peaks, key=abs))] if peaks else None)
    return out


def write_outputs(result: WalkResult, out: pathlib.Path, *, video: bool = False) -> list:
    """summary.json, log.parquet, qpos_frames.parquet, walk.png, torques.png (+ walk.mp4). Returns the names."""
    from . import log as logio

    out.mkdir(parents=True, exist_ok=True)
    written = logio.write_log(result.log, result.actuator_names, out,
                              metadata={"summary": result.summary, "robot": result.summary.get("robot", ""),
                                        "mjcf": result.xml},
                              walking=True)
    cols = logio.read_log(out / "log.parquet")
    written.append(_plot_walk(cols, out / "walk.png"))
    written.append(_plot_torques(cols, result.leg_motors, out / "torques.png"))
    outputs = {"log": "log.parquet", "qpos_frames": "qpos_frames.parquet", "plots": ["walk.png", "torques.png"],
               "log_rows": int(cols["t_s"].size)}
    result.summary["outputs"] = outputs
    error = None
    if video:
        from .video import render_log_video
        outputs["video"] = render_log_video(result.log, result.xml, out / "walk.mp4")
        if "error" in outputs["video"]:
            error = RuntimeError(outputs["video"]["error"])
        else:
            written.append("walk.mp4")
    (out / "summary.json").write_text(json.dumps(result.summary, indent=2))
    if error is not None:
        raise error
    return ["summary.json", *written]


def _plot_walk(c: dict, path: pathlib.Path) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .log import GAIT_PHASE
    from .stand import _save_figure

    t = c["t_s"]
    fig, ax = plt.subplots(3, 2, figsize=(14, 10), constrained_layout=True)
    for k, axis in enumerate("xy"):
        a = ax[0, k]
        a.plot(t, c[f"zmp_ref_{axis}_m"], color="k", lw=1.0, label="ZMP reference (plan)")
        a.plot(t, c[f"zmp_meas_{axis}_m"], color="tab:red", lw=0.7, label="ZMP measured (F/T)")
        a.plot(t, c[f"com_true_{axis}_m"], color="tab:blue", lw=0.8, label="CoM (true)")
        a.set_title(f"ZMP {axis}: reference vs measured")
        a.set_ylabel("m")
        a.legend(fontsize=8)
    for k, axis in enumerate("xyz"):
        a = ax[1 + k // 2, k % 2]
        a.plot(t, c[f"com_vel_true_{axis}_mps"], label=f"true v{axis}")
        a.plot(t, c[f"com_vel_ref_{axis}_mps"], ls="--", label=f"reference v{axis}")
        a.set_title(f"CoM velocity {axis}")
        a.set_ylabel("m/s")
        a.legend(fontsize=8)
    a = ax[2, 1]
    phases = ", ".join(f"{k} {name}" for k, name in GAIT_PHASE.items())
    a.plot(t, c["gait_phase"], lw=0.8, label=f"gait phase ({phases})")
    a.plot(t, c["contact_left"] + 5, lw=0.8, label="left contact (+5)")
    a.plot(t, c["contact_right"] + 7, lw=0.8, label="right contact (+7)")
    a.set_title("gait")
    a.legend(fontsize=8)
    return _save_figure(fig, ax, c, path)


def _plot_torques(c: dict, names, path: pathlib.Path) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n for n in names if f"cmd_{n}_Nm" in c]
    fig, ax = plt.subplots(len(names), 1, figsize=(12, 2.0 * len(names)), sharex=True, constrained_layout=True)
    t = c["t_s"]
    for a, name in zip(np.atleast_1d(ax), names):
        a.plot(t, c[f"cmd_{name}_Nm"], lw=0.8)
        a.set_ylabel("N·m")
        a.set_title(f"{name} (motor torque command)", fontsize=9)
    np.atleast_1d(ax)[-1].set_xlabel("t [s]")
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name
