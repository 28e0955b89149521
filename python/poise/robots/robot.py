"""`Robot`: a loaded robot file — the models, the derived controller and walking configuration.

    robot = poise.load_robot("pa45")         # or a path to a robot.yaml
    model = robot.control_model()            # poise.RobotModel
    xml = robot.mjcf()                       # the simulation model (MJCF text)
    cfg = robot.balance_controller_config()  # BalanceControllerConfig: derived defaults + the file's controller:

Built once at load time (not RT-safe: it reads files and builds models).
"""
from __future__ import annotations

import functools
import math
import pathlib

import numpy as np

from . import defaults as dflt
from .robot_file import SIDES, RobotFileError, RobotSpec, actuator_value, locked_urdf, read_spec


class Robot:
    """A robot described by a robot file (robot_file.FIELDS)."""

    def __init__(self, spec: RobotSpec):
        self.spec = spec
        self.name = spec.name
        self._model = None
        self._quantities = None
        if spec.mjcf_text is None and any(spec.legs[s].ankle.kind == "parallel" for s in SIDES):
            raise RobotFileError(f"{spec.path}: mjcf: missing; a parallel ankle's linkage is simulated from the "
                                 f"robot's MJCF (expected mjcf: FILE)")

    # ---- models --------------------------------------------------------------------------
    @property
    def path(self) -> pathlib.Path:
        return self.spec.path

    def urdf(self) -> str:
        """The control model's URDF (locked joints fixed at their angles)."""
        return locked_urdf(self.spec)

    def mjcf(self) -> str:
        """The simulation model (MJCF text): the file's `mjcf`, else built from the URDF (robots.sim_model);
        with actuators.transmission: flexible, a rotor and a spring between each motor and its link
        (robots.transmission)."""
        if self.spec.flexible is None:
            return self._rigid_mjcf
        return self._flexible_mjcf

    @functools.cached_property
    def _rigid_mjcf(self) -> str:
        if self.spec.mjcf_text is not None:
            return self.spec.mjcf_text
        from .sim_model import build_mjcf
        return build_mjcf(self)

    @functools.cached_property
    def _flexible_mjcf(self) -> str:
        from .transmission import flexible_transmission
        kp = kd = None
        if self.spec.servo is not None:
            names, (gain_p, gain_d) = self.actuator_order(), self.servo_gains()
            kp, kd = dict(zip(names, gain_p)), dict(zip(names, gain_d))
        return flexible_transmission(self._rigid_mjcf, self.spec.flexible, str(self.path), kp, kd)

    @functools.cached_property
    def _sim_model(self):
        """The rigid simulation model compiled once (mujoco.MjModel): read for its joints, sites, actuators and
        the inertias the control model and the servos are given (a flexible transmission's rotor moves with its
        link below the spring's mode)."""
        import mujoco

        return mujoco.MjModel.from_xml_string(self._rigid_mjcf)

    @property
    def sim_timestep(self) -> float:
        """The simulation model's time step [s]: one controller tick of the closed-loop runs."""
        return float(self._sim_model.opt.timestep)

    @property
    def ankle_joints(self) -> list:
        """[left roll, left pitch, right roll, right pitch] joint names (MujocoRobotOptions.ankle_joints)."""
        return [getattr(self.spec.legs[s].ankle, a) for s in SIDES for a in ("roll", "pitch")]

    @functools.cached_property
    def ft_sensor_height(self) -> float:
        """Height of the F/T sensors' site above the sole frame in the simulation model [m]."""
        import mujoco

        m = self._sim_model
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "left_ft")
        if site < 0:
            raise RobotFileError(f"{self.path}: the simulation model has no site 'left_ft' (poise's F/T contract)")
        return float(m.site_pos[site][2])

    @property
    def contact_frames(self) -> tuple:
        return tuple(self.spec.legs[s].sole.frame for s in SIDES)

    def armature(self) -> dict:
        """Reflected rotor inertia per control-model joint [kg·m²], from the simulation model's joints
        (a parallel ankle's pitch and roll joints: the motors' inertia reflected through J_a at the stance)."""
        return dict(self._armature)

    @functools.cached_property
    def _armature(self) -> dict:
        import mujoco

        if self.spec.mjcf_text is None:  # built from the URDF: the file's simulation.armature
            controlled = [j for leg in self.spec.legs.values() for j in leg.joints] + list(self.spec.upper_body)
            default = self.spec.simulation["armature"]
            out = {j: self.spec.simulation_armature.get(j, default) for j in controlled}
            return {j: v for j, v in out.items() if v > 0}
        m = self._sim_model
        out = {}
        names = set(self.spec.urdf.joints)
        for j in range(m.njnt):
            n = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)
            if n in names and m.dof_armature[m.jnt_dofadr[j]] > 0:
                out[n] = float(m.dof_armature[m.jnt_dofadr[j]])
        for s in SIDES:
            leg = self.spec.legs[s]
            if leg.ankle.kind == "parallel":
                out.update(self._reflected_ankle_armature(s, m))
        return {j: v for j, v in out.items() if j not in self.spec.locked}

    def _reflected_ankle_armature(self, side: str, m) -> dict:
        import mujoco

        from .._core import ParallelAnkle

        ankle = ParallelAnkle(self.ankle_geometry(side))
        theta = ankle.inverse(np.zeros(2))
        J = ankle.jacobian(theta, np.zeros(2))
        rotor = []
        for motor in self.spec.legs[side].ankle.motors:
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, motor)
            rotor.append(float(m.dof_armature[m.jnt_dofadr[jid]]) if jid >= 0 else 0.0)
        Jinv = np.linalg.inv(J)
        reflected = Jinv.T @ np.diag(rotor) @ Jinv
        leg = self.spec.legs[side]
        return {leg.ankle.roll: float(reflected[0, 0]), leg.ankle.pitch: float(reflected[1, 1])}

    def control_model(self):
        """The control model (poise.RobotModel, Pinocchio with a free flyer), built once."""
        if self._model is None:
            from .._core import RobotModel
            self._model = RobotModel.from_urdf(self.urdf(), armature=self.armature(),
                                               contact_frames=list(self.contact_frames))
        return self._model

    def pinocchio_at_stance(self) -> tuple:
        """(model, data, q): Pinocchio's model of the control URDF (free flyer) at the stance, forward
        kinematics done. A fresh model each call (configure time)."""
        return dflt.pinocchio_at(self.urdf(), list(self.control_model().joint_names), self.stance())

    def joint_axis_world(self, joint: str, pm, pd) -> np.ndarray:
        """The joint's unit axis in the world frame for the kinematics in (pm, pd) (pinocchio_at_stance)."""
        axis = np.array(self.spec.urdf.joints[joint]["axis"], dtype=float)
        return pd.oMi[pm.getJointId(joint)].rotation @ (axis / np.linalg.norm(axis))

    def stance(self) -> np.ndarray:
        """The nominal stance in control-model joint order [rad]."""
        names = list(self.control_model().joint_names)
        q = np.zeros(len(names))
        for j, a in self.spec.stance.items():
            q[names.index(j)] = a
        return q

    @property
    def quantities(self) -> dflt.RobotQuantities:
        """Mass, CoM height, leg length, sole… at the stance: what the defaults are derived from."""
        if self._quantities is None:
            self._quantities = dflt.measure(self.control_model(), self.spec, self.stance())
        return self._quantities

    @property
    def mass(self) -> float:
        return self.quantities.mass

    @property
    def root_height(self) -> float:
        """Base origin above the soles at the stance [m]."""
        return self.quantities.base_height

    @functools.cached_property
    def standing_height(self) -> float:
        """Top of the simulation model's highest geom at its nominal pose, above the floor [m]."""
        import mujoco

        m = self._sim_model
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        body_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] != 0]
        return float(max(d.geom_xpos[g][2] + m.geom_rbound[g] for g in body_geoms))

    def actuated_joints(self) -> list:
        """Actuator names of the simulation model, in its order."""
        import mujoco

        m = self._sim_model
        names = []
        for a in range(m.nu):
            j = m.actuator_trnid[a][0]
            names.append(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j))
        return names

    def actuator_order(self) -> list:
        """Bus order: the file's actuators.order, else the simulation model's (for a model built from the URDF:
        the controlled joints in the URDF's order)."""
        if self.spec.actuator_order:
            return list(self.spec.actuator_order)
        if self.spec.mjcf_text is None:
            controlled = {j for leg in self.spec.legs.values() for j in leg.joints} | set(self.spec.upper_body)
            return [j for j in self.spec.urdf.movable if j in controlled]
        return self.actuated_joints()

    def ankle_geometry(self, side: str):
        """poise.AnkleGeometry of a parallel ankle (RobotFileError for a serial one)."""
        from .._core import AnkleChain, AnkleGeometry

        leg = self.spec.legs[side]
        if leg.ankle.kind != "parallel":
            raise RobotFileError(f"{self.path}: legs.{side}.ankle: a serial ankle has no linkage geometry")
        geo = leg.ankle.geometry
        g = AnkleGeometry()
        for c in ("chain_a", "chain_b"):
            ch = AnkleChain()
            src = geo[c]
            ch.axis_point_shank = np.array(src["axis_point"])
            ch.axis_dir_shank = np.array(src["axis_dir"])
            ch.crank_zero_dir_shank = np.array(src["crank_zero_dir"])
            ch.crank_radius = src["crank_radius"]
            ch.rod_length = src["rod_length"]
            ch.ball_point_foot = np.array(src["ball_point_foot"])
            setattr(g, c, ch)
        g.roll_min, g.roll_max = geo["roll_range"]
        g.pitch_min, g.pitch_max = geo["pitch_range"]
        g.crank_min, g.crank_max = geo["crank_range"]
        return g

    @property
    def ankle_kinds(self) -> dict:
        return {s: self.spec.legs[s].ankle.kind for s in SIDES}

    # ---- configuration -------------------------------------------------------------------
    def wbc_config(self):
        """WbcConfig with the robot's parts (ankles, knees, sole, torso) and the derived defaults."""
        return self.balance_controller_config().wbc

    def _robot_parts(self, cfg):
        from .._core import AnkleGeometry, AnkleKind, WbcAnkle, WbcKneeGuard

        q = self.quantities
        w = cfg.wbc
        w.ankles = [WbcAnkle(self.spec.legs[s].ankle.roll, self.spec.legs[s].ankle.pitch,
                             self.spec.legs[s].ankle.motor_torque_max or 1.0, getattr(AnkleKind, self.ankle_kinds[s]))
                    for s in SIDES]
        w.knees = [WbcKneeGuard(self.spec.legs[s].knee, q.thigh_length, q.shank_length, self._knee_flexion_at_zero(s))
                   for s in SIDES]
        sole = w.sole
        legs = [self.spec.legs[s].sole for s in SIDES]
        sole.toe, sole.heel = min(s.toe for s in legs), min(s.heel for s in legs)
        sole.half_width = min(s.half_width for s in legs)
        w.sole = sole
        w.torso_frame = self.spec.torso
        cfg.wbc = w
        m = cfg.momentum
        m.joints = list(self.spec.momentum_joints or self._default_momentum_joints())
        cfg.momentum = m
        # a serial ankle has no linkage: its slot keeps the (unused) default geometry
        cfg.ankle_geometry = [self.ankle_geometry(s) if self.ankle_kinds[s] == "parallel" else AnkleGeometry()
                              for s in SIDES]

    def _default_momentum_joints(self) -> list:
        """The hips' pitch and roll and the upper-body joints whose moving subtree carries at least
        dflt.MOMENTUM_JOINT_MASS of the robot (the waist and the shoulders, not the forearms and hands), but not
        a joint between the base and the torso that tilts the torso (a horizontal axis at the stance): the torso
        task holds that tilt, and momentum coordination moving it against the task rocks the robot."""
        pm, pd, q = self.pinocchio_at_stance()
        sub = np.zeros(pm.njoints)
        for i in range(pm.njoints - 1, 0, -1):
            sub[i] += pm.inertias[i].mass
            sub[pm.parents[i]] += sub[i]
        total = sub[1]
        torso_chain, i = set(), pm.frames[pm.getFrameId(self.spec.torso)].parentJoint
        while i > 1:
            torso_chain.add(pm.names[i])
            i = pm.parents[i]

        def tilts_torso(j: str) -> bool:
            return j in torso_chain and abs(self.joint_axis_world(j, pm, pd)[2]) < 0.9

        legs = [self.spec.legs[s] for s in SIDES]
        return [leg.hip_pitch for leg in legs] + [leg.hip_roll for leg in legs] + \
            [j for j in self.spec.upper_body
             if sub[pm.getJointId(j)] >= dflt.MOMENTUM_JOINT_MASS * total and not tilts_torso(j)]

    def _knee_flexion_at_zero(self, side: str) -> float:
        """Knee flexion (0 straight) at knee angle 0: the stance's flexion less the stance's knee angle. The
        knee guard needs flexion to grow with the joint angle (the legs mirror each other)."""
        if self._knee_sign(side) < 0:
            raise RobotFileError(f"{self.path}: legs.{side}.knee = {self.spec.legs[side].knee!r}: expected a knee "
                                 f"that flexes with a positive angle (the knee guard's convention)")
        names = list(self.control_model().joint_names)
        return self.quantities.knee_flexion - self.stance()[names.index(self.spec.legs[side].knee)]

    def _knee_sign(self, side: str) -> float:
        """+1 if the hip–ankle distance shrinks as the knee angle grows (flexion positive), −1 otherwise."""
        import pinocchio as pin

        pm, pd, q = self.pinocchio_at_stance()
        leg = self.spec.legs[side]

        def dist(dk):
            qf = q.copy()
            qf[pm.joints[pm.getJointId(leg.knee)].idx_q] += dk
            pin.forwardKinematics(pm, pd, qf)
            return np.linalg.norm(pd.oMi[pm.getJointId(leg.ankle.pitch)].translation -
                                  pd.oMi[pm.getJointId(leg.hip_pitch)].translation)

        return 1.0 if dist(1e-3) < dist(-1e-3) else -1.0

    @property
    def drive(self):
        """poise.ActuatorDrive of the robot's drives (the file's actuators.drive)."""
        from .._core import ActuatorDrive
        return ActuatorDrive.position if self.spec.drive == "position" else ActuatorDrive.torque

    def servo_gains(self, actuator_names=None) -> tuple:
        """(kp, kd) per actuator [N·m/rad], [N·m·s/rad] of a position-drive robot's servos, in the order of
        actuator_names (default: actuator_order()): the file's kp / kd, else from actuators.servo.bandwidth on
        each actuator's joint-space inertia at the stance (the simulation model's, rotor included). RobotFileError
        for a torque-drive robot or a gain naming no actuator."""
        import mujoco

        servo = self.spec.servo
        if servo is None:
            raise RobotFileError(f"{self.path}: actuators.drive: torque: the robot has no servo gains")
        names = list(actuator_names) if actuator_names is not None else self.actuator_order()
        for key in ("kp", "kd"):
            for a in servo[key] if isinstance(servo[key], dict) else ():
                if a not in names:
                    raise RobotFileError(f"{self.path}: actuators.servo.{key}.{a}: not an actuator (expected one "
                                         f"of {', '.join(names)})")
        from .sim_model import stance_mass_matrix

        m = self._sim_model
        M = stance_mass_matrix(m)
        kp, kd = np.zeros(len(names)), np.zeros(len(names))
        for i, a in enumerate(names):
            aid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a)
            if aid < 0:
                raise RobotFileError(f"{self.path}: actuator {a!r} is not in the simulation model")
            dof = m.jnt_dofadr[m.actuator_trnid[aid][0]]
            inertia = M[dof, dof]
            for key, out in (("kp", kp), ("kd", kd)):
                given = actuator_value(servo[key], a)
                if given is not None:
                    out[i] = given
                elif servo["bandwidth"] is not None:
                    w = 2.0 * np.pi * servo["bandwidth"]
                    out[i] = inertia * w * w if key == "kp" else 2.0 * servo["damping_ratio"] * inertia * w
                else:
                    raise RobotFileError(f"{self.path}: actuators.servo.{key}: no value for actuator {a!r} and no "
                                         f"bandwidth to derive it from")
        return kp, kd

    def balance_controller_config(self, actuator_names=None):
        """BalanceControllerConfig: poise's defaults derived from this robot, then the file's `controller:`
        section. actuator_names: bus / simulator order (default: actuator_order())."""
        from .._core import BalanceControllerConfig
        from ..config import ConfigError, read_mapping

        c = BalanceControllerConfig()
        c.actuator_names = list(actuator_names) if actuator_names is not None else self.actuator_order()
        dflt.derive_controller(c, self.quantities, foot_friction=self.spec.foot_friction,
                               imu_bias_std=self.spec.imu_bias_std)
        from ..sim.walk import gait_config
        w = self.walking_parameters()
        dflt.derive_recovery_step(c, self.quantities, w, gait_config(c, w))
        self._robot_parts(c)
        c.ft_sensor_height = self.ft_sensor_height
        c.drive = self.drive
        if self.spec.servo is not None:
            c.servo_kp, c.servo_kd = self.servo_gains(c.actuator_names)
        if self.spec.flexible is not None:  # the springs' deflection comes off the encoders' angles
            from .robot_file import actuator_value
            k = self.spec.flexible["stiffness"]
            c.transmission_stiffness = np.array([actuator_value(k, a) or 0.0 for a in c.actuator_names], dtype=float)
        try:  # the C++ reader (the one poise_rt uses); its messages name the file and controller.<field>
            c = read_mapping(c, self.spec.controller, str(self.path), path="controller", validate=False)
        except ConfigError as exc:
            raise RobotFileError(str(exc)) from None
        try:
            c.validate()
        except ValueError as exc:
            raise RobotFileError(f"{self.path}: controller: {exc}") from None
        return c

    def walking_parameters(self) -> dflt.WalkingParameters:
        """Walking parameters derived from the robot, then the file's `walking:` section."""
        w = dflt.derive_walking(self.quantities)
        known = dflt.WalkingParameters.names()
        for key, value in self.spec.walking.items():
            if key not in known:
                import difflib
                close = difflib.get_close_matches(key, known, n=1)
                hint = f" (did you mean walking.{close[0]}?)" if close else ""
                raise RobotFileError(f"{self.path}: walking.{key}: unknown field{hint}; valid: {', '.join(known)}")
            default = getattr(w, key)
            if isinstance(default, tuple):
                if not (isinstance(value, list) and len(value) == len(default) and
                        all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)):
                    raise RobotFileError(f"{self.path}: walking.{key} = {value!r}: expected a list of "
                                         f"{len(default)} numbers")
                value = tuple(float(x) for x in value)
            elif isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise RobotFileError(f"{self.path}: walking.{key} = {value!r}: expected a finite number")
            else:
                value = float(value)
            setattr(w, key, value)
        return w

    def closed_loop(self, sim_robot, controller):
        """poise.ClosedLoopSimulation of this robot's MujocoRobot and controller, with its fall criteria and its
        settle hold (settle_hold)."""
        from .._core import ClosedLoopSimulation

        sim = ClosedLoopSimulation(sim_robot, controller, self.fall_criteria())
        sim.set_settle_hold(*self.settle_hold(list(sim_robot.actuator_names)))
        return sim

    def settle_hold(self, actuator_names) -> tuple:
        """(kp, kd, torque) per actuator that hold the stance while the contacts settle before the controller
        starts: the file's simulation.settle_kp / _kd, or a PD at ClosedLoopSimulation.settle_bandwidth on each
        joint's inertia plus the static torques of standing (gravity, the weight shared by the two soles)."""
        import pinocchio as pin

        from .._core import ClosedLoopSimulation, ParallelAnkle

        n = len(actuator_names)
        if self.spec.settle_gains is not None:
            kp, kd = self.spec.settle_gains
            return np.full(n, kp), np.full(n, kd), np.zeros(n)
        pm, pd, q = self.pinocchio_at_stance()
        for j, a in self.armature().items():
            pm.armature[pm.joints[pm.getJointId(j)].idx_v] = a
        names = list(self.control_model().joint_names)
        stance = self.stance()
        g = pin.computeGeneralizedGravity(pm, pd, q)
        M = pin.crba(pm, pd, q)
        pin.computeJointJacobians(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        J = [pin.getFrameJacobian(pm, pd, pm.getFrameId(f), pin.LOCAL_WORLD_ALIGNED) for f in self.contact_frames]
        # the soles' wrenches that balance the base (its six rows), least norm; the joints carry the rest
        A = np.hstack([J[0][:, :6].T, J[1][:, :6].T])
        f = A.T @ np.linalg.solve(A @ A.T, g[:6])
        tau = g - J[0].T @ f[:6] - J[1].T @ f[6:]
        # Each joint's gains from the inertia it sees with the rest of the robot free, m_eff = 1 / (M⁻¹)_ii (the
        # least it can see: explicit-PD stability at 1 kHz), plus the stiffness a leg joint needs against the
        # body toppling about it (m g h).
        w = ClosedLoopSimulation.settle_bandwidth
        Minv = np.linalg.inv(M)
        q_ = self.quantities
        leg_joints = {j for leg in self.spec.legs.values() for j in leg.joints}
        vidx = {jn: pm.joints[pm.getJointId(jn)].idx_v for jn in names}

        def gains(m_eff, topple):
            k = w * w * m_eff + topple
            d = min(2.0 * 0.7 * math.sqrt(k * m_eff), m_eff / 1e-3)
            return k, d
        kp, kd, torque = np.zeros(n), np.zeros(n), np.zeros(n)
        cranks = {}
        for s in SIDES:
            leg = self.spec.legs[s]
            if leg.ankle.kind == "parallel":
                ankle = ParallelAnkle(self.ankle_geometry(s))
                q_ankle = np.array([stance[names.index(leg.ankle.roll)], stance[names.index(leg.ankle.pitch)]])
                theta = ankle.inverse(q_ankle)
                Ja = ankle.jacobian(theta, q_ankle)
                iv = [vidx[leg.ankle.roll], vidx[leg.ankle.pitch]]
                t_motor = Ja.T @ tau[iv]
                # motor space: q̇ = J_a θ̇, so M_θ⁻¹ = J_a⁻¹ M_q⁻¹ J_a⁻ᵀ
                Jinv = np.linalg.inv(Ja)
                m_motor = 1.0 / np.diag(Jinv @ Minv[np.ix_(iv, iv)] @ Jinv.T)
                topple = np.abs(Ja.T @ np.full(2, q_.mass * q_.gravity * q_.com_height))
                for k, motor in enumerate(leg.ankle.motors):
                    cranks[motor] = (m_motor[k], t_motor[k], topple[k])
        for i, a in enumerate(actuator_names):
            if a in cranks:
                m_eff, t, topple = cranks[a]
            else:
                m_eff, t = 1.0 / Minv[vidx[a], vidx[a]], tau[vidx[a]]
                topple = q_.mass * q_.gravity * q_.com_height if a in leg_joints else 0.0
            kp[i], kd[i] = gains(m_eff, topple)
            torque[i] = t
        return kp, kd, torque

    def fall_criteria(self):
        """FallCriteria for this robot's simulation (the base below a fraction of its standing height)."""
        from .._core import FallCriteria

        f = FallCriteria()
        f.min_base_height = dflt.fall_base_height(self.quantities)
        return f

    def ankle_only_bound(self) -> dict:
        """The largest push impulse [N·s] the ankles alone can absorb, per direction, in the LIPM: the capture
        point stays inside the support polygon iff J ≤ m ω d_edge, with d_edge the distance from the CoM's ground
        projection to the polygon's edge in the push's direction (the soles side by side at the stance)."""
        q = self.quantities
        legs = [self.spec.legs[s].sole for s in SIDES]
        toe = min(s.toe for s in legs) - q.com_forward
        heel = min(s.heel for s in legs) + q.com_forward
        side = 0.5 * q.step_width + min(s.outer for s in legs)
        k = q.mass * q.omega
        return {"forward": k * toe, "backward": k * heel, "left": k * side, "right": k * side}

    def summary(self) -> dict:
        """The robot's figures (`poise robot show`)."""
        q = self.quantities
        model = self.control_model()
        legs = self.spec.legs
        return {
            "name": self.name, "robot_file": str(self.path),
            "mass_kg": q.mass, "com_height_m": q.com_height, "leg_length_m": q.leg_length,
            "base_height_m": q.base_height, "standing_height_m": self.standing_height,
            "sole_m": {k: min(getattr(legs[s].sole, k) for s in SIDES) for k in ("toe", "heel", "inner", "outer")},
            "step_width_m": q.step_width, "omega_per_s": q.omega,
            "ankles": self.ankle_kinds,
            "joints": {"controlled": list(model.joint_names), "locked": dict(self.spec.locked)},
            "actuators": self.actuator_order(),
            "ankle_only_bound_Ns": self.ankle_only_bound(),
        }


def load_robot(robot="pa45") -> Robot:
    """A Robot from a built-in name (`pa45`), a robot.yaml path or its folder. Raises RobotFileError naming
    the file, the field, the value and what was expected."""
    if isinstance(robot, Robot):
        return robot
    return _load(str(pathlib.Path(robot).resolve()) if pathlib.Path(robot).exists() else str(robot))


@functools.lru_cache(maxsize=16)
def _load(key: str) -> Robot:
    return Robot(read_spec(key))
