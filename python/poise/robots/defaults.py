"""Controller and walking defaults derived from the robot, so that a new robot needs no tuning to stand and walk.

Every default here is a dimensionless coefficient times a quantity of the robot:

* time: the LIPM's ω = √(g / z_com) [1/s] for the balance gains (kp ∝ ω², kd ∝ ω), and the leg's
  pendulum time √(l / g) for the gait (equal Froude number: robots of every size walk alike);
* length: the leg length l (hip pitch axis → knee → ankle pitch axis, straight) and the sole;
* force: the robot's weight m g.

A robot file's `controller:` and `walking:` sections override any of them (pa45's hand-tuned values
live in its robot.yaml). The coefficients are the dimensionless forms of gains that stood and walked
on poise's robots; the robot-specific parts (joints, soles, ankles, knees, frames) come from the file.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

# Balance gains per ω² (stiffness) and per ω (damping) of the robot's LIPM.
COM_GAINS = (8.7, 5.9)
TORSO_GAINS = (8.7, 5.9)
SWING_GAINS = (34.7, 11.8)
POSTURE_GAINS = (4.3, 2.9)
# Contact forces per robot weight: the minimum normal force a foot in contact keeps, the margin the
# friction pyramid leaves, the most one foot may carry, and the F/T contact thresholds (on, off).
MIN_NORMAL_FORCE = 0.0113
FRICTION_FORCE_MARGIN = 0.0113
MAX_NORMAL_FORCE = 3.4
EKF_CONTACT_FORCE = (0.136, 0.068)
GAIT_CONTACT_FORCE = (0.068, 0.034)
# The CoM task's vertical row against its horizontal ones: the CoP bound |τ| ≤ lever · f_z lets the QP buy
# moment with normal force, which bounces the CoM unless its height is held firmly.
COM_HEIGHT_WEIGHT_RATIO = 30.0
# CoP margin and torsional friction lever per sole half width.
COP_MARGIN = 0.2
TORSIONAL_FRICTION = 0.4
# The friction pyramid stays inside the sole's friction cone: μ_pyramid = min(cap, factor μ).
FRICTION_FACTOR, FRICTION_CAP = 0.8, 0.7
# Gait: step period per √(l/g) (Froude), the single support's share, and per leg length the walking
# crouch, the longest step, the swing apex, and where longer steps start to land deeper.
STEP_PERIOD = 1.476
SINGLE_SUPPORT_SHARE = 0.75
COM_LOWERING = 0.0556
MAX_STEP_LENGTH = 0.347
SWING_APEX = 0.083
SWING_DEPTH_STEP_LENGTH = 0.278
# The swing foot's descent at touchdown per √(g l), and the on-schedule window per √(l/g).
TOUCHDOWN_DESCENT_SPEED = 0.113
ON_SCHEDULE_WINDOW = 0.111
# The gait's other timing per step period: the start's weight shift, the load and unload ramps, the on-time
# touchdown tolerance, the longest late swing, the stop's settling, the latest swing retarget.
GAIT_TIMING = {"start_shift_duration": 1.25, "load_ramp_duration": 0.1, "unload_ramp_duration": 0.1,
               "touchdown_tolerance": 0.05, "max_late_duration": 0.375, "stop_duration": 2.0,
               "min_retarget_time": 0.125}
# A late swing's descent: its speed per √(g l), its acceleration per g, its depth per leg length.
LATE_DESCENT = (0.0376, 0.306, 0.0556)
# The largest footstep yaw a hip's range may give [rad].
MAX_STEP_YAW = math.pi / 4
# The share of the estimated state's error the footsteps correct at each lift-off (poise.mpc.MpcScheduler).
LIFTOFF_FEEDBACK = 0.3
# Momentum coordination moves the upper-body joints that carry at least this share of the robot's mass.
MOMENTUM_JOINT_MASS = 0.05
# Arm swing [rad per leg length of the other foot's lead].
ARM_SWING = 1.44
# The standing recovery step: its swing's shortest and longest duration per walking single support, and its
# reach along the heading and its crouch per leg length.
RECOVERY_SWING = (0.8, 1.5)
RECOVERY_STEP_LENGTH = 0.55
RECOVERY_COM_LOWERING = 0.1
# ... and the CoM speed per √(g l) below which it hands back to standing.
RECOVERY_SETTLE_SPEED = 0.02
# A fall: the base below this fraction of its standing height.
FALL_BASE_HEIGHT = 0.65


@dataclass
class WalkingParameters:
    """The walking configuration's robot-level parameters (SI). Defaults: derive_walking(robot)."""
    single_support: float = 0.3           # [s]
    double_support: float = 0.1           # [s]
    com_lowering: float = 0.04            # [m] the walking crouch below the standing CoM height
    max_step_length: float = 0.25         # [m] the MPC's L_max
    step_width: float = 0.18              # [m] nominal lateral distance between the feet
    min_step_width: float = 0.12          # [m]
    max_step_width: float = 0.36          # [m]
    max_step_yaw: float = 0.6             # [rad] the largest footstep yaw from the previous foot
    liftoff_feedback: float = 0.0         # the MPC starts each single support from x_ref + k (x_est − x_ref)
    swing_apex_height: float = 0.06       # [m]
    arm_swing: float = 2.0                # [rad/m] shoulder pitch per m of the other foot's lead
    torso_weight_scale: float = 1.0 / 30.0
    posture_weight_scale: float = 0.01    # the posture softened while walking, but the waist's:
    waist_posture_weight_scale: float = 1.0  # the joints between the base and the torso hold the pelvis to it
    com_weight_scale: float = 3.0
    com_gain_scale_sagittal: tuple = (0.25, 0.2)   # (kp, kd) factors on the CoM law along the heading
    com_gain_scale_lateral: tuple = (0.16, 0.4)    # ... across it
    swing_target_depth: float = 0.0       # [m] the swing target below the support sole
    swing_depth_per_step_length: float = 0.04  # [m/m] steps longer than swing_depth_step_length land deeper
    swing_depth_step_length: float = 0.2  # [m]
    touchdown_descent_speed: float = 0.3  # [m/s]
    on_schedule_window: float = 0.03      # [s]
    contact_force_on: float = 30.0        # [N] the gait's touchdown threshold
    contact_force_off: float = 15.0       # [N]
    start_shift_duration: float = 0.5     # [s] the start's weight shift onto the stance foot
    load_ramp_duration: float = 0.04      # [s] a landed foot's normal-force bound 0 → full
    unload_ramp_duration: float = 0.04    # [s] ... full → 0 before lift-off
    touchdown_tolerance: float = 0.02     # [s] a touchdown this close to T is on time
    max_late_duration: float = 0.15       # [s] a swing later than this past T times out
    stop_duration: float = 0.8            # [s] the CoM comes to rest over the feet after a stop
    min_retarget_time: float = 0.05       # [s] no swing retarget closer than this to T
    late_descent_speed: float = 0.1       # [m/s] a late swing's descent
    late_descent_acceleration: float = 3.0  # [m/s²]
    max_late_descent: float = 0.04        # [m]
    # the feedforward ZMP compensator's average ZMP model ZMP = a x − b ẍ (a_sagittal, b_sagittal [s²], a_lateral,
    # b_lateral [s²]; `poise sim zmp-model` identifies it); b = 0 leaves that axis on the LIPM
    zmp_model: tuple = (1.0, 0.0, 1.0, 0.0)

    @classmethod
    def names(cls) -> list:
        return [f.name for f in fields(cls)]


