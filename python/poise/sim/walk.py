"""`poise sim walk`: pa45 walking in MuJoCo on its own estimator.

The 1 kHz tick is C++ (poise.ClosedLoopSimulation: MuJoCo step +
BalanceController with a WalkingReference attached); between chunks of one MPC
period the Python scheduler (poise.mpc.MpcScheduler) solves the LIPM MPC from
the tick's MpcRequest (estimated CoM, the foot holding the ZMP, τ) and posts
the plan to the PlanMailbox. Ground truth is used only for the evaluation.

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
  spin_dimensionless_max  max |L_CM| / (m·H·V) (seed 003 §II-A), H the robot's
                          height, V the commanded speed (0: walking in place → null)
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
                          (seed 000 §5's torque profiles; the ankle's two crank motors included)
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
from ..robots import pa45
from .stand import controller_config, make_robot


WALKING_COM_LOWERING = 0.04  # [m] pa45's crouch while walking (see walking_reference_config)
WALKING_TORSO_WEIGHT_SCALE = 1.0 / 30.0  # w_torso 30 → 1 while walking (see walking_reference_config)
WALKING_POSTURE_WEIGHT_SCALE = 0.01      # w_posture 1 → 0.01 while walking
WALKING_COM_WEIGHT_SCALE = 3.0           # w_com 100 → 300 while walking
# factors on the CoM law's (kp_com, kd_com) = (100 /s², 20 /s) while walking, along the heading
# (sagittal) and across it (lateral): (25, 4) along, (16, 8) across (see walking_reference_config)
WALKING_COM_GAIN_SCALE_SAGITTAL = (0.25, 0.2)
WALKING_COM_GAIN_SCALE_LATERAL = (0.16, 0.4)
SWING_TARGET_DEPTH = 0.0        # [m] the swing target below the support sole (see walking_reference_config)
TOUCHDOWN_DESCENT_SPEED = 0.3   # [m/s] the swing foot's descent at its planned touchdown
ON_SCHEDULE_WINDOW = 0.03       # [s] a landing this close before T is the touchdown, on schedule (ditto)
SWING_DEPTH_PER_STEP_LENGTH = 0.04  # [m/m] steps longer than SWING_DEPTH_STEP_LENGTH land deeper
SWING_DEPTH_STEP_LENGTH = 0.2       # [m] (0.48 m/s: 0.19 m steps, 5 mm; 0.8 m/s: 0.32 m, 9.8 mm)
# [rad/m] pa45's default arm swing (arm_swing_posture): with the soft walking posture it follows and
# halves the transverse excursion per gait cycle at 0.48 m/s (4.1° → 2.5°, L_z RMS 0.26 → 0.15 N·m·s)
# with or without momentum coordination (issue 4 note, fifth session)
ARM_SWING = 2.0


def crouch_posture_offset(desc, lowering: float) -> np.ndarray:
    """pa45's posture change (control-model joint order) that lowers the hips by `lowering` [m] with the
    feet flat under them: the knee flexes by Δκ (hip–ankle distance d = √(l₁² + l₂² + 2 l₁ l₂ cos κ)),
    the hip and the ankle pitch each take −Δκ/2 (pa45's zero posture is the standing crouch)."""
    p = desc.params
    l1, l2, k0 = p.thigh_length, p.shank_length, p.knee_flexion_nominal
    d0 = math.sqrt(l1 * l1 + l2 * l2 + 2 * l1 * l2 * math.cos(k0))
    d1 = d0 - lowering
    k1 = math.acos(max(-1.0, min(1.0, (d1 * d1 - l1 * l1 - l2 * l2) / (2 * l1 * l2))))
    dk = k1 - k0
    names = list(desc.control_model().joint_names)
    out = np.zeros(len(names))
    for side in ("left", "right"):
        out[names.index(f"{side}_knee")] = dk
        out[names.index(f"{side}_hip_pitch")] = -0.5 * dk
        out[names.index(f"{side}_ankle_pitch")] = -0.5 * dk
    return out


def arm_swing_posture(desc, gain: float) -> np.ndarray:
    """pa45's WalkingReferenceConfig.arm_swing (control-model joint order) for `gain` [rad/m]: each
    shoulder pitches forward as the other side's foot leads (pa45's shoulder pitch is about +y, so
    forward is negative). ±0.19 m of lead at 0.48 m/s and gain 2 swing the arms ±22°."""
    if not (math.isfinite(gain) and abs(gain) <= 5.0):
        raise ValueError(f"arm_swing = {gain}: expected a gain in [-5, 5] rad/m")
    names = list(desc.control_model().joint_names)
    out = np.zeros(len(names))
    out[names.index("left_shoulder_pitch")] = -gain
    out[names.index("right_shoulder_pitch")] = gain
    return out


def walking_reference_config(desc, cfg, *, single_support: float = 0.3, double_support: float = 0.1,
                             min_touchdown_fraction: float = 1.0, com_lowering: float = WALKING_COM_LOWERING,
                             zmp_compensation: float = 0.0, compensation_cutoff: float | None = None,
                             compensation_max_acceleration: float | None = None, arm_swing: float = ARM_SWING,
                             torso_weight_scale: float = WALKING_TORSO_WEIGHT_SCALE,
                             posture_weight_scale: float = WALKING_POSTURE_WEIGHT_SCALE,
                             com_weight_scale: float = WALKING_COM_WEIGHT_SCALE,
                             com_gain_scale_sagittal=WALKING_COM_GAIN_SCALE_SAGITTAL,
                             com_gain_scale_lateral=WALKING_COM_GAIN_SCALE_LATERAL,
                             swing_target_depth: float = SWING_TARGET_DEPTH,
                             touchdown_descent_speed: float = TOUCHDOWN_DESCENT_SPEED,
                             on_schedule_window: float = ON_SCHEDULE_WINDOW):
    """pa45's WalkingReferenceConfig for the controller configuration `cfg` (force scale in the WBC's unit).
    arm_swing: shoulder-pitch swing [rad per m of the right foot's lead] (arm_swing_posture).
    torso_weight_scale / posture_weight_scale / com_weight_scale: factors on the WBC's w_torso /
    w_posture / w_com while walking (1, 1, 1: the standing weights).
    com_gain_scale_sagittal / _lateral: (kp, kd) factors on the WBC's CoM gains along / across the
    heading while walking ((1, 1): the standing gains).
    swing_target_depth [m] / touchdown_descent_speed [m/s] / on_schedule_window [s]: the swing foot's landing
    (below).
    compensation_cutoff / compensation_max_acceleration: None keeps WalkingReferenceConfig's defaults."""
    w = _core.WalkingReferenceConfig()
    g = w.gait
    g.full_normal_force = cfg.wbc.max_normal_force
    g.single_support_duration, g.double_support_duration = single_support, double_support
    w.step_duration = single_support + double_support
    # Touchdown: the swing foot meets the ground moving down (0.3 m/s at T) toward a target at the
    # support sole's height, and the F/T detector accepts one tick above 30 N (the sole plate below
    # the sensor reads < 12 N of inertia while swinging; at the 60 N default the swing task's few-mm
    # error could not press that hard on time and every touchdown came 50–100 ms late).
    # pa45's feet land heel first (toe up ~3°: the swing task's lag under the actuators' friction and
    # damping), ~10 ms before T. A contact within 30 ms of T is the touchdown (on_schedule_window):
    # the contact switches at once and the double support absorbs the advance, so the lift-off and
    # the LIPM's ZMP switch keep their times. Before, the scheduler waited for T (min_touchdown_fraction
    # 1: accepting a contact early moves the whole schedule earlier every step, which the MPC repaid
    # with ever wider steps, in place 0.18 → 0.29 m in 8 steps), and meanwhile the WBC planned the
    # landed foot as free: the swing task pressed it at ~60 N, which moved the measured ZMP ~28 mm
    # toward it. With the window, one tick of detection (dwell 1) and the target at the ground
    # plane, the swing foot carries ≤ 12 N in single support; 20 s at 0.48 m/s: ZMP max y 28.2 →
    # 11.1 mm, RMS 5.3 → 4.3 mm. Each part was needed: without the window 27.3 mm, at 2 ticks of
    # dwell 31.1 mm, with the target 5 mm below the floor (the old depth) 38.7 mm (issue-4 note,
    # eighth session). A slower descent (0.1–0.2 m/s) softened the impact but landed late whenever
    # the foot was a few mm high, and fell within 4 s at 0.48 m/s.
    # Longer steps still land deeper (+4 mm per 0.1 m beyond 0.2 m, the walk's speed sweep).
    sw = g.swing
    sw.touchdown_descent_speed = touchdown_descent_speed
    # x, y and yaw reach the target at 0.95 T: the descent meets the ground before T, and a foot that
    # lands while it still moves forward stops short (7–16 mm a step at 0.48 m/s, which the MPC
    # repaid with a 0.52 m/s gait).
    sw.horizontal_finish_phase = 0.95
    g.swing = sw
    ct = g.contact
    ct.force_on, ct.force_off, ct.dwell_ticks = 30.0, 15.0, 1
    g.contact = ct
    # Other contacts count only once T is up (a scuff is not a landing); a late touchdown extends
    # the swing (late descent).
    g.min_touchdown_fraction = min_touchdown_fraction
    g.on_schedule_window = on_schedule_window
    w.gait = g
    w.swing_target_depth = swing_target_depth
    w.swing_depth_per_step_length = SWING_DEPTH_PER_STEP_LENGTH
    w.swing_depth_step_length = SWING_DEPTH_STEP_LENGTH
    w.max_normal_force = cfg.wbc.max_normal_force
    # Walking crouch: standing, pa45's legs are 2.9 mm short of the knee guard (hip–ankle 0.6955 m,
    # λL = 0.698 m), so a foot 0.1 m ahead or behind is out of reach at the standing height and
    # the WBC dropped and vaulted the CoM every step. 4 cm lower reaches ±0.21 m with the leg
    # still inside the guard (steps of 0.42 m). The LIPM plans at the walking height.
    w.walking_com_lowering = com_lowering
    w.z_com = desc.params.com_height - com_lowering
    w.posture_offset_walking = crouch_posture_offset(desc, com_lowering)
    if arm_swing != 0.0:
        w.arm_swing = arm_swing_posture(desc, arm_swing)
    # Soft torso and posture while walking (w_torso 30 → 1, w_posture 1 → 0.01, blended in over the start):
    # the rigid torso sent the swing leg's whole reaction (L̇_y ±87 N·m at 0.48 m/s) through the stance
    # hip to the ankle, pinning the CoP at the toe, and the posture held the stance leg against the CoM
    # task, pinning it at the inner edge. Softened, the torso and arms take part of the swing's momentum
    # (L̇_y ±26 N·m): 60 s at 0.48 m/s, arms held, ZMP RMS x / y 65.5 / 35.7 → 42.4 / 20.6 mm, CoM std
    # 3.4 / 6.7 → 2.2 / 3.0 mm, spin 0.115 → 0.042 (issue 4 note, fifth session). Standing keeps its
    # weights: with these, a 20 N·s sideways push slid the unloaded foot 25 mm (2 mm at the standing ones).
    w.walking_torso_weight_scale = torso_weight_scale
    w.walking_posture_weight_scale = posture_weight_scale
    # ... and a firmer CoM task (w_com 100 → 300): with the torso sharing the swing leg's momentum the
    # CoM did not get the acceleration the LIPM plans (asked −0.4, got +0.7 m/s² early in single
    # support); at 300 the ZMP error in x at 0.48 m/s fell from RMS 44 to 22 mm, with or without momentum
    # coordination. Standing at 300 slowed the torso attitude law's return after a push.
    w.walking_com_weight_scale = com_weight_scale
    # ... but softer CoM gains along the heading (kp 100 → 25 /s², kd 20 → 6 /s). In single support the
    # ZMP is the CoM's acceleration: c − (z/g) c̈ − L̇_y/(m g). The CoM wobbles ±1 mm, ±17 mm/s about
    # the plan at the step frequency (the double support's and the swing leg's momentum), and at the
    # standing gains the CoM law answered with up to ±0.5 m/s², i.e. ±40 mm of CoP off the plan, in a
    # pattern repeated every step (its step-to-step std 1–5 mm). At (25, 6) the CoM's std grows by
    # ~0.3 mm and the ZMP error in x falls (20 s at 0.48 m/s: max 38 → 13 mm, RMS 20 → 6 mm; kd mattered
    # most: kp 25 with kd 14 gave max 24 mm). Across the heading (25, 10): with the standing gains there
    # the x error stayed (max 25 mm) and y rose (RMS 9.5 → 12 mm); (25, 10) gave y RMS 7.2 mm, (25, 6)
    # 7.6 mm, (100, 10) 23 mm (and fell at 0.8 m/s).
    # Re-tuned once the landings came on schedule (eighth session, 60 s at 0.48 m/s): (25, 4) along and
    # (16, 8) across give ZMP max 8.7 / 10.6 mm against 12.0 / 13.7 mm at (25, 6) / (25, 10); x stays
    # < 10 mm only at kd 4 (kd 5: 10.4 mm). Trade: 0.9 m/s (0.46 m steps) fell in 2 of 6 runs perturbed
    # at round-off level, against 0 of 6 at the previous factors (1.0 m/s: 0 of 6 both).
    w.walking_com_kp_scale_sagittal, w.walking_com_kd_scale_sagittal = com_gain_scale_sagittal
    w.walking_com_kp_scale_lateral, w.walking_com_kd_scale_lateral = com_gain_scale_lateral
    w.zmp_offset_sole = np.array([desc.params.com_forward, 0.0])
    w.angular_momentum_compensation = zmp_compensation
    if compensation_cutoff is not None:
        w.compensation_cutoff_frequency = compensation_cutoff
    if compensation_max_acceleration is not None:
        w.compensation_max_acceleration = compensation_max_acceleration
    return w


def mpc_config(desc, walking_cfg, *, max_step_length: float | None = None):
    m = _core.LipmMpcConfig()
    if max_step_length is not None:
        m.max_step_length = max_step_length
    m.z_com = walking_cfg.z_com
    m.step_duration = walking_cfg.gait.single_support_duration + walking_cfg.gait.double_support_duration
    m.step_width = 2.0 * desc.params.hip_width
    # the largest footstep yaw from the previous foot: one hip's yaw range (each hip turns about half
    # the step's yaw, the pelvis heading along the feet's mean; the other half is kept for its lag)
    lo, hi = desc.joint_limits()["left_hip_yaw"]["range"]
    m.max_step_yaw = min(-lo, hi)
    return m


@dataclass
class WalkResult:
    summary: dict
    log: object
    actuator_names: list = field(default_factory=list)
    xml: str = ""


def run_walk(speed: float, duration: float, *, lateral: float = 0.0, yaw_rate: float = 0.0, pushes=(),
             sensor_noise: bool = True, seed: int = 1, config=None, momentum_coordination: bool = True,
             mpc_period: float = 0.01, start_at: float = 0.5, stop_at: float | None = None,
             steady_after: float = 2.0, state_feedback: float = 0.0, liftoff_feedback: float = 0.0,
             single_support: float = 0.3,
             double_support: float = 0.1, max_step_length: float | None = None,
             min_touchdown_fraction: float = 1.0, com_lowering: float = WALKING_COM_LOWERING,
             zmp_compensation: float = 0.0, compensation_cutoff: float | None = None,
             compensation_max_acceleration: float | None = None, arm_swing: float = ARM_SWING,
             command_acceleration: float | None = None, torso_weight_scale: float = WALKING_TORSO_WEIGHT_SCALE,
             posture_weight_scale: float = WALKING_POSTURE_WEIGHT_SCALE,
             com_weight_scale: float = WALKING_COM_WEIGHT_SCALE,
             com_gain_scale_sagittal=WALKING_COM_GAIN_SCALE_SAGITTAL,
             com_gain_scale_lateral=WALKING_COM_GAIN_SCALE_LATERAL, swing_target_depth: float = SWING_TARGET_DEPTH,
             touchdown_descent_speed: float = TOUCHDOWN_DESCENT_SPEED,
             on_schedule_window: float = ON_SCHEDULE_WINDOW, command_changes=()) -> WalkResult:
    """Walk at (speed, lateral) [m/s] and yaw_rate [rad/s] for `duration` simulated seconds (start command at
    `start_at`, optional stop command at `stop_at`; command_changes: (time [s], WalkCommand) pairs, each
    set at that time). See the module docstring for the figures."""
    for name, v in (("speed", speed), ("lateral", lateral), ("yaw_rate", yaw_rate)):
        if not math.isfinite(v):
            raise ValueError(f"{name} = {v}: expected a finite number")
    if not duration > start_at:
        raise ValueError(f"duration = {duration}: expected > start_at = {start_at} s")
    if stop_at is not None and not start_at < stop_at < duration:
        raise ValueError(f"stop_at = {stop_at}: expected in (start_at = {start_at}, duration = {duration}) s")
    desc = pa45()
    robot, opts = make_robot(desc, sensor_noise=sensor_noise, seed=seed)
    cfg, config_source = controller_config(desc, robot, config, momentum_coordination=momentum_coordination)
    wcfg = walking_reference_config(desc, cfg, single_support=single_support, double_support=double_support,
                                    min_touchdown_fraction=min_touchdown_fraction, com_lowering=com_lowering,
                                    zmp_compensation=zmp_compensation, compensation_cutoff=compensation_cutoff,
                                    compensation_max_acceleration=compensation_max_acceleration,
                                    arm_swing=arm_swing, torso_weight_scale=torso_weight_scale,
                                    posture_weight_scale=posture_weight_scale, com_weight_scale=com_weight_scale,
                                    com_gain_scale_sagittal=com_gain_scale_sagittal,
                                    com_gain_scale_lateral=com_gain_scale_lateral,
                                    swing_target_depth=swing_target_depth,
                                    touchdown_descent_speed=touchdown_descent_speed,
                                    on_schedule_window=on_schedule_window)
    mcfg = mpc_config(desc, wcfg, max_step_length=max_step_length)
    mpc = _core.LipmMpc(mcfg)
    mailbox = _core.PlanMailbox(mcfg.horizon_steps)
    walking = _core.WalkingReference(wcfg, mailbox)
    controller = _core.BalanceController(desc.control_model(), cfg)
    controller.set_reference_source(walking)
    sim = _core.ClosedLoopSimulation(robot, controller)
    sim.set_walking_reference(walking)
    log = _core.ClosedLoopLog()
    scheduler = MpcScheduler(mpc, mailbox, walking, period=mpc_period,
                             command=WalkCommand(speed, lateral, yaw_rate), state_feedback=state_feedback,
                             liftoff_feedback=liftoff_feedback, command_acceleration=command_acceleration)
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
        sim.advance(mpc_period)
    wall = time.perf_counter() - wall0
    s = sim.summary()
    summary = {
        "fell": bool(s.fell),
        "fall_reason": s.fall_reason,
        "fall_criteria": "pelvis below 0.55 m, pelvis tilt > 0.7 rad, or a non-sole body touching the floor",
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
                "state_feedback": state_feedback, "liftoff_feedback": liftoff_feedback,
                "liftoff_solves": scheduler.liftoff_solves,
                "command_acceleration_mps2": command_acceleration,
                "zmp_compensation": zmp_compensation, "compensation_cutoff_hz": wcfg.compensation_cutoff_frequency,
                "solve_us_median": float(np.median(scheduler.solve_s) * 1e6) if scheduler.solve_s else None,
                "plans_used": int(walking.telemetry.plans_used),
                "footsteps_rejected": int(walking.telemetry.footsteps_rejected)},
        "arm_swing_rad_per_m": arm_swing,
        "walking_weight_scales": {"com": wcfg.walking_com_weight_scale, "torso": wcfg.walking_torso_weight_scale,
                                  "posture": wcfg.walking_posture_weight_scale},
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
        "pushes": [{"force_N": [float(p.force_world[0]), float(p.force_world[1])], "start_s": p.start,
                    "duration_s": p.duration} for p in pushes],
        "sensor_noise": sensor_noise,
        "config": config_source,
        "momentum_coordination": bool(cfg.momentum.enabled),
    }
    summary.update(walking_figures(_core.closed_loop_log_arrays(log), mass=robot.total_mass,
                                   height=desc.standing_height, speed_cmd=speed, start_at=start_at,
                                   stop_at=stop_at, steady_after=steady_after,
                                   actuator_names=list(robot.actuator_names)))
    return WalkResult(summary, log, list(robot.actuator_names), opts.xml)


