"""pa45 — poise's built-in humanoid with a 2-DOF parallel ankle (Parallel Ankle Kinematics and Momentum Coordination §2, §5).

45 kg, 1.6 m. Each leg: hip yaw, hip roll, hip pitch, knee, and a parallel
ankle: two actuators at the knee on non-coaxial axes, each driving a crank →
connecting rod → ball joint on the foot; the foot hangs on a universal joint
(pitch axis on the shank, then roll: R_shank_foot = Ry(pitch)·Rx(roll)). A
waist yaw joint carries the torso with two 4-DOF arms.

One parametric description (`Pa45Parameters`) generates three models:
  * ``mjcf("closed")``: MuJoCo, real closed-chain ankle (cranks actuated,
    rods on universal joints at the crank, ball-joint closures on the foot);
  * ``mjcf("serial")``: MuJoCo, ankle pitch/roll actuated directly, crank and
    rod masses lumped into the shank (the control model's dynamics);
  * ``urdf()``: the control model for Pinocchio (= the serial tree).

Zero configuration = nominal stance: every joint at 0, all link frames aligned
with the world, knees flexed 30° by construction (thigh and shank inclined
±15°), soles flat on the ground with the ankle angles at zero — the
convention asks for R_shank_foot = I when the foot is flat in the nominal
stance. So q = 0 is a well-conditioned standing posture (no straight-knee
singularity), and "straight leg" is knee = −30°.

Frames: pelvis origin at `root_height` above the ground; the ankle geometry
is expressed in the shank's axes with its origin at the ankle universal-joint
centre (the shank body's own origin is the knee axis).

Feet: the sole frame (``left_sole`` / ``right_sole``) lies on the ground
directly below the ankle centre; the rectangular sole extends
`toe_length` = 0.14 m forward and `heel_length` = 0.08 m back (0.22 m), and
±0.05 m sideways (0.10 m), ankle centre 0.07 m above the ground.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .description import (BallClosure, Geom, Inertial, Joint, Link, RobotTree, Sensor, box_inertia,
                          combine_inertials, rod_inertia, to_mjcf, to_urdf)

DEG = math.pi / 180.0


@dataclass(frozen=True)
class AnkleChainParameters:
    """One crank–rod chain, left foot, ankle frame (shank axes, origin at the U-joint centre)."""
    axis_point: tuple          # A: point on the actuator axis [m]
    axis_dir: tuple            # actuator axis direction
    crank_zero_dir: tuple      # crank direction at θ = 0
    crank_radius: float        # r [m]
    ball_point_foot: tuple     # c: ball joint on the foot, foot frame [m]
    # rod length l is derived: the crank is at θ = 0 when the foot is at q = 0


@dataclass(frozen=True)
class Pa45Parameters:
    """Every number of the robot (SI). Left side; the right side is mirrored in y."""
    # --- geometry of the nominal stance
    ankle_height: float = 0.07           # ankle centre above the ground
    shank_length: float = 0.36           # knee axis → ankle centre
    thigh_length: float = 0.36           # hip centre → knee axis
    knee_flexion_nominal: float = 30 * DEG
    hip_width: float = 0.09              # hip centre y
    hip_below_pelvis: float = 0.08       # hip centre below the pelvis origin
    hip_yaw_below_pelvis: float = 0.02   # hip-yaw axis point below the pelvis origin
    waist_above_pelvis: float = 0.10
    shoulder_above_waist: float = 0.38
    shoulder_width: float = 0.18
    upper_arm_length: float = 0.26
    forearm_length: float = 0.24
    head_top_above_waist: float = 0.655  # gives a 1.6 m standing height
    # --- feet
    toe_length: float = 0.14             # ankle → toe (x)
    heel_length: float = 0.08            # ankle → heel (x)
    sole_half_width: float = 0.05
    sole_thickness: float = 0.02
    foot_friction: float = 1.0           # sliding friction coefficient of the soles
    # --- masses [kg] (45 kg total)
    pelvis_mass: float = 6.0
    torso_mass: float = 15.24
    hip_yaw_mass: float = 0.7
    hip_roll_mass: float = 0.9
    thigh_mass: float = 3.8
    shank_mass_total: float = 2.8        # incl. the two ankle actuators and their linkages
    ankle_cross_mass: float = 0.08
    foot_mass: float = 0.7
    sole_mass: float = 0.3
    crank_mass: float = 0.06
    rod_mass: float = 0.05
    rod_cross_mass: float = 0.005
    shoulder_pitch_mass: float = 0.3
    shoulder_roll_mass: float = 0.3
    upper_arm_mass: float = 1.2
    forearm_mass: float = 0.8
    # whole-body CoM targets at the nominal stance (torso CoM is solved for them)
    com_height: float = 0.85
    com_forward: float = 0.02            # CoM x ahead of the ankle centres
    # --- parallel ankle (left foot; chain a on the outer +y side). The two motor
    # axes are parallel but not coaxial: b sits 50 mm lower and 4.9 mm further
    # forward, so that seen from the ankle centre the axes are 1.69° apart —
    # the constant actuator offset Parallel Ankle Kinematics and Momentum Coordination reports (see
    # analysis.ankle_workspace.actuator_offset_along_pitch).
    chain_a: AnkleChainParameters = AnkleChainParameters(
        axis_point=(0.015, 0.03, 0.30), axis_dir=(0.0, 1.0, 0.0), crank_zero_dir=(-1.0, 0.0, 0.0),
        crank_radius=0.06, ball_point_foot=(-0.045, 0.03, 0.0))
    chain_b: AnkleChainParameters = AnkleChainParameters(
        axis_point=(0.0199, -0.03, 0.25), axis_dir=(0.0, 1.0, 0.0), crank_zero_dir=(-1.0, 0.0, 0.0),
        crank_radius=0.06, ball_point_foot=(-0.045, -0.03, 0.0))
    ankle_roll_range: tuple = (-40 * DEG, 40 * DEG)
    ankle_pitch_range: tuple = (-40 * DEG, 20 * DEG)
    crank_range: tuple = (-70 * DEG, 50 * DEG)
    # --- actuators: (peak torque N·m, velocity limit rad/s, armature kg·m²)
    hip_knee_actuator: tuple = (150.0, 15.0, 0.04)
    ankle_actuator: tuple = (60.0, 12.0, 0.02)       # each crank motor
    waist_actuator: tuple = (80.0, 10.0, 0.03)
    arm_actuator: tuple = (40.0, 10.0, 0.01)
    joint_damping: float = 0.3                       # N·m·s/rad, every actuated joint (sim)
    joint_friction: float = 0.2                      # N·m dry friction (sim)
    passive_damping: float = 0.02                    # bearings of the passive ankle/rod joints (sim)
    # the lengths of the links' shapes (collision geoms, inertia boxes) that are not parameters above
    shape_scale: float = 1.0
    # --- sensor noise (MuJoCo's built-in Gaussian noise, std dev)
    gyro_noise: float = 0.0
    accel_noise: float = 0.0


def _mirror_y(v) -> np.ndarray:
    v = np.array(v, dtype=float)
    v[1] = -v[1]
    return v


def _mirror_range(r) -> tuple:
    """Range of a roll/yaw joint on the right side (its angle is negated by the mirror)."""
    return (-r[1], -r[0])


class Pa45:
    """The pa45 description. `pa45()` builds one with the default parameters."""

    def __init__(self, params: Pa45Parameters = Pa45Parameters()):
        self.params = self._solve_torso_com(params)
        self._closed = self._build(closed=True)
        self._serial = self._build(closed=False)

    # ------------------------------------------------------------------ public API
    @property
    def mass(self) -> float:
        """Total mass [kg] (identical in all three models)."""
        return self._serial.mass()

    @property
    def root_height(self) -> float:
        """Pelvis origin above the ground in the nominal stance [m]."""
        return self._serial.root_height

    @property
    def standing_height(self) -> float:
        p = self.params
        return self.root_height + p.waist_above_pelvis + p.head_top_above_waist

    def mjcf(self, ankle: str = "closed", *, fixed_base: bool = False) -> str:
        """MuJoCo XML. ankle="closed" (real linkage) or "serial" (lumped)."""
        if ankle not in ("closed", "serial"):
            raise ValueError(f"pa45.mjcf(ankle={ankle!r}): expected 'closed' or 'serial'")
        tree = self._closed if ankle == "closed" else self._serial
        return to_mjcf(tree, fixed_base=fixed_base)

    def urdf(self) -> str:
        """Control model (serial-equivalent ankle) as URDF; root link `pelvis`."""
        return to_urdf(self._serial)

    def armature(self) -> dict:
        """Reflected rotor inertia per control-model joint [kg·m²]."""
        return {j.name: j.armature for j in self._serial.joints() if j.armature > 0}

    contact_frames = ("left_sole", "right_sole")

    def control_model(self):
        """The control model built through the core: a `poise.RobotModel`."""
        from .._core import RobotModel
        return RobotModel.from_urdf(self.urdf(), armature=self.armature(), contact_frames=list(self.contact_frames))

    def wbc_config(self):
        """Default `poise.WbcConfig` for pa45: its ankles, knees, sole and friction."""
        from .._core import WbcAnkle, WbcConfig, WbcKneeGuard

        p = self.params
        c = WbcConfig()
        tau_motor = p.ankle_actuator[0]
        c.ankles = [WbcAnkle(f"{s}_ankle_roll", f"{s}_ankle_pitch", tau_motor) for s in ("left", "right")]
        c.knees = [WbcKneeGuard(f"{s}_knee", p.thigh_length, p.shank_length, p.knee_flexion_nominal)
                   for s in ("left", "right")]
        # Knee guard at λ 0.993 (flexion ≥ 13.6°), not the WbcConfig default 0.97 (≥ 28°): pa45
        # stands at 30° of flexion, and a push's hip strategy straightens the knees (trunk forward,
        # hips back, CoM height held); a guard at the stance's flexion brakes the trunk early and
        # sends the capture point back over the toes. Walking stays clear of the guard.
        c.knee_lambda = 0.993
        sole = c.sole
        sole.toe, sole.heel, sole.half_width = p.toe_length, p.heel_length, p.sole_half_width
        c.sole = sole
        c.friction = min(0.7, 0.8 * p.foot_friction)  # pyramid inside the real cone, with margin
        # The CoM's vertical row at 30 × w_com: at equal weights the QP buys CoP moment with
        # normal force (|τ| ≤ lever · f_z), so the CoM bounces while walking (a stance foot can
        # unload mid-stance) and a standing push lifts it.
        c.com_height_weight_ratio = 30.0
        c.torso_frame = "torso"
        c.validate()
        return c

    def balance_controller_config(self, actuator_names=None):
        """Default `poise.BalanceControllerConfig` for pa45 in its closed-chain form.

        actuator_names: bus / simulator actuator order (default: the closed MJCF's)."""
        from .._core import BalanceControllerConfig

        c = BalanceControllerConfig()
        c.actuator_names = list(actuator_names) if actuator_names is not None else self.actuated_joints("closed")
        c.ankle_geometry = [self.ankle_geometry("left"), self.ankle_geometry("right")]
        c.wbc = self.wbc_config()
        m = c.momentum
        # stage 3 of momentum coordination: the joints that can swing the upper
        # body and the arms (the hip strategy) — hips, waist and shoulders
        m.joints = [f"{s}_hip_{a}" for s in ("left", "right") for a in ("pitch", "roll")] + ["waist_yaw"] + \
                   [f"{s}_shoulder_{a}" for s in ("left", "right") for a in ("pitch", "roll")]
        c.momentum = m
        # Standing push recovery (push_recovery.hpp): near the support polygon's edge the CoM task
        # (w_com × 5, kd × 1.5) takes the upper body's rotation (the hip strategy) instead of the
        # torso task holding it upright; only while needed, since a soft torso and posture all the
        # time let an unloaded foot slide under a sideways push.
        # A sagittal push keeps the angular-momentum task's roll row (10 × w_angular_momentum, 2 /s
        # of damping), or the QP rocks the push's load from foot to foot and the torso rolls.
        # The torso goes very soft (w_torso × 0.003): its damping (kd 20 /s on a trunk pitching at
        # a few rad/s) would brake the hip strategy. The posture keeps the mode's default scale.
        pr = c.push_recovery
        pr.enabled = True
        pr.torso_weight_scale = 0.003
        pr.com_weight_scale, pr.com_kd_scale = 5.0, 1.5
        pr.held_roll_momentum_weight_scale, pr.held_roll_momentum_damping = 10.0, 2.0
        c.push_recovery = pr
        # pa45's IMU class (industrial MEMS, calibrated at turn-on): gyro bias repeatability
        # ≤ 0.1 °/s; the wider default prior lets walking's kinematic errors move the bias estimate.
        e = c.ekf
        e.init_gyro_bias_std = 0.002
        # The accelerometer's bias is all but held at zero (calibrated: ≤ 1 mg, at most b/g = 0.06°
        # of tilt if left unestimated): a wider prior lets walking's kinematic errors (the trailing
        # sole pivots on its toe while still in contact) move the bias estimate and the pitch with it.
        e.init_accel_bias_std = 0.002
        # A landing foot's load chatters across the F/T thresholds (60 / 30 N) while the WBC's
        # load ramp takes it up: 15 ticks (15 ms) of dwell keep the EKF from releasing and
        # re-anchoring it several times per touchdown.
        ct = e.contact
        ct.dwell_ticks = 15
        e.contact = ct
        c.ekf = e
        c.validate()
        return c

    def joint_names(self, ankle: str = "serial") -> list:
        """Hinge joints of a variant, in tree order."""
        tree = self._closed if ankle == "closed" else self._serial
        return [j.name for j in tree.joints()]

    def actuated_joints(self, ankle: str = "closed") -> list:
        tree = self._closed if ankle == "closed" else self._serial
        return [j.name for j in tree.joints() if j.effort > 0]

    def joint_limits(self, ankle: str = "serial") -> dict:
        tree = self._closed if ankle == "closed" else self._serial
        return {j.name: {"range": tuple(j.range), "effort": j.effort, "velocity": j.velocity} for j in tree.joints()}

    def ankle_geometry(self, side: str):
        """`poise.AnkleGeometry` of the left or right ankle (ankle frame: shank axes, U-joint origin)."""
        from .._core import AnkleChain, AnkleGeometry
        if side not in ("left", "right"):
            raise ValueError(f"pa45.ankle_geometry(side={side!r}): expected 'left' or 'right'")
        g = AnkleGeometry()
        for name, cp in (("chain_a", self.params.chain_a), ("chain_b", self.params.chain_b)):
            A, u, e1, c = (np.array(cp.axis_point, float), np.array(cp.axis_dir, float),
                           np.array(cp.crank_zero_dir, float), np.array(cp.ball_point_foot, float))
            if side == "right":
                A, c = _mirror_y(A), _mirror_y(c)
                # axis and crank direction are ⊥/∥ to the mirror normal y: unchanged
            ch = AnkleChain()
            ch.axis_point_shank = A
            ch.axis_dir_shank = u
            ch.crank_zero_dir_shank = e1
            ch.crank_radius = cp.crank_radius
            ch.rod_length = self._rod_length(cp)
            ch.ball_point_foot = c
            setattr(g, name, ch)
        p = self.params
        if side == "left":
            g.roll_min, g.roll_max = p.ankle_roll_range
        else:
            g.roll_min, g.roll_max = _mirror_range(p.ankle_roll_range)
        g.pitch_min, g.pitch_max = p.ankle_pitch_range
        g.crank_min, g.crank_max = p.crank_range
        return g

    # ------------------------------------------------------------------ internals
    def _shape(self, v):
        """A length (or a tuple of them) of the body's shapes, scaled with the robot (Pa45Parameters.shape_scale)."""
        k = self.params.shape_scale
        return tuple(k * x for x in v) if isinstance(v, tuple) else k * v

    @staticmethod
    def _rod_length(cp: AnkleChainParameters) -> float:
        e1 = np.array(cp.crank_zero_dir, float)
        e1 /= np.linalg.norm(e1)
        B0 = np.array(cp.axis_point, float) + cp.crank_radius * e1
        return float(np.linalg.norm(B0 - np.array(cp.ball_point_foot, float)))

    def _solve_torso_com(self, p: Pa45Parameters) -> Pa45Parameters:
        """Place the torso CoM so that the whole-body CoM hits (com_forward, com_height)."""
        self.params = p
        self._torso_com = np.zeros(3)
        tree = self._build(closed=False)
        m = tree.mass()
        com_world = tree.com_at_zero() + np.array([0.0, 0.0, tree.root_height])
        torso_link = next(l for l, _ in tree.root.walk() if l.name == "torso")
        target = np.array([p.com_forward, 0.0, p.com_height])
        self._torso_com = (target - com_world) * m / torso_link.inertial.mass
        return p

    def _leg_joint(self, name, axis, rng, actuator, *, encoder=True) -> Joint:
        eff, vel, arm = actuator
        p = self.params
        return Joint(name, axis=axis, range=rng, effort=eff, velocity=vel, armature=arm,
                     damping=p.joint_damping, frictionloss=p.joint_friction, encoder=encoder)

    def _build(self, closed: bool) -> RobotTree:
        p = self.params
        L = self._shape
        half = p.knee_flexion_nominal / 2
        thigh_dx = p.thigh_length * math.sin(half)
        thigh_dz = p.thigh_length * math.cos(half)
        shank_dx = p.shank_length * math.sin(half)
        shank_dz = p.shank_length * math.cos(half)
        hip_height = p.ankle_height + thigh_dz + shank_dz
        root_height = hip_height + p.hip_below_pelvis

        pelvis = Link("pelvis", np.zeros(3), Inertial(p.pelvis_mass, L((0, 0, 0.02)), box_inertia(p.pelvis_mass, L((0.18, 0.28, 0.14)))),
                      geoms=[Geom("box", L((0.09, 0.14, 0.07)), L((0, 0, 0.02)), collide=True, rgba="0.3 0.35 0.45 1")],
                      sites={"imu": (0.0, 0.0, 0.0)})
        torso_size = L((0.20, 0.32, 0.50))
        torso = pelvis.add(Link(
            "torso", (0, 0, p.waist_above_pelvis),
            Inertial(p.torso_mass, self._torso_com, box_inertia(p.torso_mass, torso_size)),
            Joint("waist_yaw", axis=(0, 0, 1), range=(-1.0, 1.0), effort=p.waist_actuator[0], velocity=p.waist_actuator[1],
                  armature=p.waist_actuator[2], damping=p.joint_damping, frictionloss=p.joint_friction, encoder=True),
            geoms=[Geom("box", L((0.10, 0.15, 0.20)), L((0, 0, 0.22)), collide=True, rgba="0.3 0.35 0.45 1"),
                   Geom("sphere", L((0.09,)), (0, 0, p.head_top_above_waist - L(0.09)), collide=True, rgba="0.8 0.8 0.85 1")]))

        for side, s in (("left", 1.0), ("right", -1.0)):
            self._add_arm(torso, side, s)
            self._add_leg(pelvis, side, s, closed, thigh_dx, thigh_dz, shank_dx, shank_dz)

        sensors = [Sensor("gyro", "imu_gyro", "imu", noise=p.gyro_noise),
                   Sensor("accelerometer", "imu_accel", "imu", noise=p.accel_noise),
                   Sensor("framepos", "truth_base_pos", "pelvis", objtype="body"),
                   Sensor("framequat", "truth_base_quat", "pelvis", objtype="body"),
                   Sensor("framelinvel", "truth_base_linvel", "pelvis", objtype="body"),
                   Sensor("frameangvel", "truth_base_angvel", "pelvis", objtype="body"),
                   Sensor("subtreecom", "truth_com", "pelvis")]
        for side in ("left", "right"):
            sensors += [Sensor("force", f"{side}_ft_force", f"{side}_ft"),
                        Sensor("torque", f"{side}_ft_torque", f"{side}_ft")]
        tree = RobotTree("pa45", pelvis, root_height=root_height)
        for l in tree.links():
            j = l.joint
            if j is None or j.type != "hinge":
                continue
            if j.encoder:
                sensors += [Sensor("jointpos", f"enc_pos_{j.name}", j.name), Sensor("jointvel", f"enc_vel_{j.name}", j.name)]
            if j.truth:
                sensors += [Sensor("jointpos", f"truth_pos_{j.name}", j.name), Sensor("jointvel", f"truth_vel_{j.name}", j.name)]
        tree.sensors = sensors
        if closed:
            tree.closures = [BallClosure(f"{side}_ankle_{c}_ball", f"{side}_ankle_rod_{c}_end", f"{side}_ankle_ball_{c}")
                             for side in ("left", "right") for c in ("a", "b")]
        return tree

    def _add_arm(self, torso: Link, side: str, s: float):
        p = self.params
        L = self._shape
        act = p.arm_actuator

        def j(name, axis, rng):
            return Joint(f"{side}_{name}", axis=axis, range=rng if s > 0 else _mirror_range(rng) if axis != (0, 1, 0) else rng,
                         effort=act[0], velocity=act[1], armature=act[2], damping=p.joint_damping,
                         frictionloss=p.joint_friction, encoder=True)

        small = lambda m: box_inertia(m, L((0.06, 0.06, 0.06)))
        sp = torso.add(Link(f"{side}_shoulder_pitch_link", (0, s * p.shoulder_width, p.shoulder_above_waist),
                            Inertial(p.shoulder_pitch_mass, (0, 0, 0), small(p.shoulder_pitch_mass)),
                            j("shoulder_pitch", (0, 1, 0), (-2.5, 1.0))))
        sr = sp.add(Link(f"{side}_shoulder_roll_link", (0, 0, 0), Inertial(p.shoulder_roll_mass, (0, 0, 0), small(p.shoulder_roll_mass)),
                         j("shoulder_roll", (1, 0, 0), (-0.3, 2.5))))
        L1, L2 = p.upper_arm_length, p.forearm_length
        ua = sr.add(Link(f"{side}_upper_arm", (0, 0, 0),
                         Inertial(p.upper_arm_mass, (0, 0, -L1 / 2), rod_inertia(p.upper_arm_mass, L1, L(0.04), (0, 0, 1))),
                         j("shoulder_yaw", (0, 0, 1), (-1.5, 1.5)),
                         geoms=[Geom("capsule", L((0.04,)), fromto=(0, 0, 0, 0, 0, -L1), collide=True)]))
        ua.add(Link(f"{side}_forearm", (0, 0, -L1),
                    Inertial(p.forearm_mass, (0, 0, -L2 / 2), rod_inertia(p.forearm_mass, L2, L(0.035), (0, 0, 1))),
                    j("elbow", (0, 1, 0), (-2.2, 0.3)),  # 0 = arm straight: margin to the stop
                    geoms=[Geom("capsule", L((0.035,)), fromto=(0, 0, 0, 0, 0, -L2), collide=True)]))

    def _add_leg(self, pelvis: Link, side: str, s: float, closed: bool, thigh_dx, thigh_dz, shank_dx, shank_dz):
        p = self.params
        L = self._shape
        hk = p.hip_knee_actuator
        rng = (lambda r: r) if s > 0 else _mirror_range
        hip_yaw = pelvis.add(Link(
            f"{side}_hip_yaw_link", (0, s * p.hip_width, -p.hip_yaw_below_pelvis),
            Inertial(p.hip_yaw_mass, L((0, 0, -0.03)), box_inertia(p.hip_yaw_mass, L((0.08, 0.08, 0.08)))),
            self._leg_joint(f"{side}_hip_yaw", (0, 0, 1), rng((-0.6, 0.6)), hk)))
        hip_roll = hip_yaw.add(Link(
            f"{side}_hip_roll_link", (0, 0, -(p.hip_below_pelvis - p.hip_yaw_below_pelvis)),
            Inertial(p.hip_roll_mass, (0, 0, 0), box_inertia(p.hip_roll_mass, L((0.10, 0.08, 0.08)))),
            self._leg_joint(f"{side}_hip_roll", (1, 0, 0), rng((-0.35, 0.6)), hk)))
        thigh = hip_roll.add(Link(
            f"{side}_thigh", (0, 0, 0),
            Inertial(p.thigh_mass, (thigh_dx * 0.45, 0, -thigh_dz * 0.45), rod_inertia(p.thigh_mass, p.thigh_length, L(0.06), (thigh_dx, 0, -thigh_dz))),
            self._leg_joint(f"{side}_hip_pitch", (0, 1, 0), (-1.6, 0.7), hk),
            geoms=[Geom("capsule", L((0.05,)), fromto=(0, 0, 0, thigh_dx, 0, -thigh_dz), collide=True)]))

        # Shank: body frame at the knee axis; ankle centre at (−shank_dx, 0, −shank_dz).
        knee_to_ankle = np.array([-shank_dx, 0.0, -shank_dz])
        shank_link_mass = p.shank_mass_total - 2 * (p.crank_mass + p.rod_mass + p.rod_cross_mass)
        shank_own = Inertial(shank_link_mass, (-shank_dx * 0.3, 0, -shank_dz * 0.3),
                             rod_inertia(shank_link_mass, p.shank_length, L(0.05), knee_to_ankle))
        linkage = self._linkage_inertials(side, s, knee_to_ankle)
        shank_inertial = shank_own if closed else combine_inertials([shank_own] + [part for part, _ in linkage])
        shank = thigh.add(Link(
            f"{side}_shank", (thigh_dx, 0, -thigh_dz), shank_inertial,
            self._leg_joint(f"{side}_knee", (0, 1, 0), (-0.45, 2.0), hk),
            geoms=[Geom("capsule", L((0.045,)), fromto=(0, 0, 0, *knee_to_ankle), collide=True)]))

        if closed:
            ankle_pitch = Joint(f"{side}_ankle_pitch", axis=(0, 1, 0), range=p.ankle_pitch_range,
                                damping=p.passive_damping, truth=True)
            ankle_roll = Joint(f"{side}_ankle_roll", axis=(1, 0, 0), range=rng(p.ankle_roll_range),
                               damping=p.passive_damping, truth=True)
        else:
            pitch_eff, roll_eff, pitch_arm, roll_arm = self._serial_ankle_actuation()
            ankle_pitch = Joint(f"{side}_ankle_pitch", axis=(0, 1, 0), range=p.ankle_pitch_range, effort=pitch_eff,
                                velocity=p.ankle_actuator[1], armature=pitch_arm, damping=p.joint_damping,
                                frictionloss=p.joint_friction, encoder=True)
            ankle_roll = Joint(f"{side}_ankle_roll", axis=(1, 0, 0), range=rng(p.ankle_roll_range), effort=roll_eff,
                               velocity=p.ankle_actuator[1], armature=roll_arm, damping=p.joint_damping,
                               frictionloss=p.joint_friction, encoder=True)
        cross = shank.add(Link(f"{side}_ankle_cross", knee_to_ankle,
                               Inertial(p.ankle_cross_mass, (0, 0, 0), box_inertia(p.ankle_cross_mass, L((0.04, 0.04, 0.02)))),
                               ankle_pitch))
        foot = cross.add(Link(f"{side}_foot", (0, 0, 0),
                              Inertial(p.foot_mass, L((0.02, 0, -0.035)), box_inertia(p.foot_mass, L((0.16, 0.08, 0.05)))),
                              ankle_roll))
        sole_center_x = (p.toe_length - p.heel_length) / 2
        sole_len = p.toe_length + p.heel_length
        foot.add(Link(
            f"{side}_sole", (0, 0, -p.ankle_height),
            Inertial(p.sole_mass, (sole_center_x, 0, p.sole_thickness / 2),
                     box_inertia(p.sole_mass, (sole_len, 2 * p.sole_half_width, p.sole_thickness))),
            Joint(f"{side}_sole_fixed", type="fixed"),
            geoms=[Geom("box", (sole_len / 2, p.sole_half_width, p.sole_thickness / 2),
                        (sole_center_x, 0, p.sole_thickness / 2), collide=True, friction=p.foot_friction,
                        name=f"{side}_sole_geom", rgba="0.2 0.2 0.2 1")],
            sites={f"{side}_ft": (0.0, 0.0, p.sole_thickness)}))

        if closed:
            self._add_linkage(shank, foot, side, s, knee_to_ankle)

    # ---- the closed-chain linkage -------------------------------------------------
    def _chain_points(self, side: str, s: float):
        """Per chain: (label, A, u, e1, r, c, l) in the ankle frame, mirrored for the right side."""
        out = []
        for label, cp in (("a", self.params.chain_a), ("b", self.params.chain_b)):
            A = np.array(cp.axis_point, float)
            c = np.array(cp.ball_point_foot, float)
            if s < 0:
                A, c = _mirror_y(A), _mirror_y(c)
            u = np.array(cp.axis_dir, float) / np.linalg.norm(cp.axis_dir)
            e1 = np.array(cp.crank_zero_dir, float)
            e1 = e1 - np.dot(e1, u) * u
            e1 /= np.linalg.norm(e1)
            out.append((label, A, u, e1, cp.crank_radius, c, self._rod_length(cp)))
        return out

    def _linkage_inertials(self, side, s, knee_to_ankle):
        """Crank, rod-cross and rod inertials in the shank frame at q = 0 (for lumping)."""
        p = self.params
        L = self._shape
        parts = []
        for label, A, u, e1, r, c, l in self._chain_points(side, s):
            A_k = knee_to_ankle + A
            B_k = A_k + r * e1
            C_k = knee_to_ankle + c
            parts.append((Inertial(p.crank_mass, A_k + 0.5 * r * e1, rod_inertia(p.crank_mass, r, L(0.012), e1)), label))
            parts.append((Inertial(p.rod_cross_mass, B_k, box_inertia(p.rod_cross_mass, L((0.015, 0.015, 0.015)))), label))
            d = C_k - B_k
            parts.append((Inertial(p.rod_mass, B_k + 0.5 * d, rod_inertia(p.rod_mass, l, L(0.006), d)), label))
        return parts

    def _add_linkage(self, shank: Link, foot: Link, side: str, s: float, knee_to_ankle):
        p = self.params
        L = self._shape
        eff, vel, arm = p.ankle_actuator
        for label, A, u, e1, r, c, l in self._chain_points(side, s):
            A_k = knee_to_ankle + A
            d = (c - (A + r * e1))
            d_hat = d / np.linalg.norm(d)
            crank = shank.add(Link(
                f"{side}_ankle_crank_{label}_link", A_k,
                Inertial(p.crank_mass, 0.5 * r * e1, rod_inertia(p.crank_mass, r, L(0.012), e1)),
                Joint(f"{side}_ankle_crank_{label}", axis=tuple(u), range=p.crank_range, effort=eff, velocity=vel,
                      armature=arm, damping=p.joint_damping, frictionloss=p.joint_friction, encoder=True),
                geoms=[Geom("capsule", L((0.012,)), fromto=(0, 0, 0, *(r * e1)), rgba="0.9 0.5 0.1 1")],
                in_control_model=False))
            # universal joint at the crank tip: axis ∥ crank axis, then ⊥ to it and to the rod
            u2 = np.cross(d_hat, u)
            u2 /= np.linalg.norm(u2)
            rod_cross = crank.add(Link(
                f"{side}_ankle_rod_{label}_cross", r * e1,
                Inertial(p.rod_cross_mass, (0, 0, 0), box_inertia(p.rod_cross_mass, L((0.015, 0.015, 0.015)))),
                Joint(f"{side}_ankle_rod_{label}_u1", axis=tuple(u), range=(-math.pi, math.pi), damping=p.passive_damping),
                in_control_model=False))
            rod_cross.add(Link(
                f"{side}_ankle_rod_{label}", (0, 0, 0),
                Inertial(p.rod_mass, 0.5 * d, rod_inertia(p.rod_mass, l, L(0.006), d)),
                Joint(f"{side}_ankle_rod_{label}_u2", axis=tuple(u2), range=(-math.pi, math.pi), damping=p.passive_damping),
                geoms=[Geom("capsule", L((0.006,)), fromto=(0, 0, 0, *d), rgba="0.2 0.6 0.9 1")],
                sites={f"{side}_ankle_rod_{label}_end": tuple(d)},
                in_control_model=False))
            foot.sites[f"{side}_ankle_ball_{label}"] = tuple(c)

    def _serial_ankle_actuation(self):
        """Serial-equivalent ankle: torque limits and reflected armature at q = 0.

        With J_a the parallel ankle's Jacobian at the nominal pose, the two motors
        deliver τ_q = J_a⁻ᵀ τ_θ; the box |τ_θ,i| ≤ τ_max maps to a parallelogram
        whose extent along pitch and roll gives the serial limits, and the motors'
        inertia reflects as J_a⁻ᵀ diag(I_rotor) J_a⁻¹ (its diagonal is used).
        """
        J = self._nominal_ankle_jacobian()
        tau_max, _, rotor = self.params.ankle_actuator
        Jinv_T = np.linalg.inv(J).T
        # extreme of τ_q,k over the τ_θ box = Σ_i |(J⁻ᵀ)_{k,i}| τ_max
        roll_eff, pitch_eff = (np.abs(Jinv_T) @ np.array([tau_max, tau_max]))
        reflected = Jinv_T @ np.diag([rotor, rotor]) @ np.linalg.inv(J)
        return float(pitch_eff), float(roll_eff), float(reflected[1, 1]), float(reflected[0, 0])

    def _nominal_ankle_jacobian(self) -> np.ndarray:
        """dq/dθ at q = 0 by finite differences of the closed form (pure Python, no core needed)."""
        chains = self._chain_points("left", 1.0)

        def theta_of(q):
            roll, pitch = q
            cr, sr, cp_, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
            Ry = np.array([[cp_, 0, sp], [0, 1, 0], [-sp, 0, cp_]])
            Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
            out = []
            for _, A, u, e1, r, c, l in chains:
                e2 = np.cross(u, e1)
                dv = Ry @ Rx @ c - A
                a, b = -dv @ e1, -dv @ e2
                cc = (l * l - r * r - dv @ dv) / (2 * r)
                disc = math.sqrt(a * a + b * b - cc * cc)
                out.append(math.atan2(b * cc - a * disc, a * cc + b * disc))
            return np.array(out)

        h = 1e-6
        dtheta_dq = np.column_stack([(theta_of(np.eye(2)[k] * h) - theta_of(-np.eye(2)[k] * h)) / (2 * h) for k in range(2)])
        return np.linalg.inv(dtheta_dq)


def generate(**overrides) -> Pa45:
    """The parametric pa45; keyword arguments override `Pa45Parameters` fields, e.g.
    ``generate(foot_friction=0.6)``. Unknown names raise a TypeError naming them."""
    valid = Pa45Parameters.__dataclass_fields__
    unknown = [k for k in overrides if k not in valid]
    if unknown:
        raise TypeError(f"pa45 generate(): unknown parameter(s) {unknown}; valid: {sorted(valid)}")
    return Pa45(replace(Pa45Parameters(), **overrides))


_LENGTHS = ("ankle_height", "shank_length", "thigh_length", "hip_width", "hip_below_pelvis", "hip_yaw_below_pelvis",
            "waist_above_pelvis", "shoulder_above_waist", "shoulder_width", "upper_arm_length", "forearm_length",
            "head_top_above_waist", "toe_length", "heel_length", "sole_half_width", "sole_thickness", "com_height",
            "com_forward", "shape_scale")


def scaled_parameters(factor: float, params: Pa45Parameters = Pa45Parameters()) -> Pa45Parameters:
    """pa45 at `factor` × its size: lengths × λ, masses × λ^1.5, actuator torque × λ^2.5 (the weight's moment
    arm), speed × λ^-0.5 and rotor inertia × λ^3.5 (equal Froude number), damping × λ^3, dry friction × λ^2.5."""
    if not 0.2 <= factor <= 5.0:
        raise ValueError(f"scaled_parameters(factor = {factor}): expected in [0.2, 5]")
    lam = factor
    out = {k: getattr(params, k) * lam for k in _LENGTHS}
    for k in Pa45Parameters.__dataclass_fields__:
        if k.endswith("_mass") or k == "shank_mass_total":
            out[k] = getattr(params, k) * lam ** 1.5
    for k in ("hip_knee_actuator", "ankle_actuator", "waist_actuator", "arm_actuator"):
        t, v, a = getattr(params, k)
        out[k] = (t * lam ** 2.5, v * lam ** -0.5, a * lam ** 3.5)
    out["joint_damping"] = params.joint_damping * lam ** 3
    out["passive_damping"] = params.passive_damping * lam ** 3
    out["joint_friction"] = params.joint_friction * lam ** 2.5
    for k in ("chain_a", "chain_b"):
        c = getattr(params, k)
        out[k] = replace(c, axis_point=tuple(lam * x for x in c.axis_point), crank_radius=lam * c.crank_radius,
                         ball_point_foot=tuple(lam * x for x in c.ball_point_foot))
    return replace(params, **out)


# pa45's IMU (as pa45/robot.yaml's sensors:): calibrated industrial MEMS, bias spreads [rad/s], [m/s²]
PA45_IMU = "imu: {gyro_bias_std: 0.002, accel_bias_std: 0.002}"


def robot_yaml(desc: Pa45, *, name: str, description: str, urdf: str, mjcf: str, ankle: str, header: str,
               actuators: tuple = (), sensors: tuple = (PA45_IMU,)) -> str:
    """A robot.yaml for a pa45 variant with no tuning of its own (poise's derived defaults). actuators: the
    lines of its `actuators:` section (none: torque drives); sensors: those of its `sensors:` section (default:
    pa45's IMU, which every variant carries; none: the generic IMU priors)."""
    p = desc.params

    def f(x):
        return repr(float(x))

    def vec(v):
        return "[" + ", ".join(f(x) for x in v) + "]"

    lines = [f"# {line}" for line in header.splitlines()] + [
        f"name: {name}", f"description: {description}", f"urdf: {urdf}", f"mjcf: {mjcf}", "base: pelvis",
        "torso: torso", "legs:"]
    for side in ("left", "right"):
        s = side
        lines += [f"  {side}:", f"    hip_yaw: {s}_hip_yaw", f"    hip_roll: {s}_hip_roll",
                  f"    hip_pitch: {s}_hip_pitch", f"    knee: {s}_knee"]
        if ankle == "serial":
            lines.append(f"    ankle: {{kind: serial, pitch: {s}_ankle_pitch, roll: {s}_ankle_roll}}")
        else:
            g = desc.ankle_geometry(side)
            lines += ["    ankle:", "      kind: parallel", f"      pitch: {s}_ankle_pitch", f"      roll: {s}_ankle_roll",
                      f"      motors: [{s}_ankle_crank_a, {s}_ankle_crank_b]",
                      f"      motor_torque_max: {f(p.ankle_actuator[0])}", "      geometry:"]
            for c in ("chain_a", "chain_b"):
                ch = getattr(g, c)
                lines += [f"        {c}: {{axis_point: {vec(ch.axis_point_shank)}, axis_dir: {vec(ch.axis_dir_shank)}, "
                          f"crank_zero_dir: {vec(ch.crank_zero_dir_shank)},",
                          f"                  crank_radius: {f(ch.crank_radius)}, rod_length: {f(ch.rod_length)}, "
                          f"ball_point_foot: {vec(ch.ball_point_foot)}}}"]
            lines += [f"        roll_range: {vec((g.roll_min, g.roll_max))}",
                      f"        pitch_range: {vec((g.pitch_min, g.pitch_max))}",
                      f"        crank_range: {vec((g.crank_min, g.crank_max))}"]
        lines.append(f"    sole: {{frame: {s}_sole, toe: {f(p.toe_length)}, heel: {f(p.heel_length)}, "
                     f"inner: {f(p.sole_half_width)}, outer: {f(p.sole_half_width)}}}")
    arms = [f"{s}_{j}" for s in ("left", "right") for j in ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow")]
    lines += ["upper_body:", "  joints: [waist_yaw, " + ", ".join(arms[:4]) + ",", "           " + ", ".join(arms[4:]) + "]",
              "  arm_swing: [left_shoulder_pitch, right_shoulder_pitch]"]
    if actuators:
        lines += ["actuators:"] + [f"  {line}" for line in actuators]
    if sensors:
        lines += ["sensors:"] + [f"  {line}" for line in sensors]
    lines += ["simulation:", f"  foot_friction: {f(p.foot_friction)}"]
    return "\n".join(lines) + "\n"


# pa45-position's servos: a harmonic-drive position loop's bandwidth [Hz]
PA45_SERVO_BANDWIDTH = 20.0
# pa45-flexible's harmonic drives: stiffness [N·m/rad] (the 5–20 kN·m/rad of harmonic drives) and damping
# [N·m·s/rad] (the rotor against its spring: ζ ≈ 0.5–0.7 on the legs' 0.02–0.04 kg·m² rotors)
PA45_DRIVE_STIFFNESS, PA45_DRIVE_DAMPING = 10000.0, 20.0

_VARIANT_HEADER = ("{what}\nGenerated by `python -m poise.robots.pa45_model` (do not edit: edit the generator). No tuning:\n"
                   "the controller and walking configuration are the defaults poise derives from the robot.")


def model_files() -> dict:
    """{robot name: {file name: text}} of the built-in pa45 robots' generated files (robots/data/<name>/).
    pa45's own robot.yaml carries its tuning and is not generated."""
    desc, small = generate(), Pa45(scaled_parameters(0.6))
    return {
        "pa45": {"pa45.urdf": desc.urdf(), "pa45.xml": desc.mjcf("closed")},
        "pa45-serial": {"pa45_serial.xml": desc.mjcf("serial"), "robot.yaml": robot_yaml(
            desc, name="pa45-serial", description="pa45 with serial (directly actuated) ankles", urdf="../pa45/pa45.urdf",
            mjcf="pa45_serial.xml", ankle="serial", header=_VARIANT_HEADER.format(
                what="pa45 with serial ankles: its ankle pitch and roll joints actuated directly, each within the\n"
                     "torque the parallel ankle's two motors reach along it at the stance."))},
        "pa45-position": {"robot.yaml": robot_yaml(
            desc, name="pa45-position", description="pa45 on position servos (its torques through the admittance)",
            urdf="../pa45/pa45.urdf", mjcf="../pa45/pa45.xml", ankle="parallel",
            actuators=("drive: position", f"servo: {{bandwidth: {PA45_SERVO_BANDWIDTH}, damping_ratio: 1.0}}"),
            header=_VARIANT_HEADER.format(
                what="pa45 whose every motor is a position servo (a vendor position interface): the controller\n"
                     "sends position references only, and its torques reach the joints through the admittance."))},
        "pa45-flexible": {"robot.yaml": robot_yaml(
            desc, name="pa45-flexible", description="pa45 behind compliant harmonic drives (encoders on the motors)",
            urdf="../pa45/pa45.urdf", mjcf="../pa45/pa45.xml", ankle="parallel",
            actuators=("transmission: flexible",
                       f"flexible: {{stiffness: {PA45_DRIVE_STIFFNESS}, damping: {PA45_DRIVE_DAMPING}}}"),
            header=_VARIANT_HEADER.format(
                what="pa45 behind flexible transmissions: a spring-damper between every torque-controlled motor (its\n"
                     "rotor, the encoder on it) and its link, a harmonic drive's compliance (seed 002's flexible joints)."))},
        "pa45-harmonic": {"robot.yaml": robot_yaml(
            desc, name="pa45-harmonic", description="pa45 on position servos behind compliant harmonic drives",
            urdf="../pa45/pa45.urdf", mjcf="../pa45/pa45.xml", ankle="parallel",
            actuators=("drive: position", f"servo: {{bandwidth: {PA45_SERVO_BANDWIDTH}, damping_ratio: 1.0}}",
                       "transmission: flexible",
                       f"flexible: {{stiffness: {PA45_DRIVE_STIFFNESS}, damping: {PA45_DRIVE_DAMPING}}}"),
            header=_VARIANT_HEADER.format(
                what="pa45 as seed 002's MAHRU-R is built: every motor a position servo, a harmonic drive's spring-damper\n"
                     "between the servo's rotor (the encoder on it) and its link."))},
        "pa45-small": {"pa45_small.urdf": small.urdf(), "pa45_small.xml": small.mjcf("closed"), "robot.yaml": robot_yaml(
            small, name="pa45-small", description="pa45 at 0.6 x its size (about 21 kg), parallel ankles",
            urdf="pa45_small.urdf", mjcf="pa45_small.xml", ankle="parallel", header=_VARIANT_HEADER.format(
                what="pa45 at 0.6 x its size: lengths x 0.6, masses x 0.6^1.5, motor torques x 0.6^2.5."))},
    }


def write_files(data_dir) -> list:
    """Writes model_files() into data_dir/<name>/; returns the paths."""
    import pathlib

    written = []
    for name, files in model_files().items():
        folder = pathlib.Path(data_dir) / name
        folder.mkdir(parents=True, exist_ok=True)
        for fname, text in files.items():
            (folder / fname).write_text(text)
            written.append(folder / fname)
    return written


if __name__ == "__main__":
    import pathlib
    import sys

    out = sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent / "data"
    for path in write_files(out):
        print(path)