@dataclass(frozen=True)
class RobotQuantities:
    """What the defaults are functions of, measured on the control model at the stance."""
    mass: float              # [kg]
    gravity: float           # [m/s²]
    com_height: float        # [m] above the soles
    com_forward: float       # [m] CoM ahead of the midpoint of the sole frames (heading axis)
    base_height: float       # [m] base origin above the soles
    leg_length: float        # [m] hip pitch axis → knee → ankle pitch axis, straight
    thigh_length: float      # [m]
    shank_length: float      # [m]
    knee_flexion: float      # [rad] the stance's knee flexion (0 straight)
    step_width: float        # [m] lateral distance between the sole frames at the stance
    hip_width: float         # [m] lateral distance between the hip pitch axes at the stance
    hip_yaw_range: float     # [rad] the hip yaw joints' smaller range either side of zero (URDF limits)
    sole_half_width: float   # [m]
    sole_width: float        # [m] inner + outer

    @property
    def omega(self) -> float:
        return math.sqrt(self.gravity / self.com_height)

    @property
    def weight(self) -> float:
        return self.mass * self.gravity


def derive_walking(q: RobotQuantities) -> WalkingParameters:
    t = math.sqrt(q.leg_length / q.gravity)
    period = STEP_PERIOD * t
    w = WalkingParameters()
    w.single_support = SINGLE_SUPPORT_SHARE * period
    w.double_support = period - w.single_support
    w.com_lowering = COM_LOWERING * q.leg_length
    w.max_step_length = MAX_STEP_LENGTH * q.leg_length
    # walking steps as wide as the hips (the LIPM's lateral sway grows with the step width; legs that splay
    # out at the stance walk narrower than they stand)
    w.step_width = q.hip_width
    w.min_step_width = min(1.2 * q.sole_width, 0.9 * w.step_width)
    w.max_step_width = 2.0 * w.step_width
    # one hip's yaw range: each hip turns about half the step's yaw (the pelvis heads along the feet's mean),
    # the other half is kept for its lag; at most MAX_STEP_YAW (the footsteps' frames stay near the heading's)
    w.max_step_yaw = min(q.hip_yaw_range, MAX_STEP_YAW)
    # footsteps that answer the estimated state at each lift-off: what the sole's CoP cannot absorb of the
    # CoM's error, the next step does
    w.liftoff_feedback = LIFTOFF_FEEDBACK
    w.swing_apex_height = SWING_APEX * q.leg_length
    w.arm_swing = ARM_SWING / q.leg_length
    w.swing_depth_step_length = SWING_DEPTH_STEP_LENGTH * q.leg_length
    w.touchdown_descent_speed = TOUCHDOWN_DESCENT_SPEED * math.sqrt(q.gravity * q.leg_length)
    w.on_schedule_window = ON_SCHEDULE_WINDOW * t
    w.contact_force_on = GAIT_CONTACT_FORCE[0] * q.weight
    w.contact_force_off = GAIT_CONTACT_FORCE[1] * q.weight
    for name, k in GAIT_TIMING.items():
        setattr(w, name, k * period)
    w.late_descent_speed = LATE_DESCENT[0] * math.sqrt(q.gravity * q.leg_length)
    w.late_descent_acceleration = LATE_DESCENT[1] * q.gravity
    w.max_late_descent = LATE_DESCENT[2] * q.leg_length
    return w