def _command_dict(c) -> dict:
    return {"speed_mps": float(c.forward), "lateral_mps": float(c.lateral), "yaw_rate_radps": float(c.yaw_rate)}


def _limits_dict(l) -> dict:
    """The walking command's limits (poise.WalkCommandLimits, derived from the MPC's configuration)."""
    return {"max_speed_mps": l.max_forward_speed, "max_lateral_mps": l.max_lateral_speed,
            "max_yaw_rate_radps": l.max_yaw_rate, "max_acceleration_mps2": l.max_forward_acceleration,
            "max_lateral_acceleration_mps2": l.max_lateral_acceleration,
            "max_yaw_acceleration_radps2": l.max_yaw_acceleration}


SINGLE_SUPPORT = 2  # GaitPhase.single_support as logged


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


LEFT_LEG_MOTORS = ("left_hip_yaw", "left_hip_roll", "left_hip_pitch", "left_knee", "left_ankle_crank_a",
                   "left_ankle_crank_b")


def walking_figures(a: dict, *, mass: float, height: float, speed_cmd: float, start_at: float,
                    stop_at: float | None, steady_after: float, actuator_names=()) -> dict:
    """The walking figures of a log (poise.closed_loop_log_arrays), see the module docstring."""
    t = a["time"]
    t0 = start_at + steady_after
    t1 = stop_at if stop_at is not None else (t[-1] if t.size else 0.0)
    win = (t >= t0) & (t <= t1)
    out = {"steady_window_s": [float(t0), float(t1)]}
    if win.sum() < 100:
        out.update({"speed_mps": None, "zmp_err_max_mm": None, "zmp_err_rms_mm": None,
                    "zmp_err_angular_momentum_mm": None, "com_std_mm": None,
                    "spin_dimensionless_max": None, "angular_excursion_deg": None, "com_velocity_mps": None,
                    "gait_period_s": None, "left_leg_torque_range_Nm": None,
                    "left_knee_impact_peak_Nm": None, "com_std_uncorrected_mm": None,
                    "angular_excursion_per_cycle_deg": None, "note": "steady window shorter than 0.1 s (fell early or short run)"})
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
    # gait period: time between touchdowns of the same foot (0.8 s nominal if too few steps)
    steps = a["gait"][1]
    td = np.flatnonzero(np.diff(steps) > 0) + 1
    td_t = t[td]
    td_t = td_t[(td_t >= t0) & (td_t <= t1)]
    out["gait_period_s"] = float(2.0 * np.diff(td_t).mean()) if td_t.size >= 3 else None
    period = out["gait_period_s"] or 0.8
    # true CoM − reference. The reference lives in the estimator's world frame, whose horizontal
    # position and yaw drift slowly (unobservable: 0.1–0.35 m over 60 s, and with the yaw drift the
    # path curves, so a linear detrend leaves most of it). That drift is removed as the moving average
    # of (estimate − truth) over two gait periods; the estimator's faster errors stay in the figure.
    ec = 1000.0 * (com[:2] - a["com_ref"][:2, win])
    drift = 1000.0 * (a["com_est"][:2, win] - com[:2])
    out["com_std_mm"] = [float((e + _moving_average(d, tw, 2.0 * period)).std()) for e, d in zip(ec, drift)]
    out["com_std_uncorrected_mm"] = [float((e - np.polyval(np.polyfit(tw, e, 1), tw)).std()) for e in ec]
    L = a["angular_momentum_true"][:, win]
    out["spin_dimensionless_max"] = (float(np.linalg.norm(L, axis=0).max() / (mass * height * abs(speed_cmd)))
                                     if abs(speed_cmd) > 1e-6 else None)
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
    # seed 000 §5's torque profiles: the left leg's motor commands [min, max] and the knee's
    # extreme within 50 ms after a left touchdown (the paper's "knee peak at impact")
    if actuator_names:
        rows = {n: i for i, n in enumerate(actuator_names)}
        cmd = a["command"][:, win]
        out["left_leg_torque_range_Nm"] = {n: [float(cmd[rows[n]].min()), float(cmd[rows[n]].max())]
                                           for n in LEFT_LEG_MOTORS if n in rows}
        if "left_knee" in rows:
            contact = a["contact"][0]
            td_left = np.flatnonzero(np.diff(contact) > 0.5) + 1
            td_left = td_left[(t[td_left] >= t0) & (t[td_left] <= t1 - 0.05)]
            knee = a["command"][rows["left_knee"]]
            peaks = [knee[i:i + 50][np.argmax(np.abs(knee[i:i + 50]))] for i in td_left]
            out["left_knee_impact_peak_Nm"] = ([float(np.median(peaks)), float(min(peaks, key=abs)),
                                                float(max(peaks, key=abs))] if peaks else None)
    return out


def write_outputs(result: WalkResult, out: pathlib.Path, *, video: bool = False) -> list:
    """summary.json, log.parquet, qpos_frames.parquet, walk.png, torques.png (+ walk.mp4). Returns the names."""
    from . import log as logio

    out.mkdir(parents=True, exist_ok=True)
    written = logio.write_log(result.log, result.actuator_names, out,
                              metadata={"summary": result.summary, "robot": "pa45", "mjcf": "closed"}, walking=True)
    cols = logio.read_log(out / "log.parquet")
    written.append(_plot_walk(cols, out / "walk.png"))
    written.append(_plot_torques(cols, result.actuator_names, out / "torques.png"))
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

    from .stand import _push_windows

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
    a.plot(t, c["gait_phase"], lw=0.8, label="gait phase (0 stand, 1 start, 2 SS, 3 DS, 4 stop)")
    a.plot(t, c["contact_left"] + 5, lw=0.8, label="left contact (+5)")
    a.plot(t, c["contact_right"] + 7, lw=0.8, label="right contact (+7)")
    a.set_title("gait")
    a.legend(fontsize=8)
    for a in ax.ravel():
        a.set_xlabel("t [s]")
        _push_windows(a, c)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path.name


def _plot_torques(c: dict, actuator_names, path: pathlib.Path) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n for n in actuator_names if n.startswith("left_") and any(j in n for j in ("hip", "knee", "ankle"))]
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