def support_base_reach(pl, cfg, q: RobotQuantities, w: WalkingParameters):
    """The SupportBasePlannerConfig `pl` with the derived reach (a step of RECOVERY_STEP_LENGTH leg lengths either
    way, the walk's widths), the dangerous zone at the WBC's CoP margin and the ZMP point over the sole; returned."""
    pl.danger_margin = cfg.wbc.cop_margin
    pl.max_step_length = RECOVERY_STEP_LENGTH * q.leg_length
    pl.min_step_width, pl.max_step_width = w.min_step_width, w.max_step_width
    pl.zmp_offset_sole = np.array([q.com_forward, 0.0])
    return pl


def derive_recovery_step(cfg, q: RobotQuantities, w: WalkingParameters, gait) -> None:
    """Writes the standing recovery step's derived defaults into the BalanceControllerConfig `cfg` (in place): its
    gait from the walk's (`gait`, a GaitSchedulerConfig) with the weight shift cut to the unload ramp (the swing foot
    unloads at once), its reach from the walk's widths and the leg length, the dangerous zone at the WBC's CoP margin."""
    rs = cfg.recovery_step
    gait.start_shift_duration = gait.unload_ramp_duration
    rs.gait = gait
    pl = support_base_reach(rs.planner, cfg, q, w)
    pl.min_swing_duration = RECOVERY_SWING[0] * w.single_support
    pl.max_swing_duration = RECOVERY_SWING[1] * w.single_support
    rs.planner = pl
    # a long step lands deeper, as the walk's do
    rs.swing_target_depth = min(0.05, w.swing_target_depth + w.swing_depth_per_step_length
                                * max(0.0, pl.max_step_length - w.swing_depth_step_length))
    rs.com_lowering = RECOVERY_COM_LOWERING * q.leg_length
    rs.settle_speed = RECOVERY_SETTLE_SPEED * math.sqrt(q.gravity * q.leg_length)
    rs.posture_weight_scale = w.posture_weight_scale
    cfg.recovery_step = rs


def derive_controller(cfg, q: RobotQuantities, *, foot_friction: float, imu_bias_std: dict | None = None) -> None:
    """Writes the derived defaults into the BalanceControllerConfig `cfg` (in place). imu_bias_std: the robot
    file's sensors.imu ({"gyro_bias_std" [rad/s], "accel_bias_std" [m/s²]}, None each for the generic prior)."""
    om = q.omega
    wbc = cfg.wbc
    for task, (a, b) in (("com", COM_GAINS), ("torso", TORSO_GAINS), ("swing", SWING_GAINS),
                         ("posture", POSTURE_GAINS)):
        setattr(wbc, f"kp_{task}", a * om * om)
        setattr(wbc, f"kd_{task}", b * om)
    wbc.min_normal_force = MIN_NORMAL_FORCE * q.weight
    wbc.friction_force_margin = FRICTION_FORCE_MARGIN * q.weight
    wbc.max_normal_force = MAX_NORMAL_FORCE * q.weight
    wbc.cop_margin = COP_MARGIN * q.sole_half_width
    wbc.torsional_friction = TORSIONAL_FRICTION * q.sole_half_width
    wbc.friction = min(FRICTION_CAP, FRICTION_FACTOR * foot_friction)
    wbc.com_height_weight_ratio = COM_HEIGHT_WEIGHT_RATIO
    # the knee guard at half the stance's flexion (never straighter than the C++ default's guard)
    half = 0.5 * q.knee_flexion
    l1, l2 = q.thigh_length, q.shank_length
    lam = math.sqrt(l1 * l1 + l2 * l2 + 2 * l1 * l2 * math.cos(half)) / (l1 + l2)
    wbc.knee_lambda = max(wbc.knee_lambda, min(lam, 0.999))
    cfg.wbc = wbc
    e = cfg.ekf
    ct = e.contact
    ct.force_on, ct.force_off = (EKF_CONTACT_FORCE[0] * q.weight, EKF_CONTACT_FORCE[1] * q.weight)
    e.contact = ct
    # the bias priors are the IMU's calibrated spreads: a wider prior than the sensor's lets walking's kinematic
    # errors move the bias estimates, and the tilt estimate with them
    bias = imu_bias_std or {}
    if bias.get("gyro_bias_std") is not None:
        e.init_gyro_bias_std = bias["gyro_bias_std"]
    if bias.get("accel_bias_std") is not None:
        e.init_accel_bias_std = bias["accel_bias_std"]
    cfg.ekf = e
    # standing push recovery beyond the ankles (the hip strategy's weights) with its default scales
    pr = cfg.push_recovery
    pr.enabled = True
    cfg.push_recovery = pr


def fall_base_height(q: RobotQuantities) -> float:
    return FALL_BASE_HEIGHT * q.base_height


def pinocchio_at(urdf: str, joint_names, joint_q) -> tuple:
    """(model, data, q): Pinocchio's free-flyer model of `urdf` with the named joints at joint_q [rad], the base
    at the origin, forward kinematics and frame placements done. A fresh model each call (configure time)."""
    import pinocchio as pin

    pm = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())
    pd = pm.createData()
    qf = pin.neutral(pm)
    for name, value in zip(joint_names, joint_q):
        qf[pm.joints[pm.getJointId(name)].idx_q] = value
    pin.forwardKinematics(pm, pd, qf)
    pin.updateFramePlacements(pm, pd)
    return pm, pd, qf


def measure(model, spec, stance_q: np.ndarray) -> RobotQuantities:
    """RobotQuantities of the control model (poise.RobotModel) at the joint configuration stance_q."""
    import pinocchio as pin

    from .robot_file import locked_urdf

    pm, pd, qf = pinocchio_at(locked_urdf(spec), list(model.joint_names), stance_q)
    com = pin.centerOfMass(pm, pd, qf)
    soles = [pd.oMf[pm.getFrameId(spec.legs[s].sole.frame)].translation for s in ("left", "right")]
    ground = 0.5 * (soles[0][2] + soles[1][2])
    mid = 0.5 * (soles[0] + soles[1])
    heading = pd.oMf[pm.getFrameId(spec.legs["left"].sole.frame)].rotation[:, 0]
    lateral = soles[0] - soles[1]

    def joint_pos(name):
        return pd.oMi[pm.getJointId(name)].translation

    leg = spec.legs["left"]
    hip, knee, ankle = joint_pos(leg.hip_pitch), joint_pos(leg.knee), joint_pos(leg.ankle.pitch)
    l1, l2 = float(np.linalg.norm(knee - hip)), float(np.linalg.norm(ankle - knee))
    d = float(np.linalg.norm(ankle - hip))
    cos_flex = (d * d - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    flexion = math.acos(max(-1.0, min(1.0, cos_flex)))
    base = pd.oMi[1].translation
    return RobotQuantities(
        mass=float(sum(i.mass for i in pm.inertias)), gravity=float(np.linalg.norm(pm.gravity.linear)),
        com_height=float(com[2] - ground), com_forward=float(heading[:2] @ (com[:2] - mid[:2])),
        base_height=float(base[2] - ground), leg_length=l1 + l2, thigh_length=l1, shank_length=l2,
        knee_flexion=flexion, step_width=float(np.linalg.norm(lateral[:2])),
        hip_yaw_range=min(min(-spec.urdf.joints[spec.legs[s].hip_yaw]["lower"], spec.urdf.joints[spec.legs[s].hip_yaw]["upper"])
                          for s in ("left", "right")),
        hip_width=_across(heading, joint_pos(spec.legs["left"].hip_pitch) - joint_pos(spec.legs["right"].hip_pitch)),
        sole_half_width=min(spec.legs[s].sole.half_width for s in ("left", "right")),
        sole_width=min(spec.legs[s].sole.inner + spec.legs[s].sole.outer for s in ("left", "right")))


def _across(heading, d) -> float:
    """|d|'s horizontal component across the heading [m]."""
    return float(abs(heading[0] * d[1] - heading[1] * d[0]) / math.hypot(heading[0], heading[1]))
